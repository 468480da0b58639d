"""Random background traffic on every lane, reproducible from the episode's generator (and SUMO's
seed for the drivers' dawdling): a pre-fill along the road at t = 0 and an inflow at its start.

Reference: S. Krauss, Microscopic modeling of traffic flow: investigation of collision free
vehicle dynamics, DLR-Forschungsbericht 98-08, 1998;
https://sumo.dlr.de/docs/Car-Following-Models/Krauss.html
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sumo_apf.sim.bridge import SumoBridge

_SPEED_CLIP_STD = 2.0  # background speeds: a normal truncated at +-2 standard deviations


@dataclass(frozen=True)
class BackgroundTraffic:
    """What to generate: ``flow_vph_per_lane`` on every lane for ``duration_s``, desired speeds
    ~N(mean, std) truncated at +-2 std, nobody within ``keep_clear_m`` of ``ego_x_m`` or of an
    ``occupied_m`` interval [x_lo, x_hi] (the scenario actors) at t = 0."""
    flow_vph_per_lane: float
    speed_mean_mps: float
    speed_std_mps: float
    duration_s: float
    ego_x_m: float
    keep_clear_m: float
    occupied_m: tuple[tuple[float, float], ...] = ()
    vtype: str = "car"


def krauss_safe_speed_mps(gap_m: float, leader_speed_mps: float, decel_mps2: float,
                          tau_s: float) -> float:
    """Krauss's safe speed behind a leader at net gap ``gap_m``, both braking at ``decel_mps2``
    after a reaction time ``tau_s`` (SUMO's MSCFModel::maximumSafeFollowSpeed, Euler update):
    v tau + v^2 / 2b = g + v_l^2 / 2b, i.e. v_safe = -b tau + sqrt((b tau)^2 + v_l^2 + 2 b g).
    (libsumo's vehicle.getFollowSpeed is the next step's speed, bounded by how hard the follower
    may brake within one step from the speed it is given, not this steady bound.)"""
    bt = decel_mps2 * tau_s
    gap_m = max(gap_m, 0.0)
    return max(0.0, -bt + math.sqrt(bt * bt + leader_speed_mps ** 2 + 2.0 * decel_mps2 * gap_m))


def add_background_traffic(bridge: SumoBridge, spec: BackgroundTraffic,
                           rng: np.random.Generator) -> int:
    """Places the pre-fill and schedules the inflow; returns the number of vehicles.

    Time headways h are a shifted exponential with mean 3600/q and a minimum of Krauss's
    steady-state headway tau + (length + minGap)/v.
    Pre-fill (t = now): along each lane at spacings v*h, i.e. at density q / v (flow = density x
    speed), so the ego meets traffic from the start; speeds lowered to Krauss's safe speed behind
    the vehicle ahead.
    Inflow (t in (now, now + duration_s]): at the road's start with SUMO's ordinary insertion
    checks at the desired speed. Both cap the density: the pre-fill at the Krauss steady-state
    capacity (mean headway below the minimum), the inflow where SUMO finds no safe gap at the
    entry and delays the insertion; report the realised density (metrics.density_veh_per_km),
    not q.
    """
    if spec.flow_vph_per_lane <= 0.0:
        return 0
    length, min_gap, decel, tau, _ = bridge.vtype_info(spec.vtype)
    mean_h = 3600.0 / spec.flow_vph_per_lane
    mean, std = spec.speed_mean_mps, spec.speed_std_mps
    lo, hi = max(mean - _SPEED_CLIP_STD * std, 0.0), mean + _SPEED_CLIP_STD * std

    def speed() -> float:
        return float(min(max(rng.normal(mean, std), lo), hi))

    def headway(v: float) -> float:
        h_min = tau + (length + min_gap) / max(v, 1e-3)
        return h_min + (float(rng.exponential(mean_h - h_min)) if mean_h > h_min else 0.0)

    clear = [(spec.ego_x_m - spec.keep_clear_m, spec.ego_x_m + spec.keep_clear_m)]
    clear += [(a - spec.keep_clear_m, b + spec.keep_clear_m) for a, b in spec.occupied_m]
    n = 0
    for lane in range(bridge.n_lanes):
        limit = bridge.lane_speed_mps[lane]
        front = bridge.road_length_m - float(rng.uniform(0.0, mean * mean_h))
        leader: tuple[float, float] | None = None  # rear x, speed of the last placed vehicle
        k = 0
        while True:
            v_des = speed()
            if k > 0:
                front -= max(v_des * headway(v_des), length + min_gap)
            if front - length < 0.0:
                break
            v = v_des
            if leader is not None:
                gap = leader[0] - front - min_gap
                v = min(v, krauss_safe_speed_mps(gap, leader[1], decel, tau))
            if not any(a < front and front - length < b for a, b in clear):
                vid = f"pf{lane}.{k}"
                bridge.insert(vid, spec.vtype, lane, front, v)
                bridge.set_speed_factor(vid, v_des / limit)
                leader = (front - length, v)
                n += 1
            k += 1
    now = bridge.time_s
    for lane in range(bridge.n_lanes):
        limit = bridge.lane_speed_mps[lane]
        t, k = 0.0, 0
        while True:
            v_des = speed()
            t += headway(v_des)
            if t > spec.duration_s:
                break
            vid = f"bg{lane}.{k}"
            bridge.add_timed(vid, spec.vtype, lane, now + t)
            bridge.set_speed_factor(vid, v_des / limit)
            n += 1
            k += 1
    return n
