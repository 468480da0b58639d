"""Search-space files (TOML; the built-in ones shipped in ``sumo_apf/search_spaces/``) -> a
validated :class:`Space` that turns drawn values into scenario cases.

A space file::

    space = "lead"                        # its name (default: the file's stem)
    what = "a slow, stationary or braking car ahead"
    scenario = "base.toml"                # the base scenario, relative to this file; or its
                                          # tables inline under [scenario]
    [ranges]                              # name = [lo, hi]: drawn uniformly in between
    "ego.speed_kmh" = [40.0, 130.0]       # a scenario key or parameter: set directly
    ttc_s = [1.5, 6.0]                    # any other name: a variable of [set]
    [choices]                             # name = [value, ...]: one drawn, all equally likely
    "planner.kind" = ["improved_apf"]
    adjacent = ["free", "beside"]         # `adjacent`: each value but "free" has a table below
    [set]                                 # scenario keys from the drawn values, as in a
    "actors.T.offset_m" = "ttc_s * ego_speed_kmh / 3.6 + 4.5"   # catalogue family's [set]
    [adjacent.beside]                     # what the value "beside" adds: actors and set
    actors = [...]
    set = {...}

A name in [ranges] or [choices] that is a scenario key (``is_valid_key``) is set on the scenario
as drawn, and is a variable of [set] too where it is a plain word (``duration_s``); a dotted key's
value reaches [set] expressions under its last part with dots as underscores
(``ego.speed_kmh`` -> ``ego_speed_kmh``). Drawn continuous values are rounded to
:data:`DECIMALS` decimals, so a case's parameters, its row and its failure file agree exactly.
Everything is checked when the file is read: keys, types, ranges (finite, lo < hi), the [set]
expressions, and the scenario of the space's centre under each ``adjacent`` value. A draw that
still makes an impossible scenario (actors overlapping at t = 0, say) is an error row of the
search, with its reason, not a failure of the file.
"""
from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sumo_apf.errors import InputError
from sumo_apf.io.catalogue_file import evaluate
from sumo_apf.io.packaged import packaged_tomls
from sumo_apf.io.scenario import apply_overrides, check_one_line, is_valid_key, parse_scenario
from sumo_apf.toml_compat import read_toml_file, reject_unknown_keys

_KEYS = ("space", "what", "source", "scenario", "ranges", "choices", "set", "adjacent")
ADJACENT = "adjacent"  # the choice whose values add actors ([adjacent.<value>])
FREE = "free"  # the value of ``adjacent`` that adds nothing
DECIMALS = 3  # drawn continuous values are rounded to this many decimals
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*")


@dataclass(frozen=True)
class Dimension:
    """One drawn parameter: a range ``[lo, hi]`` (``choices`` empty) or a list of choices."""
    name: str
    lo: float = 0.0
    hi: float = 0.0
    choices: tuple[Any, ...] = ()

    @property
    def is_range(self) -> bool:
        """Whether the value is drawn from [lo, hi] (else from the choices)."""
        return not self.choices

    def value(self, u: float) -> Any:
        """The value at ``u`` in [0, 1): linear in a range, an equal share per choice."""
        if self.is_range:
            return self.clip(self.lo + u * (self.hi - self.lo))
        return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]

    def clip(self, x: float) -> float:
        """``x`` rounded to DECIMALS decimals, within [lo, hi]."""
        return min(max(round(x, DECIMALS), self.lo), self.hi)


@dataclass(frozen=True)
class Space:
    """A validated space file: its dimensions and how drawn values make a scenario."""
    name: str
    what: str
    path: Path  # the file (for messages)
    scenario: dict[str, Any]  # the base scenario, raw, as read
    scenario_path: Path  # where its relative paths are resolved from
    dimensions: tuple[Dimension, ...]
    sets: tuple[tuple[str, Any], ...]
    adjacent: Mapping[str, tuple[list[dict[str, Any]], tuple[tuple[str, Any], ...]]]

    def case(self, values: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
        """The raw scenario and the overrides that make the case of ``values`` (one per
        dimension); InputError naming the space and the key where an expression fails."""
        scenario = copy.deepcopy(self.scenario)
        todo = dict(self.sets)
        choice = values.get(ADJACENT)
        if choice is not None and choice != FREE and ADJACENT in {d.name for d in self.dimensions}:
            actors, sets = self.adjacent[choice]
            scenario["actors"] = list(scenario.get("actors", [])) + copy.deepcopy(actors)
            todo.update(sets)
        overrides = {k: v for k, v in values.items() if is_valid_key(k)}
        variables = {_variable(k): v for k, v in values.items()
                     if isinstance(v, (int, float)) and not isinstance(v, bool)}
        for key, expr in todo.items():
            overrides[key] = evaluate(expr, variables, f"{self.path}: set.\"{key}\"")
        return scenario, overrides

    def scenario_of(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """The case's raw scenario with its overrides applied (what a failure file holds)."""
        scenario, overrides = self.case(values)
        return apply_overrides(scenario, overrides, str(self.path))

    def centre(self, adjacent: str | None = None) -> dict[str, Any]:
        """The values at the middle of every range and the first of every choice (``adjacent``
        instead where given)."""
        out = {d.name: d.value(0.5) if d.is_range else d.choices[0] for d in self.dimensions}
        if adjacent is not None:
            out[ADJACENT] = adjacent
        return out


def _variable(name: str) -> str:
    """The name a drawn value has in [set] expressions."""
    return name.replace(".", "_")


def _dimensions(src: str, ranges: Any, choices: Any) -> tuple[Dimension, ...]:
    for key, table in (("ranges", ranges), ("choices", choices)):
        if not isinstance(table, dict):
            raise InputError(f"{src}: {key}: expected a table of name = [values]")
    out = []
    for name, raw in ranges.items():
        where = f"{src}: ranges.\"{name}\""
        _check_name(where, name)
        if not (isinstance(raw, list) and len(raw) == 2 and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in raw)):
            raise InputError(f"{where}: expected [lo, hi], two numbers, got {raw!r}")
        lo, hi = float(raw[0]), float(raw[1])
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError(f"{where}: expected finite lo < hi, got {raw!r}")
        out.append(Dimension(name, lo, hi))
    for name, raw in choices.items():
        where = f"{src}: choices.\"{name}\""
        _check_name(where, name)
        if name in ranges:
            raise InputError(f"{where}: also in [ranges]; a name is drawn one way")
        if not isinstance(raw, list) or not raw or any(isinstance(v, (list, dict)) for v in raw):
            raise InputError(f"{where}: expected a non-empty list of numbers or strings, "
                             f"got {raw!r}")
        for v in raw:
            if isinstance(v, str):
                check_one_line(where, v)
            elif isinstance(v, float) and not math.isfinite(v):
                raise InputError(f"{where}: {v!r} is not a finite number")
        if len({repr(v) for v in raw}) != len(raw):
            raise InputError(f"{where}: duplicate value in {raw!r}")
        out.append(Dimension(name, choices=tuple(raw)))
    if not out:
        raise InputError(f"{src}: ranges: the space has no dimension (give [ranges] or [choices])")
    return tuple(out)


def _check_name(where: str, name: str) -> None:
    if not _NAME.fullmatch(name) or ("." in name and not is_valid_key(name)):
        raise InputError(f"{where}: not a scenario key, a parameter or a variable name")
    if name == "planner.kind":
        raise InputError(f"{where}: the planners are chosen by the search (--planners), not drawn")


def _sets(src: str, key: str, raw: Any) -> tuple[tuple[str, Any], ...]:
    if not isinstance(raw, dict):
        raise InputError(f"{src}: {key}: expected a table of \"scenario.key\" = value")
    for name in raw:
        if not is_valid_key(name):
            raise InputError(f"{src}: {key}.\"{name}\": not a scenario key or parameter")
    return tuple(raw.items())


def _base_scenario(src: str, path: Path, raw: Any) -> tuple[dict[str, Any], Path]:
    """The base scenario (inline, or the file it names) and the path its own paths are
    relative to."""
    if isinstance(raw, dict):
        return raw, path
    if not isinstance(raw, str) or not raw:
        raise InputError(f"{src}: scenario: expected a scenario file's path or [scenario] tables")
    base = (path.parent / raw).resolve()
    if base.is_dir():
        raise InputError(f"{src}: scenario: {base} is a directory, not a scenario file")
    if not base.is_file():
        raise InputError(f"{src}: scenario: file not found: {base}")
    return read_toml_file(base, "scenario"), base


def _adjacent(src: str, raw: Any, dims: Sequence[Dimension]
              ) -> dict[str, tuple[list[dict[str, Any]], tuple[tuple[str, Any], ...]]]:
    if not isinstance(raw, dict):
        raise InputError(f"{src}: adjacent: expected a table of [adjacent.<value>] tables")
    dim = next((d for d in dims if d.name == ADJACENT), None)
    values = [v for v in (dim.choices if dim is not None and not dim.is_range else ()) if v != FREE]
    if dim is not None and dim.is_range:
        raise InputError(f"{src}: ranges.{ADJACENT}: {ADJACENT} is a choice ([choices]), not a range")
    out = {}
    for value in values:
        table = raw.get(value)
        if not isinstance(table, dict) or set(table) - {"actors", "set"}:
            raise InputError(f"{src}: adjacent.{value}: expected a table with actors and set "
                             f"(the value {value!r} of choices.{ADJACENT})")
        actors = table.get("actors", [])
        if not isinstance(actors, list) or not all(isinstance(a, dict) for a in actors):
            raise InputError(f"{src}: adjacent.{value}.actors: expected an array of tables")
        out[value] = (actors, _sets(src, f"adjacent.{value}.set", table.get("set", {})))
    unused = sorted(set(raw) - set(values))
    if unused:
        raise InputError(f"{src}: adjacent.{unused[0]}: not a value of choices.{ADJACENT}")
    return out


def load_space(path: Path | str) -> Space:
    """Reads and validates a space file (module docstring)."""
    path = Path(path)
    src = str(path)
    raw = read_toml_file(path, "space")
    reject_unknown_keys(src, raw, _KEYS)
    name = raw.get("space", path.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_-]+", name):
        raise InputError(f"{src}: space: expected a name of letters, digits, _ and -, got {name!r}")
    what = raw.get("what", "")
    if not isinstance(what, str):
        raise InputError(f"{src}: what: expected a string")
    check_one_line(f"{src}: what", what)
    if "scenario" not in raw:
        raise InputError(f"{src}: scenario: missing (a scenario file's path or [scenario] tables)")
    scenario, scenario_path = _base_scenario(src, path, raw["scenario"])
    dims = _dimensions(src, raw.get("ranges", {}), raw.get("choices", {}))
    space = Space(name, what, path, scenario, scenario_path, dims,
                  _sets(src, "set", raw.get("set", {})), _adjacent(src, raw.get("adjacent", {}), dims))
    adjacent = next((d for d in dims if d.name == ADJACENT), None)
    for value in adjacent.choices if adjacent is not None else (None,):
        values = space.centre(value)
        try:
            parse_scenario(space.scenario_of(values), scenario_path)
        except InputError as e:
            at = f" ({ADJACENT} = {value})" if value is not None else ""
            reason = str(e).removeprefix(f"{scenario_path}: ").removeprefix(f"{src}: ")
            raise InputError(f"{src}: at the space's centre{at}: {reason}") from None
    return space


#: the built-in spaces in the order the search runs and reports them (the catalogue's families);
#: files added to sumo_apf/search_spaces/ follow, by name
SPACE_ORDER = ("ccrs", "ccrm", "ccrb", "cut_in", "cut_out")


def builtin_space_paths() -> dict[str, Path]:
    """The spaces shipped in the package (``sumo_apf/search_spaces/*.toml``), by name."""
    return packaged_tomls("sumo_apf.search_spaces", SPACE_ORDER)
