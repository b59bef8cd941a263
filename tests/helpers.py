"""Test helpers: a tiny scenario builder and independent collision checks in plain
geometry (no pymunk), so the physics is judged by code that does not share its bugs."""

from __future__ import annotations

from typing import Any

from hypothesis import strategies as st

from pathfollow.geometry import Piece, Vec
from pathfollow.scenario import Scenario, ScenarioError, parse_scenario


def solid_pieces(
    scenario: Scenario, obstacle_positions: list[Vec] | None
) -> list[tuple[str, Piece]]:
    """Wall pieces, plus obstacle footprints when their positions are given."""
    pieces: list[tuple[str, Piece]] = [(f"walls[{i}]", p) for i, p in scenario.wall_pieces()]
    if obstacle_positions is None:
        return pieces
    for i, (ob, at) in enumerate(zip(scenario.obstacles, obstacle_positions, strict=True)):
        pieces.append((f"obstacles[{i}]", ob.shape.footprint(at)))
    return pieces


def centre_hits(scenario: Scenario, before: Vec, after: Vec) -> str | None:
    """The wall whose solid the follower centre touched moving from before to after."""
    for label, piece in solid_pieces(scenario, None):
        if piece.distance_to_segment(before, after) <= 0.0:
            return label
    return None


def overlap(scenario: Scenario, at: Vec, obstacle_positions: list[Vec]) -> float:
    """Deepest overlap of the follower circle at `at` with any wall, obstacle or boundary."""
    r = scenario.follower.radius
    w, h = scenario.size
    deepest = max(r - at[0], r - at[1], at[0] + r - w, at[1] + r - h, 0.0)
    for _, piece in solid_pieces(scenario, obstacle_positions):
        deepest = max(deepest, r - piece.distance_to_segment(at, at))
    return deepest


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
