"""3-DOF bicycle model of the ego (longitudinal, lateral, yaw) on linear tyres, eqs (33)-(36).

Reference: the paper, Section "Dynamics model", eqs (33)-(36); R. Rajamani, *Vehicle Dynamics and
Control*, 2nd ed., Springer 2012, Sec. 2.3 (dynamic bicycle model) and Sec. 2.2 (kinematic model).

State  x = (vx, vy, phi, r, X, Y, ax): body-frame velocities (m/s, x forward, y left), heading
       phi (rad, mathematical), yaw rate r (rad/s), centre-of-gravity position X, Y (m), and the
       realised longitudinal acceleration ax (m/s^2), the state of the drive lag.
Input  u = (delta, a_demand): front-wheel angle (rad), longitudinal acceleration demand (m/s^2).
Params VehicleParams: m, I_z, a, b, per-tyre cornering stiffness C_yf, C_yr (two tyres per axle:
       the factor 2 of (35)), drive lag tau, drive/brake limits, RK4 sub-steps, slip-speed floor.

Choices where the paper is silent or wrong:
- CarSim's pedal solver is replaced by a first-order response of the longitudinal tyre force,
  m * ax_dot = m * (clip(a_demand, -brake_max, accel_max) - ax) / tau, so 2 C_xf s_f + 2 C_xr s_r
  of (35) is m * ax.
- The x-equation of (35) writes + C_yf alpha_f delta_f; from (33) the front tyre's lateral force,
  perpendicular to the steered wheel, has the body-x component -F_yf sin(delta) ~ -F_yf delta.
  The sign is corrected here (the paper's + would accelerate a car that steers).
- Low speed: slip angles are alpha_f = (min(vx, v_s) delta - vy - a r) / v_s and
  alpha_r = (b r - vy) / v_s with v_s = max(vx, min_slip_speed). Above the floor this is (35)
  exactly; below it the tyres act as relaxation elements whose steady state is
  the kinematic bicycle (r = vx delta / L, vy = b r), so nothing divides by vx -> 0 and at a
  standstill steering moves nothing and any lateral motion decays.
- Standstill: brakes cannot reverse the car. vx is kept >= 0 (vx_dot >= 0 at vx = 0, and each
  sub-step ends with vx >= 0); a stopped car's realised ax is >= 0 (a brake produces no
  deceleration at rest).
- RK4 sub-steps: at least ``substeps``, more when the stiffest tyre mode (at the slip-speed floor)
  would leave RK4's stability region (|lambda h| < 2.5); the defaults never need more.

The numeric core (tyre forces, f, RK4, the sub-step loop, the lateral coefficients) is numba
kernels (:mod:`sumo_apf.jit`) over floats and the PlantConstants array; the classes bind the
parameters and convert EgoState to floats and back.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sumo_apf.jit import kernel
from sumo_apf.params import VehicleParams
from sumo_apf.vehicle.state import EgoState

State = tuple[float, float, float, float, float, float, float]

_RK4_STABLE_LAMBDA_H = 2.5  # RK4's real-axis stability limit is 2.785; keep a margin
# The kernels' signatures: the state (vx, vy, phi, r, X, Y, ax) as seven floats, the model's
# constants as PlantConstants' array (its field order).
_STATE = "float64, float64, float64, float64, float64, float64, float64"
_STATE_OUT = "UniTuple(float64, 7)"


class PlantConstants(NamedTuple):
    """The VehicleParams that the model reads, bound once (``of``) for the hot loop; the
    kernels take them as one array (:meth:`array`, the fields' order)."""
    min_slip_speed_mps: float
    a_m: float
    b_m: float
    c_yf_npr: float
    c_yr_npr: float
    mass_kg: float
    iz_kgm2: float
    drive_lag_s: float
    brake_max_mps2: float
    accel_max_mps2: float

    @classmethod
    def of(cls, vehicle: VehicleParams) -> PlantConstants:
        """The constants of ``vehicle``."""
        return cls(vehicle.min_slip_speed_mps, vehicle.a_m, vehicle.b_m, vehicle.c_yf_npr,
                   vehicle.c_yr_npr, vehicle.mass_kg, vehicle.iz_kgm2, vehicle.drive_lag_s,
                   vehicle.brake_max_mps2, vehicle.accel_max_mps2)

    def array(self) -> np.ndarray:
        """The constants as the kernels' float64 array."""
        return np.array(self, dtype=np.float64)

    def drive_command(self, a_demand: float) -> float:
        """The demand within the drive and brake limits (m/s^2), the drive lag's input."""
        return min(max(a_demand, -self.brake_max_mps2), self.accel_max_mps2)


@kernel("UniTuple(float64, 3)(float64, float64, float64, float64, float64, float64[::1])")
def body_accelerations(vx: float, vy: float, r: float, ax: float, delta: float,
                       k: np.ndarray) -> tuple[float, float, float]:
    """Body-frame CG acceleration (m/s^2) and yaw acceleration (rad/s^2) from the lateral forces
    of the linear tyres: (vx_dot - vy r, vy_dot + vx r, r_dot), eqs (34)-(35); k: the
    PlantConstants array."""
    v_min, a_m, b_m, c_f, c_r, m, iz = k[0], k[1], k[2], k[3], k[4], k[5], k[6]
    v_s = max(vx, v_min)
    alpha_f = (min(max(vx, 0.0), v_s) * delta - vy - a_m * r) / v_s  # eq (35), small delta
    alpha_r = (b_m * r - vy) / v_s                                  # eq (35)
    fyf, fyr = c_f * alpha_f, c_r * alpha_r                         # eq (34), one tyre each
    a_x = ax - 2.0 * fyf * delta / m                  # eq (35) x, sign of F_yf delta corrected
    if vx <= 0.0 and vy * r + a_x < 0.0:
        a_x = -vy * r                                  # at rest the brakes hold: vx_dot = 0
    a_y = 2.0 * (fyf + fyr) / m                        # eq (35) y
    r_dot = 2.0 * (a_m * fyf - b_m * fyr) / iz        # eq (35) yaw
    return a_x, a_y, r_dot


@kernel(f"{_STATE_OUT}(float64, float64, float64, float64, float64, float64, float64, "
        "float64[::1])")
def _rates(vx: float, vy: float, phi: float, r: float, ax: float, delta: float, a_cmd: float,
           k: np.ndarray) -> State:
    """x_dot = f(x, u) with the held input u = (delta, drive command) (X, Y do not enter f)."""
    a_x, a_y, r_dot = body_accelerations(vx, vy, r, ax, delta, k)
    c, s = math.cos(phi), math.sin(phi)
    return (vy * r + a_x,                                          # eq (33)/(35) x
            -vx * r + a_y,                                         # eq (33)/(35) y
            r,
            r_dot,                                                 # eq (33)/(35) yaw
            vx * c - vy * s,                                       # eq (36) X_dot
            vx * s + vy * c,                                       # eq (36) Y_dot
            (a_cmd - ax) / k[7])                                   # first-order drive lag


def derivatives(x: State, u: tuple[float, float], vehicle: VehicleParams) -> State:
    """x_dot = f(x, u) of the model (state and input as in the module docstring)."""
    vx, vy, phi, r, _x, _y, ax = x
    delta, a_demand = u
    k = PlantConstants.of(vehicle)
    return _rates(vx, vy, phi, r, ax, delta, k.drive_command(a_demand), k.array())


@kernel("UniTuple(float64, 6)(float64, float64[::1])")
def lateral_coefficients(vx: float, k: np.ndarray
                         ) -> tuple[float, float, float, float, float, float]:
    """The lateral dynamics at a held vx, exactly (the tyres are linear): [vy_dot, r_dot] =
    [[a_vv, a_vr], [a_rv, a_rr]] [vy, r] + [b_v, b_r] delta, eqs (33)-(35); returns
    (a_vv, a_vr, a_rv, a_rr, b_v, b_r) with the slip-speed floor of :func:`body_accelerations`
    (k: the PlantConstants array)."""
    v_min, a, b, m, iz = k[0], k[1], k[2], k[5], k[6]
    v_s = max(vx, v_min)
    k_delta = min(max(vx, 0.0), v_s) / v_s            # d alpha_f / d delta, eq (35)
    cf, cr = 2.0 * k[3], 2.0 * k[4]                   # two tyres per axle, eq (35)
    a_vv = -(cf + cr) / (m * v_s)                     # eq (35) y: 2 (F_yf + F_yr) / m
    a_vr = -vx - (a * cf - b * cr) / (m * v_s)        # ... and -vx r of eq (33)
    a_rv = -(a * cf - b * cr) / (iz * v_s)            # eq (35) yaw: 2 (a F_yf - b F_yr) / I_z
    a_rr = -(a * a * cf + b * b * cr) / (iz * v_s)
    return a_vv, a_vr, a_rv, a_rr, cf * k_delta / m, a * cf * k_delta / iz


def stiffest_rate_1ps(vehicle: VehicleParams) -> float:
    """An upper bound (1/s) of the model's fastest mode: the Frobenius norm of the lateral
    Jacobian at the slip-speed floor, or the drive lag's 1/tau."""
    a_lat = lateral_coefficients(vehicle.min_slip_speed_mps, PlantConstants.of(vehicle).array())
    return max(math.sqrt(sum(c * c for c in a_lat[:4])), 1.0 / vehicle.drive_lag_s)


def stable_substeps(vehicle: VehicleParams, dt_s: float) -> float:
    """The RK4 sub-steps a period dt_s needs for stability (before rounding up; inf where the
    parameters give no finite rate)."""
    return dt_s * stiffest_rate_1ps(vehicle) / _RK4_STABLE_LAMBDA_H


@kernel(f"{_STATE_OUT}({_STATE}, float64, float64, float64, float64[::1])")
def _rk4(vx: float, vy: float, phi: float, r: float, px: float, py: float, ax: float,
         delta: float, a_cmd: float, h: float, k: np.ndarray) -> State:
    """One classical Runge-Kutta step of length h (X, Y do not enter f: no stage values)."""
    half, sixth = 0.5 * h, h / 6.0
    k1 = _rates(vx, vy, phi, r, ax, delta, a_cmd, k)
    k2 = _rates(vx + half * k1[0], vy + half * k1[1], phi + half * k1[2], r + half * k1[3],
                ax + half * k1[6], delta, a_cmd, k)
    k3 = _rates(vx + half * k2[0], vy + half * k2[1], phi + half * k2[2], r + half * k2[3],
                ax + half * k2[6], delta, a_cmd, k)
    k4 = _rates(vx + h * k3[0], vy + h * k3[1], phi + h * k3[2], r + h * k3[3],
                ax + h * k3[6], delta, a_cmd, k)
    return (vx + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            vy + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            phi + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
            r + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
            px + sixth * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
            py + sixth * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]),
            ax + sixth * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6]))


@kernel(f"{_STATE_OUT}({_STATE}, float64, float64, float64, int64, float64[::1])")
def _integrate(vx: float, vy: float, phi: float, r: float, px: float, py: float, ax: float,
               delta: float, a_cmd: float, h: float, n: int, k: np.ndarray) -> State:
    """n RK4 sub-steps of length h with the input held; a sub-step that ends at vx <= 0 ends
    stopped: no reversing, no braking (the module docstring)."""
    for _ in range(n):
        vx, vy, phi, r, px, py, ax = _rk4(vx, vy, phi, r, px, py, ax, delta, a_cmd, h, k)
        if vx <= 0.0:
            vx, ax = 0.0, max(ax, 0.0)
    return vx, vy, phi, r, px, py, ax


class BicycleModel:
    """The ego's plant: ``step`` integrates eqs (33)-(36) over one control period."""

    def __init__(self, vehicle: VehicleParams):
        self.vehicle = vehicle
        self._k = PlantConstants.of(vehicle)
        self._k_array = self._k.array()
        self._delta_max_rad = math.radians(vehicle.delta_max_deg)
        self._substeps: dict[float, int] = {}                # dt_s -> substeps(dt_s)

    def substeps(self, dt_s: float) -> int:
        """RK4 sub-steps for a period dt_s: params' count, more only where RK4 would be unstable."""
        return max(self.vehicle.substeps, math.ceil(stable_substeps(self.vehicle, dt_s)))

    def step(self, state: EgoState, steer_rad: float, accel_demand_mps2: float,
             dt_s: float) -> EgoState:
        """The state after dt_s with the front-wheel angle (clipped to +-delta_max) and the
        acceleration demand held."""
        if not dt_s > 0.0:
            raise ValueError(f"dt_s must be > 0, got {dt_s!r}")
        n = self._substeps.get(dt_s)
        if n is None:
            n = self._substeps[dt_s] = self.substeps(dt_s)
        delta = min(max(steer_rad, -self._delta_max_rad), self._delta_max_rad)
        vx, vy, phi, r, px, py, ax = _integrate(
            state.vx_mps, state.vy_mps, state.yaw_rad, state.yaw_rate_rps, state.x_m,
            state.y_m, state.ax_mps2, delta, self._k.drive_command(accel_demand_mps2),
            dt_s / n, n, self._k_array)
        return EgoState(x_m=px, y_m=py, yaw_rad=phi, vx_mps=vx, vy_mps=vy, yaw_rate_rps=r,
                        ax_mps2=ax)

    def accelerations(self, state: EgoState, steer_rad: float) -> tuple[float, float]:
        """Body-frame CG acceleration (ax, ay) in m/s^2; ay = vy_dot + vx r."""
        delta = min(max(steer_rad, -self._delta_max_rad), self._delta_max_rad)
        a_x, a_y, _ = body_accelerations(state.vx_mps, state.vy_mps, state.yaw_rate_rps,
                                         state.ax_mps2, delta, self._k_array)
        return a_x, a_y
