"""Safety and comfort measures of one episode, as pure functions over the ego's per-step record.

- TTC, TET, TIT: Minderhoud & Bovy, "Extended time-to-collision measures for road traffic safety
  assessment", Accident Analysis & Prevention 33 (2001) 89-97. TTC = gap / (v_ego - v_leader)
  while closing, else infinite; TET = sum of dt where 0 < TTC <= TTC*; TIT = sum of
  (TTC* - TTC) dt there.
- DRAC (deceleration rate to avoid the crash): Cooper & Ferguson, Traffic Engineering & Control 17
  (1976) 306-309: (v_ego - v_leader)^2 / (2 gap) while closing.
- The leader (docs/file-formats.md): the nearest vehicle ahead whose footprint overlaps the ego's
  laterally; gap = bumper-to-bumper distance to it, along the road (X).

Speeds in TTC and DRAC are components along the road (X), as the gap is: the ego's is
``speed * cos(yaw + sideslip)`` (the direction of its centre-of-gravity velocity), a leader's
``speed * cos(yaw)`` (a SUMO vehicle moves along its heading). Off a lane change they equal the
speeds; during one they differ by under 1 %.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sumo_apf.analysis.conflicts import CONFLICT_METRICS, as_arrays
from sumo_apf.angles import wrap_angle
from sumo_apf.footprint import Rect, box_half_extents, half_extents
from sumo_apf.jit import kernel
from sumo_apf.kernel_arrays import kernel_array
from sumo_apf.params import VehicleParams

#: metrics.csv / episodes.csv: the episode measures, in the documented order (keys of episode_metrics)
EPISODE_METRICS: tuple[str, ...] = (
    "collision", "min_ttc_s", "tet_s", "tit_s2", "max_drac_mps2", "min_gap_m", "max_abs_ay_mps2",
    "max_abs_steer_deg", "max_abs_yaw_deg", "max_abs_sideslip_deg", "max_abs_jerk_mps3",
    "lane_changes", "mean_speed_mps", "density_veh_per_km", "ssm_min_ttc_s")
_RUN_COLUMNS: tuple[str, ...] = ("ego_length_m", "ego_width_m", "sim_time_s", "wall_time_s")
#: the measures added after the run columns (impact, braking, lateral jerk, road edges)
EXTRA_METRICS: tuple[str, ...] = (
    "impact_speed_mps", "max_decel_mps2", "max_abs_lat_jerk_mps3", "min_edge_margin_m")
#: the exact ordered columns of metrics.csv (episodes.csv puts axis columns first), then the
#: extra measures and the conflicts from every side (analysis/conflicts.py)
METRICS_COLUMNS: tuple[str, ...] = (
    ("scenario", "planner", "seed", "status", "error") + EPISODE_METRICS + _RUN_COLUMNS
    + EXTRA_METRICS + CONFLICT_METRICS)
#: the numeric columns a sweep summary aggregates
METRIC_NAMES: tuple[str, ...] = EPISODE_METRICS + _RUN_COLUMNS + EXTRA_METRICS + CONFLICT_METRICS

_ERROR_MAX_CHARS = 300


@dataclass
class EgoTrack:
    """The ego's record of one episode: equal-length arrays, one entry per control step.

    ``min_gap_m`` is the smallest footprint distance to any vehicle (inf when alone),
    ``collided`` whether the footprint overlapped any; ``leader_gap_m`` / ``leader_speed_mps``
    come from :func:`leader` (nan without a leader); ``n_vehicles`` counts every vehicle in the
    network. ``ssm_min_ttc_s`` is SUMO's SSM device's minimum TTC, or None where it logged none.
    Optional per-step arrays (None: the measures built on them are empty): ``ax_mps2`` the
    longitudinal acceleration, ``contact_speed_mps`` the relative speed to the vehicle the ego
    touches (nan where it touches none), ``edge_margin_m`` the footprint's distance to the
    nearer outer road edge (:func:`edge_margin_m`). Sequences are converted to numpy arrays."""
    time_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    yaw_rad: np.ndarray
    speed_mps: np.ndarray
    ay_mps2: np.ndarray
    steer_rad: np.ndarray
    sideslip_rad: np.ndarray
    jerk_mps3: np.ndarray
    lane_index: np.ndarray
    min_gap_m: np.ndarray
    collided: np.ndarray
    leader_gap_m: np.ndarray
    leader_speed_mps: np.ndarray
    n_vehicles: np.ndarray
    ssm_min_ttc_s: float | None = None
    ax_mps2: np.ndarray | None = None
    contact_speed_mps: np.ndarray | None = None
    edge_margin_m: np.ndarray | None = None

    def __post_init__(self) -> None:
        as_arrays(self, {"lane_index": int, "collided": bool}, skip=("ssm_min_ttc_s",))

    def __len__(self) -> int:
        return self.time_s.size


def leader(ego: Rect, others: Rect, speed_mps) -> tuple[float, float]:
    """(gap_m, leader_speed_mps) of the nearest vehicle ahead (centre further along X) whose
    footprint's Y extent overlaps the ego's; gap = the X distance from the ego's front to its
    rear, 0 when they overlap; the speed is its component along X. (nan, nan) without a leader.

    The ego's footprint by floats (centre, heading, size), the others' by arrays of shape (N,)
    with their speeds; Y extents are those of the footprints' axis-aligned bounding boxes, so a
    vehicle straddling two lanes leads in both."""
    return _leader(*(float(v) for v in ego), *(kernel_array(v) for v in (*others, speed_mps)))


@kernel("UniTuple(float64, 2)(float64, float64, float64, float64, float64, float64[::1], "
        "float64[::1], float64[::1], float64[::1], float64[::1], float64[::1])")
def _leader(ego_x_m, ego_y_m, ego_yaw_rad, ego_length_m, ego_width_m, x_m, y_m, yaw_rad,
            length_m, width_m, speed_mps):
    """:func:`leader` of the ego (floats) and the others (arrays of one shape): the smallest
    gap, then the nearest centre, then the first."""
    ego_hx, ego_hy = box_half_extents(ego_yaw_rad, ego_length_m, ego_width_m)
    best, best_gap = -1, math.inf
    for j in range(x_m.size):
        hx, hy = box_half_extents(yaw_rad[j], length_m[j], width_m[j])
        if x_m[j] > ego_x_m and abs(y_m[j] - ego_y_m) < hy + ego_hy:
            gap = max((x_m[j] - hx) - (ego_x_m + ego_hx), 0.0)
            if best < 0 or gap < best_gap or (gap == best_gap and x_m[j] < x_m[best]):
                best, best_gap = j, gap
    if best < 0:
        return math.nan, math.nan
    return best_gap, speed_mps[best] * math.cos(yaw_rad[best])


def _closing_speed(v_ego_mps: np.ndarray, v_leader_mps: np.ndarray) -> np.ndarray:
    """v_ego - v_leader where closing (> 0), else 0 (also without a leader: nan speeds)."""
    closing = np.asarray(v_ego_mps, dtype=float) - np.asarray(v_leader_mps, dtype=float)
    return np.where(closing > 0.0, closing, 0.0)


def ttc_series(gap_m, v_ego_mps, v_leader_mps) -> np.ndarray:
    """TTC = gap / (v_ego - v_leader) while closing, else inf (Minderhoud & Bovy 2001)."""
    closing = _closing_speed(v_ego_mps, v_leader_mps)
    gap = np.asarray(gap_m, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(closing > 0.0, gap / closing, math.inf)


def drac_series(gap_m, v_ego_mps, v_leader_mps) -> np.ndarray:
    """DRAC = (v_ego - v_leader)^2 / (2 gap) while closing, else 0 (no deceleration needed);
    inf while closing at zero gap."""
    closing = _closing_speed(v_ego_mps, v_leader_mps)
    gap = np.asarray(gap_m, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(closing > 0.0, closing * closing / (2.0 * gap), 0.0)


def _exposed(ttc_s: np.ndarray, threshold_s: float) -> np.ndarray:
    ttc = np.asarray(ttc_s, dtype=float)
    return (ttc > 0.0) & (ttc <= threshold_s)


def tet(ttc_s, dt_s: float, threshold_s: float) -> float:
    """Time exposed TTC (s): sum of dt over the steps with 0 < TTC <= TTC* (Minderhoud & Bovy)."""
    return float(np.count_nonzero(_exposed(ttc_s, threshold_s)) * dt_s)


def tit(ttc_s, dt_s: float, threshold_s: float) -> float:
    """Time integrated TTC (s^2): sum of (TTC* - TTC) dt over those steps (Minderhoud & Bovy)."""
    ttc = np.asarray(ttc_s, dtype=float)
    exposed = _exposed(ttc, threshold_s)
    return float(np.sum(threshold_s - ttc[exposed]) * dt_s)


def density_veh_per_km(n_vehicles, road_length_m: float, n_lanes: int) -> float:
    """Realised density: the mean number of vehicles on the road per km and per lane."""
    if road_length_m <= 0.0 or n_lanes < 1:
        raise ValueError(f"density needs a positive road length and lane count, got "
                         f"{road_length_m!r} m, {n_lanes!r} lanes")
    return float(np.mean(n_vehicles)) / (road_length_m / 1000.0) / n_lanes


def lane_changes(lane_index) -> int:
    """How often the lane index changed from one step to the next."""
    return int(np.count_nonzero(np.diff(np.asarray(lane_index))))


def edge_margin_m(y_m, yaw_rad, length_m: float, width_m: float, y_right_m: float,
                  y_left_m: float) -> float | np.ndarray:
    """Per step, the distance from the footprint (centre Y ``y_m``, heading ``yaw_rad``) to the
    nearer outer edge of the road [y_right_m, y_left_m]; negative by how far it crossed one. A
    float for floats (the loop's step)."""
    _, hy = half_extents(yaw_rad, length_m, width_m)
    if type(hy) is float and type(y_m) is float:
        return min(y_left_m - (y_m + hy), (y_m - hy) - y_right_m)
    y = np.asarray(y_m, dtype=float)
    return np.minimum(y_left_m - (y + hy), (y - hy) - y_right_m)


def impact_speed_mps(collided, contact_speed_mps) -> float:
    """The relative speed at the first step with contact; nan without a collision."""
    hit = np.flatnonzero(np.asarray(collided, dtype=bool))
    return float(np.asarray(contact_speed_mps, dtype=float)[hit[0]]) if hit.size else math.nan


def max_decel_mps2(ax_mps2) -> float:
    """The largest deceleration (-ax) over the steps; 0 when the ego never braked."""
    ax = np.asarray(ax_mps2, dtype=float)
    ax = ax[~np.isnan(ax)]
    return float(max(0.0, -ax.min())) if ax.size else math.nan


def max_abs_rate(values, time_s) -> float:
    """max |d values / dt| by finite differences between steps (nan with fewer than 2 steps)."""
    v = np.asarray(values, dtype=float)
    t = np.asarray(time_s, dtype=float)
    if v.size < 2:
        return math.nan
    return _max_abs(np.diff(v) / np.diff(t))


def _max_abs(values: np.ndarray) -> float:
    """max |value| over the steps, ignoring nan (e.g. a jerk undefined at the first step)."""
    a = np.abs(values[~np.isnan(values)])
    return float(a.max()) if a.size else math.nan


def episode_metrics(track: EgoTrack, dt_s: float, ttc_threshold_s: float, road_length_m: float,
                    n_lanes: int) -> dict[str, float | int | None]:
    """Every measure of :data:`EPISODE_METRICS` for one episode (see the module docstring)."""
    if len(track) == 0:
        raise ValueError("episode_metrics: the track has no steps")
    v_ego = track.speed_mps * np.cos(track.yaw_rad + track.sideslip_rad)
    ttc = ttc_series(track.leader_gap_m, v_ego, track.leader_speed_mps)
    drac = drac_series(track.leader_gap_m, v_ego, track.leader_speed_mps)
    ssm = track.ssm_min_ttc_s
    return {
        "collision": int(track.collided.any()),
        "min_ttc_s": float(ttc.min()),
        "tet_s": tet(ttc, dt_s, ttc_threshold_s),
        "tit_s2": tit(ttc, dt_s, ttc_threshold_s),
        "max_drac_mps2": float(drac.max()),
        "min_gap_m": float(track.min_gap_m.min()),
        "max_abs_ay_mps2": _max_abs(track.ay_mps2),
        "max_abs_steer_deg": math.degrees(_max_abs(track.steer_rad)),
        "max_abs_yaw_deg": math.degrees(_max_abs(wrap_angle(track.yaw_rad))),
        "max_abs_sideslip_deg": math.degrees(_max_abs(track.sideslip_rad)),
        "max_abs_jerk_mps3": _max_abs(track.jerk_mps3),
        "lane_changes": lane_changes(track.lane_index),
        "mean_speed_mps": float(track.speed_mps.mean()),
        "density_veh_per_km": density_veh_per_km(track.n_vehicles, road_length_m, n_lanes),
        "ssm_min_ttc_s": None if ssm is None else float(ssm),
    }


def extra_metrics(track: EgoTrack) -> dict[str, float]:
    """The measures of :data:`EXTRA_METRICS` (nan where the track lacks their input)."""
    def opt(array, fn, *args):
        return math.nan if array is None else fn(array, *args)
    return {
        "impact_speed_mps": opt(track.contact_speed_mps, lambda c: impact_speed_mps(track.collided, c)),
        "max_decel_mps2": opt(track.ax_mps2, max_decel_mps2),
        "max_abs_lat_jerk_mps3": max_abs_rate(track.ay_mps2, track.time_s),
        "min_edge_margin_m": opt(track.edge_margin_m, lambda e: float(np.min(e))),
    }


def episode_row(scenario: str, planner: str, seed: int, metrics: dict, vehicle: VehicleParams,
                sim_time_s: float, wall_time_s: float) -> dict:
    """A metrics.csv row of a finished episode: status "collision" or "ok", no error; the ego's
    size from ``vehicle``."""
    return {"scenario": scenario, "planner": planner, "seed": seed,
            "status": "collision" if metrics["collision"] else "ok", "error": None,
            **{k: metrics[k] for k in EPISODE_METRICS},
            "ego_length_m": vehicle.length_m, "ego_width_m": vehicle.width_m,
            "sim_time_s": sim_time_s, "wall_time_s": wall_time_s,
            **{k: metrics.get(k) for k in EXTRA_METRICS},
            **{k: metrics.get(k) for k in CONFLICT_METRICS}}


def error_row(scenario: str, planner: str, seed: int, reason: str | BaseException) -> dict:
    """A metrics.csv row of a failed episode: status "error", the reason on one line (whitespace
    runs, newlines included, collapsed; at most 300 characters), every measure empty."""
    if isinstance(reason, BaseException):
        reason = f"{type(reason).__name__}: {reason}"
    line = " ".join(str(reason).split())
    if len(line) > _ERROR_MAX_CHARS:
        line = line[:_ERROR_MAX_CHARS - 3] + "..."
    row: dict = dict.fromkeys(METRICS_COLUMNS)
    row.update(scenario=scenario, planner=planner, seed=seed, status="error", error=line)
    return row
