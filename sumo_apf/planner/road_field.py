"""Road potential field, eqs (13)-(16): inverse-square boundary walls plus a Gaussian ridge on each
lane marking between two lanes (the "road centreline" of a two-lane road).

U_road = U_b + U_c (13), U_b = k_b1 / d_1^2 + k_b2 / d_2^2 (14) with d_1, d_2 the distances of the
vehicle's centre to the left and right boundary, U_c = k_c exp(-d_c^2 / (2 sigma_c^2)) (15) with d_c
the distance to the marking, F_road = -grad U_road (16). The road is straight along +X, so the field
depends on Y only and F_road has no X component.

Scalar functions of Y; F_road,Y is a kernel (:mod:`sumo_apf.jit`) over the road's constants
(:func:`road_constants`), which the path roll-out's kernel calls once per point. Outside the road the wall
distances are floored at ``MIN_WALL_DISTANCE_M``, so the field stays finite and pushes back in.
Reference: the paper, Section III, "Road potential field".
"""
from __future__ import annotations

import math

import numpy as np

from sumo_apf.jit import kernel
from sumo_apf.params import ApfParams
from sumo_apf.snapshot import Road

MIN_WALL_DISTANCE_M = 1e-2  # numerical floor of d_1, d_2 (not a tunable: keeps 1/d^2 finite)


def road_potential(y_m: float, road: Road, apf: ApfParams) -> float:
    """U_road at lateral position Y, eqs (13)-(15)."""
    d1 = max(road.y_left_m - y_m, MIN_WALL_DISTANCE_M)
    d2 = max(y_m - road.y_right_m, MIN_WALL_DISTANCE_M)
    u_b = apf.k_b1 / (d1 * d1) + apf.k_b2 / (d2 * d2)  # eq (14)
    two_s2 = 2.0 * apf.sigma_c * apf.sigma_c
    u_c = 0.0
    for j in range(1, road.n_lanes):
        d_c = y_m - (road.y_right_m + j * road.lane_width_m)
        u_c += apf.k_c * math.exp(-d_c * d_c / two_s2)     # eq (15)
    return u_b + u_c                                       # eq (13)


def road_constants(road: Road, apf: ApfParams) -> tuple[tuple[float, ...], np.ndarray]:
    """The constants of (14)-(16) for :func:`road_force_y_n`: (Y_left, Y_right, k_b1, k_b2, k_c,
    sigma_c) and the markings' Y between two lanes."""
    markings = np.array([road.y_right_m + j * road.lane_width_m for j in range(1, road.n_lanes)], dtype=float)
    return (road.y_left_m, road.y_right_m, apf.k_b1, apf.k_b2, apf.k_c, apf.sigma_c), markings


NO_ROAD = ((0.0, 0.0, 0.0, 0.0, 0.0, 1.0), np.zeros(0))  # road_constants of no road field (F = 0)


@kernel("f8(f8, UniTuple(f8, 6), f8[::1])")
def road_force_y_n(y_m, constants, markings_m):
    """F_road,Y = -dU_road/dY at Y, eq (16) (the analytic gradient of (14) and (15)), of the
    road's :func:`road_constants`."""
    y_left, y_right, k_b1, k_b2, k_c, sigma_c = constants
    s2 = sigma_c * sigma_c
    d1 = max(y_left - y_m, MIN_WALL_DISTANCE_M)
    d2 = max(y_m - y_right, MIN_WALL_DISTANCE_M)
    f = 2.0 * k_b2 / (d2 * d2 * d2) - 2.0 * k_b1 / (d1 * d1 * d1)  # eq (16) of (14)
    for y_c in markings_m:
        d_c = y_m - y_c
        f += k_c * d_c / s2 * math.exp(-0.5 * d_c * d_c / s2)       # eq (16) of (15)
    return f


def road_force_y(y_m: float, road: Road, apf: ApfParams) -> float:
    """F_road,Y at lateral position Y, eq (16)."""
    return road_force_y_n(y_m, *road_constants(road, apf))
