"""The lateral MPC, eqs (37)-(43): model, zero/mirror properties, constraints in closed loop."""
import math

import numpy as np
import pytest
import scipy.linalg

from sumo_apf.control import lateral_mpc
from sumo_apf.control.lane_change_loop import closed_loop_lane_changes
from sumo_apf.control.lateral_mpc import LateralMpc, expm_taylor, heading_row, lateral_model
from sumo_apf.params import build_params
from sumo_apf.planner.plan import LC, LK, Plan
from sumo_apf.vehicle.dynamics import PlantConstants, derivatives
from sumo_apf.vehicle.state import EgoState

DT_S = 0.05
G = 9.80665


def linear_model(vx, vy, phi, veh):
    """Eq (37) assembled from lateral_model and heading_row: x_dot = A x + B delta + c for
    x = [vy, phi, r, Y], and a_y = h [x; delta]."""
    f_c, h_w = lateral_model(vx, veh)
    y_vy, y_phi, c_y = heading_row(vx, vy, phi)
    a_mat = np.zeros((4, 4))
    a_mat[:3, :3], a_mat[3, :2] = f_c[:, :3], (y_vy, y_phi)
    b_vec = np.append(f_c[:, 3], 0.0)
    return a_mat, b_vec, np.array((0.0, 0.0, 0.0, c_y)), np.insert(h_w, 3, 0.0)


def straight_plan(params, y_m, yaw_rad=0.0):
    """A plan along Y = y_m with heading yaw_rad at every point."""
    n = params.mpc.n_p + 1
    return Plan(x_m=np.zeros(n), y_m=np.full(n, y_m), yaw_rad=np.full(n, yaw_rad),
                target_speed_mps=20.0, mode=LK, target_lane=0)


def test_linearisation_matches_the_textbook_bicycle_matrices():
    """Eq (37) at vx = 18 m/s: A, B are the linear bicycle model's (Rajamani 2012, eq 2.45, axle
    stiffness 2C), the Y row is the Jacobian of (36) at the heading, and
    A x0 + B u0 + c = f(x0, u0)."""
    veh = build_params().vehicle
    vx, (vy, phi, r, y), u0 = 18.0, (0.3, 0.2, 0.1, 1.5), 0.02
    a_mat, b_vec, c_vec, h_vec = linear_model(vx, vy, phi, veh)
    m, iz, a, b = veh.mass_kg, veh.iz_kgm2, veh.a_m, veh.b_m
    cf, cr = 2 * veh.c_yf_npr, 2 * veh.c_yr_npr
    expected_a = np.array([
        [-(cf + cr) / (m * vx), 0.0, -vx - (a * cf - b * cr) / (m * vx), 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [-(a * cf - b * cr) / (iz * vx), 0.0, -(a * a * cf + b * b * cr) / (iz * vx), 0.0],
        [math.cos(phi), vx * math.cos(phi) - vy * math.sin(phi), 0.0, 0.0]])
    np.testing.assert_allclose(a_mat, expected_a, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(b_vec, [cf / m, 0.0, a * cf / iz, 0.0], rtol=1e-7, atol=1e-9)
    d = derivatives((vx, vy, phi, r, 0.0, y, 0.0), (u0, 0.0), veh)
    x0 = np.array([vy, phi, r, y])
    np.testing.assert_allclose(a_mat @ x0 + b_vec * u0 + c_vec, [d[1], d[2], d[3], d[5]],
                               rtol=1e-9, atol=1e-12)
    assert h_vec @ np.append(x0, u0) == pytest.approx(d[1] + vx * r, rel=1e-9)  # a_y


@pytest.mark.parametrize("vx", [1.5, 18.0, 35.0])
def test_analytic_linearisation_equals_the_plants_jacobian(vx):
    """Eq (37): the analytic A, B equal central differences of the plant's own f (eqs 35-36),
    also below the 3 m/s slip-speed floor (where the steering gain is vx / v_s)."""
    veh = build_params().vehicle
    z0 = np.array((0.2, 0.1, 0.05, 0.015))                      # vy, phi, r, delta

    def f(z):
        d = derivatives((vx, z[0], z[1], z[2], 0.0, 0.0, 0.0), (z[3], 0.0), veh)
        return np.array((d[1], d[2], d[3], d[5]))

    jac = np.empty((4, 4))
    for i, step in enumerate((1e-4, 1e-5, 1e-5, 1e-5)):
        dz = np.zeros(4)
        dz[i] = step
        jac[:, i] = (f(z0 + dz) - f(z0 - dz)) / (2 * step)
    a_mat, b_vec, c_vec, _ = linear_model(vx, z0[0], z0[1], veh)
    np.testing.assert_allclose(a_mat[:, :3], jac[:, :3], rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(b_vec, jac[:, 3], rtol=1e-7, atol=1e-8)
    x0 = np.array((z0[0], z0[1], z0[2], 0.0))
    np.testing.assert_allclose(a_mat @ x0 + b_vec * z0[3] + c_vec, f(z0), rtol=1e-12, atol=1e-12)


def zoh_horizon(params, ego, u_prev):
    """[phi, beta, a_y, Y] over N_p periods of the exact zero-order hold (scipy's expm of the
    linearised model, eq 38) with u_prev held, and with u_prev + du_max held, stepped one
    period at a time."""
    veh, n_p = params.vehicle, params.mpc.n_p
    du_max = math.radians(params.mpc.d_delta_max_dps) * DT_S
    a_mat, b_vec, c_vec, h_vec = linear_model(ego.vx_mps, ego.vy_mps, ego.yaw_rad, veh)
    aug = np.zeros((6, 6))
    aug[:4, :4], aug[:4, 4], aug[:4, 5] = a_mat, b_vec, c_vec
    e = scipy.linalg.expm(aug * DT_S)
    runs = []
    for u in (u_prev, u_prev + du_max):
        x = np.array((ego.vy_mps, ego.yaw_rad, ego.yaw_rate_rps, ego.y_m))
        rows = []
        for _ in range(n_p):
            x = e[:4, :4] @ x + e[:4, 4] * u + e[:4, 5]
            rows.append((x[1], x[0] / ego.vx_mps, h_vec @ np.append(x, u), x[3]))
        runs.append(np.array(rows))
    return runs[0], runs[1] - runs[0]


def test_condensed_horizon_equals_stepping_the_zero_order_hold():
    """Eq (38): the free response and the response to one increment of the condensed horizon
    (Van Loan exponential, powers of the transition) equal stepping the exact ZOH model; after
    a speed change beyond the model's 1 mm/s reuse tolerance, again at the new speed."""
    params = build_params()
    mpc = LateralMpc(params, DT_S)
    ego = EgoState(x_m=0.0, y_m=0.4, yaw_rad=0.03, vx_mps=22.0, vy_mps=0.05,
                   yaw_rate_rps=0.01)
    u_prev, _ = mpc.update(ego, straight_plan(params, 1.0))
    assert u_prev != 0.0
    for vx in (22.0, 14.0):
        moved = EgoState(x_m=0.0, y_m=0.5, yaw_rad=0.04, vx_mps=vx, vy_mps=0.06,
                         yaw_rate_rps=0.012)
        free, step = mpc._predict(moved)
        want_free, want_step = zoh_horizon(params, moved, u_prev)
        np.testing.assert_allclose(free, want_free, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(step, want_step, rtol=1e-7, atol=1e-12)


def test_zero_order_hold_matches_scipy_expm():
    """Eq (38) discretisation: the scaled Taylor series equals the matrix exponential."""
    params = build_params()
    for vx in (2.0, 20.0, 40.0):
        a_mat, b_vec, c_vec, _ = linear_model(vx, 0.1, 0.05, params.vehicle)
        aug = np.zeros((6, 6))
        aug[:4, :4], aug[:4, 4], aug[:4, 5] = a_mat, b_vec, c_vec
        np.testing.assert_allclose(expm_taylor(aug * DT_S), scipy.linalg.expm(aug * DT_S),
                                   rtol=1e-10, atol=1e-12)


def test_on_path_steers_zero():
    """Eq (39): on the path with its heading, the optimum is delta-u = 0."""
    params = build_params()
    mpc = LateralMpc(params, DT_S)
    ego = EgoState(x_m=0.0, y_m=1.875, yaw_rad=0.0, vx_mps=20.0)
    for _ in range(5):
        steer, debug = mpc.update(ego, straight_plan(params, 1.875))
        assert debug.solved and steer == 0.0 and debug.slack == 0.0


def test_mirrored_offsets_give_mirrored_steering():
    """The problem (39)-(41) is symmetric in Y and phi: mirrored offsets, mirrored steering; an
    ego right of the path (Y below) steers left (positive)."""
    params = build_params()
    answers = []
    for sign in (1.0, -1.0):
        mpc = LateralMpc(params, DT_S)
        ego = EgoState(x_m=0.0, y_m=-0.5 * sign, yaw_rad=-0.01 * sign, vx_mps=20.0,
                       vy_mps=-0.02 * sign, yaw_rate_rps=-0.005 * sign)
        answers.append([mpc.update(ego, straight_plan(params, 0.0))[0] for _ in range(3)])
    right, left = np.array(answers)
    assert right[0] > 0.0
    np.testing.assert_allclose(right, -left, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("speed_mps", [20.0, 30.0])
def test_closed_loop_lane_change_tracks_within_constraints(speed_mps):
    """MPC + bicycle model on a 3.75 m quintic lane change over 3 s and back: every bound of
    (40) holds in the plant (delta, delta rate, beta, a_y), lateral error RMS <= 0.2 m and
    max <= 0.6 m, every QP solved."""
    params = build_params()
    run = closed_loop_lane_changes(params, DT_S, speed_mps, n_steps=240)
    mp = params.mpc
    assert run.solved.all()
    assert np.sqrt(np.mean(run.lateral_error_m ** 2)) <= 0.2
    assert np.abs(run.lateral_error_m).max() <= 0.6
    assert np.abs(run.steer_rad).max() <= math.radians(params.vehicle.delta_max_deg)
    rate = np.abs(np.diff(np.concatenate([[0.0], run.steer_rad])))
    assert rate.max() <= math.radians(mp.d_delta_max_dps) * DT_S * (1 + 1e-9)
    assert np.abs(run.sideslip_rad).max() <= math.radians(mp.beta_max_deg)
    assert np.abs(run.ay_mps2).max() <= mp.ay_max_g * G
    assert np.abs(run.steer_rad).max() > math.radians(0.5)      # it did steer


def test_steering_rate_bound_holds_on_a_reference_jump():
    """Eq (40)-(41): a 3.75 m jump of the reference saturates the steering rate, never beyond
    9.4 deg/s; the hard bounds hold even when the soft ones are relaxed by epsilon."""
    params = build_params()
    mpc = LateralMpc(params, DT_S)
    ego = EgoState(x_m=0.0, y_m=0.0, yaw_rad=0.0, vx_mps=20.0)
    previous, rates = 0.0, []
    for _ in range(20):
        steer, _ = mpc.update(ego, straight_plan(params, 3.75))
        rates.append(abs(steer - previous) / DT_S)
        previous = steer
    assert max(rates) == pytest.approx(math.radians(params.mpc.d_delta_max_dps), rel=1e-6)


def test_failed_solve_holds_last_steering():
    """A solve that stops at the iteration cap is not applied: the last steering is held and
    the status reported, without raising."""
    params = build_params({"mpc.max_iter": 10})
    mpc = LateralMpc(params, DT_S)
    ego = EgoState(x_m=0.0, y_m=0.0, yaw_rad=0.0, vx_mps=30.0)
    previous, failures = 0.0, 0
    for _ in range(10):
        steer, debug = mpc.update(ego, straight_plan(params, 3.75))
        if not debug.solved:
            failures += 1
            assert steer == previous and debug.status != "solved"
        previous = steer
    assert failures > 0


def test_results_are_deterministic_and_reset_restarts():
    """The same inputs give bit-identical steering in two controllers, and after reset()."""
    params = build_params()
    ego = EgoState(x_m=0.0, y_m=0.3, yaw_rad=0.01, vx_mps=25.0)
    plan = Plan(x_m=np.zeros(params.mpc.n_p + 1), y_m=np.linspace(0.0, 1.0, params.mpc.n_p + 1),
                yaw_rad=np.full(params.mpc.n_p + 1, 0.02), target_speed_mps=25.0, mode=LC,
                target_lane=1)
    first, second = LateralMpc(params, DT_S), LateralMpc(params, DT_S)
    a = [first.update(ego, plan)[0] for _ in range(5)]
    b = [second.update(ego, plan)[0] for _ in range(5)]
    first.reset()
    c = [first.update(ego, plan)[0] for _ in range(5)]
    assert a == b == c


def test_plan_of_wrong_length_is_rejected():
    """The plan must have N_p + 1 points (eq 39's reference over the horizon)."""
    params = build_params()
    mpc = LateralMpc(params, DT_S)
    short = Plan(x_m=np.zeros(3), y_m=np.zeros(3), yaw_rad=np.zeros(3), target_speed_mps=20.0,
                 mode=LK, target_lane=0)
    with pytest.raises(ValueError, match="N_p"):
        mpc.update(EgoState(0.0, 0.0, 0.0, 20.0), short)


def assert_kernel_matches_python(fn, *args):
    """The compiled kernel and its plain-Python function (fn.py_func) on copies of the same
    arguments: equal results and equal arrays written (tight tolerance)."""
    copies = [[a.copy() if isinstance(a, np.ndarray) else a for a in args] for _ in range(2)]
    results = [fn(*copies[0]), fn.py_func(*copies[1])]
    if results[0] is not None:
        np.testing.assert_allclose(results[0], results[1], rtol=1e-12, atol=1e-14)
    for compiled, plain in zip(*copies):
        if isinstance(compiled, np.ndarray):
            np.testing.assert_allclose(compiled, plain, rtol=1e-12, atol=1e-14)
    return copies[0]


@pytest.mark.parametrize("vx", [1.5, 18.0, 35.0])
def test_kernels_equal_their_plain_python(vx):
    """Every kernel of the MPC's step, compiled, writes and returns its plain-Python function's
    numbers: the exponential, the powers, the discretisation, the prediction and the QP data of
    a lane-change state at speeds below, within and above the usual range."""
    params = build_params()
    n_p = params.mpc.n_p
    k = PlantConstants.of(params.vehicle).array()
    rng = np.random.default_rng(int(vx))
    assert_kernel_matches_python(lateral_mpc._matmul, rng.normal(size=(3, 4)),
                                 rng.normal(size=(4, 5)), np.empty((3, 5)))
    van_loan = np.zeros((8, 8))
    van_loan[:3, :4], van_loan[:4, 4:] = rng.normal(size=(3, 4)) * vx * DT_S, np.eye(4) * DT_S
    assert_kernel_matches_python(expm_taylor, van_loan)
    assert_kernel_matches_python(lateral_mpc._lateral_rows, vx, k, np.empty((3, 4)), np.empty(4))
    assert_kernel_matches_python(heading_row, vx, 0.2, 0.3)
    assert_kernel_matches_python(lateral_mpc._matrix_powers, expm_taylor(van_loan)[:4, :4].copy(),
                                 np.empty((n_p + 1, 4, 4)))
    maps = assert_kernel_matches_python(lateral_mpc._discretise, vx, DT_S, k,
                                        np.empty((n_p, 5, 4)))[3]
    du_max = math.radians(params.mpc.d_delta_max_dps) * DT_S
    _, _, _, _, _, _, _, _, _, free, g = assert_kernel_matches_python(
        lateral_mpc._predict, vx, 0.1, 0.04, 0.02, 1.2, 0.01, du_max, DT_S, maps,
        np.empty((n_p, 4)), np.empty((n_p, 4)))
    mpc = LateralMpc(params, DT_S)
    written = assert_kernel_matches_python(
        lateral_mpc._qp_data, free, g, rng.normal(size=n_p + 1) * 0.05,
        np.linspace(0.0, 3.75, n_p + 1), 0.04, 0.01, 2000.0, 1000.0, 1.5, 0.2, 3.9, 0.5,
        mpc._p_dense, mpc._a_dense, mpc._p_pattern, mpc._a_pattern, mpc._px, mpc._ax, mpc._q,
        mpc._l, mpc._u)
    px, ax = written[16], written[17]
    assert np.all(np.isfinite(px)) and np.all(np.isfinite(ax)) and np.any(ax != 0.0)
    assert_kernel_matches_python(lateral_mpc._csc_values, written[13], mpc._a_pattern,
                                 np.empty(mpc._ax.size))


def test_csc_values_are_scipys_data_order():
    """The CSC values of a dense matrix are scipy's data array for the pattern's structure
    (column by column, rows ascending), so OSQP's updates fill the right entries."""
    rng = np.random.default_rng(3)
    dense = rng.normal(size=(7, 5))
    pattern = rng.random((7, 5)) < 0.5
    out = np.empty(int(pattern.sum()))
    lateral_mpc._csc_values(dense, pattern.astype(float), out)
    csc = lateral_mpc._csc_pattern(pattern)
    csc.data = out
    np.testing.assert_array_equal(csc.toarray(), np.where(pattern, dense, 0.0))
