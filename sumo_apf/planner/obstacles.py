"""The other vehicles of a snapshot as arrays: lane membership, constant-velocity prediction, the
neighbours in a lane and the vehicles a planned footprint would touch.

A vehicle belongs to every lane its footprint overlaps laterally (a vehicle straddling a marking is in
both lanes). Positions are centres, velocities earth-frame, the prediction constant-velocity. The
loops over the obstacles are kernels (:mod:`sumo_apf.jit`) over the column arrays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from sumo_apf.footprint import box_half_extents, half_extents
from sumo_apf.jit import kernel
from sumo_apf.snapshot import Obstacle, Road, Snapshot

CUT_IN_NOISE_MPS = 0.1  # a lateral speed towards the ego's band above this is a lane change's start


@dataclass(frozen=True)
class ObstacleArrays:
    """Column arrays (shape (n,)) of the obstacles' centre, velocity, heading, size and mass, and the
    half sizes (along X, along Y) of their footprints' bounding boxes (one snapshot's: the
    neighbours and bumper gaps asked for are remembered)."""
    x_m: np.ndarray
    y_m: np.ndarray
    vx_mps: np.ndarray
    vy_mps: np.ndarray
    yaw_rad: np.ndarray
    length_m: np.ndarray
    width_m: np.ndarray
    mass_kg: np.ndarray
    half_x_m: np.ndarray
    half_y_m: np.ndarray
    _neighbours: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _gaps: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @classmethod
    def of(cls, obstacles: tuple[Obstacle, ...]) -> ObstacleArrays:
        """The arrays of a tuple of obstacles."""
        rows = np.array([(o.x_m, o.y_m, o.vx_mps, o.vy_mps, o.yaw_rad, o.length_m, o.width_m, o.mass_kg)
                         for o in obstacles], dtype=float).reshape(len(obstacles), 8)
        x, y, vx, vy, yaw, length, width, mass = np.ascontiguousarray(rows.T)  # contiguous columns (kernels)
        return cls(x, y, vx, vy, yaw, length, width, mass, *half_extents(yaw, length, width))

    @classmethod
    def of_snapshot(cls, snap: Snapshot) -> ObstacleArrays:
        """A snapshot's obstacles as arrays: the ones it carries (the episode's sensing converted
        them once this step), else converted now."""
        if isinstance(snap.obstacle_arrays, ObstacleArrays):
            return snap.obstacle_arrays
        return cls.of(snap.obstacles)

    @property
    def n(self) -> int:
        """Number of obstacles."""
        return self.x_m.shape[0]

    def predicted(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centres (X, Y) at times t (shape (K,)) under constant velocity, each of shape (K, n)."""
        t = t_s[:, None]
        return self.x_m + self.vx_mps * t, self.y_m + self.vy_mps * t

    def neighbours(self, lane: int, road: Road, x_m: float) -> tuple[int | None, int | None]:
        """Indices of the nearest obstacle of the lane ahead of X (centre strictly ahead: F) and
        the nearest at or behind it (R); None where there is none; the first of equals. Remembered
        per (lane, road, X): a planner step asks for the same lane several times
        (:func:`lane_neighbours`)."""
        key = (lane, road, x_m)
        if key not in self._neighbours:
            lo = road.lane_right_m(lane)
            front, rear = lane_neighbours(self.x_m, self.y_m, self.half_y_m, lo, lo + road.lane_width_m, x_m)
            self._neighbours[key] = (front if front >= 0 else None), (rear if rear >= 0 else None)
        return self._neighbours[key]


@kernel("UniTuple(i8, 2)(f8[::1], f8[::1], f8[::1], f8, f8, f8)")
def lane_neighbours(x_m, y_m, half_y_m, lane_lo_m, lane_hi_m, at_x_m):
    """Indices of the nearest vehicle whose footprint reaches into the lane [lo, hi] ahead of X
    (centre strictly ahead: F) and the nearest at or behind it (R); -1 where there is none; the
    first of equals."""
    front, rear = -1, -1
    gap_front, gap_rear = math.inf, -math.inf
    for i in range(x_m.shape[0]):
        if y_m[i] + half_y_m[i] > lane_lo_m and y_m[i] - half_y_m[i] < lane_hi_m:
            dx = x_m[i] - at_x_m
            if dx > 0.0:
                if dx < gap_front:
                    front, gap_front = i, dx
            elif dx > gap_rear:
                rear, gap_rear = i, dx
    return front, rear


def touched_ahead(obs: ObstacleArrays, x_m: np.ndarray, y_m: np.ndarray, yaw_rad: np.ndarray,
                  t_s: np.ndarray, length_m: float, width_m: float) -> np.ndarray:
    """Mask of the obstacles ahead of the path's first point that the ego's footprint, moved along the
    path (points x, y, yaw at times t), overlaps at some point after the first (bounding boxes of the
    oriented footprints; obstacles predicted at constant velocity)."""
    return touched_mask(x_m, y_m, yaw_rad, t_s, float(length_m), float(width_m), obs.x_m, obs.y_m, obs.vx_mps,
                        obs.vy_mps, obs.half_x_m, obs.half_y_m)


@kernel("b1[::1](f8[::1], f8[::1], f8[::1], f8[::1], f8, f8, f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1])")
def touched_mask(x_m, y_m, yaw_rad, t_s, length_m, width_m, ox_m, oy_m, ovx_mps, ovy_mps, ohx_m, ohy_m):
    """:func:`touched_ahead` over arrays: the path's points 0..K (centres, headings, times), the
    ego's size, and the obstacles' centres now, velocities and half sizes."""
    n = ox_m.shape[0]
    mask = np.zeros(n, dtype=np.bool_)
    for k in range(1, x_m.shape[0]):
        half_x, half_y = box_half_extents(yaw_rad[k], length_m, width_m)
        for j in range(n):
            if (not mask[j] and ox_m[j] > x_m[0]
                    and abs(ox_m[j] + ovx_mps[j] * t_s[k] - x_m[k]) <= half_x + ohx_m[j]
                    and abs(oy_m[j] + ovy_mps[j] * t_s[k] - y_m[k]) <= half_y + ohy_m[j]):
                mask[j] = True
    return mask


def bumper_gaps_m(obs: ObstacleArrays, ego_x_m: float, ego_yaw_rad: float, ego_length_m: float,
                  ego_width_m: float) -> np.ndarray:
    """Longitudinal gaps (bounding boxes, along X) from the ego's footprint centred at ``ego_x_m``
    to each obstacle's, shape (n,); negative where they overlap along X. Remembered per ego pose
    and size (a planner step asks for the same gaps several times): do not modify the result."""
    key = (ego_x_m, ego_yaw_rad, ego_length_m, ego_width_m)
    if key not in obs._gaps:
        ehx, _ = half_extents(ego_yaw_rad, ego_length_m, ego_width_m)
        obs._gaps[key] = obs.x_m - obs.half_x_m - (ego_x_m + ehx)
    return obs._gaps[key]


def lateral_overlap(obs: ObstacleArrays, ego_y_m: float, ego_yaw_rad: float, ego_length_m: float,
                    ego_width_m: float) -> np.ndarray:
    """Mask of the obstacles whose bounding box overlaps the ego's laterally (along Y) now."""
    _, ehy = half_extents(ego_yaw_rad, ego_length_m, ego_width_m)
    return np.abs(obs.y_m - ego_y_m) < ehy + obs.half_y_m


class EgoBox(NamedTuple):
    """The ego as the cut-in test sees it: its footprint's centre, earth-frame velocity, heading
    and size."""
    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float
    yaw_rad: float
    length_m: float
    width_m: float


class CutInWatch(NamedTuple):
    """How cut-ins are foreseen (:func:`intruding_ahead`): within ``horizon_s``, a lane change's
    lateral speed ``committed_lat_mps`` at least, ``yielding`` the mask of the vehicles the ego
    already yields to (None: none)."""
    horizon_s: float
    committed_lat_mps: float = 0.0
    yielding: np.ndarray | None = None


def intruding_ahead(obs: ObstacleArrays, ego: EgoBox, watch: CutInWatch) -> np.ndarray:
    """Mask of the obstacles ahead, not overlapping the ego laterally now, whose constant-velocity
    lateral motion relative to the ego brings their box into the ego's lateral band within
    ``horizon_s`` and before the ego, closing at its present speed, has passed them (a cut-in
    seen as it starts, before the planned footprint reaches it). Beyond ``CUT_IN_NOISE_MPS`` of
    lateral closing speed a vehicle is predicted to go on closing laterally at
    ``committed_lat_mps`` at least (a lane change's lateral speed starts from zero, so its present
    value foresees the entry too late; 0: the present speed held), and a vehicle the ego yields to
    already (``yielding``, a mask; with ``committed_lat_mps`` > 0) stays in the mask while it
    still closes laterally: once braking has started, passing it is no longer the plan
    (:func:`intruding_mask`; ``horizon_s``, ``committed_lat_mps`` and ``yielding`` are
    ``watch``'s)."""
    ego_x_m, ego_y_m, ego_vx_mps, ego_vy_mps, ego_yaw_rad, ego_length_m, ego_width_m = ego
    horizon_s, committed_lat_mps, yielding = watch
    half_x, half_y = half_extents(ego_yaw_rad, ego_length_m, ego_width_m)
    gaps_x = bumper_gaps_m(obs, ego_x_m, ego_yaw_rad, ego_length_m, ego_width_m)
    yields = np.zeros(obs.n, dtype=bool) if yielding is None or not committed_lat_mps > 0.0 else yielding
    return intruding_mask(ego_x_m, ego_y_m, ego_vx_mps, ego_vy_mps, float(half_x), float(half_y), obs.x_m, obs.y_m,
                          obs.vx_mps, obs.vy_mps, obs.half_x_m, obs.half_y_m, np.ascontiguousarray(gaps_x, dtype=float),
                          np.ascontiguousarray(yields, dtype=bool), float(horizon_s), float(committed_lat_mps))


@kernel("b1[::1](f8, f8, f8, f8, f8, f8, f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], "
        "b1[::1], f8, f8)")
def intruding_mask(ego_x_m, ego_y_m, ego_vx_mps, ego_vy_mps, ehx_m, ehy_m, ox_m, oy_m, ovx_mps, ovy_mps,
                   ohx_m, ohy_m, gaps_x_m, yielding, horizon_s, committed_lat_mps):
    """:func:`intruding_ahead` over arrays: the ego's box (centre, velocity, half sizes), the
    obstacles' (centres, velocities, half sizes, bumper gaps), the mask of those yielded to."""
    n = ox_m.shape[0]
    mask = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        dy = oy_m[j] - ego_y_m
        lat_gap = abs(dy) - (ehy_m + ohy_m[j])
        if not (ox_m[j] > ego_x_m and lat_gap > 0.0):
            continue
        lat_closing = -(ovy_mps[j] - ego_vy_mps) if dy > 0.0 else (ovy_mps[j] - ego_vy_mps if dy < 0.0 else 0.0)
        if not lat_closing > 0.0:
            continue
        if yielding[j]:
            mask[j] = True
            continue
        if lat_closing > CUT_IN_NOISE_MPS:
            lat_closing = max(lat_closing, committed_lat_mps)
        lon_closing = ego_vx_mps - ovx_mps[j]
        t_passed = (gaps_x_m[j] + 2.0 * (ehx_m + ohx_m[j])) / lon_closing if lon_closing > 0.0 else math.inf
        mask[j] = lat_gap / lat_closing <= min(horizon_s, t_passed)
    return mask
