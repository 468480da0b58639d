"""SUMO's sublane width (``sim.lateral_resolution_m``): SUMO's own step at each width, and the
density sweep at each width against the same sweep at 0.375 m, paired per seed.

Each folder is the output of the density sweep with the one-value axis
``sim.lateral_resolution_m`` (docs/benchmarks.md, "SUMO's lateral resolution", has the
commands). Per planner (the flows pooled) and width: SUMO's step (``simulationStep`` alone, the
bench scenario, :func:`sumo_apf.batch.sumo_step_cost.lateral_step_costs_us`), the collisions, and
for each metric the paired difference from 0.375 m (same flow, planner and seed; pairs with an
infinite value left out) as mean ± SD over the pairs. The 0.375 m row gives the sweep's own
seed-to-seed SD instead (pooled over the flows: the root mean of each flow's variance). A width
agrees with 0.375 m where it has no more collisions and every |mean difference| is within that SD;
the last column names the metrics whose mean difference is beyond twice its standard error
(SD / sqrt(pairs)): a shift that the pairing detects, however small against the seeds' spread.

    python experiments/lateral_resolution.py DIR [DIR ...] [--repeats 3]
"""
from __future__ import annotations

import argparse
import csv
import math
import statistics
from collections import defaultdict
from pathlib import Path

REFERENCE_M = 0.375
RESOLUTION_KEY = "sim.lateral_resolution_m"
METRICS = {"min_ttc_s": "min TTC (s)", "min_lat_gap_m": "passing clearance (m)",
           "min_gap_m": "min gap (m)", "lane_changes": "ego lane changes"}
PLANNERS = ("improved_apf", "classic_apf", "sumo")

Cell = tuple[str, str, str]  # (flow, planner, seed)


def read_sweep(folder: Path) -> tuple[float, dict[Cell, dict[str, str]]]:
    """(sublane width, the episode rows by (flow, planner, seed)) of one sweep folder."""
    with open(folder / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    widths = {float(r[RESOLUTION_KEY]) for r in rows}
    if len(widths) != 1:
        raise SystemExit(f"{folder}: expected one value of the axis {RESOLUTION_KEY}, got {widths}")
    return widths.pop(), {(r["traffic.flow_vph_per_lane"], r["planner.kind"], r["seed"]): r
                          for r in rows}


def _finite(text: str) -> float | None:
    value = float(text) if text else math.inf
    return value if math.isfinite(value) else None


def seed_sd(rows: dict[Cell, dict[str, str]], planner: str, metric: str) -> float:
    """The seed-to-seed SD of ``metric`` for ``planner``: root mean of the flows' variances."""
    by_flow: dict[str, list[float]] = defaultdict(list)
    for (flow, kind, _), row in rows.items():
        value = _finite(row[metric])
        if kind == planner and value is not None:
            by_flow[flow].append(value)
    return math.sqrt(statistics.mean(statistics.variance(v) for v in by_flow.values() if len(v) > 1))


def paired_differences(rows: dict[Cell, dict[str, str]], reference: dict[Cell, dict[str, str]],
                       planner: str, metric: str) -> list[float]:
    """``metric`` at this width minus at 0.375 m, for every (flow, seed) of ``planner`` in both
    where both are finite."""
    out = []
    for cell, row in rows.items():
        if cell[1] == planner and cell in reference:
            a, b = _finite(row[metric]), _finite(reference[cell][metric])
            if a is not None and b is not None:
                out.append(a - b)
    return out


def collisions(rows: dict[Cell, dict[str, str]], planner: str) -> int:
    """Episodes of ``planner`` that collided."""
    return sum(r["collision"] == "1" for (_, kind, _), r in rows.items() if kind == planner)


def table(sweeps: dict[float, dict[Cell, dict[str, str]]], step_us: dict[float, float]) -> str:
    """The markdown table (module doc)."""
    reference = sweeps[REFERENCE_M]
    head = ["width (m)", "planner", "SUMO step (µs)", "collisions", *METRICS.values(), "agrees",
            "shifted (> 2 SE)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for planner in PLANNERS:
        sds = {m: seed_sd(reference, planner, m) for m in METRICS}
        for width, rows in sorted(sweeps.items()):
            hits = collisions(rows, planner)
            n = sum(kind == planner for _, kind, _ in rows)
            cells = [f"{width:g}", planner, f"{step_us[width]:.0f}", f"{hits} / {n}"]
            if width == REFERENCE_M:
                cells += [f"seed SD {sds[m]:.2f}" for m in METRICS] + ["–", "–"]
            else:
                agrees, shifted = hits <= collisions(reference, planner), []
                for m, label in METRICS.items():
                    d = paired_differences(rows, reference, planner, m)
                    mean, sd = statistics.mean(d), statistics.stdev(d)
                    agrees &= abs(mean) <= sds[m]
                    if abs(mean) > 2 * sd / math.sqrt(len(d)):
                        shifted.append(label)
                    cells.append(f"{mean:+.2f} ± {sd:.2f}")
                cells += ["yes" if agrees else "**no**", ", ".join(shifted) or "none"]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path, help="density sweep outputs, one per width")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved rounds of the step cost")
    args = ap.parse_args()
    sweeps = dict(read_sweep(folder) for folder in args.folders)
    if REFERENCE_M not in sweeps:
        raise SystemExit(f"no folder at {RESOLUTION_KEY} = {REFERENCE_M}")

    from sumo_apf.batch.bench import bench_scenario
    from sumo_apf.batch.sumo_step_cost import lateral_step_costs_us, lateral_variant
    from sumo_apf.io.scenario import with_planner

    costs = lateral_step_costs_us(with_planner(bench_scenario(20.0), "sumo"), args.repeats,
                                  resolutions_m=sorted(sweeps))
    print(table(sweeps, {w: costs[lateral_variant(w)] for w in sweeps}))


if __name__ == "__main__":
    main()
