"""The ``sumo-apf`` command line (CONTRACT.md): scenario, sweep, bench, gui (and params, export).

Exit codes: 0 success (a collision is a result), 2 bad input (one line on stderr naming the file,
the key and what is wrong; nothing written), 1 an internal error.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Sequence

from sumo_apf.errors import InputError
from sumo_apf.params import parse_value


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors are bad input (exit 2, one line)."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse hook
        raise InputError(message)


def _overrides(pairs: Sequence[str]) -> dict[str, Any]:
    """``--set KEY=VALUE`` pairs as a dict (values read as TOML: 12, 0.5, true, improved_apf)."""
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--set {pair!r}: expected KEY=VALUE")
        out[key.strip()] = parse_value(value.strip())
    return out


def _check_seed(seed: int) -> None:
    from sumo_apf.io.scenario import MAX_SEED

    if not 0 <= seed <= MAX_SEED:
        raise InputError(f"--seed: {seed} is not in 0..{MAX_SEED}")


def _default_out(path: Path) -> Path:
    return Path("results") / path.stem


def _cmd_scenario(args: argparse.Namespace) -> int:
    from sumo_apf.sim.episode import run_episode
    from sumo_apf.io.scenario import load_scenario

    scenario = load_scenario(args.file, _overrides(args.set))
    _check_seed(args.seed)
    out = args.out or _default_out(args.file)
    row = run_episode(scenario, args.seed, out_dir=out, plots=not args.no_plots)
    print(f"{scenario.name}: status {row['status']}"
          + (f" ({row['error']})" if row["error"] else "")
          + f", collision {row['collision']}, min TTC {row['min_ttc_s']} s -> {out}")
    return 0


def _cmd_gui(args: argparse.Namespace) -> int:
    from sumo_apf.sim.episode import run_episode
    from sumo_apf.io.scenario import load_scenario

    scenario = load_scenario(args.file, _overrides(args.set))
    _check_seed(args.seed)
    row = run_episode(scenario, args.seed, gui=True)
    print(f"{scenario.name}: status {row['status']}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from sumo_apf.batch.sweep import run_sweep

    result = run_sweep(args.file, args.out, args.executor, args.workers, args.address, args.resume)
    print(result)
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from sumo_apf.batch.bench import run_bench

    run_bench(quick=args.quick, out_dir=args.out or Path("results") / "bench")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from sumo_apf.params import Params
    from sumo_apf.sim.network import load_network

    try:
        from sumo_apf.io.commonroad_export import export_commonroad
        import commonroad  # noqa: F401 - the optional extra
    except ImportError:
        print("sumo-apf: error: export commonroad needs commonroad-io: "
              "pip install 'sumo-apf[commonroad]'", file=sys.stderr)
        return 1
    if not args.run_dir.is_dir():
        raise InputError(f"{args.run_dir}: not a directory (expected the output folder of "
                         f"'sumo-apf scenario')")
    net = load_network()
    out = export_commonroad(args.run_dir, net.road, net.length_m, Params().vehicle,
                            name=args.run_dir.resolve().name)
    print(f"-> {out}")
    return 0


def _cmd_params(args: argparse.Namespace) -> int:
    from sumo_apf.params import describe

    print("| key | default | unit | equation | meaning |")
    print("|---|---|---|---|---|")
    for r in describe():
        print(f"| `{r['key']}` | {r['default']:g} | {r['unit']} | {r['eq']} | {r['doc']} |")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every command."""
    parser = _Parser(prog="sumo-apf", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def episode_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("file", type=Path, help="scenario file (TOML)")
        p.add_argument("--seed", type=int, default=0, help="SUMO --seed and our generator's seed")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a parameter or scenario key by its dotted name")

    p = sub.add_parser("scenario", help="run one episode headless")
    episode_args(p)
    p.add_argument("--out", type=Path, help="output directory (default results/<file stem>/)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.set_defaults(run=_cmd_scenario)

    p = sub.add_parser("gui", help="watch the episode live in sumo-gui")
    episode_args(p)
    p.set_defaults(run=_cmd_gui)

    p = sub.add_parser("sweep", help="run every (axis point x seed) episode of a sweep file")
    p.add_argument("file", type=Path, help="sweep file (TOML)")
    p.add_argument("--out", type=Path, help="output directory (default results/<file stem>/)")
    p.add_argument("--executor", choices=("local", "dask"), help="override the file's executor")
    p.add_argument("--workers", type=int, help="worker processes")
    p.add_argument("--address", help="a running Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true", help="run only the pairs not yet in episodes.csv")
    p.set_defaults(run=_cmd_sweep)

    p = sub.add_parser("bench", help="measure the cost figures of bench.csv")
    p.add_argument("--quick", action="store_true", help="a shorter run (about a minute)")
    p.add_argument("--out", type=Path, help="output directory (default results/bench/)")
    p.set_defaults(run=_cmd_bench)

    p = sub.add_parser("export", help="write an episode's output folder in another format")
    p.add_argument("format", choices=("commonroad",), help="commonroad: CommonRoad scenario XML")
    p.add_argument("run_dir", type=Path, help="the output folder of 'sumo-apf scenario'")
    p.set_defaults(run=_cmd_export)

    p = sub.add_parser("params", help="list every parameter: dotted key, default, unit, equation")
    p.set_defaults(run=_cmd_params)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``sumo-apf``."""
    try:
        args = build_parser().parse_args(argv)
        return args.run(args)
    except InputError as err:
        print(f"sumo-apf: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
