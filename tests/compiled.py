"""The check every kernel's test makes: the compiled kernel gives the plain-Python function's
results (``kernel.py_func``; the same function under NUMBA_DISABLE_JIT=1)."""
from __future__ import annotations

import copy
from typing import Any

import numpy as np


def assert_compiled_matches_python(kernel: Any, *args: Any, rtol: float = 1e-12,
                                   atol: float = 1e-12) -> Any:
    """Run ``kernel`` compiled and as plain Python on copies of ``args``; assert the results and
    the arrays it writes into agree (allclose, booleans exactly); return the compiled result."""
    plain = getattr(kernel, "py_func", kernel)
    args_c, args_p = copy.deepcopy(args), copy.deepcopy(args)
    got, want = kernel(*args_c), plain(*args_p)
    for g, w in zip(_leaves((got, args_c)), _leaves((want, args_p)), strict=True):
        if np.asarray(w).dtype == bool:
            np.testing.assert_array_equal(g, w)
        else:
            np.testing.assert_allclose(g, w, rtol=rtol, atol=atol)
    return got


def _leaves(value: Any) -> list:
    """The numbers and arrays in nested tuples."""
    if isinstance(value, tuple):
        return [leaf for v in value for leaf in _leaves(v)]
    return [] if value is None else [value]
