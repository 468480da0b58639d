"""The lateral box SUMO is shown of our ego (sim/ego_box.py), hand-computed on the bundled road:
two lanes 3.75 m wide, the boundary between them at 0 (road edges at -3.75 and 3.75 m), sublanes
0.375 m, the ego 1.8 m wide, margin 0.6 m."""
from pathlib import Path

import pytest

from sumo_apf.sim.ego_box import lane_boundaries_m, lateral_box
from sumo_apf.snapshot import Road

EDGES = lane_boundaries_m(Road())
SUBLANE_M = 0.375
SCENARIO = Path(__file__).resolve().parents[2] / "experiments" / "scenarios" / "random_overtake.toml"


def shown(y_m, within_lanes=True, margin_m=0.6):
    """The shown box's sides [right, left]."""
    offset, width = lateral_box(y_m, 1.8, margin_m, EDGES, within_lanes, SUBLANE_M)
    return pytest.approx((y_m + offset - 0.5 * width, y_m + offset + 0.5 * width), abs=1e-9)


def test_boundaries_of_the_bundled_road():
    assert EDGES == pytest.approx((0.0,))


def test_on_the_lane_centre_the_margin_ends_one_sublane_short_of_the_boundary():
    # [-2.775, -0.975] widened by 0.6: [-3.375, -0.375], the boundary's sublane left free
    assert shown(-1.875) == (-3.375, -0.375)


def test_road_edges_do_not_stop_the_margin():
    # true [-3.7, -1.9]: 0.05 m inside the right road edge; no car waits beyond it
    assert shown(-2.8) == (-4.3, -1.3)


def test_a_side_near_an_edge_it_does_not_cross_gets_no_margin_into_the_edge_sublane():
    # true [0.3, 2.1]: the right side is inside the sublane beside the boundary at 0, so it stays
    # the true side (the margin would reach into lane 0: SL2015 would take the ego for the
    # follower of a car at lane 0's left edge and skip it in that car's lane-change check)
    assert shown(1.2) == (0.3, 2.7)
    # true [0.7, 2.5]: the margin stops at the boundary sublane's inner edge, 0.375
    assert shown(1.6) == (0.375, 3.1)


def test_a_footprint_across_a_boundary_is_widened_on_both_sides():
    assert shown(0.0) == (-1.5, 1.5)
    assert shown(-0.5) == (-2.0, 1.0)


def test_switched_off_the_margin_is_on_every_side():
    assert shown(1.2, within_lanes=False) == (-0.3, 2.7)


def test_without_a_margin_the_true_box():
    assert shown(1.2, margin_m=0.0) == (0.3, 2.1)
    assert shown(-1.875, margin_m=0.0) == (-2.775, -0.975)


@pytest.mark.parametrize("within_lanes", [0, 1])
def test_the_density_sweep_pass_it_was_made_for(within_lanes):
    """flow 1200 veh/h/lane, seed 11 of the density sweep's scenario (improved APF): the SUMO car
    pf0.28, stuck behind OB, waits at its lane's left edge, blocked by our ego coming up in lane
    1. With the margin on every side the ego's box reaches into that edge sublane as its true
    right side comes within 0.6 m of the boundary; SL2015 then takes the ego for pf0.28's
    follower, skips it in the lane-change check and pf0.28 creeps into lane 1 as the ego passes
    (0.29 m). Kept inside the lanes the ego occupies, the margin leaves pf0.28 blocked."""
    from sumo_apf.io.scenario import load_scenario
    from sumo_apf.sim.episode import simulate

    scenario = load_scenario(SCENARIO, {"traffic.flow_vph_per_lane": 1200.0,
                                        "sim.ego_margin_within_lanes": within_lanes})
    row = simulate(scenario, 11, keep_tables=False).row
    assert row["collision"] == 0
    if within_lanes:
        assert row["min_lat_gap_m"] >= 0.45
    else:
        assert row["min_lat_gap_m"] < 0.45
