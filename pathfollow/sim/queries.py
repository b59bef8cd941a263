"""Read-only queries of the solids (walls, boundary and moving obstacles as they are
now) for planning and sensing, and each follower's `Sensing` view of them.

`clear_path` is one ray against the query-only copies grown by the follower's radius
(clearance.py: a swept-disc test by Minkowski sum). `line_of_sight` with a radius
tests candidate shapes one by one, round a pymunk pitfall of segment queries with a
radius (docs/physics.md, "A pymunk pitfall"). The other queries go through
chipmunk.py's direct calls, which give pymunk's own values bit for bit.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np
import pymunk

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.sim.categories import SOLID_FILTER, SOLID_STRUCT, WALL_FILTER, WALL_STRUCT
from pathfollow.sim.chipmunk import SpaceQueries
from pathfollow.sim.clearance import QueryFilters, growth


class SolidQueries:
    """Swept tests, a range finder and clearance against one world's solids."""

    __slots__ = ("_queries", "_query_structs", "_scenario", "_space", "_wall_query_structs")

    def __init__(
        self,
        space: pymunk.Space,
        queries: SpaceQueries,
        scenario: Scenario,
        filters: QueryFilters,
    ) -> None:
        self._space = space
        self._queries = queries
        self._scenario = scenario
        self._query_structs: list[Any] = filters.structs
        self._wall_query_structs: list[Any] = filters.wall_structs

    def line_of_sight(self, a: Vec, b: Vec, radius: float = 0.0, obstacles: bool = True) -> bool:
        """True when a disc of `radius` swept from a to b touches no wall (nor obstacle).

        `Space.segment_query_first` with a radius misses shapes whose bounding box the
        bare segment does not cross (Chipmunk's BB-tree walk ignores the radius; see
        docs/physics.md), so candidates come from a bounding-box query inflated by the
        radius and each is tested on its own.
        """
        flt = SOLID_FILTER if obstacles else WALL_FILTER
        if radius <= 0.0:
            struct = SOLID_STRUCT if obstacles else WALL_STRUCT
            return not self._queries.segment_hits(a, b, 0.0, struct)
        box = pymunk.BB(
            min(a[0], b[0]) - radius,
            min(a[1], b[1]) - radius,
            max(a[0], b[0]) + radius,
            max(a[1], b[1]) + radius,
        )
        for shape in self._space.bb_query(box, flt):
            hit = shape.segment_query(a, b, radius)
            if hit is not None and hit.shape is not None:
                return False
        return True

    def clear_path(self, a: Vec, b: Vec, follower: int = 0, obstacles: bool = True) -> bool:
        """True when follower `follower`'s disc can move straight from a to b without
        touching a wall or a moving obstacle (as they are now; with `obstacles` False,
        a wall). One ray against the copies inflated by its radius.

        A start already inside an inflated shape (the follower pressed deeper than
        CLEARANCE_SLACK into something) counts as blocked.
        """
        structs = self._query_structs if obstacles else self._wall_query_structs
        flt = structs[follower]
        if flt is None:
            grow = growth(self._scenario.followers[follower].radius)
            return self.line_of_sight(a, b, grow, obstacles)
        return not self._queries.segment_hits(a, b, 0.0, flt)

    def ray_distances(self, origin: Vec, directions: np.ndarray, reach: float) -> np.ndarray:
        """Units along each unit direction (K, 2) from `origin` to the first wall,
        boundary or obstacle surface, `reach` where nothing is nearer (a range finder)."""
        out = np.full(len(directions), reach)
        ox, oy = origin
        query = self._queries.segment_alpha
        for k, (dx, dy) in enumerate(directions.tolist()):
            alpha = query(origin, (ox + dx * reach, oy + dy * reach), 0.0, SOLID_STRUCT)
            if alpha is not None:
                out[k] = alpha * reach
        return out

    def clearance(self, p: Vec) -> float:
        """Distance from point p to the nearest wall or obstacle surface (negative inside)."""
        reach = 2.0 * max(self._scenario.level.size)  # units: farther than anything in the world
        distance = self._queries.nearest_distance(p, reach, SOLID_STRUCT)
        return math.inf if distance is None else float(distance)


class SensingSource(Protocol):
    """What a `FollowerSensing` asks: `SolidQueries`, or a `World`."""

    def clear_path(self, a: Vec, b: Vec, follower: int = 0, obstacles: bool = True) -> bool:
        """As `SolidQueries.clear_path`."""
        ...

    def line_of_sight(self, a: Vec, b: Vec, radius: float = 0.0, obstacles: bool = True) -> bool:
        """As `SolidQueries.line_of_sight`."""
        ...

    def clearance(self, p: Vec) -> float:
        """As `SolidQueries.clearance`."""
        ...


class FollowerSensing:
    """The `Sensing` view of one follower (pathfollow.agents.observation.Sensing): the
    world's queries with the follower's own radius, and nothing that changes it."""

    __slots__ = ("_follower", "_world")

    def __init__(self, world: SensingSource, follower: int) -> None:
        self._world = world
        self._follower = follower

    def clear_path(self, a: Vec, b: Vec, obstacles: bool = True) -> bool:
        """Whether this follower's disc can move straight from a to b (`SolidQueries`)."""
        return self._world.clear_path(a, b, self._follower, obstacles)

    def line_of_sight(self, a: Vec, b: Vec, radius: float = 0.0, obstacles: bool = True) -> bool:
        """Whether a disc of `radius` swept from a to b touches no solid (`SolidQueries`)."""
        return self._world.line_of_sight(a, b, radius, obstacles)

    def clearance(self, p: Vec) -> float:
        """Distance from p to the nearest solid surface (`SolidQueries`)."""
        return self._world.clearance(p)
