"""Threat level and improved repulsion, eqs (23)-(28) (Table 1: lambda = 1.18e-8, k_rp = 10,
k_rv = 12), for a C-class obstacle (1270 kg, 1.8 m wide)."""
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sumo_apf.params import Params
from sumo_apf.planner import repulsion

APF = Params().apf
LMW = 1.18e-8 * 1270.0 * 1.8  # lambda m_ob w_ob


def threat_level(d, r, v, mass, width, apf):
    return repulsion.threat_level(d, r, v, mass, width, apf.risk_lambda, apf.threat_speed_cap_mps)


def repulsion_parts(d_vec, v_vec, r, threat, apf):
    return repulsion.repulsion_parts(*d_vec, *v_vec, r, threat, apf.k_rp, apf.k_rv)


def repulsive_force(d_vec, v_vec, r, threat, apf):
    return repulsion.repulsive_force(*d_vec, *v_vec, r, threat, apf.k_rp, apf.k_rv)


def test_eq23_threat_level_hand_values():
    # lambda m_ob w_ob e^{|v|} at |v| = 10 m/s: 2.697e-5 * 22026 = 0.594
    assert float(threat_level(20.0, 40.0, 10.0, 1270.0, 1.8, APF)) == pytest.approx(LMW * math.exp(10.0))
    assert float(threat_level(20.0, 40.0, 0.0, 1270.0, 1.8, APF)) == pytest.approx(LMW)
    assert float(threat_level(40.0, 40.0, 10.0, 1270.0, 1.8, APF)) == 0.0  # d >= r


def test_eq28_hand_value_closing_straight_in():
    # obstacle 20 m ahead, ego 10 m/s faster, r = 40 m, T_l = 0.594:
    # |v| T_l (1/d - 1/r) (k_rp cos(beta) + k_rv) along -X
    t = LMW * math.exp(10.0)
    fx, fy = repulsive_force((20.0, 0.0), (10.0, 0.0), 40.0, t, APF)
    assert float(fx) == pytest.approx(-10.0 * t * (1 / 20 - 1 / 40) * (10.0 + 12.0))
    assert float(fy) == pytest.approx(0.0)


def test_eq25_eq27_parts_for_an_oblique_approach():
    # d = (3, 4) (|d| = 5), v = (5, 0): cos(beta) = 0.6, |v| = 5, r = 10, T_l = 1
    px, py, sx, sy = (float(c) for c in repulsion_parts((3.0, 4.0), (5.0, 0.0), 10.0, 1.0, APF))
    reach = 1 / 5 - 1 / 10
    assert (px, py) == pytest.approx((-10 * 5 * 0.6 * reach * 0.6, -10 * 5 * 0.6 * reach * 0.8))
    assert (sx, sy) == pytest.approx((-12 * 5 * reach, 0.0))


def test_eq25_position_repulsion_only_while_closing_in():
    px, py, sx, sy = repulsion_parts((20.0, 0.0), (-5.0, 0.0), 40.0, 1.0, APF)  # receding: cos(beta) < 0
    assert (float(px), float(py)) == (0.0, 0.0)
    assert float(sx) > 0.0  # the speed part still opposes the relative velocity


def test_eq28_zero_outside_the_influence_range():
    t = threat_level(50.0, 40.0, 10.0, 1270.0, 1.8, APF)
    assert repulsive_force((50.0, 0.0), (10.0, 0.0), 40.0, t, APF) == (0.0, 0.0)
    assert repulsive_force((50.0, 0.0), (10.0, 0.0), 40.0, 1.0, APF) == (0.0, 0.0)  # even with T_l > 0


def test_eq28_grows_as_the_distance_shrinks():
    fx = [repulsive_force((d, 0.0), (10.0, 0.0), 40.0, 1.0, APF)[0] for d in np.linspace(1.0, 39.0, 50)]
    assert np.all(np.diff(np.abs(fx)) < 0.0)


def test_eq28_grows_with_the_closing_speed_through_the_threat_level():
    f = [abs(float(repulsive_force((20.0, 0.0), (v, 0.0), 40.0, threat_level(20.0, 40.0, v, 1270.0, 1.8, APF),
                                   APF)[0])) for v in (2.0, 5.0, 10.0, 20.0)]
    assert f == sorted(f) and f[-1] > 1e4 * f[0]


@given(st.floats(-50, 50), st.floats(-10, 10), st.floats(-30, 30), st.floats(-5, 5))
def test_eq27_speed_repulsion_opposes_the_relative_velocity(dx, dy, rvx, rvy):
    _, _, sx, sy = repulsion_parts((dx, dy), (rvx, rvy), 60.0, 1.0, APF)
    assert float(sx) * rvx + float(sy) * rvy <= 0.0


FINITE = st.floats(-1e3, 1e3)


@given(FINITE, FINITE, FINITE, FINITE, st.floats(0.0, 1e3))
def test_eq23_to_28_finite_for_any_finite_input_incl_coincident_centres_and_zero_speed(dx, dy, rvx, rvy, r):
    t = threat_level(math.hypot(dx, dy), r, math.hypot(rvx, rvy), 1270.0, 1.8, APF)
    parts = repulsion_parts((dx, dy), (rvx, rvy), r, t, APF)
    assert all(math.isfinite(float(c)) for c in parts)
    assert all(math.isfinite(float(c)) for c in repulsion_parts((0.0, 0.0), (0.0, 0.0), 10.0, 1.0, APF))


def test_eq23_threat_level_is_bounded_at_the_cap_unless_the_paper_form_is_asked_for():
    capped = float(threat_level(20.0, 40.0, 20.0, 1270.0, 1.8, APF))
    assert capped == pytest.approx(LMW * math.exp(APF.threat_speed_cap_mps))  # 10 m/s by default
    paper = dataclasses.replace(APF, threat_speed_cap_mps=60.0)
    assert float(threat_level(20.0, 40.0, 20.0, 1270.0, 1.8, paper)) == pytest.approx(LMW * math.exp(20.0))


@given(FINITE, FINITE, FINITE, FINITE, st.floats(0.0, 1e3), st.floats(0.0, 30.0))
def test_kernels_equal_their_plain_python(dx, dy, rvx, rvy, r, v):
    consts = (APF.risk_lambda, APF.threat_speed_cap_mps)
    t = repulsion.threat_level(math.hypot(dx, dy), r, v, 1270.0, 1.8, *consts)
    assert t == pytest.approx(repulsion.threat_level.py_func(math.hypot(dx, dy), r, v, 1270.0, 1.8, *consts),
                              rel=1e-12, abs=0.0)
    args = (dx, dy, rvx, rvy, r, 1.0, APF.k_rp, APF.k_rv)
    assert repulsion.repulsive_force(*args) == pytest.approx(repulsion.repulsive_force.py_func(*args),
                                                             rel=1e-12, abs=1e-300)
