"""Design rules of the bundled scenarios, checked so later edits cannot break them."""

from __future__ import annotations

import math
from pathlib import Path

from pathfollow.geometry import Piece
from pathfollow.motion import ScriptedPath
from pathfollow.scenario import Obstacle, Scenario, load_scenario

from helpers import piece_distance

SAMPLE = 0.05  # units between sampled obstacle positions


def swept(ob: Obstacle) -> list[Piece]:
    path = ScriptedPath(ob.path, ob.speed, "loop" if ob.loop else "bounce")
    n = max(2, math.ceil(path.length / SAMPLE))
    return [ob.shape.footprint(path.position(k * path.length / ob.speed / n)) for k in range(n + 1)]


def boundary_gap(piece: Piece, scenario: Scenario) -> float:
    x0, y0, x1, y1 = piece.bounds()
    w, h = scenario.size
    return min(x0, y0, w - x1, h - y1)


def test_no_pinch_points(bundled_path: Path) -> None:
    """Every gap a moving obstacle leaves to a wall, the boundary or another obstacle's
    sweep is wider than the follower, so it can never be crushed (issue 3 asks that the
    follower never be pinched; the scenarios make it possible)."""
    scenario = load_scenario(bundled_path)
    need = 2.0 * scenario.follower.radius + 0.1  # units
    walls = [piece for _, piece in scenario.wall_pieces()]
    sweeps = [swept(ob) for ob in scenario.obstacles]
    for i, sweep in enumerate(sweeps):
        for fp in sweep:
            assert boundary_gap(fp, scenario) >= need - SAMPLE, f"obstacles[{i}] vs boundary"
            for j, wall in enumerate(walls):
                assert piece_distance(fp, wall) >= need - SAMPLE, f"obstacles[{i}] vs wall {j}"
        for k in range(i + 1, len(sweeps)):
            gap = min(piece_distance(a, b) for a in sweep[::10] for b in sweeps[k][::10])
            assert gap >= need - SAMPLE, f"obstacles[{i}] vs obstacles[{k}]: {gap:.2f}"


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
        straight = math.dist(s.follower.position, s.player.position)
        assert 30.0 <= straight <= 50.0  # the paper's scale: 7-10 s at max speed 5
