"""Safety-distance models of the paper's Section II, eqs (1)-(8): the lane-changing initial spacings
S_r (rear vehicle R), S_f (front vehicle F), S_steer, and the longitudinal braking distance S_brake.

Reading of the paper (each a documented choice; the paper is ambiguous here):

- Speeds stay constant during the lane change (Section II: the driver "maintain[s] a constant speed in
  the longitudinal direction"), so the double integrals of the accelerations in (2) and (5) vanish and
  Delta L = (v_1 - v_2) t, with t = ``SafetyParams.lc_time_s`` the lane-change duration.
- "L" in (3)/(6) is the longitudinal displacement during the manoeuvre, so L_e < L_r <=> v_e < v_r.
  (3) puts L_e = L_r in its braking branch; (6) leaves L_f = L_e open and we put it in the braking
  branch too (the larger, conservative value). Scenario 3's S_f = 21 m is the Delta L_2 branch:
  (20 - 18) * 2.5 + 20 * 0.8 = 5 + 16 m.
- "If Delta L = 0 ... E also must give up the steering": :func:`spacing_satisfied` refuses a lane
  change where |Delta L| <= d_0, whatever the gap: a displacement difference within the model's own
  standstill clearance counts as none. A tolerance is needed because (3) and (6) jump at
  Delta L = 0 (S_r from the braking branch, 20.1 m for R at 10 m/s, down to v_r t_0 = 8 m for R
  a little faster than E): a speed controller that settles 0.2 m/s below a neighbour's speed would
  otherwise change lane in Scenario 2. d_0 = 3 m over t = 2.5 s is 1.2 m/s. That is the paper's
  reading, kept behind ``safety.dl_zero_refuses = 1``; by default (0, beyond the paper) the gap is
  tested against the braking branch of (3)/(6) instead (the larger spacing, what the neighbour
  needs to stop), so a car 120 m ahead at about the ego's speed does not block an overtake.
- Speeds are longitudinal speeds, clamped at 0 (no reversing vehicles on the road).
- (8) is negative where the leader is much faster than the follower (it escapes); it is clamped
  at 0 (no braking distance is needed).

Units: m, s, m/s, m/s^2. Reference: the paper, Section II, "Safety distance model".
"""
from __future__ import annotations

import numpy as np

from sumo_apf.params import SafetyParams


def rear_displacement_gap_m(v_r_mps: float, v_e_mps: float, p: SafetyParams) -> float:
    """Delta L_1 = L_r - L_e over the lane change, eq (2) at constant speeds."""
    return (max(v_r_mps, 0.0) - max(v_e_mps, 0.0)) * p.lc_time_s  # eq (2)


def rear_spacing_m(v_r_mps: float, v_e_mps: float, p: SafetyParams) -> float:
    """Initial spacing S_r the rear vehicle R needs behind the ego, eq (3)."""
    v_r = max(v_r_mps, 0.0)
    dl1 = rear_displacement_gap_m(v_r, v_e_mps, p)
    if dl1 > 0.0:                                           # L_e < L_r: R closes in, eq (3) top
        return dl1 + v_r * p.t0_s
    return rear_braking_spacing_m(v_r, p)


def rear_braking_spacing_m(v_r_mps: float, p: SafetyParams) -> float:
    """The braking branch of (3): v_r^2 / (2 a_br) + d_0 + v_r t_0."""
    v_r = max(v_r_mps, 0.0)
    return v_r * v_r / (2.0 * p.a_br_mps2) + p.d0_m + v_r * p.t0_s  # L_e >= L_r, eq (3) bottom


def front_displacement_gap_m(v_e_mps: float, v_f_mps: float, p: SafetyParams) -> float:
    """Delta L_2 = L_e - L_f over the lane change, eq (5) at constant speeds."""
    return (max(v_e_mps, 0.0) - max(v_f_mps, 0.0)) * p.lc_time_s  # eq (5)


def front_spacing_m(v_e_mps: float, v_f_mps: float, p: SafetyParams) -> float:
    """Initial spacing S_f the ego needs behind the front vehicle F, eq (6)."""
    v_e = max(v_e_mps, 0.0)
    dl2 = front_displacement_gap_m(v_e, v_f_mps, p)
    if dl2 > 0.0:                                           # L_f < L_e: E closes in, eq (6) top
        return dl2 + v_e * p.t0_s
    return front_braking_spacing_m(v_e, p)


def front_braking_spacing_m(v_e_mps: float, p: SafetyParams) -> float:
    """The braking branch of (6): v_e^2 / (2 a_be) + d_0 + v_e t_0."""
    v_e = max(v_e_mps, 0.0)
    return v_e * v_e / (2.0 * p.a_be_mps2) + p.d0_m + v_e * p.t0_s  # L_f >= L_e, eq (6) bottom


def steer_spacing_m(s_r_m: float, s_f_m: float) -> float:
    """S_steer = max{S_r, S_f}, eq (7)."""
    return max(s_r_m, s_f_m)  # eq (7)


def dl_is_zero(delta_l_m: float, p: SafetyParams) -> bool:
    """|Delta L| <= d_0: the displacement difference counts as zero (module doc)."""
    return abs(delta_l_m) <= p.d0_m


def spacing_satisfied(gap_m: float, spacing_m: float, delta_l_m: float, p: SafetyParams) -> bool:
    """Conditions (1)/(4): the gap exceeds the spacing; with ``safety.dl_zero_refuses`` also Delta L
    is not zero (Section II: with Delta L = 0 "the lane-changing conditions will not be
    available"; |Delta L| <= d_0 counts as zero)."""
    refused = bool(p.dl_zero_refuses) and dl_is_zero(delta_l_m, p)
    return gap_m > spacing_m and not refused  # eqs (1), (4)


def braking_distance_m(v_follow_mps, v_lead_mps, a_follow_mps2, a_lead_mps2, t_t_s):
    """S_brake the follower needs behind its leader, eq (8), clamped at 0; broadcasts over arrays.

    For the ego behind OB: ``braking_distance_m(v_e, v_ob, a_be, a_ob, T_t)``."""
    v_f = np.maximum(v_follow_mps, 0.0)
    v_l = np.maximum(v_lead_mps, 0.0)
    s = v_f * v_f / (2.0 * a_follow_mps2) + (v_f - v_l) * t_t_s - v_l * v_l / (2.0 * a_lead_mps2)  # eq (8)
    return np.maximum(s, 0.0)
