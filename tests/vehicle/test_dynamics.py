"""The 3-DOF bicycle model, eqs (33)-(36): hand-computed forces, steady-state gains, standstill."""
import math

import numpy as np
import pytest

from sumo_apf.params import build_params
from sumo_apf.vehicle import dynamics
from sumo_apf.vehicle.dynamics import BicycleModel, PlantConstants, derivatives
from sumo_apf.vehicle.state import EgoState

DT_S = 0.05


def run(model, state, steer, accel, seconds):
    """The states after each of seconds / DT_S steps."""
    states = []
    for _ in range(round(seconds / DT_S)):
        state = model.step(state, steer, accel, DT_S)
        states.append(state)
    return states


def test_tyre_forces_and_accelerations_hand_computed():
    """Eqs (34)-(35) at vx = 20 m/s, vy = r = 0, delta = 0.02 rad: alpha_f = 0.02, F_yf = 1200 N
    per tyre, F_yr = 0; a_y = 2 F_yf / m; a_x = -2 F_yf delta / m (the corrected sign: steering
    costs speed); r_dot = 2 a F_yf / I_z."""
    vehicle = build_params().vehicle
    model = BicycleModel(vehicle)
    state = EgoState(x_m=0.0, y_m=0.0, yaw_rad=0.0, vx_mps=20.0)
    ax, ay = model.accelerations(state, 0.02)
    assert ay == pytest.approx(2 * 1200.0 / 1270.0, rel=1e-12)
    assert ax == pytest.approx(-2 * 1200.0 * 0.02 / 1270.0, rel=1e-12)
    x_dot = derivatives((20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), (0.02, 0.0), vehicle)
    assert x_dot[3] == pytest.approx(2 * 1.015 * 1200.0 / 1536.7, rel=1e-12)
    assert x_dot[0] == pytest.approx(ax, rel=1e-12) and x_dot[1] == pytest.approx(ay, rel=1e-12)


def test_straight_driving_keeps_lateral_position_and_heading():
    """Eq (36) with zero steering: Y and phi stay exactly constant, X advances at vx."""
    model = BicycleModel(build_params().vehicle)
    start = EgoState(x_m=5.0, y_m=1.875, yaw_rad=0.0, vx_mps=20.0)
    states = run(model, start, 0.0, 0.0, 10.0)
    assert all(s.y_m == 1.875 and s.yaw_rad == 0.0 and s.vy_mps == 0.0 for s in states)
    assert states[-1].x_m == pytest.approx(5.0 + 200.0, abs=1e-9)


@pytest.mark.parametrize("speed_mps", [10.0, 25.0])
def test_steady_turn_yaw_rate_gain(speed_mps):
    """Steady state of (35): r = v delta / (L (1 + K v^2)), K = m / L^2 (b / k1 - a / k2) with
    axle stiffnesses k = 2 C (positive stiffness; textbooks with negative k write a/k2 - b/k1)."""
    vehicle = build_params().vehicle
    model = BicycleModel(vehicle)
    delta = math.radians(1.0)
    final = run(model, EgoState(0.0, 0.0, 0.0, speed_mps), delta, 0.0, 15.0)[-1]
    length = vehicle.wheelbase_m
    k1, k2 = 2 * vehicle.c_yf_npr, 2 * vehicle.c_yr_npr
    gain_k = vehicle.mass_kg / length ** 2 * (vehicle.b_m / k1 - vehicle.a_m / k2)
    v = final.vx_mps
    expected = v * delta / (length * (1 + gain_k * v * v))
    assert final.yaw_rate_rps == pytest.approx(expected, rel=0.02)


def test_low_speed_steady_turn_is_kinematic():
    """Below the slip-speed floor the tyres relax to the kinematic bicycle: r = vx delta / L."""
    vehicle = build_params().vehicle
    model = BicycleModel(vehicle)
    final = run(model, EgoState(0.0, 0.0, 0.0, 1.0), 0.1, 0.0, 10.0)[-1]
    assert final.yaw_rate_rps == pytest.approx(final.vx_mps * 0.1 / vehicle.wheelbase_m, rel=0.02)
    assert final.vy_mps == pytest.approx(vehicle.b_m * final.yaw_rate_rps, rel=0.02)


def test_braking_to_standstill_stops_and_stays():
    """First-order drive lag with the brake limit: from 20 m/s the car stops after
    v^2 / (2 A) + v tau - A tau^2 / 2, never goes backwards and stays at rest with ax = 0."""
    vehicle = build_params().vehicle
    model = BicycleModel(vehicle)
    states = run(model, EgoState(0.0, 0.0, 0.0, 20.0), 0.0, -20.0, 12.0)
    vx = np.array([s.vx_mps for s in states])
    x = np.array([s.x_m for s in states])
    assert np.all(np.isfinite(vx)) and np.all(np.isfinite(x))
    assert np.all(vx >= 0.0) and np.all(np.diff(x) >= 0.0)
    assert vx[-40:].max() == 0.0 and states[-1].ax_mps2 == 0.0
    a, tau = vehicle.brake_max_mps2, vehicle.drive_lag_s
    assert x[-1] == pytest.approx(20.0 ** 2 / (2 * a) + 20.0 * tau - a * tau ** 2 / 2, rel=0.01)


def test_standstill_with_steering_does_not_move():
    """At rest, steering produces no motion and no lateral velocity (no slip-angle blow-up)."""
    model = BicycleModel(build_params().vehicle)
    start = EgoState(x_m=1.0, y_m=2.0, yaw_rad=0.3, vx_mps=0.0)
    final = run(model, start, math.radians(20.0), 0.0, 5.0)[-1]
    assert (final.x_m, final.y_m, final.yaw_rad, final.vx_mps) == (1.0, 2.0, 0.3, 0.0)
    assert final.vy_mps == 0.0 and final.yaw_rate_rps == 0.0


def test_drive_lag_first_order_response():
    """ax follows the demand through a first-order lag: ax(tau) = a (1 - e^-1)."""
    vehicle = build_params().vehicle
    model = BicycleModel(vehicle)
    states = run(model, EgoState(0.0, 0.0, 0.0, 20.0), 0.0, 2.0, vehicle.drive_lag_s)
    assert states[-1].ax_mps2 == pytest.approx(2.0 * (1 - math.exp(-1.0)), abs=1e-6)
    final = run(model, states[-1], 0.0, 50.0, 5.0)[-1]
    assert final.ax_mps2 == pytest.approx(vehicle.accel_max_mps2, abs=1e-6)


def test_stiff_overrides_get_more_substeps_and_stay_finite():
    """A low slip-speed floor makes the tyre modes stiff: RK4 takes enough sub-steps to stay
    stable, so a stop with steering stays finite."""
    params = build_params({"vehicle.min_slip_speed_mps": 0.2, "vehicle.substeps": 1})
    model = BicycleModel(params.vehicle)
    assert model.substeps(DT_S) > 1
    states = run(model, EgoState(0.0, 0.0, 0.0, 5.0), math.radians(10.0), -5.0, 4.0)
    assert all(math.isfinite(s.y_m) and math.isfinite(s.yaw_rate_rps) for s in states)
    assert states[-1].vx_mps == 0.0 and abs(states[-1].vy_mps) < 1e-6


def test_bound_constants_are_the_vehicles_and_clip_the_demand():
    """PlantConstants.of binds the VehicleParams the model reads; drive_command clips the demand to
    [-brake_max, accel_max] = [-7.59, 3.0] m/s^2 (the defaults)."""
    vehicle = build_params().vehicle
    k = PlantConstants.of(vehicle)
    assert k._asdict() == {name: getattr(vehicle, name) for name in PlantConstants._fields}
    assert [k.drive_command(a) for a in (-9.0, -7.59, -1.0, 2.5, 3.0, 7.0)] == [
        -7.59, -7.59, -1.0, 2.5, 3.0, 3.0]


# States (vx, vy, phi, r, X, Y, ax) and inputs (delta, drive command): cruising and steering,
# below the slip-speed floor, at rest braking, accelerating out of a turn.
STATES_INPUTS = [((20.0, 0.3, 0.1, 0.05, 10.0, 1.5, 0.4), (0.02, -1.0)),
                 ((1.2, -0.05, -0.4, 0.2, -3.0, 2.0, -2.0), (0.3, -7.0)),
                 ((0.0, 0.01, 2.5, -0.02, 0.0, 0.0, -1.0), (-0.2, -5.0)),
                 ((33.0, -0.6, -3.0, -0.3, 500.0, -8.0, 2.5), (-0.05, 3.0))]


@pytest.mark.parametrize(("x", "u"), STATES_INPUTS)
def test_kernels_equal_their_plain_python(x, u):
    """Every kernel of the model, compiled, gives its plain-Python function's numbers."""
    k = PlantConstants.of(build_params().vehicle).array()
    vx, vy, phi, r, px, py, ax = x
    delta, a_cmd = u
    cases = [(dynamics.body_accelerations, (vx, vy, r, ax, delta, k)),
             (dynamics._rates, (vx, vy, phi, r, ax, delta, a_cmd, k)),
             (dynamics._rk4, (*x, delta, a_cmd, 0.025, k)),
             (dynamics._integrate, (*x, delta, a_cmd, 0.025, 40, k)),
             (dynamics.lateral_coefficients, (vx, k))]
    for fn, args in cases:
        compiled, plain = fn(*args), fn.py_func(*args)
        assert len(compiled) == len(plain)
        np.testing.assert_allclose(compiled, plain, rtol=1e-12, atol=1e-12, err_msg=fn.__name__)
