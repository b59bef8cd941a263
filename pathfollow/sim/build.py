"""The pymunk bodies and shapes of one episode, built from a validated `Scenario`.

One pymunk 7 Space: static walls (pymunk Segments for polylines, Polys for boxes and
polygons), the implicit boundary, kinematic moving obstacles that follow their script
exactly (scripted.py moves them), the player (a kinematic circle moved exactly along
its script, or by the keyboard in `play`: followers collide with it and cannot push
it; walls and obstacles never touch it, its script being checked against the walls),
and every follower of the squad, a dynamic circle driven by its controller's velocity
command and by collision response only. Each wall and obstacle also gets its
query-only copies grown by the followers' radii (clearance.py).

Shapes are added to the space in one fixed order (walls, boundary, obstacles,
followers, player), so the same scenario always builds the same space.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymunk

from pathfollow.base.geometry import Capsule, ConvexPolygon, Piece
from pathfollow.base.motion import ScriptedPath
from pathfollow.model.scenario import BoxShape, Scenario
from pathfollow.model.substeps import BOUNDARY_RADIUS
from pathfollow.sim.categories import (
    CAT_FOLLOWER,
    CAT_OBSTACLE,
    CAT_WALL,
    FOLLOWER,
    OBSTACLE,
    PLAYER,
    WALL,
)
from pathfollow.sim.clearance import (
    OBSTACLE_COPIES,
    Grow,
    add_clearance,
    clearance_sets,
    grown_box,
    grown_circle,
    grown_poly,
    grown_segment,
)

COLLISION_SLOP = 0.002  # units: overlap pymunk tolerates before it pushes apart


@dataclass(frozen=True)
class Bodies:
    """What `build` made: the space, and its bodies and shapes by role."""

    space: pymunk.Space
    shape_labels: dict[pymunk.Shape, str]  # solid or player -> its name in messages
    clearance_sets: list[float]  # units grown, one set of query copies each
    obstacle_scripts: list[ScriptedPath]
    obstacle_bodies: list[pymunk.Body]
    follower_bodies: list[pymunk.Body]
    follower_shapes: list[pymunk.Shape]
    follower_index: dict[pymunk.Shape, int]  # a follower's shape -> its squad index
    player_script: ScriptedPath
    player_body: pymunk.Body


def build(scenario: Scenario) -> Bodies:
    """The space of `scenario`, with every body at its start."""
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.collision_slop = COLLISION_SLOP
    labels: dict[pymunk.Shape, str] = {}
    sets = clearance_sets(scenario)
    _build_walls(space, scenario, labels, sets)
    scripts, obstacles = _build_obstacles(space, scenario, labels, sets)
    followers, shapes, index = _build_followers(space, scenario)
    player_script = scenario.player.script()
    player = _build_player(space, scenario, player_script, labels)
    return Bodies(
        space, labels, sets, scripts, obstacles, followers, shapes, index, player_script, player
    )


def static_solid(shape: pymunk.Shape, label: str, labels: dict[pymunk.Shape, str]) -> pymunk.Shape:
    """`shape` made a static solid (a wall's, the boundary's or a door's): collision
    type WALL, the wall category, no friction or bounce, and its label."""
    shape.collision_type = WALL
    shape.filter = pymunk.ShapeFilter(categories=CAT_WALL)
    shape.friction = 0.0
    shape.elasticity = 0.0
    labels[shape] = label
    return shape


def _add_static(
    space: pymunk.Space, shape: pymunk.Shape, label: str, labels: dict[pymunk.Shape, str]
) -> None:
    space.add(static_solid(shape, label, labels))


def piece_shapes(body: pymunk.Body, piece: Piece) -> tuple[pymunk.Shape, Grow]:
    """A wall piece's pymunk shape on `body` (a Segment for a capsule, a Poly for a
    convex polygon) and how its clearance copies are grown."""
    if isinstance(piece, Capsule):
        a, b, r = piece.a, piece.b, piece.radius
        return pymunk.Segment(body, a, b, r), grown_segment(body, a, b, r)
    assert isinstance(piece, ConvexPolygon)
    vertices = list(piece.vertices)
    return pymunk.Poly(body, vertices), grown_poly(body, vertices)


def _build_walls(
    space: pymunk.Space, scenario: Scenario, labels: dict[pymunk.Shape, str], sets: list[float]
) -> None:
    static = space.static_body
    for index, piece in scenario.level.wall_pieces():
        shape, grown = piece_shapes(static, piece)
        _add_static(space, shape, f"walls[{index}]", labels)
        add_clearance(space, sets, grown)
    w, h = scenario.level.size
    r = BOUNDARY_RADIUS
    corners = [(-r, -r), (w + r, -r), (w + r, h + r), (-r, h + r)]
    for i in range(4):
        a, b = corners[i], corners[(i + 1) % 4]
        _add_static(space, pymunk.Segment(static, a, b, r), "boundary", labels)
        add_clearance(space, sets, grown_segment(static, a, b, r))


def _build_obstacles(
    space: pymunk.Space, scenario: Scenario, labels: dict[pymunk.Shape, str], sets: list[float]
) -> tuple[list[ScriptedPath], list[pymunk.Body]]:
    """One kinematic body per moving obstacle, at its script's start."""
    scripts: list[ScriptedPath] = []
    bodies: list[pymunk.Body] = []
    for i, ob in enumerate(scenario.level.obstacles):
        script = ob.script()
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        body.position = script.position(0.0)
        shape: pymunk.Shape
        grown: Grow
        if isinstance(ob.shape, BoxShape):
            body.angle = ob.shape.angle
            size = ob.shape.size
            shape = pymunk.Poly.create_box(body, size)
            grown = grown_box(body, size)
        else:
            radius = ob.shape.radius
            shape = pymunk.Circle(body, radius)
            grown = grown_circle(body, radius)
        shape.collision_type = OBSTACLE
        shape.filter = pymunk.ShapeFilter(categories=CAT_OBSTACLE)
        shape.friction = 0.0
        shape.elasticity = 0.0
        labels[shape] = f"obstacles[{i}]"
        space.add(body, shape)
        add_clearance(space, sets, grown, group=OBSTACLE_COPIES)
        scripts.append(script)
        bodies.append(body)
    return scripts, bodies


def _build_followers(
    space: pymunk.Space, scenario: Scenario
) -> tuple[list[pymunk.Body], list[pymunk.Shape], dict[pymunk.Shape, int]]:
    """One dynamic circle per follower (a squad's followers collide with each other)."""
    bodies: list[pymunk.Body] = []
    shapes: list[pymunk.Shape] = []
    index: dict[pymunk.Shape, int] = {}
    for i, f in enumerate(scenario.followers):
        body = pymunk.Body(mass=1.0, moment=math.inf)
        body.position = f.position
        shape = pymunk.Circle(body, f.radius)
        shape.collision_type = FOLLOWER
        shape.filter = pymunk.ShapeFilter(categories=CAT_FOLLOWER)
        shape.friction = 0.0
        shape.elasticity = 0.0
        space.add(body, shape)
        bodies.append(body)
        shapes.append(shape)
        index[shape] = i
    return bodies, shapes, index


def _build_player(
    space: pymunk.Space,
    scenario: Scenario,
    script: ScriptedPath,
    labels: dict[pymunk.Shape, str],
) -> pymunk.Body:
    """The player's kinematic circle at its script's start."""
    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    body.position = script.position(0.0)
    shape = pymunk.Circle(body, scenario.player.radius)
    shape.collision_type = PLAYER
    shape.filter = pymunk.ShapeFilter(categories=CAT_FOLLOWER)
    shape.friction = 0.0
    shape.elasticity = 0.0
    space.add(body, shape)
    labels[shape] = "player"
    return body
