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
- Beyond the paper (``safety.lc_rear_rss``): a rear vehicle faster than the ego must still be
  RSS's safe distance behind it once the manoeuvre is over (:func:`rear_rss_spacing_m`; RSS:
  Shalev-Shwartz, Shammah & Shashua 2017); the top branch of (3) leaves it v_r t_0, from which a
  car closing at highway speeds cannot stop.

Units: m, s, m/s, m/s^2. Reference: the paper, Section II, "Safety distance model".
"""
from __future__ import annotations

from sumo_apf.jit import kernel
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


def rss_gap_m(v_mps: float, v_lead_mps: float, response_s: float, accel_mps2: float, brake_mps2: float,
              lead_brake_mps2: float) -> float:
    """RSS's safe longitudinal distance (Shalev-Shwartz et al. 2017, Definition 1), clamped at 0:
    d_min = v rho + a rho^2 / 2 + (v + a rho)^2 / (2 b_min) - v_l^2 / (2 b_max), the bumper gap from
    which the rear car (speed v, accelerating at up to a = ``accel_mps2`` over its response time
    rho, then braking at b_min = ``brake_mps2``) stops behind a front car at v_l braking at up to
    b_max = ``lead_brake_mps2``."""
    v, v_lead = max(v_mps, 0.0), max(v_lead_mps, 0.0)
    v_resp = v + response_s * accel_mps2
    d = (v * response_s + 0.5 * accel_mps2 * response_s * response_s + v_resp * v_resp / (2.0 * brake_mps2)
         - v_lead * v_lead / (2.0 * lead_brake_mps2))
    return max(d, 0.0)


def rear_rss_spacing_m(v_r_mps: float, v_e_mps: float, p: SafetyParams) -> float:
    """Beyond the paper (``safety.lc_rear_rss``): the initial spacing a rear vehicle R faster than
    the ego needs so that the gap left after the lane change, ΔL_1 (2) less, is still RSS's safe
    distance of R behind the ego (R's response t_0 at constant speed, braking at a_br; the ego
    braking at a_be) plus d_0: ΔL_1 + d_min + d_0; 0 where R is not faster (the braking branch
    of (3) holds)."""
    dl1 = rear_displacement_gap_m(v_r_mps, v_e_mps, p)                       # eq (2)
    if dl1 <= 0.0:
        return 0.0
    return dl1 + rss_gap_m(v_r_mps, v_e_mps, p.t0_s, 0.0, p.a_br_mps2, p.a_be_mps2) + p.d0_m


@kernel("f8(f8, f8, f8, f8, f8)")
def braking_distance_m(v_follow_mps, v_lead_mps, a_follow_mps2, a_lead_mps2, t_t_s):
    """S_brake the follower needs behind its leader, eq (8), clamped at 0 (a kernel).

    For the ego behind OB: ``braking_distance_m(v_e, v_ob, a_be, a_ob, T_t)``."""
    v_f = max(v_follow_mps, 0.0)
    v_l = max(v_lead_mps, 0.0)
    s = v_f * v_f / (2.0 * a_follow_mps2) + (v_f - v_l) * t_t_s - v_l * v_l / (2.0 * a_lead_mps2)  # eq (8)
    return max(s, 0.0)
