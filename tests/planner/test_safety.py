"""Safety-distance models, eqs (1)-(8), against hand-computed values (Table 1: t_0 = 0.8 s,
a = 5.47 m/s^2, d_0 = 3 m, T_t = 1 s; lane-change time t = 2.5 s)."""
import dataclasses

import pytest

from sumo_apf.params import Params
from sumo_apf.planner import safety_distance as safety

P = Params().safety
BRAKE_20 = 400.0 / (2 * 5.47)  # v^2 / (2 a) at 20 m/s: 36.563 m
BRAKE_10 = 100.0 / (2 * 5.47)  # at 10 m/s: 9.141 m


def test_eq2_rear_displacement_gap_at_constant_speeds():
    assert safety.rear_displacement_gap_m(25.0, 20.0, P) == pytest.approx(12.5)   # (25 - 20) * 2.5
    assert safety.rear_displacement_gap_m(10.0, 20.0, P) == pytest.approx(-25.0)


def test_eq3_rear_closing_in_branch():
    # L_e < L_r: Delta L_1 + v_r t_0 = 12.5 + 25 * 0.8
    assert safety.rear_spacing_m(25.0, 20.0, P) == pytest.approx(32.5)


def test_eq3_braking_branch_for_a_slower_or_equal_rear_vehicle():
    # L_e >= L_r: v_r^2 / (2 a_br) + d_0 + v_r t_0 = 9.141 + 3 + 8
    assert safety.rear_spacing_m(10.0, 20.0, P) == pytest.approx(BRAKE_10 + 3.0 + 8.0)
    assert safety.rear_spacing_m(10.0, 10.0, P) == pytest.approx(20.1408, abs=1e-4)


def test_eq5_front_displacement_gap_at_constant_speeds():
    assert safety.front_displacement_gap_m(20.0, 18.0, P) == pytest.approx(5.0)


def test_eq6_scenario3_front_spacing_is_21_m():
    # the paper's Scenario 3: v_e = 20, v_f = 18 m/s -> (20 - 18) * 2.5 + 20 * 0.8 = 21 m
    assert safety.front_spacing_m(20.0, 18.0, P) == pytest.approx(21.0)


def test_eq6_braking_branch_for_a_faster_or_equal_front_vehicle():
    # L_f > L_e: v_e^2 / (2 a_be) + d_0 + v_e t_0 = 20.567 + 3 + 12
    assert safety.front_spacing_m(15.0, 18.0, P) == pytest.approx(225.0 / 10.94 + 3.0 + 12.0)
    assert safety.front_spacing_m(20.0, 20.0, P) == pytest.approx(BRAKE_20 + 3.0 + 16.0)


def test_eq7_steer_spacing_is_the_larger():
    assert safety.steer_spacing_m(20.14, 21.0) == 21.0
    assert safety.steer_spacing_m(32.5, 0.0) == 32.5


def test_eq1_eq4_gap_must_exceed_spacing_and_delta_l_must_not_be_zero():
    assert safety.spacing_satisfied(22.0, 21.0, 5.0, P)            # Scenario 3 at t = 3 s
    assert not safety.spacing_satisfied(20.0, 21.0, 5.0, P)        # Scenario 3 at t = 0
    paper = dataclasses.replace(P, dl_zero_refuses=1)
    assert not safety.spacing_satisfied(100.0, 20.14, 0.0, paper)  # Delta L = 0: give up the steer
    assert safety.spacing_satisfied(100.0, 20.14, 0.0, P)           # default: the gap decides
    assert not safety.spacing_satisfied(100.0, 8.55, 0.55, paper)  # |Delta L| <= d_0 counts as zero
    assert safety.spacing_satisfied(100.0, 20.14, -3.1, P)


def test_eq8_scenario1_braking_distance_is_37_42_m():
    # v_e = 20, v_ob = 10, T_t = 1, a_be = a_ob = 5.47: 36.563 + 10 - 9.141
    s = safety.braking_distance_m(20.0, 10.0, P.a_be_mps2, P.a_ob_mps2, P.t_t_s)
    assert float(s) == pytest.approx(37.42, abs=0.005)
    assert float(s) == pytest.approx(BRAKE_20 + 10.0 - BRAKE_10)


def test_eq8_is_zero_for_equal_speeds_and_clamped_for_an_escaping_leader():
    assert float(safety.braking_distance_m(15.0, 15.0, 5.47, 5.47, 1.0)) == pytest.approx(0.0)
    assert float(safety.braking_distance_m(10.0, 20.0, 5.47, 5.47, 1.0)) == 0.0  # 9.14 - 10 - 36.56 < 0


def test_eq8_kernel_equals_its_plain_python():
    for v_f, v_l in ((20.0, 10.0), (20.0, 20.0), (0.0, 5.0), (33.3, 0.0), (-1.0, 12.5)):
        args = (v_f, v_l, 5.47, 7.59, 1.0)
        assert safety.braking_distance_m(*args) == safety.braking_distance_m.py_func(*args)
