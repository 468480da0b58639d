"""The planner's output for one step: a reference path over the MPC horizon, a target speed,
the mode, and the force breakdown for the debug record."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

LK = "LK"  # lane keeping / following
LC = "LC"  # lane changing


@dataclass(frozen=True)
class Plan:
    """Reference for the trackers. ``x_m, y_m, yaw_rad`` have N_p + 1 points: index 0 is the ego
    now, index k the point k control periods ahead (eq 39's y_ref). ``debug`` holds the force
    breakdown and, for every planner, ``focus``: the index in the snapshot's obstacles of the
    vehicle the plan reacts to (followed or yielded to; nan: none) and ``focus_r_m``: its
    influence range (nan: none)."""
    x_m: np.ndarray
    y_m: np.ndarray
    yaw_rad: np.ndarray
    target_speed_mps: float
    mode: str
    target_lane: int
    debug: dict[str, float] = field(default_factory=dict)
