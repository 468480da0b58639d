"""The paper's improved APF planner (Sections II-III, eq (44)): safety distances, influence ranges,
repulsion, attraction and road field combined into the resultant (32), the LC/LK decision, the
target speed (44) and a reference path over the MPC horizon.

One step (``plan``): the candidate lane's spacing test (1)-(7) gives S_steer; the obstacles' terms at
the ego (22)-(28); the leader in the kept lane and whether the ego is in its range r (22); the
decision (see :mod:`sumo_apf.planner.decision`); the target speed (44); the goal on the target lane;
the path of the resultant (see :mod:`sumo_apf.planner.path`).

One safety rule beyond the paper: where the ego's footprint, moved along the planned path, would touch
a vehicle ahead (predicted at constant velocity), the target speed is capped at that vehicle's speed
and the path is planned again at the capped speed (a lane change that has not yet cleared a slower
vehicle does not rear-end it).

Parameters not in the paper: the path limits ``apf.path_heading_max_deg`` and ``apf.path_ay_max_g``
(:class:`sumo_apf.planner.path.PathLimits`).
"""
from __future__ import annotations

import math

import numpy as np

from sumo_apf.analysis.footprint import half_extents
from sumo_apf.params import Params
from sumo_apf.planner import attraction
from sumo_apf.planner.decision import (
    DecisionInputs,
    DecisionState,
    candidate_lane,
    next_state,
    target_speed_mps,
)
from sumo_apf.planner.lane_check import NO_LANE, LaneSpacing, lane_spacing
from sumo_apf.planner.obstacles import ObstacleArrays, touched_ahead
from sumo_apf.planner.path import PathLimits, drivable_band_m, roll_out, speed_profile
from sumo_apf.planner.plan import LK, Plan
from sumo_apf.planner.resultant import ImprovedField, ObstacleModel, ObstacleTerms
from sumo_apf.planner.safety_distance import braking_distance_m
from sumo_apf.snapshot import Snapshot


class ImprovedApfPlanner:
    """Improved APF planner: ``plan(snapshot) -> Plan``; its only state is the LC/LK mode."""

    def __init__(self, params: Params, dt_s: float):
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be positive, got {dt_s!r}")
        self._p = params
        self._dt = dt_s
        self._limits = PathLimits.of(params)
        self._model = ObstacleModel(params)
        self._t_s = np.arange(params.mpc.n_p + 1) * dt_s  # the path points' times
        self._state: DecisionState | None = None

    def reset(self) -> None:
        """Forget the mode (the next plan starts in LK on the ego's lane)."""
        self._state = None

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

    def _terms_now(self, obs: ObstacleArrays, snap: Snapshot, s_steer_m: float) -> ObstacleTerms:
        """The obstacles' terms (22)-(28) at the ego now, shape (1, n)."""
        ego = snap.ego
        evx, evy = ego.earth_velocity
        return self._model.terms(obs, s_steer_m, [ego.x_m], [ego.y_m], [evx], [evy], [0.0])

    def _decide(self, state: DecisionState, obs: ObstacleArrays, snap: Snapshot
                ) -> tuple[DecisionState, int | None, LaneSpacing, ObstacleTerms]:
        """One step of the LC/LK decision, with the candidate lane, its spacing test and the
        obstacle terms it was taken on."""
        road, ego, v_d = snap.road, snap.ego, snap.desired_speed_mps
        lane = candidate_lane(state, snap.home_lane, road.n_lanes)
        spacing = self._spacing(obs, lane, snap)
        now = self._terms_now(obs, snap, spacing.s_steer_m)
        leader = self._leader(obs, state.lane, snap)
        in_range = near = False
        if leader is not None:
            d = float(now.d_m[0, leader])
            in_range = d <= float(now.r_m[0, leader])                                # eq (44): d <= r
            near = d <= self._release_range_m(float(obs.vx_mps[leader]), v_d)
        _, half_w = half_extents(ego.yaw_rad, self._p.vehicle.length_m, self._p.vehicle.width_m)
        in_lane = abs(ego.y_m - road.lane_centre_m(state.lane)) <= 0.5 * road.lane_width_m - half_w
        new = next_state(state, DecisionInputs(snap.home_lane, lane, spacing.feasible, in_range, near,
                                               bool(in_lane)))
        return new, lane, spacing, now

    def plan(self, snap: Snapshot) -> Plan:
        """The reference path, target speed and mode for one snapshot."""
        p, road, v_d = self._p, snap.road, snap.desired_speed_mps
        obs = ObstacleArrays.of(snap.obstacles)
        state = self._state or DecisionState(LK, road.lane_of(snap.ego.y_m))
        new, lane, spacing, now = self._decide(state, obs, snap)
        self._state = new
        new_lane = candidate_lane(new, snap.home_lane, road.n_lanes)
        if new_lane != lane:                                  # S_steer of the new candidate lane
            spacing = self._spacing(obs, new_lane, snap)
            now = self._terms_now(obs, snap, spacing.s_steer_m)
        field = ImprovedField(self._model, road, obs, road.lane_centre_m(new.lane), v_d, spacing.s_steer_m)
        leader = self._leader(obs, new.lane, snap)
        leader_vx = float(obs.vx_mps[leader]) if leader is not None else v_d
        target = target_speed_mps(new, leader_vx, v_d)                  # eq (44)

        path, t = self._path(field, snap, target)
        touched = touched_ahead(obs, path.x_m, path.y_m, path.yaw_rad, t, p.vehicle.length_m,
                                p.vehicle.width_m)
        cap = float(np.maximum(obs.vx_mps[touched], 0.0).min()) if touched.any() else math.nan
        if cap < target:                                      # the safety rule beyond the paper
            target = cap
            path, t = self._path(field, snap, target)
        debug = self._debug(field, now, snap, leader, spacing, new, cap)
        return Plan(path.x_m, path.y_m, path.yaw_rad, target, new.mode, new.lane, debug)

    @staticmethod
    def _leader(obs: ObstacleArrays, lane: int, snap: Snapshot) -> int | None:
        """The nearest obstacle whose centre is ahead of the ego's and whose footprint is in the lane."""
        front, _ = obs.neighbours(lane, snap.road, snap.ego.x_m)
        return front

    def _path(self, field: ImprovedField, snap: Snapshot, target_mps: float):
        """The rolled-out path at a target speed and its time stamps."""
        p, road, ego = self._p, snap.road, snap.ego
        n = p.mpc.n_p
        speeds = speed_profile(ego.speed_mps, target_mps, n, self._dt, p.vehicle.accel_max_mps2,
                               p.vehicle.brake_max_mps2)
        path = roll_out(field, ego, speeds, self._dt, drivable_band_m(road, p.vehicle.width_m), self._limits)
        return path, self._t_s

    def _debug(self, field: ImprovedField, now: ObstacleTerms, snap: Snapshot, leader: int | None,
               spacing: LaneSpacing, state: DecisionState, cap_mps: float) -> dict[str, float]:
        """The force breakdown at the ego and the decision's quantities (nan where undefined)."""
        ego, apf = snap.ego, self._p.apf
        v_in = float(now.v_rel_in_range_mps()[0])
        gain = attraction.attraction_gain(apf, v_in)
        goal_x = ego.x_m + attraction.goal_ahead_m(apf, snap.desired_speed_mps)
        goal_y = snap.road.lane_centre_m(state.lane)
        att_x, att_y = attraction.attraction(ego.x_m, ego.y_m, goal_x, goal_y, gain)
        road_y = field.road_force_y(ego.y_m)
        rep_x, rep_y = float(now.fx_n.sum()), float(now.fy_n.sum())
        inside = np.flatnonzero(now.in_range[0])
        threat = int(inside[np.argmin(now.d_m[0, inside])]) if inside.size else None
        focus = leader if state.following else threat  # the vehicle followed, else the nearest threat
        nan = math.nan
        return {
            "F_road_y": road_y, "F_att_x": att_x, "F_att_y": att_y, "F_rep_x": rep_x, "F_rep_y": rep_y,
            "F_x": att_x + rep_x, "F_y": att_y + rep_y + road_y,
            "r_m": float(now.r_m[0, threat]) if threat is not None else nan,
            "d_m": float(now.d_m[0, threat]) if threat is not None else nan,
            "T_l": float(now.threat[0, threat]) if threat is not None else nan,
            "leader_d_m": float(now.d_m[0, leader]) if leader is not None else nan,
            "leader_r_m": float(now.r_m[0, leader]) if leader is not None else nan,
            "S_brake_m": float(now.s_brake_m[0, leader]) if leader is not None else nan,
            "S_steer_m": spacing.s_steer_m, "S_r_m": spacing.s_r_m, "S_f_m": spacing.s_f_m,
            "lc_feasible": float(spacing.feasible), "following": float(state.following),
            "speed_cap_mps": cap_mps,
            "focus": float(focus) if focus is not None else nan,
            "focus_r_m": float(now.r_m[0, focus]) if focus is not None else nan,
        }
