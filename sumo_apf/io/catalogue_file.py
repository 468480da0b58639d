"""Test-catalogue family files (TOML data, shipped in ``sumo_apf/catalogue/``) -> validated cases.

A family file::

    family = "ccrs"                      # its name (= the file's stem)
    what = "a stationary car ahead in the ego's lane"
    source = "Euro NCAP AEB Car-to-Car test protocol, CCRs"

    [grid]                               # case parameters: every combination is a case
    ego_speed_kmh = [10, 20, 30]
    overlap_pct = [100, 50]

    [quick]                              # the subset of ``--quick`` (same keys, fewer values)
    ego_speed_kmh = [50]
    overlap_pct = [100]

    [scenario]                           # a scenario file (its tables under [scenario])
    ...

    [set]                                # scenario keys from the case parameters
    "ego.speed_kmh" = "ego_speed_kmh"
    "actors.T.offset_m" = "4.0 * ego_speed_kmh / 3.6 + 4.5"

    [blocked]                            # the variant with the adjacent lane blocked
    actors = [...]                       # actors added to the scenario ([[blocked.actors]])
    set = {...}                          # more keys, as [set]

Case parameters are those of catalogue.csv (:data:`CASE_PARAMS`). ``[set]`` values are numbers,
strings, or arithmetic on the case parameters (+ - * / **, parentheses, min, max, abs) written
as a string, and ``lane_change_time_s(d, D, v_peak)``: the time a scripted lane change of D m at
peak lateral speed v_peak takes to move d m; a string that is neither a parameter nor arithmetic
stays a string. Every case's
scenario is checked like a scenario file (:mod:`sumo_apf.io.scenario`); any error is one line
naming the family file and the key.
"""
from __future__ import annotations

import ast
import copy
import itertools
import math
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sumo_apf.errors import InputError
from sumo_apf.io.packaged import packaged_tomls
from sumo_apf.io.scenario import apply_overrides, is_valid_key, parse_scenario
from sumo_apf.scripted_actors import displacement_time_s
from sumo_apf.toml_compat import read_toml_file, reject_unknown_keys

#: catalogue.csv's case-parameter columns, in order
CASE_PARAMS: tuple[str, ...] = ("ego_speed_kmh", "target_speed_kmh", "headway_m",
                                "target_decel_mps2", "lateral_speed_mps", "ttc_at_event_s",
                                "overlap_pct")
#: short names of the parameters in case labels ("v50-ov100")
_LABEL = {"ego_speed_kmh": "v", "target_speed_kmh": "vt", "headway_m": "h",
          "target_decel_mps2": "a", "lateral_speed_mps": "lat", "ttc_at_event_s": "ttc",
          "overlap_pct": "ov"}
ADJACENT = ("free", "blocked")
_KEYS = ("family", "what", "source", "grid", "quick", "scenario", "set", "blocked")
_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv, ast.Pow: operator.pow}
#: functions of [set] expressions; lane_change_time_s(d, D, v_peak): when a lane change of D m
#: at peak lateral speed v_peak has moved d m (scripted_actors.py's profile)
_FUNCS: dict[str, Callable[..., float]] = {"min": min, "max": max, "abs": abs,
                                           "lane_change_time_s": displacement_time_s}


@dataclass(frozen=True)
class Family:
    """A validated family file."""
    name: str
    what: str
    source: str
    path: Path
    cases: tuple[Case, ...]
    quick_cases: tuple[Case, ...]


@dataclass(frozen=True)
class Case:
    """One case of a family with the adjacent lane ``free`` or ``blocked``: its parameters, the
    scenario (raw, as read) and the overrides that make it."""
    family: str
    label: str
    adjacent: str
    params: tuple[tuple[str, float], ...]
    scenario: dict[str, Any]
    overrides: tuple[tuple[str, Any], ...]
    path: Path


def evaluate(expr: Any, params: Mapping[str, float], where: str) -> Any:
    """A ``[set]`` value for one case: numbers as they are, strings evaluated as arithmetic on
    ``params`` where they parse as such, other strings unchanged."""
    if not isinstance(expr, str):
        return expr
    try:
        tree = ast.parse(expr, mode="eval")
    except SyntaxError:
        return expr
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)} - set(_FUNCS)
    if isinstance(tree.body, ast.Name) and tree.body.id not in params:
        return expr  # a plain word: a string value (e.g. a planner kind)
    unknown = sorted(names - set(params))
    if unknown:
        raise InputError(f"{where}: {expr!r}: unknown case parameter {unknown[0]!r} (this "
                         f"family's: {', '.join(params)})")
    try:
        value = _eval(tree.body, params)
    except (ArithmeticError, ValueError) as e:
        raise InputError(f"{where}: {expr!r}: {e}") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: {expr!r} is not finite")
    return value


def _eval(node: ast.AST, params: Mapping[str, float]) -> float:
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
            and not isinstance(node.value, bool):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in params:
        return float(params[node.id])
    if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_eval(node.left, params), _eval(node.right, params))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        v = _eval(node.operand, params)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
            and node.func.id in _FUNCS and not node.keywords:
        return float(_FUNCS[node.func.id](*(_eval(a, params) for a in node.args)))
    raise ValueError(f"not allowed in an expression: {ast.unparse(node)!r}")


def _grid(src: str, key: str, raw: Any) -> tuple[tuple[str, tuple[float, ...]], ...]:
    if not isinstance(raw, dict) or not raw:
        raise InputError(f"{src}: {key}: expected a table of parameter = [values]")
    out = []
    for name, values in raw.items():
        if name not in CASE_PARAMS:
            raise InputError(f"{src}: {key}.{name}: not a case parameter (known: "
                             f"{', '.join(CASE_PARAMS)})")
        if not isinstance(values, list) or not values or any(
                isinstance(v, bool) or not isinstance(v, (int, float)) for v in values):
            raise InputError(f"{src}: {key}.{name}: expected a non-empty list of numbers, "
                             f"got {values!r}")
        out.append((name, tuple(float(v) for v in values)))
    return tuple(out)


def _sets(src: str, key: str, raw: Any) -> dict[str, Any]:
    if not isinstance(raw, dict):
        raise InputError(f"{src}: {key}: expected a table of \"scenario.key\" = value")
    for name in raw:
        if not is_valid_key(name):
            raise InputError(f"{src}: {key}.\"{name}\": not a scenario key or parameter")
    return dict(raw)


def label(params: Mapping[str, float]) -> str:
    """A case's name from its parameters, e.g. ``v50-ov100``."""
    return "-".join(f"{_LABEL[k]}{v:g}" for k, v in params.items())


def load_family(path: Path | str) -> Family:
    """Reads and validates a family file, building (and checking) every case's scenario."""
    path = Path(path)
    src = str(path)
    raw = read_toml_file(path, "family")
    reject_unknown_keys(src, raw, _KEYS)
    for key in ("family", "what", "source"):
        if not isinstance(raw.get(key), str) or not raw[key]:
            raise InputError(f"{src}: {key}: expected a non-empty string")
    if not isinstance(raw.get("scenario"), dict):
        raise InputError(f"{src}: scenario: expected the scenario's tables under [scenario]")
    grid = _grid(src, "grid", raw.get("grid"))
    quick = _grid(src, "quick", raw.get("quick", raw.get("grid")))
    if [k for k, _ in quick] != [k for k, _ in grid]:
        raise InputError(f"{src}: quick: must name the parameters of [grid], in its order")
    sets = _sets(src, "set", raw.get("set", {}))
    blocked = raw.get("blocked", {})
    if not isinstance(blocked, dict) or set(blocked) - {"actors", "set"}:
        raise InputError(f"{src}: blocked: expected a table with actors and set")
    blocked_actors = blocked.get("actors", [])
    if not isinstance(blocked_actors, list):
        raise InputError(f"{src}: blocked.actors: expected an array of tables")
    blocked_sets = _sets(src, "blocked.set", blocked.get("set", {}))
    name = raw["family"]

    def cases(axes: tuple[tuple[str, tuple[float, ...]], ...]) -> tuple[Case, ...]:
        out = []
        for values in itertools.product(*(v for _, v in axes)):
            params = dict(zip((k for k, _ in axes), values))
            for adjacent in ADJACENT:
                scenario = copy.deepcopy(raw["scenario"])
                todo = dict(sets)
                if adjacent == "blocked":
                    scenario["actors"] = list(scenario.get("actors", [])) + copy.deepcopy(
                        blocked_actors)
                    todo.update(blocked_sets)
                where = f"{src}: case {label(params)} ({adjacent})"
                overrides = tuple((k, evaluate(v, params, f"{where}: set.\"{k}\""))
                                  for k, v in todo.items())
                case = Case(name, label(params), adjacent, tuple(params.items()), scenario,
                            overrides, path)
                try:
                    parse_scenario(apply_overrides(scenario, dict(overrides), src), path)
                except InputError as e:
                    reason = str(e).removeprefix(f"{src}: ")
                    raise InputError(f"{where}: {reason}") from None
                out.append(case)
        return tuple(out)

    return Family(name, raw["what"], raw["source"], path, cases(grid), cases(quick))


#: the built-in families in the order the catalogue runs and reports them; files added to
#: sumo_apf/catalogue/ follow, by name
FAMILY_ORDER = ("ccrs", "ccrm", "ccrb", "cut_in", "cut_out")


def builtin_family_paths() -> dict[str, Path]:
    """The families shipped in the package (``sumo_apf/catalogue/*.toml``), by name."""
    return packaged_tomls("sumo_apf.catalogue", FAMILY_ORDER)
