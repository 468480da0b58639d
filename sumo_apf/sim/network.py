"""The two-lane road network: where its files are and the Road the planner sees."""
from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from sumo_apf.snapshot import Road

from sumo_apf.data import data_file

NET_FILE = data_file("two_lane.net.xml")
VTYPES_FILE = data_file("vtypes.rou.xml")


@dataclass(frozen=True)
class Network:
    """Facts of the straight road read from the .net.xml: one edge, lanes along +X."""
    edge_id: str
    length_m: float
    road: Road
    speed_limit_mps: float


@functools.lru_cache(maxsize=4)
def load_network(net_file: Path = NET_FILE) -> Network:
    """Reads the edge's lanes (ids, shapes, widths) from a straight single-edge network."""
    root = ET.parse(net_file).getroot()
    edge = next(e for e in root.iter("edge") if e.get("function") != "internal")
    lanes = sorted(edge.iter("lane"), key=lambda ln: int(ln.get("index")))
    widths = {float(ln.get("width", "3.2")) for ln in lanes}
    if len(widths) != 1:
        raise ValueError(f"{net_file}: lanes of unequal width {sorted(widths)}")
    width = widths.pop()
    right_centre_y = float(lanes[0].get("shape").split()[0].split(",")[1])
    road = Road(y_right_m=right_centre_y - 0.5 * width, lane_width_m=width, n_lanes=len(lanes))
    return Network(edge_id=edge.get("id"), length_m=float(lanes[0].get("length")), road=road,
                   speed_limit_mps=float(lanes[0].get("speed")))


#: The vTypes a scenario actor may name (``vtype``), and the attributes it inherits from them.
ACTOR_VTYPES = ("car", "truck")


@functools.lru_cache(maxsize=4)
def vtype_defaults(vtypes_file: Path = VTYPES_FILE) -> dict[str, dict[str, float]]:
    """Length, width, mass and deceleration of the actor vTypes, from the packaged vtypes.rou.xml."""
    root = ET.parse(vtypes_file).getroot()
    return {v.get("id"): {"length_m": float(v.get("length")), "width_m": float(v.get("width")),
                          "mass_kg": float(v.get("mass")), "decel_mps2": float(v.get("decel"))}
            for v in root.iter("vType") if v.get("id") in ACTOR_VTYPES}
