"""World legality: what a well-formed scenario must also satisfy (docs/format.md, "Rules").

Shapes inside the world, agents that start clear of walls, obstacles and each other,
a player path clear of walls, known controller names, and a world the substep rule can
serve (pathfollow.model.substeps).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pathfollow.base.errors import InputError as InputError
from pathfollow.base.errors import Problem as Problem
from pathfollow.base.errors import ScenarioError as ScenarioError
from pathfollow.base.geometry import (
    Piece,
    Vec,
)
from pathfollow.model.controller_names import CONTROLLER_NAMES
from pathfollow.model.reader import Reader
from pathfollow.model.substeps import MAX_SUBSTEPS, required_substeps, thinnest_feature
from pathfollow.model.types import (
    BoxWall,
    Follower,
    Player,
    PolylineWall,
    Scenario,
)


def _inside(p: Vec, size: Vec, margin: float = 0.0) -> bool:
    tol = 1e-9
    return (
        margin - tol <= p[0] <= size[0] - margin + tol
        and margin - tol <= p[1] <= size[1] - margin + tol
    )


def _piece_inside(piece: Piece, size: Vec) -> bool:
    x0, y0, x1, y1 = piece.bounds()
    return _inside((x0, y0), size) and _inside((x1, y1), size)


def check_world_geometry(r: Reader, s: Scenario, follower_keys: Sequence[str]) -> None:
    """Inside-the-world and start-overlap rules; run only on structurally valid files."""
    size = s.size
    for i, wall in enumerate(s.walls):
        if isinstance(wall, PolylineWall):
            pts: Sequence[Vec] = wall.points
            shape_key = "polyline"
        elif isinstance(wall, BoxWall):
            pts, shape_key = wall.vertices(), "box"
        else:
            pts, shape_key = wall.points, "polygon"
        for j, p in enumerate(pts):
            if not _inside(p, size):
                where = f"walls[{i}].{shape_key}" + (f"[{j}]" if shape_key != "box" else "")
                r.fail(
                    where, f"point {p} lies outside the world [0, {size[0]:g}] x [0, {size[1]:g}]"
                )
                break

    for i, ob in enumerate(s.obstacles):
        for j, p in enumerate(ob.path):
            if not _piece_inside(ob.shape.footprint(p), size):
                r.fail(
                    f"obstacles[{i}].path[{j}]", f"the obstacle at {p} reaches outside the world"
                )
                break

    pieces = s.wall_pieces()
    starts = [(i, ob.shape.footprint(ob.start)) for i, ob in enumerate(s.obstacles)]
    agents: list[tuple[str, Player | Follower]] = [("player", s.player)]
    agents += list(zip(follower_keys, s.followers, strict=True))
    for who, agent in agents:
        p, radius = agent.position, agent.radius
        if not _inside(p, size, radius):
            r.fail(
                f"{who}.position", f"the {who} at {p} (radius {radius:g}) is not inside the world"
            )
            continue
        hit = next((i for i, piece in pieces if piece.distance_to_segment(p, p) < radius), None)
        if hit is not None:
            r.fail(f"{who}.position", f"the {who} at {p} starts overlapping walls[{hit}]")
        hit = next((i for i, piece in starts if piece.distance_to_segment(p, p) < radius), None)
        if hit is not None:
            r.fail(f"{who}.position", f"the {who} at {p} starts overlapping obstacles[{hit}]")

    body = s.player.radius
    for who, f in zip(follower_keys, s.followers, strict=True):
        touching = f.radius + body  # units: centres closer than this overlap
        if math.dist(f.position, s.player.position) < touching:
            r.fail(f"{who}.position", "starts overlapping the player")
        slot = math.hypot(*f.offset) if f.offset is not None else 0.0
        if f.reach_distance + slot <= touching:
            r.fail(
                f"{who}.reach_distance",
                f"{f.reach_distance:g} can never be reached: the player's body keeps the "
                f"follower's centre {touching:g} units from the player's (the radii added)",
            )
        if f.follow_distance is not None and f.follow_distance + slot < touching:
            r.fail(
                f"{who}.follow_distance",
                f"{f.follow_distance:g} lies inside the player's body: at least {touching:g} "
                "(the follower's and the player's radii added)",
            )

    for i, first in enumerate(s.followers):
        for j, second in enumerate(s.followers[:i]):
            if math.dist(first.position, second.position) < first.radius + second.radius:
                r.fail(f"followers[{i}].position", f"starts overlapping followers[{j}]")

    player = s.player
    if player.path:
        route = [player.position, *player.path]
        if player.loop:
            route.append(player.position)
        for j in range(1, len(route)):
            a, b = route[j - 1], route[j]
            where = f"player.path[{min(j - 1, len(player.path) - 1)}]"
            if not (_inside(b, size, player.radius)):
                r.fail(where, f"the player at {b} (radius {player.radius:g}) leaves the world")
                break
            hit = next(
                (i for i, pc in pieces if pc.distance_to_segment(a, b) < player.radius), None
            )
            if hit is not None:
                r.fail(where, f"the player's path from {a} to {b} runs into walls[{hit}]")
                break


def check_controller(r: Reader, name: str | None, key: str = "follower.controller") -> None:
    if name is not None and name not in CONTROLLER_NAMES:
        r.fail(key, f"unknown controller {name!r} (valid: {', '.join(CONTROLLER_NAMES)})")


def check_substeps(r: Reader, s: Scenario, follower_keys: Sequence[str]) -> None:
    """Refuse a world the substep rule cannot serve within MAX_SUBSTEPS (it would
    otherwise run too coarsely and tunnel), naming the fastest follower's max_speed."""
    need = required_substeps(s)
    if need <= MAX_SUBSTEPS:
        return
    fastest = max(range(len(s.followers)), key=lambda i: s.followers[i].max_speed)
    r.fail(
        f"{follower_keys[fastest]}.max_speed",
        f"this world needs {need} physics substeps per step, more than the limit "
        f"{MAX_SUBSTEPS}: lower the speeds, thicken the thinnest feature "
        f"({thinnest_feature(s):g} units) or shorten scenario.dt (docs/physics.md)",
    )
