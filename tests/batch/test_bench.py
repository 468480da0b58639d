"""`sumo-apf bench --quick` runs and writes every figure docs/file-formats.md names (behaviour only: the
timings themselves belong to the benchmark, not to assertions)."""
import csv
import math
from pathlib import Path

from sumo_apf.cli import main

REQUIRED_FIGURES = {
    "closed_loop_step_ms", "bare_sumo_step_ms", "closed_loop_over_bare_sumo", "mpc_solve_ms_median",
    "mpc_solve_ms_p99", "mpc_solved_fraction", "fuzzy_surrogate_us", "fuzzy_skfuzzy_us",
    "fuzzy_speedup", "fuzzy_max_abs_error", "sweep_speedup_2_workers"}
SECOND_ROUND_FIGURES = {
    "closed_loop_over_bare_sumo_300", "closed_loop_over_bare_sumo_1200", "startup_s", "startup_import_floor_s",
    "episodes_per_hour_per_core", "catalogue_cases_per_s", "long_episode_over_sumo_ego",
    "profile_stack_us", "profile_stack_300_us", "sumo_step_all_us", "sumo_step_no_sublane_us",
    "sumo_step_no_ssm_us", "sumo_step_no_subscription_us", "sumo_step_none_us", "numba_import_s",
    "sumo_step_lateral_0.375_us", "sumo_step_lateral_0.5_us", "sumo_step_lateral_0.8_us",
    "sumo_step_lateral_1.25_us"}


def test_quick_bench_writes_every_figure(tmp_path, capsys):
    assert main(["bench", "--quick", "--out", str(tmp_path)]) == 0
    with open(tmp_path / "bench.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["figure", "value", "unit", "note"]
    values = {r["figure"]: float(r["value"]) for r in rows}
    assert REQUIRED_FIGURES <= set(values)
    assert SECOND_ROUND_FIGURES <= set(values)
    assert "first_run_compile_s" in values  # a difference of two processes: about 0 without kernels
    assert values["closed_loop_over_bare_sumo"] == values["closed_loop_over_bare_sumo_1200"]
    assert values["profile_stack_us"] == sum(values[f"profile_{k}_us"] for k in (
        "planner", "mpc", "fuzzy_pid", "dynamics"))
    assert all(values[k] > 0 for k in SECOND_ROUND_FIGURES)
    assert all(math.isfinite(v) for v in values.values())
    assert values["closed_loop_step_ms"] > 0 and values["bare_sumo_step_ms"] > 0
    assert 0.0 <= values["mpc_solved_fraction"] <= 1.0
    assert any(k.startswith("profile_") for k in values)  # the per-component profile
    printed = capsys.readouterr().out
    assert all(name in printed for name in REQUIRED_FIGURES)


def test_packaged_bench_scenario_is_random_overtake_at_1200_vph():
    """The bench's packaged scenario is the experiments' random_overtake at 1200 veh/h/lane."""
    from dataclasses import replace
    from pathlib import Path

    from sumo_apf.batch.bench import BENCH_SCENARIO
    from sumo_apf.io.scenario import load_scenario

    repo = Path(__file__).resolve().parents[2]
    experiment = load_scenario(repo / "experiments" / "scenarios" / "random_overtake.toml",
                               {"traffic.flow_vph_per_lane": 1200.0})
    packaged = load_scenario(BENCH_SCENARIO)
    assert packaged.traffic.flow_vph_per_lane == 1200.0
    assert replace(packaged, name=experiment.name, path=experiment.path) == experiment


def test_lateral_step_costs_name_each_width():
    from sumo_apf.batch.bench import bench_scenario
    from sumo_apf.batch.sumo_step_cost import lateral_step_costs_us
    from sumo_apf.io.scenario import with_planner

    costs = lateral_step_costs_us(with_planner(bench_scenario(0.5), "sumo"), repeats=1,
                                  resolutions_m=(0.375, 1.25))
    assert set(costs) == {"lateral_0.375", "lateral_1.25"}
    assert all(v > 0 for v in costs.values())


def test_first_run_compile_uses_the_given_numba_cache(tmp_path, monkeypatch):
    """The first-run probe's child keeps its kernels in the fresh folder, whatever this process's
    NUMBA_CACHE_DIR."""
    import subprocess
    import sys

    from sumo_apf.batch.bench import _numba_cache_env

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))
    env = _numba_cache_env(tmp_path / "fresh")
    out = subprocess.run([sys.executable, "-c", "import sumo_apf.jit as j; print(j.cache_dir())"],
                         check=True, capture_output=True, text=True, env=env)
    assert Path(out.stdout.strip()).parent == tmp_path / "fresh"   # its folder for this version of the sources
