"""Arrays as the numba kernels (:mod:`sumo_apf.jit`) take them: float64, one dimension,
C-contiguous and writable. numba types a strided or read-only array differently, so another
array would compile the kernel again, at run time and outside :func:`sumo_apf.jit.compile_once`."""
from __future__ import annotations

import numpy as np

_FLOAT64 = np.dtype(float)


def is_kernel_array(values) -> bool:
    """Whether ``values`` is already a kernel's array (then it is passed as it is)."""
    if type(values) is not np.ndarray or values.dtype is not _FLOAT64 or values.ndim != 1:
        return False
    flags = values.flags
    return flags.c_contiguous and flags.writeable


def kernel_array(values) -> np.ndarray:
    """``values`` (a number or an array of any shape) flattened into a kernel's array."""
    if is_kernel_array(values):
        return values
    a = np.ascontiguousarray(values, dtype=float).reshape(-1)
    return a if a.flags.writeable else a.copy()
