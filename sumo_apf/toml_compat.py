"""The TOML reader: the standard library's ``tomllib`` (Python >= 3.11), else ``tomli`` (3.10),
which has the same API; :func:`read_toml_file` reads an input file with one-line errors,
:func:`reject_unknown_keys` checks its top-level keys."""
from __future__ import annotations

import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from sumo_apf.errors import InputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

__all__ = ["read_toml_file", "reject_unknown_keys", "tomllib"]


def read_toml_file(path: Path, kind: str) -> dict[str, Any]:
    """The table of a TOML input file (a UTF-8 BOM is allowed); InputError naming the file when
    it is missing, a directory, unreadable or not TOML (``kind``: "scenario", "sweep", ...)."""
    try:
        return tomllib.loads(path.read_text(encoding="utf-8-sig"))
    except FileNotFoundError:
        raise InputError(f"{path}: no such {kind} file") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a directory, not a {kind} file") from None
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"{path}: not valid TOML: {err}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"{path}: cannot read the {kind} file: {err}") from None


def reject_unknown_keys(src: str, table: Mapping[str, Any], known: Iterable[str]) -> None:
    """InputError naming the first (sorted) key of ``table`` that is not in ``known``."""
    known = tuple(known)
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise InputError(f"{src}: {unknown[0]}: unknown key (known: {', '.join(known)})")
