"""Improved attraction, eqs (29)-(31) (k_attg = 8, k_attv = 0.05, goal 2 s of desired speed ahead)."""
import pytest

from sumo_apf.params import Params
from sumo_apf.planner.attraction import attraction, attraction_gain, goal_ahead_m

APF = Params().apf


def test_eq29_global_attraction_towards_the_goal():
    # goal 40 m ahead (2 s at 20 m/s) on the other lane centre (3.75 m to the left)
    assert goal_ahead_m(APF, 20.0) == pytest.approx(40.0)
    assert attraction(0.0, -1.875, 40.0, 1.875, attraction_gain(APF, 0.0)) == pytest.approx((320.0, 30.0))


def test_eq30_eq31_speed_attraction_inside_the_range():
    gain = attraction_gain(APF, 10.0)  # k_attg + k_attv |v| = 8 + 0.05 * 10
    assert gain == pytest.approx(8.5)
    assert attraction(0.0, 0.0, 40.0, 0.0, gain) == pytest.approx((340.0, 0.0))


def test_eq29_attraction_vanishes_at_the_goal():
    assert attraction(5.0, 1.0, 5.0, 1.0, 8.0) == (0.0, 0.0)
