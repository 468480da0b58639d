"""Obstacle arrays: lane membership, neighbours, constant-velocity prediction, footprint touch."""
import numpy as np
import pytest

from sumo_apf.planner.obstacles import ObstacleArrays, touched_ahead
from sumo_apf.snapshot import Obstacle, Road

ROAD = Road()


def car(x_m, y_m, vx_mps=10.0):
    return Obstacle("c", x_m, y_m, vx_mps, 0.0, 4.5, 1.8, 1270.0)


def test_lane_membership_by_footprint_overlap():
    o = ObstacleArrays.of((car(0.0, -1.875), car(0.0, 1.875), car(0.0, 0.5), car(0.0, -0.95)))
    assert o.in_lane(0, ROAD).tolist() == [True, False, True, True]
    assert o.in_lane(1, ROAD).tolist() == [False, True, True, False]


def test_empty_snapshot_gives_empty_arrays():
    o = ObstacleArrays.of(())
    assert o.n == 0 and o.neighbours(0, ROAD, 0.0) == (None, None)


def test_neighbours_nearest_ahead_and_behind():
    o = ObstacleArrays.of((car(30.0, -1.875), car(10.0, -1.875), car(-5.0, -1.875), car(0.0, -1.875),
                           car(5.0, 1.875)))
    assert o.neighbours(0, ROAD, 0.0) == (1, 3)  # the one exactly alongside is behind (R)


def test_constant_velocity_prediction():
    o = ObstacleArrays.of((car(10.0, -1.875, 10.0),))
    x, y = o.predicted(np.array([0.0, 1.0, 2.0]))
    assert x[:, 0] == pytest.approx([10.0, 20.0, 30.0]) and y[:, 0] == pytest.approx([-1.875] * 3)


def test_touched_ahead_only_where_the_footprints_meet():
    t = np.arange(26) * 0.05
    x = 20.0 * t
    straight = np.full(26, -1.875)
    yaw = np.zeros(26)
    slow_ahead = ObstacleArrays.of((car(15.0, -1.875, 10.0),))    # bumper gap 10.5 m, closing 12.5 m
    far_ahead = ObstacleArrays.of((car(20.0, -1.875, 10.0),))     # gap 15.5 m: not within 1.25 s
    beside = ObstacleArrays.of((car(15.0, 1.875, 10.0),))         # other lane
    behind = ObstacleArrays.of((car(-6.0, -1.875, 30.0),))        # catches up from behind
    assert touched_ahead(slow_ahead, x, straight, yaw, t, 4.5, 1.8).tolist() == [True]
    assert touched_ahead(far_ahead, x, straight, yaw, t, 4.5, 1.8).tolist() == [False]
    assert touched_ahead(beside, x, straight, yaw, t, 4.5, 1.8).tolist() == [False]
    assert touched_ahead(behind, x, straight, yaw, t, 4.5, 1.8).tolist() == [False]
