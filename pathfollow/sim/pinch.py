"""Pinch points: places where a moving obstacle could crush the follower.

A kinematic obstacle has infinite mass, and so has a wall. A follower caught between
the two is squeezed whatever the solver does, so no physics engine can keep it out of
both; Box2D and pymunk both document this as a scenario problem, not a solver one. A
world is pinch-free when every gap a moving obstacle's sweep leaves to a wall, to the
world's boundary or to another obstacle's sweep is wider than the follower plus a
margin. The bundled scenarios are checked for it (tests/test_bundled.py), and the
stress generator (stress.py) only keeps pinch-free worlds, so that what it counts as
tunnelling is the simulator's fault and never the level designer's.

The exact check samples the sweep every SAMPLE units of path, so gaps are exact to
within SAMPLE; it costs seconds on a busy world. The conservative check (`exact=False`)
sweeps the obstacle's bounding disc along its path as capsules, which can only
overestimate the obstacle, so it never passes a pinching world; it costs milliseconds,
which is what the stress generator needs.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

from pathfollow.base.geometry import Capsule, Piece, piece_distance
from pathfollow.model.scenario import Obstacle, Scenario

SAMPLE = 0.05  # units of path between sampled obstacle positions
PINCH_MARGIN = 0.1  # units a gap must exceed the follower's diameter by
PAIR_STRIDE = 10  # obstacle-vs-obstacle sweeps compare every 10th sample (0.5 units)


def swept(ob: Obstacle, sample: float = SAMPLE) -> list[Piece]:
    """The obstacle's footprint at evenly spaced points along one period of its path."""
    path = ob.script()
    n = max(2, math.ceil(path.length / sample))
    period = path.length / ob.speed
    return [ob.shape.footprint(path.position(k * period / n)) for k in range(n + 1)]


def boundary_gap(piece: Piece, size: tuple[float, float]) -> float:
    x0, y0, x1, y1 = piece.bounds()
    return min(x0, y0, size[0] - x1, size[1] - y1)


def capsule_sweep(ob: Obstacle) -> list[Piece]:
    """The obstacle's bounding disc swept along each leg of its path (conservative)."""
    points = [*ob.path, ob.path[0]] if ob.loop else list(ob.path)
    r = ob.shape.bounding_radius
    return [Capsule(a, b, r) for a, b in itertools.pairwise(points)]


def pinch_points(
    scenario: Scenario,
    margin: float = PINCH_MARGIN,
    exact: bool = True,
    exempt: Callable[[int, Piece], bool] | None = None,
) -> list[str]:
    """Every gap narrower than the widest follower plus `margin`, one line each; an
    empty list means no moving obstacle can crush a follower. `exempt(i, piece)` names
    wall pieces obstacle i may come close to by design (a gate's own door frame)."""
    need = 2.0 * max(f.radius for f in scenario.followers) + margin  # units
    walls = [(f"walls[{j}]", piece) for j, piece in scenario.level.wall_pieces()]
    walls += [
        (f"doors[{j}]", p) for j, door in enumerate(scenario.level.doors) for p in door.pieces()
    ]
    sweeps = [swept(ob) if exact else capsule_sweep(ob) for ob in scenario.level.obstacles]
    stride, slack = (PAIR_STRIDE, SAMPLE) if exact else (1, 0.0)
    found = []
    for i, sweep in enumerate(sweeps):
        gap = min(boundary_gap(fp, scenario.level.size) for fp in sweep)
        if gap < need - slack:
            found.append(f"obstacles[{i}] passes {gap:.3f} from the boundary")
        for name, wall in walls:  # a door as a wall: it may be shut when the obstacle passes
            if exempt is not None and exempt(i, wall):
                continue
            gap = min(piece_distance(fp, wall) for fp in sweep)
            if gap < need - slack:
                found.append(f"obstacles[{i}] passes {gap:.3f} from {name}")
        for k in range(i + 1, len(sweeps)):
            gap = min(piece_distance(a, b) for a in sweep[::stride] for b in sweeps[k][::stride])
            if gap < need - slack * stride:
                found.append(f"obstacles[{i}] passes {gap:.3f} from obstacles[{k}]'s sweep")
    return found
