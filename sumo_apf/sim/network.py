"""The road network: where the packaged files are, and the one reader of a .net.xml (sumolib)
that gives the Road the planner sees and the lanes the bridge needs."""
from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from xml.sax import SAXException

import sumolib

from sumo_apf.data import data_file
from sumo_apf.snapshot import Road

NET_FILE = data_file("two_lane.net.xml")
VTYPES_FILE = data_file("vtypes.rou.xml")


@dataclass(frozen=True)
class Network:
    """Facts of the straight road read from the .net.xml: one edge, lanes along +X."""
    edge_id: str
    length_m: float
    road: Road
    lane_speeds_mps: tuple[float, ...]

    @property
    def speed_limit_mps(self) -> float:
        """The right-hand lane's speed limit."""
        return self.lane_speeds_mps[0]


@functools.lru_cache(maxsize=4)
def load_network(net_file: Path = NET_FILE) -> Network:
    """Reads the edge's lanes (shapes, widths, lengths, speeds) of a straight single-edge network
    with sumolib; ValueError (one line naming the file) where it is missing, not XML, or has no
    edge with lanes (libsumo would crash the process on such a file instead of raising)."""
    net_file = Path(net_file)
    if not net_file.is_file():
        raise ValueError(f"SUMO network not found: {net_file}")
    try:
        net = sumolib.net.readNet(str(net_file))
    except (SAXException, ValueError, KeyError, TypeError) as e:
        raise ValueError(f"SUMO network {net_file} is not readable: {' '.join(str(e).split())}") from e
    edges = [e for e in net.getEdges() if e.getFunction() != "internal" and e.getLanes()]
    if not edges:
        raise ValueError(f"{net_file} is not a SUMO network with lanes")
    edge = edges[0]
    lanes = edge.getLanes()  # by index, 0 = rightmost
    widths = {lane.getWidth() for lane in lanes}
    if len(widths) != 1:
        raise ValueError(f"{net_file}: lanes of unequal width {sorted(widths)}")
    width = widths.pop()
    right_centre_y = lanes[0].getShape()[0][1]
    road = Road(y_right_m=right_centre_y - 0.5 * width, lane_width_m=width, n_lanes=len(lanes))
    return Network(edge_id=edge.getID(), length_m=lanes[0].getLength(), road=road,
                   lane_speeds_mps=tuple(lane.getSpeed() for lane in lanes))


#: The vTypes a scenario actor may name (``vtype``), and the attributes it inherits from them.
ACTOR_VTYPES = ("car", "truck")


@functools.lru_cache(maxsize=4)
def vtype_defaults(vtypes_file: Path = VTYPES_FILE) -> dict[str, dict[str, float]]:
    """Length, width, mass and deceleration of the actor vTypes, from the packaged vtypes.rou.xml."""
    root = ET.parse(vtypes_file).getroot()
    return {str(v.get("id")): {k: float(v.get(attr, "nan")) for k, attr in
                               (("length_m", "length"), ("width_m", "width"), ("mass_kg", "mass"),
                                ("decel_mps2", "decel"))}
            for v in root.iter("vType") if v.get("id") in ACTOR_VTYPES}
