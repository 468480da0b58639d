"""The safety assessment of one step, on the true states (network coordinates for the footprints,
the road frame for the edges and the leader): collision (our oriented-rectangle overlap decides
it, also a contact between two steps, :func:`footprint.swept_contact`), the smallest gap, the
relative speed at contact, the margin to the road's edges and the leader (metrics.leader)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sumo_apf import footprint
from sumo_apf.analysis import metrics
from sumo_apf.jit import kernel
from sumo_apf.params import Params
from sumo_apf.sim.sensing import Sensed
from sumo_apf.snapshot import Road
from sumo_apf.vehicle.state import EgoState

#: The episode ends (status ok) when the ego's front bumper would come this close to the route's
#: end in the next step: SUMO removes a vehicle whose front passes it (the ``sumo`` baseline), and
#: our ego must not drive on off the network either. Covers SUMO's acceleration within a step.
ROAD_END_MARGIN_M = 1.0


@dataclass(frozen=True)
class Assessment:
    """One step's safety: ``collided`` where the ego's footprint touches a vehicle's (then
    ``contact_speed_mps`` is the relative speed to the nearest, else nan), the smallest footprint
    distance, the edge margin, the leader's bumper gap and speed along the road, the vehicles in
    the simulation (for the realised density)."""
    collided: bool
    min_gap_m: float
    contact_speed_mps: float
    edge_margin_m: float
    leader_gap_m: float
    leader_speed_mps: float
    n_vehicles: int
    road_box: tuple  # the ego's footprint in the road frame


class SafetyCheck:
    """Assesses each step; remembers the last step's footprints for the contact between steps."""

    def __init__(self, params: Params, road: Road) -> None:
        self.vehicle = params.vehicle
        self.resolution_m = params.metrics.contact_resolution_m
        self.road = road
        self._before: tuple[tuple, dict[str, int], tuple] | None = None  # ego box, ids, others

    def assess(self, ego: EgoState, ego_road: EgoState, sensed: Sensed,
               n_vehicles: int) -> Assessment:
        """This step's assessment (the class docstring)."""
        vp, road = self.vehicle, self.road
        seen = sensed.arrays  # road frame
        others = footprint.Rect(*sensed.network[:5])
        ego_box = footprint.ego_footprint(ego.x_m, ego.y_m, ego.yaw_rad, vp)
        road_box = footprint.ego_footprint(ego_road.x_m, ego_road.y_m, ego_road.yaw_rad, vp)
        gaps = footprint.distance(ego_box, others) if len(seen.x_m) else np.array([math.inf])
        min_gap = float(gaps.min())
        hit = min_gap == 0.0  # distance is 0 exactly where the footprints overlap
        ids = {o.id: i for i, o in enumerate(sensed.obstacles)}
        if not hit and self._before is not None and self.resolution_m > 0.0 \
                and contact_since(self._before, ego_box, ids, others, self.resolution_m):
            hit, min_gap = True, 0.0
        self._before = (ego_box, ids, others)
        contact_speed = math.nan
        if hit:  # the relative speed to the vehicle touched (the nearest)
            j = int(np.argmin(gaps))
            _, _, _, _, _, vxs, vys = sensed.network_arrays()
            vx_e, vy_e = ego.earth_velocity
            contact_speed = math.hypot(vx_e - vxs[j], vy_e - vys[j])
        edge = float(metrics.edge_margin_m(road_box[1], road_box[2], vp.length_m, vp.width_m,
                                           road.y_right_m, road.y_left_m))
        lead_gap, lead_speed = metrics.leader(
            road_box, footprint.Rect(seen.x_m, seen.y_m, seen.yaw_rad, seen.length_m,
                                     seen.width_m), np.hypot(seen.vx_mps, seen.vy_mps))
        return Assessment(hit, min_gap, contact_speed, edge, lead_gap, lead_speed, n_vehicles,
                          road_box)


def contact_since(before: tuple[tuple, dict[str, int], tuple], ego_box: tuple,
                   ids: dict[str, int], others: tuple, resolution_m: float) -> bool:
    """Whether the ego touched a vehicle between the last step and this one (vehicles seen at
    both steps, matched by id)."""
    box0, ids0, others0 = before
    common = [vid for vid in ids if vid in ids0]
    if not common:
        return False
    i0 = np.array([ids0[v] for v in common], dtype=np.int64)
    i1 = np.array([ids[v] for v in common], dtype=np.int64)
    if not _within_reach(box0[0], box0[1], *ego_box, i0, i1, *others0[:2], *others[:2],
                         *others[3:]):
        return False
    return bool(footprint.swept_contact(box0, ego_box, tuple(a[i0] for a in others0),
                                        tuple(a[i1] for a in others), resolution_m).any())


@kernel("boolean(float64, float64, float64, float64, float64, float64, float64, int64[::1], "
        "int64[::1], float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], "
        "float64[::1])")
def _within_reach(ego_x0_m, ego_y0_m, ego_x_m, ego_y_m, ego_yaw_rad, ego_length_m, ego_width_m,
                  i0, i1, x0_m, y0_m, x_m, y_m, length_m, width_m):
    """Whether some vehicle (index ``i0`` in the last step's arrays, ``i1`` in this step's) may
    have touched the ego since the last step: else every centre ends farther from the ego's than
    both half-diagonals plus both displacements (each footprint stays in its circle; the centres
    move linearly), and the sampled test would say no too."""
    ego_reach = 0.5 * math.hypot(ego_length_m, ego_width_m)
    ego_moved = math.hypot(ego_x_m - ego_x0_m, ego_y_m - ego_y0_m)
    for k in range(i0.size):
        a, b = i0[k], i1[k]
        reach = (0.5 * math.hypot(length_m[b], width_m[b])
                 + math.hypot(x_m[b] - x0_m[a], y_m[b] - y0_m[a]) + ego_reach + ego_moved)
        if math.hypot(x_m[b] - ego_x_m, y_m[b] - ego_y_m) <= reach:
            return True
    return False


def reaches_road_end(ego_box: tuple, speed_mps: float, dt: float, road_length_m: float) -> bool:
    """Whether the ego's front bumper would reach the route's end in the next step, within
    ROAD_END_MARGIN_M (``ego_box`` in the road frame: x along the route)."""
    x, _, yaw, length, _ = ego_box
    front_x = x + 0.5 * length * math.cos(yaw)
    return front_x + max(speed_mps, 0.0) * dt + ROAD_END_MARGIN_M >= road_length_m
