"""The lateral box SUMO is shown of our ego: its true width plus ``sim.ego_lateral_margin_m`` on
each side, the margin kept out of the sublane beside a boundary between lanes that the true
footprint does not cross (``sim.ego_margin_within_lanes``).

Why both. At its true width SUMO's cars passed our ego, which goes wherever the planner puts it,
within 0.2 m inside its own lane. With the margin on every side, an ego whose true side is within
0.6 m of a boundary it does not cross reaches into the next lane's edge sublane, and SL2015 then
counts it as a leader or follower of a car there, "already in a car-following relationship":
its lane-change check skips such a vehicle (``MSLCM_SL2015::checkBlockingVehicles``) and
expects it to brake like a SUMO follower. Our ego does not; in the density sweep a car waiting at
the edge of lane 0 to change left, blocked by the ego coming up in lane 1, was let go that way
and passed it at 0.29 m. Out of that sublane, the margin makes no such relation.

SUMO positions a vehicle by one centre line and one width, so an asymmetric box is the true
centre line shifted across the road by :func:`lateral_box`'s offset, with its width.
"""
from __future__ import annotations

from collections.abc import Sequence

from sumo_apf.snapshot import Road


def lateral_box(y_m: float, width_m: float, margin_m: float, boundaries_m: Sequence[float],
                within_lanes: bool, sublane_m: float) -> tuple[float, float]:
    """(centre offset, width) of the box SUMO is shown: [y - w/2 - margin, y + w/2 + margin];
    where ``within_lanes``, each side added by the margin stays out of the sublane (width
    ``sublane_m``) beside a boundary between lanes (``boundaries_m``) that the true footprint
    does not cross, and out of that sublane entirely where
    the true side is in it (then it is the true side)."""
    lo, hi = y_m - 0.5 * width_m, y_m + 0.5 * width_m
    lo_shown, hi_shown = lo - margin_m, hi + margin_m
    if within_lanes:
        lo_shown = max([lo_shown, *(min(b + sublane_m, lo) for b in boundaries_m
                                    if lo_shown < b + sublane_m and b <= lo)])
        hi_shown = min([hi_shown, *(max(b - sublane_m, hi) for b in boundaries_m
                                    if b - sublane_m < hi_shown and hi <= b)])
    return 0.5 * (lo_shown + hi_shown) - y_m, hi_shown - lo_shown


def lane_boundaries_m(road: Road) -> tuple[float, ...]:
    """The boundaries between the road's lanes, rightmost first (not the road's edges: no car
    waits beyond them)."""
    return tuple(road.y_right_m + k * road.lane_width_m for k in range(1, road.n_lanes))

