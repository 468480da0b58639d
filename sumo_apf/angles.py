"""The one angle wrap of the package."""
from __future__ import annotations

import math
from typing import TypeVar

import numpy as np

_A = TypeVar("_A", float, np.ndarray)


def wrap_angle(angle_rad: _A) -> _A:
    """An angle (or array of angles) wrapped into (-pi, pi] (a float stays a float: math is
    faster than numpy on one number)."""
    if isinstance(angle_rad, float):
        return math.atan2(math.sin(angle_rad), math.cos(angle_rad))
    return np.arctan2(np.sin(angle_rad), np.cos(angle_rad))
