"""Query-only copies of the solids, grown by a follower's radius, and the filters that
select them.

A disc swept along a segment touches a shape exactly when the bare segment touches the
shape grown by the disc's radius (their Minkowski sum), so a follower's clear-path test
is one cheap `segment_query_first` against copies grown by its radius. A squad gets one
set of copies per distinct radius, each set on a category bit of its own (bits 4, 5,
...); a moving obstacle's copies are in the filter group OBSTACLE_COPIES, so that a
query in that group skips them (`clear_path(..., obstacles=False)`). The copies are
sensors: they take part in no collision.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pymunk

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.sim.categories import CAT_QUERY
from pathfollow.sim.chipmunk import shape_filter

FIRST_CLEARANCE_BIT = 4  # inflated copies for distinct radii take bits 4, 5, ...
OBSTACLE_COPIES = 1  # the filter group of moving obstacles' inflated copies: a query in
# this group skips them (`clear_path(..., obstacles=False)`)
MAX_CLEARANCE_SETS = 28  # distinct follower radii with copies of their own (bits 4-31)
CLEARANCE_SLACK = 0.05  # units: inflation is follower radius minus this, so a follower
# in ordinary contact (depth <= 0.03) is still outside every inflated shape

Grow = Callable[[float], pymunk.Shape]  # a solid's query copy, grown by the given units


def grown_segment(body: pymunk.Body, a: Vec, b: Vec, radius: float) -> Grow:
    """Copies of a capsule (segment of `radius`), each grown by its argument."""
    return lambda grow: pymunk.Segment(body, a, b, radius + grow)


def grown_poly(body: pymunk.Body, vertices: list[Vec]) -> Grow:
    """Copies of a convex polygon, rounded by their argument."""
    return lambda grow: pymunk.Poly(body, vertices, radius=grow)


def grown_box(body: pymunk.Body, size: Vec) -> Grow:
    """Copies of a box of `size` centred on the body, rounded by their argument."""
    return lambda grow: pymunk.Poly.create_box(body, size, radius=grow)


def grown_circle(body: pymunk.Body, radius: float) -> Grow:
    """Copies of a circle, grown by their argument."""
    return lambda grow: pymunk.Circle(body, radius + grow)


def growth(radius: float) -> float:
    """Units a follower of `radius` grows the solids by: its radius less CLEARANCE_SLACK."""
    return max(0.0, radius - CLEARANCE_SLACK)


def clearance_sets(scenario: Scenario) -> list[float]:
    """The growths (units) that get a set of copies: one per distinct follower radius,
    smallest first, at most MAX_CLEARANCE_SETS."""
    growths = sorted({growth(f.radius) for f in scenario.followers})
    return growths[:MAX_CLEARANCE_SETS]


def clearance_copies(sets: list[float], make: Grow, group: int = 0) -> list[pymunk.Shape]:
    """Query-only copies of a solid, one grown by each of `sets` (`make(grow)` builds
    one), not yet in a space: a ray against these is a swept-disc test (Minkowski sum),
    one cheap `segment_query_first`. Copies of set k carry category bit k; a moving
    obstacle's copies are in group OBSTACLE_COPIES."""
    copies = []
    for k, grow in enumerate(sets):
        shape = make(grow)
        shape.sensor = True
        shape.filter = pymunk.ShapeFilter(
            group=group, categories=1 << (FIRST_CLEARANCE_BIT + k), mask=CAT_QUERY
        )
        copies.append(shape)
    return copies


def add_clearance(space: pymunk.Space, sets: list[float], make: Grow, group: int = 0) -> None:
    """A solid's query-only copies (`clearance_copies`), added to `space` in set order."""
    for shape in clearance_copies(sets, make, group):
        space.add(shape)


class QueryFilters:
    """Each follower's clearance-query filter: the filter of its radius's copies, or
    None when the squad has more distinct radii than sets (then an exact swept test)."""

    __slots__ = ("filters", "structs", "wall_structs")

    def __init__(self, scenario: Scenario, sets: list[float]) -> None:
        self.filters: list[pymunk.ShapeFilter | None] = []
        self.structs: list[Any] = []  # the same, as Chipmunk structs
        self.wall_structs: list[Any] = []  # the same, skipping moving obstacles
        for f in scenario.followers:
            grow = growth(f.radius)
            k = sets.index(grow) if grow in sets else -1
            flt = walls = None
            if k >= 0:
                bit = 1 << (FIRST_CLEARANCE_BIT + k)
                flt = pymunk.ShapeFilter(categories=CAT_QUERY, mask=bit)
                walls = pymunk.ShapeFilter(group=OBSTACLE_COPIES, categories=CAT_QUERY, mask=bit)
            self.filters.append(flt)
            self.structs.append(None if flt is None else shape_filter(flt))
            self.wall_structs.append(None if walls is None else shape_filter(walls))
