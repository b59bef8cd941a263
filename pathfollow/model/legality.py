"""World legality: what a well-formed scenario must also satisfy (docs/format.md, "Rules").

Shapes inside the world, agents that start clear of walls, obstacles and each other,
a player path clear of walls, known controller names, and a world the substep rule can
serve (pathfollow.model.substeps).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from pathfollow.base.errors import InputError as InputError
from pathfollow.base.errors import Problem as Problem
from pathfollow.base.errors import ScenarioError as ScenarioError
from pathfollow.base.geometry import (
    Piece,
    Vec,
)
from pathfollow.model.controller_names import CONTROLLER_NAMES
from pathfollow.model.reader import Reader
from pathfollow.model.substeps import (
    MAX_SUBSTEPS,
    Feature,
    closing_speed,
    features,
    required_substeps,
    speed_substeps,
    thinnest_allowed,
)
from pathfollow.model.types import (
    BoxWall,
    CircleShape,
    Follower,
    Obstacle,
    Player,
    PolylineWall,
    Scenario,
    Wall,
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


@dataclass(frozen=True)
class Parts:
    """The valid parts of a scenario, each with the key or index it has in the file: what
    the world rules can judge even when other values of the file are invalid (a part
    that is None or left out was reported already and is not judged)."""

    size: Vec | None
    player: Player | None
    followers: Sequence[tuple[str, Follower]]
    walls: Sequence[tuple[int, Wall]]
    obstacles: Sequence[tuple[int, Obstacle]]

    @classmethod
    def of(cls, s: Scenario, follower_keys: Sequence[str]) -> Parts:
        """Every part of a whole scenario."""
        return cls(
            s.size,
            s.player,
            list(zip(follower_keys, s.followers, strict=True)),
            list(enumerate(s.walls)),
            list(enumerate(s.obstacles)),
        )


def check_world_geometry(r: Reader, s: Scenario, follower_keys: Sequence[str]) -> None:
    """Inside-the-world and start-overlap rules on a whole scenario."""
    check_parts(r, Parts.of(s, follower_keys))


def check_parts(r: Reader, parts: Parts) -> None:
    """Inside-the-world and start-overlap rules on every valid part: a rule that needs a
    part that is missing (the world size, the player) is skipped."""
    if parts.size is not None:
        _check_inside(r, parts, parts.size)
    pieces = [(i, piece) for i, wall in parts.walls for piece in wall.pieces()]
    starts = [(i, ob.shape.footprint(ob.start)) for i, ob in parts.obstacles]
    agents: list[tuple[str, Player | Follower]] = [("player", parts.player)] if parts.player else []
    agents += list(parts.followers)
    for who, agent in agents:
        p, radius = agent.position, agent.radius
        if parts.size is not None and not _inside(p, parts.size, radius):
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

    if parts.player is not None:
        _check_distances(r, parts.player, parts.followers)

    for k, (who, first) in enumerate(parts.followers):
        for other, second in parts.followers[:k]:
            if math.dist(first.position, second.position) < first.radius + second.radius:
                r.fail(f"{who}.position", f"starts overlapping {other}")

    player = parts.player
    if player is not None and player.path:
        route = [player.position, *player.path]
        if player.loop:
            route.append(player.position)
        for j in range(1, len(route)):
            a, b = route[j - 1], route[j]
            where = f"player.path[{min(j - 1, len(player.path) - 1)}]"
            if parts.size is not None and not (_inside(b, parts.size, player.radius)):
                r.fail(where, f"the player at {b} (radius {player.radius:g}) leaves the world")
                break
            hit = next(
                (i for i, pc in pieces if pc.distance_to_segment(a, b) < player.radius), None
            )
            if hit is not None:
                r.fail(where, f"the player's path from {a} to {b} runs into walls[{hit}]")
                break


def _check_inside(r: Reader, parts: Parts, size: Vec) -> None:
    """Every wall point and every obstacle footprint along its path inside the world."""
    for i, wall in parts.walls:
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

    for i, ob in parts.obstacles:
        for j, p in enumerate(ob.path):
            if not _piece_inside(ob.shape.footprint(p), size):
                r.fail(
                    f"obstacles[{i}].path[{j}]", f"the obstacle at {p} reaches outside the world"
                )
                break


def _check_distances(r: Reader, player: Player, followers: Sequence[tuple[str, Follower]]) -> None:
    """Followers clear of the player's body, with a reach and follow distance outside it."""
    body = player.radius
    for who, f in followers:
        touching = f.radius + body  # units: centres closer than this overlap
        if math.dist(f.position, player.position) < touching:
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


def check_controller(r: Reader, name: str | None, key: str = "follower.controller") -> None:
    if name is not None and name not in CONTROLLER_NAMES:
        r.fail(key, f"unknown controller {name!r} (valid: {', '.join(CONTROLLER_NAMES)})")


def _fastest_speed_key(s: Scenario, follower_keys: Sequence[str]) -> str:
    """The speed key of the fastest body the closing speed counts (the first follower
    on a tie): a follower's max_speed, an obstacle's speed or the walking player's."""
    speeds = [
        (f.max_speed, f"{key}.max_speed") for key, f in zip(follower_keys, s.followers, strict=True)
    ]
    speeds += [(ob.speed, f"obstacles[{i}].speed") for i, ob in enumerate(s.obstacles)]
    if s.player.path:
        speeds.append((s.player.speed, "player.speed"))
    return max(speeds, key=lambda pair: pair[0])[1]


def _round_up(x: float) -> str:
    """`x` rounded up to 3 significant figures, so the value shown is enough."""
    if x <= 0.0:
        return "0"
    scale = 10.0 ** (math.floor(math.log10(x)) - 2)
    return f"{math.ceil(x / scale * (1 - 1e-12)) * scale:.3g}"


def _thin_feature(
    s: Scenario, feature: Feature, follower_keys: Sequence[str]
) -> tuple[str, str, float, float]:
    """(key, what, measure, scale) for a feature: the key that sets its thickness, how
    the reason names its measure, the measure (units) as that key gives it, and the
    measure per unit of half-width (1 for a radius, 2 for a full width)."""
    i, half = feature.index, feature.half_width
    if feature.kind == "player":
        return "player.radius", "the player's radius", half, 1.0
    if feature.kind == "follower":
        return f"{follower_keys[i]}.radius", "the follower's radius", half, 1.0
    if feature.kind == "obstacle":
        shape = s.obstacles[i].shape
        if isinstance(shape, CircleShape):
            return f"obstacles[{i}].circle.radius", "the obstacle's radius", shape.radius, 1.0
        return f"obstacles[{i}].box.size", "the obstacle's smaller side", min(shape.size), 2.0
    wall = s.walls[i]
    if isinstance(wall, PolylineWall):
        return f"walls[{i}].thickness", "the wall's thickness", wall.thickness, 2.0
    if isinstance(wall, BoxWall):
        return f"walls[{i}].box.size", "the wall's smaller side", min(wall.size), 2.0
    return f"walls[{i}].polygon", "the wall's smallest width", 2.0 * half, 2.0


def check_substeps(r: Reader, s: Scenario, follower_keys: Sequence[str]) -> None:
    """Refuse a world the substep rule cannot serve within MAX_SUBSTEPS (it would
    otherwise run too coarsely and tunnel), naming the cause: the fastest body's speed
    when the speeds alone need too many substeps, else every feature too thin for them,
    with the smallest thickness that works."""
    need = required_substeps(s)
    if need <= MAX_SUBSTEPS:
        return
    if speed_substeps(s) > MAX_SUBSTEPS:
        r.fail(
            _fastest_speed_key(s, follower_keys),
            f"this world needs {need} physics substeps per step at these speeds (closing "
            f"speed {closing_speed(s):g} units/s), more than the limit {MAX_SUBSTEPS} however "
            "thick its features: lower the speeds or shorten scenario.dt (docs/physics.md)",
        )
        return
    least = thinnest_allowed(s)  # half-width, units
    for feature in features(s):
        if feature.half_width >= least:
            continue
        key, what, measure, scale = _thin_feature(s, feature, follower_keys)
        lead = "too small" if scale == 1.0 else "too thin"  # a radius, or a width
        r.fail(
            key,
            f"{lead}: {what} is {measure:g} units; at this world's speeds and dt it must "
            f"be at least {_round_up(scale * least)} units (thinner needs more than "
            f"{MAX_SUBSTEPS} physics substeps per step, here {need}; docs/physics.md)",
        )
