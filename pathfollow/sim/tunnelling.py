"""Tunnelling: whether a follower's centre crossed a wall during a step, or ended it
inside a solid (the segment-query test of docs/physics.md).

The centre's path is the polyline of its positions after each substep, each hop at
most a quarter of the thinnest feature long (pathfollow.model.substeps). A zero-radius
segment query against the walls along it finds a crossing, and a point query at its
end against walls and obstacles finds a centre inside one. The step's chord is tried
first: when it meets no wall, no hop can have, and that is the common case, one query.
The chord alone would not do: a fast follower that slides round a corner within one
step cuts the corner with its chord.
"""

from __future__ import annotations

import itertools
import math

from pathfollow.sim.categories import SOLID_STRUCT, WALL_STRUCT
from pathfollow.sim.chipmunk import SpaceQueries


def tunnelled(queries: SpaceQueries, trail: list[tuple[float, float]]) -> bool:
    """The centre crossed a wall on one of the step's substep hops (`trail`, its
    positions from the step's start to its end), or ended inside a solid. The whole
    step's chord is tried first: when it meets no wall, no hop can have (the common
    case, one query)."""
    before, after = trail[0], trail[-1]
    if not (math.isfinite(after[0]) and math.isfinite(after[1])):
        return True
    hits = queries.segment_hits
    if before != after and hits(before, after, 0.0, WALL_STRUCT):
        for a, b in itertools.pairwise(trail):
            if a != b and hits(a, b, 0.0, WALL_STRUCT):
                return True
    inside = queries.nearest_distance(after, 0.0, SOLID_STRUCT)
    return inside is not None and inside < 0.0
