"""Turning radius and influence range, eqs (17)-(22), with the default C-class car
(m = 1270 kg, a = 1.015 m, b = 1.895 m, C_yf = C_yr = 60 kN/rad, delta_max = 25 deg)."""
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sumo_apf.params import Params
from sumo_apf.planner import influence
from sumo_apf.planner.influence import influence_threshold_m, min_turning_radius_m, stability_factor_s2pm2

P = Params()
APF = P.apf
RHO0_10 = 2.91 * (1 + 1.0998e-3 * 100) / math.radians(25.0)  # eq (17) at |v| = 10 m/s: 7.403 m
S_BRAKE = 37.4223                                              # eq (8), Scenario 1


def relative_angle_rad(dx, dy, rvx, rvy):
    return influence.relative_angle_rad(dx, dy, rvx, rvy, math.hypot(rvx, rvy))


def influence_range_m(d, beta, s_brake, s_steer, rho0, apf):
    return influence.influence_range_m(d, beta, s_brake, s_steer, rho0, math.radians(apf.crash_angle_deg),
                                       apf.k_b, apf.k_s)


def test_eq18_stability_factor_of_the_default_car():
    # m / L^2 (a / k_2 - b / k_1), k_i = -2 C_y: 1270 / 2.91^2 * (1.895 - 1.015) / 120000
    assert stability_factor_s2pm2(P.vehicle) == pytest.approx(1.0998e-3, rel=1e-4)
    assert stability_factor_s2pm2(P.vehicle) > 0.0  # front-heavy (a < b), equal stiffness: understeer


def test_eq17_turning_radius_at_zero_and_ten_mps():
    assert float(min_turning_radius_m(0.0, P.vehicle)) == pytest.approx(6.669, abs=1e-3)  # L / delta_max
    assert float(min_turning_radius_m(10.0, P.vehicle)) == pytest.approx(RHO0_10, rel=1e-4)
    assert float(min_turning_radius_m(-10.0, P.vehicle)) == pytest.approx(RHO0_10, rel=1e-4)


def test_relative_angle_of_closing_receding_and_side_motion():
    assert float(relative_angle_rad(10.0, 0.0, 5.0, 0.0)) == pytest.approx(0.0)          # closing in
    assert float(relative_angle_rad(10.0, 0.0, -5.0, 0.0)) == pytest.approx(math.pi)     # receding
    assert float(relative_angle_rad(0.0, 3.0, 5.0, 0.0)) == pytest.approx(math.pi / 2)   # alongside
    assert float(relative_angle_rad(-10.0, 0.0, 0.0, 0.0)) == pytest.approx(math.pi)     # v = 0: from +X


def test_eq21_threshold():
    assert influence_threshold_m(21.0, S_BRAKE) == pytest.approx(58.4223)


def test_eq22_beyond_the_threshold_the_range_is_the_braking_distance():
    # Scenario 1 at the start: S_steer = 0 (empty left lane), d = 50 > r_max = S_brake
    assert float(influence_range_m(50.0, 0.0, S_BRAKE, 0.0, RHO0_10, APF)) == pytest.approx(S_BRAKE)


def test_eq19_eq22_zone_one_within_the_threshold():
    r = float(influence_range_m(37.0, 0.0, S_BRAKE, 0.0, RHO0_10, APF))
    assert r == pytest.approx(S_BRAKE + 1.6 * RHO0_10)  # 49.27 m


def test_eq20_eq22_zone_two_for_a_side_obstacle():
    r = float(influence_range_m(4.0, math.pi / 2, S_BRAKE, 21.0, RHO0_10, APF))
    assert r == pytest.approx(21.0 + 1.5 * RHO0_10)


def test_eq22_zone_boundaries_at_the_crash_angle():
    theta = math.radians(30.0)
    betas = np.array([0.0, theta, theta + 1e-9, math.pi - theta - 1e-9, math.pi - theta, math.pi])
    r = [influence_range_m(10.0, beta, S_BRAKE, 21.0, RHO0_10, APF) for beta in betas]
    r_one, r_two = S_BRAKE + 1.6 * RHO0_10, 21.0 + 1.5 * RHO0_10
    assert r == pytest.approx([r_one, r_one, r_two, r_two, r_one, r_one])


@given(st.floats(-100, 100), st.floats(-10, 10), st.floats(-40, 40), st.floats(-5, 5), st.floats(0, 40))
def test_kernels_equal_their_plain_python(dx, dy, rvx, rvy, s_steer):
    v = math.hypot(rvx, rvy)
    beta = influence.relative_angle_rad(dx, dy, rvx, rvy, v)
    assert beta == pytest.approx(influence.relative_angle_rad.py_func(dx, dy, rvx, rvy, v), rel=1e-12, abs=1e-15)
    args = (math.hypot(dx, dy), beta, S_BRAKE, s_steer, RHO0_10, math.radians(30.0), 1.6, 1.5)
    assert influence.influence_range_m(*args) == influence.influence_range_m.py_func(*args)
    turning = influence.TurningRadius.of(P.vehicle)
    consts = (turning.wheelbase_m, turning.k_s2pm2, turning.delta_max_rad)
    assert influence.turning_radius_m(v, *consts) == pytest.approx(influence.turning_radius_m.py_func(v, *consts),
                                                                   rel=1e-15)
