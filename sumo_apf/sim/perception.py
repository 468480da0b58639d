"""Imperfect perception of the other vehicles (beyond the paper: its open question of uncertain
perception). Off by default: with noise_std_m = latency_s = 0 the planner sees the truth."""
from __future__ import annotations

from collections import deque
from dataclasses import replace

import numpy as np

from sumo_apf.params import PerceptionParams
from sumo_apf.snapshot import Obstacle


class Perception:
    """Delays obstacle states by ``latency_s`` (whole control periods) and adds Gaussian position
    noise of ``noise_std_m`` to each coordinate, drawn from the episode's generator."""

    def __init__(self, params: PerceptionParams, dt_s: float, rng: np.random.Generator) -> None:
        self._noise_std_m = params.noise_std_m
        self._delay_steps = int(round(params.latency_s / dt_s))
        self._history: deque[tuple[Obstacle, ...]] = deque(maxlen=self._delay_steps + 1)
        self._rng = rng

    @property
    def ideal(self) -> bool:
        """True when the planner sees the truth."""
        return self._noise_std_m == 0.0 and self._delay_steps == 0

    def perceive(self, truth: tuple[Obstacle, ...]) -> tuple[Obstacle, ...]:
        """What the ego believes now, from the true states of this step."""
        if self.ideal:
            return truth
        self._history.append(truth)
        seen = self._history[0]
        if self._noise_std_m == 0.0 or not seen:
            return seen
        noise = self._rng.normal(0.0, self._noise_std_m, size=(len(seen), 2))
        return tuple(replace(o, x_m=o.x_m + dx, y_m=o.y_m + dy)
                     for o, (dx, dy) in zip(seen, noise))
