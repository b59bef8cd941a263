"""How many physics substeps a world needs per step (the rule of docs/physics.md).

No body may move, relative to another, more than SAFE_FRACTION of the thinnest feature
(every follower's radius, every wall's half-thickness, every obstacle's half-extent,
the boundary) nor more than PENETRATION_BUDGET in one substep. pymunk moves bodies
before it resolves contacts, so first-contact overlap is about the relative speed times
the substep; bounding that motion bounds penetration and rules out tunnelling.

The rule is a property of the scenario, so it lives beside the loader: a world that
would need more than MAX_SUBSTEPS is refused at load time (naming the fastest
follower's `max_speed`) instead of being run with too few and tunnelling.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pathfollow.base.geometry import Capsule, Vec

if TYPE_CHECKING:
    from pathfollow.model.scenario import Scenario

SAFE_FRACTION = 0.25  # of the thinnest feature a body may move per substep
PENETRATION_BUDGET = 0.05  # units: max relative motion per substep (first-contact overlap)
BOUNDARY_RADIUS = 1.0  # units: half-thickness of the implicit boundary walls
MAX_SUBSTEPS = 4096  # per dt: beyond this a world is refused, not run too coarsely


def min_half_width(vertices: tuple[Vec, ...]) -> float:
    """Half the minimum width of a convex polygon (min over edges of the vertex spread)."""
    best = math.inf
    n = len(vertices)
    for i in range(n):
        (ax, ay), (bx, by) = vertices[i], vertices[(i + 1) % n]
        length = math.hypot(bx - ax, by - ay)
        if length <= 0.0:
            continue
        spread = max(
            abs((bx - ax) * (vy - ay) - (by - ay) * (vx - ax)) / length for vx, vy in vertices
        )
        best = min(best, spread)
    return best / 2.0


def closing_speed(scenario: Scenario) -> float:
    """Units/s: the fastest two moving bodies can approach each other. A follower meets
    a wall (its own speed), an obstacle, the walking player or a squad mate (both
    speeds). The player is driven by hand only in `play`, at its own speed."""
    speeds = sorted((f.max_speed for f in scenario.followers), reverse=True)
    fastest_obstacle = max((ob.speed for ob in scenario.obstacles), default=0.0)
    mates = speeds[0] + speeds[1] if len(speeds) > 1 else 0.0
    player = scenario.player.speed if scenario.player.path else 0.0  # a body since v1.4
    return max(speeds[0] + max(fastest_obstacle, player), mates)


def thinnest_feature(scenario: Scenario) -> float:
    """Units: the smallest follower or player radius, wall half-thickness or obstacle
    half-extent."""
    thin = [BOUNDARY_RADIUS, scenario.player.radius, *(f.radius for f in scenario.followers)]
    for _, piece in scenario.wall_pieces():
        thin.append(piece.radius if isinstance(piece, Capsule) else min_half_width(piece.vertices))
    for ob in scenario.obstacles:
        thin.append(ob.shape.half_extent)
    return min(thin)


def required_substeps(scenario: Scenario) -> int:
    """Substeps per dt the rule asks for, uncapped."""
    limit = min(SAFE_FRACTION * thinnest_feature(scenario), PENETRATION_BUDGET)  # units
    return max(1, math.ceil(closing_speed(scenario) * scenario.dt / limit - 1e-9))


def substeps_for(scenario: Scenario) -> int:
    """Substeps per dt for a loaded (so legal) scenario: the rule's count, which the
    loader has checked is at most MAX_SUBSTEPS."""
    n = required_substeps(scenario)
    if n > MAX_SUBSTEPS:
        raise ValueError(f"{scenario.source}: needs {n} substeps, more than {MAX_SUBSTEPS}")
    return n
