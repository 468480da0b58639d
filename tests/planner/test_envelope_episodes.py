"""The improved APF's avoidance envelope in real SUMO episodes: what braking or a free lane can
avoid is avoided (a stationary or slow car ahead, a far car in the free lane), ordinary following
stays within ISO 15622's comfort limits, and the ego keeps a margin to the road's edge."""
from pathlib import Path

import numpy as np
import pytest

from sumo_apf.io.scenario import load_scenario
from sumo_apf.sim.episode import simulate

SCENARIOS = Path(__file__).resolve().parents[2] / "experiments" / "scenarios"
LANE_W_M, N_LANES, EGO_L_M, EGO_W_M = 3.75, 2, 4.5, 1.8


def run(name: str, overrides=None, seed: int = 0):
    return simulate(load_scenario(SCENARIOS / f"{name}.toml", overrides), seed)


def edge_margin_m(t) -> float:
    """The smallest distance of the ego's footprint to the road's outer edges (y = +-3.75 m)."""
    yaw = np.radians(t["yaw_deg"])
    half_y = 0.5 * (EGO_L_M * np.abs(np.sin(yaw)) + EGO_W_M * np.abs(np.cos(yaw)))
    y = np.asarray(t["y_m"])
    half_road = 0.5 * N_LANES * LANE_W_M
    return float(np.min(np.minimum(half_road - (y + half_y), (y - half_y) + half_road)))


@pytest.mark.parametrize("ego_kmh", [72.0, 108.0])
def test_a_stationary_car_with_the_left_lane_free_is_passed(ego_kmh):
    r = run("scenario1", {"actors.OB.speed_kmh": 0.0, "actors.OB.offset_m": 120.0,
                          "ego.speed_kmh": ego_kmh, "duration_s": 10.0})
    assert r.row["collision"] == 0, r.row
    assert r.row["lane_changes"] >= 1


def test_a_car_at_12_kmh_is_passed_without_contact():
    r = run("scenario1", {"actors.OB.speed_kmh": 12.0})
    assert r.row["collision"] == 0, r.row
    assert r.row["min_ttc_s"] >= 1.0


def test_a_far_car_in_the_free_lane_does_not_block_the_overtake():
    r = run("far_car_free_lane")
    t = r.trajectory
    assert r.row["collision"] == 0 and r.row["lane_changes"] >= 1
    start = int(np.argmax(np.array(t["mode"]) == "LC"))
    assert t["time_s"][start] < 3.0                 # as in Scenario 1 (LC at ~1.3 s), not after F leaves
    assert min(t["speed_mps"]) > 15.0               # it overtakes, it does not follow OB at 10 m/s


def test_scenario2_follows_within_the_acc_comfort_limits():
    r = run("scenario2")
    t = r.trajectory
    assert r.row["collision"] == 0 and r.row["lane_changes"] == 0
    assert -np.min(t["ax_mps2"]) <= 3.5 + 1e-6      # ISO 15622: deceleration <= 3.5 m/s^2
    assert np.max(np.abs(t["jerk_mps3"][1:])) <= 10.0
    assert abs(t["speed_mps"][-1] - 10.0) < 0.5


def test_scenario1_clears_ob_with_a_ttc_of_at_least_1_2_s():
    r = run("scenario1")
    assert r.row["collision"] == 0 and r.row["lane_changes"] == 2
    assert r.row["min_ttc_s"] >= 1.2


def test_the_ego_keeps_a_margin_to_the_road_edge_when_traffic_passes():
    r = run("random_overtake", seed=4)
    assert r.row["collision"] == 0
    assert edge_margin_m(r.trajectory) >= 0.2


def test_the_paper_form_stays_available_and_shows_its_defect():
    # every change beyond the paper switched off: the stationary car 50 m ahead is rear-ended again
    r = run("scenario1", {"params.preset": "paper", "actors.OB.speed_kmh": 0.0, "duration_s": 6.0})
    assert r.row["collision"] == 1 and r.row["lane_changes"] == 0


@pytest.mark.parametrize("gain, changes", [(1, False), (0, True)])
def test_a_lane_as_blocked_as_the_own_is_not_changed_into(gain, changes):
    """80 km/h towards a stationary OB with a second stationary car level with it in the left lane
    (the catalogue's blocked CCRs): the spacing test alone (S_f = 73 m < 89 m) sends the ego into
    the left lane; with MOBIL's incentive criterion it stays and brakes. Either way it stops short:
    during a lane change the ACC and the emergency test follow the target lane's leader."""
    r = run("stationary_both_lanes", {"safety.lc_requires_gain": gain})
    assert r.row["collision"] == 0, r.row
    assert (r.row["lane_changes"] > 0) == changes


def catalogue_case(family: str, label: str, adjacent: str, overrides=()):
    """A built-in catalogue case's metrics row for improved_apf (seed 0, as the catalogue runs it)."""
    from sumo_apf.batch.catalogue import CaseTask, load_families, run_case
    case = next(c for c in load_families([family])[0].cases if c.label == label and c.adjacent == adjacent)
    task = CaseTask(case.scenario, case.path, case.overrides + (("planner.kind", "improved_apf"),)
                    + tuple(overrides), 0, family, "improved_apf", None)
    return run_case(task)


def test_a_lead_braking_at_a_short_headway_is_followed_although_a_lane_is_free():
    # Euro NCAP CCRb, 50 km/h, 12 m, 2 m/s^2: a braking lead is braked for at once, not left to
    # the decision of (44), which came too late (rear-ended at 3 m/s before)
    row = catalogue_case("ccrb", "v50-h12-a2", "free")
    assert row["collision"] == 0, row
    assert row["lane_changes"] == 0 and row["max_decel_mps2"] < 5.0  # no emergency braking (7.59)


@pytest.mark.parametrize("horizon_s", [3.0, 0.0])
def test_a_cut_in_is_braked_for_as_it_starts(horizon_s):
    # UN R157 cut-in, 120 km/h, TTC 2 s at the marking, 0.8 m/s: seen once its lateral motion will
    # bring it into the ego's band (speed.cut_in_horizon_s), the comfort brake answers it; seen
    # only when its footprint meets the planned path (0: off), it needs the emergency brake
    off = () if horizon_s > 0.0 else (("speed.rss_guard", 0),)   # the guard brakes at once as well
    row = catalogue_case("cut_in", "v120-ttc2-lat0.8", "free", (("speed.cut_in_horizon_s", horizon_s),) + off)
    assert row["collision"] == 0, row
    if horizon_s > 0.0:
        assert row["max_decel_mps2"] <= 3.5 and row["min_ttc_s"] >= 1.5
    else:
        assert row["max_decel_mps2"] > 5.0 and row["min_ttc_s"] < 1.5


@pytest.mark.parametrize("rear_offset_m, rear_kmh", [(-70.0, 160.0), (-50.0, 140.0), (-90.0, 150.0)])
def test_a_lane_closed_by_a_faster_rear_car_is_not_changed_into(rear_offset_m, rear_kmh):
    """117 km/h towards a car at 16 km/h 100 m ahead, a faster car approaching in the left lane
    (safety.lc_rear_rss): the paper's S_r (3) let the ego change in front of it, which then ran
    into it at 12 m/s; now the gap must stay RSS-safe over the manoeuvre, so the ego brakes in its
    lane (the longitudinal guard starts that braking in time) and changes only once R has passed."""
    r = run("lead_lane_closed", {"actors.R.offset_m": rear_offset_m, "actors.R.speed_kmh": rear_kmh})
    assert r.row["collision"] == 0, r.row
    t = r.trajectory
    first_lc = int(np.argmax(np.array(t["mode"]) == "LC"))
    assert t["speed_mps"][first_lc] < 15.0        # braked in its lane first


def test_the_rear_rss_spacing_switched_off_changes_into_the_closing_gap():
    r = run("lead_lane_closed", {"actors.R.offset_m": -70.0, "actors.R.speed_kmh": 160.0,
                                 "safety.lc_rear_rss": 0, "safety.lc_overtake_rear": 0})
    assert r.row["collision"] == 1


def test_a_lane_change_that_must_brake_is_not_begun_in_front_of_a_car_that_could_not_stop():
    """Steering cannot clear the stationary car in time; the rear gap passes at the ego's speed."""
    kept = run("swerve_rear_closing")
    assert kept.row["collision"] == 0 and kept.row["lane_changes"] == 0
    begun = run("swerve_rear_closing", {"safety.lc_braking_rear": 0})
    assert begun.row["collision"] == 1 and begun.row["lane_changes"] >= 1


def test_an_overtake_the_faster_rear_car_would_not_let_finish_is_not_begun():
    """The lane change alone passes the rear car's RSS test; the overtake behind it does not."""
    kept = run("overtake_rear_closing")
    assert kept.row["collision"] == 0 and kept.row["lane_changes"] == 0
    begun = run("overtake_rear_closing", {"safety.lc_overtake_rear": 0})
    assert begun.row["collision"] == 1 and begun.row["lane_changes"] >= 1


@pytest.mark.parametrize("ego_kmh, offset_m, lat_mps", [(90.0, 30.0, 1.0), (100.0, 35.0, 1.0), (90.0, 30.0, 0.8)])
def test_a_slow_cut_in_is_braked_for_from_the_start_of_its_lateral_motion(ego_kmh, offset_m, lat_mps):
    """A car 30 km/h slower cuts in from ~30 m ahead (a raised-cosine lane change: its lateral
    speed starts from zero): predicted to complete its lane change once its lateral speed points
    in (speed.cut_in_lateral_mps), and the emergency brake held until the threat is resolved
    (speed.aeb_release_share). Before: seen only when nearly in the lane, hit at ~6 m/s."""
    r = run("slow_cut_in", {"ego.speed_kmh": ego_kmh, "actors.CI.speed_kmh": ego_kmh - 30.0,
                            "actors.CI.offset_m": offset_m,
                            "actors.CI.maneuvers.0.lateral_speed_mps": lat_mps})
    assert r.row["collision"] == 0, r.row


def test_a_slow_cut_in_judged_from_its_present_lateral_speed_is_hit():
    r = run("slow_cut_in", {"speed.cut_in_lateral_mps": 0.0, "speed.aeb_release_share": 1.0,
                            "speed.rss_guard": 0})
    assert r.row["collision"] == 1


@pytest.mark.parametrize("overrides", [{}, {"actors.R.offset_m": -60.0},
                                       {"actors.R.offset_m": -100.0, "actors.R.speed_kmh": 80.0}])
def test_no_lane_change_into_the_path_of_a_closing_car(overrides):
    """A car at 8 km/h 105 m ahead of the ego at 61 km/h, a slow car ahead in the left lane and a
    faster one coming from behind there: the ego stops in its lane or changes lane into a gap that
    stays safe once it follows the slow car, and never stays across the marking (safety.lc_abort).
    Before: it changed lane behind the slow car and the closing car ran into it at 11-16 m/s."""
    r = run("straddle_stop", overrides)
    assert r.row["collision"] == 0, r.row
    t = r.trajectory
    y, v = np.asarray(t["y_m"]), np.asarray(t["speed_mps"])
    standing_across = (np.abs(y) < 0.5 * EGO_W_M) & (v < 0.5)    # footprint across y = 0, stopped
    longest, run_steps = 0, 0
    for flag in standing_across:
        run_steps = run_steps + 1 if flag else 0
        longest = max(longest, run_steps)
    assert longest * 0.05 <= 1.0                           # before: 5 s standing across the marking


@pytest.mark.parametrize("guard, hold", [(1, 0.5), (0, 1.0)])
def test_the_guard_brakes_at_once_and_the_emergency_brake_is_held(guard, hold):
    """117 km/h, a car at 16 km/h 100 m ahead, the left lane closed: RSS's d_min (the lead may
    brake too) is above the gap from the start, so the ego brakes at once (before: a 2.5 m/s^3
    comfort ramp for 0.7 s), and its emergency brake is held until the threat is resolved (before:
    released and re-engaged three times while closing)."""
    r = run("lead_lane_closed", {"duration_s": 8.0, "speed.rss_guard": guard, "speed.aeb_release_share": hold})
    t = r.trajectory
    on = np.array(t["manoeuvre"]) == "emergency"
    starts = np.count_nonzero(on[1:] & ~on[:-1]) + int(on[0])
    ax_at_0_4_s = t["ax_mps2"][int(round(0.4 / 0.05))]
    if guard:
        assert starts == 1 and ax_at_0_4_s < -1.5
        assert r.row["collision"] == 0 and r.row["min_ttc_s"] > 1.2
    else:
        assert starts > 1 and ax_at_0_4_s > -0.5
