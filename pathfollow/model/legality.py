"""World legality: what a well-formed scenario must also satisfy (docs/format.md, "Rules").

Shapes inside the world, agents that start clear of walls, obstacles and each other,
a player path clear of walls, known controller names, and a world the substep rule can
serve (pathfollow.model.substeps).
"""

from __future__ import annotations

import itertools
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
from pathfollow.base.motion import ScriptedPath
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
    Door,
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
    doors: Sequence[tuple[int, Door]] = ()

    @classmethod
    def of(cls, s: Scenario, follower_keys: Sequence[str]) -> Parts:
        """Every part of a whole scenario."""
        return cls(
            s.size,
            s.player,
            list(zip(follower_keys, s.followers, strict=True)),
            list(enumerate(s.walls)),
            list(enumerate(s.obstacles)),
            list(enumerate(s.doors)),
        )


def check_world_geometry(r: Reader, s: Scenario, follower_keys: Sequence[str]) -> None:
    """Inside-the-world and start-overlap rules on a whole scenario, and the player's
    walk against the doors (`check_player_doors`)."""
    check_parts(r, Parts.of(s, follower_keys))
    check_player_doors(r, s)


def check_parts(r: Reader, parts: Parts) -> None:
    """Inside-the-world and start-overlap rules on every valid part: a rule that needs a
    part that is missing (the world size, the player) is skipped. A door counts as a
    wall for the starts when it is shut at t = 0, and never for the player's route
    (`check_player_doors` judges that, on a whole scenario)."""
    if parts.size is not None:
        _check_inside(r, parts, parts.size)
    shut = [(f"doors[{i}]", p) for i, d in parts.doors if d.shut_at(0.0) for p in d.pieces()]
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
        door = next((k for k, piece in shut if piece.distance_to_segment(p, p) < radius), None)
        if door is not None:
            r.fail(f"{who}.position", f"the {who} at {p} starts overlapping {door}, shut at t = 0")
        hit = next((i for i, piece in starts if piece.distance_to_segment(p, p) < radius), None)
        if hit is not None:
            r.fail(f"{who}.position", f"the {who} at {p} starts overlapping obstacles[{hit}]")

    if parts.player is not None:
        _check_distances(r, parts.player, parts.followers)

    for who, other in _overlapping_pairs(parts.followers):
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


def check_player_doors(r: Reader, s: Scenario) -> None:
    """Refuse a scripted player who walks into a door while it is shut: the player is
    kinematic and would pass through it. Each door is followed step by step as the
    world shuts it (`player_meets_shut_door`), with the player its only body: the
    followers can only keep a door open longer, never shut it sooner."""
    player = s.player
    if not s.doors or not player.path:
        return  # a standing player can only keep a door open (it waits)
    script = player.script()
    legs = list(itertools.pairwise(script.points))
    steps = max(1, math.ceil(s.time_limit / s.dt - 1e-9))
    for j, door in enumerate(s.doors):
        if not any(door.overlaps(a, b, player.radius) for a, b in legs):
            continue  # the route never comes near the door
        t = player_meets_shut_door(door, script, player.radius, s.dt, steps)
        if t is not None:
            r.fail(
                f"doors[{j}].shut",
                f"the player walks into doors[{j}] at t = {t:.3f} s while it is shut (a "
                "scripted player is not stopped by doors: change its path, its delay or "
                "the intervals)",
            )


def player_meets_shut_door(
    door: Door, script: ScriptedPath, radius: float, dt: float, steps: int
) -> float | None:
    """The first step time (s) at which the player's disc, swept along its script over
    the step, overlaps `door` while the door is shut, or None; the door shuts as the
    world shuts it, at the start of a step at which it is due (`Door.shut_at`) and the
    player's disc is clear of it, and stays shut while it is due (sim/doors.py).

    The steps are followed only where they can matter: not while the door is open, not
    once the walk is over (the player then stands), and in a loop not for longer than
    one round of it in any one stretch of the door's state (every leg has been swept
    by then)."""
    delay, period = script.delay, script.period
    walks_until = delay + period if script.mode == "once" else math.inf
    edges = sorted({edge for span in door.shut for edge in span})
    shut = False
    k = 0
    stretch = (-1, 0)  # (the step a stretch of one state began, how many steps it may run)
    while k < steps:
        t = k * dt
        if t >= walks_until:
            return None  # the player stands from here on: it can only keep the door open
        if not door.shut_at(t):
            shut, stretch = False, (-1, 0)
            later = next((e for e in edges if e > t), math.inf)
            if not math.isfinite(later):
                return None
            k = max(k + 1, math.floor(later / dt) - 1)
            continue
        here = script.position(t)
        state = shut or not door.overlaps(here, here, radius)
        if state != shut or stretch[0] < 0:
            stretch = (k, math.ceil((max(0.0, delay - t) + period) / dt) + 2)
        shut = state
        if shut and door.overlaps(here, script.position((k + 1) * dt), radius):
            return t
        if k - stretch[0] > stretch[1]:  # a whole round in one state: skip to its end
            later = next((e for e in edges if e > t), math.inf)
            if not math.isfinite(later):
                return None
            k = max(k + 1, math.floor(later / dt) - 1)
            stretch = (-1, 0)
            continue
        k += 1
    return None


def _check_inside(r: Reader, parts: Parts, size: Vec) -> None:
    """Every wall point and every obstacle footprint along its path inside the world."""
    solids = [(f"walls[{i}]", wall) for i, wall in parts.walls]
    solids += [(f"doors[{i}]", door.wall) for i, door in parts.doors]
    for name, wall in solids:
        if isinstance(wall, PolylineWall):
            pts: Sequence[Vec] = wall.points
            shape_key = "polyline"
        elif isinstance(wall, BoxWall):
            pts, shape_key = wall.vertices(), "box"
        else:
            pts, shape_key = wall.points, "polygon"
        for j, p in enumerate(pts):
            if not _inside(p, size):
                where = f"{name}.{shape_key}" + (f"[{j}]" if shape_key != "box" else "")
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
        if f.follow_band is not None:
            _check_band(r, who, f, touching)
        _check_catch_up(r, who, f, f.band(body)[1])


def _check_catch_up(r: Reader, who: str, f: Follower, far: float) -> None:
    """The leash, the catch-up speed and the teleport distance: beyond the band, the
    speed no slower than `max_speed` and given with a leash."""
    if f.leash is not None and f.leash <= far:
        r.fail(f"{who}.leash", f"{f.leash:g} is inside the follow band (its far edge {far:g})")
    if f.catch_up_speed is not None:
        if f.leash is None:
            r.fail(f"{who}.catch_up_speed", "needs a leash: it is the speed beyond it")
        elif f.catch_up_speed < f.max_speed:
            r.fail(
                f"{who}.catch_up_speed",
                f"{f.catch_up_speed:g} is slower than max_speed {f.max_speed:g}",
            )
    if f.teleport_distance is not None:
        inner = max(far, f.leash or 0.0)
        if f.teleport_distance <= inner:
            r.fail(
                f"{who}.teleport_distance",
                f"{f.teleport_distance:g} is not beyond the band and the leash ({inner:g})",
            )


def _check_band(r: Reader, who: str, f: Follower, touching: float) -> None:
    """A follow band [near, far]: ordered, outside the player's body, round the follow
    distance, and not on a formation slot."""
    near, far = f.follow_band or (0.0, 0.0)
    key = f"{who}.follow_band"
    if f.offset is not None:
        r.fail(key, "a follower with an offset keeps to its slot: give it no band")
    elif near >= far:
        r.fail(key, f"near {near:g} must be less than far {far:g}")
    elif near < touching:
        r.fail(
            key,
            f"near {near:g} lies inside the player's body: at least {touching:g} "
            "(the follower's and the player's radii added)",
        )
    elif f.follow_distance is not None and not near <= f.follow_distance <= far:
        r.fail(key, f"follow_distance {f.follow_distance:g} lies outside [{near:g}, {far:g}]")


def _overlapping_pairs(followers: Sequence[tuple[str, Follower]]) -> list[tuple[str, str]]:
    """(key, earlier key) for each pair of followers whose discs start overlapping, in
    the order of the later one and then the earlier (a spatial hash of cells two of the
    largest radii wide: a crowd of thousands is checked in linear time)."""
    if not followers:
        return []
    cell = 2.0 * max(f.radius for _, f in followers)
    grid: dict[tuple[int, int], list[int]] = {}
    out = []
    for k, (who, first) in enumerate(followers):
        x, y = first.position
        ix, iy = int(x // cell), int(y // cell)
        near = sorted(
            j
            for gx in (ix - 1, ix, ix + 1)
            for gy in (iy - 1, iy, iy + 1)
            for j in grid.get((gx, gy), ())
        )
        for j in near:
            other, second = followers[j]
            if math.dist(first.position, second.position) < first.radius + second.radius:
                out.append((who, other))
        grid.setdefault((ix, iy), []).append(k)
    return out


def check_controller(r: Reader, name: str | None, key: str = "follower.controller") -> None:
    if name is not None and name not in CONTROLLER_NAMES:
        r.fail(key, f"unknown controller {name!r} (valid: {', '.join(CONTROLLER_NAMES)})")


def _fastest_speed_key(s: Scenario, follower_keys: Sequence[str]) -> str:
    """The speed key of the fastest body the closing speed counts (the first follower
    on a tie): a follower's max_speed, an obstacle's speed or the walking player's."""
    speeds = [
        (f.top_speed, f"{key}.{'max_speed' if f.top_speed == f.max_speed else 'catch_up_speed'}")
        for key, f in zip(follower_keys, s.followers, strict=True)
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
    kind = "door" if feature.kind == "door" else "wall"
    wall = s.doors[i].wall if kind == "door" else s.walls[i]
    key = f"{kind}s[{i}]"
    if isinstance(wall, PolylineWall):
        return f"{key}.thickness", f"the {kind}'s thickness", wall.thickness, 2.0
    if isinstance(wall, BoxWall):
        return f"{key}.box.size", f"the {kind}'s smaller side", min(wall.size), 2.0
    return f"{key}.polygon", f"the {kind}'s smallest width", 2.0 * half, 2.0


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
