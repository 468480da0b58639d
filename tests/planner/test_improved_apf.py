"""The improved APF planner: the paper's Scenarios 1-3 in the idealised loop (ego at 72 km/h, OB 50 m
ahead in the same lane at 36 km/h; dt = 0.05 s, N_p = 25), the Plan contract and robustness."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from kinematic_loop import DT_S, LANE0_Y_M, ROAD, SCENARIO_1, SCENARIO_2, SCENARIO_3, Trace, car, run

from sumo_apf.footprint import Rect, distance
from sumo_apf.params import Params, build_params
from sumo_apf.planner.improved_apf import ImprovedApfPlanner, urgent_heading_rad
from sumo_apf.planner.path import PathLimits
from sumo_apf.planner.plan import LC, LK
from sumo_apf.snapshot import Obstacle, Snapshot
from sumo_apf.vehicle.state import EgoState

P = Params()
S_R_OB = 20.1408   # eq (3) braking branch for OB (10 m/s) behind the ego
S_F_F = 21.0       # eq (6), Scenario 3's F


def min_gap_m(trace: Trace, others: tuple[Obstacle, ...]) -> float:
    """Smallest footprint distance between the ego and the others over the run."""
    ys = np.array([o.y_m for o in others])
    return min(float(distance(Rect(x, y, yaw, 4.5, 1.8), Rect(ox, ys, 0.0, 4.5, 1.8)).min())
               for x, y, yaw, ox in zip(trace.x_m, trace.y_m, trace.yaw_rad, trace.others_x_m))


def lane_changes(trace: Trace) -> list[tuple[int, int]]:
    """(step, target lane) where an LC starts."""
    return [(k, int(trace.target_lane[k])) for k in range(len(trace.mode))
            if trace.mode[k] == LC and (k == 0 or trace.mode[k - 1] != LC)]


@pytest.fixture(scope="module")
def s1() -> Trace:
    return run(ImprovedApfPlanner(P, DT_S), P, SCENARIO_1, 14.0)


@pytest.fixture(scope="module")
def s2() -> Trace:
    return run(ImprovedApfPlanner(P, DT_S), P, SCENARIO_2, 14.0)


@pytest.fixture(scope="module")
def s3() -> Trace:
    return run(ImprovedApfPlanner(P, DT_S), P, SCENARIO_3, 16.0)


def test_scenario1_changes_lane_30_to_40_m_before_ob_and_returns(s1):
    (start, lane), (back, home) = lane_changes(s1)
    assert (lane, home) == (1, 0)
    # paper: ~35 m; the longitudinal guard makes the decision due at RSS's d_min, 36.4 m bumper to
    # bumper at 20 and 10 m/s (40.5 m from OB's centre to the ego's CG), where d <= r comes later
    assert 30.0 <= s1.others_x_m[start, 0] - s1.x_m[start] <= 41.0
    assert s1.x_m[back] - s1.others_x_m[back, 0] > S_R_OB              # OB behind by its S_r
    assert s1.mode[-1] == LK and s1.target_lane[-1] == 0 and abs(s1.y_m[-1] - LANE0_Y_M) < 0.3
    assert min_gap_m(s1, SCENARIO_1) > 0.5


def test_scenario1_keeps_speed_and_a_smooth_moderate_path(s1):
    assert s1.speed_mps.min() == pytest.approx(20.0)                   # free lane change: no braking
    assert np.degrees(np.abs(s1.yaw_rad)).max() <= 6.0                 # paper: |yaw| <= 6 deg
    vy = np.diff(s1.y_m) / DT_S
    assert np.abs(np.diff(vy) / DT_S).max() <= PathLimits.of(P).ay_max_mps2 + 1e-6  # paper: <= 0.2 g
    assert s1.y_m.max() + 0.9 <= ROAD.y_left_m


def test_scenario2_follows_ob_at_its_speed_and_never_leaves_its_lane(s2):
    assert set(s2.mode) == {LK} and np.all(s2.target_lane == 0)
    assert np.all(s2.y_m + 0.9 <= 0.0)                                 # footprint stays in lane 0
    assert s2.speed_mps[-1] == pytest.approx(10.0, abs=0.1)
    assert np.all(np.diff(s2.target_mps[:60]) <= 1e-9)                 # the IDM reference settles
    assert np.abs(np.diff(np.diff(s2.target_mps)) / DT_S ** 2).max() <= 2.5 + 1e-6  # ISO jerk
    gap = s2.others_x_m[:, 0] - s2.x_m
    assert np.ptp(gap[-60:]) < 0.5 and gap[-1] > 20.0                  # settling to a steady gap
    assert np.all(s2.x_m - s2.others_x_m[:, 1] < S_R_OB)               # E-F always < S_r


def test_scenario3_waits_then_changes_lane_then_returns(s3):
    (start, lane), (back, home) = lane_changes(s3)
    assert (lane, home) == (1, 0)
    assert s3.t_s[start] > 0.5 and np.all(np.diff(s3.target_mps[:start]) <= 1e-9)  # slows behind OB
    gap_f = s3.others_x_m[:, 1] - s3.x_m
    assert gap_f[0] < S_F_F < gap_f[start] and gap_f[start - 1] <= S_F_F     # changes once E-F > S_f
    assert s3.x_m[back] - s3.others_x_m[back, 0] > S_R_OB
    assert s3.mode[-1] == LK and s3.target_lane[-1] == 0
    assert min_gap_m(s3, SCENARIO_3) > 0.5


def test_plan_contract():
    snap = Snapshot(0.0, EgoState(0.0, LANE0_Y_M, 0.0, 20.0), SCENARIO_3, ROAD, 20.0, 0)
    plan = ImprovedApfPlanner(P, DT_S).plan(snap)
    assert plan.x_m.shape == plan.y_m.shape == plan.yaw_rad.shape == (P.mpc.n_p + 1,)
    assert (plan.x_m[0], plan.y_m[0], plan.yaw_rad[0]) == (0.0, LANE0_Y_M, 0.0)
    assert plan.mode in (LK, LC) and plan.target_lane in (0, 1)
    numbers = plan.debug.numbers()  # SCENARIO_3: OB ahead in range, F in the left lane
    assert all(math.isfinite(numbers[k]) for k in ("f_road_y_n", "f_rep_x_n", "f_att_x_n", "f_y_n",
                                                   "leader_range_m", "s_brake_m", "s_steer_m"))
    assert numbers["f_y_n"] == pytest.approx(numbers["f_att_y_n"] + numbers["f_rep_y_n"] + numbers["f_road_y_n"])
    longer = ImprovedApfPlanner(build_params({"mpc.n_p": 40}), DT_S).plan(snap)
    assert longer.x_m.shape == (41,)


def test_deterministic_and_reset_forgets_the_mode():
    planner = ImprovedApfPlanner(P, DT_S)
    a, b = run(planner, P, SCENARIO_1, 3.0), run(ImprovedApfPlanner(P, DT_S), P, SCENARIO_1, 3.0)
    assert np.array_equal(a.y_m, b.y_m) and a.mode == b.mode and a.mode[-1] == LC
    snap = Snapshot(0.0, EgoState(0.0, LANE0_Y_M, 0.0, 20.0), (), ROAD, 20.0, 0)
    planner.reset()
    assert planner.plan(snap).mode == LK


def test_speed_cap_for_a_vehicle_the_footprint_would_touch():
    # a slower car cut in 8 m ahead (bumper gap 3.5 m): the lane change is feasible, but the ego's
    # footprint along the planned path still meets it (at the comfort heading bound), so the target
    # speed is capped at its speed
    cut_in = car("C", 8.0, 0, 17.0)
    snap = Snapshot(0.0, EgoState(0.0, LANE0_Y_M, 0.0, 20.0), (cut_in,), ROAD, 20.0, 0)
    paper = build_params({"speed.acc_enabled": 0, "apf.path_heading_urgent_deg": 0.0})
    plan = ImprovedApfPlanner(paper, DT_S).plan(snap)
    assert plan.mode == LC and plan.target_speed_mps == 17.0 and plan.debug.speed_cap_mps == 17.0
    # with the longitudinal layers: the comfort brake, its first step jerk-limited (2.5 m/s^3)
    no_guard = build_params({"speed.rss_guard": 0, "apf.path_heading_urgent_deg": 0.0})
    plan = ImprovedApfPlanner(no_guard, DT_S).plan(snap)
    assert plan.debug.speed is not None
    assert plan.debug.speed.a_ref_mps2 == pytest.approx(-2.5 * DT_S) and plan.target_speed_mps < 20.0
    assert not plan.debug.speed.emergency  # 3.5 m > 3 * 0.4 + 9 / 10.94 + 1 = 3.02 m
    # within the guard (RSS's d_min: 8 + (400 - 289) / 10.94 + 1 = 19.1 m > 3.5 m): at once at the
    # ACC's 3 m/s^2, not yet the emergency brake (the car does not brake)
    plan = ImprovedApfPlanner(P, DT_S).plan(snap)
    assert plan.debug.speed is not None
    assert plan.debug.speed.a_ref_mps2 == pytest.approx(-3.0) and not plan.debug.speed.emergency


SPEED = st.floats(-5.0, 45.0)
OBSTACLE = st.builds(lambda x, y, vx, vy: Obstacle("o", x, y, vx, vy, 4.5, 1.8, 1270.0),
                     st.floats(-60.0, 60.0), st.floats(-5.0, 5.0), SPEED, st.floats(-3.0, 3.0))


@settings(max_examples=150, deadline=None)
@given(st.floats(-4.0, 4.0), st.floats(-0.3, 0.3), st.floats(0.0, 40.0), st.floats(-2.0, 2.0),
       st.lists(OBSTACLE, max_size=6), st.booleans(), st.integers(0, 1))
def test_finite_plan_for_any_finite_snapshot(y, yaw, speed, vy, obstacles, with_twin, home):
    ego = EgoState(0.0, y, yaw, speed, vy)
    if with_twin:  # an obstacle on the ego's centre at the ego's speed: d = 0, |v| = 0
        vx_e, vy_e = ego.earth_velocity
        obstacles = [*obstacles, Obstacle("twin", 0.0, y, vx_e, vy_e, 4.5, 1.8, 1270.0)]
    planner = ImprovedApfPlanner(P, DT_S)
    for t in (0.0, DT_S):
        plan = planner.plan(Snapshot(t, ego, tuple(obstacles), ROAD, 20.0, home))
        assert np.all(np.isfinite(plan.x_m)) and np.all(np.isfinite(plan.y_m))
        assert np.all(np.isfinite(plan.yaw_rad)) and plan.x_m.shape == (P.mpc.n_p + 1,)
        assert math.isfinite(plan.target_speed_mps) and 0.0 <= plan.target_speed_mps <= 20.0
        assert all(not math.isinf(v) for v in plan.debug.numbers().values())


def test_an_urgent_lane_change_raises_the_heading_bound_to_its_peak_lateral_speed():
    comfort, cap = math.radians(5.0), math.radians(15.0)
    # a_y = 0.3 g over the 3.75 m lane: peak lateral speed sqrt(2.94 * 3.75) = 3.32 m/s
    assert urgent_heading_rad(2.942 * 3.75, 30.0, comfort, cap) == pytest.approx(math.asin(3.3216 / 30.0), rel=1e-3)
    assert urgent_heading_rad(2.942 * 3.75, 12.66, comfort, cap) == cap        # 15.2 deg: capped
    assert urgent_heading_rad(0.1 * 3.75, 30.0, comfort, cap) == comfort        # below the comfort bound
    assert urgent_heading_rad(2.942 * 3.75, 12.66, comfort, comfort) == comfort  # switched off
