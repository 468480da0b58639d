"""Lateral MPC on the front-wheel angle: LTV bicycle model, delta-u form, slack, eqs (37)-(43).

Reference: the paper, Section "Lateral tracking controller", eqs (37)-(43); H. Wang et al., "Path
tracking control for autonomous vehicles based on an improved MPC", IEEE Access 7 (2019) (the
paper's ref. 24); J. Gong et al., *Model Predictive Control for Self-Driving Vehicles* (2014),
ch. 4-5 (the same condensed delta-u formulation); OSQP: B. Stellato et al., Math. Prog. Comp. 12
(2020).

State  xi = [vy, phi, r, Y, u_prev]: the lateral part of x_l of (37) (vx is held at the current
       speed over the horizon, X is handled by matching the plan's points in time: plan index k
       is the reference k control periods ahead), augmented with the last steering (eq 38).
Input  delta-u of the front-wheel angle over N_c periods, held beyond N_c (eq 39), and one slack
       epsilon >= 0 (eq 41).
Output y = [phi, Y] vs the plan (eq 39); constrained: beta = vy / vx and a_y (eq 40).
Params MpcParams (N_p, N_c, Q, R, rho, bounds, OSQP iteration cap), VehicleParams.

Choices where the paper is silent or differs:
- Discretisation: the paper uses Euler; here exact zero-order hold of the linearised model (the
  augmented matrix exponential by a scaled Taylor series, eq 38), accurate at 20 Hz.
- Linearisation (eq 37): of the plant's own derivative function (one model for plant and
  controller), by central differences at the current state and last steering, vx held; the
  tyre model is linear at fixed vx, Y_dot = vx sin(phi) + vy cos(phi) keeps its affine term.
- The cost (39) penalises all N_c increments; epsilon is shared by the sideslip and lateral
  acceleration bounds, each normalised by its limit (|beta| / beta_max <= 1 + eps); the steering
  angle and rate bounds are hard (always feasible: delta-u = 0 satisfies them).
- The decision variables are delta-u in units of the rate bound (|z| <= 1), for conditioning.
- A solve that does not report "solved" (iteration cap, inaccurate, non-convex...) never raises:
  the last steering is held and the status reported. OSQP is set up once per episode (at the
  first update after construction or reset, from real data, so its scaling fits) and then only
  updated with a fixed sparsity pattern, warm-started; no wall-clock limit, a fixed adaptive-rho
  interval, so results do not depend on machine load.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from sumo_apf.params import G_MPS2, Params, VehicleParams
from sumo_apf.planner.plan import Plan
from sumo_apf.vehicle.dynamics import derivatives
from sumo_apf.vehicle.state import EgoState

_TAYLOR_ORDER = 8  # with ||M dt|| / 2^s <= 0.5 the truncation error is below 1e-8


@dataclass(frozen=True)
class MpcDebug:
    """One update's record: OSQP status, whether its solution was applied, wall time of the
    update (ms, informative only), OSQP iterations, slack epsilon (fraction of the bounds)."""
    status: str
    solved: bool
    solve_ms: float
    iterations: int
    slack: float


def expm_taylor(m: np.ndarray) -> np.ndarray:
    """exp(m) of a small dense matrix by scaling and squaring a Taylor series."""
    norm = float(np.abs(m).sum(axis=1).max())
    s = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    a = m / (2.0 ** s)
    eye = np.eye(m.shape[0])
    e = eye + a / _TAYLOR_ORDER
    for k in range(_TAYLOR_ORDER - 1, 0, -1):
        e = eye + (a @ e) / k
    for _ in range(s):
        e = e @ e
    return e


# Central-difference steps of [vy (m/s), phi (rad), r (rad/s), delta (rad)]; f is linear in vy,
# r and delta, so only phi's (sin, cos) has a truncation error, O(1e-10).
_JACOBIAN_STEPS = (1e-4, 1e-5, 1e-5, 1e-5)


def lateral_model(vx: float, vy: float, phi: float, r: float, delta: float,
                  vehicle: VehicleParams
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Linearisation (eq 37) of the plant's own f (:func:`sumo_apf.vehicle.dynamics.derivatives`,
    eqs 35-36) at (vy, phi, r, delta) with vx held: x_dot = A x + B delta + c for
    x = [vy, phi, r, Y], and the lateral acceleration a_y = vy_dot + vx r = H [x; delta]."""
    def f(z: tuple[float, float, float, float]) -> np.ndarray:
        d = derivatives((vx, z[0], z[1], z[2], 0.0, 0.0, 0.0), (z[3], 0.0), vehicle)
        return np.array((d[1], d[2], d[3], d[5]))

    z0 = (vy, phi, r, delta)
    jac = np.empty((4, 4))
    for i, h in enumerate(_JACOBIAN_STEPS):
        up, down = list(z0), list(z0)
        up[i] += h
        down[i] -= h
        jac[:, i] = (f(tuple(up)) - f(tuple(down))) / (2.0 * h)
    a_mat = np.zeros((4, 4))
    a_mat[:, :3] = jac[:, :3]                                   # Y itself does not enter f
    b_vec = jac[:, 3]
    c_vec = f(z0) - a_mat @ np.array((vy, phi, r, 0.0)) - b_vec * delta
    h_vec = np.array((a_mat[0, 0], 0.0, a_mat[0, 2] + vx, 0.0, b_vec[0]))
    return a_mat, b_vec, c_vec, h_vec


def _csc_pattern(pattern: np.ndarray) -> sp.csc_matrix:
    """A CSC matrix with an explicit entry (1.0) at every True of ``pattern``; its data array
    is in the order of ``dense.T[pattern.T]``, which is how updates refill it."""
    _cols, rows = np.nonzero(pattern.T)
    indptr = np.concatenate([[0], np.cumsum(pattern.sum(axis=0))])
    return sp.csc_matrix((np.ones(rows.size), rows, indptr), shape=pattern.shape)


class LateralMpc:
    """``update(ego, plan) -> (steer_rad, MpcDebug)`` once per control period dt_s."""

    def __init__(self, params: Params, dt_s: float):
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be > 0, got {dt_s!r}")
        self.params = params
        self.dt_s = dt_s
        mp = params.mpc
        self._n_p, self._n_c = mp.n_p, mp.n_c
        n_p, n_c = self._n_p, self._n_c
        self._delta_max = math.radians(params.vehicle.delta_max_deg)
        self._du_max = math.radians(mp.d_delta_max_dps) * dt_s            # eq (40), per period
        self._beta_max = math.radians(mp.beta_max_deg)
        self._ay_max = mp.ay_max_g * G_MPS2
        self._w_y = np.tile([mp.q_yaw, mp.q_y], n_p)                        # eq (39) Q
        # Plan index k (1..N_p) of prediction k; Theta[k-1, j] = h[k-1-j] for j <= k-1.
        k_idx = np.arange(n_p)[:, None] - np.arange(n_c)[None, :]
        self._lag = np.maximum(k_idx, 0)
        self._causal = (k_idx >= 0).astype(float)[:, :, None]
        # QP in z = [delta-u / du_max (N_c), eps]; rows: u bounds (N_c), du bounds (N_c),
        # beta <= 1 + eps, beta >= -1 - eps, a_y <= 1 + eps, a_y >= -1 - eps (N_p each), eps >= 0.
        n, m = n_c + 1, 2 * n_c + 4 * n_p + 1
        self._soft = slice(2 * n_c, 2 * n_c + 4 * n_p)
        a_dense = np.zeros((m, n))
        a_dense[:n_c, :n_c] = np.tril(np.ones((n_c, n_c))) * self._du_max  # eq (41) U bounds
        a_dense[n_c:2 * n_c, :n_c] = np.eye(n_c)                           # eq (41) dU bounds
        a_dense[self._soft, n_c] = np.tile(np.repeat([-1.0, 1.0], n_p), 2)
        a_dense[-1, n_c] = 1.0                                             # eq (41) eps >= 0
        a_pattern = a_dense != 0.0
        a_pattern[self._soft, :n_c] = np.tile(self._causal[:, :, 0] > 0, (4, 1))
        self._a_dense = a_dense
        self._a_pattern_t = a_pattern.T.copy()
        self._a_csc = _csc_pattern(a_pattern)
        p_pattern = np.zeros((n, n), dtype=bool)
        p_pattern[:n_c, :n_c] = np.triu(np.ones((n_c, n_c), dtype=bool))
        p_pattern[n_c, n_c] = True
        self._p_pattern_t = p_pattern.T.copy()
        self._p_csc = _csc_pattern(p_pattern)
        self._p_dense = np.zeros((n, n))
        self._p_dense[n_c, n_c] = 2.0 * mp.rho                             # eq (39) rho eps^2
        self._r_block = 2.0 * mp.r * self._du_max ** 2 * np.eye(n_c)       # eq (39) R
        self._l = np.full(m, -np.inf)
        self._u = np.full(m, np.inf)
        self._l[n_c:2 * n_c], self._u[n_c:2 * n_c] = -1.0, 1.0
        self._l[-1] = 0.0
        self._q = np.zeros(n)
        self.reset()

    def reset(self) -> None:
        """Forget the last steering and the solver's warm start (a new episode)."""
        self._u_prev = 0.0
        self._solver: osqp.OSQP | None = None

    def _predict(self, ego: EgoState) -> tuple[np.ndarray, np.ndarray]:
        """Free response (N_p, 4) of [phi, Y, beta, a_y] and its sensitivity (N_p, N_c, 4) to
        each normalised increment, eq (38)."""
        vx = ego.vx_mps
        a_c, b_c, c_c, h_vec = lateral_model(vx, ego.vy_mps, ego.yaw_rad, ego.yaw_rate_rps,
                                             self._u_prev, self.params.vehicle)
        aug = np.zeros((6, 6))                                   # ZOH of [A B c] (eq 38)
        aug[:4, :4], aug[:4, 4], aug[:4, 5] = a_c, b_c, c_c
        e = expm_taylor(aug * self.dt_s)
        a_t = np.zeros((5, 5))                                   # xi = [x; u_prev]
        a_t[:4, :4], a_t[:4, 4], a_t[4, 4] = e[:4, :4], e[:4, 4], 1.0
        out = np.zeros((4, 5))                                   # [phi, Y, beta, a_y] of xi
        out[0, 1] = out[1, 3] = 1.0
        out[2, 0] = 1.0 / max(vx, self.params.vehicle.min_slip_speed_mps)
        out[3] = h_vec
        cols = np.zeros((5, 3))                                  # xi0, B~ * du_max, c~
        cols[:, 0] = (ego.vy_mps, ego.yaw_rad, ego.yaw_rate_rps, ego.y_m, self._u_prev)
        cols[:4, 1], cols[4, 1] = e[:4, 4] * self._du_max, self._du_max
        cols[:4, 2] = e[:4, 5]
        seq = np.empty((self._n_p + 1, 5, 3))
        seq[0] = cols
        for k in range(self._n_p):
            seq[k + 1] = a_t @ seq[k]
        resp = out @ seq                                         # (N_p + 1, 4, 3)
        free = resp[1:, :, 0] + np.cumsum(resp[:-1, :, 2], axis=0)
        theta = resp[:-1, :, 1][self._lag] * self._causal        # (N_p, N_c, 4)
        return free, theta

    def update(self, ego: EgoState, plan: Plan) -> tuple[float, MpcDebug]:
        """The front-wheel angle (rad) for this period, eqs (39)-(43)."""
        n_p, n_c = self._n_p, self._n_c
        if plan.y_m.shape[0] != n_p + 1 or plan.yaw_rad.shape[0] != n_p + 1:
            raise ValueError(f"plan must have N_p + 1 = {n_p + 1} points, got {plan.y_m.shape[0]}")
        t0 = time.perf_counter()
        free, theta = self._predict(ego)
        phi0 = ego.yaw_rad
        ref = np.empty((n_p, 2))                                 # eq (39) y_ref, k = 1..N_p
        d_yaw = np.asarray(plan.yaw_rad[1:], dtype=float) - phi0
        ref[:, 0] = phi0 + np.arctan2(np.sin(d_yaw), np.cos(d_yaw))
        ref[:, 1] = plan.y_m[1:]
        th_y = theta[:, :, :2].transpose(0, 2, 1).reshape(2 * n_p, n_c)
        err0 = (free[:, :2] - ref).reshape(2 * n_p)
        wth = th_y * self._w_y[:, None]
        self._p_dense[:n_c, :n_c] = 2.0 * (th_y.T @ wth) + self._r_block   # eq (39) Q and R
        self._q[:n_c] = 2.0 * (wth.T @ err0)
        beta = theta[:, :, 2] / self._beta_max                   # eq (40) sideslip
        ay = theta[:, :, 3] / self._ay_max                       # eq (40) lateral accel
        self._a_dense[self._soft, :n_c] = np.concatenate([beta, beta, ay, ay])
        fb, fa = free[:, 2] / self._beta_max, free[:, 3] / self._ay_max
        s0 = 2 * n_c
        self._u[s0:s0 + n_p] = 1.0 - fb
        self._l[s0 + n_p:s0 + 2 * n_p] = -1.0 - fb
        self._u[s0 + 2 * n_p:s0 + 3 * n_p] = 1.0 - fa
        self._l[s0 + 3 * n_p:s0 + 4 * n_p] = -1.0 - fa
        self._l[:n_c] = -self._delta_max - self._u_prev          # eq (41) U bounds
        self._u[:n_c] = self._delta_max - self._u_prev
        px = self._p_dense.T[self._p_pattern_t]
        ax = self._a_dense.T[self._a_pattern_t]
        if self._solver is None:
            self._solver = osqp.OSQP()
            p_csc, a_csc = self._p_csc.copy(), self._a_csc.copy()
            p_csc.data, a_csc.data = px, ax
            # OSQP's default tolerances; a fixed adaptive-rho interval (not OSQP's timed
            # "automatic" one) and the default time_limit (1e10 s: none).
            self._solver.setup(p_csc, self._q, a_csc, self._l, self._u, verbose=False,
                               warm_starting=True, polishing=False,
                               max_iter=self.params.mpc.max_iter, eps_abs=1e-3, eps_rel=1e-3,
                               adaptive_rho_interval=25, check_termination=5)
        else:
            self._solver.update(q=self._q, l=self._l, u=self._u, Px=px, Ax=ax)
        res = self._solver.solve(raise_error=False)
        status = str(res.info.status)
        solved = res.info.status_val == osqp.SolverStatus.OSQP_SOLVED
        slack = 0.0
        if solved:
            z0 = min(max(float(res.x[0]), -1.0), 1.0)
            slack = max(float(res.x[n_c]), 0.0)
            steer = min(max(self._u_prev + z0 * self._du_max, -self._delta_max), self._delta_max)
        else:
            steer = self._u_prev                                 # hold the last steering
        self._u_prev = steer                                     # eq (43)
        return steer, MpcDebug(status=status, solved=solved,
                               solve_ms=(time.perf_counter() - t0) * 1e3,
                               iterations=int(res.info.iter), slack=slack)
