"""How hard the vehicles around are braking, and the deceleration the ego needs for one of them.

A driver (or a radar's range-rate track) sees a vehicle ahead slow down; its deceleration over the
last period is the change of its speed. Both the UN R157 reference driver and the planners'
longitudinal layers read it from here, with one threshold below which a speed change is noise.
"""
from __future__ import annotations

import math

import numpy as np

from sumo_apf.snapshot import Obstacle

BRAKING_MPS2 = 0.5  # a vehicle slowing faster than this is braking (not speed noise)


class BrakingTracker:
    """Each vehicle's deceleration (positive: slowing) over the last period, by id."""

    def __init__(self, dt_s: float) -> None:
        self._dt_s = dt_s
        self._last_v: dict[str, float] = {}
        self._decel: dict[str, float] = {}

    def update(self, obstacles: tuple[Obstacle, ...]) -> np.ndarray:
        """Record this period's speeds; the decelerations in the obstacles' order, shape (n,)
        (0 for a vehicle seen for the first time)."""
        for o in obstacles:
            if o.id in self._last_v:
                self._decel[o.id] = (self._last_v[o.id] - o.vx_mps) / self._dt_s
            self._last_v[o.id] = o.vx_mps
        return np.array([self._decel.get(o.id, 0.0) for o in obstacles], dtype=float)

    def decel_mps2(self, vehicle_id: str) -> float:
        """The vehicle's last deceleration (0 if unknown)."""
        return self._decel.get(vehicle_id, 0.0)


def needed_decel_mps2(room_m: float, v_mps: float, v_lead_mps: float, lead_decel_mps2: float) -> float:
    """The constant deceleration that stops the ego closing on a lead ``room_m`` ahead (its bumper
    gap less the gap to keep): (v - v_l)^2 / (2 room) while closing; if the lead brakes (faster
    than ``BRAKING_MPS2``, at b_l), at least v^2 / (2 (room + v_l^2 / (2 b_l))), stopping behind
    where it will stop. 0 when neither applies; inf once the room is used up while closing or
    braking."""
    closing = v_mps - v_lead_mps
    braking = lead_decel_mps2 > BRAKING_MPS2
    if room_m <= 0.0:
        return math.inf if closing > 0.0 or braking else 0.0
    need = closing * closing / (2.0 * room_m) if closing > 0.0 else 0.0
    if braking:
        v_lead = max(v_lead_mps, 0.0)
        need = max(need, v_mps * v_mps / (2.0 * (room_m + v_lead * v_lead / (2.0 * lead_decel_mps2))))
    return need
