"""Scripted motion: positions are a pure function of time along the waypoints."""

from __future__ import annotations

import math

import pytest

from pathfollow.base.motion import ScriptedPath


def test_once_walks_then_stands() -> None:
    path = ScriptedPath([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)], 1.0, "once")
    assert path.position(0.0) == (0.0, 0.0)
    assert path.position(1.5) == pytest.approx((1.5, 0.0))
    assert path.position(5.0) == pytest.approx((3.0, 2.0))
    assert path.velocity(5.0) == pytest.approx((0.0, 1.0))
    assert path.position(7.0) == (3.0, 4.0)
    assert path.position(100.0) == (3.0, 4.0)
    assert path.velocity(100.0) == (0.0, 0.0)


def test_bounce_goes_back_and_forth() -> None:
    path = ScriptedPath([(0.0, 0.0), (10.0, 0.0)], 2.0, "bounce")
    assert path.position(2.5) == pytest.approx((5.0, 0.0))
    assert path.velocity(2.5) == pytest.approx((2.0, 0.0))
    assert path.position(7.5) == pytest.approx((5.0, 0.0))  # on the way back
    assert path.velocity(7.5) == pytest.approx((-2.0, 0.0))
    assert path.position(10.0) == pytest.approx((0.0, 0.0))  # a full cycle


def test_loop_closes_the_polygon() -> None:
    square = ScriptedPath([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)], 1.0, "loop")
    assert square.length == pytest.approx(4.0)
    assert square.position(3.5) == pytest.approx((0.0, 0.5))  # on the closing edge
    assert square.velocity(3.5) == pytest.approx((0.0, -1.0))
    assert square.position(4.25) == pytest.approx((0.25, 0.0))


def test_constant_speed_along_the_path() -> None:
    path = ScriptedPath([(0.0, 0.0), (3.0, 4.0), (-2.0, 9.0)], 1.5, "bounce")
    dt = 1e-3
    for k in range(0, 20000, 97):
        t = k * dt
        a, b = path.position(t), path.position(t + dt)
        assert math.dist(a, b) <= 1.5 * dt + 1e-9
        assert math.hypot(*path.velocity(t)) == pytest.approx(1.5)


def test_standing_still() -> None:
    path = ScriptedPath([(2.0, 3.0)], 3.0, "once")
    assert path.position(10.0) == (2.0, 3.0)
    assert path.velocity(10.0) == (0.0, 0.0)


def test_leg_id_changes_only_at_turns() -> None:
    path = ScriptedPath([(0.0, 0.0), (10.0, 0.0)], 1.0, "bounce")
    assert path.sample(1.0)[4] == path.sample(9.0)[4]
    assert path.sample(9.0)[4] != path.sample(11.0)[4]
