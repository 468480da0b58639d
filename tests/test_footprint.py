"""Oriented-rectangle footprints (sumo_apf.footprint): corners, separating-axis overlap, distance."""
import math

import numpy as np
import pytest

from sumo_apf.footprint import Rect, corners, distance, half_extents, overlaps
from tests.compiled import assert_compiled_matches_python

SQRT2 = math.sqrt(2.0)


def _rects(*rows):
    """Rect of arrays from (x, y, yaw, length, width) rows."""
    return Rect(*(np.array(col, dtype=float) for col in zip(*rows)))


def test_corners_axis_aligned_and_rotated():
    # 4 x 2 box centred at (10, 5): counter-clockwise from the rear-right corner
    np.testing.assert_allclose(corners(10.0, 5.0, 0.0, 4.0, 2.0),
                               [[8, 4], [12, 4], [12, 6], [8, 6]])
    # the same box turned +90 deg about its centre at the origin: (x, y) -> (-y, x)
    np.testing.assert_allclose(corners(0.0, 0.0, math.pi / 2, 4.0, 2.0),
                               [[1, -2], [1, 2], [-1, 2], [-1, -2]], atol=1e-12)
    assert corners(np.zeros(3), 0.0, 0.0, 4.5, 1.8).shape == (3, 4, 2)


def test_half_extents_of_a_rotated_box():
    # 4 x 2 box at 90 deg: 1 along X, 2 along Y; at 45 deg both (2 + 1) / sqrt 2
    hx, hy = half_extents(np.array([math.pi / 2, math.pi / 4]), 4.0, 2.0)
    np.testing.assert_allclose(hx, [1.0, 3.0 / SQRT2])
    np.testing.assert_allclose(hy, [2.0, 3.0 / SQRT2])


def test_half_extents_of_one_box_are_the_arrays_numbers():
    # the floats' form is remembered per (yaw, length, width): each call its own box's numbers
    yaws = [0.0, 0.3, -1.2, 0.3, math.pi / 2]
    hx, hy = half_extents(np.array(yaws), 4.5, 1.8)
    for k, yaw in enumerate(yaws):
        np.testing.assert_allclose(half_extents(yaw, 4.5, 1.8), (hx[k], hy[k]), rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(half_extents(math.pi / 2, 4.0, 2.0), (1.0, 2.0), atol=1e-15)


def test_axis_aligned_distances_and_overlaps():
    ego = Rect(0.0, 0.0, 0.0, 4.5, 1.8)
    others = _rects(
        (10.0, 0.0, 0.0, 4.5, 1.8),    # straight ahead: 10 - 4.5 = 5.5 bumper to bumper
        (0.0, 3.0, 0.0, 4.5, 1.8),     # alongside: 3 - 1.8 = 1.2 side to side
        (6.5, 3.8, 0.0, 4.5, 1.8),     # diagonal: corners 2 apart in X and in Y -> 2 sqrt 2
        (4.0, 1.0, 0.0, 4.5, 1.8),     # overlapping
        (4.5, 0.0, 0.0, 4.5, 1.8),     # touching bumper to bumper
        (-20.0, -3.75, 0.0, 12.0, 2.5),  # a truck behind, other lane: dx 20 - 8.25, dy 3.75 - 2.15
    )
    np.testing.assert_allclose(distance(ego, others),
                               [5.5, 1.2, 2 * SQRT2, 0.0, 0.0, math.hypot(11.75, 1.6)])
    np.testing.assert_array_equal(overlaps(ego, others), [False, False, False, True, True, False])


def test_rotated_rectangles_where_bounding_boxes_mislead():
    ego = Rect(0.0, 0.0, 0.0, 2.0, 2.0)        # the square [-1, 1]^2
    diamond = math.pi / 4                      # a 2 x 2 square turned 45 deg: half-diagonal sqrt 2
    others = _rects(
        (3.0, 0.0, diamond, 2.0, 2.0),  # its left vertex at 3 - sqrt 2, ego's edge at 1
        (2.0, 2.0, diamond, 2.0, 2.0),  # ego corner (1, 1) to its edge x + y = 4 - sqrt 2:
                                        # (4 - sqrt 2 - 2) / sqrt 2 = sqrt 2 - 1; AABBs overlap
        (2.0, 0.0, diamond, 2.0, 2.0),  # vertex (2 - sqrt 2, 0) inside the ego
    )
    np.testing.assert_allclose(distance(ego, others), [2.0 - SQRT2, SQRT2 - 1.0, 0.0], atol=1e-12)
    np.testing.assert_array_equal(overlaps(ego, others), [False, False, True])


def test_crossing_rectangles_overlap_with_no_corner_inside_the_other():
    # a "+" of two 4 x 1 bars: no corner of either lies in the other, yet they overlap
    ego = Rect(0.0, 0.0, 0.0, 4.0, 1.0)
    cross = _rects((0.0, 0.0, math.pi / 2, 4.0, 1.0))
    assert overlaps(ego, cross)[0]
    assert distance(ego, cross)[0] == 0.0


def test_the_ego_rotated_too():
    # ego heading 90 deg (4 x 2: 2 along X, 4 along Y); a 2 x 2 box 5 m above: 5 - 2 - 1 = 2
    ego = Rect(1.0, 1.0, math.pi / 2, 4.0, 2.0)
    other = _rects((1.0, 6.0, 0.0, 2.0, 2.0), (3.5, 1.0, 0.0, 2.0, 2.0))
    np.testing.assert_allclose(distance(ego, other), [2.0, 0.5], atol=1e-12)


# an independent reference: segment-segment distances over the 16 edge pairs and containment


def _seg_point(p, a, b):
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(p - a - t * ab))


def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _segments_intersect(p1, p2, q1, q2):
    d1, d2 = _cross(q1, q2, p1), _cross(q1, q2, p2)
    d3, d4 = _cross(p1, p2, q1), _cross(p1, p2, q2)
    return d1 * d2 < 0 and d3 * d4 < 0


def _inside(p, poly):
    return all(_cross(poly[i], poly[(i + 1) % 4], p) >= 0 for i in range(4))


def _reference(pa, pb):
    """(overlap, distance) of two counter-clockwise quadrilaterals, by brute force."""
    if any(_inside(p, pb) for p in pa) or any(_inside(p, pa) for p in pb):
        return True, 0.0
    best = math.inf
    for i in range(4):
        a1, a2 = pa[i], pa[(i + 1) % 4]
        for j in range(4):
            b1, b2 = pb[j], pb[(j + 1) % 4]
            if _segments_intersect(a1, a2, b1, b2):
                return True, 0.0
            best = min(best, _seg_point(a1, b1, b2), _seg_point(a2, b1, b2),
                       _seg_point(b1, a1, a2), _seg_point(b2, a1, a2))
    return False, best


def test_random_rectangles_match_a_brute_force_reference():
    rng = np.random.default_rng(7)
    n = 400
    ego = Rect(1.0, -0.5, 0.3, 4.5, 1.8)
    others = Rect(rng.uniform(-8, 8, n), rng.uniform(-6, 6, n), rng.uniform(-math.pi, math.pi, n),
                  rng.uniform(0.5, 12.0, n), rng.uniform(0.5, 3.0, n))
    got_overlap = overlaps(ego, others)
    got_distance = distance(ego, others)
    pa = corners(*ego)
    pb = corners(*others)
    want = [_reference(pa, pb[i]) for i in range(n)]
    np.testing.assert_array_equal(got_overlap, [w[0] for w in want])
    np.testing.assert_allclose(got_distance, [w[1] for w in want], atol=1e-9)
    assert 50 < got_overlap.sum() < n - 50          # both cases well represented
    # symmetric: the distance from each other to the ego is the same
    back = [distance(Rect(*(float(f[i]) for f in others)), Rect(*(np.array([v]) for v in ego)))[0]
            for i in range(0, n, 20)]
    np.testing.assert_allclose(back, got_distance[::20], atol=1e-9)


def test_scalar_other_rectangle():
    d = distance(Rect(0.0, 0.0, 0.0, 4.5, 1.8), Rect(10.0, 0.0, 0.0, 4.5, 1.8))
    assert d.shape == () and d == pytest.approx(5.5)


def test_plain_tuples_in_rect_order_work_too():
    ego = (0.0, 0.0, 0.0, 4.5, 1.8)
    others = (np.array([10.0, 2.0]), np.array([0.0, 0.5]), np.zeros(2), np.full(2, 4.5),
              np.full(2, 1.8))
    np.testing.assert_allclose(distance(ego, others), [5.5, 0.0])
    np.testing.assert_array_equal(overlaps(ego, others), [False, True])


def test_swept_contact_catches_a_car_passed_through_in_one_step():
    from sumo_apf.footprint import swept_contact

    still = _rects((0.0, 0.0, 0.0, 4.5, 1.8), (0.0, 3.75, 0.0, 4.5, 1.8))  # own lane, next lane
    # the ego (4.5 m) from 10 m behind to 10 m past both in one step: neither end touches
    # (gap 10 - 4.5 = 5.5 m), the middle of the step overlaps the car in its lane only
    a0, a1 = (-10.0, 0.0, 0.0, 4.5, 1.8), (10.0, 0.0, 0.0, 4.5, 1.8)
    assert not overlaps(a0, still).any() and not overlaps(a1, still).any()
    assert swept_contact(a0, a1, still, still, 0.05).tolist() == [True, False]
    # stopping 0.1 m short of it (rear of the other at -2.25, front of the ego at x + 2.25)
    short = (-4.6, 0.0, 0.0, 4.5, 1.8)
    assert swept_contact(a0, short, still, still, 0.05).tolist() == [False, False]
    # both moving at the same speed, 6 m apart: never closer, never touching
    moved = _rects((20.0, 0.0, 0.0, 4.5, 1.8), (20.0, 3.75, 0.0, 4.5, 1.8))
    ahead0 = (-6.0, 0.0, 0.0, 4.5, 1.8)
    ahead1 = (14.0, 0.0, 0.0, 4.5, 1.8)
    assert swept_contact(ahead0, ahead1, still, moved, 0.05).tolist() == [False, False]
    # head-on: the other comes the opposite way; ends 20 m apart -> 12 m apart: no contact;
    # -10 -> 10 against 10 -> -10: they meet mid-step
    oncoming0 = _rects((10.0, 0.0, math.pi, 4.5, 1.8))
    assert swept_contact((-10.0, 0.0, 0.0, 4.5, 1.8), (-6.0, 0.0, 0.0, 4.5, 1.8), oncoming0,
                         _rects((6.0, 0.0, math.pi, 4.5, 1.8)), 0.05).tolist() == [False]
    assert swept_contact((-10.0, 0.0, 0.0, 4.5, 1.8), (10.0, 0.0, 0.0, 4.5, 1.8), oncoming0,
                         _rects((-10.0, 0.0, math.pi, 4.5, 1.8)), 0.05).tolist() == [True]


def test_swept_contact_catches_a_corner_clipped_while_turning():
    from sumo_apf.footprint import swept_contact

    # the ego (4.5 x 1.8) turns 90 deg about its centre in one step under a car whose lower
    # side is at y = 2.3: the ego reaches up to 0.9 m at 0 deg and 2.25 m at 90 deg, but
    # hypot(2.25, 0.9) = 2.42 m at 68 deg (its corner) in between
    other = _rects((0.0, 2.3 + 0.9, 0.0, 4.5, 1.8))
    a0, a1 = (0.0, 0.0, 0.0, 4.5, 1.8), (0.0, 0.0, math.pi / 2, 4.5, 1.8)
    assert not overlaps(a0, other).any() and not overlaps(a1, other).any()
    assert swept_contact(a0, a1, other, other, 0.05).tolist() == [True]
    higher = _rects((0.0, 2.45 + 0.9, 0.0, 4.5, 1.8))  # above 2.42 m: never touched
    assert swept_contact(a0, a1, higher, higher, 0.05).tolist() == [False]


# the compiled kernels against their plain-Python functions


def _random_rects(rng, n):
    return (rng.uniform(-8, 8, n), rng.uniform(-6, 6, n), rng.uniform(-math.pi, math.pi, n),
            rng.uniform(0.5, 12.0, n), rng.uniform(0.5, 3.0, n))


def test_geometry_kernels_match_plain_python():
    from sumo_apf import footprint as fp

    rng = np.random.default_rng(11)
    others = _random_rects(rng, 200)
    ego = (1.0, -0.5, 0.3, 4.5, 1.8)
    hx, _ = assert_compiled_matches_python(fp._half_extents_of, *others[2:])
    assert hx.shape == (200,) and (hx > 0.0).all()
    assert_compiled_matches_python(fp.box_half_extents, -2.1, 4.5, 1.8)
    hit = assert_compiled_matches_python(fp._overlaps_of, *ego, *others)
    gap = assert_compiled_matches_python(fp._distances, *ego, *others)
    assert 20 < hit.sum() < 180 and ((gap == 0.0) == hit).all()
    for j in range(0, 200, 25):
        pair = (*ego, *(float(f[j]) for f in others))
        assert_compiled_matches_python(fp._corners_in_frames, *pair, np.empty((2, 10)))
        out = np.empty((2, 10))
        fp._corners_in_frames(*pair, out)
        assert assert_compiled_matches_python(fp._overlaps, out) == hit[j]
        assert assert_compiled_matches_python(fp._gap, out) == pytest.approx(gap[j], abs=1e-12)
    for dyaw in (-7.0, -math.pi, 0.0, 3.0, 6.5):
        assert abs(assert_compiled_matches_python(fp._turn, dyaw)) <= math.pi
    x, y, yaw = assert_compiled_matches_python(fp._interpolate, 0.0, 1.0, 3.0, 2.0, 3.0, -3.0, 0.25)
    assert (x, y) == pytest.approx((0.5, 1.5)) and yaw == pytest.approx(3.0 + 0.25 * (2 * math.pi - 6.0))


def test_swept_contact_kernel_matches_plain_python():
    from sumo_apf import footprint as fp

    rng = np.random.default_rng(5)
    n = 60
    b0 = _random_rects(rng, n)
    b1 = (b0[0] + rng.uniform(-3, 3, n), b0[1] + rng.uniform(-1, 1, n), b0[2] + rng.uniform(-0.5, 0.5, n))
    a0, a1 = (-6.0, 0.0, 0.1, 4.5, 1.8), (6.0, 0.5, -0.2)
    hit = assert_compiled_matches_python(fp._swept_contact, *a0, *a1, *b0, *b1, 0.05)
    ends = fp.overlaps(a0, b0) | fp.overlaps((*a1, 4.5, 1.8), (*b1, *b0[3:]))
    assert (hit >= ends).all() and hit.sum() > ends.sum()  # contact between the ends found too
