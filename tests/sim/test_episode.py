"""Whole episodes in real SUMO: the paper's three scenarios, an unavoidable crash reported
honestly, the baselines recorded alike, determinism, and the files of `sumo-apf scenario`."""
import csv
import math
from pathlib import Path

import numpy as np
import pytest

from sumo_apf.analysis.metrics import METRICS_COLUMNS
from sumo_apf.cli import main
from sumo_apf.io import report
from sumo_apf.io.scenario import load_scenario
from sumo_apf.sim.episode import simulate

SCENARIOS = Path(__file__).resolve().parents[2] / "experiments" / "scenarios"


def run(name: str, overrides=None, seed: int = 0):
    return simulate(load_scenario(SCENARIOS / f"{name}.toml", overrides), seed)


def ob_track(result, actor="OB"):
    a = result.actors
    idx = [i for i, vid in enumerate(a["id"]) if vid == actor]
    return {c: np.array([a[c][i] for i in idx]) for c in ("time_s", "x_m", "y_m", "speed_mps")}


def test_scenario1_changes_lane_before_ob_and_returns():
    r = run("scenario1")
    t = r.trajectory
    assert r.row["status"] == "ok" and r.row["collision"] == 0
    assert r.row["lane_changes"] == 2 and t["lane_index"][-1] == 0
    ob = ob_track(r)
    start = int(np.argmax(np.array(t["mode"]) == "LC"))
    gap_at_start = ob["x_m"][start] - t["x_m"][start]
    assert 25.0 <= gap_at_start <= 45.0  # the paper: ~35 m
    assert r.row["max_abs_ay_mps2"] <= 0.4 * 9.81
    assert abs(np.mean(t["speed_mps"]) - 20.0) < 1.0  # a free lane change keeps the cruise speed


def test_scenario2_follows_ob_at_its_speed_without_steering():
    r = run("scenario2")
    t = r.trajectory
    assert r.row["status"] == "ok" and r.row["collision"] == 0 and r.row["lane_changes"] == 0
    assert abs(t["speed_mps"][-1] - 10.0) < 0.5
    assert r.row["max_abs_steer_deg"] < 0.5
    assert np.all(np.abs(t["y_m"] - t["y_m"][0]) < 0.3)
    gap = ob_track(r)["x_m"][-1] - t["x_m"][-1]
    assert 10.0 < gap < 60.0


def test_scenario3_waits_for_the_spacing_then_changes_lane_and_returns():
    r = run("scenario3")
    t = r.trajectory
    assert r.row["status"] == "ok" and r.row["collision"] == 0
    assert r.row["lane_changes"] == 2 and t["lane_index"][-1] == 0
    start = int(np.argmax(np.array(t["mode"]) == "LC"))
    assert t["time_s"][start] > 0.5 and min(t["speed_mps"][:start + 1]) < 19.5  # it waited, slower
    f = ob_track(r, "F")
    assert f["x_m"][start] - t["x_m"][start] > 20.0  # E-F spacing above S_f = 21 m-ish


def test_unavoidable_crash_is_a_collision_result_not_an_error(tmp_path, capsys):
    scenario = tmp_path / "crash.toml"
    scenario.write_text((SCENARIOS / "scenario2.toml").read_text()
                        .replace("offset_m = 50.0\nspeed_kmh = 36.0", "offset_m = 20.0\nspeed_kmh = 0.0")
                        .replace("offset_m = 0.0\nspeed_kmh = 36.0", "offset_m = 0.0\nspeed_kmh = 72.0"))
    out = tmp_path / "out"
    assert main(["scenario", str(scenario), "--out", str(out), "--no-plots"]) == 0
    with open(out / "metrics.csv") as f:
        row = next(csv.DictReader(f))
    assert row["status"] == "collision" and row["collision"] == "1" and row["error"] == ""
    assert float(row["sim_time_s"]) < 5.0


@pytest.mark.parametrize("kind", ["classic_apf", "sumo"])
def test_baselines_are_recorded_like_ours(kind):
    r = run("scenario1", {"planner.kind": kind, "duration_s": 4.0})
    assert r.row["planner"] == kind and r.row["status"] in ("ok", "collision")
    assert set(r.row) == set(METRICS_COLUMNS)
    assert len(r.trajectory["time_s"]) > 10
    assert np.all(np.isfinite(r.trajectory["x_m"]))


def test_sumo_driven_ego_keeps_its_cruise_speed_and_avoids_ob():
    r = run("scenario1", {"planner.kind": "sumo"})
    assert r.row["collision"] == 0
    assert max(r.trajectory["speed_mps"]) <= 20.0 + 0.5


def test_same_seed_same_files(tmp_path):
    dirs = [tmp_path / "a", tmp_path / "b"]
    path = SCENARIOS / "random_overtake.toml"
    for d in dirs:
        assert main(["scenario", str(path), "--out", str(d), "--seed", "3", "--no-plots",
                     "--set", "duration_s=6"]) == 0
    assert (dirs[0] / "actors.csv").read_bytes() == (dirs[1] / "actors.csv").read_bytes()
    for name, timing in (("trajectory.csv", "mpc_solve_ms"), ("metrics.csv", "wall_time_s")):
        tables = []
        for d in dirs:
            with open(d / name) as f:
                tables.append([{k: v for k, v in row.items() if k != timing}
                               for row in csv.DictReader(f)])
        assert tables[0] == tables[1]


def test_scenario_command_writes_the_contract_files(tmp_path):
    out = tmp_path / "s1"
    assert main(["scenario", str(SCENARIOS / "scenario1.toml"), "--out", str(out),
                 "--set", "duration_s=3"]) == 0
    with open(out / "trajectory.csv") as f:
        header = next(csv.reader(f))
    assert header[:len(report.TRAJECTORY_REQUIRED_COLUMNS)] == list(report.TRAJECTORY_REQUIRED_COLUMNS)
    with open(out / "actors.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == list(report.ACTORS_COLUMNS) and {r["id"] for r in rows} == {"OB"}
    ob0 = rows[0]
    assert math.isclose(float(ob0["x_m"]), 150.0, abs_tol=1e-6)  # centre, not SUMO's bumper
    assert math.isclose(float(ob0["y_m"]), -1.875, abs_tol=1e-6)
    with open(out / "metrics.csv") as f:
        assert next(csv.reader(f)) == list(METRICS_COLUMNS)
    assert sorted(p.name for p in out.glob("*.png"))


@pytest.mark.parametrize("kind", ["improved_apf", "classic_apf", "sumo"])
def test_the_episode_ends_at_the_road_end_for_every_planner(kind):
    # alone on the road, 20 m/s, front bumper at 2900 + 2.25 m: at the road's end (3000 m, less
    # the 1 m margin) after (3000 - 1 - 2902.25) / 20 = 4.84 s, long before duration_s = 600 s
    r = run("scenario1", {"planner.kind": kind, "duration_s": 600.0, "ego.start_m": 2900.0,
                          "actors.OB.lane": 1, "actors.OB.offset_m": -200.0})
    row, traj = r.row, r.trajectory
    assert row["status"] == "ok", row["error"]
    assert row["sim_time_s"] == pytest.approx((3000.0 - 1.0 - 2902.25) / 20.0, abs=0.1)
    assert traj["time_s"][-1] == pytest.approx(row["sim_time_s"] - 0.05)
    front_x = traj["x_m"] + 1.815  # the CG is 1.815 m behind the front bumper (params.vehicle)
    assert front_x.max() < 3000.0  # metrics over the time on the road only
    assert row["mean_speed_mps"] == pytest.approx(20.0, abs=0.5)


def test_a_car_passed_through_between_two_steps_is_a_collision():
    # the ego at 40 m/s, 0.5 s steps: its centre goes from 10 m behind a stopped car to 10 m
    # past it in one step; no step sees the footprints overlap
    over = {"step_s": 0.5, "actors.OB.speed_kmh": 0.0, "actors.OB.offset_m": 30.0,
            "planner.kind": "classic_apf", "ego.speed_kmh": 144.0, "duration_s": 4.0}
    caught = run("scenario1", over).row
    assert caught["status"] == "collision" and caught["collision"] == 1
    assert caught["min_gap_m"] == 0.0
    missed = run("scenario1", {**over, "metrics.contact_resolution_m": 0.0}).row
    assert missed["status"] == "ok" and missed["min_gap_m"] > 0.0  # what the steps alone see


def test_a_rerun_without_plots_leaves_no_earlier_figures(tmp_path):
    out = tmp_path / "s1"
    argv = ["scenario", str(SCENARIOS / "scenario1.toml"), "--out", str(out), "--set",
            "duration_s=1"]
    assert main(argv) == 0
    assert len(list(out.glob("*.png"))) == 4
    assert main(argv + ["--no-plots"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [".outputs", "actors.csv", "events.csv",
                                                     "metrics.csv", "run_info.csv",
                                                     "trajectory.csv"]


def test_rear_ttc_and_event_of_a_follower_closing_in(tmp_path):
    f = tmp_path / "rear.toml"
    f.write_text('name = "rear"\nduration_s = 1.0\nstep_s = 0.05\n'
                 '[ego]\nlane = 0\nspeed_kmh = 72.0\nstart_m = 100.0\n'
                 '[[actors]]\nid = "R"\nlane = 0\noffset_m = -30.0\nspeed_kmh = 108.0\n'
                 'behavior = "constant"\n[planner]\nkind = "improved_apf"\n')
    r = simulate(load_scenario(f), 0)
    # R holds 30 m/s, the ego cruises at 20 m/s: gap 30 - 4.5 - 10 t, closing at 10 m/s
    assert r.row["min_ttc_s"] == math.inf
    assert r.row["min_ttc_rear_s"] == pytest.approx((25.5 - 10.0 * 0.95) / 10.0, abs=0.02)
    rear = [e for e in r.events if e["kind"] == "ttc"]
    assert [(e["id"], e["side"]) for e in rear] == [("R", "rear")]
    assert rear[0]["ttc_s"] == pytest.approx(r.row["min_ttc_rear_s"])
    assert rear[0]["start_s"] == pytest.approx(0.0) and rear[0]["end_s"] == pytest.approx(0.95)
