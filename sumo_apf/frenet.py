"""A reference line (a polyline) and the Frenet coordinates along it: s the arc length, d the signed
lateral offset (positive to the left of the direction of travel). Pure geometry, vectorised.

Projection: a point goes to its nearest segment (the first and last segments extend beyond the
line's ends, so points before the start have s < 0 and points after the end s > length); d is its
offset along that segment's left normal, so :meth:`ReferenceLine.xy` inverts
:meth:`ReferenceLine.frenet` exactly. The heading theta(s) used for relative headings is linear
along each segment between vertex headings (the mean of the two segments meeting there), so it is
continuous; the curvature kappa(s) is its slope averaged over ``CURVATURE_WINDOW_M`` (the slope of
a sampled curve is a sequence of steps).

Reference: M. Werling et al., "Optimal trajectory generation for dynamic street scenarios in a
Frenet frame", ICRA 2010 (the road-aligned frame).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: kappa(s) is the heading's slope averaged over this length: a polyline's heading is piecewise
#: constant, so its raw slope is a sequence of spikes at the vertices.
CURVATURE_WINDOW_M = 10.0


@dataclass(frozen=True)
class ReferenceLine:
    """A polyline ``points`` (n, 2), n >= 2, in network coordinates."""
    points: np.ndarray
    s_vertex: np.ndarray = field(init=False, repr=False)      # arc length at each vertex
    vertex_heading: np.ndarray = field(init=False, repr=False)  # unwrapped heading at each vertex
    seg_dir: np.ndarray = field(init=False, repr=False)       # unit direction of each segment
    seg_len: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        steps = np.diff(pts, axis=0)
        lengths = np.hypot(steps[:, 0], steps[:, 1])
        keep = lengths > 1e-9                                   # repeated points carry no direction
        steps, lengths = steps[keep], lengths[keep]
        pts = np.vstack([pts[:1], pts[1:][keep]])
        if len(lengths) == 0:
            raise ValueError("a reference line needs two distinct points")
        heading = np.unwrap(np.arctan2(steps[:, 1], steps[:, 0]))
        at_vertex = np.concatenate([heading[:1], 0.5 * (heading[:-1] + heading[1:]), heading[-1:]])
        for name, value in (("points", pts), ("s_vertex", np.concatenate([[0.0], np.cumsum(lengths)])),
                            ("vertex_heading", at_vertex), ("seg_dir", steps / lengths[:, None]),
                            ("seg_len", lengths)):
            object.__setattr__(self, name, value)

    @property
    def length_m(self) -> float:
        """The line's arc length."""
        return float(self.s_vertex[-1])

    @property
    def straight(self) -> bool:
        """Whether the line is one straight segment."""
        return len(self.seg_len) == 1

    def frenet(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """(s, d) of points (arrays of any equal shape)."""
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(y_m, dtype=float)
        px, py = x.reshape(-1, 1), y.reshape(-1, 1)
        ax, ay = self.points[:-1, 0], self.points[:-1, 1]
        ux, uy = self.seg_dir[:, 0], self.seg_dir[:, 1]
        along = (px - ax) * ux + (py - ay) * uy                 # (points, segments)
        lo = np.where(np.arange(len(ux)) == 0, -np.inf, 0.0)    # the end segments extend
        hi = np.where(np.arange(len(ux)) == len(ux) - 1, np.inf, self.seg_len)
        t = np.clip(along, lo, hi)
        dist2 = (px - ax - t * ux) ** 2 + (py - ay - t * uy) ** 2
        j = np.argmin(dist2, axis=1)
        rows = np.arange(len(j))
        s = self.s_vertex[j] + t[rows, j]
        d = (py[:, 0] - ay[j]) * ux[j] - (px[:, 0] - ax[j]) * uy[j]
        return s.reshape(x.shape), d.reshape(x.shape)

    def _segment(self, s: np.ndarray) -> np.ndarray:
        """The segment index holding arc length s (the end segments beyond the ends)."""
        return np.clip(np.searchsorted(self.s_vertex, s, side="right") - 1, 0, len(self.seg_len) - 1)

    def xy(self, s_m, d_m) -> tuple[np.ndarray, np.ndarray]:
        """Network (x, y) of Frenet points (inverse of :meth:`frenet`)."""
        s = np.asarray(s_m, dtype=float)
        d = np.asarray(d_m, dtype=float)
        j = self._segment(s)
        ux, uy = self.seg_dir[j, 0], self.seg_dir[j, 1]
        t = s - self.s_vertex[j]
        return (self.points[j, 0] + t * ux - d * uy, self.points[j, 1] + t * uy + d * ux)

    def heading(self, s_m) -> np.ndarray:
        """theta(s): the line's heading (rad, mathematical, unwrapped along the line)."""
        return np.interp(np.asarray(s_m, dtype=float), self.s_vertex, self.vertex_heading)

    def curvature(self, s_m) -> np.ndarray:
        """kappa(s) (1/m, positive turning left): the heading's change across the window about s
        (within the line) over the window's length."""
        s = np.asarray(s_m, dtype=float)
        half = 0.5 * CURVATURE_WINDOW_M
        lo = np.clip(s - half, 0.0, self.length_m - CURVATURE_WINDOW_M)
        hi = np.minimum(lo + CURVATURE_WINDOW_M, self.length_m)
        lo = np.maximum(hi - CURVATURE_WINDOW_M, 0.0)
        return (self.heading(hi) - self.heading(lo)) / (hi - lo)
