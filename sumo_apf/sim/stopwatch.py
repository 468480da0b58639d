"""Per-component wall-time accounting of the episode loop (for ``sumo-apf bench``'s profile)."""
from __future__ import annotations

import time


class Stopwatch:
    """Accumulates the time between successive ``lap(name)`` calls under ``name``; disabled
    (a no-op costing one attribute test) unless a dict is given to collect into."""

    def __init__(self, totals_s: dict[str, float] | None = None) -> None:
        self.totals_s = totals_s
        self._last = time.perf_counter()

    def start(self) -> None:
        """Begins a new series of laps (e.g. at the top of a step)."""
        if self.totals_s is not None:
            self._last = time.perf_counter()

    def lap(self, name: str) -> None:
        """Adds the time since the last lap (or start) to ``name``."""
        if self.totals_s is not None:
            now = time.perf_counter()
            self.totals_s[name] = self.totals_s.get(name, 0.0) + now - self._last
            self._last = now
