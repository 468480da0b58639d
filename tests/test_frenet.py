"""The reference line's Frenet coordinates, the road frame and the curve speed limit, against
hand-computed values on a straight line and a circular arc."""
import math

import numpy as np
import pytest

from sumo_apf.frenet import ReferenceLine
from sumo_apf.network import load_network
from sumo_apf.params import CurveParams
from sumo_apf.planner.curve_speed import curve_speed_limit_mps
from sumo_apf.planner.plan import LK, Plan
from sumo_apf.road_frame import RoadFrame
from sumo_apf.snapshot import Road
from sumo_apf.vehicle.state import EgoState
from tests.compiled import assert_compiled_matches_python

R_M = 300.0


def arc(radius_m=R_M, angle_rad=math.pi / 2, step_m=1.0) -> ReferenceLine:
    """A left arc from (0, 0) heading +X, centre (0, R)."""
    n = int(math.ceil(angle_rad * radius_m / step_m))
    a = np.linspace(0.0, angle_rad, n + 1)
    return ReferenceLine(np.column_stack([radius_m * np.sin(a), radius_m * (1.0 - np.cos(a))]))


def test_straight_line_is_a_shifted_frame():
    line = ReferenceLine(np.array([[10.0, -2.0], [110.0, -2.0]]))
    s, d = line.frenet(np.array([10.0, 60.0, 130.0, 0.0]), np.array([-2.0, 1.0, -5.0, -2.0]))
    np.testing.assert_allclose(s, [0.0, 50.0, 120.0, -10.0])  # beyond both ends too
    np.testing.assert_allclose(d, [0.0, 3.0, -3.0, 0.0])
    assert line.straight and line.curvature(50.0) == 0.0


def test_straight_line_shortcut_agrees_with_the_segment_search():
    # one segment takes the shortcut; the same line through collinear vertices takes the search
    one = ReferenceLine(np.array([[0.0, 0.0], [300.0, 40.0]]))
    split = ReferenceLine(np.array([[0.0, 0.0], [75.0, 10.0], [150.0, 20.0], [300.0, 40.0]]))
    assert one.straight and not split.straight
    x, y = np.array([-20.0, 0.0, 80.0, 151.0, 320.0]), np.array([3.0, 0.0, -4.0, 25.0, 40.0])
    for a, b in zip(one.frenet(x, y), split.frenet(x, y)):
        np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-9)
    s, d = one.frenet(30.0, 4.0)
    assert np.shape(s) == () and float(s) == pytest.approx(30.0 * 300.0 / math.hypot(300.0, 40.0)
                                                          + 4.0 * 40.0 / math.hypot(300.0, 40.0))
    s_back, d_back = np.array([-20.0, 0.0, 100.0, 310.0]), np.array([2.0, 0.0, -3.5, 1.0])
    for a, b in zip(one.xy(s_back, d_back), split.xy(s_back, d_back)):   # the inverse, both ways
        np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-9)
    np.testing.assert_array_equal(one.heading(s_back), np.full(4, math.atan2(40.0, 300.0)))
    assert np.shape(one.heading(30.0)) == () and np.shape(one.xy(30.0, 1.0)[0]) == ()


def test_arc_coordinates_and_inverse():
    line = arc()
    theta = 0.4  # a point at angle theta along the arc, d to the left (towards the centre)
    for d in (-3.0, 0.0, 2.5):
        x, y = (R_M - d) * math.sin(theta), R_M - (R_M - d) * math.cos(theta)
        s, dd = line.frenet(x, y)
        assert float(s) == pytest.approx(R_M * theta, abs=0.01)  # chord error of 1 m segments
        assert float(dd) == pytest.approx(d, abs=0.01)
        xb, yb = line.xy(s, dd)
        assert (float(xb), float(yb)) == pytest.approx((x, y), abs=1e-9)
    assert float(line.heading(R_M * theta)) == pytest.approx(theta, abs=1e-3)
    assert float(line.curvature(R_M * theta)) == pytest.approx(1.0 / R_M, rel=1e-3)


def test_curve_speed_limit():
    line = arc()
    p = CurveParams(ay_comfort_mps2=2.0, decel_mps2=1.0)
    on_arc = curve_speed_limit_mps(line, 100.0, 40.0, p)
    assert on_arc == pytest.approx(math.sqrt(2.0 * R_M), rel=1e-3)  # v_c = sqrt(a_y R) = 24.5 m/s
    # 100 m before a curve: v^2 = v_c^2 + 2 b d
    straight_then_arc = ReferenceLine(np.vstack([[[-100.0, 0.0]], line.points]))
    before = curve_speed_limit_mps(straight_then_arc, 0.0, 40.0, p)
    assert before == pytest.approx(math.sqrt(2.0 * R_M + 2.0 * 1.0 * 100.0), rel=0.01)
    assert curve_speed_limit_mps(line, 100.0, 40.0, CurveParams(ay_comfort_mps2=0.0)) == math.inf


def test_bundled_road_frame_is_the_network_frame():
    net = load_network()
    frame = RoadFrame(net.line, net.road)
    rng = np.random.default_rng(1)
    x, y, yaw = rng.uniform(0, 3000, 50), rng.uniform(-3.75, 3.75, 50), rng.uniform(-0.3, 0.3, 50)
    rx, ry, ryaw = frame.points(x, y, yaw)
    np.testing.assert_array_equal(rx, x)
    np.testing.assert_allclose(ry, y, atol=1e-12)
    np.testing.assert_array_equal(ryaw, yaw)
    s, d = frame.s_d(x, y)
    np.testing.assert_allclose(d, y + 1.875, atol=1e-12)  # from lane 0's centre


def test_tracking_frame_bends_the_plan_with_the_road():
    line = arc()
    frame = RoadFrame(line, Road(y_right_m=-3.5, lane_width_m=3.5, n_lanes=2))
    y0 = frame.y0_m
    ego = EgoState(x_m=100.0, y_m=y0, yaw_rad=0.0, vx_mps=20.0)  # on lane 0's centre, along it
    k = np.arange(21)
    plan = Plan(x_m=100.0 + k, y_m=np.full(21, y0), yaw_rad=np.zeros(21), target_speed_mps=20.0,
                mode=LK, target_lane=0)
    ego_l, plan_l = frame.for_tracking(ego, plan)
    assert (ego_l.x_m, ego_l.y_m, ego_l.yaw_rad) == pytest.approx((100.0, y0, 0.0), abs=1e-3)
    # along a circle: lateral offset from the tangent ~ s^2 / 2R, heading s / R
    np.testing.assert_allclose(plan_l.y_m - y0, k ** 2 / (2 * R_M), atol=2e-3)
    np.testing.assert_allclose(plan_l.yaw_rad, k / R_M, atol=2e-3)


def test_tables_along_the_road():
    """A trajectory row on the arc, 1 m left of lane 0's centre at s = 90 m, heading along the road
    plus 2 degrees, its plan two points further on: along the road they read as such."""
    line = arc()
    frame = RoadFrame(line, Road(y_right_m=-3.5, lane_width_m=3.5, n_lanes=2))
    x, y = line.xy(np.array([90.0, 95.0, 100.0]), np.array([1.0, 1.0, 1.5]))
    yaw = math.degrees(90.0 / R_M) + 2.0
    row = {"s_m": [90.0], "d_m": [1.0], "x_m": [x[0]], "y_m": [y[0]], "yaw_deg": [yaw],
           "ref_x_m": [x[1]], "ref_y_m": [y[1]],
           "plan_x_m": [" ".join(f"{v:.3f}" for v in x)], "plan_y_m": [" ".join(f"{v:.3f}" for v in y)]}
    along = frame.along_road(row)
    y0 = frame.y0_m
    assert (along["x_m"][0], along["y_m"][0]) == pytest.approx((90.0, 1.0 + y0))
    assert along["yaw_deg"][0] == pytest.approx(2.0, abs=0.2)  # heading interpolated at s
    assert (along["ref_x_m"][0], along["ref_y_m"][0]) == pytest.approx((95.0, 1.0 + y0), abs=1e-9)
    assert [float(v) for v in along["plan_x_m"][0].split()] == pytest.approx([90, 95, 100], abs=2e-3)
    assert [float(v) for v in along["plan_y_m"][0].split()] == pytest.approx(
        [1.0 + y0, 1.0 + y0, 1.5 + y0], abs=2e-3)


def test_long_lines_project_through_the_index_as_exhaustively(monkeypatch):
    import sumo_apf.frenet as frenet

    a = np.linspace(0.0, 3.0, 3001)  # an S of 3000 segments, 6 km long
    pts = np.column_stack([1000.0 * np.sin(2.0 * a), 2000.0 * a])
    indexed = ReferenceLine(pts)
    monkeypatch.setattr(frenet, "INDEX_MIN_SEGMENTS", 10 ** 9)
    exhaustive = ReferenceLine(pts)
    assert indexed._index is not None and exhaustive._index is None
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-1200.0, 1200.0, 400), rng.uniform(-300.0, 6300.0, 400)  # ends included
    for got, want in zip(indexed.frenet(x, y), exhaustive.frenet(x, y)):
        np.testing.assert_array_equal(got, want)


def test_projection_kernel_matches_plain_python():
    from sumo_apf.frenet import _project

    line = arc(step_m=7.0)
    rng = np.random.default_rng(4)
    x, y = rng.uniform(-50.0, 350.0, 300), rng.uniform(-50.0, 350.0, 300)
    x[0] = np.nan
    segments = np.arange(len(line.seg_len), dtype=np.int64)
    s, d = assert_compiled_matches_python(_project, x, y, line.points, line.s_vertex, line.seg_dir,
                                          line.seg_len, segments)
    assert np.isnan(s[0]) and np.isnan(d[0])
    # the offset is at most the distance to the nearest point of the line (a vertex bounds it)
    to_vertex = np.hypot(x[1:, None] - line.points[:, 0], y[1:, None] - line.points[:, 1])
    assert (np.abs(d[1:]) <= to_vertex.min(axis=1) + 1e-9).all()
    assert (np.abs(d[1:]) < to_vertex.min(axis=1) - 1.0).any()


def test_one_point_conversions_give_the_arrays_numbers():
    """frenet_point / heading_at / xy_point and RoadFrame.point / to_network_point: the same
    floats as the array methods, on a curve, before its start and after its end."""
    from sumo_apf.frenet import _project_point

    line = arc(step_m=7.0)
    frame = RoadFrame(line, Road(n_lanes=3, lane_width_m=3.5))
    rng = np.random.default_rng(5)
    x, y, yaw = rng.uniform(-50.0, 350.0, 40), rng.uniform(-50.0, 350.0, 40), rng.uniform(-3, 3, 40)
    s, d = line.frenet(x, y)
    rx, ry, ryaw = frame.points(x, y, yaw)
    for k in range(x.size):
        assert line.frenet_point(float(x[k]), float(y[k])) == (s[k], d[k])
        assert line.heading_at(float(s[k])) == line.heading(s[k])
        assert line.xy_point(float(s[k]), float(d[k])) == tuple(line.xy(s[k], d[k]))
        assert frame.point(float(x[k]), float(y[k]), float(yaw[k])) == (rx[k], ry[k], ryaw[k])
        assert frame.to_network_point(float(rx[k]), float(ry[k])) \
            == tuple(frame.to_network(rx[k], ry[k])[:2])
    segments = np.arange(len(line.seg_len), dtype=np.int64)
    for px, py in ((30.0, 4.0), (np.nan, 1.0), (-20.0, 5.0)):
        assert_compiled_matches_python(_project_point, px, py, line.points, line.s_vertex,
                                       line.seg_dir, line.seg_len, segments)
