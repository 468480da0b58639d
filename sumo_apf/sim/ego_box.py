"""The lateral box SUMO is shown of our ego: its true width plus ``sim.ego_lateral_margin_m`` on
each side, the margin kept inside the lanes the true footprint occupies
(``sim.ego_margin_within_lanes``).

Why both. SL2015 keeps ``minGapLat`` only from a vehicle beside it with which it shares no
sublane, and our ego goes wherever the planner puts it, so without a margin SUMO's cars passed it
within centimetres inside its lane. With the margin on every side, a widened ego whose true
footprint is in one lane reaches into the next lane's sublanes, and SL2015 then counts it as a
leader or follower of a car there, "already in a car-following relationship": its lane-change
check skips such a vehicle (``MSLCM_SL2015::checkBlockingVehicles``) and expects it to brake like a
SUMO follower. Our ego does not; in the density sweep a car creeping into the ego's lane ahead of
it was let through that way and passed it at 0.29 m. Kept inside the occupied lanes, the margin
makes no such relation across a lane boundary the ego does not cross.

SUMO positions a vehicle by its centre line and a single width, so an asymmetric box is the
true centre shifted sideways by :func:`lateral_box`'s offset, with its width.
"""
from __future__ import annotations

from collections.abc import Sequence

from sumo_apf.snapshot import Road


def lateral_box(y_m: float, width_m: float, margin_m: float, boundaries_m: Sequence[float],
                within_lanes: bool, sublane_m: float) -> tuple[float, float]:
    """(centre offset, width) of the box SUMO is shown: [y - w/2 - margin, y + w/2 + margin];
    where ``within_lanes``, each side added by the margin stays out of the sublane (width
    ``sublane_m``) beside a lane boundary (``boundaries_m``: every lane edge, road edges
    included) that the true footprint does not cross, and out of that sublane entirely where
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
    """Every lane edge of the road, right road edge first."""
    return tuple(road.y_right_m + k * road.lane_width_m for k in range(road.n_lanes + 1))

