"""The one angle wrap of the package."""
from __future__ import annotations

from typing import TypeVar

import numpy as np

_A = TypeVar("_A", float, np.ndarray)


def wrap_angle(angle_rad: _A) -> _A:
    """An angle (or array of angles) wrapped into (-pi, pi]."""
    return np.arctan2(np.sin(angle_rad), np.cos(angle_rad))
