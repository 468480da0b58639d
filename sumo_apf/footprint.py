"""Vehicle footprints as oriented rectangles: corners, overlap and distance, one against many.

A footprint is a :class:`Rect` or any 5-tuple in its order (centre x, y, mathematical heading,
length along the heading, width); its fields are floats for the ego and equal-shaped arrays for
the others. Both tests take the
others' corners into the ego's body frame and the ego's corners into each other's, where the
rectangle tested against is the axis-aligned box [-l/2, l/2] x [-w/2, w/2]:

- overlap: the separating axis theorem (Gottschalk, Lin & Manocha, "OBBTree", SIGGRAPH 1996;
  Ericson, *Real-Time Collision Detection*, 2005, ch. 4.4): two rectangles are disjoint iff their
  projections on one of the four edge normals (the axes of the two frames) are disjoint.
- distance: two disjoint convex polygons are closest between a vertex of one and the boundary of
  the other, so it is the smallest point-to-box distance over the eight corners (Ericson, ch. 5.1).

Touching rectangles count as overlapping (closed sets): ``distance == 0`` exactly where
``overlaps`` is true.

Between two steps (:func:`swept_contact`) both rectangles move along straight lines with linearly
turning headings; the motion is sampled so that no point of one moves more than a resolution
relative to the other between samples, so contact the steps themselves would miss (a car passed
through in one step: "tunnelling") is caught wherever the footprints overlap by more than about
that resolution.

The tests run in numba kernels (:mod:`sumo_apf.jit`), one rectangle against many: the public
functions broadcast the fields to arrays and call them.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sumo_apf.jit import kernel
from sumo_apf.kernel_arrays import is_kernel_array, kernel_array
from sumo_apf.params import VehicleParams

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


def ego_footprint(x_m, y_m, yaw_rad, vehicle: VehicleParams) -> Rect:
    """The ego's footprint(s) from its centre of gravity (x, y; floats or arrays): the rectangle's
    centre lies ``vehicle.centre_ahead_of_cg_m`` ahead of the CG along the heading."""
    ahead = vehicle.centre_ahead_of_cg_m
    if isinstance(yaw_rad, float):  # one footprint: math's cos/sin (the loop's hot path)
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    else:
        c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return Rect(x_m + ahead * c, y_m + ahead * s, yaw_rad, vehicle.length_m, vehicle.width_m)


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


def _columns(fields: tuple) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """Fields of rectangles broadcast together: their common shape and the fields as
    C-contiguous float arrays of one dimension (what the kernels take)."""
    size = np.size(fields[0])
    for v in fields:
        if not (is_kernel_array(v) and v.size == size):
            break
    else:  # the loop's columns: as they are
        return (size,), list(fields)
    arrays = [np.asarray(v, dtype=float) for v in fields]
    shape = max(arrays, key=np.ndim).shape
    if any(a.shape != shape and a.ndim for a in arrays):  # else only numbers to repeat
        arrays = list(np.broadcast_arrays(*arrays))
        shape = arrays[0].shape
    size = math.prod(shape)
    return shape, [kernel_array(a) if a.ndim else np.full(size, a) for a in arrays]


def _floats(rect: tuple) -> list[float]:
    """One rectangle's fields as floats (what the kernels take)."""
    return [float(v) for v in rect]


def half_extents(yaw_rad, length_m, width_m) -> tuple:
    """Half sizes (along X, along Y) of the axis-aligned box that bounds each oriented rectangle:
    floats for one rectangle given by numbers, else arrays of the arguments' broadcast shape."""
    if type(yaw_rad) is float and type(length_m) is float and type(width_m) is float:
        return box_half_extents(yaw_rad, length_m, width_m)  # the ego's: the hot path
    shape, cols = _columns((yaw_rad, length_m, width_m))
    if not shape:
        return box_half_extents(*(float(c[0]) for c in cols))
    hx, hy = _half_extents_of(*cols)
    return (hx, hy) if len(shape) == 1 else (hx.reshape(shape), hy.reshape(shape))


@kernel("UniTuple(float64, 2)(float64, float64, float64)")
def box_half_extents(yaw_rad, length_m, width_m):
    """:func:`half_extents` of one rectangle (the kernel other kernels call)."""
    c = abs(math.cos(yaw_rad))
    s = abs(math.sin(yaw_rad))
    hl = 0.5 * length_m
    hw = 0.5 * width_m
    return c * hl + s * hw, s * hl + c * hw


@kernel("UniTuple(float64[::1], 2)(float64[::1], float64[::1], float64[::1])")
def _half_extents_of(yaw_rad, length_m, width_m):
    """:func:`half_extents` of rectangles (arrays of one shape)."""
    hx = np.empty(yaw_rad.size)
    hy = np.empty(yaw_rad.size)
    for i in range(yaw_rad.size):
        hx[i], hy[i] = box_half_extents(yaw_rad[i], length_m[i], width_m[i])
    return hx, hy


@kernel("void(float64, float64, float64, float64, float64, float64, float64, float64, float64, "
        "float64, float64[:, ::1])")
def _corners_in_frames(a_x, a_y, a_yaw, a_length, a_width, b_x, b_y, b_yaw, b_length, b_width,
                       out):
    """b's corners in a's body frame (``out[0]``) and a's corners in b's (``out[1]``): each row
    the four corners' X, their Y, then the half sizes of the box the set is tested against."""
    ca, sa = math.cos(a_yaw), math.sin(a_yaw)
    dx, dy = b_x - a_x, b_y - a_y
    cx = ca * dx + sa * dy                                  # b's centre in a's frame
    cy = ca * dy - sa * dx
    rel = b_yaw - a_yaw
    c, s = math.cos(rel), math.sin(rel)                     # b's heading in a's frame
    # per set: centre (a's centre in b's frame is -(cx, cy) rotated by minus the heading), sine
    # of its heading in the frame, the points' half sizes, the box's
    sets = ((cx, cy, s, b_length, b_width, a_length, a_width),
            (-(cx * c + cy * s), cx * s - cy * c, -s, a_length, a_width, b_length, b_width))
    for k in range(2):
        centre_x, centre_y, sin, length, width, box_length, box_width = sets[k]
        for i in range(4):
            lx = 0.5 * length * _UNIT_X[i]
            ly = 0.5 * width * _UNIT_Y[i]
            out[k, i] = centre_x + c * lx - sin * ly
            out[k, 4 + i] = centre_y + sin * lx + c * ly
        out[k, 8] = 0.5 * box_length
        out[k, 9] = 0.5 * box_width


@kernel("boolean(float64[:, ::1])")
def _overlaps(frames):
    """Separating axis test on the four edge normals: each point set of
    :func:`_corners_in_frames` against its box's axes."""
    for k in range(2):
        x, y = frames[k, 0:4], frames[k, 4:8]
        box_x, box_y = frames[k, 8], frames[k, 9]
        if x.min() > box_x or x.max() < -box_x or y.min() > box_y or y.max() < -box_y:
            return False
    return True


@kernel("float64(float64[:, ::1])")
def _gap(frames):
    """The distance of :func:`_corners_in_frames`' two rectangles: 0 where they overlap, else
    the smallest corner-to-box distance (the excess of |coordinate| over the box half size)."""
    if _overlaps(frames):
        return 0.0
    d2 = math.inf
    for k in range(2):
        for i in range(4):
            ex = max(abs(frames[k, i]) - frames[k, 8], 0.0)
            ey = max(abs(frames[k, 4 + i]) - frames[k, 9], 0.0)
            d2 = min(d2, ex * ex + ey * ey)
    return math.sqrt(d2)


_ONE_AGAINST_MANY = ("(float64, float64, float64, float64, float64, float64[::1], float64[::1], "
                     "float64[::1], float64[::1], float64[::1])")


@kernel("boolean[::1]" + _ONE_AGAINST_MANY)
def _overlaps_of(a_x, a_y, a_yaw, a_length, a_width, x, y, yaw, length, width):
    """:func:`overlaps` of one rectangle (floats) and rectangles (arrays of one shape)."""
    frames = np.empty((2, 10))
    hit = np.empty(x.size, dtype=np.bool_)
    for j in range(x.size):
        _corners_in_frames(a_x, a_y, a_yaw, a_length, a_width, x[j], y[j], yaw[j], length[j],
                           width[j], frames)
        hit[j] = _overlaps(frames)
    return hit


@kernel("float64[::1]" + _ONE_AGAINST_MANY)
def _distances(a_x, a_y, a_yaw, a_length, a_width, x, y, yaw, length, width):
    """:func:`distance` of one rectangle (floats) and rectangles (arrays of one shape)."""
    frames = np.empty((2, 10))
    gap = np.empty(x.size)
    for j in range(x.size):
        _corners_in_frames(a_x, a_y, a_yaw, a_length, a_width, x[j], y[j], yaw[j], length[j],
                           width[j], frames)
        gap[j] = _gap(frames)
    return gap


def overlaps(a: Rect | tuple, b: Rect | tuple) -> np.ndarray:
    """Whether the rectangle ``a`` (float fields) overlaps or touches each rectangle of ``b``."""
    shape, cols = _columns(b)
    return _overlaps_of(*_floats(a), *cols).reshape(shape)


def distance(a: Rect | tuple, b: Rect | tuple) -> np.ndarray:
    """Smallest distance (m) between rectangle ``a`` (float fields) and each rectangle of ``b``;
    0 exactly where they touch or overlap (so ``distance(a, b) == 0`` is :func:`overlaps`)."""
    shape, cols = _columns(b)
    return _distances(*_floats(a), *cols).reshape(shape)


@kernel("float64(float64)")
def _turn(dyaw_rad):
    """A heading change the short way round, in [-pi, pi)."""
    return (dyaw_rad + math.pi) % (2.0 * math.pi) - math.pi


@kernel("UniTuple(float64, 3)(float64, float64, float64, float64, float64, float64, float64)")
def _interpolate(x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, f):
    """The pose a fraction ``f`` of the way from pose 0 to pose 1 (heading the short way)."""
    return (x0_m + f * (x1_m - x0_m), y0_m + f * (y1_m - y0_m),
            yaw0_rad + f * _turn(yaw1_rad - yaw0_rad))


@kernel("boolean[::1](float64, float64, float64, float64, float64, float64, float64, float64, "
        "float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], "
        "float64[::1], float64[::1], float64)")
def _swept_contact(a_x0, a_y0, a_yaw0, a_length, a_width, a_x1, a_y1, a_yaw1,
                   x0, y0, yaw0, length, width, x1, y1, yaw1, resolution_m):
    """:func:`swept_contact` of one rectangle (floats: its first pose and size, its last pose)
    and rectangles (arrays of one shape: first poses, sizes, last poses)."""
    frames = np.empty((2, 10))
    hit = np.zeros(x0.size, dtype=np.bool_)
    near = np.zeros(x0.size, dtype=np.bool_)
    ra = 0.5 * math.hypot(a_length, a_width)
    turn_a = abs(_turn(a_yaw1 - a_yaw0)) * ra
    motion = 0.0  # the largest relative motion of a candidate
    for j in range(x0.size):
        _corners_in_frames(a_x0, a_y0, a_yaw0, a_length, a_width, x0[j], y0[j], yaw0[j],
                           length[j], width[j], frames)
        if _overlaps(frames):
            hit[j] = True
            continue
        _corners_in_frames(a_x1, a_y1, a_yaw1, a_length, a_width, x1[j], y1[j], yaw1[j],
                           length[j], width[j], frames)
        if _overlaps(frames):
            hit[j] = True
            continue
        # a candidate: the boxes bounding each one's whole motion (its centre's path widened by
        # its half-diagonal, which bounds it at any heading) overlap
        rb = 0.5 * math.hypot(length[j], width[j])
        if (min(x0[j], x1[j]) - rb <= max(a_x0, a_x1) + ra
                and max(x0[j], x1[j]) + rb >= min(a_x0, a_x1) - ra
                and min(y0[j], y1[j]) - rb <= max(a_y0, a_y1) + ra
                and max(y0[j], y1[j]) + rb >= min(a_y0, a_y1) - ra):
            near[j] = True
            rel = math.hypot((a_x1 - a_x0) - (x1[j] - x0[j]), (a_y1 - a_y0) - (y1[j] - y0[j]))
            motion = max(motion, rel + turn_a + abs(_turn(yaw1[j] - yaw0[j])) * rb)
    n = int(math.ceil(motion / resolution_m))  # samples, one count for every candidate
    for j in range(x0.size):
        if not near[j]:
            continue
        for k in range(1, n):
            f = k / n
            ax, ay, ayaw = _interpolate(a_x0, a_y0, a_yaw0, a_x1, a_y1, a_yaw1, f)
            bx, by, byaw = _interpolate(x0[j], y0[j], yaw0[j], x1[j], y1[j], yaw1[j], f)
            _corners_in_frames(ax, ay, ayaw, a_length, a_width, bx, by, byaw, length[j],
                               width[j], frames)
            if _overlaps(frames):
                hit[j] = True
                break
    return hit


def swept_contact(a0: tuple, a1: tuple, b0: tuple, b1: tuple, resolution_m: float) -> np.ndarray:
    """Whether rectangle ``a`` moving from ``a0`` to ``a1`` (float fields) and each rectangle of
    ``b`` moving from ``b0`` to ``b1`` (array fields, same sizes at both ends) touch at a sample of
    the step, both ends included; samples spaced by at most ``resolution_m`` of relative motion
    (centre displacement plus heading change times half-diagonal)."""
    shape, cols = _columns(tuple(b0) + tuple(b1[:3]))
    return _swept_contact(*_floats(a0), *_floats(a1[:3]), *cols, float(resolution_m)).reshape(shape)
