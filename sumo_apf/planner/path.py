"""The reference path over the MPC horizon: the resultant force (32) rolled forward N_p steps.

Longitudinally the path point moves at a speed profile that goes from the ego's speed to the target
speed at the vehicle's acceleration / braking limits. Laterally it moves along the resultant's
direction: lateral velocity v_Y = v F_Y / |F|, bounded so that the heading stays within
``heading_max_rad`` and the lateral acceleration within ``ay_max_mps2`` (starting from the ego's
lateral velocity, so the path is C1 and trackable) and |v_Y| <= v; the rest of the speed goes
along X (the path's speed is the profile's). The lateral position stays in the drivable band (the
footprint on the road): the lateral velocity towards an edge is capped by the discrete braking curve
n a_max dt, n the largest integer with n (n + 1) / 2 a_max dt^2 within the distance left, so the
path stops at the edge within the lateral acceleration bound. The heading at point k is that of the
velocity the path arrives there with (so a vehicle placed on point k with that heading starts the
next roll-out from the same lateral velocity, and the lateral acceleration bound holds across
re-plans); index 0 is the ego's pose.

The field has two parts (see :class:`Field`): one evaluated point by point in the roll-out (road and
attraction: cheap, strongly Y-dependent; :class:`LocalField`), one over the whole horizon at once
(the obstacles, predicted at constant velocity). Each pass is a kernel (:func:`integrate`,
:mod:`sumo_apf.jit`). The obstacle part is evaluated on the previous pass's path: a
first pass without it, then ``OBSTACLE_PASSES`` passes, each with the obstacle forces of the path
of the pass before (a Picard iteration; skipped where no obstacle acts on the path).

Beyond the paper (each switchable, see :class:`PathLimits`): the direction may count only a share
of the obstacles' longitudinal force (``apf.path_fx_repulsion_share``; the paper: all of it); in a
lane change the lateral speed towards the target lane's centre is at least the braking curve onto
that centre at the lateral-acceleration bound (``apf.lc_lateral_floor``); the band keeps
``apf.edge_margin_m`` from the road's edges.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from sumo_apf.jit import kernel
from sumo_apf.params import G_MPS2, Params
from sumo_apf.planner.road_field import NO_ROAD, road_force_y_n
from sumo_apf.snapshot import Road
from sumo_apf.vehicle.state import EgoState

OBSTACLE_PASSES = 1  # Picard passes of the obstacle forces (numerical method, not a tunable)


class LocalField(NamedTuple):
    """The point-wise part of a field: the attraction (k_attg, k_attv, the goal's distance ahead,
    the goal's Y) of eqs (29)-(31) (the classic (11): k_attv = 0) and the road field's
    :func:`~sumo_apf.planner.road_field.road_constants` (16) (:data:`NO_ROAD`: none)."""
    attraction: tuple[float, float, float, float]
    road: tuple[float, ...] = NO_ROAD[0]
    markings_m: np.ndarray = NO_ROAD[1]

    def force(self, x_m: float, y_m: float, coupling: float) -> tuple[float, float]:
        """(F_x, F_y) at (x, y) with the coupling |v| of (31) (0: out of range)."""
        return local_force_n(x_m, y_m, coupling, self.attraction, self.road, self.markings_m)


@kernel("UniTuple(f8, 2)(f8, f8, f8, UniTuple(f8, 4), UniTuple(f8, 6), f8[::1])")
def local_force_n(x_m, y_m, coupling, attraction, road, markings_m):
    """F_att + F_road at (x, y), eqs (31), (16): the attraction towards the goal ahead of (x, y) on
    its lane, with the gain k_attg + k_attv |v| (``coupling`` = |v|)."""
    k_attg, k_attv, goal_ahead_m, goal_y_m = attraction
    gain = k_attg + k_attv * coupling                                                  # eq (31)
    return (gain * ((x_m + goal_ahead_m) - x_m),
            gain * (goal_y_m - y_m) + road_force_y_n(y_m, road, markings_m))            # eqs (31), (16)


class Field(Protocol):
    """A potential-field planner's force, in two parts."""

    local: LocalField  # the point-wise part (road, attraction)

    def obstacle_force(self, x_m: np.ndarray, y_m: np.ndarray, vx_mps: np.ndarray, vy_mps: np.ndarray,
                       t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The obstacles' part at the path points (ego at (x, y) with velocity (vx, vy) at time t):
        (F_x, F_y, coupling), each of shape (K,); the coupling is the per-point value the local
        part takes (the improved APF: the relative speed of eq (31))."""


@dataclass(frozen=True)
class PathLimits:
    """Bounds of the rolled-out path: heading and lateral acceleration; the share of the obstacles'
    longitudinal force in the path's direction (1: the paper's v F_y / |F|) and whether a lane
    change has the lateral-speed floor."""
    heading_max_rad: float
    ay_max_mps2: float
    fx_obstacle_share: float = 1.0
    lateral_floor: bool = False

    @classmethod
    def of(cls, params: Params) -> PathLimits:
        """From ``apf.path_heading_max_deg`` (default 5 deg: the tracked yaw stays within the paper's
        6 deg) and ``apf.path_ay_max_g`` (default 0.1 g: the lateral MPC tracking the path peaks at about 1.6
        times the path's lateral acceleration, so 0.1 g gives the paper's Scenario 1 envelope, 0.2 g
        and 1 deg of steering, in the closed loop)."""
        apf = params.apf
        return cls(math.radians(apf.path_heading_max_deg), apf.path_ay_max_g * G_MPS2,
                   apf.path_fx_repulsion_share, bool(apf.lc_lateral_floor))


def drivable_band_m(road: Road, width_m: float, margin_m: float = 0.0) -> tuple[float, float]:
    """The lateral positions of a centre whose footprint (heading along the road) keeps
    ``margin_m`` from the road's edges."""
    return road.y_right_m + 0.5 * width_m + margin_m, road.y_left_m - 0.5 * width_m - margin_m


@dataclass(frozen=True)
class Path:
    """Points 0..N_p of a planned path: position, heading and the path velocity (earth frame)."""
    x_m: np.ndarray
    y_m: np.ndarray
    yaw_rad: np.ndarray
    vx_mps: np.ndarray
    vy_mps: np.ndarray


def speed_profile(v0_mps: float, target_mps: float, n: int, dt_s: float, accel_mps2: float,
                  brake_mps2: float) -> np.ndarray:
    """Speeds at points 0..n: from v0 towards the target at the acceleration / braking limit."""
    t = np.arange(n + 1) * dt_s
    if target_mps >= v0_mps:
        return np.minimum(v0_mps + accel_mps2 * t, target_mps)
    return np.maximum(v0_mps - brake_mps2 * t, target_mps)


@kernel("f8(f8, f8, f8)")
def stopping_speed_mps(room_m, dv_mps, stop_steps):
    """The largest speed n dv that stops within ``room_m`` decelerating dv per step:
    n (n + 1) / 2 dv dt <= room, with ``stop_steps`` = 2 / (dv dt)."""
    return dv_mps * math.floor(math.sqrt(0.25 + stop_steps * room_m) - 0.5) if room_m > 0.0 else 0.0


@kernel("UniTuple(f8[::1], 4)(UniTuple(f8, 4), UniTuple(f8, 6), f8[::1], f8, f8, f8, f8[::1], f8, f8, "
        "f8, f8, f8, f8, f8, f8[::1], f8[::1], f8[::1])")
def integrate(attraction, road, markings_m, x0_m, y0_m, vy0_mps, speeds_mps, dt_s, y_lo_m, y_hi_m, sin_max, dvy_max_mps,
              fx_share, goal_y_m, fx_obs_n, fy_obs_n, coupling):
    """One roll-out pass with fixed obstacle forces (``fx_obs``, ``fy_obs``, ``coupling`` per
    point) from (X, Y, Y_dot) at the points' speeds, with the local field's ``attraction``,
    ``road`` and ``markings_m`` (:class:`LocalField`): x, y, vx, vy at points 0..n. The band
    [y_lo, y_hi], the heading bound's sine, the lateral speed change per step, the share of the
    obstacles' F_x and the lane-change floor's target lane centre (nan: none) are the module doc's."""
    n = speeds_mps.shape[0]
    xs, ys, vxs, vys = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    floor = goal_y_m == goal_y_m
    stop_steps = 2.0 / (dvy_max_mps * dt_s) if dvy_max_mps > 0.0 else math.inf       # 2 / (a dt^2)
    x, y, vy = x0_m, y0_m, vy0_mps
    xs[0], ys[0], vys[0] = x, y, vy
    vxs[0] = math.sqrt(max(speeds_mps[0] * speeds_mps[0] - vy * vy, 0.0))
    for k in range(n - 1):
        fx, fy = local_force_n(x, y, coupling[k], attraction, road, markings_m)
        fx += fx_share * fx_obs_n[k]
        fy += fy_obs_n[k]                                     # eq (32): the resultant at point k
        v = 0.5 * (speeds_mps[k] + speeds_mps[k + 1])
        f = math.hypot(fx, fy)
        vy_cap = v * sin_max                                  # heading bound
        vy_want = v * fy / f if f > 0.0 else 0.0
        if floor:                                             # lane change: never slower than the
            dy = goal_y_m - y                                 # braking curve onto the lane centre
            vy_floor = min(stopping_speed_mps(abs(dy), dvy_max_mps, stop_steps), vy_cap)
            vy_want = max(vy_want, vy_floor) if dy > 0.0 else min(vy_want, -vy_floor)
        vy_want = min(max(vy_want, -vy_cap), vy_cap)
        if vy_want > 0.0:                                     # stop before the band's edge ahead
            vy_want = min(vy_want, stopping_speed_mps(y_hi_m - y, dvy_max_mps, stop_steps))
        elif vy_want < 0.0:
            vy_want = max(vy_want, -stopping_speed_mps(y - y_lo_m, dvy_max_mps, stop_steps))
        vy = min(max(vy_want, vy - dvy_max_mps), vy + dvy_max_mps)   # lateral acceleration bound
        vy = min(max(vy, -v), v)
        vx2 = v * v - vy * vy
        vx = math.sqrt(vx2) if vx2 > 0.0 else 0.0
        y_new = y + vy * dt_s
        if not y_lo_m <= y_new <= y_hi_m:                     # keep the footprint on the road
            y_new = y_hi_m if y_new > y_hi_m else y_lo_m
            vy = (y_new - y) / dt_s
        x, y = x + vx * dt_s, y_new
        xs[k + 1], ys[k + 1], vxs[k + 1], vys[k + 1] = x, y, vx, vy
    return xs, ys, vxs, vys


def roll_out(field: Field, ego: EgoState, speeds_mps: np.ndarray, dt_s: float,
             band_m: tuple[float, float], limits: PathLimits, lane_change_to_y_m: float = math.nan) -> Path:
    """The path of the resultant force from the ego's pose, eq (32) rolled over the horizon: points
    0..n for the n + 1 speeds, ``band_m`` the drivable band of :func:`drivable_band_m`;
    ``lane_change_to_y_m`` the target lane's centre of a lane change (the floor of
    ``limits.lateral_floor``; nan: none)."""
    n = speeds_mps.shape[0] - 1
    t = np.arange(n + 1) * dt_s
    speeds = np.ascontiguousarray(speeds_mps, dtype=float)
    setup = (*field.local, ego.x_m, ego.y_m, ego.earth_velocity[1], speeds, dt_s, band_m[0], band_m[1],
             math.sin(limits.heading_max_rad), limits.ay_max_mps2 * dt_s, limits.fx_obstacle_share,
             lane_change_to_y_m if limits.lateral_floor else math.nan)
    zero = np.zeros(n + 1)
    x, y, vx, vy = integrate(*setup, zero, zero, zero)
    for _ in range(OBSTACLE_PASSES):
        fx, fy, coupling = field.obstacle_force(x, y, vx, vy, t)
        if not (fx.any() or fy.any() or coupling.any()):
            break
        x, y, vx, vy = integrate(*setup, fx, fy, coupling)
    yaw = np.where(np.hypot(vx, vy) > 0.0, np.arctan2(vy, vx), ego.yaw_rad)
    yaw[0] = ego.yaw_rad
    return Path(x, y, yaw, vx, vy)
