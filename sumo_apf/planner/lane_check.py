"""Section II's feasibility test of a lane change into a lane: its neighbours F (nearest ahead) and
R (nearest behind), their spacings S_f (6) and S_r (3), S_steer (7) and the conditions (1), (4).

Documented choices:

- S_f is taken at the ego's desired speed (the speed it drives at in the new lane, (44)); S_r at its
  current speed. Scenario 3: v_e = 20, v_f = 18 m/s gives S_f = 21 m.
- A gap is the longitudinal distance between the centres (Scenario 3's "distance between E and F",
  20 m at the start); a vehicle exactly alongside counts as R.
- A missing neighbour puts no condition and contributes 0 to S_steer (an empty lane: S_steer = 0).
- |Delta L| <= d_0 counts as Delta L = 0: the paper's reading refuses the lane change
  (``safety.dl_zero_refuses = 1``); by default the spacing is then the braking branch of (3)/(6)
  and the actual gap decides (see :mod:`sumo_apf.planner.safety_distance`).
- Beyond the paper (``safety.lc_requires_gain``, MOBIL's incentive criterion): leaving the home
  lane must gain time, see :func:`gains_time`.
- Beyond the paper (``safety.lc_rear_rss``): a faster R must still be RSS's safe distance behind
  the ego after the manoeuvre (:func:`~sumo_apf.planner.safety_distance.rear_rss_spacing_m`),
  the ego then at F's speed where F is slower (it will follow F).
- Beyond the paper (``safety.lc_overtake_rear``): an overtake must be over before a faster R
  arrives, see :func:`overtake_outruns_rear`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from sumo_apf.params import SafetyParams
from sumo_apf.planner import safety_distance as safety
from sumo_apf.planner.obstacles import ObstacleArrays
from sumo_apf.snapshot import Road


@dataclass(frozen=True)
class LaneSpacing:
    """The spacing test of one lane; gaps are inf and spacings 0 where a neighbour is missing."""
    s_r_m: float
    s_f_m: float
    gap_r_m: float
    gap_f_m: float
    feasible: bool

    @property
    def rear_clear(self) -> bool:
        """R leaves the spacing S_r that (1) asks for (no R: True)."""
        return self.gap_r_m > self.s_r_m

    @property
    def s_steer_m(self) -> float:
        """S_steer = max{S_r, S_f}, eq (7)."""
        return safety.steer_spacing_m(self.s_r_m, self.s_f_m)


NO_LANE = LaneSpacing(0.0, 0.0, math.inf, math.inf, False)  # no lane to change into


def lane_spacing(obs: ObstacleArrays, lane: int, road: Road, ego_x_m: float, ego_vx_mps: float,
                 desired_speed_mps: float, p: SafetyParams) -> LaneSpacing:
    """The spacing test of a lane change into ``lane`` now, eqs (1)-(7)."""
    front, rear = obs.neighbours(lane, road, ego_x_m)
    s_f, gap_f, ok_f = 0.0, math.inf, True
    v_end = ego_vx_mps     # the ego's speed after the manoeuvre (behind a slower F: F's, lc_rear_rss)
    if front is not None:
        v_f = float(obs.vx_mps[front])
        s_f = safety.front_spacing_m(desired_speed_mps, v_f, p)                    # eq (6)
        dl2 = safety.front_displacement_gap_m(desired_speed_mps, v_f, p)
        if safety.dl_is_zero(dl2, p) and not p.dl_zero_refuses:
            s_f = max(s_f, safety.front_braking_spacing_m(desired_speed_mps, p))
        gap_f = float(obs.x_m[front]) - ego_x_m
        v_end = min(v_end, max(v_f, 0.0))
        ok_f = safety.spacing_satisfied(gap_f, s_f, dl2, p)                        # eq (4)
    s_r, gap_r, ok_r = 0.0, math.inf, True
    if rear is not None:
        v_r = float(obs.vx_mps[rear])
        s_r = safety.rear_spacing_m(v_r, ego_vx_mps, p)                            # eq (3)
        dl1 = safety.rear_displacement_gap_m(v_r, ego_vx_mps, p)
        if safety.dl_is_zero(dl1, p) and not p.dl_zero_refuses:
            s_r = max(s_r, safety.rear_braking_spacing_m(v_r, p))
        if p.lc_rear_rss:
            s_r = max(s_r, safety.rear_rss_spacing_m(v_r, v_end, p))
        gap_r = ego_x_m - float(obs.x_m[rear])
        ok_r = safety.spacing_satisfied(gap_r, s_r, dl1, p)                        # eq (1)
    return LaneSpacing(s_r, s_f, gap_r, gap_f, ok_f and ok_r)


def closing_time_s(gap_m: float, speed_mps: float, lead_speed_mps: float) -> float:
    """The time to close a gap at a constant speed on a constant-speed lead (inf when not closing
    or without a lead, ``gap_m`` = inf)."""
    closing = speed_mps - lead_speed_mps
    return gap_m / closing if closing > 0.0 else math.inf


def gains_time(obs: ObstacleArrays, kept_lane: int, lane: int, road: Road, ego_x_m: float,
               desired_speed_mps: float, p: SafetyParams) -> bool:
    """Whether a lane change into ``lane`` gains time over staying in ``kept_lane``: the target
    lane's front vehicle is reached later, at the desired speed, than the kept lane's leader
    (centre gaps, as the spacing test) by more than d_0 / v_d, the model's standstill clearance
    (the tolerance of :func:`~sumo_apf.planner.safety_distance.dl_is_zero`) at the desired speed.
    A lane as blocked as the ego's (a stationary car level with the one ahead) gains nothing."""
    def time_to_front(in_lane: int) -> float:
        front, _ = obs.neighbours(in_lane, road, ego_x_m)
        if front is None:
            return math.inf
        return closing_time_s(float(obs.x_m[front]) - ego_x_m, desired_speed_mps,
                              float(obs.vx_mps[front]))
    kept = time_to_front(kept_lane)
    tolerance_s = p.d0_m / desired_speed_mps if desired_speed_mps > 0.0 else math.inf
    return time_to_front(lane) > kept + tolerance_s


def overtake_outruns_rear(obs: ObstacleArrays, kept_lane: int, lane: int, road: Road, ego_x_m: float,
                          desired_speed_mps: float, p: SafetyParams) -> bool:
    """Whether an overtake through ``lane`` of the kept lane's slower leader is over before the
    target lane's rear vehicle R, faster than the desired speed, has closed to RSS's safe distance
    plus d_0 (``safety.lc_overtake_rear``): at the desired speed the ego passes the leader by the
    spacing S_r (3) its return needs, the leader then its rear vehicle. No slower leader, no R or
    an R no faster: True (centre gaps, as the spacing test)."""
    leader, _ = obs.neighbours(kept_lane, road, ego_x_m)
    _, rear = obs.neighbours(lane, road, ego_x_m)
    if leader is None or rear is None:
        return True
    v_lead, v_rear = float(obs.vx_mps[leader]), float(obs.vx_mps[rear])
    if not (v_lead < desired_speed_mps < v_rear):
        return True
    pass_m = float(obs.x_m[leader]) - ego_x_m + safety.rear_spacing_m(v_lead, desired_speed_mps, p)   # eq (3)
    room_m = (ego_x_m - float(obs.x_m[rear]) - p.d0_m
              - safety.rss_gap_m(v_rear, desired_speed_mps, p.t0_s, 0.0, p.a_br_mps2, p.a_be_mps2))
    return room_m / (v_rear - desired_speed_mps) > pass_m / (desired_speed_mps - v_lead)
