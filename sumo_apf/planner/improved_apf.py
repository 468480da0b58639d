"""The paper's improved APF planner (Sections II-III, eq (44)): safety distances, influence ranges,
repulsion, attraction and road field combined into the resultant (32), the LC/LK decision, the
target speed (44) and a reference path over the MPC horizon.

One step (``plan``): the candidate lane's spacing test (1)-(7) gives S_steer; the obstacles' terms at
the ego (22)-(28); the leader in the kept lane and whether the ego is in its range r (22); the
decision (see :mod:`sumo_apf.planner.decision`); the target speed (44); the goal on the target lane;
the path of the resultant (see :mod:`sumo_apf.planner.path`).

Beyond the paper, each behind a parameter that switches it off:

- The longitudinal layers of :mod:`sumo_apf.planner.speed_reference` (``speed.acc_enabled``): the
  target speed follows the leader of the state's lane (the kept lane in LK, the target lane in LC)
  with a time gap inside ISO 15622's comfort limits; in LK with a lane change open it defers
  braking for a slower, non-braking leader to the decision, which is then due once a comfortable
  stop would no longer do (:meth:`ImprovedApfPlanner._beyond_comfort`); it brakes comfortably for
  a vehicle the planned footprint would touch or that cuts in, and fully where the gap to a
  vehicle in the ego's path is what braking needs and steering cannot clear it (in LK; in LC where
  clearing it laterally would need more than ``apf.path_ay_urgent_g``). The path is rolled out at
  the reference's current acceleration. Off: (44)'s step, and the target capped at the speed of a
  vehicle the planned footprint would touch (the path planned again at the capped speed).
- The longitudinal guard and the held emergency brake of :mod:`sumo_apf.planner.speed_reference`
  (``speed.rss_guard``, ``speed.aeb_release_share``): within RSS's d_min of the leader the
  decision of (44) is due as well, and no lane change is begun while the emergency brake is held.
- An overtake is begun only where it is over before a faster rear car of the target lane arrives
  (``safety.lc_overtake_rear``, :func:`~sumo_apf.planner.lane_check.overtake_outruns_rear`).
- A lane change that must brake (steering alone cannot clear the vehicle ahead) is begun only
  where the target lane's rear vehicle could stop behind a stopped ego (``safety.lc_braking_rear``).
- A lane change turns back (``safety.lc_abort``, :meth:`ImprovedApfPlanner._aborts`) when its
  target lane's rear gap closes while the ego's centre is still in the lane it left.
- An urgency-scaled lateral bound: in LC the path's lateral-acceleration bound is what clearing the
  vehicle ahead before contact needs, between ``apf.path_ay_max_g`` and ``apf.path_ay_urgent_g``,
  and the heading bound rises with it to the move's peak lateral speed, up to
  ``apf.path_heading_urgent_deg`` (:func:`urgent_heading_rad`).
- The path options of :class:`sumo_apf.planner.path.PathLimits` and the edge margin
  ``apf.edge_margin_m``.
"""
from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from sumo_apf.footprint import half_extents
from sumo_apf.params import G_MPS2, Params
from sumo_apf.planner import attraction
from sumo_apf.planner.decision import (
    DecisionInputs,
    DecisionState,
    candidate_lane,
    next_state,
    target_speed_mps,
)
from sumo_apf.planner.lane_check import NO_LANE, LaneSpacing, gains_time, lane_spacing, overtake_outruns_rear
from sumo_apf.planner.obstacles import CutInWatch, ObstacleArrays, bumper_gaps_m, lateral_overlap, touched_ahead
from sumo_apf.planner.path import PathLimits, drivable_band_m, roll_out, speed_profile
from sumo_apf.planner.plan import LC, LK, Plan, PlanDebug, SpeedRecord
from sumo_apf.planner.resultant import ImprovedField, ObstacleModel
from sumo_apf.planner.safety_distance import braking_distance_m, rss_gap_m
from sumo_apf.planner.speed_reference import Lead, SpeedReference, comfortable_stop_suffices, ego_centre_x_m, path_leads
from sumo_apf.snapshot import Snapshot

LATERAL_CLEARANCE_M = 0.2  # lateral room the urgency test asks for beyond the footprints' contact


def bang_bang_accel_mps2(dy_m: float, move_m: float, t_s: float) -> float:
    """The acceleration a of a lateral move over ``move_m`` (accelerate at a to half-way, brake at a
    to the end, from rest) that has covered ``dy_m`` (<= move_m) after ``t_s``."""
    if dy_m <= 0.0:
        return 0.0
    if dy_m <= 0.5 * move_m:
        return 2.0 * dy_m / (t_s * t_s)
    root = 2.0 * math.sqrt(move_m) - math.sqrt(2.0 * (move_m - dy_m))
    return (root / t_s) ** 2


def urgent_heading_rad(ay_move_m2ps2: float, speed_mps: float, comfort_rad: float, cap_rad: float) -> float:
    """The heading bound of an urgent lane change: that of the peak lateral speed sqrt(a_y D) of its
    move (``ay_move_m2ps2`` = a_y D), at least ``comfort_rad``, at most ``cap_rad`` (<= comfort: off)."""
    if cap_rad <= comfort_rad or speed_mps <= 0.0:
        return comfort_rad
    sin_peak = math.sqrt(max(ay_move_m2ps2, 0.0)) / speed_mps
    return min(max(math.asin(min(sin_peak, 1.0)), comfort_rad), cap_rad)


class _Bounds(NamedTuple):
    """A plan's bounds for its debug record: the footprint's speed cap (nan: none), the path's
    lateral-acceleration bound and the lateral acceleration its lane change needs."""
    speed_cap_mps: float
    path_ay_max_mps2: float
    lateral_need_mps2: float


class ImprovedApfPlanner:
    """Improved APF planner: ``plan(snapshot) -> Plan``; its only state is the LC/LK mode."""

    def __init__(self, params: Params, dt_s: float):
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be positive, got {dt_s!r}")
        self._p = params
        self._dt = dt_s
        self._limits = PathLimits.of(params)
        # the urgency-scaled lateral bound's ceiling (apf.path_ay_urgent_g, at least the comfort bound)
        self._urgent_ay_mps2 = max(params.apf.path_ay_urgent_g * G_MPS2, self._limits.ay_max_mps2)
        self._model = ObstacleModel(params)
        self._t_s = np.arange(params.mpc.n_p + 1) * dt_s  # the path points' times
        self._state: DecisionState | None = None
        self._speed = SpeedReference(params, dt_s)

    def reset(self) -> None:
        """Forget the mode (the next plan starts in LK on the ego's lane) and the speed reference."""
        self._state = None
        self._speed.reset()

    def _spacing(self, obs: ObstacleArrays, lane: int | None, snap: Snapshot) -> LaneSpacing:
        """Spacing test of a lane change into ``lane`` now (none: :data:`NO_LANE`)."""
        if lane is None:
            return NO_LANE
        return lane_spacing(obs, lane, snap.road, snap.ego.x_m, snap.ego.earth_velocity[0],
                            snap.desired_speed_mps, self._p.safety)

    def _release_range_m(self, leader_vx_mps: float, desired_mps: float) -> float:
        """The leader's zone-I range (19) were the ego at its desired speed: following ends beyond it."""
        sp = self._p.safety
        s_brake = float(braking_distance_m(desired_mps, leader_vx_mps, sp.a_be_mps2, sp.a_ob_mps2, sp.t_t_s))
        rho0 = float(self._model.turning.radius_m(desired_mps - leader_vx_mps))       # eq (17)
        return s_brake + self._p.apf.k_b * rho0  # eq (19) at v_e = desired speed

    def _beyond_comfort(self, obs: ObstacleArrays, leader: int, snap: Snapshot) -> bool:
        """Beyond the paper (with ``speed.acc_enabled``): stopping the closing on the leader (at
        its present speed) would need more than the comfortable deceleration
        (``speed.comfort_decel_mps2``), or the gap is within the longitudinal guard
        (``speed.rss_guard``). The decision of (44) is then due whatever d and r say: the ACC
        defers braking to it only until here."""
        sp, veh, ego = self._p.speed, self._p.vehicle, snap.ego
        if not sp.acc_enabled:
            return False
        gap = float(bumper_gaps_m(obs, ego_centre_x_m(ego, veh), ego.yaw_rad, veh.length_m, veh.width_m)[leader])
        v_lead = float(obs.vx_mps[leader])
        return (not comfortable_stop_suffices(gap, ego.speed_mps, v_lead, sp)
                or gap <= self._speed.guard_m(ego.speed_mps, Lead(gap, v_lead)))

    def _decide(self, state: DecisionState, obs: ObstacleArrays, snap: Snapshot
                ) -> tuple[DecisionState, int | None, LaneSpacing]:
        """One step of the LC/LK decision, with the candidate lane and its spacing test."""
        road, ego, v_d = snap.road, snap.ego, snap.desired_speed_mps
        lane = candidate_lane(state, snap.home_lane, road.n_lanes)
        spacing = self._spacing(obs, lane, snap)
        if state.mode == LK and self._speed.holding:     # no lane change begun under a held brake
            spacing = dataclasses.replace(spacing, feasible=False)
        leaving_home = state.mode == LK and state.lane == snap.home_lane != lane
        if lane is not None and leaving_home and self._p.safety.lc_requires_gain \
                and spacing.feasible and not gains_time(obs, state.lane, lane, road, ego.x_m, v_d,
                                                         self._p.safety):
            spacing = dataclasses.replace(spacing, feasible=False)    # MOBIL's incentive criterion
        if lane is not None and leaving_home and self._p.safety.lc_overtake_rear and spacing.feasible \
                and not overtake_outruns_rear(obs, state.lane, lane, road, ego.x_m, v_d, self._p.safety):
            spacing = dataclasses.replace(spacing, feasible=False)    # the overtake outruns R
        if lane is not None and state.mode == LK and self._p.safety.lc_braking_rear and spacing.feasible \
                and not self._rear_holds_braking(obs, lane, snap):
            spacing = dataclasses.replace(spacing, feasible=False)    # R could not stop behind it
        leader = self._leader(obs, state.lane, snap)
        in_range = near = False
        if leader is not None:
            evx, evy = ego.earth_velocity
            d, r = self._model.range_now(obs, leader, spacing.s_steer_m, ego.x_m, ego.y_m, evx, evy)
            in_range = d <= r                                                        # eq (44): d <= r
            in_range = in_range or self._beyond_comfort(obs, leader, snap)
            near = d <= self._release_range_m(float(obs.vx_mps[leader]), v_d)
        _, half_w = half_extents(ego.yaw_rad, self._p.vehicle.length_m, self._p.vehicle.width_m)
        in_lane = road.inside_lane(state.lane, ego.y_m, float(half_w))
        new = next_state(state, DecisionInputs(snap.home_lane, lane, spacing.feasible, in_range, near,
                                               bool(in_lane)))
        if new.mode == LC and state.mode == LC and self._aborts(obs, new.lane, spacing, snap):
            new = DecisionState(LC, road.lane_of(ego.y_m))   # back to the lane it left
        return new, lane, spacing

    def _rear_holds_braking(self, obs: ObstacleArrays, lane: int, snap: Snapshot) -> bool:
        """Beyond the paper (``safety.lc_braking_rear``): a lane change into ``lane`` that steering
        cannot make clear the vehicle ahead within the urgent lateral bound, so that the ego will
        brake during it, leaves the target lane's rear vehicle RSS's distance to a stopped ego plus
        d_0 (centre gaps, as the spacing test); True where steering can clear it or there is no
        rear vehicle."""
        p, ego, veh = self._p, snap.ego, self._p.vehicle
        gaps = bumper_gaps_m(obs, ego_centre_x_m(ego, veh), ego.yaw_rad, veh.length_m, veh.width_m)
        if self._lateral_need_mps2(obs, gaps, snap, DecisionState(LC, lane)) <= self._urgent_ay_mps2:
            return True
        _, rear = obs.neighbours(lane, snap.road, ego.x_m)
        if rear is None:
            return True
        sp = p.safety
        stop_m = rss_gap_m(float(obs.vx_mps[rear]), 0.0, sp.t0_s, 0.0, sp.a_br_mps2, sp.a_be_mps2) + sp.d0_m
        return ego.x_m - float(obs.x_m[rear]) > stop_m

    def _aborts(self, obs: ObstacleArrays, target: int, spacing: LaneSpacing, snap: Snapshot) -> bool:
        """Beyond the paper (``safety.lc_abort``): the lane change under way turns back, its
        target lane's rear gap having closed, while the ego's centre is still in the lane it left
        and that lane's leader is beyond the longitudinal guard."""
        ego, veh = snap.ego, self._p.vehicle
        origin = snap.road.lane_of(ego.y_m)
        if not self._p.safety.lc_abort or origin == target or spacing.rear_clear:
            return False
        leader = self._leader(obs, origin, snap)
        if leader is None:
            return True
        gap = float(bumper_gaps_m(obs, ego_centre_x_m(ego, veh), ego.yaw_rad, veh.length_m, veh.width_m)[leader])
        return gap > self._speed.guard_m(ego.speed_mps, Lead(gap, float(obs.vx_mps[leader])))

    def plan(self, snap: Snapshot) -> Plan:
        """The reference path, target speed and mode for one snapshot."""
        p, road, v_d = self._p, snap.road, snap.desired_speed_mps
        obs = ObstacleArrays.of_snapshot(snap)
        state = self._state or DecisionState(LK, road.lane_of(snap.ego.y_m))
        new, lane, spacing = self._decide(state, obs, snap)
        self._state = new
        new_lane = candidate_lane(new, snap.home_lane, road.n_lanes)
        if new_lane != lane:                                  # S_steer of the new candidate lane
            spacing = self._spacing(obs, new_lane, snap)
        ego = snap.ego
        field = ImprovedField(self._model, road, obs, road.lane_centre_m(new.lane), v_d, spacing.s_steer_m,
                              (ego.x_m, ego.y_m, *ego.earth_velocity))
        leader = self._leader(obs, new.lane, snap)
        leader_vx = float(obs.vx_mps[leader]) if leader is not None else v_d
        target = target_speed_mps(new, leader_vx, v_d)                  # eq (44)
        gaps = bumper_gaps_m(obs, ego_centre_x_m(snap.ego, p.vehicle), snap.ego.yaw_rad,
                             p.vehicle.length_m, p.vehicle.width_m)
        ay_need = self._lateral_need_mps2(obs, gaps, snap, new)
        limits, urgent = self._limits, self._urgent_ay_mps2
        if new.mode == LC and ay_need > limits.ay_max_mps2:  # urgency-scaled lateral bound
            ay = min(ay_need, urgent)
            limits = dataclasses.replace(limits, ay_max_mps2=ay, heading_max_rad=urgent_heading_rad(
                ay * abs(road.lane_centre_m(new.lane) - ego.y_m), ego.speed_mps, limits.heading_max_rad,
                math.radians(p.apf.path_heading_urgent_deg)))
        goal_y = road.lane_centre_m(new.lane) if new.mode == LC else math.nan
        speed_rec = None
        if p.speed.acc_enabled:
            horizon_s = float(self._t_s[-1])
            path, t = self._path(field, snap, self._speed.profile_target_mps(snap.ego.speed_mps, v_d, horizon_s),
                                 limits, goal_y)
            decels = self._speed.braking_mps2(snap.obstacles)
            # the ACC follows the leader of the state's lane: the kept lane in LK, the target lane
            # in LC (the ego is committed to it); in LK with a lane change open it defers braking
            # for the leader to the decision of (44)
            follow = Lead(float(gaps[leader]), leader_vx, float(decels[leader])) if leader is not None else None
            defer = follow is not None and new.mode == LK and not new.following and spacing.feasible
            escape = new.mode == LC and ay_need <= urgent        # steering can still clear it
            watch = None if escape else CutInWatch(p.speed.cut_in_horizon_s, p.speed.cut_in_lateral_mps,
                                                   self._speed.cut_ins(snap.obstacles))
            touched, in_path, cut_ins = path_leads(obs, decels, path, t, snap.ego, p.vehicle, watch)
            self._speed.remember_cut_ins(snap.obstacles, cut_ins)
            if follow is not None:
                in_path.append(follow)
            target, speed_rec = self._speed.update(snap.ego.speed_mps, v_d, follow, touched, in_path, defer)
            cap = math.nan
        else:
            path, t = self._path(field, snap, target, limits, goal_y)
            mask = touched_ahead(obs, path.x_m, path.y_m, path.yaw_rad, t, p.vehicle.length_m,
                                 p.vehicle.width_m)
            cap = float(np.maximum(obs.vx_mps[mask], 0.0).min()) if mask.any() else math.nan
            if cap < target:                                  # the footprint cap (paper's form off)
                target = cap
                path, t = self._path(field, snap, target, limits, goal_y)
        debug = self._debug(field, snap, leader, spacing, new, speed_rec, _Bounds(
            cap, limits.ay_max_mps2, ay_need if math.isfinite(ay_need) else math.nan))
        return Plan(path.x_m, path.y_m, path.yaw_rad, target, new.mode, new.lane, debug)

    def _lateral_need_mps2(self, obs: ObstacleArrays, gaps_m: np.ndarray, snap: Snapshot,
                           state: DecisionState) -> float:
        """In LC: the lateral acceleration of the path's lane change (accelerate, then brake onto the
        target lane's centre) that clears every closing vehicle ahead that overlaps the ego laterally
        (footprints LATERAL_CLEARANCE_M apart) ``apf.lc_clear_ttc_s`` before contact at the current
        speeds; 0 in LK or where none closes in; inf where that time has passed."""
        ego, veh = snap.ego, self._p.vehicle
        if state.mode != LC or obs.n == 0:
            return 0.0
        _, ehy = half_extents(ego.yaw_rad, veh.length_m, veh.width_m)
        over = (obs.x_m > ego.x_m) & lateral_overlap(obs, ego.y_m, ego.yaw_rad, veh.length_m, veh.width_m)
        closing = ego.earth_velocity[0] - obs.vx_mps
        y_goal = snap.road.lane_centre_m(state.lane)
        toward = 1.0 if y_goal > ego.y_m else -1.0
        lane_move = abs(y_goal - ego.y_m)
        vy0 = toward * ego.earth_velocity[1]
        need = 0.0
        for j in np.flatnonzero(over & (closing > 0.0)):
            t = max(float(gaps_m[j]), 0.0) / float(closing[j]) - self._p.apf.lc_clear_ttc_s
            if t <= 0.0:
                return math.inf
            dy = float(ehy + obs.half_y_m[j]) + LATERAL_CLEARANCE_M - toward * (ego.y_m - float(obs.y_m[j]))
            need = max(need, bang_bang_accel_mps2(min(dy - max(vy0, 0.0) * t, lane_move), lane_move, t))
        return need

    @staticmethod
    def _leader(obs: ObstacleArrays, lane: int, snap: Snapshot) -> int | None:
        """The nearest obstacle whose centre is ahead of the ego's and whose footprint is in the lane."""
        front, _ = obs.neighbours(lane, snap.road, snap.ego.x_m)
        return front

    def _path(self, field: ImprovedField, snap: Snapshot, target_mps: float, limits: PathLimits,
              goal_y_m: float):
        """The rolled-out path at a target speed and its time stamps; ``goal_y_m`` the target lane's
        centre in LC (nan in LK)."""
        p, road, ego = self._p, snap.road, snap.ego
        n = p.mpc.n_p
        speeds = speed_profile(ego.speed_mps, target_mps, n, self._dt, p.vehicle.accel_max_mps2,
                               p.vehicle.brake_max_mps2)
        band = drivable_band_m(road, p.vehicle.width_m, p.apf.edge_margin_m)
        path = roll_out(field, ego, speeds, self._dt, band, limits, goal_y_m)
        return path, self._t_s

    def _debug(self, field: ImprovedField, snap: Snapshot, leader: int | None, spacing: LaneSpacing,
               state: DecisionState, speed: SpeedRecord | None, bounds: _Bounds) -> PlanDebug:
        """The force breakdown at the ego (the field's terms now), the decision's quantities, the
        longitudinal layers' record and the plan's bounds."""
        ego, apf, now = snap.ego, self._p.apf, field.terms_now
        d, r = now.d_m[0].tolist(), now.r_m[0].tolist()
        inside = [j for j in range(len(d)) if d[j] < r[j]]               # now.in_range[0]
        v_rel = now.v_rel_mps[0].tolist()
        v_in = max([v_rel[j] for j in inside], default=0.0)             # |v| of (31)
        gain = attraction.attraction_gain(apf, v_in)
        goal_x = ego.x_m + attraction.goal_ahead_m(apf, snap.desired_speed_mps)
        goal_y = snap.road.lane_centre_m(state.lane)
        att_x, att_y = attraction.attraction(ego.x_m, ego.y_m, goal_x, goal_y, gain)
        road_y = field.road_force_y(ego.y_m)
        rep_x, rep_y = float(now.fx_n.sum()), float(now.fy_n.sum())
        threat = min(inside, key=d.__getitem__) if inside else None       # the nearest in range
        focus = leader if state.following else threat  # the vehicle followed, else the nearest threat
        nan = math.nan
        return PlanDebug(
            focus=focus, focus_range_m=r[focus] if focus is not None else nan,
            following=state.following,
            f_road_y_n=road_y, f_att_x_n=att_x, f_att_y_n=att_y, f_rep_x_n=rep_x, f_rep_y_n=rep_y,
            f_x_n=att_x + rep_x, f_y_n=att_y + rep_y + road_y,
            threat_range_m=r[threat] if threat is not None else nan,
            threat_distance_m=d[threat] if threat is not None else nan,
            threat_level=float(now.threat[0, threat]) if threat is not None else nan,
            leader_distance_m=d[leader] if leader is not None else nan,
            leader_range_m=r[leader] if leader is not None else nan,
            s_brake_m=float(now.s_brake_m[0, leader]) if leader is not None else nan,
            s_steer_m=spacing.s_steer_m, s_r_m=spacing.s_r_m, s_f_m=spacing.s_f_m,
            lc_feasible=spacing.feasible, speed_cap_mps=bounds.speed_cap_mps,
            path_ay_max_mps2=bounds.path_ay_max_mps2, lateral_need_mps2=bounds.lateral_need_mps2,
            speed=speed)
