"""How many physics substeps a world needs per step (the rule of docs/physics.md).

No body may move, relative to another, more than SAFE_FRACTION of the thinnest feature
(every follower's radius, every wall's and door's half-thickness, every obstacle's
half-extent, the boundary) nor more than PENETRATION_BUDGET in one substep. pymunk moves bodies
before it resolves contacts, so first-contact overlap is about the relative speed times
the substep; bounding that motion bounds penetration and rules out tunnelling.

The rule is a property of the scenario, so it lives beside the loader: a world that
would need more than MAX_SUBSTEPS is refused at load time instead of being run with too
few and tunnelling. `speed_substeps` and `thinnest_allowed` tell which quantity is the
cause (the speeds, or a feature too thin for them), so the loader can name its key.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from pathfollow.base.geometry import Capsule, Piece, Vec

if TYPE_CHECKING:
    from pathfollow.model.types import Scenario

SAFE_FRACTION = 0.25  # of the thinnest feature a body may move per substep
PENETRATION_BUDGET = 0.05  # units: max relative motion per substep (first-contact overlap)
BOUNDARY_RADIUS = 1.0  # units: half-thickness of the implicit boundary walls
MAX_SUBSTEPS = 4096  # per dt: beyond this a world is refused, not run too coarsely


VECTORISE_FROM = 64  # vertices: from here the spread of each edge is taken with numpy


def min_half_width(vertices: tuple[Vec, ...]) -> float:
    """Half the minimum width of a convex polygon (min over edges of the vertex spread).

    Each edge's spread is the largest distance of a vertex from the edge's line. A big
    polygon (a 10,000-point circle) takes it with numpy, one array operation per edge:
    the same IEEE operations in the same order per vertex, so the same value to the bit
    as the loop, in milliseconds instead of a minute."""
    n = len(vertices)
    spread = _array_spread(vertices) if n >= VECTORISE_FROM else _loop_spread(vertices)
    best = math.inf
    for i in range(n):
        (ax, ay), (bx, by) = vertices[i], vertices[(i + 1) % n]
        length = math.hypot(bx - ax, by - ay)
        if length > 0.0:
            best = min(best, spread(ax, ay, bx, by) / length)
    return best / 2.0


def _loop_spread(vertices: tuple[Vec, ...]) -> Callable[[float, float, float, float], float]:
    """The largest |cross product| of a vertex with edge a-b (its distance times the
    edge's length), vertex by vertex."""

    def spread(ax: float, ay: float, bx: float, by: float) -> float:
        return max(abs((bx - ax) * (vy - ay) - (by - ay) * (vx - ax)) for vx, vy in vertices)

    return spread


def _array_spread(vertices: tuple[Vec, ...]) -> Callable[[float, float, float, float], float]:
    """The same as `_loop_spread`, one numpy operation over all vertices."""
    import numpy as np  # only here: the model stays light for small files

    xs = np.array([v[0] for v in vertices], dtype=np.float64)
    ys = np.array([v[1] for v in vertices], dtype=np.float64)

    def spread(ax: float, ay: float, bx: float, by: float) -> float:
        return float(np.max(np.abs((bx - ax) * (ys - ay) - (by - ay) * (xs - ax))))

    return spread


def closing_speed(scenario: Scenario) -> float:
    """Units/s: the fastest two moving bodies can approach each other. A follower meets
    a wall (its own speed), an obstacle, the walking player or a squad mate (both
    speeds). The player is driven by hand only in `play`, at its own speed."""
    speeds = sorted((f.top_speed for f in scenario.followers), reverse=True)
    fastest_obstacle = max((ob.speed for ob in scenario.obstacles), default=0.0)
    mates = speeds[0] + speeds[1] if len(speeds) > 1 else 0.0
    player = scenario.player.speed if scenario.player.path else 0.0  # a body since v1.4
    return max(speeds[0] + max(fastest_obstacle, player), mates)


@dataclass(frozen=True)
class Feature:
    """One feature the rule looks at: what it is, its index among its kind (followers,
    walls, obstacles; 0 for the player and the boundary) and its half-width (units)."""

    kind: Literal["boundary", "player", "follower", "wall", "door", "obstacle"]
    index: int
    half_width: float


def features(scenario: Scenario) -> list[Feature]:
    """Every feature whose thinness bounds the substep: the boundary, the player and
    each follower (radius), each wall and each door (the thinnest of its pieces) and
    each obstacle (half its smaller extent)."""
    found = [Feature("boundary", 0, BOUNDARY_RADIUS), Feature("player", 0, scenario.player.radius)]
    found += [Feature("follower", i, f.radius) for i, f in enumerate(scenario.followers)]
    walls: dict[int, float] = {}
    for i, piece in scenario.wall_pieces():
        walls[i] = min(_half_width(piece), walls.get(i, math.inf))
    found += [Feature("wall", i, half) for i, half in walls.items()]
    found += [
        Feature("door", i, min(_half_width(piece) for piece in door.pieces()))
        for i, door in enumerate(scenario.doors)
    ]
    found += [
        Feature("obstacle", i, ob.shape.half_extent) for i, ob in enumerate(scenario.obstacles)
    ]
    return found


def _half_width(piece: Piece) -> float:
    """Units: a capsule's radius, a convex polygon's half minimum width."""
    return piece.radius if isinstance(piece, Capsule) else min_half_width(piece.vertices)


def thinnest_feature(scenario: Scenario) -> float:
    """Units: the smallest follower or player radius, wall half-thickness or obstacle
    half-extent."""
    return min(f.half_width for f in features(scenario))


def _substeps(scenario: Scenario, limit: float) -> int:
    """Substeps per dt that keep the closing motion per substep within `limit` units."""
    return max(1, math.ceil(closing_speed(scenario) * scenario.dt / limit - 1e-9))


def required_substeps(scenario: Scenario) -> int:
    """Substeps per dt the rule asks for, uncapped."""
    return _substeps(scenario, min(SAFE_FRACTION * thinnest_feature(scenario), PENETRATION_BUDGET))


def speed_substeps(scenario: Scenario) -> int:
    """Substeps per dt the speeds alone ask for (every feature thick enough that only
    PENETRATION_BUDGET bounds the substep): above MAX_SUBSTEPS, no thickening helps."""
    return _substeps(scenario, PENETRATION_BUDGET)


def thinnest_allowed(scenario: Scenario) -> float:
    """Units: the smallest half-width a feature may have for the world to need at most
    MAX_SUBSTEPS substeps at its speeds and dt."""
    return closing_speed(scenario) * scenario.dt / (SAFE_FRACTION * MAX_SUBSTEPS)


def substeps_for(scenario: Scenario) -> int:
    """Substeps per dt for a loaded (so legal) scenario: the rule's count, which the
    loader has checked is at most MAX_SUBSTEPS."""
    n = required_substeps(scenario)
    if n > MAX_SUBSTEPS:
        raise ValueError(f"{scenario.source}: needs {n} substeps, more than {MAX_SUBSTEPS}")
    return n
