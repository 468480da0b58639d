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
  far below OSQP's tolerance); the Y row, which carries the heading, is exact every step.
- Compiled core: the discretisation, the prediction and the QP's data (P, q, the soft rows of A,
  l, u, and their CSC values) are numba kernels (:mod:`sumo_apf.jit`) over floats and arrays
  that the class keeps; a step costs a few microseconds of them (about 5 of them rediscretising:
  vx moves beyond the tolerance at almost every step of a bench episode) besides OSQP's update
  (a refactorisation: P changes) and solve.
- The cost (39) penalises all N_c increments; epsilon is shared by the sideslip and lateral
  acceleration bounds, each normalised by its limit (|beta| / beta_max <= 1 + eps); the steering
  angle and rate bounds are hard (always feasible: delta-u = 0 satisfies them).
- The decision variables are delta-u in units of the rate bound (|z| <= 1), for conditioning.
- A solve that does not report "solved" (iteration cap, inaccurate, non-convex...) never raises:
  the last steering is held and the status reported. OSQP is set up once per episode (at the
  first update after construction or reset, from real data, so its scaling fits) and then only
  updated with a fixed sparsity pattern, warm-started; no wall-clock limit, a fixed adaptive-rho
  interval, so results do not depend on machine load.

OSQP settings (``_OSQP_SETTINGS``), chosen by measurement: the QPs of 4 closed-loop episodes of
the bench scenario (20 s, 1200 and 300 veh/h/lane, seeds 0 and 1: 1600 QPs) and of the
lane-change loop at 10, 20, 30 m/s (720 QPs, the soft bounds active) were recorded and replayed
in sequence (warm-started) with each candidate, update + solve timed per step (the least of 3
replays), the first move compared with a reference solve (eps 1e-10, polished):

- before (eps 1e-3, scaling 10, alpha 1.6, termination checked every 5 iterations, adaptive rho
  every 25): median 56 / 62 us, p99 85 / 135 us (bench / lane change), first move within
  5.5e-5 / 5.0e-4 rad of the reference;
- chosen (scaling 1, alpha 1.2, check every 10): median 36 / 36 us, p99 49 / 37 us, within
  2.0e-5 / 3.7e-5 rad; every QP solved.

OSQP redoes its Ruiz scaling at every update of P (each step): ~2 us per scaling iteration
(bench median 35, 46, 56, 76 us at 0, 5, 10, 20 iterations); one iteration keeps the accuracy
(none: 2.1e-4 rad). alpha 1.2 converges in fewer iterations (lane change p99 50 -> 37 us). The
others did not pay: adaptive rho off left 1 % unsolved (median 103 us); its interval 50 or 100,
sigma 1e-4, rho 0.01 or 1 changed < 1 us; no warm start +7 us, polishing +6 us, eps 1e-4 +7 us;
eps 1e-2 saved 7 us at 8 times the error.

Per step, after the first (set up through ``osqp.OSQP``), the update and solve go to the compiled
solver object that interface wraps, ``update_data_vec`` then ``update_data_mat`` then ``solve``:
the interface's own update adds only its clamp of l and u to +-OSQP_INFTY (l and u hold that
value instead of +-inf, so OSQP receives the same numbers) and bookkeeping for derivatives; its
solve, a results object. Status, iterations and the solution are read once. Results are bit for
bit those of the interface; the bench's mpc lap fell from 82 to 62 us per step (1200 veh/h/lane;
300: 77 to 58-63), a replay of its 400 steps from 49.6 to 40.4 us (median).
"""
from __future__ import annotations

import math
import time
from typing import Any, NamedTuple

import numpy as np
import osqp
import scipy.sparse as sp

from sumo_apf.angles import wrap_angle
from sumo_apf.jit import kernel
from sumo_apf.params import G_MPS2, Params, VehicleParams
from sumo_apf.planner.plan import Plan
from sumo_apf.vehicle.dynamics import PlantConstants, lateral_coefficients
from sumo_apf.vehicle.state import EgoState

_TAYLOR_ORDER = 8  # with ||M dt|| / 2^s <= 0.5 the truncation error is below 1e-8
# The vx part of the discretised model (eq 38) is reused while vx stays within this of the
# speed it was made at (module docstring, "Cost"); an accuracy bound like _TAYLOR_ORDER.
_VX_TOLERANCE_MPS = 1e-3
# OSQP's settings besides the iteration cap (MpcParams.max_iter), chosen by measurement (module
# docstring, "OSQP settings"); no time_limit (OSQP's default 1e10 s: none).
_OSQP_SETTINGS = dict(eps_abs=1e-3, eps_rel=1e-3, warm_starting=True, polishing=False,
                      adaptive_rho_interval=25, check_termination=10, scaling=1, alpha=1.2)
_OSQP_INFTY = float(osqp.constant("OSQP_INFTY"))  # OSQP's interface clamps l and u to +-this
_OSQP_SOLVED = int(osqp.SolverStatus.OSQP_SOLVED)


class MpcDebug(NamedTuple):
    """One update's record: OSQP status, whether its solution was applied, wall time of the
    update (ms, informative only), OSQP iterations, slack epsilon (fraction of the bounds)."""
    status: str
    solved: bool
    solve_ms: float
    iterations: int
    slack: float


@kernel("void(float64[:, ::1], float64[:, ::1], float64[:, ::1])")
def _matmul(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """out = a @ b for small matrices, out distinct from a and b (loops: no BLAS call)."""
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            acc = 0.0
            for k in range(a.shape[1]):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc


@kernel("float64[:, ::1](float64[:, ::1])")
def expm_taylor(m: np.ndarray) -> np.ndarray:
    """exp(m) of a small dense matrix by scaling and squaring a Taylor series."""
    norm = np.abs(m).sum(axis=1).max()
    s = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    a = m / (2.0 ** s)
    eye = np.eye(m.shape[0])
    e = eye + a / _TAYLOR_ORDER
    product = np.empty_like(e)
    for k in range(_TAYLOR_ORDER - 1, 0, -1):                       # Horner: I + a e / k
        _matmul(a, e, product)
        for i in range(e.shape[0]):
            for j in range(e.shape[1]):
                e[i, j] = eye[i, j] + product[i, j] / k
    for _ in range(s):
        _matmul(e, e, product)
        e, product = product, e
    return e


@kernel("void(float64, float64[::1], float64[:, ::1], float64[::1])")
def _lateral_rows(vx: float, k: np.ndarray, f_c: np.ndarray, h_w: np.ndarray) -> None:
    """f_c (3, 4) and h_w (4) of :func:`lateral_model` (k: the PlantConstants array)."""
    a_vv, a_vr, a_rv, a_rr, b_v, b_r = lateral_coefficients(vx, k)
    f_c[:] = 0.0
    f_c[0, 0], f_c[0, 2], f_c[0, 3] = a_vv, a_vr, b_v                # eq (35) y
    f_c[1, 2] = 1.0                                                  # phi_dot = r
    f_c[2, 0], f_c[2, 2], f_c[2, 3] = a_rv, a_rr, b_r                # eq (35) yaw
    h_w[0], h_w[1], h_w[2], h_w[3] = a_vv, 0.0, a_vr + vx, b_v       # a_y = vy_dot + vx r


def lateral_model(vx: float, vehicle: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """The part of the linearisation (eq 37) of the plant's own f
    (:func:`sumo_apf.vehicle.dynamics.derivatives`, eqs 35-36) that depends on vx alone:
    [vy_dot, phi_dot, r_dot] = F_c w for w = [vy, phi, r, delta] (F_c: (3, 4)), and the lateral
    acceleration a_y = vy_dot + vx r = h w. Exact: the tyres are linear."""
    f_c, h_w = np.empty((3, 4)), np.empty(4)
    _lateral_rows(vx, PlantConstants.of(vehicle).array(), f_c, h_w)
    return f_c, h_w


@kernel("UniTuple(float64, 3)(float64, float64, float64)")
def heading_row(vx: float, vy: float, phi: float) -> tuple[float, float, float]:
    """Y_dot = vx sin(phi) + vy cos(phi) of eq (36) linearised at (vy, phi) with vx held:
    Y_dot ~ y_vy vy + y_phi phi + c_y (Y and r do not enter); returns (y_vy, y_phi, c_y)."""
    cos_phi, sin_phi = math.cos(phi), math.sin(phi)
    y_phi = vx * cos_phi - vy * sin_phi                          # d Y_dot / d phi, eq (36)
    return cos_phi, y_phi, vx * sin_phi - y_phi * phi            # f(x0) - A x0


@kernel("void(float64[:, ::1], float64[:, :, ::1])")
def _matrix_powers(f: np.ndarray, powers: np.ndarray) -> None:
    """powers (n + 1, k, k) filled with f^0 .. f^n."""
    powers[0] = np.eye(f.shape[0])
    for i in range(1, powers.shape[0]):
        _matmul(powers[i - 1], f, powers[i])


@kernel("void(float64, float64, float64[::1], float64[:, :, ::1])")
def _discretise(vx: float, dt_s: float, k: np.ndarray, maps: np.ndarray) -> None:
    """The horizon maps of speed vx (eq 38), maps (N_p, 5, 4): row k-1 maps w = [vy, phi, r, u]
    (u held) at time 0 to [phi, beta, a_y] at prediction k, and to the vy and phi rows of
    K sum_{i<k} F^i, whose product with the Y row [y_vy, y_phi] gives Y_k - Y_0 - k c_Y dt
    (k: the PlantConstants array).

    w_dot = F_c w (:func:`lateral_model`, w's rows of eq 37 plus u_dot = 0) has the exact
    zero-order hold w_{k+1} = F w_k, F = exp(F_c dt); Y_dot = h w + c_Y
    (:func:`heading_row`, constant over the horizon) gives Y_{k+1} = Y_k + h K w_k + c_Y dt,
    K = int_0^dt exp(F_c s) ds. Both from one exponential (C. Van Loan, IEEE TAC 23, 1978):
    exp([[F_c, I], [0, 0]] dt) = [[F, K], [0, I]]."""
    f_c, h_w = np.empty((3, 4)), np.empty(4)
    _lateral_rows(vx, k, f_c, h_w)
    van_loan = np.zeros((8, 8))
    van_loan[:3, :4] = f_c * dt_s
    for i in range(4):
        van_loan[i, 4 + i] = dt_s
    e = expm_taylor(van_loan)                                        # eq (38)
    powers = np.empty((maps.shape[0] + 1, 4, 4))
    _matrix_powers(np.ascontiguousarray(e[:4, :4]), powers)          # F^0 .. F^N_p
    out = np.zeros((3, 4))                                           # [phi, beta, a_y] of w
    out[0, 1] = 1.0
    out[1, 0] = 1.0 / max(vx, k[0])                                  # eq (40) beta = vy / vx
    out[2] = h_w
    k_rows = np.ascontiguousarray(e[:2, 4:])                         # K's vy and phi rows
    power_sum = np.zeros((4, 4))
    for j in range(maps.shape[0]):
        power_sum += powers[j]
        _matmul(out, powers[j + 1], maps[j, :3])
        _matmul(k_rows, power_sum, maps[j, 3:])


@kernel("void(float64, float64, float64, float64, float64, float64, float64, float64, "
        "float64[:, :, ::1], float64[:, ::1], float64[:, ::1])")
def _predict(vx: float, vy: float, phi: float, r: float, y: float, u_prev: float, du_max: float,
             dt_s: float, maps: np.ndarray, free: np.ndarray, g: np.ndarray) -> None:
    """Free response free (N_p, 4) of [phi, beta, a_y, Y] over the horizon (u_prev held) and
    its response g (N_p, 4) to one increment of du_max held from time 0 (the Toeplitz
    sensitivities' g), eq (38), from the maps of :func:`_discretise`."""
    y_vy, y_phi, c_y = heading_row(vx, vy, phi)                      # Y row of A, eq (36)
    for j in range(maps.shape[0]):
        m = maps[j]
        for o in range(3):
            free[j, o] = m[o, 0] * vy + m[o, 1] * phi + m[o, 2] * r + m[o, 3] * u_prev
            g[j, o] = m[o, 3] * du_max
        k_vy = m[3, 0] * vy + m[3, 1] * phi + m[3, 2] * r + m[3, 3] * u_prev
        k_phi = m[4, 0] * vy + m[4, 1] * phi + m[4, 2] * r + m[4, 3] * u_prev
        free[j, 3] = y + k_vy * y_vy + k_phi * y_phi + (j + 1) * dt_s * c_y
        g[j, 3] = (m[3, 3] * y_vy + m[4, 3] * y_phi) * du_max


@kernel("void(float64[:, ::1], float64[:, ::1], float64[::1])")
def _csc_values(dense: np.ndarray, pattern: np.ndarray, out: np.ndarray) -> None:
    """out: the entries of dense where pattern is non-zero, column by column, rows ascending
    (the data array of the CSC matrix of that pattern, :func:`_csc_pattern`)."""
    n = 0
    for j in range(dense.shape[1]):
        for i in range(dense.shape[0]):
            if pattern[i, j] != 0.0:
                out[n] = dense[i, j]
                n += 1


def _csc_pattern(pattern: np.ndarray) -> sp.csc_matrix:
    """A CSC matrix with an explicit entry (1.0) at every True of ``pattern`` (sorted indices:
    the order of :func:`_csc_values`)."""
    return sp.csc_matrix(pattern.astype(np.float64))


@kernel("void(float64[:, ::1], float64[:, ::1], float64[::1], float64[::1], float64, float64, "
        "float64, float64, float64, float64, float64, float64, float64[:, ::1], float64[:, ::1], "
        "float64[:, ::1], float64[:, ::1], float64[::1], float64[::1], float64[::1], "
        "float64[::1], float64[::1])")
def _qp_data(free: np.ndarray, g: np.ndarray, d_yaw: np.ndarray, y_ref: np.ndarray,
             phi0: float, u_prev: float, q_yaw: float, q_y: float, r_u: float, beta_max: float,
             ay_max: float, delta_max: float, p_dense: np.ndarray, a_dense: np.ndarray,
             p_pattern: np.ndarray, a_pattern: np.ndarray, px: np.ndarray, ax: np.ndarray,
             q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """One step's QP in z = [delta-u / du_max (N_c), eps] from free and g of :func:`_predict`:
    P's delta-u block and q (eq 39; r_u = 2 R du_max^2), the soft rows of A and their bounds
    (eq 40), the steering bounds (eq 41), and the CSC values px, ax of P and A (rows and fixed
    entries as set up by :class:`LateralMpc`). d_yaw: the plan's heading relative to phi0,
    wrapped; y_ref: the plan's Y; both (N_p + 1), from the ego's point."""
    n_p, n_c = g.shape[0], p_dense.shape[0] - 1
    e_phi = free[:, 0] - phi0 - d_yaw[1:]                            # eq (39) y - y_ref
    e_y = free[:, 3] - y_ref[1:]
    for a in range(n_c):                       # eq (39): Theta^T Q Theta + R, Theta^T Q E
        grad = 0.0
        for k in range(a, n_p):
            grad += q_yaw * g[k - a, 0] * e_phi[k] + q_y * g[k - a, 3] * e_y[k]
        q[a] = 2.0 * grad
        for b in range(a, n_c):
            hess = 0.0
            for k in range(b, n_p):
                hess += q_yaw * g[k - a, 0] * g[k - b, 0] + q_y * g[k - a, 3] * g[k - b, 3]
            p_dense[a, b] = p_dense[b, a] = 2.0 * hess + (r_u if a == b else 0.0)
        lo[a] = -delta_max - u_prev                                  # eq (41) U bounds
        hi[a] = delta_max - u_prev
    for s in range(2):                         # eq (40): rows beta (s = 0), a_y (s = 1)
        out, limit = 1 + s, beta_max if s == 0 else ay_max
        upper = 2 * n_c + 2 * n_p * s                                # g z - eps <= 1 - free
        lower = upper + n_p                                          # g z + eps >= -1 - free
        for k in range(n_p):
            hi[upper + k] = 1.0 - free[k, out] / limit
            lo[lower + k] = -1.0 - free[k, out] / limit
            for j in range(min(k + 1, n_c)):
                a_dense[upper + k, j] = a_dense[lower + k, j] = g[k - j, out] / limit
    _csc_values(p_dense, p_pattern, px)
    _csc_values(a_dense, a_pattern, ax)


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
        self._vehicle = PlantConstants.of(params.vehicle).array()
        self._delta_max = math.radians(params.vehicle.delta_max_deg)
        self._du_max = math.radians(mp.d_delta_max_dps) * dt_s            # eq (40), per period
        self._beta_max = math.radians(mp.beta_max_deg)
        self._ay_max = mp.ay_max_g * G_MPS2
        self._r_u = 2.0 * mp.r * self._du_max ** 2                         # eq (39) R
        # QP in z = [delta-u / du_max (N_c), eps]; rows: u bounds (N_c), du bounds (N_c),
        # beta <= 1 + eps, beta >= -1 - eps, a_y <= 1 + eps, a_y >= -1 - eps (N_p each), eps >= 0.
        n, m = n_c + 1, 2 * n_c + 4 * n_p + 1
        soft = slice(2 * n_c, 2 * n_c + 4 * n_p)
        self._a_dense = np.zeros((m, n))              # the soft block's entries set by _qp_data
        self._a_dense[:n_c, :n_c] = np.tril(np.ones((n_c, n_c))) * self._du_max  # eq (41) U
        self._a_dense[n_c:2 * n_c, :n_c] = np.eye(n_c)                     # eq (41) dU bounds
        self._a_dense[soft, n_c] = np.tile(np.repeat([-1.0, 1.0], n_p), 2)
        self._a_dense[-1, n_c] = 1.0                                       # eq (41) eps >= 0
        a_pattern = self._a_dense != 0.0
        a_pattern[soft, :n_c] = np.tile(np.arange(n_p)[:, None] >= np.arange(n_c), (4, 1))
        self._a_pattern = a_pattern.astype(np.float64)
        self._a_csc = _csc_pattern(a_pattern)
        p_pattern = np.zeros((n, n), dtype=bool)
        p_pattern[:n_c, :n_c] = np.triu(np.ones((n_c, n_c), dtype=bool))
        p_pattern[n_c, n_c] = True
        self._p_pattern = p_pattern.astype(np.float64)
        self._p_csc = _csc_pattern(p_pattern)
        self._p_dense = np.zeros((n, n))              # the delta-u block set by _qp_data
        self._p_dense[n_c, n_c] = 2.0 * mp.rho                             # eq (39) rho eps^2
        self._px, self._ax = np.empty(self._p_csc.nnz), np.empty(self._a_csc.nnz)
        self._l = np.full(m, -_OSQP_INFTY)           # OSQP's infinity, as its interface clamps
        self._u = np.full(m, _OSQP_INFTY)
        self._l[n_c:2 * n_c], self._u[n_c:2 * n_c] = -1.0, 1.0
        self._l[-1] = 0.0
        self._q = np.zeros(n)
        self._maps = np.empty((n_p, 5, 4))
        self._free = np.empty((n_p, 4))
        self._g = np.empty((n_p, 4))
        self.reset()

    def reset(self) -> None:
        """Forget the last steering, the solver's warm start and the model (a new episode)."""
        self._u_prev = 0.0
        self._solver: Any = None                      # OSQP's compiled solver object
        self._model_vx: float | None = None

    def _predict(self, ego: EgoState) -> tuple[np.ndarray, np.ndarray]:
        """Free response (N_p, 4) of [phi, beta, a_y, Y] over the horizon (the last steering
        held) and its response (N_p, 4) to one normalised increment held from time 0 (the
        Toeplitz sensitivities' g), eq (38); the vx part rediscretised where vx has moved
        beyond the reuse tolerance."""
        vx = ego.vx_mps
        if self._model_vx is None or abs(vx - self._model_vx) > _VX_TOLERANCE_MPS:
            _discretise(vx, self.dt_s, self._vehicle, self._maps)
            self._model_vx = vx
        _predict(vx, ego.vy_mps, ego.yaw_rad, ego.yaw_rate_rps, ego.y_m, self._u_prev,
                 self._du_max, self.dt_s, self._maps, self._free, self._g)
        return self._free, self._g

    def update(self, ego: EgoState, plan: Plan) -> tuple[float, MpcDebug]:
        """The front-wheel angle (rad) for this period, eqs (39)-(43)."""
        n_p, n_c = self._n_p, self._n_c
        if plan.y_m.shape[0] != n_p + 1 or plan.yaw_rad.shape[0] != n_p + 1:
            raise ValueError(f"plan must have N_p + 1 = {n_p + 1} points, got {plan.y_m.shape[0]}")
        t0 = time.perf_counter()
        free, g = self._predict(ego)
        phi0 = ego.yaw_rad
        d_yaw = wrap_angle(np.asarray(plan.yaw_rad, dtype=np.float64) - phi0)  # eq (39) y_ref
        mp = self.params.mpc
        _qp_data(free, g, d_yaw, np.ascontiguousarray(plan.y_m, dtype=np.float64), phi0,
                 self._u_prev, mp.q_yaw, mp.q_y, self._r_u, self._beta_max, self._ay_max,
                 self._delta_max, self._p_dense, self._a_dense, self._p_pattern,
                 self._a_pattern, self._px, self._ax, self._q, self._l, self._u)
        solver = self._solver
        if solver is None:
            interface = osqp.OSQP()
            p_csc, a_csc = self._p_csc.copy(), self._a_csc.copy()
            p_csc.data, a_csc.data = self._px.copy(), self._ax.copy()
            interface.setup(p_csc, self._q, a_csc, self._l, self._u, verbose=False,
                            max_iter=mp.max_iter, **_OSQP_SETTINGS)
            solver = self._solver = interface._solver
        else:                                    # what OSQP.update does, minus its bookkeeping
            solver.update_data_vec(self._q, self._l, self._u)               # q, l, u
            solver.update_data_mat(self._px, None, self._ax, None)          # all of P, A
        solver.solve()
        info = solver.info
        solved = info.status_val == _OSQP_SOLVED
        slack = 0.0
        if solved:
            x = solver.solution.x.tolist()                       # floats, in one call
            z0 = min(max(x[0], -1.0), 1.0)
            slack = max(x[n_c], 0.0)
            steer = min(max(self._u_prev + z0 * self._du_max, -self._delta_max), self._delta_max)
        else:
            steer = self._u_prev                                 # hold the last steering
        self._u_prev = steer                                     # eq (43)
        return steer, MpcDebug(status=info.status, solved=solved,
                               solve_ms=(time.perf_counter() - t0) * 1e3,
                               iterations=info.iter, slack=slack)
