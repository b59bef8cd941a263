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
from pathfollow.nav.wall_bounds import maybe_within, stayed_clear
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

    def near_solids(
        self,
        points: np.ndarray,
        radii: np.ndarray,
        obstacles: Sequence[Sequence[float]],
        slack: float,
    ) -> np.ndarray:
        """The indices of the discs (centres `points`, `radii`) that may touch a wall or
        an obstacle: the wall bound is below the radius, or the centre is within an
        obstacle's bounding disc plus the radius plus `slack` (units: how far an obstacle
        may have moved since its sample)."""
        near = maybe_within(self._values, self._cell, points, radii + SCREEN_MARGIN)
        if len(self._obstacle_radii):
            near |= self._by_obstacles(points, obstacles, radii + slack + SCREEN_MARGIN)
        found: np.ndarray = np.flatnonzero(near)
        return found

    def _by_obstacles(
        self, points: np.ndarray, obstacles: Sequence[Sequence[float]], reach: np.ndarray
    ) -> np.ndarray:
        """(n,) bool: the points within an obstacle's bounding disc plus reach[k]."""
        at = np.array([row[:2] for row in obstacles], dtype=np.float64)
        gap = np.hypot(points[:, None, 0] - at[None, :, 0], points[:, None, 1] - at[None, :, 1])
        near: np.ndarray = (gap < self._obstacle_radii[None, :] + reach[:, None]).any(axis=1)
        return near

    def suspects(self, hops: np.ndarray, obstacles: Sequence[Sequence[float]]) -> np.ndarray:
        """The indices of the followers whose step (`hops`, (substeps + 1, n, 2) substep
        positions) the screen cannot clear; `obstacles` are the obstacles' samples at
        the step's end, (x, y, ...) rows."""
        cleared = stayed_clear(self._values, self._cell, hops, SCREEN_MARGIN)
        if len(self._obstacle_radii):
            cleared &= ~self._by_obstacles(
                hops[-1], obstacles, np.full(hops.shape[1], SCREEN_MARGIN)
            )
        suspects: np.ndarray = np.flatnonzero(~cleared)
        return suspects
