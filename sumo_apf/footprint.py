"""Vehicle footprints as oriented rectangles: corners, overlap and distance, one against many.

A footprint is a :class:`Rect` (centre, mathematical heading, length along the heading, width);
its fields are floats for the ego and equal-shaped arrays for the others. Both tests work in the
first rectangle's body frame, where it is the axis-aligned box [-l/2, l/2] x [-w/2, w/2]:

- overlap: the separating axis theorem for oriented boxes (Gottschalk, Lin & Manocha, "OBBTree",
  SIGGRAPH 1996; Ericson, *Real-Time Collision Detection*, 2005, sec. 4.4.1): two rectangles are
  disjoint iff their projections on one of the four edge normals are disjoint.
- distance: two disjoint convex polygons are closest between a vertex of one and the boundary of
  the other, so it is the smallest point-to-box distance over the eight vertices, each taken in
  the other rectangle's frame (Ericson, sec. 5.1.3).

Touching rectangles count as overlapping (closed sets): ``distance == 0`` exactly where
``overlaps`` is true.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

# local corner coordinates in half lengths / half widths, counter-clockwise from the rear-right
# corner: rear-right, front-right, front-left, rear-left
_UNIT_X = np.array([-1.0, 1.0, 1.0, -1.0])
_UNIT_Y = np.array([-1.0, -1.0, 1.0, 1.0])


class Rect(NamedTuple):
    """Oriented rectangle(s): centre (m), mathematical heading (rad), size along / across it (m)."""
    x_m: float | np.ndarray
    y_m: float | np.ndarray
    yaw_rad: float | np.ndarray
    length_m: float | np.ndarray
    width_m: float | np.ndarray


def corners(x_m, y_m, yaw_rad, length_m, width_m) -> np.ndarray:
    """Corners of rectangles centred at (x, y) and heading ``yaw_rad``.

    Arguments broadcast together to a shape S; the result has shape S + (4, 2), corners
    counter-clockwise from the rear-right one, columns (x_m, y_m)."""
    x, y, yaw, length, width = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (x_m, y_m, yaw_rad, length_m, width_m)))
    c = np.cos(yaw)[..., None]
    s = np.sin(yaw)[..., None]
    lx = 0.5 * length[..., None] * _UNIT_X
    ly = 0.5 * width[..., None] * _UNIT_Y
    out = np.empty(x.shape + (4, 2))
    out[..., 0] = x[..., None] + c * lx - s * ly
    out[..., 1] = y[..., None] + s * lx + c * ly
    return out


def half_extents(yaw_rad, length_m, width_m) -> tuple[np.ndarray, np.ndarray]:
    """Half sizes (along X, along Y) of the axis-aligned box that bounds each oriented rectangle."""
    c = np.abs(np.cos(yaw_rad))
    s = np.abs(np.sin(yaw_rad))
    hl = 0.5 * np.asarray(length_m, dtype=float)
    hw = 0.5 * np.asarray(width_m, dtype=float)
    return c * hl + s * hw, s * hl + c * hw


class _Relative(NamedTuple):
    """The others as seen from ``a``'s body frame."""
    cx: np.ndarray      # b's centre in a's frame
    cy: np.ndarray
    c: np.ndarray       # cos / sin of b's heading relative to a's
    s: np.ndarray
    hl_a: float
    hw_a: float
    hl_b: np.ndarray
    hw_b: np.ndarray


def _relative(a: Rect, b: Rect) -> _Relative:
    ca, sa = math.cos(a.yaw_rad), math.sin(a.yaw_rad)
    dx = np.asarray(b.x_m, dtype=float) - a.x_m
    dy = np.asarray(b.y_m, dtype=float) - a.y_m
    rel = np.asarray(b.yaw_rad, dtype=float) - a.yaw_rad
    return _Relative(ca * dx + sa * dy, ca * dy - sa * dx, np.cos(rel), np.sin(rel),
                     0.5 * a.length_m, 0.5 * a.width_m,
                     0.5 * np.asarray(b.length_m, dtype=float), 0.5 * np.asarray(b.width_m, dtype=float))


def _overlaps(r: _Relative) -> np.ndarray:
    ac, as_ = np.abs(r.c), np.abs(r.s)
    sep = np.abs(r.cx) > r.hl_a + ac * r.hl_b + as_ * r.hw_b                 # a's x axis
    sep |= np.abs(r.cy) > r.hw_a + as_ * r.hl_b + ac * r.hw_b                # a's y axis
    sep |= np.abs(r.cx * r.c + r.cy * r.s) > r.hl_b + ac * r.hl_a + as_ * r.hw_a   # b's x axis
    sep |= np.abs(r.cy * r.c - r.cx * r.s) > r.hw_b + as_ * r.hl_a + ac * r.hw_a   # b's y axis
    return ~sep


def _vertices_to_box(cx, cy, c, s, hl_p, hw_p, hl_box, hw_box) -> np.ndarray:
    """Smallest distance from the 4 corners of rectangles p (centre (cx, cy), heading (c, s) and
    half sizes hl_p, hw_p in the box's frame) to the box [-hl_box, hl_box] x [-hw_box, hw_box]."""
    lx = np.multiply.outer(hl_p, _UNIT_X)
    ly = np.multiply.outer(hw_p, _UNIT_Y)
    c, s = c[..., None], s[..., None]
    ox = np.maximum(np.abs(cx[..., None] + c * lx - s * ly) - np.asarray(hl_box)[..., None], 0.0)
    oy = np.maximum(np.abs(cy[..., None] + s * lx + c * ly) - np.asarray(hw_box)[..., None], 0.0)
    return np.sqrt((ox * ox + oy * oy).min(axis=-1))


def overlaps(a: Rect, b: Rect) -> np.ndarray:
    """Whether the rectangle ``a`` (float fields) overlaps or touches each rectangle of ``b``."""
    return _overlaps(_relative(a, b))


def distance(a: Rect, b: Rect) -> np.ndarray:
    """Smallest distance (m) between rectangle ``a`` (float fields) and each rectangle of ``b``;
    0 where they touch or overlap."""
    r = _relative(a, b)
    d_b = _vertices_to_box(r.cx, r.cy, r.c, r.s, r.hl_b, r.hw_b, r.hl_a, r.hw_a)
    # a's centre and heading in b's frame: rotate -(cx, cy) by minus the relative heading
    ax = -(r.cx * r.c + r.cy * r.s)
    ay = r.cx * r.s - r.cy * r.c
    d_a = _vertices_to_box(ax, ay, r.c, -r.s, np.full_like(r.hl_b, r.hl_a),
                           np.full_like(r.hw_b, r.hw_a), r.hl_b, r.hw_b)
    return np.where(_overlaps(r), 0.0, np.minimum(d_a, d_b))
