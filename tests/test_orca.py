"""`astar-orca` (issue 9): A* with RVO2's ORCA through pyrvo."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

pyrvo = pytest.importorskip("pyrvo")

from pathfollow.agents.controllers.orca import boundary_polygons, capsule_polygon  # noqa: E402
from pathfollow.base.geometry import Capsule, is_convex, point_segment_distance, signed_area  # noqa: E402
from pathfollow.episode.runner import run_episode  # noqa: E402
from pathfollow.model.scenario import load_scenario  # noqa: E402


def test_pyrvo_does_what_rvo2_documents() -> None:
    """RVO2's Circle example with 50 agents: agents on a circle swap to the antipodes; all
    arrive, and no two come much closer than touching (ORCA allows slight overlap only
    where its linear program is infeasible, in the crowded centre)."""
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(0.25)
    sim.set_agent_defaults(15.0, 10, 10.0, 10.0, 1.5, 2.0)
    n, ring = 50, 200.0  # the example: 250 agents on a ring of 200; fewer here
    goals = []
    for i in range(n):
        a = 2 * math.pi * i / n
        sim.add_agent([ring * math.cos(a), ring * math.sin(a)])
        goals.append((-ring * math.cos(a), -ring * math.sin(a)))
    closest = math.inf
    for _ in range(2000):
        positions = [sim.get_agent_position(i).to_tuple() for i in range(n)]
        closest = min(
            closest, *(math.dist(positions[i], positions[j]) for i in range(n) for j in range(i))
        )
        left = [math.dist(p, g) for p, g in zip(positions, goals, strict=True)]
        if max(left) < 1.0:
            break
        for i, (p, g) in enumerate(zip(positions, goals, strict=True)):
            dx, dy = g[0] - p[0], g[1] - p[1]
            d = math.hypot(dx, dy)
            scale = 2.0 / d if d > 1.0 else 1.0  # the example's: full speed, then settle
            sim.set_agent_pref_velocity(i, [dx * scale, dy * scale])
        sim.do_step()
    assert max(left) < 1.0
    assert closest > 0.85 * 3.0  # 2 x radius 1.5


def test_capsule_polygon_contains_the_capsule_and_is_ccw() -> None:
    piece = Capsule((1.0, 2.0), (4.0, 6.0), 0.3)
    polygon = capsule_polygon(piece)
    assert is_convex(polygon) and signed_area(polygon) > 0
    for v in polygon:  # every vertex at or beyond the capsule's surface
        assert point_segment_distance(v, piece.a, piece.b) >= piece.radius - 1e-12
    for box in boundary_polygons((10.0, 5.0)):
        assert signed_area(box) > 0


def test_reaches_every_bundled_scenario(bundled_path: Path) -> None:
    scenario = load_scenario(bundled_path, ["flock.count=90"])
    for seed in range(10):
        result, _ = run_episode(scenario, "astar-orca", seed)
        where = f"{scenario.name} seed {seed}"
        assert result.reached, f"{where}: {result.final_distance:.2f} away at the end"
        assert not result.tunnelled, where


def test_fewer_obstacle_contacts_than_astar_in_the_corridor() -> None:
    """The corridor is crossed by three sweeping blocks: local avoidance should steer
    round them where plain A* (which only replans) bumps into them."""
    scenario = load_scenario("corridor")
    contacts = {}
    for name in ("astar", "astar-orca"):
        contacts[name] = sum(
            run_episode(scenario, name, seed)[0].obstacle_contacts for seed in range(10)
        )
    assert contacts["astar-orca"] < contacts["astar"], contacts
