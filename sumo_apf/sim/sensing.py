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


@dataclass(frozen=True)
class Sensed:
    """One step's read-out: the other vehicles (the ego excluded) as rows, as the planner's
    obstacles and their arrays (road frame), the ego as SUMO holds it (None once it left the
    network) and, when asked for, the vehicle SUMO's car-following model of the ego responds to
    ("" for none)."""
    vehicles: tuple[VehicleRow, ...]
    obstacles: tuple[Obstacle, ...]
    arrays: ObstacleArrays
    ego: SumoPose | None
    ego_leader: str = ""

    def network_arrays(self) -> tuple[np.ndarray, ...]:
        """The vehicles' centres, headings, sizes and earth-frame velocities in network
        coordinates: x, y, yaw, length, width, vx, vy (each of shape (n,))."""
        rows = np.array([(v.x_m, v.y_m, v.yaw_rad, v.length_m, v.width_m, v.speed_mps)
                         for v in self.vehicles], dtype=float).reshape(len(self.vehicles), 6)
        x, y, yaw, length, width, speed = rows.T.copy()  # each C-contiguous (the kernels' arrays)
        return x, y, yaw, length, width, speed * np.cos(yaw), speed * np.sin(yaw)


def sense(bridge: SumoBridge, ego_leader: bool = False) -> Sensed:
    """Every vehicle within the context range of the ego: centre, math yaw, velocity along its
    heading, size, mass and braking deceleration (the vehicle's own where it was placed with
    them, else its vType's); the obstacles in the road frame of the bridge's road."""
    raw, ego = [], None
    for vid, d in bridge.context().items():
        x, y = d[POSITION]
        yaw = yaw_rad(d[ANGLE])
        if vid == bridge.ego_id:
            ego = SumoPose(x, y, yaw, d[SPEED])
            continue
        cx, cy = centre_from_front(x, y, yaw, d[LENGTH])
        raw.append((vid, cx, cy, yaw, d))
    xs, ys, yaws = (np.array([r[k] for r in raw], dtype=float) for k in (1, 2, 3))
    if bridge.frame is None:
        raise SumoError("SUMO bridge is not started")
    road_x, road_y, road_yaw = bridge.frame.points(xs, ys, yaws)
    rows, obstacles = [], []
    for i, (vid, cx, cy, yaw, d) in enumerate(raw):
        length, speed = d[LENGTH], d[SPEED]
        rx, ry, ryaw = float(road_x[i]), float(road_y[i]), float(road_yaw[i])
        row = VehicleRow(vid, cx, cy, yaw, speed, d[LANE_INDEX], length, d[WIDTH], rx, ry, ryaw)
        mass, decel = bridge.mass_and_decel(vid, d[TYPE])
        rows.append(row)
        obstacles.append(Obstacle(vid, rx, ry, speed * math.cos(ryaw), speed * math.sin(ryaw),
                                  length, row.width_m, mass, ryaw, decel))
    leader = (bridge.ego_leader() or "") if ego_leader else ""
    seen = tuple(obstacles)
    return Sensed(tuple(rows), seen, ObstacleArrays.of(seen), ego, leader)
