"""The LC/LK state machine and the target speed, eq (44)."""
import pytest

from sumo_apf.planner.decision import DecisionInputs, DecisionState, candidate_lane, next_state, target_speed_mps
from sumo_apf.planner.plan import LC, LK

CRUISE = DecisionState(LK, 0)
FOLLOW = DecisionState(LK, 0, following=True)


def inputs(feasible=False, in_range=False, near=False, in_lane=False, candidate=1, home=0):
    return DecisionInputs(home, candidate, feasible, in_range, near, in_lane)


def test_no_leader_in_range_keeps_cruising():
    assert next_state(CRUISE, inputs(feasible=True, near=True)) == CRUISE


def test_leader_in_range_and_feasible_lane_starts_a_lane_change():
    assert next_state(CRUISE, inputs(feasible=True, in_range=True)) == DecisionState(LC, 1)


def test_leader_in_range_and_infeasible_lane_follows():
    assert next_state(CRUISE, inputs(in_range=True, near=True)) == FOLLOW


def test_following_is_latched_while_the_leader_is_near_and_the_lane_change_infeasible():
    # at the leader's speed S_brake = 0, so the leader leaves the range r: the latch keeps following
    assert next_state(FOLLOW, inputs(in_range=False, near=True)) == FOLLOW


def test_following_changes_lane_once_the_lane_becomes_feasible():
    assert next_state(FOLLOW, inputs(feasible=True, near=True)) == DecisionState(LC, 1)


def test_following_ends_when_the_leader_has_gone():
    assert next_state(FOLLOW, inputs(near=False)) == CRUISE


def test_off_the_home_lane_returns_when_the_home_lane_is_feasible():
    state = DecisionState(LK, 1)
    assert next_state(state, inputs(feasible=True, candidate=0)) == DecisionState(LC, 0)
    assert next_state(state, inputs(feasible=False, candidate=0)) == state
    assert next_state(state, inputs(in_range=True, near=True, candidate=0)) == DecisionState(LK, 1, True)


def test_lane_change_ends_when_the_footprint_is_in_the_target_lane():
    state = DecisionState(LC, 1)
    assert next_state(state, inputs(in_lane=False, in_range=True)) == state
    assert next_state(state, inputs(in_lane=True, in_range=True)) == DecisionState(LK, 1)


def test_no_candidate_lane_means_no_lane_change():
    assert next_state(CRUISE, inputs(feasible=True, in_range=True, candidate=None)) == FOLLOW


@pytest.mark.parametrize("state, home, n_lanes, expected", [
    (DecisionState(LK, 0), 0, 2, 1),      # overtake on the left
    (DecisionState(LK, 1), 0, 2, 0),      # back towards home
    (DecisionState(LK, 1), 1, 2, 0),      # no left lane: overtake on the right
    (DecisionState(LK, 0), 0, 1, None),   # single lane
    (DecisionState(LK, 0), 2, 3, 1),      # one lane at a time towards home
    (DecisionState(LC, 1), 0, 2, 1),      # lane changing: its target
])
def test_candidate_lane(state, home, n_lanes, expected):
    assert candidate_lane(state, home, n_lanes) == expected


def test_eq44_target_speed():
    assert target_speed_mps(FOLLOW, 10.0, 20.0) == 10.0        # LK, d <= r: the leader's speed
    assert target_speed_mps(CRUISE, 10.0, 20.0) == 20.0        # otherwise: the desired speed
    assert target_speed_mps(DecisionState(LC, 1), 10.0, 20.0) == 20.0
    assert target_speed_mps(FOLLOW, 25.0, 20.0) == 20.0        # a faster leader is not chased
    assert target_speed_mps(FOLLOW, -1.0, 20.0) == 0.0
