"""``sumo-apf bench``: what the co-simulation costs, measured against SUMO itself (CONTRACT.md's
bench.csv figures), plus a per-component profile of one step.

- closed loop vs bare SUMO: the bench scenario (random_overtake at >= 1200 veh/h/lane) with our
  stack and with ``planner.kind = "sumo"``, same seed, interleaved (closed, bare, closed, bare, ...)
  so drift of the machine's speed hits both alike; per-step time = loop time / steps, medians.
- MPC: solve time per step and solved fraction, from the closed-loop episodes.
- fuzzy: the compiled surface vs scikit-fuzzy's ``compute()`` at random points.
- sweep: the same small sweep on 1 and on 2 worker processes.
- memory: a worker's RSS before and after many consecutive episodes (libsumo start/close).
"""
from __future__ import annotations

import os
import resource
import statistics
import tempfile
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sumo_apf.io import report
from sumo_apf.control.fuzzy_pid import compare_surrogate
from sumo_apf.sim.episode import simulate
from sumo_apf.data import data_file
from sumo_apf.io.scenario import Scenario, load_scenario, with_planner

BENCH_SCENARIO = data_file("bench_overtake.toml")
BENCH_COLUMNS = ("figure", "value", "unit", "note")
COMPONENTS = ("sense", "safety", "planner", "mpc", "fuzzy_pid", "record", "dynamics", "sumo_step")


@dataclass(frozen=True)
class BenchSize:
    """How much work one bench run does."""
    repeats: int
    duration_s: float
    fuzzy_points: int
    sweep_seeds: int
    sweep_duration_s: float
    rss_episodes: int


FULL = BenchSize(repeats=5, duration_s=20.0, fuzzy_points=1000, sweep_seeds=16,
                 sweep_duration_s=20.0, rss_episodes=100)
QUICK = BenchSize(repeats=2, duration_s=10.0, fuzzy_points=1000, sweep_seeds=4,
                  sweep_duration_s=10.0, rss_episodes=10)


def bench_scenario(duration_s: float) -> Scenario:
    """The bench's load: the randomized overtake at 1200 veh/h/lane (the packaged copy)."""
    return load_scenario(BENCH_SCENARIO, {"duration_s": duration_s})


def closed_loop_rows(size: BenchSize, seed: int = 0) -> tuple[list[tuple], dict[str, float]]:
    """Interleaved closed-loop and bare-SUMO episodes: step costs, MPC figures, the profile."""
    ours = bench_scenario(size.duration_s)
    bare = with_planner(ours, "sumo")
    step_ms = {"ours": [], "bare": []}
    profile_s: dict[str, float] = {}
    solve_ms: list[np.ndarray] = []
    solved: list[np.ndarray] = []
    steps = 0
    for _ in range(size.repeats):
        for label, scenario in (("ours", ours), ("bare", bare)):
            prof: dict[str, float] = {}
            result = simulate(scenario, seed, keep_tables=True, profile_s=prof)
            n = len(result.trajectory["time_s"])
            step_ms[label].append(1e3 * sum(prof.values()) / n)
            if label == "ours":
                steps += n
                for k, v in prof.items():
                    profile_s[k] = profile_s.get(k, 0.0) + v
                solve_ms.append(np.asarray(result.trajectory["mpc_solve_ms"], dtype=float))
                solved.append(np.array([s == "solved" for s in result.trajectory["mpc_status"]]))
    ours_ms, bare_ms = statistics.median(step_ms["ours"]), statistics.median(step_ms["bare"])
    all_solve = np.concatenate(solve_ms)
    note = f"{size.repeats} interleaved episodes each, {size.duration_s:g} s, seed {seed}, 1200 veh/h/lane"
    rows = [
        ("closed_loop_step_ms", ours_ms, "ms", note),
        ("bare_sumo_step_ms", bare_ms, "ms", note + "; ego driven by SUMO"),
        ("closed_loop_over_bare_sumo", ours_ms / bare_ms, "ratio", "medians of one run"),
        ("mpc_solve_ms_median", float(np.median(all_solve)), "ms", f"{all_solve.size} closed-loop steps"),
        ("mpc_solve_ms_p99", float(np.percentile(all_solve, 99)), "ms", f"{all_solve.size} closed-loop steps"),
        ("mpc_solved_fraction", float(np.concatenate(solved).mean()), "fraction", "OSQP status solved"),
    ]
    per_step_us = {k: 1e6 * profile_s.get(k, 0.0) / steps for k in COMPONENTS}
    return rows, per_step_us


def fuzzy_rows(size: BenchSize) -> list[tuple]:
    """The compiled fuzzy surface against scikit-fuzzy."""
    r = compare_surrogate(bench_scenario(size.duration_s).params, n_points=size.fuzzy_points, seed=0)
    note = f"error over {size.fuzzy_points} random (e, e_c) points, compute() timed on 50"
    return [("fuzzy_surrogate_us", r["surrogate_us"], "us", note),
            ("fuzzy_skfuzzy_us", r["skfuzzy_us"], "us", note + "; ControlSystemSimulation.compute()"),
            ("fuzzy_speedup", r["speedup"], "ratio", note),
            ("fuzzy_max_abs_error", r["max_abs_error"], "fraction of half-range",
             "worst of dKp, dKi, dKd")]


def sweep_rows(size: BenchSize) -> list[tuple]:
    """Wall time of one sweep on 1 worker over the same sweep on 2 (1, 2, 2, 1: medians). Each
    sweep pays a fixed ~2-3 s (worker start-up, summary and figures) that does not parallelise, so
    only the full bench's sweep (32 episodes of 20 s) is long enough for the speed-up to show."""
    from sumo_apf.batch.sweep import run_sweep

    with tempfile.TemporaryDirectory() as tmp:
        sweep_file = Path(tmp) / "bench_sweep.toml"
        sweep_file.write_text(textwrap.dedent(f"""
            name = "bench_sweep"
            scenario = "{BENCH_SCENARIO.as_posix()}"
            seeds = {size.sweep_seeds}
            [axes]
            "traffic.flow_vph_per_lane" = [600, 1200]
            "duration_s" = [{size.sweep_duration_s}]
            [executor]
            kind = "local"
        """))
        walls: dict[int, list[float]] = {1: [], 2: []}
        for workers in (1, 2, 2, 1):
            t0 = time.perf_counter()
            run_sweep(sweep_file, Path(tmp) / f"out{workers}", "local", workers, None, False)
            walls[workers].append(time.perf_counter() - t0)
    one, two = statistics.median(walls[1]), statistics.median(walls[2])
    return [("sweep_speedup_2_workers", one / two, "ratio",
             f"{2 * size.sweep_seeds} episodes of {size.sweep_duration_s:g} s; 1 worker {one:.1f} s, 2 workers {two:.1f} s")]


def _rss_mb() -> float:
    """This process's resident set size now (Linux /proc), MB."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def memory_rows(size: BenchSize) -> list[tuple]:
    """RSS growth of one process over consecutive short episodes (after a warm-up episode)."""
    scenario = bench_scenario(2.0)
    simulate(scenario, 0, keep_tables=False)
    before = _rss_mb()
    for seed in range(size.rss_episodes):
        simulate(scenario, seed, keep_tables=False)
    after = _rss_mb()
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return [("worker_rss_growth_mb", after - before, "MB",
             f"over {size.rss_episodes} consecutive 2 s episodes; RSS {after:.0f} MB, peak {peak_mb:.0f} MB")]


def run_bench(quick: bool, out_dir: Path) -> list[tuple]:
    """Every figure; prints a table and writes ``out_dir/bench.csv``."""
    size = QUICK if quick else FULL
    loop, per_step_us = closed_loop_rows(size)
    rows = loop + fuzzy_rows(size) + sweep_rows(size) + memory_rows(size)
    rows += [(f"profile_{k}_us", v, "us/step", "closed loop, per step") for k, v in per_step_us.items()]
    report.write_csv(out_dir / "bench.csv", BENCH_COLUMNS,
                     [dict(zip(BENCH_COLUMNS, r)) for r in rows])
    width = max(len(r[0]) for r in rows)
    for figure, value, unit, note in rows:
        print(f"{figure:<{width}}  {value:>12.4g} {unit:<22} {note}")
    return rows
