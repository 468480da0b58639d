"""The only place that knows SUMO's conventions: centre of gravity <-> front bumper,
mathematical yaw (rad, 0 = +x, counter-clockwise) <-> SUMO's navigational angle (deg, 0 = north,
clockwise)."""
from __future__ import annotations

import math

from sumo_apf.angles import wrap_angle


def nav_angle_deg(yaw_rad: float) -> float:
    """SUMO's navigational angle of a mathematical yaw, in [0, 360)."""
    return (90.0 - math.degrees(yaw_rad)) % 360.0


def yaw_rad(nav_angle: float) -> float:
    """Mathematical yaw in (-pi, pi] of a SUMO navigational angle (deg)."""
    return wrap_angle(math.radians(90.0 - nav_angle))


def front_bumper(x_m: float, y_m: float, yaw: float, cg_to_front_m: float) -> tuple[float, float]:
    """The front-bumper centre of a vehicle whose reference point (x, y) lies cg_to_front_m
    behind the bumper along its heading."""
    return x_m + cg_to_front_m * math.cos(yaw), y_m + cg_to_front_m * math.sin(yaw)


def centre_from_front(x_front_m: float, y_front_m: float, yaw: float,
                      length_m: float) -> tuple[float, float]:
    """A vehicle's geometric centre from SUMO's front-bumper position."""
    half = 0.5 * length_m
    return x_front_m - half * math.cos(yaw), y_front_m - half * math.sin(yaw)
