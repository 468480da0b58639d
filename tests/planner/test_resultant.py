"""The improved resultant's obstacle terms (8), (17), (22), (23), (28) at the ego, and the field
(32) the roll-out uses, against hand values of the paper's Scenario 1 (ego 20 m/s, OB 10 m/s)."""
import math

import numpy as np
import pytest

from sumo_apf.params import Params
from sumo_apf.planner.obstacles import ObstacleArrays
from sumo_apf.planner.resultant import ImprovedField, ObstacleModel, obstacle_terms, path_forces
from sumo_apf.planner.road_field import road_force_y
from sumo_apf.snapshot import Obstacle, Road

P = Params()
MODEL = ObstacleModel(P)
ROAD = Road()
S_BRAKE = 400 / 10.94 + 10 - 100 / 10.94           # eq (8): 37.42 m
RHO0_10 = 2.91 * (1 + 1.0998e-3 * 100) / math.radians(25.0)
T_10 = 1.18e-8 * 1270 * 1.8 * math.exp(10.0)        # eq (23) at |v| = 10 m/s


def at_ego(obstacles, s_steer=0.0, ego_vx=20.0):
    obs = ObstacleArrays.of(tuple(obstacles))
    return MODEL.terms(obs, s_steer, [0.0], [-1.875], [ego_vx], [0.0], [0.0])


def ob(x_m, vx_mps=10.0, y_m=-1.875):
    return Obstacle("OB", x_m, y_m, vx_mps, 0.0, 4.5, 1.8, 1270.0)


def test_scenario1_beyond_the_threshold_the_range_is_s_brake_and_no_force():
    t = at_ego([ob(50.0)])
    assert t.s_brake_m[0, 0] == pytest.approx(S_BRAKE) and t.r_m[0, 0] == pytest.approx(S_BRAKE)
    assert (t.threat[0, 0], t.fx_n[0, 0], t.fy_n[0, 0]) == (0.0, 0.0, 0.0)


def test_scenario1_within_the_threshold_zone_one_range_threat_and_repulsion():
    t = at_ego([ob(37.0)])
    r = S_BRAKE + 1.6 * RHO0_10                                           # eq (19): 49.27 m
    assert t.r_m[0, 0] == pytest.approx(r, rel=1e-4)
    assert t.threat[0, 0] == pytest.approx(T_10)
    # eq (28) straight in: |v| T_l (1/d - 1/r) (k_rp + k_rv) backwards
    assert t.fx_n[0, 0] == pytest.approx(-10 * T_10 * (1 / 37 - 1 / r) * 22, rel=1e-4)
    assert t.fy_n[0, 0] == pytest.approx(0.0, abs=1e-12)


def test_a_faster_vehicle_behind_is_the_follower_of_eq8():
    # R 30 m behind at 30 m/s: S_brake = 30^2 / (2 a_br) + 10 - 20^2 / (2 a_be) = 55.7 m
    t = at_ego([ob(-30.0, vx_mps=30.0)])
    assert t.s_brake_m[0, 0] == pytest.approx(900 / 10.94 + 10 - 400 / 10.94)
    assert t.fx_n[0, 0] > 0.0  # pushed forward, away from the closing rear vehicle


def test_terms_broadcast_over_points_and_obstacles_and_predict_at_constant_velocity():
    obs = ObstacleArrays.of((ob(37.0), ob(60.0, y_m=1.875)))
    t = MODEL.terms(obs, 0.0, np.zeros(3), np.full(3, -1.875), np.full(3, 20.0), np.zeros(3),
                       np.array([0.0, 1.0, 2.0]))
    assert t.d_m.shape == (3, 2)
    assert t.d_m[:, 0] == pytest.approx([37.0, 47.0, 57.0])  # OB moves on at 10 m/s, the ego held still


def test_field_local_part_is_road_plus_attraction():
    field = ImprovedField(MODEL, ROAD, ObstacleArrays.of(()), 1.875, 20.0, 0.0, (0.0, -1.875, 20.0, 0.0))
    fx, fy = field.local.force(10.0, -1.875, 0.0)
    assert (fx, fy) == pytest.approx((8 * 40.0, 8 * 3.75 + road_force_y(-1.875, ROAD, P.apf)))
    fx_in, _ = field.local.force(10.0, -1.875, 10.0)  # eq (31) inside a range, |v| = 10 m/s
    assert fx_in == pytest.approx(8.5 * 40.0)
    zero = field.obstacle_force(np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4), np.arange(4.0))
    assert all(np.array_equal(z, np.zeros(4)) for z in zero)


def test_the_terms_now_are_those_of_the_ego_alone_whether_or_not_a_path_was_evaluated():
    obs = ObstacleArrays.of((ob(37.0), ob(-12.0, y_m=1.875), ob(8.0, y_m=1.875)))
    ego_now = (0.0, -1.5, 20.0, 0.4)
    alone = MODEL.terms(obs, 12.0, [0.0], [-1.5], [20.0], [0.4], [0.0])
    field = ImprovedField(MODEL, ROAD, obs, 1.875, 20.0, 12.0, ego_now)
    t = np.arange(4) * 0.05
    field.obstacle_force(20.0 * t, np.full(4, -1.5), np.full(4, 20.0), np.zeros(4), t)
    with_path = field.terms_now
    lazily = ImprovedField(MODEL, ROAD, obs, 1.875, 20.0, 12.0, ego_now).terms_now
    for name in ("d_m", "v_rel_mps", "s_brake_m", "r_m", "threat", "fx_n", "fy_n"):
        assert np.array_equal(getattr(with_path, name), getattr(alone, name)), name
        assert np.array_equal(getattr(lazily, name), getattr(alone, name)), name
    for j in range(obs.n):  # the decision's leader alone: the same d and r
        assert MODEL.range_now(obs, j, 12.0, *ego_now) == (alone.d_m[0, j], alone.r_m[0, j])


def grid_inputs(seed):
    rng = np.random.default_rng(seed)
    points = [np.ascontiguousarray(a) for a in (rng.uniform(0, 30, 6), rng.uniform(-3, 3, 6), rng.uniform(0, 30, 6),
                                                rng.uniform(-1, 1, 6), np.arange(6) * 0.05)]
    cars = [np.ascontiguousarray(a) for a in (rng.uniform(-60, 90, 5), rng.uniform(-3, 3, 5), rng.uniform(0, 35, 5),
                                              rng.uniform(-1, 1, 5), np.full(5, 1270.0), np.full(5, 1.8))]
    return (*points, *cars, 12.0, MODEL.constants)


def test_obstacle_terms_kernel_equals_its_plain_python():
    args = grid_inputs(3)
    compiled = obstacle_terms(*args)
    assert compiled[5].any()   # some repulsion acts
    for c, p in zip(compiled, obstacle_terms.py_func(*args)):
        assert c == pytest.approx(p, rel=1e-12, abs=1e-12)


def test_path_forces_are_the_terms_summed_per_point_and_the_largest_speed_in_range():
    args = grid_inputs(4)
    d, v, _, r, _, fx, fy = obstacle_terms(*args)
    sums = path_forces(*args)
    assert sums[0] == pytest.approx(fx.sum(axis=1), rel=1e-13) and sums[1] == pytest.approx(fy.sum(axis=1), rel=1e-13)
    assert np.array_equal(sums[2], np.where(d < r, v, 0.0).max(axis=1))    # |v| of eq (31)
    for c, p in zip(sums, path_forces.py_func(*args)):
        assert c == pytest.approx(p, rel=1e-12, abs=1e-12)
