"""Influence range of an obstacle from the safety distances, eqs (17)-(22).

rho_0 = L (1 + K v^2) / delta_max (17), the minimum turning radius at the relative speed v, with the
stability factor K (18); zone I (rear/front crashes, beta within theta of 0 or pi) gets
r_I = S_brake + k_b rho_0 (19), zone II (side crashes) r_II = S_steer + k_s rho_0 (20); both apply
within the threshold r_max = S_steer + S_brake (21), beyond it r = S_brake (22).

Documented choices:

- (18) as printed, K = m/L (a/k_2 - b/k_1), has units s^2/m^3; the stability factor of the two-axle
  model has m/L^2. With the textbook's sign convention (Yu Zhisheng, *Automobile Theory*: the axle
  cornering stiffnesses k_1, k_2 are negative), k_1 = -2 C_yf and k_2 = -2 C_yr, so
  K = m/L^2 (b/(2 C_yf) - a/(2 C_yr)) > 0 for an understeering car: 1.0998e-3 s^2/m^2 for the
  default C-class car (positive stiffnesses would flip its sign).
- beta is the angle in [0, pi] between the relative velocity v (ego minus obstacle) and the relative
  position d (obstacle minus ego): beta = 0 while the ego closes straight in. (22)'s open intervals
  (0, theta] and [pi - theta, pi) would leave beta = 0 and pi (the straight rear-end) in no zone;
  they are read as closed. Where |v| = 0, beta is measured from the road direction (+X) instead.

Scalar kernels (:mod:`sumo_apf.jit`): the obstacle terms' grid calls them per point and obstacle.
Reference: the paper, Section III, "Influence range based on
safety distance".
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from sumo_apf.jit import kernel
from sumo_apf.params import VehicleParams


def stability_factor_s2pm2(vehicle: VehicleParams) -> float:
    """Stability factor K (s^2/m^2), eq (18) with k_1 = -2 C_yf, k_2 = -2 C_yr (see module doc)."""
    k1 = -2.0 * vehicle.c_yf_npr
    k2 = -2.0 * vehicle.c_yr_npr
    length = vehicle.wheelbase_m
    return vehicle.mass_kg / (length * length) * (vehicle.a_m / k2 - vehicle.b_m / k1)  # eq (18)


@dataclass(frozen=True)
class TurningRadius:
    """The minimum turning radius rho_0 (17) of one vehicle, its constants L, K (18) and delta_max
    computed once (the planner evaluates it every step)."""
    wheelbase_m: float
    k_s2pm2: float
    delta_max_rad: float

    @classmethod
    def of(cls, vehicle: VehicleParams) -> TurningRadius:
        """The constants of ``vehicle``."""
        return cls(vehicle.wheelbase_m, stability_factor_s2pm2(vehicle), math.radians(vehicle.delta_max_deg))

    def radius_m(self, v_rel_mps: float) -> float:
        """rho_0 at the relative speed v, eq (17)."""
        return turning_radius_m(v_rel_mps, self.wheelbase_m, self.k_s2pm2, self.delta_max_rad)


@kernel("f8(f8, f8, f8, f8)")
def turning_radius_m(v_rel_mps, wheelbase_m, k_s2pm2, delta_max_rad):
    """rho_0 = L (1 + K v^2) / delta_max at the relative speed v, eq (17)."""
    return wheelbase_m * (1.0 + k_s2pm2 * v_rel_mps * v_rel_mps) / delta_max_rad  # eq (17)


def min_turning_radius_m(v_rel_mps: float, vehicle: VehicleParams) -> float:
    """rho_0 (17) of ``vehicle`` at the relative speed v (one-off: see :class:`TurningRadius`)."""
    return TurningRadius.of(vehicle).radius_m(v_rel_mps)


@kernel("f8(f8, f8, f8, f8, f8)")
def relative_angle_rad(dx_m, dy_m, rvx_mps, rvy_mps, v_rel_mps):
    """beta in [0, pi] between relative velocity (rvx, rvy) and relative position (dx, dy); from +X
    where the relative velocity ``v_rel_mps`` = |(rvx, rvy)| is zero."""
    ux, uy = (rvx_mps, rvy_mps) if v_rel_mps > 0.0 else (1.0, 0.0)
    return abs(math.atan2(ux * dy_m - uy * dx_m, ux * dx_m + uy * dy_m))


@kernel("f8(f8, f8)")
def influence_threshold_m(s_steer_m, s_brake_m):
    """r_max = S_steer + S_brake, eq (21)."""
    return s_steer_m + s_brake_m  # eq (21)


@kernel("f8(f8, f8, f8, f8, f8, f8, f8, f8)")
def influence_range_m(d_m, beta_rad, s_brake_m, s_steer_m, rho0_m, crash_angle_rad, k_b, k_s):
    """Influence range r of an obstacle at distance d and relative angle beta, eqs (19), (20), (22);
    theta = ``crash_angle_rad``, k_b and k_s the range gains (Table 1)."""
    if d_m > influence_threshold_m(s_steer_m, s_brake_m):
        return s_brake_m                                                      # eq (22), beyond r_max
    if beta_rad <= crash_angle_rad or beta_rad >= math.pi - crash_angle_rad:  # zone I
        return s_brake_m + k_b * rho0_m                                       # eq (19)
    return s_steer_m + k_s * rho0_m                                           # eq (20)
