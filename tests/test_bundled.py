"""Design rules of the bundled scenarios, checked so later edits cannot break them."""

from __future__ import annotations

import math
from pathlib import Path

from pathfollow.model.scenario import load_scenario, parse_scenario
from pathfollow.sim.pinch import pinch_points


def test_no_pinch_points(bundled_path: Path) -> None:
    """Every gap a moving obstacle leaves to a wall, the boundary or another obstacle's
    sweep is wider than the follower, so it can never be crushed (a follower is never to be
    pinched; the scenarios make it possible)."""
    assert pinch_points(load_scenario(bundled_path)) == []


def test_pinch_points_are_found() -> None:
    """The check can fail: an obstacle sliding 0.5 units from a wall pinches."""
    raw = {
        "scenario": {"name": "pinch", "size": [20.0, 20.0]},
        "player": {"position": [18.0, 18.0]},
        "follower": {"position": [2.0, 2.0]},
        "walls": [{"box": {"center": [10.0, 10.0], "size": [10.0, 1.0]}}],
        "obstacles": [
            {"circle": {"radius": 1.0}, "path": [[6.0, 12.0], [14.0, 12.0]], "speed": 1.0}
        ],
    }
    found = pinch_points(parse_scenario(raw, "pinch.toml"))
    assert found and "walls[0]" in found[0]


def test_paper_environments_carry_table_1() -> None:
    for name in ("moving", "complex"):
        s = load_scenario(name)
        f = s.flock
        assert (f.speed, f.max_speed, f.separation, f.alignment, f.cohesion, f.avoidance) == (
            3.0,
            5.0,
            6.0,
            2.0,
            5.0,
            2.0,
        )
        assert (f.swarm_radius, f.bounds) == (15.0, (35.0, 35.0))
        assert (s.potential.radius, s.potential.range) == (30.0, 5.0)
        assert s.size == (40.0, 40.0)
        straight = math.dist(s.followers[0].position, s.player.position)
        assert 30.0 <= straight <= 50.0  # the paper's scale: 7-10 s at max speed 5
