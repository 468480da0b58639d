"""The compiled core's one switch: numba kernels, their per-user cache and the first run's compile.

A kernel is a plain-Python function over floats, ints and float arrays, decorated with
:func:`kernel` and its numba signature. numba compiles it to machine code the first time it is
needed and keeps the result in a per-user cache directory, so later processes load it in
milliseconds:

- a folder of ``$SUMO_APF_NUMBA_CACHE`` if set, else of ``$XDG_CACHE_HOME/sumo_apf/numba``
  (``~/.cache/...``), named by the package's and numba's versions and a hash of the package's
  folder and sources: numba checks only the calling kernel's own file, so a kernel calling one of another
  file would otherwise keep stale code after an edit or an upgrade. An explicit
  ``NUMBA_CACHE_DIR`` wins (numba's own setting, used as it is). The package's folder is never
  written, so a read-only site-packages works; numba writes each cache file under a temporary
  name and renames it, so two workers (or Dask workers of one user) that start at once are safe.
- :func:`compile_once` compiles every kernel by its signature the first time a process finds no
  marker in that folder, and says so in one line on stderr.
- ``NUMBA_DISABLE_JIT=1`` runs the same functions as plain Python: the reference for the tests
  (``kernel.py_func`` is that function in any case) and for debugging. One code path.
"""
from __future__ import annotations

import hashlib
import os
import sys
import time
from collections.abc import Callable
from importlib.metadata import version
from pathlib import Path
from typing import Any

from sumo_apf import __version__

CACHE_ENV = "SUMO_APF_NUMBA_CACHE"


def _sources_digest() -> str:
    """A hash of the package's folder and its Python sources (the kernels and everything they
    call): each installed copy compiles for itself (numba keys its files by their folder)."""
    root = Path(__file__).parent
    digest = hashlib.sha256(str(root.resolve()).encode())
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    """Where the compiled kernels are kept (the module doc)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    base = os.environ.get(CACHE_ENV) or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "sumo_apf", "numba")
    return Path(base) / f"{__version__}-numba{version('numba')}-{_sources_digest()}"


os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_dir()))

import numba  # noqa: E402  (after NUMBA_CACHE_DIR: numba reads it when first imported)
from numba.core import sigutils  # noqa: E402

_config: Any = numba.config  # numba's settings (read from the environment at its import)
if not _config.CACHE_DIR:  # numba imported before this module: point its cache here too
    _config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]

_KERNELS: list[tuple[Any, str]] = []  # (dispatcher, signature) of every kernel, in import order


def kernel(signature: str) -> Callable[[Callable[..., Any]], Any]:
    """Decorate a function as a kernel with its numba ``signature`` (e.g.
    ``"float64(float64, float64[::1])"``): compiled lazily on its first call, or by
    :func:`compile_once`, and cached (the module doc)."""
    def wrap(fn: Callable[..., Any]) -> Any:
        dispatcher = numba.njit(cache=True, nogil=True)(fn)
        _KERNELS.append((dispatcher, signature))
        return dispatcher
    return wrap


def jit_enabled() -> bool:
    """False under ``NUMBA_DISABLE_JIT=1`` (the kernels run as plain Python)."""
    return not _config.DISABLE_JIT


def compile_once() -> float:
    """Compile every kernel imported so far, once per cache folder (a marker in it), with one
    line on stderr; returns the seconds it took (0: nothing to do)."""
    if not jit_enabled() or not _KERNELS:
        return 0.0
    where = Path(_config.CACHE_DIR)
    marker = where / "compiled"
    if marker.exists():
        return 0.0
    print(f"sumo-apf: compiling the numba kernels (once after install; kept in {where})",
          file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    for dispatcher, signature in _KERNELS:
        # by the argument types alone: the key under which a call finds the compiled code
        args, _ = sigutils.normalize_signature(signature)
        dispatcher.compile(tuple(args))
    elapsed = time.perf_counter() - t0
    try:
        where.mkdir(parents=True, exist_ok=True)
        marker.touch()
    except OSError:  # an unwritable cache: numba compiles in memory each run, the run still works
        pass
    return elapsed
