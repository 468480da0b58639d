"""Obstacle arrays: lane membership, neighbours, constant-velocity prediction, footprint touch."""
import numpy as np
import pytest

from sumo_apf.planner.obstacles import (
    CutInWatch,
    EgoBox,
    ObstacleArrays,
    intruding_ahead,
    intruding_mask,
    lane_neighbours,
    touched_ahead,
    touched_mask,
)
from sumo_apf.snapshot import Obstacle, Road

ROAD = Road()


def car(x_m, y_m, vx_mps=10.0):
    return Obstacle("c", x_m, y_m, vx_mps, 0.0, 4.5, 1.8, 1270.0)


def test_lane_membership_by_footprint_overlap():
    o = ObstacleArrays.of((car(0.0, -1.875), car(0.0, 1.875), car(0.0, 0.5), car(0.0, -0.95)))
    assert ROAD.overlaps_lane(0, o.y_m, o.half_y_m).tolist() == [True, False, True, True]
    assert ROAD.overlaps_lane(1, o.y_m, o.half_y_m).tolist() == [False, True, True, False]


def test_a_car_straddling_the_marking_is_a_neighbour_in_both_lanes():
    o = ObstacleArrays.of((car(12.0, 0.5), car(20.0, -1.875), car(25.0, 1.875), car(-3.0, 0.5)))
    assert o.neighbours(0, ROAD, 0.0) == (0, 3) and o.neighbours(1, ROAD, 0.0) == (0, 3)
    assert o.neighbours(0, ROAD, 15.0) == (1, 0) and o.neighbours(1, ROAD, 15.0) == (2, 0)


def test_the_first_of_two_equally_near_neighbours_counts():
    o = ObstacleArrays.of((car(10.0, -1.875), car(10.0, -1.875), car(-4.0, -1.875), car(-4.0, -1.875)))
    assert o.neighbours(0, ROAD, 0.0) == (0, 2)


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


def cutting_in(x_m=20.0, y_m=3.5, vx_mps=10.0, vy_mps=-1.0):
    return Obstacle("c", x_m, y_m, vx_mps, vy_mps, 4.5, 1.8, 1270.0)


def intruding(obstacle, horizon_s=3.0, ego_vx_mps=20.0):
    return intruding_ahead(ObstacleArrays.of((obstacle,)), EgoBox(0.0, 0.0, ego_vx_mps, 0.0, 0.0, 4.5, 1.8),
                           CutInWatch(horizon_s)).tolist() == [True]


def test_a_cut_in_is_seen_while_it_reaches_the_band_before_the_ego_has_passed():
    # lateral gap 3.5 - (0.9 + 0.9) = 1.7 m at 1 m/s: in the band after 1.7 s; the ego, closing at
    # 10 m/s on a bumper gap of 20 - 2.25 - 2.25 = 15.5 m, has passed after (15.5 + 9) / 10 = 2.45 s
    assert intruding(cutting_in())
    assert not intruding(cutting_in(), horizon_s=1.5)              # 1.7 s is beyond the horizon
    assert not intruding(cutting_in(x_m=10.0))                     # passed after 1.45 s
    assert intruding(cutting_in(x_m=10.0), ego_vx_mps=10.0)        # not closing: never passed
    assert not intruding(cutting_in(vy_mps=1.0))                   # moving away
    assert not intruding(cutting_in(x_m=-10.0))                    # behind
    assert not intruding(cutting_in(y_m=1.0))                      # overlapping the band already


def test_obstacle_kernels_equal_their_plain_python():
    rng = np.random.default_rng(5)
    o = ObstacleArrays.of(tuple(Obstacle("c", x, y, vx, vy, 4.5, 1.8, 1270.0) for x, y, vx, vy in zip(
        rng.uniform(-40, 80, 12), rng.uniform(-3, 3, 12), rng.uniform(0, 30, 12), rng.uniform(-1.5, 1.5, 12))))
    cars = (o.x_m, o.y_m, o.half_y_m)
    for lane_lo, at_x in ((-3.75, 0.0), (0.0, 10.0), (0.0, -50.0)):
        assert lane_neighbours(*cars, lane_lo, lane_lo + 3.75, at_x) == lane_neighbours.py_func(
            *cars, lane_lo, lane_lo + 3.75, at_x)
    t = np.arange(26) * 0.05
    ego = (20.0 * t, np.linspace(-1.875, 0.0, 26), np.linspace(0.0, 0.1, 26), t, 4.5, 1.8)
    moving = (o.x_m, o.y_m, o.vx_mps, o.vy_mps, o.half_x_m, o.half_y_m)
    touched = touched_mask(*ego, *moving)
    assert touched.any() and (touched == touched_mask.py_func(*ego, *moving)).all()
    gaps = o.x_m - o.half_x_m - 2.3
    args = (0.0, -1.875, 20.0, 0.2, 2.3, 1.0, *moving, gaps, np.zeros(o.n, dtype=bool), 3.0, 1.0)
    assert (intruding_mask(*args) == intruding_mask.py_func(*args)).all()
