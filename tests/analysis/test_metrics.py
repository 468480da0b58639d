"""Safety and comfort measures (sumo_apf.analysis.metrics): TTC, TET, TIT (Minderhoud & Bovy 2001), DRAC,
the leader, density, lane changes, metrics.csv rows."""
import math

import numpy as np
import pytest

from sumo_apf.analysis.metrics import (
    EPISODE_METRICS,
    METRIC_NAMES,
    METRICS_COLUMNS,
    EgoTrack,
    density_veh_per_km,
    drac_series,
    edge_margin_m,
    episode_metrics,
    episode_row,
    error_row,
    impact_speed_mps,
    lane_changes,
    leader,
    max_abs_rate,
    max_decel_mps2,
    tet,
    tit,
    ttc_series,
)
from sumo_apf.footprint import Rect
from sumo_apf.params import VehicleParams
from tests.compiled import assert_compiled_matches_python

INF = math.inf
EGO = (0.0, 0.0, 0.0, 4.5, 1.8)     # x, y, yaw, length, width; lane centre y = 0, width 3.75


def _leader(*rows):
    """leader() of EGO among (x, y, yaw, length, width, speed) rows."""
    *others, speeds = (np.array(c, dtype=float).reshape(-1) for c in zip(*rows))
    return leader(Rect(*EGO), Rect(*others), speeds)


def test_contract_columns():
    assert METRICS_COLUMNS == (
        "scenario", "planner", "seed", "status", "error", "collision", "min_ttc_s", "tet_s",
        "tit_s2", "max_drac_mps2", "min_gap_m", "max_abs_ay_mps2", "max_abs_steer_deg",
        "max_abs_yaw_deg", "max_abs_sideslip_deg", "max_abs_jerk_mps3", "lane_changes",
        "mean_speed_mps", "density_veh_per_km", "ssm_min_ttc_s", "ego_length_m", "ego_width_m",
        "sim_time_s", "wall_time_s", "impact_speed_mps", "max_decel_mps2",
        "max_abs_lat_jerk_mps3", "min_edge_margin_m",
        "min_ttc_rear_s", "min_ttc_2d_s", "min_lat_gap_m", "min_pet_s", "n_events")
    assert METRIC_NAMES == METRICS_COLUMNS[5:]


def test_ttc_is_gap_over_closing_speed_else_infinite():
    # 30 / (20 - 10) = 3; 20 / 10 = 2; equal speeds and opening: inf; no leader (nan): inf
    ttc = ttc_series([30.0, 20.0, 10.0, 5.0, np.nan], 20.0, [10.0, 10.0, 20.0, 25.0, np.nan])
    np.testing.assert_array_equal(ttc, [3.0, 2.0, INF, INF, INF])


def test_tet_and_tit_by_hand():
    # TTC* = 3 s, dt = 0.1 s; exposed steps: 3, 2, 1, 0.5 (inf, 4 are above TTC*, 0 is excluded)
    ttc = np.array([INF, 4.0, 3.0, 2.0, 1.0, 0.5, 0.0, INF])
    assert tet(ttc, 0.1, 3.0) == pytest.approx(0.4)                        # 4 steps x 0.1 s
    assert tit(ttc, 0.1, 3.0) == pytest.approx((0 + 1 + 2 + 2.5) * 0.1)    # 0.55 s^2
    assert tet(np.full(5, INF), 0.1, 3.0) == 0.0 and tit(np.full(5, INF), 0.1, 3.0) == 0.0


def test_drac_by_hand():
    # closing 10 m/s at 20 m: 100 / 40 = 2.5; at 0 m: inf; opening or no leader: 0
    drac = drac_series([20.0, 0.0, 20.0, np.nan], 20.0, [10.0, 10.0, 25.0, np.nan])
    np.testing.assert_array_equal(drac, [2.5, INF, 0.0, 0.0])


def test_leader_same_lane_not_other_lane_not_behind():
    assert _leader(
        (30.0, 0.0, 0.0, 4.5, 1.8, 12.0),     # ahead, same lane: gap 30 - 4.5 = 25.5
        (10.0, 3.75, 0.0, 4.5, 1.8, 15.0),    # nearer, but in the other lane
        (-20.0, 0.0, 0.0, 4.5, 1.8, 30.0),    # same lane, behind
        (60.0, 0.0, 0.0, 4.5, 1.8, 5.0),      # same lane, further ahead
    ) == pytest.approx((25.5, 12.0))


def test_a_vehicle_straddling_the_lanes_leads():
    assert _leader(
        (30.0, 0.0, 0.0, 4.5, 1.8, 12.0),
        (20.0, 1.6, 0.0, 4.5, 1.8, 8.0),      # its right side at 0.7 < the ego's left side 0.9
        (15.0, 1.85, 0.0, 4.5, 1.8, 8.0),     # right side at 0.95: clear of the ego's 0.9
    ) == pytest.approx((20.0 - 4.5, 8.0))


def test_leader_uses_the_rotated_footprint_and_the_speed_along_the_road():
    # crossing at 90 deg, centre 3 m to the left: its Y extent [0.75, 5.25] meets the ego's
    # [-0.9, 0.9]; its half extent along X is 0.9: gap 20 - 0.9 - 2.25; its X speed is 0
    gap, v = _leader((20.0, 3.0, math.pi / 2, 4.5, 1.8, 10.0))
    assert gap == pytest.approx(16.85) and v == pytest.approx(0.0, abs=1e-12)
    # heading 0.1 rad: the component along X, 10 cos(0.1)
    assert _leader((20.0, 0.0, 0.1, 4.5, 1.8, 10.0))[1] == pytest.approx(10.0 * math.cos(0.1))


def test_overlapping_leader_has_zero_gap_and_no_leader_is_nan():
    assert _leader((3.0, 0.0, 0.0, 4.5, 1.8, 10.0)) == (0.0, 10.0)
    assert all(math.isnan(v) for v in _leader((-30.0, 0.0, 0.0, 4.5, 1.8, 10.0)))
    assert all(math.isnan(v) for v in leader(Rect(*EGO), Rect(*(np.empty(0),) * 5), np.empty(0)))


def test_leader_kernel_matches_plain_python():
    from sumo_apf.analysis.metrics import _leader as kernel

    rng = np.random.default_rng(3)
    n = 40
    others = (rng.uniform(-30, 60, n), rng.choice([-3.75, 0.0, 0.5, 3.75], n),
              rng.uniform(-0.3, 0.3, n), rng.uniform(4.0, 12.0, n), rng.uniform(1.6, 2.5, n),
              rng.uniform(0.0, 30.0, n))
    gap, speed = assert_compiled_matches_python(kernel, *EGO, *others)
    ahead = (others[0] > 0.0) & (np.abs(others[1]) < 1.0)
    assert 0.0 <= gap < np.min(others[0][ahead]) and 0.0 <= speed <= 30.0
    # ties on the gap (both overlapping: 0) go to the nearer centre
    tied = (np.array([3.0, 2.0]), np.zeros(2), np.zeros(2), np.full(2, 4.5), np.full(2, 1.8),
            np.array([7.0, 9.0]))
    assert assert_compiled_matches_python(kernel, *EGO, *tied) == (0.0, 9.0)
    empty = (np.empty(0),) * 6
    assert all(math.isnan(v) for v in assert_compiled_matches_python(kernel, *EGO, *empty))


def test_density_and_lane_changes():
    # mean 11 vehicles on 1 km of 2 lanes: 5.5 veh/km/lane
    assert density_veh_per_km([10, 10, 12, 12, 11], 1000.0, 2) == pytest.approx(5.5)
    with pytest.raises(ValueError):
        density_veh_per_km([1], 0.0, 2)
    assert lane_changes([0, 0, 1, 1, 1, 0, 0]) == 2          # out and back
    assert lane_changes([1]) == 0


def _track(**over):
    n = 5
    base = dict(
        time_s=np.arange(n) * 0.1, x_m=np.arange(n) * 2.0, y_m=np.zeros(n), yaw_rad=np.zeros(n),
        speed_mps=np.full(n, 20.0), ay_mps2=[0.0, 1.0, -2.0, 0.5, 0.0],
        steer_rad=[0.0, 0.01, -0.02, 0.0, 0.0], sideslip_rad=np.zeros(n),
        jerk_mps3=[np.nan, 3.0, -4.0, 1.0, 0.0], lane_index=[0, 0, 1, 1, 0],
        min_gap_m=[40.0, 25.0, 15.0, 8.0, INF], collided=np.zeros(n, bool),
        leader_gap_m=[50.0, 30.0, 20.0, 10.0, np.nan],
        leader_speed_mps=[10.0, 10.0, 10.0, 15.0, np.nan],
        n_vehicles=[10, 10, 12, 12, 11], ssm_min_ttc_s=None)
    base.update(over)
    return EgoTrack(**base)


def test_episode_metrics_by_hand():
    m = episode_metrics(_track(), dt_s=0.1, ttc_threshold_s=3.0, road_length_m=1000.0, n_lanes=2)
    assert tuple(m) == EPISODE_METRICS
    # closing speeds 10, 10, 10, 5 -> TTC 5, 3, 2, 2, inf
    assert m["min_ttc_s"] == pytest.approx(2.0)
    assert m["tet_s"] == pytest.approx(0.3)                      # TTC 3, 2, 2
    assert m["tit_s2"] == pytest.approx((0.0 + 1.0 + 1.0) * 0.1)
    assert m["max_drac_mps2"] == pytest.approx(100.0 / 40.0)     # 10^2 / (2 * 20)
    assert m["min_gap_m"] == 8.0
    assert m["collision"] == 0
    assert m["max_abs_ay_mps2"] == 2.0
    assert m["max_abs_steer_deg"] == pytest.approx(math.degrees(0.02))
    assert m["max_abs_jerk_mps3"] == 4.0                          # the nan first step ignored
    assert m["lane_changes"] == 2
    assert m["mean_speed_mps"] == 20.0
    assert m["density_veh_per_km"] == pytest.approx(5.5)
    assert m["ssm_min_ttc_s"] is None


def test_episode_metrics_never_closing_collision_and_wrapped_yaw():
    n = 5
    m = episode_metrics(_track(leader_gap_m=np.full(n, np.nan), leader_speed_mps=np.full(n, np.nan),
                               collided=[False, False, True, False, False],
                               yaw_rad=[0.0, 0.05, 2 * math.pi - 0.1, 0.0, 0.0],
                               ssm_min_ttc_s=2.5),
                        dt_s=0.1, ttc_threshold_s=3.0, road_length_m=1000.0, n_lanes=2)
    assert m["min_ttc_s"] == INF and m["tet_s"] == 0.0 and m["max_drac_mps2"] == 0.0
    assert m["collision"] == 1
    assert m["max_abs_yaw_deg"] == pytest.approx(math.degrees(0.1))  # 2 pi - 0.1 is -0.1
    assert m["ssm_min_ttc_s"] == 2.5


def test_episode_metrics_uses_the_ego_speed_along_the_road():
    # heading 0.2 rad, sideslip -0.2 rad: the CG moves straight along X at full speed
    n = 5
    m = episode_metrics(_track(yaw_rad=np.full(n, 0.2), sideslip_rad=np.full(n, -0.2)),
                        dt_s=0.1, ttc_threshold_s=3.0, road_length_m=1000.0, n_lanes=2)
    assert m["min_ttc_s"] == pytest.approx(2.0)
    m = episode_metrics(_track(yaw_rad=np.full(n, 0.2)), dt_s=0.1, ttc_threshold_s=3.0,
                        road_length_m=1000.0, n_lanes=2)
    # along X the ego makes 20 cos 0.2 = 19.6 m/s: TTC 20 / 9.6 at step 2, 10 / 4.6 at step 3
    assert m["min_ttc_s"] == pytest.approx(20.0 / (20.0 * math.cos(0.2) - 10.0))


def test_track_validation():
    with pytest.raises(ValueError, match="different lengths"):
        _track(x_m=np.zeros(4))
    with pytest.raises(ValueError, match="no steps"):
        episode_metrics(EgoTrack(*(np.empty(0),) * 15), 0.1, 3.0, 1000.0, 2)


def test_rows():
    m = episode_metrics(_track(collided=[False, True, False, False, False]), 0.1, 3.0, 1000.0, 2)
    row = episode_row("s1", "improved_apf", 3, m, VehicleParams(length_m=4.5, width_m=1.8), 0.5, 0.01)
    assert tuple(row) == METRICS_COLUMNS
    assert (row["ego_length_m"], row["ego_width_m"]) == (4.5, 1.8)
    assert row["status"] == "collision" and row["error"] is None and row["collision"] == 1
    reason = "Traceback (most recent call last):\n  File x\nValueError: " + "boom " * 100
    row = error_row("s1", "sumo", 4, reason)
    assert tuple(row) == METRICS_COLUMNS
    assert row["status"] == "error" and row["seed"] == 4
    assert "\n" not in row["error"] and len(row["error"]) <= 300
    assert row["error"].startswith("Traceback (most recent call last): File x ValueError: boom")
    assert all(row[k] is None for k in METRIC_NAMES)
    assert error_row("s", "p", 0, KeyError("lane"))["error"] == "KeyError: 'lane'"


def test_edge_margin_by_hand():
    # road [-3.75, 3.75]; a 4.5 x 1.8 car: centred 3.75 - 0.9; across the road 3.75 - 2.25;
    # at y = 3.5 it sticks out of the left edge by 0.65 m
    got = edge_margin_m([0.0, 0.0, 3.5, -3.0], [0.0, math.pi / 2, 0.0, 0.0], 4.5, 1.8, -3.75, 3.75)
    assert got == pytest.approx([2.85, 1.5, -0.65, -0.15])


def test_impact_speed_decel_and_lateral_jerk_by_hand():
    nan = math.nan
    assert impact_speed_mps([0, 0, 1, 1], [nan, nan, 5.0, 3.0]) == 5.0   # the first contact
    assert math.isnan(impact_speed_mps([0, 0], [nan, nan]))
    assert max_decel_mps2([0.0, -2.0, -7.5, 1.0]) == 7.5
    assert max_decel_mps2([0.0, 0.5]) == 0.0
    assert max_abs_rate([0.0, 0.5, -0.5], [0.0, 0.1, 0.2]) == pytest.approx(10.0)


def test_lane_keeping_deviation_after_a_lane_change_settles():
    from sumo_apf.analysis.lane_keeping import lane_keeping_deviation_m

    traj = {"time_s": [0.0, 0.5, 1.0, 1.5, 2.0, 2.5], "mode": ["LK", "LC", "LC", "LK", "LK", "LK"],
            "lane_index": [0, 0, 1, 1, 1, 1], "d_m": [0.1, 1.0, 2.5, 3.0, 3.3, 3.4]}
    dev = lane_keeping_deviation_m(traj, 3.5, settle_s=1.0)
    # t = 0 (no LC yet) counts; the LC's last step is t = 1.0: at t = 1.5 only 0.5 s have passed,
    # at t = 2.0 and 2.5 it has settled: |3.3 - 3.5| and |3.4 - 3.5|
    np.testing.assert_allclose(dev, [0.1, np.nan, np.nan, np.nan, 0.2, 0.1])
