"""Geometry helpers against hand-checked cases."""

from __future__ import annotations

import math

import pytest

from pathfollow.base.geometry import (
    box_vertices,
    cosine_law_angle,
    is_convex,
    point_segment_distance,
    segment_convex_distance,
    segment_segment_distance,
)


def test_cosine_law_right_and_equilateral_triangles() -> None:
    # sides a=3, c=4 around the angle, b=5 opposite it: a right angle
    assert cosine_law_angle(3.0, 5.0, 4.0) == pytest.approx(math.pi / 2)
    assert cosine_law_angle(1.0, 1.0, 1.0) == pytest.approx(math.pi / 3)


def test_cosine_law_degenerate_cases_are_finite() -> None:
    assert cosine_law_angle(0.0, 1.0, 1.0) == 0.0  # point on the follower
    assert cosine_law_angle(2.0, 1.0, 1.0) == pytest.approx(0.0)  # collinear, same side
    assert cosine_law_angle(1.0, 2.0, 1.0) == pytest.approx(math.pi)  # collinear, opposite
    assert cosine_law_angle(1.0, 2.0 + 1e-12, 1.0) == pytest.approx(math.pi)  # rounding


def test_distances() -> None:
    assert point_segment_distance((0.0, 1.0), (-1.0, 0.0), (1.0, 0.0)) == pytest.approx(1.0)
    assert point_segment_distance((3.0, 0.0), (-1.0, 0.0), (1.0, 0.0)) == pytest.approx(2.0)
    assert segment_segment_distance((0, 0), (2, 2), (0, 2), (2, 0)) == 0.0  # crossing
    assert segment_segment_distance((0, 0), (1, 0), (0, 1), (1, 1)) == pytest.approx(1.0)
    square = box_vertices((0.0, 0.0), (2.0, 2.0), 0.0)
    assert segment_convex_distance((-5, 0), (5, 0), square) == 0.0  # passes through
    assert segment_convex_distance((-5, 3), (5, 3), square) == pytest.approx(2.0)


def test_convexity() -> None:
    assert is_convex([(0, 0), (1, 0), (0, 1)])
    assert is_convex([(0, 0), (0, 1), (1, 0)])  # clockwise is fine
    assert not is_convex([(0, 0), (2, 0), (1, 0.5), (2, 2), (0, 2)])  # notch
    assert not is_convex([(0, 0), (1, 0), (2, 0)])  # collinear
    star = [(math.cos(a), math.sin(a)) for a in (k * 4 * math.pi / 5 for k in range(5))]
    assert not is_convex(star)


def test_box_vertices_rotate_about_the_centre() -> None:
    v = box_vertices((1.0, 1.0), (2.0, 4.0), math.pi / 2)
    xs, ys = [p[0] for p in v], [p[1] for p in v]
    assert (min(xs), max(xs)) == pytest.approx((-1.0, 3.0))
    assert (min(ys), max(ys)) == pytest.approx((0.0, 2.0))


def test_detour_bound_tells_a_cut_corner_from_a_pass_through() -> None:
    from pathfollow.base.geometry import Capsule, ConvexPolygon, box_vertices, detour_lower_bound

    thin = Capsule((5.0, 0.0), (5.0, 10.0), 0.05)
    # Through a thin wall: going round its end at y = 10 is 5x the chord.
    assert detour_lower_bound((4.0, 5.0), (6.0, 5.0), thin, 0.0) > 10.0
    box = ConvexPolygon(box_vertices((7.0, 5.0), (3.0, 2.0), 0.0))
    # A follower of radius 0.5 that slid round the box's corner in one 4-unit step
    # (found by hypothesis): its chord cuts the corner, a legal path is barely longer.
    a, b = (7.417043586302533, 3.5157748616687536), (10.298890395065683, 5.093994131319369)
    assert math.dist(a, b) < detour_lower_bound(a, b, box, 0.4) < 1.1 * math.dist(a, b)
    assert detour_lower_bound((0.0, 0.0), (1.0, 0.0), box, 0.4) == 1.0  # chord misses
