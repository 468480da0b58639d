"""Roll-out of the resultant force (32) over the horizon: spacing in time, bounds, band, headings."""
import math

import numpy as np
import pytest

from sumo_apf.planner.path import LocalField, PathLimits, drivable_band_m, integrate, roll_out, speed_profile
from sumo_apf.snapshot import Road
from sumo_apf.vehicle.state import EgoState

DT = 0.05
LIMITS = PathLimits(math.radians(6.0), 0.2 * 9.80665)
BAND = drivable_band_m(Road(), 1.8)


GAIN = 1e-9  # an attraction this weak towards a goal this far is a uniform force (within 1e-8 N on the road)


class ConstantField:
    """A uniform force, split between the local part (a weak attraction to a far goal: F = (fx,
    fy) at ``y_m``, the right lane's centre) and the obstacle part."""

    def __init__(self, local=(1.0, 0.0), obstacle=(0.0, 0.0), y_m=-1.875):
        self.local = LocalField((GAIN, 0.0, local[0] / GAIN, y_m + local[1] / GAIN))
        self.obstacle = obstacle

    def obstacle_force(self, x_m, y_m, vx_mps, vy_mps, t_s):
        k = np.shape(x_m)
        return np.full(k, self.obstacle[0]), np.full(k, self.obstacle[1]), np.zeros(k)


def test_drivable_band_keeps_the_footprint_on_the_road():
    assert BAND == pytest.approx((-2.85, 2.85))


def test_speed_profile_ramps_at_the_limits():
    up = speed_profile(10.0, 20.0, 25, DT, 3.0, 5.47)
    down = speed_profile(20.0, 10.0, 25, DT, 3.0, 5.47)
    assert up.shape == (26,) and up[0] == 10.0 and np.diff(up) == pytest.approx(np.full(25, 3.0 * DT))
    assert down[-1] == pytest.approx(20.0 - 5.47 * 25 * DT)
    assert speed_profile(19.0, 20.0, 25, DT, 3.0, 5.47)[-1] == 20.0  # reaches and holds the target


def test_forward_force_gives_a_straight_path_spaced_by_speed_and_time():
    ego = EgoState(5.0, -1.875, 0.0, 20.0)
    path = roll_out(ConstantField(), ego, np.full(26, 20.0), DT, BAND, LIMITS)
    assert path.x_m.shape == path.y_m.shape == path.yaw_rad.shape == (26,)
    assert np.diff(path.x_m) == pytest.approx(np.full(25, 1.0))
    assert path.y_m == pytest.approx(np.full(26, -1.875)) and path.yaw_rad == pytest.approx(np.zeros(26))
    assert (path.x_m[0], path.y_m[0]) == (5.0, -1.875)


def test_lateral_force_bounded_by_lateral_acceleration_and_heading():
    ego = EgoState(0.0, -1.875, 0.0, 20.0)
    path = roll_out(ConstantField(local=(1.0, 1e6)), ego, np.full(26, 20.0), DT, BAND, LIMITS)
    assert np.all(np.diff(path.vy_mps) <= LIMITS.ay_max_mps2 * DT + 1e-12)
    assert np.abs(path.vy_mps).max() <= 20.0 * math.sin(LIMITS.heading_max_rad) + 1e-9
    assert np.abs(path.yaw_rad).max() <= LIMITS.heading_max_rad + 1e-9
    assert path.vy_mps[-1] > 0.0 and path.y_m[-1] > -1.875


def test_path_stops_at_the_band_edge_within_the_lateral_acceleration_bound():
    ego = EgoState(0.0, 2.2, math.asin(1.0 / 20.0), 20.0)  # 0.65 m from the edge, 1 m/s towards it
    path = roll_out(ConstantField(local=(1.0, 1e6)), ego, np.full(26, 20.0), DT, BAND, LIMITS)
    assert path.y_m.max() <= BAND[1] and path.y_m[-1] > BAND[1] - 0.05
    assert np.abs(np.diff(path.vy_mps)).max() <= LIMITS.ay_max_mps2 * DT + 1e-9


def test_path_stays_in_the_drivable_band_even_from_outside_it():
    ego = EgoState(0.0, 2.9, 0.0, 20.0, vy_mps=2.0)  # footprint already over the edge
    path = roll_out(ConstantField(local=(1.0, 1e6)), ego, np.full(26, 20.0), DT, BAND, LIMITS)
    assert path.y_m[1:].max() <= BAND[1]


def test_obstacle_part_enters_the_resultant_like_the_local_part():
    ego = EgoState(0.0, -1.875, 0.0, 20.0)
    speeds = np.full(26, 20.0)
    split = roll_out(ConstantField(local=(1.0, 0.0), obstacle=(0.0, 0.05)), ego, speeds, DT, BAND, LIMITS)
    whole = roll_out(ConstantField(local=(1.0, 0.05)), ego, speeds, DT, BAND, LIMITS)
    assert split.y_m == pytest.approx(whole.y_m) and split.y_m[-1] > -1.875


def test_standstill_keeps_the_ego_pose():
    ego = EgoState(3.0, 1.0, 0.1, 0.0)
    path = roll_out(ConstantField(local=(0.0, 1.0)), ego, np.zeros(26), DT, BAND, LIMITS)
    assert path.x_m == pytest.approx(np.full(26, 3.0)) and path.yaw_rad == pytest.approx(np.full(26, 0.1))


def test_integrate_kernel_equals_its_plain_python():
    field = LocalField((8.0, 0.5, 40.0, 1.875))
    speeds = np.linspace(20.0, 18.0, 26)
    forces = np.linspace(-50.0, 30.0, 26), np.linspace(5.0, -20.0, 26), np.linspace(0.0, 6.0, 26)
    args = (*field, 0.0, -1.875, 0.3, speeds, DT, *BAND, math.sin(LIMITS.heading_max_rad), LIMITS.ay_max_mps2 * DT,
            0.5, 1.875, *forces)
    for compiled, plain in zip(integrate(*args), integrate.py_func(*args)):
        assert compiled == pytest.approx(plain, rel=1e-12, abs=1e-12)
