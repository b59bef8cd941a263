"""Direct calls into Chipmunk 2D through pymunk 7's cffi layer, for the per-step hot path.

pymunk's `Body.position`, `Body.velocity` and `Body.force` are Python properties behind
a `__setattr__` mixin, and `Space.segment_query_first` and `Space.point_query_nearest`
allocate a result struct and build a result object on every call. On this project's
2-core machine (2026-12-16, `timeit`, docs/performance.md) a property read or write
costs 0.50-0.79 µs against 0.22-0.32 µs for the same Chipmunk function called through
`pymunk._chipmunk.lib`, and a step of a follower episode makes dozens of them. This
module holds those calls in one place: the same Chipmunk functions pymunk itself calls
(`cpBodyGetVelocity`, `cpBodySetForce`, `cpSpaceSegmentQueryFirst`, ...), so every
value is the one pymunk's own API would give, bit for bit (tests/test_world.py checks
them against it). pymunk is pinned to 7.x in pyproject.toml, since `pymunk._chipmunk`
and `Body._body` are pymunk's internals.

Nothing here owns physics: `Space.step` is called by `Stepper._physics_step` alone
(stepping.py).
"""

from __future__ import annotations

from typing import Any

import pymunk
from pymunk._chipmunk import ffi, lib

NULL = ffi.NULL
get_position = lib.cpBodyGetPosition  # (handle) -> cpVect with .x and .y
get_velocity = lib.cpBodyGetVelocity
set_position = lib.cpBodySetPosition  # (handle, (x, y))
set_velocity = lib.cpBodySetVelocity
set_force = lib.cpBodySetForce
set_angle = lib.cpBodySetAngle  # (handle, radians)
reindex_shapes = lib.cpSpaceReindexShapesForBody  # (space handle, body handle)


def space_handle(space: pymunk.Space) -> Any:
    """The Chipmunk space behind a pymunk Space."""
    return space._space


def body_handle(body: pymunk.Body) -> Any:
    """The Chipmunk body behind a pymunk Body (the pointer pymunk's properties use)."""
    return body._body


def shape_filter(flt: pymunk.ShapeFilter) -> Any:
    """A pymunk ShapeFilter as the Chipmunk struct, converted once instead of per call."""
    return ffi.new("cpShapeFilter *", tuple(flt))[0]


class SpaceQueries:
    """First-hit segment and nearest-point queries of one space, with result structs
    allocated once (a `World` is stepped by one thread)."""

    __slots__ = ("_point", "_segment", "_space")

    def __init__(self, space: pymunk.Space) -> None:
        self._space = space._space
        self._segment = ffi.new("cpSegmentQueryInfo *")
        self._point = ffi.new("cpPointQueryInfo *")

    def segment_hits(self, a: Any, b: Any, radius: float, flt: Any) -> bool:
        """`Space.segment_query_first(a, b, radius, flt) is not None`, sensors included."""
        return bool(
            lib.cpSpaceSegmentQueryFirst(self._space, a, b, radius, flt, self._segment) != NULL
        )

    def segment_alpha(self, a: Any, b: Any, radius: float, flt: Any) -> float | None:
        """The first hit's fraction along a-b (`SegmentQueryInfo.alpha`), None if none."""
        info = self._segment
        if lib.cpSpaceSegmentQueryFirst(self._space, a, b, radius, flt, info) == NULL:
            return None
        alpha: float = info.alpha
        return alpha

    def nearest_distance(self, p: Any, max_distance: float, flt: Any) -> float | None:
        """`Space.point_query_nearest(p, max_distance, flt).distance`, None if none."""
        info = self._point
        if lib.cpSpacePointQueryNearest(self._space, p, max_distance, flt, info) == NULL:
            return None
        distance: float = info.distance
        return distance
