"""A reference line (a polyline) and the Frenet coordinates along it: s the arc length, d the signed
lateral offset (positive to the left of the direction of travel). Pure geometry, vectorised.

Projection: a point goes to its nearest segment (the first and last segments extend beyond the
line's ends, so points before the start have s < 0 and points after the end s > length); d is its
offset along that segment's left normal, so :meth:`ReferenceLine.xy` inverts
:meth:`ReferenceLine.frenet` exactly. The heading theta(s) used for relative headings is the
segment's own heading, blended linearly into the next one's across each vertex, over
``HEADING_BLEND_M`` on either side (at most half of either segment), so it is continuous: on a
straight segment it is the segment's heading whatever its length, and on a densely sampled curve
(segments shorter than twice the blend) it runs linearly from one segment's middle to the next's.
The curvature kappa(s) is its slope averaged over ``CURVATURE_WINDOW_M`` (the slope of a sampled
curve is a sequence of steps): zero on a straight segment away from its vertices.

Long lines: beyond ``INDEX_MIN_SEGMENTS`` segments the projection looks only at the segments
near each point, found with a k-d tree of points sampled every ``INDEX_SAMPLE_M`` along the line
(scipy): with r0 the distance to the nearest sample, the nearest segment has a sample within
r0 + INDEX_SAMPLE_M / 2, so the answer is the exhaustive one.

Reference: M. Werling et al., "Optimal trajectory generation for dynamic street scenarios in a
Frenet frame", ICRA 2010 (the road-aligned frame).
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sumo_apf.jit import kernel
from sumo_apf.kernel_arrays import is_kernel_array, kernel_array

#: kappa(s) is the heading's slope averaged over this length: a polyline's heading is piecewise
#: constant, so its raw slope is a sequence of spikes at the vertices.
CURVATURE_WINDOW_M = 10.0
#: theta(s) turns from one segment's heading to the next's over this length on either side of
#: their vertex (module docstring)
HEADING_BLEND_M = 10.0
#: lines with more segments than this are projected through a k-d tree (module docstring)
INDEX_MIN_SEGMENTS = 64
INDEX_SAMPLE_M = 2.0


@dataclass(frozen=True)
class ReferenceLine:
    """A polyline ``points`` (n, 2), n >= 2, in network coordinates."""
    points: np.ndarray
    s_vertex: np.ndarray = field(init=False, repr=False)      # arc length at each vertex
    knot_s: np.ndarray = field(init=False, repr=False)  # theta(s) is linear between these
    knot_heading: np.ndarray = field(init=False, repr=False)  # unwrapped, at knot_s
    seg_dir: np.ndarray = field(init=False, repr=False)       # unit direction of each segment
    seg_len: np.ndarray = field(init=False, repr=False)
    _index: Any = field(init=False, repr=False, compare=False)  # (k-d tree, segment of each sample)
    _segments: np.ndarray = field(init=False, repr=False, compare=False)  # every segment's index
    # s_vertex, points and seg_dir as Python floats (one point's conversions)
    _s_list: list = field(init=False, repr=False, compare=False)
    _point_list: list = field(init=False, repr=False, compare=False)
    _dir_list: list = field(init=False, repr=False, compare=False)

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
        s_vertex = np.concatenate([[0.0], np.cumsum(lengths)])
        blend = np.minimum(HEADING_BLEND_M, 0.5 * np.minimum(lengths[:-1], lengths[1:]))
        blend = np.concatenate([[0.0], blend, [0.0]])             # none at the line's ends
        knot_s = np.column_stack([s_vertex[:-1] + blend[:-1], s_vertex[1:] - blend[1:]]).ravel()
        seg_dir = steps / lengths[:, None]
        for name, value in (("points", pts), ("s_vertex", s_vertex), ("knot_s", knot_s),
                            ("knot_heading", np.repeat(heading, 2)),
                            ("seg_dir", seg_dir),
                            ("seg_len", lengths), ("_index", None),
                            ("_segments", np.arange(len(lengths), dtype=np.int64)),
                            ("_s_list", s_vertex.tolist()), ("_point_list", pts.tolist()),
                            ("_dir_list", seg_dir.tolist())):
            object.__setattr__(self, name, value)
        if len(lengths) > INDEX_MIN_SEGMENTS:
            per_seg = np.ceil(lengths / INDEX_SAMPLE_M).astype(int) + 1
            seg = np.repeat(np.arange(len(lengths)), per_seg)
            frac = np.concatenate([np.linspace(0.0, 1.0, k) for k in per_seg])
            samples = pts[:-1][seg] + frac[:, None] * steps[seg]
            from scipy.spatial import cKDTree  # imported here: ~0.3 s, only long lines need it

            object.__setattr__(self, "_index", (cKDTree(samples), seg))

    @property
    def length_m(self) -> float:
        """The line's arc length."""
        return float(self.s_vertex[-1])

    @property
    def straight(self) -> bool:
        """Whether the line is one straight segment."""
        return len(self.seg_len) == 1

    def frenet(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """(s, d) of points (arrays of any equal shape; numbers for numbers)."""
        if is_kernel_array(x_m) and is_kernel_array(y_m):  # the loop's columns: as they are
            return _project(x_m, y_m, self.points, self.s_vertex, self.seg_dir, self.seg_len,
                            self._candidates(x_m, y_m))
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(y_m, dtype=float)
        px, py = kernel_array(x), kernel_array(y)
        s, d = _project(px, py, self.points, self.s_vertex, self.seg_dir, self.seg_len,
                        self._candidates(px, py))
        return s.reshape(x.shape)[()], d.reshape(x.shape)[()]

    def frenet_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        """(s, d) of one point (floats): :meth:`frenet`'s numbers without its arrays."""
        segments = self._segments if self._index is None else self._candidates(
            np.array([x_m]), np.array([y_m]))
        return _project_point(x_m, y_m, self.points, self.s_vertex, self.seg_dir, self.seg_len,
                              segments)

    def _candidates(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The segments that may be nearest to some point: all of them, or on a long line those
        the k-d tree finds near the points (module docstring)."""
        if self._index is None or x.size == 0:
            return self._segments
        tree, seg = self._index
        pts = np.column_stack([x, y])
        r0, _ = tree.query(pts)
        near = tree.query_ball_point(pts, r0 + 0.5 * INDEX_SAMPLE_M + 1e-9)
        return np.unique(seg[np.concatenate([np.asarray(n, dtype=np.int64) for n in near])])

    def _segment(self, s: np.ndarray) -> np.ndarray:
        """The segment index holding arc length s (the end segments beyond the ends)."""
        return np.clip(np.searchsorted(self.s_vertex, s, side="right") - 1, 0, len(self.seg_len) - 1)

    def xy(self, s_m, d_m) -> tuple[np.ndarray, np.ndarray]:
        """Network (x, y) of Frenet points (inverse of :meth:`frenet`)."""
        s = np.asarray(s_m, dtype=float)
        d = np.asarray(d_m, dtype=float)
        if self.straight:                                       # one segment: the same numbers,
            (ax, ay), (ux, uy) = self._point_list[0], self._dir_list[0]  # fewer array operations
            t = s - self._s_list[0]
            return ax + t * ux - d * uy, ay + t * uy + d * ux
        j = self._segment(s)
        ux, uy = self.seg_dir[j, 0], self.seg_dir[j, 1]
        t = s - self.s_vertex[j]
        return (self.points[j, 0] + t * ux - d * uy, self.points[j, 1] + t * uy + d * ux)

    def xy_point(self, s_m: float, d_m: float) -> tuple[float, float]:
        """:meth:`xy` of one Frenet point (floats)."""
        j = min(max(bisect.bisect_right(self._s_list, s_m) - 1, 0), len(self.seg_len) - 1)
        (ax, ay), (ux, uy) = self._point_list[j], self._dir_list[j]
        t = s_m - self._s_list[j]
        return ax + t * ux - d_m * uy, ay + t * uy + d_m * ux

    def heading(self, s_m) -> np.ndarray:
        """theta(s): the line's heading (rad, mathematical, unwrapped along the line)."""
        s = np.asarray(s_m, dtype=float)
        if self.straight:                                       # one heading (what interp gives)
            return np.full(s.shape, self.knot_heading[0])
        return np.interp(s, self.knot_s, self.knot_heading)

    def heading_at(self, s_m: float) -> float:
        """theta(s) of one arc length (a float): :meth:`heading`'s number."""
        if self.straight:
            return float(self.knot_heading[0])
        return float(np.interp(s_m, self.knot_s, self.knot_heading))

    def curvature(self, s_m) -> np.ndarray:
        """kappa(s) (1/m, positive turning left): the heading's change across the window about s
        (within the line) over the window's length."""
        s = np.asarray(s_m, dtype=float)
        half = 0.5 * CURVATURE_WINDOW_M
        lo = np.clip(s - half, 0.0, self.length_m - CURVATURE_WINDOW_M)
        hi = np.minimum(lo + CURVATURE_WINDOW_M, self.length_m)
        lo = np.maximum(hi - CURVATURE_WINDOW_M, 0.0)
        return (self.heading(hi) - self.heading(lo)) / (hi - lo)


@kernel("UniTuple(float64, 2)(float64, float64, float64[:, ::1], float64[::1], float64[:, ::1], "
        "float64[::1], int64[::1])")
def _project_point(x_m, y_m, points, s_vertex, seg_dir, seg_len, segments):
    """(s, d) of one point on its nearest segment among ``segments`` (the first of equals; the end
    segments extend beyond the line's ends; :class:`ReferenceLine`'s arrays); nan for nan."""
    last = seg_len.size - 1
    best = math.inf
    s = d = math.nan
    for j in segments:
        dx, dy = x_m - points[j, 0], y_m - points[j, 1]
        ux, uy = seg_dir[j, 0], seg_dir[j, 1]
        t = dx * ux + dy * uy
        if j > 0:
            t = max(t, 0.0)
        if j < last:
            t = min(t, seg_len[j])
        dist2 = (dx - t * ux) ** 2 + (dy - t * uy) ** 2
        if dist2 < best:
            best = dist2
            s = s_vertex[j] + t
            d = dy * ux - dx * uy
    return s, d


@kernel("UniTuple(float64[::1], 2)(float64[::1], float64[::1], float64[:, ::1], float64[::1], "
        "float64[:, ::1], float64[::1], int64[::1])")
def _project(x_m, y_m, points, s_vertex, seg_dir, seg_len, segments):
    """:func:`_project_point` of points (arrays of one shape)."""
    s = np.empty(x_m.size)
    d = np.empty(x_m.size)
    for i in range(x_m.size):
        s[i], d[i] = _project_point(x_m[i], y_m[i], points, s_vertex, seg_dir, seg_len, segments)
    return s, d
