"""Khatib's classic APF (Khatib 1986), eqs (9)-(12): the paper's baseline.

U_att = 1/2 k_att rho_g^2 (9), U_rep = 1/2 k_rep (1/rho - 1/rho_0)^2 within rho_0 (10);
F_att = k_att rho_g (11), F_rep = k_rep / rho^2 (1/rho - 1/rho_0) away from the obstacle (12). No road
field, no safety distances, no decision: the goal is on the home lane's centre (as for the improved
planner, ``goal_ahead_s`` of desired speed ahead), the mode is always LK.

Speed law (the paper gives none; chosen): the field's speed is the desired speed scaled by the
longitudinal force balance, v_F = v_d * clip(F_x / |F_att|, 0, 1) at the ego. Where the repulsion
cancels the attraction (the local minimum the paper describes for its Scenario 2) v_F is 0: the
baseline stalls. With ``speed.acc_enabled`` (default) v_F is the desired speed of the same
longitudinal layers as the improved planner's (:mod:`sumo_apf.planner.speed_reference`: the IDM
towards v_F inside ISO 15622's limits, following the leader of the ego's lane with braking
deferred to the field's avoidance while the leader does not brake and a comfortable stop would
still do, the comfort brake for a vehicle the planned footprint would touch or that cuts in, the
emergency brake for a vehicle in the ego's lane), so a comparison of the two planners isolates the
field; off, v_F is the target speed itself (the first round's baseline,
which rear-ends a slower OB in 35-45 % of random_overtake's episodes). The path is the same
roll-out of the resultant as the improved planner's (:mod:`sumo_apf.planner.path`, with the same
edge margin); the classic field has no lane-change decision, so it never has the lane-change floor.
"""
from __future__ import annotations

import math

import numpy as np

from sumo_apf.params import ApfParams, Params
from sumo_apf.planner import attraction
from sumo_apf.planner.obstacles import CutInWatch, ObstacleArrays, bumper_gaps_m
from sumo_apf.planner.path import LocalField, PathLimits, drivable_band_m, roll_out, speed_profile
from sumo_apf.planner.plan import LK, Plan, PlanDebug
from sumo_apf.planner.repulsion import MIN_DISTANCE_M
from sumo_apf.planner.speed_reference import Lead, SpeedReference, ego_centre_x_m, path_leads
from sumo_apf.snapshot import Snapshot


def attractive_potential(rho_g_m, k_att: float):
    """U_att = 1/2 k_att rho_g^2, eq (9)."""
    return 0.5 * k_att * np.square(rho_g_m)  # eq (9)


def repulsive_potential(rho_m, k_rep: float, rho0_m: float):
    """U_rep = 1/2 k_rep (1/rho - 1/rho_0)^2 for rho <= rho_0, else 0, eq (10)."""
    rho = np.maximum(rho_m, MIN_DISTANCE_M)
    return np.where(rho <= rho0_m, 0.5 * k_rep * np.square(1.0 / rho - 1.0 / rho0_m), 0.0)  # eq (10)


def repulsive_force(dx_m, dy_m, k_rep: float, rho0_m: float):
    """F_rep of an obstacle at relative position (dx, dy) (obstacle minus robot), eq (12), as
    (F_x, F_y), pointing away from the obstacle."""
    rho = np.maximum(np.hypot(dx_m, dy_m), MIN_DISTANCE_M)
    mag = np.where(rho <= rho0_m, k_rep / (rho * rho) * (1.0 / rho - 1.0 / rho0_m), 0.0)  # eq (12)
    return -mag * dx_m / rho, -mag * dy_m / rho


class ClassicField:
    """The classic resultant F_att (11) + sum F_rep (12) for the path roll-out."""

    def __init__(self, apf: ApfParams, obs: ObstacleArrays, goal_y_m: float, desired_speed_mps: float):
        self._apf = apf
        self.obstacles = obs
        goal_ahead = attraction.goal_ahead_m(apf, desired_speed_mps)
        self.local = LocalField((apf.classic_k_att, 0.0, goal_ahead, goal_y_m))  # eq (11), no road field

    def obstacle_force(self, x_m, y_m, vx_mps, vy_mps, t_s):
        """sum_i F_rep^i (12) at the path points (the obstacles predicted at constant velocity)."""
        ox, oy = self.obstacles.predicted(np.asarray(t_s, dtype=float))
        fx, fy = repulsive_force(ox - np.asarray(x_m)[:, None], oy - np.asarray(y_m)[:, None],
                                 self._apf.classic_k_rep, self._apf.classic_rho0_m)
        return fx.sum(axis=-1), fy.sum(axis=-1), np.zeros(np.shape(x_m))


class ClassicApfPlanner:
    """Classic APF baseline with the planner interface: ``plan(snapshot) -> Plan``; stateless."""

    def __init__(self, params: Params, dt_s: float):
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be positive, got {dt_s!r}")
        self._p = params
        self._dt = dt_s
        self._limits = PathLimits.of(params)
        self._speed = SpeedReference(params, dt_s)
        self._t_s = np.arange(params.mpc.n_p + 1) * dt_s  # the path points' times
        self._horizon_s = float(self._t_s[-1])

    def reset(self) -> None:
        """Forget the speed reference."""
        self._speed.reset()

    def plan(self, snap: Snapshot) -> Plan:
        """The classic APF's path and target speed for one snapshot."""
        p, road, ego = self._p, snap.road, snap.ego
        v_d = snap.desired_speed_mps
        goal_y = road.lane_centre_m(snap.home_lane)
        obs = ObstacleArrays.of_snapshot(snap)
        field = ClassicField(p.apf, obs, goal_y, v_d)
        att_x, att_y = field.local.force(ego.x_m, ego.y_m, 0.0)
        rep_x, rep_y, _ = field.obstacle_force([ego.x_m], [ego.y_m], [0.0], [0.0], [0.0])
        f_x = att_x + float(rep_x[0])
        att = math.hypot(att_x, att_y)
        scale = min(max(f_x / att, 0.0), 1.0) if att > 0.0 else 0.0
        target = v_d * scale
        profile = target
        if p.speed.acc_enabled:
            profile = self._speed.profile_target_mps(ego.speed_mps, target, self._horizon_s)
        path = self._path(field, snap, profile)
        rho = np.hypot(obs.x_m - ego.x_m, obs.y_m - ego.y_m)
        near = int(rho.argmin()) if obs.n and rho.min() <= p.apf.classic_rho0_m else None  # repels
        speed_rec = None
        if p.speed.acc_enabled:
            decels = self._speed.braking_mps2(snap.obstacles)
            watch = CutInWatch(p.speed.cut_in_horizon_s, p.speed.cut_in_lateral_mps,
                               self._speed.cut_ins(snap.obstacles))
            touched, in_path, cut_ins = path_leads(obs, decels, path, self._t_s, ego, p.vehicle, watch)
            self._speed.remember_cut_ins(snap.obstacles, cut_ins)
            # the ACC follows the leader of the ego's lane, deferring braking to the field's
            # avoidance while that leader does not brake and a comfortable stop would still do
            leader, _ = obs.neighbours(road.lane_of(ego.y_m), road, ego.x_m)
            follow = None
            if leader is not None:
                gap = bumper_gaps_m(obs, ego_centre_x_m(ego, p.vehicle), ego.yaw_rad, p.vehicle.length_m,
                                    p.vehicle.width_m)[leader]
                follow = Lead(float(gap), float(obs.vx_mps[leader]), float(decels[leader]))
            target, speed_rec = self._speed.update(ego.speed_mps, target, follow, touched, in_path, True)
        debug = PlanDebug(focus=near, focus_range_m=p.apf.classic_rho0_m if near is not None else math.nan,
                          f_att_x_n=att_x, f_att_y_n=att_y, f_rep_x_n=float(rep_x[0]), f_rep_y_n=float(rep_y[0]),
                          f_x_n=f_x, f_y_n=att_y + float(rep_y[0]), speed_scale=scale, speed=speed_rec)
        return Plan(path.x_m, path.y_m, path.yaw_rad, target, LK, snap.home_lane, debug)

    def _path(self, field: ClassicField, snap: Snapshot, target_mps: float):
        """The rolled-out path at a target speed."""
        p, ego = self._p, snap.ego
        speeds = speed_profile(ego.speed_mps, target_mps, p.mpc.n_p, self._dt, p.vehicle.accel_max_mps2,
                               p.vehicle.brake_max_mps2)
        band = drivable_band_m(snap.road, p.vehicle.width_m, p.apf.edge_margin_m)
        return roll_out(field, ego, speeds, self._dt, band, self._limits)
