"""Improved repulsion, eqs (23)-(28): the threat level of an obstacle, its position repulsion and its
speed repulsion.

T_l = lambda m_ob w_ob e^{|v|} inside the influence range (23); the position repulsion
k_rp |v| cos(beta) T_l (1/d - 1/r) (-d/|d|) acts while the obstacle closes in (cos beta > 0) (24),
(25); the speed repulsion k_rv |v| T_l (1/d - 1/r) (-v/|v|) (26), (27); their sum is (28).

Conventions and documented choices:

- d = obstacle minus ego position, v = ego minus obstacle velocity (so cos beta > 0 while closing).
- (27) and (28) disagree on the sign of the speed term; the text says it "is opposite to the
  relative speed vector and decelerates the ego vehicle", so both use -v/|v|: it opposes the ego's
  closing velocity. Written as |v| cos(beta) d/|d| = (d . v) d/|d|^2 and |v| v/|v| = v, neither
  term divides by |v|, so zero relative speed is regular.
- The exponent of (23) takes |v| in m/s (Table 1's lambda = 1.18e-8 implies it); it is capped at
  ``THREAT_EXPONENT_CAP`` (|v| = 60 m/s, 216 km/h, beyond any closing speed on the road) to keep the
  force finite in floating point. d is floored at ``MIN_DISTANCE_M`` (coincident centres).
- Beyond the paper (``apf.threat_speed_cap_mps``, default 10 m/s): the exponent is capped at
  Section V's closing speed, the range Table 1's lambda was tuned on. Uncapped, T_l grows
  22000-fold from 10 to 20 m/s and the longitudinal repulsion swamps every other force (a
  stationary car at 72 km/h: ~2.4e4 N against ~320 N of attraction). A bounded obstacle potential
  as in Wolf & Burdick, "Artificial potential functions for highway driving with collision
  avoidance", ICRA 2008. 60 m/s restores the paper's form.

Scalar kernels (:mod:`sumo_apf.jit`): the obstacle terms' grid calls them per point and obstacle.
Reference: the paper, Section III, "Improved repulsion".
"""
from __future__ import annotations

import math

from sumo_apf.jit import kernel

THREAT_EXPONENT_CAP = 60.0  # cap of |v| in e^{|v|} (numerical guard, not a tunable)
MIN_DISTANCE_M = 1e-3       # floor of d in 1/d (numerical guard, not a tunable)


@kernel("f8(f8, f8, f8, f8, f8, f8, f8)")
def threat_level(d_m, r_m, v_rel_mps, mass_kg, width_m, risk_lambda, speed_cap_mps):
    """T_l = lambda m_ob w_ob e^{|v|} where d < r, else 0, eq (23); |v| capped at
    ``speed_cap_mps`` (``apf.threat_speed_cap_mps``, module doc) and at THREAT_EXPONENT_CAP."""
    if not d_m < r_m:
        return 0.0
    cap = min(speed_cap_mps, THREAT_EXPONENT_CAP)
    return risk_lambda * mass_kg * width_m * math.exp(min(abs(v_rel_mps), cap))  # eq (23)


@kernel("UniTuple(f8, 4)(f8, f8, f8, f8, f8, f8, f8, f8)")
def repulsion_parts(dx_m, dy_m, rvx_mps, rvy_mps, r_m, threat, k_rp, k_rv):
    """Position repulsion (25) and speed repulsion (27) of an obstacle on the ego, as
    (pos_x, pos_y, speed_x, speed_y); ``threat`` is T_l (23), (dx, dy) the relative position and
    (rvx, rvy) the relative velocity (the paper's vectors d and v), r the influence range, k_rp and
    k_rv the gains (Table 1)."""
    d = max(math.hypot(dx_m, dy_m), MIN_DISTANCE_M)
    if not d < r_m:
        return 0.0, 0.0, 0.0, 0.0
    reach = threat * (1.0 / d - 1.0 / r_m)
    closing = max(dx_m * rvx_mps + dy_m * rvy_mps, 0.0)  # |v| |d| cos(beta) where cos(beta) > 0
    pos = -k_rp * reach * closing / (d * d)  # eqs (24), (25): k_rp |v| cos(beta) T_l (1/d - 1/r) (-d/|d|)
    spd = -k_rv * reach                      # eqs (26), (27): k_rv |v| T_l (1/d - 1/r) (-v/|v|)
    return pos * dx_m, pos * dy_m, spd * rvx_mps, spd * rvy_mps


@kernel("UniTuple(f8, 2)(f8, f8, f8, f8, f8, f8, f8, f8)")
def repulsive_force(dx_m, dy_m, rvx_mps, rvy_mps, r_m, threat, k_rp, k_rv):
    """Total repulsion F_rep^i = (25) + (27) of an obstacle on the ego, eq (28), as (F_x, F_y)
    (the arguments as in :func:`repulsion_parts`)."""
    px, py, sx, sy = repulsion_parts(dx_m, dy_m, rvx_mps, rvy_mps, r_m, threat, k_rp, k_rv)
    return px + sx, py + sy  # eq (28)
