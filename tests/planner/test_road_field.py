"""Road potential field, eqs (13)-(16), on the default two-lane road (edges at y = -3.75, +3.75,
marking at 0, lane centres at -1.875, +1.875) with Table 1's coefficients."""
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sumo_apf.params import Params
from sumo_apf.planner.road_field import road_constants, road_force_y, road_force_y_n, road_potential
from sumo_apf.snapshot import Road

APF = Params().apf
ROAD = Road()
INSIDE = st.floats(-3.7, 3.7)


def test_eq13_to_15_hand_value_at_a_lane_centre():
    # d_1 = 5.625, d_2 = 1.875, d_c = 1.875
    u = 1 / 5.625 ** 2 + 1 / 1.875 ** 2 + 6.5 * math.exp(-1.875 ** 2 / (2 * 0.5 ** 2))
    assert road_potential(-1.875, ROAD, APF) == pytest.approx(u)


@given(INSIDE)
def test_eq13_potential_is_symmetric_about_the_road_centre(y):
    assert road_potential(y, ROAD, APF) == pytest.approx(road_potential(-y, ROAD, APF), rel=1e-12)


def test_eq13_minimum_near_each_lane_centre_and_ridge_on_the_marking():
    # With Table 1's coefficients the edge wall (14) shifts each lane's minimum 0.24 m from the lane
    # centre towards the marking (the ridge (15) is nearly flat 1.875 m away from it).
    ys = np.linspace(-3.5, 3.5, 7001)
    u = np.array([road_potential(y, ROAD, APF) for y in ys])
    right, left = ys < 0.0, ys > 0.0
    assert ys[right][np.argmin(u[right])] == pytest.approx(-1.638, abs=2e-3)
    assert ys[left][np.argmin(u[left])] == pytest.approx(1.638, abs=2e-3)
    centre = u[np.argmin(np.abs(ys))]
    assert centre > road_potential(-1.875, ROAD, APF) and centre == pytest.approx(u[np.abs(ys) < 1.0].max())


def test_eq14_maximal_at_the_boundaries():
    inside = max(road_potential(y, ROAD, APF) for y in np.linspace(-3.0, 3.0, 601))
    assert road_potential(-3.7, ROAD, APF) > inside and road_potential(3.7, ROAD, APF) > inside


@given(INSIDE)
def test_eq16_force_is_minus_the_numerical_gradient(y):
    h = 1e-6
    grad = (road_potential(y + h, ROAD, APF) - road_potential(y - h, ROAD, APF)) / (2 * h)
    assert road_force_y(y, ROAD, APF) == pytest.approx(-grad, rel=1e-5, abs=1e-5)


def test_eq16_force_pushes_back_onto_the_road_from_outside():
    assert road_force_y(-4.0, ROAD, APF) > 0.0 and road_force_y(4.0, ROAD, APF) < 0.0
    assert math.isfinite(road_force_y(-3.75, ROAD, APF))


@given(st.floats(-5.0, 5.0))
def test_eq16_kernel_equals_its_plain_python(y):
    constants, markings = road_constants(ROAD, APF)
    assert road_force_y_n(y, constants, markings) == pytest.approx(road_force_y_n.py_func(y, constants, markings),
                                                                   rel=1e-12)
