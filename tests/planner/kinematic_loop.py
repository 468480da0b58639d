"""Idealised closed loop for planner tests (no SUMO, no MPC): the ego moves kinematically along each
plan at its speed, which follows the target speed through a first-order lag (the vehicle's
``drive_lag_s``) bounded by its acceleration / braking limits; the others drive at constant velocity.
The paper's scenarios 1-3 are built here (ego at 72 km/h in lane 0, OB 50 m ahead at 36 km/h)."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sumo_apf.params import Params
from sumo_apf.planner.plan import PlanDebug
from sumo_apf.snapshot import Obstacle, Road, Snapshot
from sumo_apf.vehicle.state import EgoState

DT_S = 0.05
ROAD = Road()
LANE0_Y_M, LANE1_Y_M = ROAD.lane_centre_m(0), ROAD.lane_centre_m(1)
EGO_SPEED_MPS = 20.0  # 72 km/h


def car(id_: str, x_m: float, lane: int, speed_mps: float) -> Obstacle:
    """A C-class car on a lane centre at constant speed."""
    return Obstacle(id_, x_m, ROAD.lane_centre_m(lane), speed_mps, 0.0, 4.5, 1.8, 1270.0)


SCENARIO_1 = (car("OB", 50.0, 0, 10.0),)
SCENARIO_2 = (car("OB", 50.0, 0, 10.0), car("F", 10.0, 1, 10.0))  # as scenario2.toml
SCENARIO_3 = (car("OB", 50.0, 0, 10.0), car("F", 20.0, 1, 18.0))


@dataclass(frozen=True)
class Trace:
    """Per step: time, the ego's pose and speed, the plan's target speed, mode, lane and debug, and
    the others' X (columns in the scenario's order)."""
    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    yaw_rad: np.ndarray
    speed_mps: np.ndarray
    target_mps: np.ndarray
    mode: list[str]
    target_lane: np.ndarray
    others_x_m: np.ndarray
    debug: list[PlanDebug]


def _along(xs: np.ndarray, ys: np.ndarray, yaws: np.ndarray, s_m: float) -> tuple[float, float, float]:
    """The point at arc length s along a polyline (extrapolated along its last heading)."""
    seg = np.hypot(np.diff(xs), np.diff(ys))
    cum = np.concatenate(([0.0], np.cumsum(seg)))
    if s_m >= cum[-1]:
        extra = s_m - cum[-1]
        return xs[-1] + extra * np.cos(yaws[-1]), ys[-1] + extra * np.sin(yaws[-1]), yaws[-1]
    return (float(np.interp(s_m, cum, xs)), float(np.interp(s_m, cum, ys)),
            float(np.interp(s_m, cum, yaws)))


def run(planner, params: Params, others: tuple[Obstacle, ...], duration_s: float,
        ego_speed_mps: float = EGO_SPEED_MPS, home_lane: int = 0) -> Trace:
    """Run the planner in the idealised loop from the ego at x = 0 on the home lane's centre."""
    v = params.vehicle
    ego = EgoState(0.0, ROAD.lane_centre_m(home_lane), 0.0, ego_speed_mps)
    rows, debug, mode, others_x = [], [], [], []
    planner.reset()
    for k in range(int(round(duration_s / DT_S))):
        t = k * DT_S
        now = tuple(replace(o, x_m=o.x_m + o.vx_mps * t, y_m=o.y_m + o.vy_mps * t) for o in others)
        plan = planner.plan(Snapshot(t, ego, now, ROAD, ego_speed_mps, home_lane))
        rows.append((t, ego.x_m, ego.y_m, ego.yaw_rad, ego.vx_mps, plan.target_speed_mps, plan.target_lane))
        debug.append(plan.debug)
        mode.append(plan.mode)
        others_x.append([o.x_m for o in now])
        accel = np.clip((plan.target_speed_mps - ego.vx_mps) / v.drive_lag_s, -v.brake_max_mps2,
                        v.accel_max_mps2)
        speed = max(ego.vx_mps + accel * DT_S, 0.0)
        x, y, yaw = _along(plan.x_m, plan.y_m, plan.yaw_rad, 0.5 * (ego.vx_mps + speed) * DT_S)
        ego = EgoState(x, y, yaw, speed)
    a = np.array(rows)
    return Trace(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4], a[:, 5], mode, a[:, 6].astype(int),
                 np.array(others_x).reshape(len(rows), len(others)), debug)
