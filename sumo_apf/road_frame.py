"""The road frame: where the planner, the trackers' references and the metrics work, and its
conversions to and from SUMO's network coordinates.

A point of the network at Frenet (s, d) along the route's reference line (lane 0's centre,
:mod:`sumo_apf.frenet`) is (X, Y) = (s, d + Y_0) in the road frame, with Y_0 the Y of lane 0's
centre in the planner's :class:`~sumo_apf.snapshot.Road` (lanes stacked in +Y from the right edge);
headings are relative to the line's heading theta(s), velocities are rotated by -theta(s). On a
straight road along +X whose lane 0 lies at Y_0 (the bundled road) the road frame is the network
frame. The paper's planner then works along and across any road unchanged (its X -> s, Y -> d);
our bicycle model keeps moving the ego in network coordinates.

The lateral MPC tracks the plan in the ego's local frame (:meth:`RoadFrame.for_tracking`): the
Cartesian frame tangent to the road at the ego's s, in which the ego is where it is in the road
frame. There the plan's points bend with the road and its headings turn with theta(s) - theta(s_ego):
the road's curvature reaches the MPC as a feed-forward of the reference heading (and so of the yaw
rate) over the horizon. On a straight road both frames coincide.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from sumo_apf.frenet import ReferenceLine
from sumo_apf.planner.plan import Plan
from sumo_apf.snapshot import Road
from sumo_apf.vehicle.state import EgoState


@dataclass(frozen=True)
class RoadFrame:
    """The road frame of a reference line and the planner's lanes."""
    line: ReferenceLine
    road: Road
    #: Y of d = 0 (lane 0's centre) in the road frame
    y0_m: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "y0_m", self.road.lane_centre_m(0))

    # ---- network -> road frame ---------------------------------------------------------------
    def points(self, x_m, y_m, yaw_rad) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(X, Y, relative heading) of network points with headings (arrays)."""
        s, d = self.line.frenet(x_m, y_m)
        return s, d + self.y0_m, np.asarray(yaw_rad, dtype=float) - self.line.heading(s)

    def point(self, x_m: float, y_m: float, yaw_rad: float) -> tuple[float, float, float]:
        """:meth:`points` of one network point with its heading (floats)."""
        s, d = self.line.frenet_point(x_m, y_m)
        return s, d + self.y0_m, yaw_rad - self.line.heading_at(s)

    def ego(self, ego: EgoState) -> EgoState:
        """The ego in the road frame (body-frame velocities, yaw rate and acceleration as they are)."""
        x, y, yaw = self.point(ego.x_m, ego.y_m, ego.yaw_rad)
        return EgoState(x, y, yaw, ego.vx_mps, ego.vy_mps, ego.yaw_rate_rps, ego.ax_mps2)

    def s_d(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """(s, d) of network points: along the route and from lane 0's centre, positive left."""
        return self.line.frenet(x_m, y_m)

    # ---- road frame -> network ---------------------------------------------------------------
    def to_network(self, x_m, y_m, yaw_rad=0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Network (x, y, heading) of road-frame points with relative headings."""
        x, y = self.to_network_xy(x_m, y_m)
        return x, y, np.asarray(yaw_rad, dtype=float) + self.line.heading(np.asarray(x_m, dtype=float))

    def to_network_xy(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`to_network`'s network (x, y) alone (e.g. of a plan's points)."""
        return self.line.xy(x_m, np.asarray(y_m, dtype=float) - self.y0_m)

    def to_network_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        """:meth:`to_network`'s network (x, y) of one road-frame point (floats)."""
        return self.line.xy_point(x_m, y_m - self.y0_m)

    # ---- the trackers' frame -----------------------------------------------------------------
    def for_tracking(self, ego: EgoState, plan: Plan) -> tuple[EgoState, Plan]:
        """The road-frame ego and plan in the ego's local frame (module docstring): the frame
        tangent to the road at the ego's s, with the ego at its road-frame (X, Y, heading)."""
        if self.line.straight:
            return ego, plan
        s_e = ego.x_m
        theta_e = float(self.line.heading(s_e))
        fx, fy = self.line.xy(s_e, 0.0)
        c, s = math.cos(theta_e), math.sin(theta_e)

        def local(xs, ys, yaws):
            x, y, yaw = self.to_network(xs, ys, yaws)
            dx, dy = x - fx, y - fy
            return s_e + c * dx + s * dy, self.y0_m - s * dx + c * dy, yaw - theta_e

        ex, ey, eyaw = local(ego.x_m, ego.y_m, ego.yaw_rad)
        px, py, pyaw = local(plan.x_m, plan.y_m, plan.yaw_rad)
        return (replace(ego, x_m=float(ex), y_m=float(ey), yaw_rad=float(eyaw)),
                replace(plan, x_m=px, y_m=py, yaw_rad=pyaw))

    # ---- output tables -----------------------------------------------------------------------
    def along_road(self, table: Any) -> dict[str, Any]:
        """A trajectory or actors table (a mapping of columns, as written or read back) with its
        positions and headings along the road: x_m = s, y_m = d + Y0, yaw_deg relative to the
        road's heading; the reference point and the planned path (``ref_*``, ``plan_*``) too. For
        the figures and animations; on the bundled road they are the same."""
        s = np.asarray(table["s_m"], dtype=float)
        out = dict(table, x_m=s, y_m=np.asarray(table["d_m"], dtype=float) + self.y0_m,
                   yaw_deg=np.asarray(table["yaw_deg"], dtype=float)
                   - np.degrees(self.line.heading(s)))
        if "ref_x_m" in table:
            rs, rd = self.s_d(np.asarray(table["ref_x_m"], dtype=float),
                              np.asarray(table["ref_y_m"], dtype=float))
            out.update(ref_x_m=rs, ref_y_m=rd + self.y0_m)
        if "plan_x_m" in table:
            cells = [self._plan_along(x, y) for x, y in zip(table["plan_x_m"], table["plan_y_m"])]
            out.update(plan_x_m=[c[0] for c in cells], plan_y_m=[c[1] for c in cells])
        return out

    def _plan_along(self, xs: Any, ys: Any) -> tuple[str, str]:
        """One planned path's cells (space-separated network X and Y) along the road."""
        if not (isinstance(xs, str) and xs and isinstance(ys, str) and ys):
            return "", ""
        s, d = self.s_d(np.array(xs.split(), dtype=float), np.array(ys.split(), dtype=float))
        return (" ".join(f"{v:.3f}" for v in s.tolist()),
                " ".join(f"{v:.3f}" for v in (d + self.y0_m).tolist()))
