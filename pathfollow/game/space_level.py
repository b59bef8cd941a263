"""The level of a game's pymunk space, read without changing it.

What a game's space holds becomes a `Level` in pathfollow's units:
- **walls**: every shape of a static body (the space's `static_body` or a body of type
  STATIC): a `Segment` is a capsule of its radius (a `PolylineWall` of thickness
  2 x radius), a `Poly` a convex polygon (its rounding radius, when it has one, a
  closed capsule chain round its edges), a `Circle` the regular 16-gon that holds it;
- **moving obstacles**: every kinematic or dynamic body that is neither a follower
  nor the target, as one circle (a body with one centred circle) or as the box, in
  the body's frame, that holds all its shapes;
- sensors are ignored, and so is any shape the game's `ShapeFilter` rejects (by
  `ShapeFilter.rejects_collision`, pymunk's own rule) or its predicate turns down.

pathfollow's grids have a fixed cell of 0.5 units, so a game in pixels is read at a
`scale` (pathfollow units per game unit; `Squad` picks one from the followers' size).
Its level starts at the `origin`, the corner of everything read less a margin, so
negative game coordinates are fine: a game point p is `(p - origin) x scale` here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass

import pymunk

from pathfollow.base.geometry import Vec
from pathfollow.model.level import Level
from pathfollow.model.types import (
    BoxShape,
    CircleShape,
    Obstacle,
    PolygonWall,
    PolylineWall,
    Wall,
)

CIRCLE_SIDES = 16  # a static circle becomes the regular polygon of this many sides round it
MIN_THICKNESS = 1e-6  # units: a segment of radius 0 still blocks, as it does in pymunk
MARGIN = 2.0  # units of free ground round everything read (pathfollow's boundary is beyond)
ShapeTest = Callable[[pymunk.Shape], bool]


@dataclass(frozen=True)
class Frame:
    """How game coordinates map to the level's: `(p - origin) * scale`."""

    origin: Vec  # game units: the level's (0, 0)
    scale: float  # pathfollow units per game unit

    def to_level(self, p: Sequence[float]) -> Vec:
        """A game point (a pair, or a `pymunk.Vec2d`) in level coordinates."""
        return ((p[0] - self.origin[0]) * self.scale, (p[1] - self.origin[1]) * self.scale)

    def to_game(self, p: Vec) -> Vec:
        """A level point in game coordinates."""
        return (p[0] / self.scale + self.origin[0], p[1] / self.scale + self.origin[1])


@dataclass(frozen=True)
class MovingBody:
    """A moving obstacle of the game: its body and the centre of its footprint in the
    body's frame (game units)."""

    body: pymunk.Body
    centre: Vec


@dataclass(frozen=True)
class SpaceLevel:
    """A game space read as a level: the level, the frame it is in and the moving
    bodies behind its obstacles, in the obstacles' order."""

    level: Level
    frame: Frame
    bounds: tuple[float, float, float, float]  # game units: x0, y0, x1, y1
    moving: tuple[MovingBody, ...]
    counts: tuple[int, int]  # the space's bodies and shapes when it was read


def kept(
    shape: pymunk.Shape, shape_filter: pymunk.ShapeFilter | None, include: ShapeTest | None
) -> bool:
    """True when the shape is part of the level: no sensor, not rejected by the
    game's filter or predicate."""
    if shape.sensor:
        return False
    if shape_filter is not None and shape_filter.rejects_collision(shape.filter):
        return False
    return include is None or bool(include(shape))


def body_radius(body: pymunk.Body) -> float:
    """Game units from the body's centre of gravity to the farthest point of its solid
    (non-sensor) shapes."""
    points = [p for s in body.shapes if not s.sensor for p in _local_points(s)]
    return max((math.hypot(x, y) + r for x, y, r in points), default=0.0)


def _local_points(shape: pymunk.Shape) -> list[tuple[float, float, float]]:
    """Points of a shape in its body's frame, each with the radius round it."""
    if isinstance(shape, pymunk.Circle):
        return [(shape.offset[0], shape.offset[1], shape.radius)]
    if isinstance(shape, pymunk.Segment):
        return [(shape.a[0], shape.a[1], shape.radius), (shape.b[0], shape.b[1], shape.radius)]
    if isinstance(shape, pymunk.Poly):
        return [(x, y, shape.radius) for x, y in shape.get_vertices()]
    return []


def _walls_of(shape: pymunk.Shape, frame: Frame) -> list[Wall]:
    """A static shape as walls, in level coordinates."""
    body, k = shape.body, frame.scale
    assert body is not None  # a shape in a space has its body
    if isinstance(shape, pymunk.Segment):
        a = frame.to_level(body.local_to_world(shape.a))
        b = frame.to_level(body.local_to_world(shape.b))
        return [PolylineWall((a, b), max(2.0 * shape.radius * k, MIN_THICKNESS))]
    if isinstance(shape, pymunk.Poly):
        points = tuple(frame.to_level(body.local_to_world(v)) for v in shape.get_vertices())
        walls: list[Wall] = [PolygonWall(points)]
        if shape.radius > 0:
            walls.append(PolylineWall((*points, points[0]), 2.0 * shape.radius * k))
        return walls
    if isinstance(shape, pymunk.Circle):
        centre = frame.to_level(body.local_to_world(shape.offset))
        return [_disc(centre, shape.radius * k)]
    return []


def _disc(centre: Vec, radius: float) -> PolygonWall:
    """The regular CIRCLE_SIDES-gon that holds the disc (its sides touch the circle)."""
    outer = radius / math.cos(math.pi / CIRCLE_SIDES)
    return PolygonWall(
        tuple(
            (
                centre[0] + outer * math.cos(2 * math.pi * i / CIRCLE_SIDES),
                centre[1] + outer * math.sin(2 * math.pi * i / CIRCLE_SIDES),
            )
            for i in range(CIRCLE_SIDES)
        )
    )


def _obstacle_of(
    body: pymunk.Body, shapes: list[pymunk.Shape], frame: Frame
) -> tuple[Obstacle, Vec]:
    """A moving body as an obstacle (level units) and its footprint's centre in the
    body's frame (game units)."""
    k = frame.scale
    if len(shapes) == 1 and isinstance(shapes[0], pymunk.Circle):
        circle = shapes[0]
        centre: Vec = (float(circle.offset[0]), float(circle.offset[1]))
        shape: BoxShape | CircleShape = CircleShape(circle.radius * k)
    else:
        points = [p for s in shapes for p in _local_points(s)]
        x0 = min(x - r for x, _, r in points)
        x1 = max(x + r for x, _, r in points)
        y0 = min(y - r for _, y, r in points)
        y1 = max(y + r for _, y, r in points)
        centre = ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
        size = (max((x1 - x0) * k, 1e-3), max((y1 - y0) * k, 1e-3))
        shape = BoxShape(size, float(body.angle))
    at = frame.to_level(body.local_to_world(centre))
    return Obstacle(shape, (at,), speed=1.0), centre


def read_space(
    space: pymunk.Space,
    followers: Collection[pymunk.Body],
    target: pymunk.Body | None,
    scale: float,
    shape_filter: pymunk.ShapeFilter | None = None,
    include: ShapeTest | None = None,
    extra_points: Collection[Vec] = (),
    bounds: tuple[float, float, float, float] | None = None,
) -> SpaceLevel:
    """The level of `space` (module docstring) at `scale`. Its bounds (game units,
    x0, y0, x1, y1) are `bounds` when given, else everything read, the followers, the
    target and `extra_points` (a point target), with a margin."""
    static: list[pymunk.Shape] = []
    moving: dict[pymunk.Body, list[pymunk.Shape]] = {}
    skip = set(followers) | ({target} if target is not None else set())
    for shape in space.shapes:
        if not kept(shape, shape_filter, include):
            continue
        body = shape.body
        if body is None:
            continue
        if body.body_type == pymunk.Body.STATIC:
            static.append(shape)
        elif body not in skip:
            moving.setdefault(body, []).append(shape)
    if bounds is None:
        boxes = [s.bb for s in static] + [s.bb for shapes in moving.values() for s in shapes]
        boxes += [s.bb for b in skip for s in b.shapes]
        xs = [v for bb in boxes for v in (bb.left, bb.right)] + [p[0] for p in extra_points]
        ys = [v for bb in boxes for v in (bb.bottom, bb.top)] + [p[1] for p in extra_points]
        margin = MARGIN / scale  # game units
        bounds = (min(xs) - margin, min(ys) - margin, max(xs) + margin, max(ys) + margin)
    x0, y0, x1, y1 = bounds
    frame = Frame((x0, y0), scale)
    size = ((x1 - x0) * scale, (y1 - y0) * scale)
    walls = tuple(w for s in static for w in _walls_of(s, frame))
    obstacles, bodies = [], []
    for body, shapes in moving.items():
        obstacle, centre = _obstacle_of(body, shapes, frame)
        obstacles.append(obstacle)
        bodies.append(MovingBody(body, centre))
    level = Level(size, walls, (), tuple(obstacles))
    return SpaceLevel(level, frame, bounds, tuple(bodies), (len(space.bodies), len(space.shapes)))
