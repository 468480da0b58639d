"""Sensing: the ego's context subscription of one step, converted once into our frames — the
vehicles as actors.csv rows, as the planner's obstacles and as their column arrays — and SUMO's
view of the ego itself. Every conversion goes through :mod:`sumo_apf.sim.frames` (SUMO's front
bumper -> centre, navigational angle -> mathematical yaw)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from sumo_apf.planner.obstacles import ObstacleArrays
from sumo_apf.sim.bridge import ANGLE, LANE_INDEX, LENGTH, POSITION, SPEED, TYPE, WIDTH, SumoBridge
from sumo_apf.sim.frames import centre_from_front, yaw_rad
from sumo_apf.snapshot import Obstacle


class VehicleRow(NamedTuple):
    """One SUMO vehicle as actors.csv wants it: centre, math yaw, lane index, size."""
    id: str
    x_m: float
    y_m: float
    yaw_rad: float
    speed_mps: float
    lane_index: int
    length_m: float
    width_m: float


class SumoPose(NamedTuple):
    """A vehicle as SUMO holds it: front-bumper centre, math yaw, speed along the heading."""
    x_front_m: float
    y_front_m: float
    yaw_rad: float
    speed_mps: float


@dataclass(frozen=True)
class Sensed:
    """One step's read-out: the other vehicles (the ego excluded) three ways, the ego as SUMO
    holds it (None once it left the network) and, when asked for, the vehicle SUMO's
    car-following model of the ego responds to ("" for none)."""
    vehicles: tuple[VehicleRow, ...]
    obstacles: tuple[Obstacle, ...]
    arrays: ObstacleArrays
    ego: SumoPose | None
    ego_leader: str = ""


def sense(bridge: SumoBridge, ego_leader: bool = False) -> Sensed:
    """Every vehicle within the context range of the ego: centre, math yaw, earth-frame velocity
    along its heading, size, mass and braking deceleration (the vehicle's own where it was placed
    with them, else its vType's)."""
    rows, obstacles, ego = [], [], None
    for vid, d in bridge.context().items():
        x, y = d[POSITION]
        yaw = yaw_rad(d[ANGLE])
        if vid == bridge.ego_id:
            ego = SumoPose(x, y, yaw, d[SPEED])
            continue
        length, speed = d[LENGTH], d[SPEED]
        cx, cy = centre_from_front(x, y, yaw, length)
        row = VehicleRow(vid, cx, cy, yaw, speed, d[LANE_INDEX], length, d[WIDTH])
        mass, decel = bridge.mass_and_decel(vid, d[TYPE])
        rows.append(row)
        obstacles.append(Obstacle(vid, cx, cy, speed * math.cos(yaw), speed * math.sin(yaw),
                                  length, row.width_m, mass, yaw, decel))
    leader = (bridge.ego_leader() or "") if ego_leader else ""
    seen = tuple(obstacles)
    return Sensed(tuple(rows), seen, ObstacleArrays.of(seen), ego, leader)
