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
attraction: cheap, strongly Y-dependent), one vectorised over the whole horizon (the obstacles,
predicted at constant velocity). The obstacle part is evaluated on the previous pass's path: a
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

from sumo_apf.params import G_MPS2, Params
from sumo_apf.snapshot import Road
from sumo_apf.vehicle.state import EgoState

OBSTACLE_PASSES = 1  # Picard passes of the obstacle forces (numerical method, not a tunable)


class Field(Protocol):
    """A potential-field planner's force, in two parts."""

    def local_force(self, x_m: float, y_m: float, coupling: float) -> tuple[float, float]:
        """The point-wise part (road, attraction) at (x, y); ``coupling`` is the per-point value the
        obstacle part hands over (the improved APF: the relative speed of eq (31))."""

    def obstacle_force(self, x_m: np.ndarray, y_m: np.ndarray, vx_mps: np.ndarray, vy_mps: np.ndarray,
                       t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The obstacles' part at the path points (ego at (x, y) with velocity (vx, vy) at time t):
        (F_x, F_y, coupling), each of shape (K,)."""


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


def _stopping_speed(room_m: float, dv_mps: float, stop_steps: float) -> float:
    """The largest speed n dv that stops within ``room_m`` decelerating dv per step:
    n (n + 1) / 2 dv dt <= room, with ``stop_steps`` = 2 / (dv dt)."""
    return dv_mps * math.floor(math.sqrt(0.25 + stop_steps * room_m) - 0.5) if room_m > 0.0 else 0.0


class _RollOutSetup(NamedTuple):
    """What every pass of one roll-out shares: the start (X, Y, Y_dot), the points' speeds, the
    period, the drivable band, the heading bound (its sine), the lateral speed change per step,
    the share of the obstacles' F_x and the lane-change floor's target lane centre (nan: none)."""
    x0: float
    y0: float
    vy0: float
    speeds: list[float]
    dt_s: float
    y_lo: float
    y_hi: float
    sin_max: float
    dvy_max: float
    fx_share: float
    goal_y_m: float


class _ObstacleForces(NamedTuple):
    """The obstacles' forces at the points of the previous pass (held fixed in the next) and the
    coupling of the local field to them."""
    fx: list[float]
    fy: list[float]
    coupling: list[float]


def _integrate(field: Field, setup: _RollOutSetup, forces: _ObstacleForces
               ) -> tuple[list[float], list[float], list[float], list[float]]:
    """One roll-out pass with fixed obstacle forces; returns x, y, vx, vy at points 0..n."""
    x0, y0, vy0, speeds, dt_s, y_lo, y_hi, sin_max, dvy_max, fx_share, goal_y_m = setup
    fx_obs, fy_obs, coupling = forces
    floor = goal_y_m == goal_y_m
    stop_steps = 2.0 / (dvy_max * dt_s) if dvy_max > 0.0 else math.inf  # 2 / (a dt^2)
    local_force = field.local_force
    x, y, vy = x0, y0, vy0
    xs, ys, vys = [x], [y], [vy]
    vxs = [math.sqrt(max(speeds[0] * speeds[0] - vy * vy, 0.0))]
    for k in range(len(speeds) - 1):
        fx, fy = local_force(x, y, coupling[k])
        fx += fx_share * fx_obs[k]
        fy += fy_obs[k]                                       # eq (32): the resultant at point k
        v = 0.5 * (speeds[k] + speeds[k + 1])
        f = math.hypot(fx, fy)
        vy_cap = v * sin_max                                  # heading bound
        vy_want = v * fy / f if f > 0.0 else 0.0
        if floor:                                             # lane change: never slower than the
            dy = goal_y_m - y                                 # braking curve onto the lane centre
            vy_floor = min(_stopping_speed(abs(dy), dvy_max, stop_steps), vy_cap)
            vy_want = max(vy_want, vy_floor) if dy > 0.0 else min(vy_want, -vy_floor)
        vy_want = vy_cap if vy_want > vy_cap else (-vy_cap if vy_want < -vy_cap else vy_want)
        if vy_want > 0.0:                                     # stop before the band's edge ahead
            vy_hi = _stopping_speed(y_hi - y, dvy_max, stop_steps)
            vy_want = vy_hi if vy_want > vy_hi else vy_want
        elif vy_want < 0.0:
            vy_lo = -_stopping_speed(y - y_lo, dvy_max, stop_steps)
            vy_want = vy_lo if vy_want < vy_lo else vy_want
        lo, hi = vy - dvy_max, vy + dvy_max                   # lateral acceleration bound
        vy = hi if vy_want > hi else (lo if vy_want < lo else vy_want)
        vy = v if vy > v else (-v if vy < -v else vy)
        vx2 = v * v - vy * vy
        vx = math.sqrt(vx2) if vx2 > 0.0 else 0.0
        y_new = y + vy * dt_s
        if not y_lo <= y_new <= y_hi:                         # keep the footprint on the road
            y_new = y_hi if y_new > y_hi else y_lo
            vy = (y_new - y) / dt_s
        x, y = x + vx * dt_s, y_new
        xs.append(x)
        ys.append(y)
        vxs.append(vx)
        vys.append(vy)
    return xs, ys, vxs, vys


def roll_out(field: Field, ego: EgoState, speeds_mps: np.ndarray, dt_s: float,
             band_m: tuple[float, float], limits: PathLimits, lane_change_to_y_m: float = math.nan) -> Path:
    """The path of the resultant force from the ego's pose, eq (32) rolled over the horizon: points
    0..n for the n + 1 speeds, ``band_m`` the drivable band of :func:`drivable_band_m`;
    ``lane_change_to_y_m`` the target lane's centre of a lane change (the floor of
    ``limits.lateral_floor``; nan: none)."""
    n = speeds_mps.shape[0] - 1
    t = np.arange(n + 1) * dt_s
    setup = _RollOutSetup(ego.x_m, ego.y_m, ego.earth_velocity[1], speeds_mps.tolist(), dt_s,
                          band_m[0], band_m[1], math.sin(limits.heading_max_rad), limits.ay_max_mps2 * dt_s,
                          limits.fx_obstacle_share,
                          lane_change_to_y_m if limits.lateral_floor else math.nan)
    zero = [0.0] * (n + 1)
    xs, ys, vxs, vys = _integrate(field, setup, _ObstacleForces(zero, zero, zero))
    for _ in range(OBSTACLE_PASSES):
        x, y, vx, vy = np.array((xs, ys, vxs, vys))
        fx, fy, coupling = field.obstacle_force(x, y, vx, vy, t)
        if not (fx.any() or fy.any() or coupling.any()):
            break
        xs, ys, vxs, vys = _integrate(field, setup, _ObstacleForces(fx.tolist(), fy.tolist(), coupling.tolist()))
    x, y, vx, vy = np.array((xs, ys, vxs, vys))
    yaw = np.where(np.hypot(vx, vy) > 0.0, np.arctan2(vy, vx), ego.yaw_rad)
    yaw[0] = ego.yaw_rad
    return Path(x, y, yaw, vx, vy)
