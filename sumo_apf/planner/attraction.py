"""Attraction towards the goal point: the improved attraction, eqs (29)-(31), whose form
gain * rho_g is also the classic attraction (11).

F_att = k_attg rho_g + k_attv |v| rho_g inside an obstacle's influence range, k_attg rho_g outside
(31); rho_g is the vector from the ego to the goal point (the paper's magnitude times its direction,
the gradient of (9)); (30)'s "rho_rho" is read as rho_g. With several obstacles in range, |v| is the
largest of their relative speeds.

The goal point (not given by the paper; chosen): ``goal_ahead_s`` seconds of the desired speed ahead
of the point where the force is evaluated, on the target lane's centreline. It moves with the
vehicle, so the attraction's lateral pull is the same at every point of a planned path.
Reference: the paper, Section III, "Improved attraction" and "The traditional APF algorithm".
"""
from __future__ import annotations

from sumo_apf.params import ApfParams


def attraction_gain(apf: ApfParams, v_rel_in_range_mps: float) -> float:
    """k_attg + k_attv |v| (eq (31), inside the range) or k_attg (|v| = 0 / outside), eqs (29)-(31)."""
    return apf.k_attg + apf.k_attv * v_rel_in_range_mps  # eqs (29), (30), (31)


def goal_ahead_m(apf: ApfParams, desired_speed_mps: float) -> float:
    """Longitudinal distance from the force's point of application to the goal point."""
    return apf.goal_ahead_s * max(desired_speed_mps, 0.0)


def attraction(x_m: float, y_m: float, goal_x_m: float, goal_y_m: float, gain: float) -> tuple[float, float]:
    """F_att = gain * rho_g, the vector from (x, y) to the goal, eqs (11), (29), (31)."""
    return gain * (goal_x_m - x_m), gain * (goal_y_m - y_m)  # eqs (11), (29), (31)
