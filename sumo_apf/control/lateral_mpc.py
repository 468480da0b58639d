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
- Discretisation: the paper uses Euler; here exact zero-order hold of the linearised model (a
  Van Loan matrix exponential by a scaled Taylor series, eq 38), accurate at 20 Hz.
- Linearisation (eq 37): of the plant's own model (one model for plant and controller): its
  tyres are linear, so the vy, r rows are exactly linear with coefficients of vx alone
  (:func:`sumo_apf.vehicle.dynamics.lateral_coefficients`), vx held; Y_dot = vx sin(phi) +
  vy cos(phi) is linearised at the current state and keeps its affine term.
- Cost: the vx part of the discretised horizon (the powers of the [vy, phi, r, u] transition) is
  kept while vx stays within 1e-3 m/s of the speed it was computed at (a relative model error
  of 1e-3 / vx, 1e-4 at 10 m/s; it moved the steering of the lane-change loop by < 1e-6 rad,
  far below OSQP's tolerance); the Y row, which carries the heading, is exact every step. Every
  step then costs two small products besides OSQP's update (a refactorisation: P changes) and
  solve.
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

import functools
import math
import time
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from sumo_apf.angles import wrap_angle
from sumo_apf.params import G_MPS2, Params, VehicleParams
from sumo_apf.planner.plan import Plan
from sumo_apf.vehicle.dynamics import PlantConstants, lateral_coefficients
from sumo_apf.vehicle.state import EgoState

_TAYLOR_ORDER = 8  # with ||M dt|| / 2^s <= 0.5 the truncation error is below 1e-8
# The vx part of the discretised model (eq 38) is reused while vx stays within this of the
# speed it was made at (module docstring, "Cost"); an accuracy bound like _TAYLOR_ORDER.
_VX_TOLERANCE_MPS = 1e-3


@dataclass(frozen=True)
class MpcDebug:
    """One update's record: OSQP status, whether its solution was applied, wall time of the
    update (ms, informative only), OSQP iterations, slack epsilon (fraction of the bounds)."""
    status: str
    solved: bool
    solve_ms: float
    iterations: int
    slack: float


@functools.cache
def _identity(n: int) -> np.ndarray:
    """The n x n identity, made once (read-only)."""
    eye = np.eye(n)
    eye.flags.writeable = False
    return eye


def expm_taylor(m: np.ndarray) -> np.ndarray:
    """exp(m) of a small dense matrix by scaling and squaring a Taylor series."""
    norm = float(np.abs(m).sum(axis=1).max())
    s = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    a = m / (2.0 ** s)
    eye = _identity(m.shape[0])
    e = eye + a / _TAYLOR_ORDER
    for k in range(_TAYLOR_ORDER - 1, 0, -1):
        e = eye + (a @ e) / k
    for _ in range(s):
        e = e @ e
    return e


def lateral_model(vx: float, vehicle: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """The part of the linearisation (eq 37) of the plant's own f
    (:func:`sumo_apf.vehicle.dynamics.derivatives`, eqs 35-36) that depends on vx alone:
    [vy_dot, phi_dot, r_dot] = F_c w for w = [vy, phi, r, delta] (F_c: (3, 4)), and the lateral
    acceleration a_y = vy_dot + vx r = h w. Exact: the tyres are linear."""
    a_vv, a_vr, a_rv, a_rr, b_v, b_r = lateral_coefficients(vx, PlantConstants.of(vehicle).array())
    f_c = np.array(((a_vv, 0.0, a_vr, b_v),                     # eq (35) y
                    (0.0, 0.0, 1.0, 0.0),                       # phi_dot = r
                    (a_rv, 0.0, a_rr, b_r)))                    # eq (35) yaw
    return f_c, np.array((a_vv, 0.0, a_vr + vx, b_v))


def heading_row(vx: float, vy: float, phi: float) -> tuple[float, float, float]:
    """Y_dot = vx sin(phi) + vy cos(phi) of eq (36) linearised at (vy, phi) with vx held:
    Y_dot ~ y_vy vy + y_phi phi + c_y (Y and r do not enter); returns (y_vy, y_phi, c_y)."""
    cos_phi, sin_phi = math.cos(phi), math.sin(phi)
    y_phi = vx * cos_phi - vy * sin_phi                          # d Y_dot / d phi, eq (36)
    return cos_phi, y_phi, vx * sin_phi - y_phi * phi            # f(x0) - A x0


def _matrix_powers(f: np.ndarray, powers: np.ndarray) -> None:
    """powers (n + 1, k, k) filled with f^0 .. f^n, by doubling: log2(n) batched products."""
    n = powers.shape[0] - 1
    powers[0] = _identity(f.shape[0])
    filled, f_filled = 1, f                                      # f_filled = f^filled
    while True:
        take = min(filled, n + 1 - filled)
        np.matmul(powers[:take], f_filled, out=powers[filled:filled + take])
        filled += take
        if filled > n:
            return
        f_filled = f_filled @ f_filled


def _csc_order(pattern: np.ndarray) -> tuple[sp.csc_matrix, np.ndarray]:
    """A CSC matrix with an explicit entry (1.0) at every True of ``pattern``, and the flat
    (row-major) indices into the dense matrix of its data array, which is how updates refill it."""
    cols, rows = np.nonzero(pattern.T)
    indptr = np.concatenate([[0], np.cumsum(pattern.sum(axis=0))])
    csc = sp.csc_matrix((np.ones(rows.size), rows, indptr), shape=pattern.shape)
    return csc, rows * pattern.shape[1] + cols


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
        self._ahead_s = dt_s * np.arange(1.0, n_p + 1)                     # prediction k * dt
        # Flat index maps of the Toeplitz sensitivities (eq 38): Theta[k-1, j] = g[k-1-j] for
        # j <= k-1, else 0, out of the step responses g_ext (N_p + 1, 4) of [phi, beta, a_y, Y]
        # with g_ext[0] = 0 and g_ext[l + 1] = g[l].
        k_idx = np.arange(n_p)[:, None] - np.arange(n_c)[None, :]
        causal = k_idx >= 0
        lag_ext = 4 * np.where(causal, k_idx + 1, 0)
        self._g_ext = np.zeros((n_p + 1, 4))
        # [phi, Y] rows interleaved (k-1, output) like the weights.
        self._theta_y_idx = np.stack([lag_ext, lag_ext + 3], axis=1).reshape(2 * n_p, n_c)
        # QP in z = [delta-u / du_max (N_c), eps]; rows: u bounds (N_c), du bounds (N_c),
        # beta <= 1 + eps, beta >= -1 - eps, a_y <= 1 + eps, a_y >= -1 - eps (N_p each), eps >= 0.
        n, m = n_c + 1, 2 * n_c + 4 * n_p + 1
        soft = slice(2 * n_c, 2 * n_c + 4 * n_p)
        a_dense = np.zeros((m, n))
        a_dense[:n_c, :n_c] = np.tril(np.ones((n_c, n_c))) * self._du_max  # eq (41) U bounds
        a_dense[n_c:2 * n_c, :n_c] = np.eye(n_c)                           # eq (41) dU bounds
        a_dense[soft, n_c] = np.tile(np.repeat([-1.0, 1.0], n_p), 2)
        a_dense[-1, n_c] = 1.0                                             # eq (41) eps >= 0
        a_pattern = a_dense != 0.0
        a_pattern[soft, :n_c] = np.tile(causal, (4, 1))
        self._a_csc, a_flat = _csc_order(a_pattern)
        self._ax = a_dense.ravel()[a_flat]           # the fixed entries; the soft ones per model
        # The soft block: rows beta, beta, a_y, a_y (eq 40) of g_ext, each over its bound.
        soft_src = np.full((m, n), -1)
        soft_src[soft, :n_c] = np.concatenate([lag_ext + 1] * 2 + [lag_ext + 2] * 2)
        soft_scale = np.zeros((m, n))
        soft_scale[soft, :n_c] = np.repeat([1.0 / self._beta_max, 1.0 / self._ay_max], 2 * n_p
                                           )[:, None]
        soft_src, soft_scale = soft_src.ravel()[a_flat], soft_scale.ravel()[a_flat]
        self._ax_soft = np.flatnonzero(soft_src >= 0)
        self._ax_soft_src = soft_src[self._ax_soft]
        self._ax_soft_scale = soft_scale[self._ax_soft]
        p_pattern = np.zeros((n, n), dtype=bool)
        p_pattern[:n_c, :n_c] = np.triu(np.ones((n_c, n_c), dtype=bool))
        p_pattern[n_c, n_c] = True
        self._p_csc, self._p_flat = _csc_order(p_pattern)
        self._p_dense = np.zeros((n, n))
        self._p_dense[n_c, n_c] = 2.0 * mp.rho                             # eq (39) rho eps^2
        self._r_block = 2.0 * mp.r * self._du_max ** 2 * np.eye(n_c)       # eq (39) R
        self._p_u = self._p_dense[:n_c, :n_c]                              # P's delta-u block
        self._l = np.full(m, -np.inf)
        self._u = np.full(m, np.inf)
        self._l[n_c:2 * n_c], self._u[n_c:2 * n_c] = -1.0, 1.0
        self._l[-1] = 0.0
        self._q = np.zeros(n)
        self._q_u = self._q[:n_c]
        # Views of the soft rows' bounds, (2, N_p) each: rows beta, a_y (eq 40).
        self._soft_u = self._u[soft].reshape(2, 2, n_p)[:, 0]
        self._soft_l = self._l[soft].reshape(2, 2, n_p)[:, 1]
        self._soft_bounds = np.array([[self._beta_max], [self._ay_max]])
        self._soft_free = np.empty((2, n_p))
        self._err = np.empty((n_p, 2))
        self._free = np.empty((n_p, 4))
        # Work arrays of _discretise and _predict (their fixed entries set here once).
        self._van_loan_dt = np.zeros((8, 8))
        self._van_loan_dt[:4, 4:] = np.eye(4) * dt_s
        self._van_loan_f = self._van_loan_dt[:3, :4]                      # F_c dt
        self._powers = np.empty((n_p + 1, 4, 4))
        self._power_sums = np.empty((n_p, 4, 4))
        self._out_rows = np.zeros((3, 4))
        self._out_rows[0, 1] = 1.0
        self._maps = np.empty((n_p, 6, 4))
        self._maps_u = self._maps[:, :, 3]                                 # column u
        self._steps = np.empty((n_p, 6))
        self._h_y = np.zeros(3)
        self._w = np.empty(4)
        self.reset()

    def reset(self) -> None:
        """Forget the last steering, the solver's warm start and the model (a new episode)."""
        self._u_prev = 0.0
        self._solver: osqp.OSQP | None = None
        self._model_vx: float | None = None

    def _discretise(self, vx: float) -> None:
        """The horizon maps of speed vx (eq 38), self._maps (N_p, 6, 4): row k-1 maps
        w = [vy, phi, r, u] (u held) at time 0 to [phi, beta, a_y] at prediction k, and to
        K_Y sum_{i<k} F^i, whose product with the Y row h gives Y_k - Y_0 - k c_Y dt.

        w_dot = F_c w (:func:`lateral_model`, w's rows of eq 37 plus u_dot = 0) has the exact
        zero-order hold w_{k+1} = F w_k, F = exp(F_c dt); Y_dot = h w + c_Y
        (:func:`heading_row`, constant over the horizon) gives Y_{k+1} = Y_k + h K w_k + c_Y dt,
        K = int_0^dt exp(F_c s) ds. Both from one exponential (C. Van Loan, IEEE TAC 23, 1978):
        exp([[F_c, I], [0, 0]] dt) = [[F, K], [0, I]]. Also the step responses of
        [phi, beta, a_y] and, over their bounds, the soft rows of the constraint matrix (eq 40)."""
        f_c, h_w = lateral_model(vx, self.params.vehicle)
        np.multiply(f_c, self.dt_s, self._van_loan_f)
        e = expm_taylor(self._van_loan_dt)
        powers = self._powers
        _matrix_powers(e[:4, :4], powers)                            # F^0 .. F^N_p
        out = self._out_rows                                          # [phi, beta, a_y] of w
        out[1, 0] = 1.0 / max(vx, self.params.vehicle.min_slip_speed_mps)
        out[2] = h_w
        np.matmul(out, powers[1:], out=self._maps[:, :3])
        np.matmul(e[:3, 4:], np.cumsum(powers[:-1], axis=0, out=self._power_sums),
                  out=self._maps[:, 3:])
        # Responses to one normalised increment held from time 0: column u of the maps.
        np.multiply(self._maps_u, self._du_max, self._steps)
        self._g_ext[1:, :3] = self._steps[:, :3]
        self._ax[self._ax_soft] = (self._g_ext.ravel()[self._ax_soft_src]   # eq (40)
                                   * self._ax_soft_scale)
        self._model_vx = vx

    def _predict(self, ego: EgoState) -> tuple[np.ndarray, np.ndarray]:
        """Free response (N_p, 4) of [phi, beta, a_y, Y] over the horizon (the last steering
        held) and its response (N_p, 4) to one normalised increment held from time 0 (the
        Toeplitz sensitivities' g), eq (38)."""
        vx = ego.vx_mps
        if self._model_vx is None or abs(vx - self._model_vx) > _VX_TOLERANCE_MPS:
            self._discretise(vx)
        h_y = self._h_y                                               # Y row of A, eq (36)
        h_y[0], h_y[1], c_y = heading_row(vx, ego.vy_mps, ego.yaw_rad)
        w = self._w
        w[:] = ego.vy_mps, ego.yaw_rad, ego.yaw_rate_rps, self._u_prev
        resp = self._maps @ w
        self._free[:, :3] = resp[:, :3]
        self._free[:, 3] = ego.y_m + resp[:, 3:] @ h_y + self._ahead_s * c_y
        self._g_ext[1:, 3] = self._steps[:, 3:] @ h_y
        return self._free, self._g_ext[1:]

    def update(self, ego: EgoState, plan: Plan) -> tuple[float, MpcDebug]:
        """The front-wheel angle (rad) for this period, eqs (39)-(43)."""
        n_p, n_c = self._n_p, self._n_c
        if plan.y_m.shape[0] != n_p + 1 or plan.yaw_rad.shape[0] != n_p + 1:
            raise ValueError(f"plan must have N_p + 1 = {n_p + 1} points, got {plan.y_m.shape[0]}")
        t0 = time.perf_counter()
        free, _ = self._predict(ego)                              # g is read via g_ext's maps
        phi0 = ego.yaw_rad
        d_yaw = np.asarray(plan.yaw_rad[1:], dtype=float) - phi0    # eq (39) y_ref, k = 1..N_p
        self._err[:, 0] = free[:, 0] - phi0 - wrap_angle(d_yaw)
        self._err[:, 1] = free[:, 3] - plan.y_m[1:]
        th_y = self._g_ext.ravel()[self._theta_y_idx]                # (2 N_p, N_c)
        wth = th_y * self._w_y[:, None]
        np.matmul(th_y.T, wth, out=self._p_u)                     # eq (39) Q and R
        self._p_u *= 2.0
        self._p_u += self._r_block
        np.matmul(wth.T, self._err.ravel(), out=self._q_u)
        self._q_u *= 2.0
        f_soft = np.divide(free[:, 1:3].T, self._soft_bounds, out=self._soft_free)  # eq (40)
        np.subtract(1.0, f_soft, out=self._soft_u)
        np.subtract(-1.0, f_soft, out=self._soft_l)
        self._l[:n_c] = -self._delta_max - self._u_prev          # eq (41) U bounds
        self._u[:n_c] = self._delta_max - self._u_prev
        px = self._p_dense.ravel()[self._p_flat]
        if self._solver is None:
            self._solver = osqp.OSQP()
            p_csc, a_csc = self._p_csc.copy(), self._a_csc.copy()
            p_csc.data, a_csc.data = px, self._ax.copy()
            # OSQP's default tolerances; a fixed adaptive-rho interval (not OSQP's timed
            # "automatic" one) and the default time_limit (1e10 s: none).
            self._solver.setup(p_csc, self._q, a_csc, self._l, self._u, verbose=False,
                               warm_starting=True, polishing=False,
                               max_iter=self.params.mpc.max_iter, eps_abs=1e-3, eps_rel=1e-3,
                               adaptive_rho_interval=25, check_termination=5)
        else:
            self._solver.update(q=self._q, l=self._l, u=self._u, Px=px, Ax=self._ax)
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
