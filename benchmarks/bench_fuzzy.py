"""The compiled fuzzy surface (eq 46's gain increments) against scikit-fuzzy's compute():
cost per call of each, the speed-up, and the largest error as a fraction of each output's
half-range. Prints a table.

Targets: speed-up >= 1000x, error <= 2 % of the half-range.
Usage: python benchmarks/bench_fuzzy.py [--points 1000] [--seed 0] [--timed 50]
"""
from __future__ import annotations

import argparse

from sumo_apf.control.fuzzy_pid import compare_surrogate
from sumo_apf.params import build_params


def main(argv: list[str] | None = None) -> int:
    """Run the comparison and print one row per figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1000, help="random (e, e_c) points")
    parser.add_argument("--seed", type=int, default=0, help="seed of the points")
    parser.add_argument("--timed", type=int, default=50,
                        help="points on which scikit-fuzzy's scalar compute() is timed")
    args = parser.parse_args(argv)
    result = compare_surrogate(build_params(), args.points, args.seed, n_timed=args.timed)
    targets = {"speedup": (">=", 1000.0), "max_abs_error": ("<=", 0.02)}
    print(f"{'figure':<24}{'value':>14}  target")
    for name, value in result.items():
        op, bound = targets.get(name, ("", None))
        target = "" if bound is None else f"{op} {bound:g} " + (
            "ok" if (value >= bound if op == ">=" else value <= bound) else "MISSED")
        print(f"{name:<24}{value:>14.6g}  {target}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
