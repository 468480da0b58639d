"""The ego's state as the paper's state vector x_l = [vx, vy, phi, phi_dot, X, Y] (eq 37)."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class EgoState:
    """Ego state at the centre of gravity, earth frame X along the road, yaw mathematical (rad).

    vx_mps / vy_mps are body-frame velocities (x forward, y left); ax_mps2 is the realised
    longitudinal acceleration (the state of the first-order drive lag)."""
    x_m: float
    y_m: float
    yaw_rad: float
    vx_mps: float
    vy_mps: float = 0.0
    yaw_rate_rps: float = 0.0
    ax_mps2: float = 0.0

    @property
    def speed_mps(self) -> float:
        """Magnitude of the CG velocity."""
        return math.hypot(self.vx_mps, self.vy_mps)

    @property
    def sideslip_rad(self) -> float:
        """Body sideslip beta = atan(vy / vx) (eq 40); 0 at standstill."""
        return math.atan2(self.vy_mps, self.vx_mps) if self.vx_mps > 1e-6 else 0.0

    @property
    def earth_velocity(self) -> tuple[float, float]:
        """(X_dot, Y_dot), eq (36)."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return self.vx_mps * c - self.vy_mps * s, self.vx_mps * s + self.vy_mps * c
