"""Replay a folder of failure files (a search's ``failures/*.toml``) with several planners and print
a Markdown table per space: how many of the cases each planner collides in.

    python experiments/replay_failures.py experiments/regressions --workers 2

``experiments/regressions/`` holds the avoidable failures an earlier search run found (82 cases,
their headers as that run wrote them): a fixed set to re-measure after a planner change, beside
the adaptive search, which refines towards wherever the present planner fails.
"""
from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from sumo_apf.io.scenario import load_scenario
from sumo_apf.sim.episode import simulate

PLANNERS = ("improved_apf", "sumo", "careful_driver")


def collided(task: tuple[Path, str]) -> tuple[str, str, bool]:
    """(case file stem, planner, whether it collided) of one replay at seed 0."""
    path, planner = task
    row = simulate(load_scenario(path, {"planner.kind": planner}), 0).row
    return path.stem, planner, bool(row["collision"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    tasks = [(path, planner) for path in sorted(args.folder.glob("*.toml")) for planner in PLANNERS]
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(collided, tasks))
    spaces = sorted({stem.rsplit("_", 1)[0] for stem, _, _ in results})
    print("| space | cases | " + " | ".join(f"{p} collisions" for p in PLANNERS) + " |")
    print("|---|---|" + "---|" * len(PLANNERS))
    for space in spaces:
        mine = [r for r in results if r[0].rsplit("_", 1)[0] == space]
        counts = [sum(hit for _, p, hit in mine if p == planner) for planner in PLANNERS]
        print(f"| {space} | {len(mine) // len(PLANNERS)} | " + " | ".join(map(str, counts)) + " |")


if __name__ == "__main__":
    main()
