"""Tunnelling: whether a follower's centre crossed a wall during a step, or ended it
inside a solid (the segment-query test of docs/physics.md).

The centre's path is the polyline of its positions after each substep, each hop at
most a quarter of the thinnest feature long (pathfollow.model.substeps). A zero-radius
segment query against the walls along it finds a crossing, and a point query at its
end against walls and obstacles finds a centre inside one. The step's chord is tried
first: when it meets no wall, no hop can have, and that is the common case, one query.
The chord alone would not do: a fast follower that slides round a corner within one
step cuts the corner with its chord. In a big squad `TunnelScreen` first clears the
followers that were nowhere near a wall, so only the others are queried.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from pathfollow.model.level import Level
from pathfollow.model.scenario import Scenario
from pathfollow.nav.distance_field import wall_distance_field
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


SCREEN_FROM = 16  # followers: from this squad size the screen spares most exact tests
SCREEN_MARGIN = 0.01  # units of slack the screen keeps against rounding


class TunnelScreen:
    """Which followers' steps the exact test must judge, in a big squad.

    A follower whose substep hops add up to less than its start's distance from every
    wall (less SCREEN_MARGIN) stayed inside a disc that holds no wall: it crossed none
    and did not end inside one. The distance is bounded below from the level's wall
    distance field (nav/distance_field.py, exact at its nodes; a distance is
    1-Lipschitz, so the nearest node's value less the way to it is a lower bound),
    built with every door shut, so a door never escapes it. A follower that ends within
    an obstacle's bounding disc is a suspect too. The exact test of every suspect gives
    the flags the test of every follower would, and most followers are no suspect.
    """

    __slots__ = ("_cell", "_obstacle_radii", "_values")

    def __init__(self, level: Level, obstacle_radii: list[float]) -> None:
        shut = level.with_shut([True] * len(level.doors)) if level.doors else level
        field = wall_distance_field(shut)
        assert field.origin == (0.0, 0.0)
        self._values = field.values
        self._cell = field.cell
        self._obstacle_radii = np.array(obstacle_radii, dtype=np.float64)

    @classmethod
    def for_squad(cls, scenario: Scenario) -> TunnelScreen | None:
        """The screen for `scenario`'s squad, None for a squad below SCREEN_FROM."""
        if len(scenario.followers) < SCREEN_FROM:
            return None
        radii = [ob.shape.bounding_radius for ob in scenario.level.obstacles]
        return cls(scenario.level, radii)

    def suspects(self, hops: np.ndarray, obstacles: Sequence[Sequence[float]]) -> np.ndarray:
        """The indices of the followers whose step (`hops`, (substeps + 1, n, 2) substep
        positions) the screen cannot clear; `obstacles` are the obstacles' samples at
        the step's end, (x, y, ...) rows."""
        start, end = hops[0], hops[-1]
        walked = np.hypot(*np.moveaxis(np.diff(hops, axis=0), -1, 0)).sum(axis=0)
        ny, nx = self._values.shape
        cell = self._cell
        with np.errstate(invalid="ignore"):
            i = np.clip(np.rint(np.nan_to_num(start[:, 0] / cell)), 0, nx - 1).astype(np.int64)
            j = np.clip(np.rint(np.nan_to_num(start[:, 1] / cell)), 0, ny - 1).astype(np.int64)
            bound = self._values[j, i] - np.hypot(start[:, 0] - i * cell, start[:, 1] - j * cell)
            cleared = walked + SCREEN_MARGIN < bound
            cleared &= np.isfinite(end).all(axis=1)
            if len(self._obstacle_radii):
                at = np.array([row[:2] for row in obstacles], dtype=np.float64)
                gap = np.hypot(end[:, None, 0] - at[None, :, 0], end[:, None, 1] - at[None, :, 1])
                cleared &= (gap > self._obstacle_radii[None, :] + SCREEN_MARGIN).all(axis=1)
        suspects: np.ndarray = np.flatnonzero(~cleared)
        return suspects
