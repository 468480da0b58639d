"""How well the ego keeps its lane's centre along the road (any road: from ``d_m``, the lateral
offset from lane 0's centre, and ``lane_index`` of trajectory.csv)."""
from __future__ import annotations

import numpy as np


def time_since_lane_change_s(time_s, mode) -> np.ndarray:
    """Per step, the time since the last step in mode ``LC`` (inf before the first)."""
    t = np.asarray(time_s, dtype=float)
    lc_times = np.where(np.asarray(mode).astype(str) == "LC", t, -np.inf)
    return t - np.maximum.accumulate(lc_times)


def lane_keeping_deviation_m(traj, lane_width_m: float, settle_s: float = 1.0) -> np.ndarray:
    """Per step, |d - the centre of the lane holding the CG| while lane keeping (mode ``LK``) at
    least ``settle_s`` after a lane change ended; nan elsewhere. (A lane change ends, by the
    paper's rule, once the footprint is inside the target lane: up to half a lane minus half the
    ego's width off its centre.)"""
    dev = np.abs(np.asarray(traj["d_m"], dtype=float)
                 - lane_width_m * np.asarray(traj["lane_index"], dtype=float))
    keeping = (np.asarray(traj["mode"]).astype(str) == "LK") & (
        time_since_lane_change_s(traj["time_s"], traj["mode"]) >= settle_s)
    return np.where(keeping, dev, np.nan)
