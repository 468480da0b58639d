"""The ``sumo-apf`` command line (CONTRACT.md): scenario, sweep, bench, gui (and params).

Exit codes: 0 success (a collision is a result), 2 bad input (one line on stderr naming the file,
the key and what is wrong; nothing written), 1 an internal error.
"""
from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path
from typing import Any, Sequence

from sumo_apf.errors import InputError
from sumo_apf.params import parse_value


#: exit status when the reader of our output went away (128 + SIGPIPE, as a shell reports it)
BROKEN_PIPE_EXIT = 141


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors are bad input (exit 2, one line)."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse hook
        raise InputError(message)


class _VersionAction(argparse.Action):
    """``--version``: ours and SUMO's (asked from libsumo only when requested)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *args: Any) -> None:
        from importlib.metadata import version

        from sumo_apf.sim.sumo_paths import sumo_version

        print(f"sumo-apf {version('sumo-apf')}, SUMO {sumo_version()}")
        parser.exit()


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


def _out_dir(args: argparse.Namespace, names: Sequence[str] = ()) -> Path:
    """``--out`` (or its default), checked writable before anything runs."""
    from sumo_apf.io.report import check_out_dir

    out = args.out or _default_out(args.file)
    check_out_dir(out, "--out", names)
    return out


def _positive_seconds(text: str) -> float:
    """An argparse type: seconds > 0 (finite)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not 0.0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected seconds > 0, got {text!r}")
    return value


def _at_least_one(text: str) -> int:
    """An argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def _check_display() -> None:
    """sumo-gui needs a display: on X11/Wayland systems one of DISPLAY, WAYLAND_DISPLAY; a local
    X display (``:N``) has its socket /tmp/.X11-unix/XN."""
    if sys.platform.startswith(("win", "darwin")):
        return
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InputError("gui: no display (DISPLAY is not set); run it on a desktop or under "
                         "xvfb-run, or use `sumo-apf scenario` headless")
    local = re.fullmatch(r":(\d+)(?:\.\d+)?", os.environ.get("DISPLAY", ""))
    if local and not os.environ.get("WAYLAND_DISPLAY") \
            and not Path(f"/tmp/.X11-unix/X{local.group(1)}").exists():
        raise InputError(f"gui: no X server on display {local.group(0)} (DISPLAY); run it on a "
                         "desktop or under xvfb-run, or use `sumo-apf scenario` headless")


def _cmd_scenario(args: argparse.Namespace) -> int:
    from sumo_apf.sim.episode import run_episode
    from sumo_apf.io.scenario import load_scenario

    scenario = load_scenario(args.file, _overrides(args.set))
    _check_seed(args.seed)
    out = _out_dir(args, ("trajectory.csv", "actors.csv", "metrics.csv"))
    row = run_episode(scenario, args.seed, out_dir=out, plots=not args.no_plots,
                      timeout_s=args.timeout)
    print(f"{scenario.name}: status {row['status']}"
          + (f" ({row['error']})" if row["error"] else "")
          + f", collision {row['collision']}, min TTC {row['min_ttc_s']} s -> {out}")
    return 0


def _cmd_gui(args: argparse.Namespace) -> int:
    from sumo_apf.sim.episode import run_episode
    from sumo_apf.io.scenario import load_scenario

    scenario = load_scenario(args.file, _overrides(args.set))
    _check_seed(args.seed)
    _check_display()
    row = run_episode(scenario, args.seed, gui=True)
    if row["status"] == "error":
        print(f"sumo-apf: error: gui: {row['error']}", file=sys.stderr)
        return 1
    print(f"{scenario.name}: status {row['status']}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from sumo_apf.batch.sweep import OUTPUT_NAMES, run_sweep

    out = _out_dir(args, OUTPUT_NAMES)
    result = run_sweep(args.file, out, args.executor, args.workers, args.address, args.resume,
                       args.timeout)
    print(result)
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from sumo_apf.batch.bench import run_bench

    from sumo_apf.io.report import check_out_dir

    out = args.out or Path("results") / "bench"
    check_out_dir(out, "--out", ("bench.csv",))
    run_bench(quick=args.quick, out_dir=out)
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
    parser.add_argument("--version", action=_VersionAction,
                        help="print the package's and SUMO's versions and exit")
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
    p.add_argument("--timeout", type=_positive_seconds, metavar="S",
                   help="wall-clock budget of the episode (default: none)")
    p.set_defaults(run=_cmd_scenario)

    p = sub.add_parser("gui", help="watch the episode live in sumo-gui")
    episode_args(p)
    p.set_defaults(run=_cmd_gui)

    p = sub.add_parser("sweep", help="run every (axis point x seed) episode of a sweep file")
    p.add_argument("file", type=Path, help="sweep file (TOML)")
    p.add_argument("--out", type=Path, help="output directory (default results/<file stem>/)")
    p.add_argument("--executor", choices=("local", "dask"), help="override the file's executor")
    p.add_argument("--workers", type=_at_least_one, help="worker processes")
    p.add_argument("--address", help="a running Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true", help="run only the pairs not yet in episodes.csv")
    p.add_argument("--timeout", type=_positive_seconds, metavar="S",
                   help="wall-clock budget of each episode (default: the file's "
                        "executor.timeout_s, else 1800)")
    p.set_defaults(run=_cmd_sweep)

    p = sub.add_parser("bench", help="measure the cost figures of bench.csv")
    p.add_argument("--quick", action="store_true", help="a shorter run (about a minute)")
    p.add_argument("--out", type=Path, help="output directory (default results/bench/)")
    p.set_defaults(run=_cmd_bench)

    p = sub.add_parser("params", help="list every parameter: dotted key, default, unit, equation")
    p.set_defaults(run=_cmd_params)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``sumo-apf``."""
    try:
        args = build_parser().parse_args(argv)
        code = args.run(args)
        sys.stdout.flush()  # inside the try: a reader gone at the last flush is a broken pipe too
        return code
    except InputError as err:
        print(f"sumo-apf: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `sumo-apf params | head`: the reader left; say nothing more
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # Python docs, "Note on SIGPIPE"
        return BROKEN_PIPE_EXIT


if __name__ == "__main__":
    sys.exit(main())
