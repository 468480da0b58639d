"""The whole stack without SUMO: improved APF planner -> lateral MPC + fuzzy-PID -> 3-DOF bicycle
model, the others at constant velocity. It reproduces the paper's three scenarios qualitatively:
S1 changes lane and returns, S2 follows OB at 36 km/h in its lane, S3 waits, then changes lane."""
from dataclasses import replace

import numpy as np
import pytest

from sumo_apf.control.fuzzy_pid import FuzzyPid
from sumo_apf.control.lateral_mpc import LateralMpc
from sumo_apf.params import Params
from sumo_apf.planner.improved_apf import ImprovedApfPlanner
from sumo_apf.snapshot import Obstacle, Road, Snapshot
from sumo_apf.vehicle.dynamics import BicycleModel
from sumo_apf.vehicle.state import EgoState

DT_S = 0.05
ROAD = Road()


def car(id_: str, x_m: float, lane: int, speed_mps: float) -> Obstacle:
    return Obstacle(id_, x_m, ROAD.lane_centre_m(lane), speed_mps, 0.0, 4.5, 1.8, 1270.0)


SCENARIOS = {
    "S1": (car("OB", 50.0, 0, 10.0),),
    "S2": (car("OB", 50.0, 0, 10.0), car("F", 10.0, 1, 10.0)),  # as scenario2.toml
    "S3": (car("OB", 50.0, 0, 10.0), car("F", 20.0, 1, 18.0)),
}


def closed_loop(others, duration_s: float):
    params = Params()
    planner, mpc, pid = ImprovedApfPlanner(params, DT_S), LateralMpc(params, DT_S), FuzzyPid(params, DT_S)
    model = BicycleModel(params.vehicle)
    ego = EgoState(0.0, ROAD.lane_centre_m(0), 0.0, 20.0)
    rows = []
    for k in range(int(round(duration_s / DT_S))):
        t = k * DT_S
        now = tuple(replace(o, x_m=o.x_m + o.vx_mps * t) for o in others)
        plan = planner.plan(Snapshot(t, ego, now, ROAD, 20.0, 0))
        steer, _ = mpc.update(ego, plan)
        accel, _ = pid.update(ego.vx_mps, plan.target_speed_mps)
        rows.append((t, ego.x_m, ego.y_m, ego.vx_mps, steer, model.accelerations(ego, steer)[1],
                     plan.mode == "LC", now[0].x_m))
        ego = model.step(ego, steer, accel, DT_S)
    return np.array(rows, dtype=float).T


@pytest.mark.parametrize("name", ["S1", "S3"])
def test_lane_change_and_return(name):
    t, x, y, v, steer, ay, lc, ob_x = closed_loop(SCENARIOS[name], 18.0)
    left = y > 0.0
    assert left.any() and not left[-1]  # went to the left lane and came back
    assert abs(y[-1] - ROAD.lane_centre_m(0)) < 0.3
    first = np.argmax(left)
    assert x[first] < ob_x[first]  # in the left lane before reaching OB
    alongside = np.abs(ob_x - x) < 4.5
    assert not np.any(alongside & ~left)  # never alongside OB in its lane
    assert np.max(np.abs(ay)) < 0.4 * 9.81 and np.max(np.abs(np.degrees(steer))) < 5.0
    if name == "S3":
        assert t[np.argmax(lc > 0)] > 0.5 and v[: np.argmax(lc > 0) + 1].min() < 19.5  # it waited


def test_s2_follows_ob_without_steering():
    t, x, y, v, steer, ay, lc, ob_x = closed_loop(SCENARIOS["S2"], 20.0)
    assert np.all(np.abs(y - ROAD.lane_centre_m(0)) < 0.2) and not lc.any()
    assert abs(v[-1] - 10.0) < 0.5
    assert np.all(ob_x - x > 4.5)  # never reaches OB
    assert np.max(np.abs(np.degrees(steer))) < 0.5
