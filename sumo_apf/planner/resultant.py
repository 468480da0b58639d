"""The improved APF's resultant force F = F_road + sum_i F_rep^i + F_att, eq (32), at sample points:
the ego at the current snapshot, or the points of a planned path with the obstacles predicted at
constant velocity.

Per obstacle and point: relative position d (obstacle minus ego) and velocity v (ego minus obstacle),
S_brake (8) with the follower's and leader's roles by which of the two is ahead (an obstacle ahead:
the ego follows, decelerations a_be / a_ob; behind: it is the rear vehicle R, a_br / a_be), rho_0
(17) at |v|, beta, the influence range r (22) with the snapshot's S_steer (the candidate lane's,
held over the horizon), T_l (23) and the repulsion (28). The grid of points x obstacles is one
kernel (:func:`obstacle_terms`) over the scalar kernels of the equations.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sumo_apf.jit import kernel
from sumo_apf.params import Params
from sumo_apf.planner import attraction, influence
from sumo_apf.planner.influence import (
    influence_range_m,
    influence_threshold_m,
    relative_angle_rad,
    turning_radius_m,
)
from sumo_apf.planner.obstacles import ObstacleArrays
from sumo_apf.planner.path import LocalField
from sumo_apf.planner.repulsion import repulsive_force, threat_level
from sumo_apf.planner.road_field import road_constants, road_force_y_n
from sumo_apf.planner.safety_distance import braking_distance_m
from sumo_apf.snapshot import Road

_CONSTANTS = "UniTuple(f8, 14)"  # ObstacleModel.constants, in its order


@kernel(f"UniTuple(f8, 4)(f8, f8, f8, f8, f8, f8, f8, {_CONSTANTS})")
def obstacle_range(dx_m, dy_m, evx_mps, evy_mps, ovx_mps, ovy_mps, s_steer_m, constants):
    """d, |v| (v = ego minus obstacle velocity), S_brake (8) and the influence range r (22) of an
    obstacle at relative position (dx, dy) (obstacle minus ego); ``constants``: the model's
    (:attr:`ObstacleModel.constants`)."""
    a_be, a_br, a_ob, t_t, wheelbase, k_stab, delta_max, theta, k_b, k_s, _, _, _, _ = constants
    rvx, rvy = evx_mps - ovx_mps, evy_mps - ovy_mps
    d = math.hypot(dx_m, dy_m)
    v = math.hypot(rvx, rvy)
    if dx_m > 0.0:   # the ego follows an obstacle ahead (a_be, a_ob); one behind is R (a_br, a_be)
        s_brake = braking_distance_m(evx_mps, ovx_mps, a_be, a_ob, t_t)                       # eq (8)
    else:
        s_brake = braking_distance_m(ovx_mps, evx_mps, a_br, a_be, t_t)                       # eq (8)
    if d > influence_threshold_m(s_steer_m, s_brake):   # beyond r_max: r = S_brake, no angle needed
        return d, v, s_brake, s_brake                                                          # eq (22)
    rho0 = turning_radius_m(v, wheelbase, k_stab, delta_max)                                   # eq (17)
    beta = relative_angle_rad(dx_m, dy_m, rvx, rvy, v)
    return d, v, s_brake, influence_range_m(d, beta, s_brake, s_steer_m, rho0, theta, k_b, k_s)  # eq (22)


@kernel(f"UniTuple(f8, 7)(f8, f8, f8, f8, f8, f8, f8, f8, f8, {_CONSTANTS})")
def obstacle_term(dx_m, dy_m, evx_mps, evy_mps, ovx_mps, ovy_mps, mass_kg, width_m, s_steer_m, constants):
    """d, |v|, S_brake (8), r (22), T_l (23), F_x and F_y (28) of one obstacle at relative position
    (dx, dy), the ego at velocity (evx, evy) and the obstacle at (ovx, ovy)."""
    lam, cap, k_rp, k_rv = constants[10], constants[11], constants[12], constants[13]
    d, v, s_brake, r = obstacle_range(dx_m, dy_m, evx_mps, evy_mps, ovx_mps, ovy_mps, s_steer_m, constants)
    threat = threat_level(d, r, v, mass_kg, width_m, lam, cap)                                         # eq (23)
    fx, fy = repulsive_force(dx_m, dy_m, evx_mps - ovx_mps, evy_mps - ovy_mps, r, threat, k_rp, k_rv)  # eq (28)
    return d, v, s_brake, r, threat, fx, fy


_GRID = ("f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], "
         f"f8, {_CONSTANTS}")  # the points (x, y, vx, vy, t), the obstacles (x, y, vx, vy, mass, width), S_steer


@kernel(f"UniTuple(f8[:, ::1], 7)({_GRID})")
def obstacle_terms(x_m, y_m, vx_mps, vy_mps, t_s, ox_m, oy_m, ovx_mps, ovy_mps, mass_kg, width_m,
                   s_steer_m, constants):
    """The obstacle terms of the ego at points (x, y) with velocity (vx, vy) at times t (K points)
    and the n obstacles at (ox, oy) now, predicted at constant velocity: d, |v|, S_brake (8), r
    (22), T_l (23), F_x and F_y (28), each of shape (K, n)."""
    k, n = x_m.shape[0], ox_m.shape[0]
    d, v, s_brake, r = np.empty((k, n)), np.empty((k, n)), np.empty((k, n)), np.empty((k, n))
    threat, fx, fy = np.empty((k, n)), np.empty((k, n)), np.empty((k, n))
    for i in range(k):
        for j in range(n):
            d[i, j], v[i, j], s_brake[i, j], r[i, j], threat[i, j], fx[i, j], fy[i, j] = obstacle_term(
                ox_m[j] + ovx_mps[j] * t_s[i] - x_m[i], oy_m[j] + ovy_mps[j] * t_s[i] - y_m[i], vx_mps[i],
                vy_mps[i], ovx_mps[j], ovy_mps[j], mass_kg[j], width_m[j], s_steer_m, constants)
    return d, v, s_brake, r, threat, fx, fy


@kernel(f"UniTuple(f8[::1], 3)({_GRID})")
def path_forces(x_m, y_m, vx_mps, vy_mps, t_s, ox_m, oy_m, ovx_mps, ovy_mps, mass_kg, width_m, s_steer_m,
                constants):
    """Per point of :func:`obstacle_terms`'s: sum_i F_rep^i (28), as (F_x, F_y), and |v| of (31),
    the largest relative speed of the obstacles in range (0: none)."""
    k, n = x_m.shape[0], ox_m.shape[0]
    fx, fy, coupling = np.zeros(k), np.zeros(k), np.zeros(k)
    for i in range(k):
        for j in range(n):
            d, v, _, r, _, fx_j, fy_j = obstacle_term(
                ox_m[j] + ovx_mps[j] * t_s[i] - x_m[i], oy_m[j] + ovy_mps[j] * t_s[i] - y_m[i], vx_mps[i],
                vy_mps[i], ovx_mps[j], ovy_mps[j], mass_kg[j], width_m[j], s_steer_m, constants)
            fx[i] += fx_j
            fy[i] += fy_j
            if d < r:
                coupling[i] = max(coupling[i], v)
    return fx, fy, coupling


@dataclass(frozen=True)
class ObstacleTerms:
    """Per point (rows) and obstacle (columns): distance, relative speed, S_brake, range, T_l and
    repulsion components."""
    d_m: np.ndarray
    v_rel_mps: np.ndarray
    s_brake_m: np.ndarray
    r_m: np.ndarray
    threat: np.ndarray
    fx_n: np.ndarray
    fy_n: np.ndarray


class ObstacleModel:
    """The obstacle terms (8), (17)-(28) of one parameter set; what depends only on the parameters
    (the decelerations, the turning radius's constants (17)-(18), the range and repulsion gains)
    is gathered once, as the kernels' ``constants``."""

    def __init__(self, params: Params):
        self.params = params
        self.turning = turning = influence.TurningRadius.of(params.vehicle)
        sp, apf = params.safety, params.apf
        self.constants = (sp.a_be_mps2, sp.a_br_mps2, sp.a_ob_mps2, sp.t_t_s, turning.wheelbase_m,
                          turning.k_s2pm2, turning.delta_max_rad, math.radians(apf.crash_angle_deg),
                          apf.k_b, apf.k_s, apf.risk_lambda, apf.threat_speed_cap_mps, apf.k_rp, apf.k_rv)

    def terms(self, obs: ObstacleArrays, s_steer_m: float, x_m, y_m, vx_mps, vy_mps, t_s) -> ObstacleTerms:
        """Obstacle terms for the ego at points (x, y) with velocity (vx, vy) at times t (shape (K,)),
        each of shape (K, n); S_steer (7) of the candidate lane is held over the points."""
        points = (np.ascontiguousarray(a, dtype=float) for a in (x_m, y_m, vx_mps, vy_mps, t_s))
        return ObstacleTerms(*obstacle_terms(*points, obs.x_m, obs.y_m, obs.vx_mps, obs.vy_mps, obs.mass_kg,
                                             obs.width_m, float(s_steer_m), self.constants))

    def range_now(self, obs: ObstacleArrays, j: int, s_steer_m: float, x_m: float, y_m: float,
                  vx_mps: float, vy_mps: float) -> tuple[float, float]:
        """d and r (22) of obstacle j for the ego at (x, y) with velocity (vx, vy) now: the same
        values as :meth:`terms` at t = 0, for one obstacle (the decision's leader)."""
        d, _, _, r = obstacle_range(float(obs.x_m[j]) - x_m, float(obs.y_m[j]) - y_m, vx_mps, vy_mps,
                                    float(obs.vx_mps[j]), float(obs.vy_mps[j]), float(s_steer_m), self.constants)
        return d, r


class ImprovedField:
    """The resultant (32) of one snapshot: road, obstacles, attraction to the goal on a lane; the
    obstacles' terms at the ego now (:attr:`terms_now`) for the plan's record."""

    def __init__(self, model: ObstacleModel, road: Road, obs: ObstacleArrays, goal_y_m: float,
                 desired_speed_mps: float, s_steer_m: float, ego_now: tuple[float, float, float, float]):
        self._model = model
        self._obs = obs
        self._s_steer = s_steer_m
        self._ego_now = ego_now  # (X, Y, vx, vy) of the ego now, earth frame
        self._terms_now: ObstacleTerms | None = None
        apf = model.params.apf
        self.local = LocalField((apf.k_attg, apf.k_attv, attraction.goal_ahead_m(apf, desired_speed_mps), goal_y_m),
                                *road_constants(road, apf))     # F_att (31) and F_road (16)

    def road_force_y(self, y_m: float) -> float:
        """F_road,Y at Y, eq (16)."""
        return road_force_y_n(y_m, self.local.road, self.local.markings_m)

    @property
    def terms_now(self) -> ObstacleTerms:
        """The obstacle terms (22)-(28) at the ego now, shape (1, n)."""
        if self._terms_now is None:
            now = np.array((*self._ego_now, 0.0)).reshape(5, 1)   # rows x, y, vx, vy, t
            self._terms_now = self._model.terms(self._obs, self._s_steer, *now)
        return self._terms_now

    def obstacle_force(self, x_m, y_m, vx_mps, vy_mps, t_s):
        """sum_i F_rep^i (28) and |v| of (31) at the path points."""
        obs = self._obs
        if obs.n == 0:
            zero = np.zeros(np.shape(x_m))
            return zero, zero, zero
        return path_forces(x_m, y_m, vx_mps, vy_mps, t_s, obs.x_m, obs.y_m, obs.vx_mps, obs.vy_mps, obs.mass_kg,
                           obs.width_m, float(self._s_steer), self._model.constants)
