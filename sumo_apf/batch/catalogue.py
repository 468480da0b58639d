"""``sumo-apf catalogue``: the built-in test catalogue for several planners, on the sweep machinery.

Families are data (``sumo_apf/catalogue/*.toml``, read by :mod:`sumo_apf.io.catalogue_file`):
each is a grid of cases, each case run with the adjacent lane free and blocked, for every planner.
One episode = (family, adjacent, case, planner), seed 0 (the catalogue's cases are deterministic:
no background traffic, scripted actors). Episodes stream into ``DIR/episodes.csv`` exactly as a
sweep's (:func:`sumo_apf.batch.sweep.run_pairs`: process pool or Dask, one appended row per
finished episode, ``resume``, error rows); at the end we write

- ``catalogue.csv``: one row per case and planner: family, case, adjacent, the case parameters
  (empty where a family has none), planner, ``outcome`` (avoided / collision / error),
  ``preventable`` (1 where ``careful_driver`` avoided the same case, 0 where it collided, empty
  where it was not run or failed), then the metrics columns;
- ``catalogue_summary.csv``: per family, adjacent and planner: n, avoided, collisions,
  preventable_collisions (collisions in cases the careful driver avoided), impact_speed_mps_mean
  (over the collisions; empty without any);
- figures (:mod:`sumo_apf.analysis.catalogue_plots`).

Everything is validated before anything is written (family files, every case's scenario,
planners, families, executor).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from sumo_apf.analysis import catalogue_plots
from sumo_apf.analysis.metrics import METRICS_COLUMNS, error_row
from sumo_apf.batch.executors import ExecutorSpec
from sumo_apf.batch.sweep import _EPISODE_LOCK, run_pairs
from sumo_apf.errors import InputError
from sumo_apf.io import report
from sumo_apf.io.catalogue_file import CASE_PARAMS, Case, Family, builtin_family_paths, load_family
from sumo_apf.io.scenario import PLANNERS, apply_overrides, parse_scenario
from sumo_apf.sim.episode import run_episode

REFERENCE = "careful_driver"
KEYS = ("family", "adjacent", "case", "planner.kind")  # episodes.csv key columns
CATALOGUE_COLUMNS: tuple[str, ...] = (
    ("family", "case", "adjacent") + CASE_PARAMS + ("planner", "outcome", "preventable")
    + tuple(c for c in METRICS_COLUMNS if c != "planner"))
SUMMARY_COLUMNS = ("family", "adjacent", "planner", "n", "avoided", "collisions",
                   "preventable_collisions", "impact_speed_mps_mean")
_SEED = 0


@dataclass(frozen=True)
class CaseTask:
    """What a worker needs for one catalogue episode (picklable)."""
    scenario: dict[str, Any]
    path: Path
    overrides: tuple[tuple[str, Any], ...]
    seed: int
    scenario_name: str
    planner: str


@dataclass(frozen=True)
class CatalogueResult:
    """Where the catalogue wrote and what it did."""
    out_dir: Path
    catalogue_csv: Path
    summary_csv: Path
    figures: tuple[Path, ...]
    n_episodes: int
    n_run: int
    n_error: int

    def __str__(self) -> str:
        return (f"{self.n_episodes} episodes ({self.n_run} run now, {self.n_error} errors) -> "
                f"{self.catalogue_csv}, {self.summary_csv}")


def run_case(task: CaseTask) -> dict[str, Any]:
    """One catalogue episode in a worker: its metrics row, or an error row (never raises)."""
    try:
        with _EPISODE_LOCK:
            scenario = parse_scenario(apply_overrides(task.scenario, dict(task.overrides),
                                                      str(task.path)), task.path)
            return run_episode(scenario, task.seed, None, plots=False)
    except Exception as e:  # an episode's failure is a result row; the catalogue goes on
        return error_row(task.scenario_name, task.planner, task.seed, e)


def _names(option: str, given: Sequence[str] | None, known: Sequence[str]) -> list[str]:
    if not given:
        return list(known)
    bad = [g for g in given if g not in known]
    if bad:
        raise InputError(f"{option}: {bad[0]!r} is not one of {', '.join(known)}")
    return list(dict.fromkeys(given))


def load_families(names: Sequence[str] | None) -> list[Family]:
    """The built-in families asked for (all by default), validated."""
    paths = builtin_family_paths()
    return [load_family(paths[n]) for n in _names("--families", names, list(paths))]


def _tasks(families: Sequence[Family], planners: Sequence[str], quick: bool
           ) -> tuple[list[tuple[tuple[tuple[str, ...], int], CaseTask]], dict[tuple, Case]]:
    pairs, cases = [], {}
    for fam in families:
        for case in fam.quick_cases if quick else fam.cases:
            for planner in planners:
                overrides = case.overrides + (("planner.kind", planner),)
                cells = (case.family, case.adjacent, case.label, planner)
                task = CaseTask(case.scenario, case.path, overrides, _SEED,
                                str(case.scenario.get("name", case.family)), planner)
                pairs.append(((cells, _SEED), task))
                cases[cells[:3]] = case
    return pairs, cases


def _outcome(status: str) -> str:
    return {"ok": "avoided", "collision": "collision"}.get(status, "error")


def catalogue_rows(episodes: Sequence[Mapping[str, Any]], cases: Mapping[tuple, Case]
                   ) -> list[dict[str, Any]]:
    """catalogue.csv's rows from episodes.csv's (module docstring)."""
    reference = {(r["family"], r["adjacent"], r["case"]): _outcome(r["status"])
                 for r in episodes if r["planner"] == REFERENCE}
    rows = []
    for r in episodes:
        key = (r["family"], r["adjacent"], r["case"])
        case = cases.get(key)
        params = dict(case.params) if case else {}
        ref = reference.get(key)
        rows.append({"family": r["family"], "case": r["case"], "adjacent": r["adjacent"],
                     **{p: params.get(p) for p in CASE_PARAMS}, "planner": r["planner"],
                     "outcome": _outcome(r["status"]),
                     "preventable": {"avoided": 1, "collision": 0}.get(ref),
                     **{c: r[c] for c in METRICS_COLUMNS if c != "planner"}})
    return rows


def summarize(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """catalogue_summary.csv's rows: per (family, adjacent, planner), in first-seen order."""
    groups: dict[tuple[str, str, str], list[Mapping[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["family"], r["adjacent"], r["planner"]), []).append(r)
    out = []
    for (family, adjacent, planner), rs in groups.items():
        hits = [r for r in rs if r["outcome"] == "collision"]
        speeds = [float(r["impact_speed_mps"]) for r in hits if r["impact_speed_mps"] != ""]
        out.append({"family": family, "adjacent": adjacent, "planner": planner, "n": len(rs),
                    "avoided": sum(r["outcome"] == "avoided" for r in rs),
                    "collisions": len(hits),
                    "preventable_collisions": sum(r["preventable"] == 1 for r in hits),
                    "impact_speed_mps_mean": sum(speeds) / len(speeds) if speeds else math.nan})
    return out


def run_catalogue(out_dir: Path, planners: Sequence[str] | None = None,
                  families: Sequence[str] | None = None, executor: str = "local",
                  workers: int | None = None, address: str | None = None, resume: bool = False,
                  quick: bool = False) -> CatalogueResult:
    """Runs the catalogue (module docstring)."""
    chosen = _names("--planners", planners, PLANNERS)
    fams = load_families(families)
    if address is not None and executor == "local":
        executor = "dask"
    spec = ExecutorSpec(executor, workers, address)
    pairs, cases = _tasks(fams, chosen, quick)
    out_dir = Path(out_dir)
    episodes_csv = out_dir / "episodes.csv"

    def prepare() -> None:
        out_dir.mkdir(parents=True, exist_ok=True)
        if not resume:
            for name in ("episodes.csv", "catalogue.csv", "catalogue_summary.csv"):
                (out_dir / name).unlink(missing_ok=True)

    episodes, n_run = run_pairs("catalogue", KEYS, pairs, episodes_csv, spec, resume, prepare,
                                worker=run_case)
    grid = {cells for (cells, _), _ in pairs}
    episodes = [r for r in episodes if tuple(r[k] for k in KEYS) in grid]
    rows = catalogue_rows(episodes, cases)
    catalogue_csv = report.write_csv(out_dir / "catalogue.csv", CATALOGUE_COLUMNS, rows)
    summary_rows = summarize(rows)
    summary_csv = report.write_csv(out_dir / "catalogue_summary.csv", SUMMARY_COLUMNS,
                                   summary_rows)
    figures = catalogue_plots.plot_catalogue(rows, out_dir)
    return CatalogueResult(out_dir, catalogue_csv, summary_csv, tuple(figures), len(rows), n_run,
                           sum(r["outcome"] == "error" for r in rows))
