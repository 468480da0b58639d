"""``sumo-apf bench``: what the co-simulation costs, measured against SUMO itself (the
bench.csv figures of docs/file-formats.md), plus a per-component profile of one step.

- closed loop vs bare SUMO: the bench scenario (random_overtake) at 1200 veh/h/lane (the required
  figures) and at 300, with our stack and with ``planner.kind = "sumo"``, same seed, interleaved
  (closed, bare, closed, bare, ...) so drift of the machine's speed hits both alike; per-step
  time = loop time / steps, medians; the per-component profile of both densities.
- MPC: solve time per step and solved fraction, from the closed-loop episodes.
- start-up: a new ``sumo-apf scenario`` process until SUMO's first step has run; a new process's
  ``import numba``; the first run's extra time with an empty numba cache (the kernels' compile).
- a 60 s episode in traffic, whole ``sumo-apf scenario`` processes: ours over the SUMO-driven ego.
- throughput: episodes per hour on one core (the density sweep's episodes, one of each axis
  point) and the catalogue's ``--quick`` grid in cases per second.
- SUMO's own step with and without the sublane model, the SSM device and the context
  subscription, and at several sublane widths (:mod:`sumo_apf.batch.sumo_step_cost`).
- fuzzy: the compiled surface vs scikit-fuzzy's ``compute()`` at random points.
- sweep: the same small sweep on 1 and on 2 worker processes.
- memory: a worker's RSS before and after many consecutive episodes (libsumo start/close).
"""
from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sumo_apf.control.fuzzy_pid import compare_surrogate
from sumo_apf.data import data_file
from sumo_apf.io import report
from sumo_apf.io.scenario import Scenario, load_scenario, with_planner
from sumo_apf.planner_registry import BUILTIN_KINDS
from sumo_apf.sim.episode import EpisodeOptions, simulate

BENCH_SCENARIO = data_file("bench_overtake.toml")
BENCH_COLUMNS = ("figure", "value", "unit", "note")
COMPONENTS = ("sense", "safety", "planner", "mpc", "fuzzy_pid", "record", "dynamics", "sumo_step")
STACK = ("planner", "mpc", "fuzzy_pid", "dynamics")  # our stack: what the ego costs beyond SUMO
DENSITIES_VPH = (1200, 300)  # veh/h/lane of the closed-loop comparison (1200: the required figures')
SWEEP_DENSITIES_VPH = (300, 600, 900, 1200)  # the density sweep's axis (experiments/sweeps)
SWEEP_PLANNERS = ("improved_apf", "classic_apf", "sumo")


@dataclass(frozen=True)
class BenchSize:
    """How much work one bench run does."""
    repeats: int
    duration_s: float
    fuzzy_points: int
    sweep_seeds: int
    sweep_duration_s: float
    rss_episodes: int
    long_duration_s: float        # the whole-process episode (60 s in the full bench)
    process_repeats: int          # new processes per start-up / whole-process figure
    catalogue_families: tuple[str, ...] | None  # of the --quick grid (None: all)


FULL = BenchSize(repeats=5, duration_s=20.0, fuzzy_points=1000, sweep_seeds=16,
                 sweep_duration_s=20.0, rss_episodes=50, long_duration_s=60.0,
                 process_repeats=3, catalogue_families=None)
QUICK = BenchSize(repeats=2, duration_s=10.0, fuzzy_points=1000, sweep_seeds=4,
                  sweep_duration_s=10.0, rss_episodes=10, long_duration_s=5.0,
                  process_repeats=1, catalogue_families=("ccrs",))


def bench_scenario(duration_s: float, flow_vph_per_lane: float = 1200) -> Scenario:
    """The bench's load: the randomized overtake (the packaged copy) at 1200 veh/h/lane or
    another density."""
    return load_scenario(BENCH_SCENARIO, {"duration_s": duration_s,
                                          "traffic.flow_vph_per_lane": flow_vph_per_lane})


def closed_loop_rows(size: BenchSize, seed: int = 0) -> tuple[list[tuple], dict[str, float]]:
    """Interleaved closed-loop and bare-SUMO episodes at each density: step costs, MPC figures,
    the per-component profile (us per step; keys ``k`` at 1200 veh/h/lane, ``k_300`` at 300)."""
    rows: list[tuple] = []
    per_step_us: dict[str, float] = {}
    solve_ms: list[np.ndarray] = []
    solved: list[np.ndarray] = []
    for flow in DENSITIES_VPH:
        ours = bench_scenario(size.duration_s, flow)
        bare = with_planner(ours, "sumo")
        step_ms: dict[str, list[float]] = {"ours": [], "bare": []}
        profile_s: dict[str, float] = {}
        steps = 0
        for _ in range(size.repeats):
            for label, scenario in (("ours", ours), ("bare", bare)):
                prof: dict[str, float] = {}
                traj = simulate(scenario, seed, EpisodeOptions(profile_s=prof)).trajectory
                assert traj is not None  # keep_tables
                n = len(traj["time_s"])
                step_ms[label].append(1e3 * sum(prof.values()) / n)
                if label == "ours":
                    steps += n
                    for k, v in prof.items():
                        profile_s[k] = profile_s.get(k, 0.0) + v
                    solve_ms.append(np.asarray(traj["mpc_solve_ms"], dtype=float))
                    solved.append(np.array([s == "solved" for s in traj["mpc_status"]]))
        ours_ms, bare_ms = statistics.median(step_ms["ours"]), statistics.median(step_ms["bare"])
        note = (f"{size.repeats} interleaved episodes each, {size.duration_s:g} s, seed {seed}, "
                f"{flow} veh/h/lane")
        tail = "" if flow == 1200 else f"_{flow}"
        if flow == 1200:
            rows += [("closed_loop_step_ms", ours_ms, "ms", note),
                     ("bare_sumo_step_ms", bare_ms, "ms", note + "; ego driven by SUMO"),
                     ("closed_loop_over_bare_sumo", ours_ms / bare_ms, "ratio", "medians of one run")]
        else:
            rows += [(f"closed_loop_step_ms{tail}", ours_ms, "ms", note),
                     (f"bare_sumo_step_ms{tail}", bare_ms, "ms", note + "; ego driven by SUMO")]
        rows.append((f"closed_loop_over_bare_sumo_{flow}", ours_ms / bare_ms, "ratio",
                     "medians of one run"))
        profile = {k: 1e6 * profile_s.get(k, 0.0) / steps for k in COMPONENTS}
        profile["stack"] = sum(profile[k] for k in STACK)
        per_step_us.update({f"{k}{tail}": v for k, v in profile.items()})
    all_solve = np.concatenate(solve_ms)
    where = f"{all_solve.size} closed-loop steps, both densities"
    rows += [
        ("mpc_solve_ms_median", float(np.median(all_solve)), "ms", where),
        ("mpc_solve_ms_p99", float(np.percentile(all_solve, 99)), "ms", where),
        ("mpc_solved_fraction", float(np.concatenate(solved).mean()), "fraction", "OSQP status solved"),
    ]
    return rows, per_step_us


#: A child process: ``sumo-apf scenario ARGS``, printing the wall clock (time.time) once SUMO's
#: first step has run, then leaving at once.
_FIRST_STEP_PROBE = textwrap.dedent("""
    import os, sys, time
    from sumo_apf.sim.bridge import SumoBridge
    step = SumoBridge.step
    def probe(self):
        step(self)
        print(repr(time.time()), flush=True)
        os._exit(0)
    SumoBridge.step = probe
    from sumo_apf.cli import main
    sys.exit(main(sys.argv[1:]))
""")


def _scenario_args(scenario_file: Path, out: Path, overrides: dict[str, object]) -> list[str]:
    """``sumo-apf scenario`` arguments (no figures)."""
    sets = [a for k, v in overrides.items() for a in ("--set", f"{k}={v}")]
    return ["scenario", str(scenario_file), "--no-plots", "--out", str(out), *sets]


def _clean_env() -> dict[str, str]:
    """This process's environment without the BLAS thread settings (the command sets its own)
    and without ``PYTHONDONTWRITEBYTECODE``: a new process loads our modules from Python's
    bytecode cache, as after ``pip install`` (compiling them from source costs ~0.3 s more)."""
    from sumo_apf.threads import ONE_THREAD_ENV

    drop = (*ONE_THREAD_ENV, "PYTHONDONTWRITEBYTECODE")
    return {k: v for k, v in os.environ.items() if k not in drop}


def _launch_to_print_s(code: str, args: list[str], env: dict[str, str] | None = None) -> float:
    """Seconds from launching ``python -c code args`` (in ``env``, default :func:`_clean_env`)
    to the wall clock it prints last."""
    t0 = time.time()
    return _last_printed(code, args, env) - t0


def _last_printed(code: str, args: list[str], env: dict[str, str] | None = None) -> float:
    """The number ``python -c code args`` (in ``env``, default :func:`_clean_env`) prints last."""
    out = subprocess.run([sys.executable, "-c", code, *args], check=True, capture_output=True,
                         text=True, env=_clean_env() if env is None else env)
    return float(out.stdout.strip().splitlines()[-1])


#: A child process that only imports what the first step cannot do without (SUMO and OSQP).
_IMPORT_FLOOR_PROBE = "import time, libsumo, osqp; print(time.time())"
#: A child process that prints how long ``import numba`` takes it (numpy's import included).
_NUMBA_IMPORT_PROBE = "import time; t0 = time.perf_counter(); import numba; print(time.perf_counter() - t0)"


def _numba_cache_env(cache: Path) -> dict[str, str]:
    """:func:`_clean_env` with ``cache`` as the numba kernels' cache (:mod:`sumo_apf.jit`)."""
    from sumo_apf.jit import CACHE_ENV

    env = {k: v for k, v in _clean_env().items() if k != "NUMBA_CACHE_DIR"}
    return env | {CACHE_ENV: str(cache)}


def _first_run_compile_s(args: list[str], cache: Path) -> float:
    """The first run's extra time to SUMO's first step: ``sumo-apf scenario ARGS`` with an empty
    numba cache ``cache`` (the kernels compiled and cached, :func:`sumo_apf.jit.compile_once`)
    minus the same right after, the cache warm."""
    env = _numba_cache_env(cache)
    cold = _launch_to_print_s(_FIRST_STEP_PROBE, args, env)
    return cold - _launch_to_print_s(_FIRST_STEP_PROBE, args, env)


def startup_rows(size: BenchSize) -> list[tuple]:
    """Seconds from launching ``sumo-apf scenario`` (the interpreter included) to the end of
    SUMO's first step: imports, the scenario, SUMO's start, the traffic, the first step; the
    floor under it: a new process that imports libsumo and OSQP only; a new process's
    ``import numba``; and the first run's numba compile (an empty cache against a warm one)."""
    times: dict[str, list[float]] = {"startup": [], "floor": [], "numba": [], "compile": []}
    with tempfile.TemporaryDirectory() as tmp:
        args = _scenario_args(BENCH_SCENARIO, Path(tmp) / "out", {})
        for k in range(size.process_repeats + 1):           # the first one warms the caches
            startup = _launch_to_print_s(_FIRST_STEP_PROBE, args)
            floor = _launch_to_print_s(_IMPORT_FLOOR_PROBE, [])
            numba_s = _last_printed(_NUMBA_IMPORT_PROBE, [])
            compile_s = _first_run_compile_s(args, Path(tmp) / f"numba{k}")
            if k > 0:
                for name, t in zip(times, (startup, floor, numba_s, compile_s)):
                    times[name].append(t)
    n = len(times["startup"])
    return [("startup_s", statistics.median(times["startup"]), "s",
             f"median of {n} new processes, sumo-apf scenario to SUMO's first step"),
            ("startup_import_floor_s", statistics.median(times["floor"]), "s",
             f"median of {n} new processes that only import libsumo and osqp"),
            ("numba_import_s", statistics.median(times["numba"]), "s",
             f"median of {n} new processes, import numba alone (numpy's import included)"),
            ("first_run_compile_s", statistics.median(times["compile"]), "s",
             f"median of {n} pairs of new processes, sumo-apf scenario to SUMO's first step with "
             f"an empty numba cache minus with it warm")]


def long_episode_rows(size: BenchSize) -> list[tuple]:
    """Whole ``sumo-apf scenario`` processes of one long episode in traffic (1200 veh/h/lane):
    ours over the SUMO-driven ego, interleaved, medians."""
    walls: dict[str, list[float]] = {"improved_apf": [], "sumo": []}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(size.process_repeats):
            for kind in walls:
                args = _scenario_args(BENCH_SCENARIO, Path(tmp) / f"{kind}{k}",
                                      {"duration_s": size.long_duration_s, "planner.kind": kind})
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-m", "sumo_apf.cli", *args], check=True,
                               capture_output=True, env=_clean_env())
                walls[kind].append(time.perf_counter() - t0)
    ours, bare = statistics.median(walls["improved_apf"]), statistics.median(walls["sumo"])
    return [("long_episode_over_sumo_ego", ours / bare, "ratio",
             f"{size.long_duration_s:g} s episode at 1200 veh/h/lane, whole sumo-apf scenario "
             f"process (--no-plots), medians of {size.process_repeats}: ours {ours:.2f} s, "
             f"SUMO-driven ego {bare:.2f} s")]


def throughput_rows(size: BenchSize) -> list[tuple]:
    """Episodes per hour on one core (one episode of every axis point of the density sweep, in
    this process) and the catalogue's --quick grid in cases per second (its own local pool)."""
    from sumo_apf.batch.catalogue import run_catalogue

    walls = []
    for flow in SWEEP_DENSITIES_VPH:
        for kind in SWEEP_PLANNERS:
            t0 = time.perf_counter()
            simulate(with_planner(bench_scenario(size.duration_s, flow), kind), 0,
                     EpisodeOptions(keep_tables=False))
            walls.append(time.perf_counter() - t0)
    per_hour = 3600.0 / statistics.mean(walls)
    families = size.catalogue_families
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        result = run_catalogue(Path(tmp) / "catalogue", families=families, quick=True)
        wall = time.perf_counter() - t0
    which = "all families" if families is None else ", ".join(families)
    return [("episodes_per_hour_per_core", per_hour, "episodes/h",
             f"density sweep's episode ({size.duration_s:g} s), one of each of "
             f"{len(walls)} axis points, one process"),
            ("catalogue_cases_per_s", result.n_episodes / wall, "cases/s",
             f"sumo-apf catalogue --quick ({which}; {result.n_episodes} cases of "
             f"{len(BUILTIN_KINDS)} planners, {os.cpu_count()} workers, {wall:.1f} s with figures)")]


def sumo_step_rows(size: BenchSize) -> list[tuple]:
    """SUMO's own step under the co-simulation's settings, each switched off in turn, and at
    each sublane width (``sumo_step_lateral_<res>_us``, <res> in metres)."""
    from sumo_apf.batch.sumo_step_cost import lateral_step_costs_us, sumo_step_costs_us

    scenario = with_planner(bench_scenario(size.duration_s), "sumo")
    repeats = max(1, size.repeats // 2)
    costs = sumo_step_costs_us(scenario, repeats) | lateral_step_costs_us(scenario, repeats)
    note = (f"simulationStep alone, bench scenario (1200 veh/h/lane, SUMO-driven ego), "
            f"{size.duration_s:g} s")
    return [(f"sumo_step_{name}_us", v, "us/step", note) for name, v in costs.items()]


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
    from sumo_apf.batch.sweep import BatchOptions, run_sweep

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
            run_sweep(sweep_file, Path(tmp) / f"out{workers}", BatchOptions("local", workers))
            walls[workers].append(time.perf_counter() - t0)
    one, two = statistics.median(walls[1]), statistics.median(walls[2])
    return [("sweep_speedup_2_workers", one / two, "ratio",
             f"{2 * size.sweep_seeds} episodes of {size.sweep_duration_s:g} s; "
             f"1 worker {one:.1f} s, 2 workers {two:.1f} s")]


def _rss_mb() -> float:
    """This process's resident set size now (Linux /proc), MB."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def memory_rows(size: BenchSize) -> list[tuple]:
    """RSS growth of one process over consecutive short episodes (after a warm-up episode)."""
    scenario = bench_scenario(2.0)
    simulate(scenario, 0, EpisodeOptions(keep_tables=False))
    before = _rss_mb()
    for seed in range(size.rss_episodes):
        simulate(scenario, seed, EpisodeOptions(keep_tables=False))
    after = _rss_mb()
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return [("worker_rss_growth_mb", after - before, "MB",
             f"over {size.rss_episodes} consecutive 2 s episodes; RSS {after:.0f} MB, peak {peak_mb:.0f} MB")]


def run_bench(quick: bool, out_dir: Path) -> list[tuple]:
    """Every figure; prints a table and writes ``out_dir/bench.csv``."""
    size = QUICK if quick else FULL
    loop, per_step_us = closed_loop_rows(size)
    rows = loop + fuzzy_rows(size) + startup_rows(size) + long_episode_rows(size)
    rows += throughput_rows(size) + sumo_step_rows(size) + sweep_rows(size) + memory_rows(size)
    rows += [(f"profile_{k}_us", v, "us/step", "closed loop, per step" + (
        " (planner + mpc + fuzzy_pid + dynamics)" if k.startswith("stack") else "")
        + (", 300 veh/h/lane" if k.endswith("_300") else ", 1200 veh/h/lane"))
        for k, v in per_step_us.items()]
    report.write_csv(report.begin_outputs(out_dir) / "bench.csv", BENCH_COLUMNS,
                     [dict(zip(BENCH_COLUMNS, r)) for r in rows])
    report.commit_outputs(out_dir)
    width = max(len(r[0]) for r in rows)
    for figure, value, unit, note in rows:
        print(f"{figure:<{width}}  {value:>12.4g} {unit:<22} {note}")
    return rows
