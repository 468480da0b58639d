"""The speed the road's curves allow (beyond the paper, whose road is straight).

On a curve of curvature kappa a vehicle at speed v needs the lateral acceleration a_y = v^2 kappa;
within the comfort bound a_y,c it may drive v_c = sqrt(a_y,c / |kappa|). Looking ahead, the speed
allowed now is the lowest over the road ahead of sqrt(v_c(s')^2 + 2 b (s' - s)): each curve's
speed is reached by its start at the deceleration b. The preview reaches as far as braking from
the desired speed at b takes (plus the curvature's averaging window). Parameters: CurveParams.
"""
from __future__ import annotations

import math

import numpy as np

from sumo_apf.frenet import CURVATURE_WINDOW_M, ReferenceLine
from sumo_apf.params import CurveParams

_MIN_CURVATURE_1PM = 1e-9  # below it a road counts as straight (no limit)
_SAMPLE_M = 2.0  # the road ahead is sampled this finely (a quarter of the curvature's window)


def curve_speed_limit_mps(line: ReferenceLine, s_m: float, desired_mps: float,
                          p: CurveParams) -> float:
    """The speed the curves from ``s_m`` on allow (inf: none, or the limit is switched off)."""
    if p.ay_comfort_mps2 <= 0.0 or line.straight:
        return math.inf
    preview = desired_mps ** 2 / (2.0 * p.decel_mps2) + CURVATURE_WINDOW_M
    s = s_m + np.arange(0.0, preview + _SAMPLE_M, _SAMPLE_M)
    kappa = np.abs(line.curvature(s))
    curved = kappa > _MIN_CURVATURE_1PM
    if not curved.any():
        return math.inf
    allowed_sq = p.ay_comfort_mps2 / kappa[curved] + 2.0 * p.decel_mps2 * (s[curved] - s_m)
    return float(math.sqrt(allowed_sq.min()))
