"""The TOML reader: the standard library's ``tomllib`` (Python >= 3.11), else ``tomli`` (3.10),
which has the same API."""
from __future__ import annotations

import sys

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

__all__ = ["tomllib"]
