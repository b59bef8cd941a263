"""Test helpers: a tiny scenario builder and hypothesis strategies for wall layouts.
The independent collision checks live in pathfollow.testing.checks (users audit with them too)."""

from __future__ import annotations

import math
from typing import Any

from hypothesis import strategies as st

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario, ScenarioError, parse_scenario


def scenario_from(**sections: Any) -> Scenario:
    """A valid 40x40 scenario; keyword sections replace or add top-level tables."""
    raw: dict[str, Any] = {
        "scenario": {"name": "t", "size": [40.0, 40.0]},
        "player": {"position": [35.0, 35.0]},
        "follower": {"position": [5.0, 5.0]},
    }
    raw.update(sections)
    return parse_scenario(raw, "test.toml")


# Hypothesis strategies for random wall layouts in a SIZE x SIZE world (raw TOML tables).
SIZE = 30.0  # units
coord = st.floats(1.0, SIZE - 1.0)
polyline_wall = st.builds(
    lambda pts, t: {"polyline": pts, "thickness": t},
    st.lists(st.tuples(coord, coord).map(list), min_size=2, max_size=4),
    st.floats(0.05, 2.0),
)
box_wall = st.builds(
    lambda c, w, h, a: {"box": {"center": c, "size": [w, h], "angle": a}},
    st.tuples(st.floats(5.0, SIZE - 5.0), st.floats(5.0, SIZE - 5.0)).map(list),
    st.floats(0.1, 6.0),
    st.floats(0.1, 6.0),
    st.floats(-180.0, 180.0),
)


def layout(
    walls: list[dict[str, Any]], start: list[float], dt: float, **sections: dict[str, Any]
) -> Scenario | None:
    """A SIZE x SIZE scenario with these walls and the follower at `start`; None when the
    loader rejects the layout (hypothesis then draws another). `sections` adds keys to
    [follower] (`follower=...`) or whole tables such as [flock]."""
    follower = {"position": start, **sections.pop("follower", {})}
    raw = {
        "scenario": {"name": "prop", "size": [SIZE, SIZE], "dt": dt},
        "player": {"position": [SIZE - 1.0, SIZE - 1.0]},
        "follower": follower,
        "walls": walls,
        **sections,
    }
    try:
        return parse_scenario(raw, "prop.toml")
    except ScenarioError:
        return None


class GeometrySensing:
    """A `Sensing` from plain geometry (the wall pieces of a scenario), no pymunk space:
    controllers can be tested against it alone. Obstacles are ignored (none move here)."""

    def __init__(self, scenario: Scenario, follower: int = 0, slack: float = 0.05) -> None:
        self.pieces = [piece for _, piece in scenario.wall_pieces()]
        self.radius = max(0.0, scenario.followers[follower].radius - slack)
        self.queries = 0  # how often a controller asked

    def line_of_sight(self, a: Vec, b: Vec, radius: float = 0.0, obstacles: bool = True) -> bool:
        self.queries += 1
        return all(piece.distance_to_segment(a, b) > radius for piece in self.pieces)

    def clear_path(self, a: Vec, b: Vec, obstacles: bool = True) -> bool:
        return self.line_of_sight(a, b, self.radius, obstacles)

    def clearance(self, p: Vec) -> float:
        return min((piece.distance_to_segment(p, p) for piece in self.pieces), default=math.inf)
