"""Scenario files: TOML -> validated, immutable `Scenario` (contracts.md, section 2).

The file is read with the standard library's `tomllib`. Validation is strict, in the
spirit of the design notes ("HighwayEnv's typo-swallowing config dicts are the
anti-pattern"): unknown keys are errors, numbers must be finite, shapes must lie inside
the world, polygons must be convex, paths need two points, and neither agent may start
inside a wall or an obstacle. Every problem names the file, the key path and the reason
(`complex.toml: walls[3].box.size: expected 2 positive numbers, got [4.0]`), and the
loader reports all the problems it finds, not only the first.

Angles are degrees in files and radians in the dataclasses. Format v1.1 (squads) adds
`[[followers]]`, an alternative to `[follower]` with an optional formation `offset`;
v1.2 adds `[expect]`, what a regression test of the scenario checks (testing.py).
"""

from __future__ import annotations

import itertools
import math
import reprlib
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from pathfollow.base.geometry import (
    Capsule,
    ConvexPolygon,
    Piece,
    Vec,
    box_vertices,
    counter_clockwise,
    is_convex,
)
from pathfollow.base.motion import ScriptedPath

DEFAULT_DT = 1.0 / 60.0  # s: physics step (contracts.md section 1)
MAX_DT = 0.1  # s: a coarser step is not a simulation of moving bodies any more
MAX_WORLD_SIZE = 1.0e5  # units: far past any game level; keeps float precision sane
MAX_BOIDS = 100_000  # count: memory guard for the flock arrays
MAX_STEPS = 10**9  # physics steps: guard on time_limit / dt
T = TypeVar("T")

BUNDLED_DIR = Path(__file__).resolve().parent.parent / "scenarios"


# ----------------------------------------------------------------------------- values


@dataclass(frozen=True)
class PolylineWall:
    """A chain of capsules of radius thickness/2 (pymunk Segments), round joints."""

    points: tuple[Vec, ...]
    thickness: float  # units

    def pieces(self) -> tuple[Piece, ...]:
        r = self.thickness / 2.0
        return tuple(Capsule(a, b, r) for a, b in itertools.pairwise(self.points))


@dataclass(frozen=True)
class BoxWall:
    center: Vec
    size: Vec  # units: width, height
    angle: float  # radians, counter-clockwise

    def vertices(self) -> tuple[Vec, ...]:
        return box_vertices(self.center, self.size, self.angle)

    def pieces(self) -> tuple[Piece, ...]:
        return (ConvexPolygon(self.vertices()),)


@dataclass(frozen=True)
class PolygonWall:
    points: tuple[Vec, ...]  # as in the file, either winding

    def pieces(self) -> tuple[Piece, ...]:
        return (ConvexPolygon(counter_clockwise(self.points)),)


Wall = PolylineWall | BoxWall | PolygonWall


@dataclass(frozen=True)
class BoxShape:
    size: Vec  # units
    angle: float  # radians

    def footprint(self, at: Vec) -> Piece:
        return ConvexPolygon(box_vertices(at, self.size, self.angle))

    @property
    def bounding_radius(self) -> float:
        """Radius of the smallest circle about the centre holding the box (units)."""
        return math.hypot(*self.size) / 2.0


@dataclass(frozen=True)
class CircleShape:
    radius: float  # units

    def footprint(self, at: Vec) -> Piece:
        return Capsule(at, at, self.radius)

    @property
    def bounding_radius(self) -> float:
        return self.radius


@dataclass(frozen=True)
class Obstacle:
    """A kinematic obstacle that follows `path` at `speed`, starting at path[0]."""

    shape: BoxShape | CircleShape
    path: tuple[Vec, ...]
    speed: float  # units/s
    loop: bool  # False: back and forth; True: closed loop

    def script(self) -> ScriptedPath:
        """Its motion: where it is at every time (the world snaps it onto this)."""
        return ScriptedPath(self.path, self.speed, "loop" if self.loop else "bounce")


@dataclass(frozen=True)
class Player:
    position: Vec
    radius: float  # units
    speed: float  # units/s
    path: tuple[Vec, ...]  # waypoints walked in order from `position`; () stands still
    loop: bool


@dataclass(frozen=True)
class Follower:
    position: Vec
    radius: float  # units
    max_speed: float  # units/s
    reach_distance: float  # units, centre to centre
    controller: str | None
    offset: Vec | None = None  # units: formation slot relative to the player (v1.1)


@dataclass(frozen=True)
class FlockParams:
    """Paper Table 1 and section 3 (Harsadi et al. 2021)."""

    count: int = 70
    speed: float = 3.0  # units/s
    max_speed: float = 5.0  # units/s
    separation: float = 6.0
    alignment: float = 2.0
    cohesion: float = 5.0
    avoidance: float = 2.0
    goal: float = 1.0
    swarm_radius: float = 15.0  # units
    bounds: Vec = (35.0, 35.0)  # units
    # Where the paper is silent (documented in flock.py):
    neighbour_radius: float = 3.0  # units: cohesion and alignment act within this
    separation_radius: float = 1.0  # units: separation acts within this
    spawn_radius: float = 2.0  # units: boids start in a disc this wide around the follower
    anchor: str = "follower"  # what the swarm radius is measured from: follower|player|spawn
    avoid_range: float = 2.0  # units: obstacle repulsion starts this close
    max_force: float = 10.0  # units/s^2: cap on each rule's steering force
    containment: float = 10.0  # weight that steers boids back inside radius and bounds
    max_neighbours: int = 12  # count: neighbours a boid heeds at most (topological)


@dataclass(frozen=True)
class PotentialParams:
    """Paper section 3.1: field of radius 30 around the player, rings 5 wide."""

    k_attract: float = 1.0  # 1/s: F_att = k1 * rho
    radius: float = 30.0  # units
    range: float = 5.0  # units


@dataclass(frozen=True)
class Expect:
    """Format v1.2 `[expect]`: what a regression test of this scenario checks
    (pathfollow.testing.checks, the pytest plugin). Empty tuples mean the scenario's own."""

    controllers: tuple[str, ...] = ()  # () -> the scenario's controller, else the default
    seeds: tuple[int, ...] = ()  # () -> (scenario.seed,)
    reached: bool = True
    max_time: float | None = None  # s of simulated time to reach the player
    max_penetration: float = 0.1  # units
    no_tunnelling: bool = True


@dataclass(frozen=True)
class Scenario:
    name: str
    size: Vec  # units: W, H
    player: Player
    follower: Follower
    description: str = ""
    dt: float = DEFAULT_DT  # s
    time_limit: float = 60.0  # s
    seed: int = 0
    flock: FlockParams = field(default_factory=FlockParams)
    potential: PotentialParams = field(default_factory=PotentialParams)
    walls: tuple[Wall, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    source: str = "<memory>"  # the file it came from, for messages
    followers: tuple[Follower, ...] = ()  # v1.1 squads; () means the one `follower`
    expect: Expect | None = None  # v1.2 regression expectations

    @property
    def squad(self) -> tuple[Follower, ...]:
        """Every follower: the [[followers]] of a v1.1 file, else the one [follower]."""
        return self.followers or (self.follower,)

    def wall_pieces(self) -> tuple[tuple[int, Piece], ...]:
        """Every convex piece of every wall, with the index of its wall."""
        return tuple((i, p) for i, w in enumerate(self.walls) for p in w.pieces())


# ----------------------------------------------------------------------------- errors


@dataclass(frozen=True)
class Problem:
    file: str
    key: str
    reason: str

    def __str__(self) -> str:
        return f"{self.file}: {self.key}: {self.reason}"


class ScenarioError(ValueError):
    """A scenario file (or override) is invalid. `problems` lists every finding."""

    def __init__(self, problems: Sequence[Problem]) -> None:
        self.problems = tuple(problems)
        super().__init__("\n".join(str(p) for p in self.problems))

    @classmethod
    def single(cls, file: str, key: str, reason: str) -> ScenarioError:
        return cls([Problem(file, key, reason)])


# ----------------------------------------------------------------------------- reading


_SHORT_REPR = reprlib.Repr()
_SHORT_REPR.maxlevel, _SHORT_REPR.maxlist, _SHORT_REPR.maxdict = 3, 6, 4
_SHORT_REPR.maxstring = _SHORT_REPR.maxother = 40


def _show(value: Any) -> str:
    """A short repr for messages: bounded in length and nesting depth."""
    return _SHORT_REPR.repr(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _finite_float(value: Any) -> float | None:
    """The value as a finite float; None for non-numbers, NaN, inf and huge integers."""
    if not _is_number(value):
        return None
    try:
        x = float(value)
    except OverflowError:  # a TOML integer beyond float range
        return None
    return x if math.isfinite(x) else None


class _Reader:
    """Collects problems while converting raw TOML values, each under its key path."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.problems: list[Problem] = []

    def fail(self, key: str, reason: str) -> None:
        self.problems.append(Problem(self.file, key, reason))

    def table(
        self, raw: Any, key: str, allowed: Iterable[str], required: Iterable[str] = ()
    ) -> dict[str, Any] | None:
        if not isinstance(raw, dict):
            self.fail(key, f"expected a table, got {_show(raw)}")
            return None
        allowed = set(allowed)
        for name in raw:
            if name not in allowed:
                shown = name if isinstance(name, str) and name.strip() else repr(name)
                where = f"{key}.{shown}" if key else shown
                self.fail(where, f"unknown key (allowed: {', '.join(sorted(allowed))})")
        for name in required:
            if name not in raw:
                self.fail(f"{key}.{name}" if key else name, "required key is missing")
        return raw

    def number(
        self,
        table: Mapping[str, Any],
        name: str,
        key: str,
        default: float | None = None,
        *,
        low: float | None = None,
        low_open: bool = False,
        high: float | None = None,
    ) -> float | None:
        """A finite number in [low, high] (or (low, high] with `low_open`)."""
        if name not in table:
            return default
        return self.number_value(
            table[name], f"{key}.{name}", low=low, low_open=low_open, high=high
        )

    def number_value(
        self,
        value: Any,
        key: str,
        *,
        low: float | None = None,
        low_open: bool = False,
        high: float | None = None,
    ) -> float | None:
        if not _is_number(value):
            self.fail(key, f"expected a number, got {_show(value)}")
            return None
        x = _finite_float(value)
        if x is None:
            self.fail(key, f"expected a finite number, got {_show(value)}")
            return None
        if low is not None and (x < low or (low_open and x == low)):
            bound = f"> {low:g}" if low_open else f">= {low:g}"
            self.fail(key, f"expected a number {bound}, got {_show(value)}")
            return None
        if high is not None and x > high:
            self.fail(key, f"expected a number <= {high:g}, got {_show(value)}")
            return None
        return x

    def integer(
        self, table: Mapping[str, Any], name: str, key: str, default: int, *, low: int, high: int
    ) -> int | None:
        if name not in table:
            return default
        value = table[name]
        where = f"{key}.{name}"
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(where, f"expected an integer, got {_show(value)}")
            return None
        if not low <= value <= high:
            self.fail(where, f"expected an integer in [{low}, {high}], got {_show(value)}")
            return None
        return value

    def boolean(self, table: Mapping[str, Any], name: str, key: str, default: bool) -> bool | None:
        if name not in table:
            return default
        value = table[name]
        if not isinstance(value, bool):
            self.fail(f"{key}.{name}", f"expected true or false, got {_show(value)}")
            return None
        return value

    def string(
        self, table: Mapping[str, Any], name: str, key: str, default: str | None
    ) -> str | None:
        if name not in table:
            return default
        value = table[name]
        if not isinstance(value, str):
            self.fail(f"{key}.{name}", f"expected a string, got {_show(value)}")
            return None
        return value

    def pair(self, value: Any, key: str, *, positive: bool = False) -> Vec | None:
        what = "2 positive numbers" if positive else "2 finite numbers"
        if (
            not isinstance(value, list)
            or len(value) != 2
            or not all(_finite_float(v) is not None for v in value)
            or (positive and not all(float(v) > 0 for v in value))
        ):
            self.fail(key, f"expected {what}, got {_show(value)}")
            return None
        return (float(value[0]), float(value[1]))

    def points(self, value: Any, key: str, minimum: int) -> tuple[Vec, ...] | None:
        if not isinstance(value, list):
            self.fail(key, f"expected a list of [x, y] points, got {_show(value)}")
            return None
        if len(value) < minimum:
            self.fail(key, f"expected at least {minimum} points, got {len(value)}")
            return None
        out: list[Vec] = []
        for i, item in enumerate(value):
            p = self.pair(item, f"{key}[{i}]")
            if p is None:
                return None
            out.append(p)
        return tuple(out)


# ----------------------------------------------------------------------------- sections

_TOP = {
    "scenario",
    "player",
    "follower",
    "followers",
    "flock",
    "potential",
    "walls",
    "obstacles",
    "expect",
}
_EXPECT_KEYS = set(Expect.__dataclass_fields__)
_SCENARIO_KEYS = {"name", "description", "size", "dt", "time_limit", "seed"}
_PLAYER_KEYS = {"position", "radius", "speed", "path", "loop"}
_FOLLOWER_KEYS = {"position", "radius", "max_speed", "reach_distance", "controller"}
_FLOCK_KEYS = set(FlockParams.__dataclass_fields__)
_POTENTIAL_KEYS = set(PotentialParams.__dataclass_fields__)
_POSITIVE_PARAMS = {
    "k_attract",
    "radius",
    "range",
    "max_speed",
    "swarm_radius",
    "neighbour_radius",
    "separation_radius",
    "spawn_radius",
    "avoid_range",
    "max_force",
}
ANCHORS = ("follower", "player", "spawn")
_WALL_SHAPES = ("polyline", "box", "polygon")
_OBSTACLE_SHAPES = ("box", "circle")


def _one_shape(r: _Reader, table: dict[str, Any], key: str, shapes: Sequence[str]) -> str | None:
    present = [s for s in shapes if s in table]
    if len(present) != 1:
        found = ", ".join(present) if present else "none"
        r.fail(key, f"expected exactly one shape key of {', '.join(shapes)}; found {found}")
        return None
    return present[0]


def _read_wall(r: _Reader, raw: Any, key: str) -> Wall | None:
    table = r.table(raw, key, (*_WALL_SHAPES, "thickness"))
    if table is None:
        return None
    shape = _one_shape(r, table, key, _WALL_SHAPES)
    if shape is None:
        return None
    if shape != "polyline" and "thickness" in table:
        r.fail(f"{key}.thickness", f"only a polyline wall has a thickness, not a {shape}")
        return None
    if shape == "polyline":
        pts = r.points(table["polyline"], f"{key}.polyline", 2)
        thickness = r.number(table, "thickness", key, 1.0, low=0.0, low_open=True)
        if pts is None or thickness is None:
            return None
        return PolylineWall(pts, thickness)
    if shape == "box":
        box = r.table(table["box"], f"{key}.box", ("center", "size", "angle"), ("center", "size"))
        if box is None or "center" not in box or "size" not in box:
            return None
        center = r.pair(box["center"], f"{key}.box.center")
        size = r.pair(box["size"], f"{key}.box.size", positive=True)
        angle = r.number(box, "angle", f"{key}.box", 0.0)
        if center is None or size is None or angle is None:
            return None
        return BoxWall(center, size, math.radians(angle))
    pts = r.points(table["polygon"], f"{key}.polygon", 3)
    if pts is None:
        return None
    if not is_convex(pts):
        r.fail(f"{key}.polygon", "polygon must be convex, simple and of non-zero area")
        return None
    return PolygonWall(pts)


def _read_obstacle(r: _Reader, raw: Any, key: str) -> Obstacle | None:
    table = r.table(raw, key, (*_OBSTACLE_SHAPES, "path", "speed", "loop"), ("path", "speed"))
    if table is None:
        return None
    kind = _one_shape(r, table, key, _OBSTACLE_SHAPES)
    shape: BoxShape | CircleShape | None = None
    if kind == "box":
        box = r.table(table["box"], f"{key}.box", ("size", "angle"), ("size",))
        if box is not None and "size" in box:
            size = r.pair(box["size"], f"{key}.box.size", positive=True)
            angle = r.number(box, "angle", f"{key}.box", 0.0)
            if size is not None and angle is not None:
                shape = BoxShape(size, math.radians(angle))
    elif kind == "circle":
        circle = r.table(table["circle"], f"{key}.circle", ("radius",), ("radius",))
        if circle is not None and "radius" in circle:
            radius = r.number(circle, "radius", f"{key}.circle", low=0.0, low_open=True)
            if radius is not None:
                shape = CircleShape(radius)
    path = r.points(table["path"], f"{key}.path", 2) if "path" in table else None
    speed = r.number(table, "speed", key, low=0.0, low_open=True) if "speed" in table else None
    loop = r.boolean(table, "loop", key, False)
    if shape is None or path is None or speed is None or loop is None:
        return None
    if _path_length(path, loop) <= 0.0:
        r.fail(f"{key}.path", "path has zero length; an obstacle that stands still is a wall")
        return None
    return Obstacle(shape, path, speed, loop)


def _path_length(points: Sequence[Vec], loop: bool) -> float:
    pts = [*points, points[0]] if loop else list(points)
    return sum(math.dist(a, b) for a, b in itertools.pairwise(pts))


def _read_params(r: _Reader, raw: Any, key: str, cls: type[T], allowed: set[str]) -> T | None:
    """Read a table of optional parameters whose defaults live on dataclass `cls`."""
    default = cls()
    table = r.table(raw, key, allowed)
    if table is None:
        return None
    values: dict[str, Any] = {}
    ok = True
    for name in cls.__dataclass_fields__:  # type: ignore[attr-defined]
        current = getattr(default, name)
        if name == "count":
            v: Any = r.integer(table, name, key, current, low=0, high=MAX_BOIDS)
        elif name == "max_neighbours":
            v = r.integer(table, name, key, current, low=1, high=MAX_BOIDS)
        elif name == "anchor":
            v = r.string(table, name, key, current)
            if v is not None and v not in ANCHORS:
                r.fail(f"{key}.anchor", f"expected one of {', '.join(ANCHORS)}, got {v!r}")
                v = None
        elif name == "bounds":
            v = r.pair(table[name], f"{key}.{name}", positive=True) if name in table else current
        elif name in _POSITIVE_PARAMS:
            v = r.number(table, name, key, current, low=0.0, low_open=True)
        else:
            v = r.number(table, name, key, current, low=0.0)
        ok = ok and v is not None
        values[name] = v
    return cls(**values) if ok else None


def _inside(p: Vec, size: Vec, margin: float = 0.0) -> bool:
    tol = 1e-9
    return (
        margin - tol <= p[0] <= size[0] - margin + tol
        and margin - tol <= p[1] <= size[1] - margin + tol
    )


def _piece_inside(piece: Piece, size: Vec) -> bool:
    x0, y0, x1, y1 = piece.bounds()
    return _inside((x0, y0), size) and _inside((x1, y1), size)


def _check_world_geometry(r: _Reader, s: Scenario) -> None:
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
    starts = [(i, ob.shape.footprint(ob.path[0])) for i, ob in enumerate(s.obstacles)]
    agents: list[tuple[str, Player | Follower]] = [("player", s.player)]
    if s.followers:
        agents += [(f"followers[{i}]", f) for i, f in enumerate(s.followers)]
    else:
        agents.append(("follower", s.follower))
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


def _check_controller(r: _Reader, name: str | None, key: str = "follower.controller") -> None:
    if name is None:
        return
    from pathfollow.agents.controllers import controller_names  # lazy: controllers import scenario

    if name not in controller_names():
        r.fail(
            key,
            f"unknown controller {name!r} (valid: {', '.join(controller_names())})",
        )


def _read_follower(r: _Reader, raw: Any, key: str, with_offset: bool) -> Follower | None:
    allowed = _FOLLOWER_KEYS | ({"offset"} if with_offset else set())
    fo = r.table(raw, key, allowed, ("position",))
    if fo is None or "position" not in fo:
        return None
    position = r.pair(fo["position"], f"{key}.position")
    radius = r.number(fo, "radius", key, 0.5, low=0.0, low_open=True)
    speed = r.number(fo, "max_speed", key, 5.0, low=0.0, low_open=True)
    reach = r.number(fo, "reach_distance", key, 1.5, low=0.0, low_open=True)
    controller = r.string(fo, "controller", key, None)
    offset = r.pair(fo["offset"], f"{key}.offset") if "offset" in fo else None
    if controller is not None:
        _check_controller(r, controller, f"{key}.controller")
    if None in (position, radius, speed, reach) or ("offset" in fo and offset is None):
        return None
    return Follower(position, radius, speed, reach, controller, offset)  # type: ignore[arg-type]


def _read_expect(r: _Reader, raw: Any) -> Expect | None:
    ex = r.table(raw, "expect", _EXPECT_KEYS)
    if ex is None:
        return None
    ok = True
    controllers: tuple[str, ...] = ()
    if "controllers" in ex:
        names = ex["controllers"]
        if (
            not isinstance(names, list)
            or not names
            or not all(isinstance(n, str) for n in names)
            or len(set(names)) != len(names)
        ):
            r.fail("expect.controllers", f"expected distinct controller names, got {_show(names)}")
            ok = False
        else:
            for i, name in enumerate(names):
                _check_controller(r, name, f"expect.controllers[{i}]")
            controllers = tuple(names)
    seeds: tuple[int, ...] = ()
    if "seeds" in ex:
        values = ex["seeds"]
        if (
            not isinstance(values, list)
            or not values
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in values)
            or not all(0 <= v < 2**63 for v in values)
            or len(set(values)) != len(values)
        ):
            r.fail("expect.seeds", f"expected distinct integers >= 0, got {_show(values)}")
            ok = False
        else:
            seeds = tuple(values)
    reached = r.boolean(ex, "reached", "expect", True)
    max_time = r.number(ex, "max_time", "expect", None, low=0.0, low_open=True)
    if max_time is not None and reached is False:
        r.fail("expect.max_time", "a time to reach needs reached = true")
        ok = False
    max_penetration = r.number(ex, "max_penetration", "expect", 0.1, low=0.0)
    no_tunnelling = r.boolean(ex, "no_tunnelling", "expect", True)
    if not ok or None in (reached, max_penetration, no_tunnelling):
        return None
    return Expect(
        controllers,
        seeds,
        bool(reached),
        max_time,
        float(max_penetration),  # type: ignore[arg-type]
        bool(no_tunnelling),
    )


def parse_scenario(raw: Any, source: str = "<memory>") -> Scenario:
    """Validate a raw TOML document (as from `tomllib`) and build the `Scenario`."""
    r = _Reader(source)
    top = r.table(raw, "", _TOP, ("scenario", "player"))
    one_follower_table = top is not None and ("follower" in top) != ("followers" in top)
    if top is not None and not one_follower_table:
        both = "follower" in top
        r.fail(
            "follower",
            "give [follower] or [[followers]], not both"
            if both
            else "required key is missing (or give [[followers]])",
        )
    if top is None or not {"scenario", "player"} <= top.keys() or not one_follower_table:
        raise ScenarioError(r.problems)

    meta = r.table(top["scenario"], "scenario", _SCENARIO_KEYS, ("name", "size")) or {}
    name = r.string(meta, "name", "scenario", None)
    description = r.string(meta, "description", "scenario", "")
    size = r.pair(meta["size"], "scenario.size", positive=True) if "size" in meta else None
    if size is not None and max(size) > MAX_WORLD_SIZE:
        r.fail("scenario.size", f"expected sides <= {MAX_WORLD_SIZE:g}, got {list(size)}")
        size = None
    dt = r.number(meta, "dt", "scenario", DEFAULT_DT, low=0.0, low_open=True, high=MAX_DT)
    time_limit = r.number(meta, "time_limit", "scenario", 60.0, low=0.0, low_open=True)
    seed = r.integer(meta, "seed", "scenario", 0, low=0, high=2**63 - 1)
    if dt is not None and time_limit is not None and time_limit / dt > MAX_STEPS:
        r.fail("scenario.time_limit", f"time_limit / dt exceeds {MAX_STEPS:g} steps")
        time_limit = None

    pl = r.table(top["player"], "player", _PLAYER_KEYS, ("position",)) or {}
    p_pos = r.pair(pl["position"], "player.position") if "position" in pl else None
    p_radius = r.number(pl, "radius", "player", 0.5, low=0.0, low_open=True)
    p_speed = r.number(pl, "speed", "player", 3.0, low=0.0)
    p_path = r.points(pl["path"], "player.path", 2) if "path" in pl else ()
    p_loop = r.boolean(pl, "loop", "player", False)
    if p_loop and p_path == ():
        r.fail("player.loop", "loop = true needs a path")

    squad: list[Follower | None] = []
    if "follower" in top:
        squad.append(_read_follower(r, top["follower"], "follower", with_offset=False))
    elif not isinstance(top["followers"], list) or not top["followers"]:
        r.fail("followers", "expected a non-empty array of tables ([[followers]])")
    else:
        squad = [
            _read_follower(r, f, f"followers[{i}]", with_offset=True)
            for i, f in enumerate(top["followers"])
        ]

    flock = _read_params(r, top.get("flock", {}), "flock", FlockParams, _FLOCK_KEYS)
    potential = _read_params(
        r, top.get("potential", {}), "potential", PotentialParams, _POTENTIAL_KEYS
    )
    if flock is not None and flock.speed > flock.max_speed:
        r.fail("flock.speed", "the cruise speed must not exceed flock.max_speed")
    if potential is not None and potential.range > potential.radius:
        r.fail("potential.range", "the ring width must not exceed the field radius")

    walls: list[Wall | None] = []
    raw_walls = top.get("walls", [])
    if not isinstance(raw_walls, list):
        r.fail("walls", "expected an array of tables ([[walls]])")
    else:
        walls = [_read_wall(r, w, f"walls[{i}]") for i, w in enumerate(raw_walls)]
    obstacles: list[Obstacle | None] = []
    raw_obs = top.get("obstacles", [])
    if not isinstance(raw_obs, list):
        r.fail("obstacles", "expected an array of tables ([[obstacles]])")
    else:
        obstacles = [_read_obstacle(r, o, f"obstacles[{i}]") for i, o in enumerate(raw_obs)]

    expect = _read_expect(r, top["expect"]) if "expect" in top else None

    if r.problems:
        raise ScenarioError(r.problems)
    assert name is not None and size is not None and p_pos is not None
    assert None not in (dt, time_limit, seed, p_radius, p_speed, p_path, p_loop)
    assert None not in (flock, potential) and squad and None not in squad
    followers = tuple(f for f in squad if f is not None)
    scenario = Scenario(
        name=name,
        description=description or "",
        size=size,
        dt=float(dt),  # type: ignore[arg-type]
        time_limit=float(time_limit),  # type: ignore[arg-type]
        seed=int(seed),  # type: ignore[arg-type]
        player=Player(p_pos, p_radius, p_speed, p_path, bool(p_loop)),  # type: ignore[arg-type]
        follower=followers[0],
        followers=followers if "followers" in top else (),
        flock=flock,  # type: ignore[arg-type]
        potential=potential,  # type: ignore[arg-type]
        walls=tuple(w for w in walls if w is not None),
        obstacles=tuple(o for o in obstacles if o is not None),
        source=source,
        expect=expect,
    )
    _check_world_geometry(r, scenario)
    if r.problems:
        raise ScenarioError(r.problems)
    return scenario


# ----------------------------------------------------------------------------- files


def resolve_scenario_path(name: str | Path) -> Path:
    """A path as given, or the name of a bundled scenario (`moving` or `moving.toml`)."""
    path = Path(name)
    if path.exists():
        return path
    stem = path.name if path.suffix == ".toml" else f"{path.name}.toml"
    bundled = BUNDLED_DIR / stem
    if path.parent == Path(".") and bundled.exists():
        return bundled
    return path


def bundled_scenarios() -> list[Path]:
    return sorted(BUNDLED_DIR.glob("*.toml"))


def read_toml(path: Path, label: str) -> dict[str, Any]:
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ScenarioError.single(label, "<file>", "no such file") from None
    except IsADirectoryError:
        raise ScenarioError.single(label, "<file>", "is a directory, not a scenario file") from None
    except OSError as exc:
        raise ScenarioError.single(label, "<file>", f"cannot read: {exc.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError.single(label, "<toml>", f"not UTF-8 text (byte {exc.start})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError.single(label, "<toml>", f"invalid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError.single(label, "<toml>", "invalid TOML: nested too deeply") from None


def load_scenario(path: str | Path, overrides: Sequence[str] = ()) -> Scenario:
    """Read, override (`KEY=VALUE` dotted paths) and validate a scenario file."""
    resolved = resolve_scenario_path(path)
    label = str(path)
    raw = read_toml(resolved, label)
    apply_overrides(raw, overrides, label)
    return parse_scenario(raw, label)


# ----------------------------------------------------------------------------- --set


def _parse_key_path(key: str) -> list[str | int] | None:
    parts: list[str | int] = []
    for token in key.split("."):
        name, _, rest = token.partition("[")
        if not name:
            return None
        parts.append(name)
        while rest:
            index, sep, rest = rest.partition("]")
            if not sep or not index.isdigit() or (rest and not rest.startswith("[")):
                return None
            parts.append(int(index))
            rest = rest[1:]
    return parts or None


def _parse_value(text: str) -> Any:
    """A TOML value (`4`, `true`, `[1, 2]`, `"x"`); anything else is taken as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError):
        return text


def apply_overrides(raw: dict[str, Any], overrides: Sequence[str], label: str) -> None:
    """Apply `--set KEY=VALUE` overrides in place; the result is validated like the file."""
    for item in overrides:
        key, sep, value_text = item.partition("=")
        key = key.strip()
        parts = _parse_key_path(key) if sep else None
        if parts is None:
            raise ScenarioError.single(
                label, key or item, f"--set expects KEY=VALUE with a dotted key, got {item!r}"
            )
        node: Any = raw
        for depth, part in enumerate(parts[:-1]):
            nxt = parts[depth + 1]
            if isinstance(part, int):
                if not isinstance(node, list) or part >= len(node):
                    raise ScenarioError.single(label, key, f"--set: index {part} is out of range")
                node = node[part]
            else:
                if not isinstance(node, dict):
                    raise ScenarioError.single(label, key, f"--set: {part!r} is not inside a table")
                node = node.setdefault(part, [] if isinstance(nxt, int) else {})
        last = parts[-1]
        value = _parse_value(value_text.strip())
        if isinstance(last, int):
            if not isinstance(node, list) or last >= len(node):
                raise ScenarioError.single(label, key, f"--set: index {last} is out of range")
            node[last] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise ScenarioError.single(label, key, "--set: the key does not name a table entry")
