"""`astar-orca`: A* with RVO2's ORCA through pyrvo."""

from __future__ import annotations

from pathlib import Path

import pytest

pyrvo = pytest.importorskip("pyrvo")

from pathfollow.agents.controllers.orca import boundary_polygons, capsule_polygon  # noqa: E402
from pathfollow.base.geometry import Capsule, is_convex, point_segment_distance, signed_area  # noqa: E402
from pathfollow.episode.runner import run_episode  # noqa: E402
from pathfollow.model.scenario import load_scenario  # noqa: E402


def test_capsule_polygon_contains_the_capsule_and_is_ccw() -> None:
    piece = Capsule((1.0, 2.0), (4.0, 6.0), 0.3)
    polygon = capsule_polygon(piece)
    assert is_convex(polygon) and signed_area(polygon) > 0
    for v in polygon:  # every vertex at or beyond the capsule's surface
        assert point_segment_distance(v, piece.a, piece.b) >= piece.radius - 1e-12
    for box in boundary_polygons((10.0, 5.0)):
        assert signed_area(box) > 0


def test_reaches_every_bundled_scenario(bundled_path: Path) -> None:
    """astar-orca never reads the boids: one run per world stands for every seed."""
    scenario = load_scenario(bundled_path)
    result, _ = run_episode(scenario, "astar-orca", 0)
    assert result.reached, f"{scenario.name}: {result.final_distance:.2f} away at the end"
    assert not result.tunnelled


def test_fewer_obstacle_contacts_than_astar_in_the_corridor() -> None:
    """The corridor is crossed by three sweeping blocks: local avoidance should steer
    round them where plain A* (which only replans) bumps into them."""
    scenario = load_scenario("corridor")
    contacts = {}
    for name in ("astar", "astar-orca"):
        contacts[name] = run_episode(scenario, name, 0)[0].obstacle_contacts
    assert contacts["astar-orca"] < contacts["astar"], contacts
