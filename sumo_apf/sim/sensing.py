"""Sensing: the ego's context subscription of one step, converted once into our frames — the
vehicles as actors.csv rows (network coordinates and s, d along the route), as the planner's
obstacles and their column arrays (in the road frame, :mod:`sumo_apf.road_frame`) — and SUMO's
view of the ego itself. Every conversion of SUMO's conventions goes through
:mod:`sumo_apf.sim.frames` (SUMO's front bumper -> centre, navigational angle -> mathematical yaw)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sumo_apf.footprint import half_extents
from sumo_apf.planner.obstacles import ObstacleArrays
from sumo_apf.sim.bridge import ANGLE, LANE_INDEX, LENGTH, POSITION, SPEED, TYPE, WIDTH, SumoBridge, SumoError
from sumo_apf.sim.frames import centre_from_front, yaw_rad
from sumo_apf.snapshot import Obstacle


class VehicleRow(NamedTuple):
    """One SUMO vehicle as actors.csv wants it: centre, math yaw, lane index, size, and its centre
    and heading in the road frame (X = s along the route, Y, heading relative to the road's)."""
    id: str
    x_m: float
    y_m: float
    yaw_rad: float
    speed_mps: float
    lane_index: int
    length_m: float
    width_m: float
    road_x_m: float
    road_y_m: float
    road_yaw_rad: float


class SumoPose(NamedTuple):
    """A vehicle as SUMO holds it: front-bumper centre, math yaw, speed along the heading."""
    x_front_m: float
    y_front_m: float
    yaw_rad: float
    speed_mps: float


class NetworkColumns(NamedTuple):
    """The vehicles of :class:`Sensed` as kernels' arrays (shape (n,)) in network coordinates:
    centre, mathematical heading, size and speed along the heading."""
    x_m: np.ndarray
    y_m: np.ndarray
    yaw_rad: np.ndarray
    length_m: np.ndarray
    width_m: np.ndarray
    speed_mps: np.ndarray


@dataclass(frozen=True)
class Sensed:
    """One step's read-out: the other vehicles (the ego excluded) as rows, as the planner's
    obstacles and their arrays (road frame), as network columns, the ego as SUMO holds it (None
    once it left the network) and, when asked for, the vehicle SUMO's car-following model of the
    ego responds to ("" for none)."""
    vehicles: tuple[VehicleRow, ...]
    obstacles: tuple[Obstacle, ...]
    arrays: ObstacleArrays
    network: NetworkColumns
    ego: SumoPose | None
    ego_leader: str = ""

    def network_arrays(self) -> tuple[np.ndarray, ...]:
        """The vehicles' centres, headings, sizes and earth-frame velocities in network
        coordinates: x, y, yaw, length, width, vx, vy (each of shape (n,))."""
        x, y, yaw, length, width, speed = self.network
        return x, y, yaw, length, width, speed * np.cos(yaw), speed * np.sin(yaw)


def sense(bridge: SumoBridge, ego_leader: bool = False) -> Sensed:
    """Every vehicle within the context range of the ego: centre, math yaw, velocity along its
    heading, size, mass and braking deceleration (the vehicle's own where it was placed with
    them, else its vType's); the obstacles in the road frame of the bridge's road."""
    frame, ego_id = bridge.frame, bridge.ego_id
    if frame is None:
        raise SumoError("SUMO bridge is not started")
    raw, ego = [], None
    for vid, d in bridge.context().items():
        x, y = d[POSITION]
        yaw = yaw_rad(d[ANGLE])
        if vid == ego_id:
            ego = SumoPose(x, y, yaw, d[SPEED])
            continue
        length = d[LENGTH]
        cx, cy = centre_from_front(x, y, yaw, length)
        speed = d[SPEED]
        mass, decel = bridge.mass_and_decel(vid, d[TYPE])
        raw.append((vid, cx, cy, yaw, speed, d[LANE_INDEX], length, d[WIDTH], mass, decel))
    ids, xs, ys, yaws, speeds, lanes, lengths, widths, masses, decels = (
        zip(*raw) if raw else ((),) * 10)
    network = NetworkColumns(*(np.array(c, dtype=float)
                               for c in (xs, ys, yaws, lengths, widths, speeds)))
    road_x, road_y, road_yaw = frame.points(network.x_m, network.y_m, network.yaw_rad)
    rx, ry, ryaw = road_x.tolist(), road_y.tolist(), road_yaw.tolist()
    vx = [v * math.cos(a) for v, a in zip(speeds, ryaw)]
    vy = [v * math.sin(a) for v, a in zip(speeds, ryaw)]
    rows = tuple(map(VehicleRow, ids, xs, ys, yaws, speeds, lanes, lengths, widths, rx, ry, ryaw))
    seen = tuple(map(Obstacle, ids, rx, ry, vx, vy, lengths, widths, masses, ryaw, decels))
    arrays = ObstacleArrays(road_x, road_y, np.array(vx, dtype=float), np.array(vy, dtype=float),
                            road_yaw, network.length_m, network.width_m,
                            np.array(masses, dtype=float),
                            *half_extents(road_yaw, network.length_m, network.width_m))
    leader = (bridge.ego_leader() or "") if ego_leader else ""
    return Sensed(rows, seen, arrays, network, ego, leader)
