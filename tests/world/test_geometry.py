"""The geometry core against analytic answers and brute force."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from feeler.errors import ParameterError
from feeler.world import geometry as g

UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def test_as_points_accepts_one_or_many_and_refuses_other_shapes():
    p, single = g.as_points([1.0, 2.0])
    assert single and p.shape == (1, 2)
    p, single = g.as_points(np.zeros((4, 2)))
    assert not single and p.shape == (4, 2)
    with pytest.raises(ParameterError, match=r"xy must have shape \(n, 2\) or \(2,\), got \(3,\)"):
        g.as_points([1.0, 2.0, 3.0])


def test_point_segment_distance_interior_end_and_degenerate():
    a = np.array([[0.0, 0.0], [5.0, 5.0]])
    b = np.array([[2.0, 0.0], [5.0, 5.0]])  # a segment along x, and a point
    p = np.array([[1.0, 3.0], [5.0, 4.0], [-3.0, 4.0]])
    d = g.point_segment_distance(p, a, b)
    assert d.shape == (3, 2)
    np.testing.assert_allclose(d[:, 0], [3.0, np.hypot(3.0, 4.0), 5.0])
    np.testing.assert_allclose(d[:, 1], [np.hypot(4, 2), 1.0, np.hypot(8, 1)])


def test_ray_hits_nearest_segment_ignores_behind_parallel_and_out_of_range():
    a, b = g.polygon_edges(UNIT_SQUARE)
    origins = np.array([[0.25, 0.5], [0.25, 0.5], [0.5, 0.5], [2.0, 0.5], [0.5, 0.0]])
    angles = np.array([0.0, np.pi, np.pi / 4, 0.0, 0.0])
    d = g.ray_segment_distance(origins, angles, a, b, max_range_m=10.0)
    # right wall, left wall, the corner (1, 1), nothing ahead, along the bottom edge: the right wall
    np.testing.assert_allclose(d, [0.75, 0.25, np.sqrt(0.5), np.inf, 0.5])
    short = g.ray_segment_distance(origins[:1], angles[:1], a, b, max_range_m=0.5)
    assert short[0] == np.inf


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(0.01, 0.99), y=st.floats(0.01, 0.99), theta=st.floats(-np.pi, np.pi)
)
def test_ray_from_inside_a_box_meets_its_boundary_at_the_analytic_distance(x, y, theta):
    a, b = g.polygon_edges(UNIT_SQUARE)
    d = g.ray_segment_distance(np.array([[x, y]]), np.array([theta]), a, b)[0]
    c, s = np.cos(theta), np.sin(theta)
    candidates = []
    if abs(c) > 1e-12:
        candidates.append(((1.0 - x) if c > 0 else -x) / c)
    if abs(s) > 1e-12:
        candidates.append(((1.0 - y) if s > 0 else -y) / s)
    assert d == pytest.approx(min(candidates), rel=1e-9, abs=1e-12)


def test_ray_cast_chunks_give_the_same_answer(monkeypatch):
    rng = np.random.default_rng(3)
    a, b = rng.uniform(0, 1, (7, 2)), rng.uniform(0, 1, (7, 2))
    o, th = rng.uniform(0, 1, (50, 2)), rng.uniform(-np.pi, np.pi, 50)
    whole = g.ray_segment_distance(o, th, a, b)
    monkeypatch.setattr(g, "_CHUNK", 10)
    np.testing.assert_array_equal(g.ray_segment_distance(o, th, a, b), whole)
    assert np.isfinite(whole).any()


def test_convex_orientation():
    assert g.convex_orientation(UNIT_SQUARE) == 1
    assert g.convex_orientation(UNIT_SQUARE[::-1]) == -1
    dart = np.array([[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [0.5, 1.0]])
    assert g.convex_orientation(dart) == 0
    collinear = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]])
    assert g.convex_orientation(collinear) == 0
    k = np.arange(5) * 4 * np.pi / 5  # a pentagram turns left everywhere but twice around
    assert g.convex_orientation(np.column_stack([np.cos(k), np.sin(k)])) == 0


def test_points_in_convex_polygon_with_boundary():
    tri = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])
    p = np.array([[0.5, 0.5], [1.0, 1.0], [1.01, 1.01], [-0.1, 0.5], [0.0, 0.0]])
    np.testing.assert_array_equal(g.points_in_convex_polygon(p, tri), [1, 1, 0, 0, 1])


def test_turning_of_a_closed_loop_sums_to_two_pi_with_orientation():
    k = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    circle = np.column_stack([3 * np.cos(k), 3 * np.sin(k)])
    turn = g.polyline_turning(circle)
    assert turn.sum() == pytest.approx(2 * np.pi)
    assert g.polyline_turning(circle[::-1]).sum() == pytest.approx(-2 * np.pi)
    step = g.polyline_arc_length(circle, closed=True)[-1] / 200
    np.testing.assert_allclose(turn / step, 1 / 3, rtol=1e-3)  # curvature 1/R


def test_resample_keeps_first_vertex_and_length():
    out = g.resample_closed_polyline(UNIT_SQUARE, 0.1)
    assert out.shape == (40, 2)
    np.testing.assert_array_equal(out[0], UNIT_SQUARE[0])
    assert g.polyline_arc_length(out, closed=True)[-1] == pytest.approx(4.0)
    steps = np.linalg.norm(np.diff(out, axis=0), axis=1)
    np.testing.assert_allclose(steps, 0.1, atol=1e-12)


def test_nearest_on_polyline_matches_brute_force():
    rng = np.random.default_rng(7)
    k = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    loop = np.column_stack([5 * np.cos(k), 3 * np.sin(k)])
    p = rng.uniform(-7, 7, (300, 2))
    s, d = g.nearest_on_polyline(p, loop, closed=True)
    a, b = g.polygon_edges(loop)
    brute = g.point_segment_distance(p, a, b)
    np.testing.assert_allclose(d, brute.min(axis=1), atol=1e-9)
    # the arc length points to the nearest point itself
    seg = brute.argmin(axis=1)
    cum = g.polyline_arc_length(loop, closed=True)
    assert np.all((s >= cum[seg] - 1e-9) & (s <= cum[seg + 1] + 1e-9))


def test_nearest_on_open_polyline_clamps_to_its_ends():
    line = np.column_stack([np.linspace(0, 10, 101), np.zeros(101)])
    s, d = g.nearest_on_polyline(np.array([[-2.0, 0.0], [4.25, 1.0], [12.0, 0.0]]), line,
                                 closed=False)
    np.testing.assert_allclose(s, [0.0, 4.25, 10.0])
    np.testing.assert_allclose(d, [2.0, 1.0, 2.0])
