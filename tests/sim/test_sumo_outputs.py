"""``--sumo-output``: SUMO's own fcd/ssm/collisions files beside ours, read back with sumolib and
checked against our own records of the same episode; one folder per episode in a sweep."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest
import sumolib

from sumo_apf.cli import main
from sumo_apf.params import build_params
from sumo_apf.sim.ego_box import lane_boundaries_m, lateral_box
from sumo_apf.snapshot import Road

SCENARIOS = Path(__file__).resolve().parents[2] / "experiments" / "scenarios"
CG_TO_FRONT_M = build_params().vehicle.cg_to_front_m


def _crash(tmp_path: Path) -> Path:
    """Scenario 2 with OB standing 20 m ahead and F beside the ego at its speed: a collision."""
    path = tmp_path / "crash.toml"
    path.write_text((SCENARIOS / "scenario2.toml").read_text()
                    .replace("offset_m = 50.0\nspeed_kmh = 36.0", "offset_m = 20.0\nspeed_kmh = 0.0")
                    .replace("offset_m = 0.0\nspeed_kmh = 36.0", "offset_m = 0.0\nspeed_kmh = 72.0"))
    return path


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path) as f:
        return list(csv.DictReader(f))


def test_scenario_writes_sumo_outputs_that_sumolib_reads(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert main(["scenario", str(_crash(tmp_path)), "--out", str(out), "--no-plots",
                 "--sumo-output", "fcd,ssm,collisions"]) == 0
    metrics = _rows(out / "metrics.csv")[0]
    trajectory = {round(float(r["time_s"]), 2): r for r in _rows(out / "trajectory.csv")}
    dt = 0.05
    # fcd: SUMO's front bumper of the ego = our centre of gravity + cg_to_front along the heading,
    # across the road on the centre line of the box SUMO is shown (sim/ego_box.py); SUMO stamps a
    # step's state with the time the step began (t), ours with its end (t + dt)
    steps = list(sumolib.xml.parse(str(out / "fcd.xml"), "timestep"))
    assert len(steps) == len(trajectory) - 1
    for step in steps:
        ego = next(v for v in step.vehicle if v.id == "ego")
        ours = trajectory[round(float(step.time) + dt, 2)]
        yaw = math.radians(float(ours["yaw_deg"]))
        assert float(ego.x) == pytest.approx(float(ours["x_m"]) + CG_TO_FRONT_M * math.cos(yaw), abs=0.006)
        y_front = float(ours["y_m"]) + CG_TO_FRONT_M * math.sin(yaw)
        shift, _ = lateral_box(y_front, 1.8, 0.6, lane_boundaries_m(Road()), True, 0.375)
        assert float(ego.y) == pytest.approx(y_front + shift, abs=0.006)
    # collisions: SUMO saw the same crash our footprint test reported
    assert metrics["status"] == "collision"
    crashes = list(sumolib.xml.parse(str(out / "collisions.xml"), "collision"))
    assert {(c.collider, c.victim) for c in crashes} == {("ego", "OB")}
    # ssm: the ego's conflicts; their least TTC is the device's live minimum in metrics.csv
    conflicts = list(sumolib.xml.parse(str(out / "ssm.xml"), "conflict"))
    assert conflicts and {c.ego for c in conflicts} == {"ego"}
    least = min(float(c.minTTC[0].value) for c in conflicts if c.minTTC)
    assert least == pytest.approx(float(metrics["ssm_min_ttc_s"]), abs=0.01)
    info = {r["key"]: r["value"] for r in _rows(out / "run_info.csv")}
    assert info["sumo_version"] and info["sumo_outputs"] == "fcd,ssm,collisions"


def test_sweep_writes_one_sumo_folder_per_episode(tmp_path: Path) -> None:
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'name = "s"\nscenario = "{_crash(tmp_path).as_posix()}"\nseeds = [0, 1]\n'
                     '[axes]\n"planner.kind" = ["improved_apf", "sumo"]\n'
                     '[executor]\nkind = "local"\nworkers = 1\n')
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--sumo-output", "fcd"]) == 0
    folders = sorted(p.name for p in (out / "sumo").iterdir())
    assert folders == [f"planner.kind={k},seed={s}" for k in ("improved_apf", "sumo") for s in (0, 1)]
    for name in folders:
        files = sorted(p.name for p in (out / "sumo" / name).iterdir())
        assert files == ["fcd.xml"]
        assert list(sumolib.xml.parse(str(out / "sumo" / name / "fcd.xml"), "timestep"))
    assert {r["key"] for r in _rows(out / "run_info.csv")} >= {"sumo_version", "sumo_apf_version"}
