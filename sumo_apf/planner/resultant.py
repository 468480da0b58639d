"""The improved APF's resultant force F = F_road + sum_i F_rep^i + F_att, eq (32), at sample points:
the ego at the current snapshot, or the points of a planned path with the obstacles predicted at
constant velocity.

Per obstacle and point: relative position d (obstacle minus ego) and velocity v (ego minus obstacle),
S_brake (8) with the follower's and leader's roles by which of the two is ahead (an obstacle ahead:
the ego follows, decelerations a_be / a_ob; behind: it is the rear vehicle R, a_br / a_be), rho_0
(17) at |v|, beta, the influence range r (22) with the snapshot's S_steer (the candidate lane's,
held over the horizon), T_l (23) and the repulsion (28). Vectorised over points x obstacles.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sumo_apf.params import Params
from sumo_apf.planner import attraction, influence, repulsion
from sumo_apf.planner.obstacles import ObstacleArrays
from sumo_apf.planner.road_field import road_force_fn
from sumo_apf.planner.safety_distance import braking_distance_m
from sumo_apf.snapshot import Road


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

    @property
    def in_range(self) -> np.ndarray:
        """d < r: the ego is inside the obstacle's influence range, eqs (23), (31)."""
        return self.d_m < self.r_m

    def v_rel_in_range_mps(self) -> np.ndarray:
        """|v| of eq (31) per point: the largest relative speed of the obstacles in range (0: none)."""
        return np.where(self.in_range, self.v_rel_mps, 0.0).max(axis=-1, initial=0.0)


class ObstacleModel:
    """The obstacle terms (8), (17)-(28) of one parameter set; what depends only on the parameters
    (the turning radius's constants, (17)-(18)) is computed once."""

    def __init__(self, params: Params):
        self.params = params
        self.turning = influence.TurningRadius.of(params.vehicle)

    def terms(self, obs: ObstacleArrays, s_steer_m: float, x_m, y_m, vx_mps, vy_mps, t_s) -> ObstacleTerms:
        """Obstacle terms for the ego at points (x, y) with velocity (vx, vy) at times t (shape (K,)),
        each of shape (K, n); S_steer (7) of the candidate lane is held over the points."""
        o, sp, apf = obs, self.params.safety, self.params.apf
        ox, oy = o.predicted(np.asarray(t_s, dtype=float))
        ex, ey = np.asarray(x_m, dtype=float)[:, None], np.asarray(y_m, dtype=float)[:, None]
        evx, evy = np.asarray(vx_mps, dtype=float)[:, None], np.asarray(vy_mps, dtype=float)[:, None]
        dx, dy = ox - ex, oy - ey
        rvx, rvy = evx - o.vx_mps, evy - o.vy_mps
        d = np.hypot(dx, dy)
        v = np.hypot(rvx, rvy)
        ahead = dx > 0.0  # the ego follows an obstacle ahead (a_be, a_ob); one behind is R (a_br, a_be)
        s_brake = braking_distance_m(np.where(ahead, evx, o.vx_mps), np.where(ahead, o.vx_mps, evx),
                                     np.where(ahead, sp.a_be_mps2, sp.a_br_mps2),
                                     np.where(ahead, sp.a_ob_mps2, sp.a_be_mps2), sp.t_t_s)      # eq (8)
        rho0 = self.turning.radius_m(v)                                                         # eq (17)
        beta = influence.relative_angle_rad(dx, dy, rvx, rvy, v)
        r = influence.influence_range_m(d, beta, s_brake, s_steer_m, rho0, apf)                 # eq (22)
        threat = repulsion.threat_level(d, r, v, o.mass_kg, o.width_m, apf)                     # eq (23)
        fx, fy = repulsion.repulsive_force(dx, dy, rvx, rvy, r, threat, apf, d)                 # eq (28)
        return ObstacleTerms(d, v, s_brake, r, threat, fx, fy)


class ImprovedField:
    """The resultant (32) of one snapshot: road, obstacles, attraction to the goal on a lane."""

    def __init__(self, model: ObstacleModel, road: Road, obs: ObstacleArrays, goal_y_m: float,
                 desired_speed_mps: float, s_steer_m: float):
        self._model = model
        self._obs = obs
        self._s_steer = s_steer_m
        self.road_force_y = road_force_fn(road, model.params.apf)  # F_road,Y(Y), eq (16)
        self.local_force = self._local_force_fn(goal_y_m, desired_speed_mps)

    def _local_force_fn(self, goal_y_m: float, desired_speed_mps: float):
        """``local_force(x, y, coupling)``: F_road + F_att at (x, y), eqs (16), (31), with ``coupling``
        |v| of (31) (0: out of range) and the goal ahead of (x, y) on the target lane."""
        apf = self._model.params.apf
        goal_ahead = attraction.goal_ahead_m(apf, desired_speed_mps)
        road_y, k_attg, k_attv = self.road_force_y, apf.k_attg, apf.k_attv

        def local_force(x_m: float, y_m: float, coupling: float) -> tuple[float, float]:
            # attraction.attraction(x, y, x + goal_ahead, goal_y, attraction_gain(apf, coupling)),
            # written out: the path roll-out calls it N_p times per pass
            gain = k_attg + k_attv * coupling                                  # eq (31)
            return gain * ((x_m + goal_ahead) - x_m), gain * (goal_y_m - y_m) + road_y(y_m)

        return local_force

    def obstacle_force(self, x_m, y_m, vx_mps, vy_mps, t_s):
        """sum_i F_rep^i (28) and |v| of (31) at the path points."""
        if self._obs.n == 0:
            zero = np.zeros(np.shape(x_m))
            return zero, zero, zero
        terms = self._model.terms(self._obs, self._s_steer, x_m, y_m, vx_mps, vy_mps, t_s)
        return terms.fx_n.sum(axis=-1), terms.fy_n.sum(axis=-1), terms.v_rel_in_range_mps()
