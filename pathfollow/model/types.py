"""The scenario model: immutable dataclasses of a validated scenario (docs/format.md).

Units are world units and seconds; angles are radians here (degrees in files). A
`Scenario` always holds a non-empty tuple of followers: `[follower]` in a file is the
one-member spelling of `[[followers]]` (format v1.1).

A field that a file key fills declares the key (`model/keys.py`): its default is the
key's default, its metadata the key's kind and limits, unit and meaning. The tables of
the file are assembled from them in `model/schema.py`.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

from pathfollow.base.errors import InputError as InputError
from pathfollow.base.errors import Problem as Problem
from pathfollow.base.errors import ScenarioError as ScenarioError
from pathfollow.base.geometry import (
    Capsule,
    ConvexPolygon,
    Piece,
    Vec,
    box_vertices,
    counter_clockwise,
)
from pathfollow.base.motion import Mode, ScriptedPath
from pathfollow.model.keys import (
    BOOL,
    MAX_SEED,
    NON_NEGATIVE,
    NUMBER,
    PAIR,
    POINT,
    POSITIVE,
    POSITIVE_PAIR,
    TEXT,
    Choice,
    Integer,
    Intervals,
    Names,
    Number,
    Pair,
    Points,
    Seeds,
    Span,
    spec,
)

DEFAULT_DT = 1.0 / 60.0  # s: physics step (docs/format.md, conventions)
MAX_DT = 0.1  # s: a coarser step is not a simulation of moving bodies any more
MAX_WORLD_SIZE = 1.0e5  # units: far past any game level; keeps float precision sane
FORMATIONS = ("column", "line", "wedge", "ring")  # agents/formation.py
FOLLOW_RANGE_SLACK = 1.0  # units beyond the follow distance that still count as in range
COMPANION_PERSONAL_GAP = 0.25  # units beyond touching the player a default band's near keeps
MAX_BOIDS = 100_000  # count: memory guard for the flock arrays
MAX_STEPS = 10**9  # physics steps: guard on time_limit / dt
MODES = ("reach", "follow")  # [scenario] mode (v1.4)
ANCHORS = ("follower", "player", "spawn")  # [flock] anchor: what swarm_radius is measured from
T = TypeVar("T")

# ----------------------------------------------------------------------------- values

DEGREES = "degrees"  # the unit of an angle in a file (the model holds radians)


@dataclass(frozen=True)
class PolylineWall:
    """A chain of capsules of radius thickness/2 (pymunk Segments), round joints."""

    points: tuple[Vec, ...] = field(
        metadata=spec(
            Points(2),
            "units",
            "a chain of capsules of radius `thickness` / 2 (round ends and joints); every "
            "point inside the world",
            name="polyline",
        )
    )
    thickness: float = field(
        default=1.0,
        metadata=spec(
            POSITIVE, "units", "only with `polyline` (an error on a `box` or `polygon` wall)"
        ),
    )

    def pieces(self) -> tuple[Piece, ...]:
        r = self.thickness / 2.0
        return tuple(Capsule(a, b, r) for a, b in itertools.pairwise(self.points))


@dataclass(frozen=True)
class BoxWall:
    """A rotated rectangle: a wall's `box` table."""

    center: Vec = field(metadata=spec(POINT, "units", "the box's centre"))
    size: Vec = field(metadata=spec(POSITIVE_PAIR, "units", "width, height before rotation"))
    angle: float = field(  # radians, counter-clockwise
        default=0.0,
        metadata=spec(NUMBER, DEGREES, "counter-clockwise about `center`", convert=math.radians),
    )

    def vertices(self) -> tuple[Vec, ...]:
        return box_vertices(self.center, self.size, self.angle)

    def pieces(self) -> tuple[Piece, ...]:
        return (ConvexPolygon(self.vertices()),)


@dataclass(frozen=True)
class PolygonWall:
    """A convex polygon, its points as in the file (either winding)."""

    points: tuple[Vec, ...] = field(
        metadata=spec(
            Points(3),
            "units",
            "convex, simple, of non-zero area, no repeated consecutive vertex (collinear "
            "vertices allowed), either winding; every vertex inside the world",
            name="polygon",
        )
    )

    def pieces(self) -> tuple[Piece, ...]:
        return (ConvexPolygon(counter_clockwise(self.points)),)


Wall = PolylineWall | BoxWall | PolygonWall


@dataclass(frozen=True)
class Door:
    """A wall that is shut during given time intervals and open otherwise: a
    `[[doors]]` table. While shut it is a wall like any other (it blocks the
    followers, the flock and the planners); while open it is not there."""

    wall: Wall  # its geometry, written as a wall's (`polyline`, `box` or `polygon`)
    shut: tuple[tuple[float, float], ...] = field(  # s: [start, end) intervals
        metadata=spec(
            Intervals(),
            "s",
            "shut from each `start` until its `end` (`inf`: for good), open otherwise; "
            "`[]`: always open. A door due to shut while a follower's or the player's disc "
            "overlaps it waits, and shuts as soon as its doorway is clear",
            since="v1.5",
        )
    )

    def shut_at(self, t: float) -> bool:
        """True when the door is shut at time t (s): t in some [start, end)."""
        return any(start <= t < end for start, end in self.shut)

    def pieces(self) -> tuple[Piece, ...]:
        """Its wall's convex pieces (present only while it is shut)."""
        return self.wall.pieces()

    def overlaps(self, a: Vec, b: Vec, radius: float) -> bool:
        """A disc of `radius` (units) at `a`, or swept from `a` to `b`, overlaps the
        door's solid: comes nearer to it than `radius` (touching is clear). A door due
        to shut waits while a body's disc overlaps it (docs/physics.md, "Doors")."""
        return any(piece.distance_to_segment(a, b) < radius for piece in self.pieces())


@dataclass(frozen=True)
class BoxShape:
    """An obstacle's rotated rectangle: its `box` table."""

    size: Vec = field(metadata=spec(POSITIVE_PAIR, "units", "width, height"))
    angle: float = field(  # radians
        default=0.0,
        metadata=spec(
            NUMBER, DEGREES, "fixed (the obstacle does not rotate)", convert=math.radians
        ),
    )

    def footprint(self, at: Vec) -> Piece:
        return ConvexPolygon(box_vertices(at, self.size, self.angle))

    @property
    def bounding_radius(self) -> float:
        """Radius of the smallest circle about the centre holding the box (units)."""
        return math.hypot(*self.size) / 2.0

    @property
    def half_extent(self) -> float:
        """Half the box's smaller side (units): its thinnest dimension."""
        return min(self.size) / 2.0


@dataclass(frozen=True)
class CircleShape:
    """An obstacle's disc: its `circle` table."""

    radius: float = field(metadata=spec(POSITIVE, "units", "the disc's radius"))

    def footprint(self, at: Vec) -> Piece:
        return Capsule(at, at, self.radius)

    @property
    def bounding_radius(self) -> float:
        return self.radius

    @property
    def half_extent(self) -> float:
        return self.radius


@dataclass(frozen=True)
class Obstacle:
    """A kinematic obstacle that follows `path` at `speed`, starting `start_offset`
    units along it (path[0] by default)."""

    shape: BoxShape | CircleShape  # the file's `box` or `circle` table
    path: tuple[Vec, ...] = field(
        metadata=spec(
            Points(2),
            "units",
            "the obstacle's centre starts at `path[0]` at t = 0; the path's length (with "
            "the closing leg when `loop`) is > 0; the shape placed at every point of `path` "
            "lies inside the world (its bounding box)",
        )
    )
    speed: float = field(metadata=spec(POSITIVE, "units/s", "its speed along `path`"))
    loop: bool = field(
        default=False,
        metadata=spec(
            BOOL,
            "",
            "false: back and forth along `path`; true: closed loop, `path[-1]` back to `path[0]`",
        ),
    )
    start_offset: float = field(
        default=0.0,
        metadata=spec(
            NON_NEGATIVE,
            "units",
            "how far along its motion the obstacle is at t = 0 (along the path and, back "
            "and forth, back again; taken modulo one cycle); the start checks use the "
            "shape there",
            since="v1.3",
        ),
    )

    def script(self) -> ScriptedPath:
        """Its motion: where it is at every time (the world snaps it onto this)."""
        mode: Mode = "loop" if self.loop else "bounce"
        return ScriptedPath(self.path, self.speed, mode, start=self.start_offset)

    @property
    def start(self) -> Vec:
        """Where it is at t = 0."""
        return self.script().position(0.0)


@dataclass(frozen=True)
class Player:
    """The player: a kinematic disc (v1.4) walking its scripted path."""

    position: Vec = field(
        metadata=spec(
            POINT,
            "units",
            "the start; the disc of `radius` lies inside the world and does not overlap any "
            "wall, nor any obstacle where it starts (its place at t = 0)",
        )
    )
    radius: float = field(
        default=0.5,
        metadata=spec(POSITIVE, "units", "its disc, a body the followers collide with"),
    )
    speed: float = field(
        default=3.0, metadata=spec(NON_NEGATIVE, "units/s", "its walking speed along `path`")
    )
    path: tuple[Vec, ...] = field(
        default=(),
        metadata=spec(
            Points(2),
            "units",
            "waypoints walked in order from `position`; each inside the world by `radius`; "
            "the route, swept by `radius`, keeps clear of every wall",
            absent="none: the player stands",
        ),
    )
    loop: bool = field(
        default=False,
        metadata=spec(
            BOOL,
            "",
            "true: after the last waypoint walk back to `position` and repeat forever; "
            "needs `path`",
        ),
    )
    delay: float = field(
        default=0.0,
        metadata=spec(
            NON_NEGATIVE,
            "s",
            "the player stands at `position` this long before it walks its path",
            since="v1.3",
        ),
    )
    pause: float = field(
        default=0.0,
        metadata=spec(
            NON_NEGATIVE,
            "s",
            "the player stands this long at each waypoint it reaches (a player who stops "
            "and starts); with `loop`, at `position` too before each round",
            since="v1.4",
        ),
    )

    def script(self) -> ScriptedPath:
        """Its scripted walk (when the keyboard does not drive it)."""
        mode: Mode = "loop" if self.loop else "once"
        return ScriptedPath(
            (self.position, *self.path), self.speed, mode, delay=self.delay, pause=self.pause
        )


@dataclass(frozen=True)
class Follower:
    """One follower: a dynamic disc driven by its controller's velocity command."""

    position: Vec = field(
        metadata=spec(
            POINT,
            "units",
            "the start; the disc of `radius` lies inside the world and does not overlap any "
            "wall, any obstacle where it starts (its place at t = 0), the player or another "
            "follower",
        )
    )
    radius: float = field(default=0.5, metadata=spec(POSITIVE, "units", "its disc"))
    max_speed: float = field(
        default=5.0,
        metadata=spec(
            POSITIVE,
            "units/s",
            "the command is clipped to it (to `catch_up_speed` beyond a companion's "
            "`leash`); enters the substep limit",
        ),
    )
    reach_distance: float = field(
        default=1.5,
        metadata=spec(
            POSITIVE,
            "units",
            "reached when the centre distance to its target is <= this; since v1.4 "
            "`reach_distance` + |`offset`| is more than the follower's and the player's "
            "radii added (the player's body keeps the centres that far apart)",
        ),
    )
    controller: str | None = field(
        default=None,
        metadata=spec(
            TEXT,
            "",
            "a registered controller name: {controller_names} (`pathfollow list` shows "
            "them); a command-line `--controller` overrides it",
            absent="none: follower 0's in a squad, else `{default_controller}`",
        ),
    )
    offset: Vec | None = field(
        default=None,
        metadata=spec(
            PAIR,
            "units",
            "only in `[[followers]]`: any finite `[dx, dy]`; the target is the player's "
            "centre + `offset` (a formation slot)",
            since="v1.1",
            absent="none: the player's centre",
        ),
    )
    follow_distance: float | None = field(
        default=None,
        metadata=spec(
            POSITIVE,
            "units",
            "in follow mode, the centre distance to its target at which the follower "
            "holds; `follow_distance` + |`offset`| at least the two radii added",
            since="v1.4",
            absent="`reach_distance`",
        ),
    )
    follow_band: Vec | None = field(
        default=None,
        metadata=spec(
            POSITIVE_PAIR,
            "units",
            "in follow mode, `[near, far]`: the centre distances to the player a companion "
            "keeps between (it never comes nearer than `near`, and walks back within "
            "`far`); near < far, near at least the two radii added, a `follow_distance` "
            "inside it; not with `offset`",
            since="v1.6",
            absent="`follow_distance` (or `reach_distance`) plus or minus 1, its near edge "
            "at least the radii added plus 0.25",
        ),
    )
    leash: float | None = field(
        default=None,
        metadata=spec(
            POSITIVE,
            "units",
            "in follow mode, a companion farther than this from the player's centre "
            "catches up at `catch_up_speed`; beyond the band's far edge",
            since="v1.6",
            absent="none: it never runs faster than `max_speed`",
        ),
    )
    catch_up_speed: float | None = field(
        default=None,
        metadata=spec(
            POSITIVE,
            "units/s",
            "a companion's top speed beyond `leash` (needs `leash`), at least `max_speed`; "
            "enters the substep limit",
            since="v1.6",
            absent="`max_speed`",
        ),
    )
    teleport_distance: float | None = field(
        default=None,
        metadata=spec(
            POSITIVE,
            "units",
            "in follow mode, a companion farther than this from the player's centre and "
            "out of its sight past the walls is moved to a free spot in its band behind "
            "the player (out of its view), and counted (`teleports`); beyond `leash` and "
            "the band's far edge",
            since="v1.6",
            absent="none: it is never moved",
        ),
    )
    companion: bool = field(
        default=True,
        metadata=spec(
            BOOL,
            "",
            "in follow mode, true: the companion layer chooses where the follower stands "
            "(agents/companion.py: out of the player's way, in the band, in sight); false: "
            "it walks straight at the follow distance behind the player's centre; a "
            "follower with an `offset` keeps to its slot either way",
            since="v1.6",
        ),
    )

    @property
    def top_speed(self) -> float:
        """Units/s: the fastest it is ever sent (`catch_up_speed` beyond the leash,
        else `max_speed`): the world's clip and the substep limit."""
        return max(self.max_speed, self.catch_up_speed or 0.0)

    @property
    def keep_distance(self) -> float:
        """Units, centre to its target: where it holds while following (follow mode):
        `follow_distance`, else the middle of `follow_band`, else `reach_distance`."""
        if self.follow_distance is not None:
            return self.follow_distance
        if self.follow_band is not None:
            return 0.5 * (self.follow_band[0] + self.follow_band[1])
        return self.reach_distance

    def band(self, player_radius: float) -> tuple[float, float]:
        """Units, centre to the player: the `[near, far]` a companion keeps between
        (`follow_band`, or the band round `keep_distance`: agents/companion.py)."""
        if self.follow_band is not None:
            return self.follow_band
        touching = self.radius + player_radius
        near = max(touching + COMPANION_PERSONAL_GAP, self.keep_distance - FOLLOW_RANGE_SLACK)
        return (near, max(self.keep_distance, near) + FOLLOW_RANGE_SLACK)

    @property
    def range_distance(self) -> float:
        """Units, centre to its target: within this it is in range while following (the
        far edge of `follow_band`, else `keep_distance` + FOLLOW_RANGE_SLACK)."""
        if self.follow_band is not None:
            return self.follow_band[1]
        return self.keep_distance + FOLLOW_RANGE_SLACK

    def arrival_distance(self, mode: str) -> float:
        """Units, centre to its target: within this the follower has reached it.

        In reach mode it is `reach_distance`. In follow mode a companion (agents/
        companion.py), or a follower with a `follow_distance` or `follow_band`, stops in
        its band or at that distance, so it arrives when it comes in range: within
        `range_distance`, or `reach_distance` if that is larger (docs/format.md, follow
        mode); a follower with neither, off the companion layer, holds at
        `reach_distance` and arrives there."""
        if mode != "follow":
            return self.reach_distance
        by_distance = self.follow_distance is not None or self.follow_band is not None
        if not by_distance and not (self.companion and self.offset is None):
            return self.reach_distance
        return max(self.reach_distance, self.range_distance)


MAX_CROWD = 10_000  # members of one [[crowds]] table


@dataclass(frozen=True)
class CrowdRegion:
    """Where a crowd's members start: a box round `center` (`size`, `angle`) or a disc
    (`radius`), one of the two."""

    center: Vec = field(metadata=spec(POINT, "units", "the region's centre"))
    size: Vec | None = field(
        default=None,
        metadata=spec(
            POSITIVE_PAIR,
            "units",
            "a box: width, height before rotation (not with `radius`)",
            absent="none",
        ),
    )
    angle: float = field(  # radians, counter-clockwise
        default=0.0,
        metadata=spec(
            NUMBER, DEGREES, "a box's turn, counter-clockwise about `center`", convert=math.radians
        ),
    )
    radius: float | None = field(
        default=None,
        metadata=spec(POSITIVE, "units", "a disc: its radius (not with `size`)", absent="none"),
    )

    def sample(self, u: float, v: float) -> Vec:
        """The point of the region at (u, v), two numbers in [0, 1): uniform over its
        area when they are."""
        cx, cy = self.center
        if self.radius is not None:
            r, a = self.radius * math.sqrt(u), 2.0 * math.pi * v
            return (cx + r * math.cos(a), cy + r * math.sin(a))
        w, h = self.size or (0.0, 0.0)
        dx, dy = (u - 0.5) * w, (v - 0.5) * h
        c, s = math.cos(self.angle), math.sin(self.angle)
        return (cx + dx * c - dy * s, cy + dx * s + dy * c)


@dataclass(frozen=True)
class Crowd:
    """A `[[crowds]]` table (v1.7): `count` followers alike, started on free ground in
    `region` (model/crowds.py), each a follower like any other."""

    count: int = field(
        metadata=spec(
            Integer(1, MAX_CROWD, "MAX_CROWD"),
            "followers",
            "how many followers the crowd has",
        )
    )
    region: CrowdRegion  # where they start (the `region` table: schema.CROWDS)
    controller: str | None = field(
        default=None,
        metadata=spec(
            TEXT,
            "",
            "a registered controller name, as a follower's",
            absent="`{default_controller}`",
        ),
    )
    radius: float = field(default=0.5, metadata=spec(POSITIVE, "units", "each member's disc"))
    max_speed: float = field(
        default=5.0, metadata=spec(POSITIVE, "units/s", "each member's, as a follower's")
    )
    reach_distance: float = field(
        default=1.5, metadata=spec(POSITIVE, "units", "each member's, as a follower's")
    )
    follow_distance: float | None = field(
        default=None,
        metadata=spec(
            POSITIVE, "units", "each member's, as a follower's", absent="`reach_distance`"
        ),
    )
    companion: bool = field(
        default=False,
        metadata=spec(
            BOOL,
            "",
            "true: the members are companions in follow mode, as a follower's `companion` "
            "(meant for a few: every member chooses a spot every step)",
        ),
    )

    def member(self, position: Vec) -> Follower:
        """One member, starting at `position`."""
        return Follower(
            position,
            radius=self.radius,
            max_speed=self.max_speed,
            reach_distance=self.reach_distance,
            controller=self.controller,
            follow_distance=self.follow_distance,
            companion=self.companion,
        )


WEIGHT = "weight"  # the unit of a flock rule's weight: a multiplier of its steering force


def _weight(default: float, meaning: str) -> Any:
    """A flock rule weight: a number >= 0."""
    return field(default=default, metadata=spec(NON_NEGATIVE, WEIGHT, meaning))


@dataclass(frozen=True)
class FlockParams:
    """Paper Table 1 and section 3 (Harsadi et al. 2021)."""

    count: int = field(
        default=70,
        metadata=spec(Integer(0, MAX_BOIDS, "MAX_BOIDS"), "boids", "how many boids fly"),
    )
    speed: float = field(
        default=3.0,
        metadata=spec(NON_NEGATIVE, "units/s", "cruise (minimum) speed; at most `max_speed`"),
    )
    max_speed: float = field(default=5.0, metadata=spec(POSITIVE, "units/s", "speed cap"))
    separation: float = _weight(6.0, "separation from neighbours")
    alignment: float = _weight(2.0, "alignment with neighbours")
    cohesion: float = _weight(5.0, "cohesion toward neighbours")
    avoidance: float = _weight(2.0, "obstacle (wall and moving obstacle) repulsion")
    goal: float = _weight(1.0, "attraction toward the player")
    swarm_radius: float = field(
        default=15.0,
        metadata=spec(
            POSITIVE, "units", "boids farther than this from the anchor are steered back"
        ),
    )
    bounds: Vec = field(
        default=(35.0, 35.0),
        metadata=spec(
            POSITIVE_PAIR,
            "units",
            "a rectangle of this size centred on the world's centre, clipped to the world; "
            "boids outside are steered back",
        ),
    )
    # Where the paper is silent (documented in flock.py):
    neighbour_radius: float = field(
        default=3.0, metadata=spec(POSITIVE, "units", "cohesion and alignment act within it")
    )
    separation_radius: float = field(
        default=1.0, metadata=spec(POSITIVE, "units", "separation acts within it")
    )
    spawn_radius: float = field(
        default=2.0,
        metadata=spec(
            POSITIVE,
            "units",
            "boids start in a disc this wide around follower 0, outside walls and obstacles",
        ),
    )
    anchor: str = field(
        default="follower",
        metadata=spec(
            Choice(ANCHORS),
            "",
            'what `swarm_radius` is measured from: `"follower"` (follower 0\'s current '
            'position), `"player"` (the player\'s current position), `"spawn"` (follower '
            "0's start)",
        ),
    )
    avoid_range: float = field(
        default=2.0, metadata=spec(POSITIVE, "units", "obstacle repulsion starts this close")
    )
    max_force: float = field(
        default=10.0, metadata=spec(POSITIVE, "units/s^2", "cap on each rule's steering force")
    )
    containment: float = _weight(10.0, "the steering back inside `swarm_radius` and `bounds`")
    max_neighbours: int = field(
        default=12,
        metadata=spec(
            Integer(1, MAX_BOIDS, "MAX_BOIDS"),
            "boids",
            "neighbours a boid heeds at most (the nearest: topological)",
        ),
    )


@dataclass(frozen=True)
class PotentialParams:
    """Paper section 3.1: field of radius 30 around the player, rings 5 wide."""

    k_attract: float = field(default=1.0, metadata=spec(POSITIVE, "1/s", "k1 of F_att = k1 * rho"))
    radius: float = field(
        default=30.0, metadata=spec(POSITIVE, "units", "the field's radius around the player")
    )
    range: float = field(
        default=5.0,
        metadata=spec(POSITIVE, "units", "the width of each area (ring); at most `radius`"),
    )


@dataclass(frozen=True)
class Expect:
    """Format v1.2 `[expect]`: what a regression test of this scenario checks
    (pathfollow.testing.checks, the pytest plugin). Empty tuples mean the scenario's own."""

    controllers: tuple[str, ...] = field(
        default=(),
        metadata=spec(
            Names(),
            "",
            "each a registered controller name; each runs the whole squad",
            absent="the scenario's controller (follower 0's `controller`, else "
            "`{default_controller}`)",
        ),
    )
    seeds: tuple[int, ...] = field(
        default=(),
        metadata=spec(Seeds(), "", "the episode seeds to run", absent="`[scenario.seed]`"),
    )
    reached: bool = field(
        default=True,
        metadata=spec(BOOL, "", "true: must reach within `time_limit`; false: must not reach"),
    )
    max_time: float | None = field(
        default=None,
        metadata=spec(
            POSITIVE,
            "s",
            "`time_to_target` <= `max_time` (simulated time to reach the player); needs "
            "`reached = true`; may exceed `time_limit`",
        ),
    )
    max_penetration: float = field(
        default=0.1,
        metadata=spec(
            NON_NEGATIVE,
            "units",
            "deepest overlap with any wall, obstacle or the boundary <= this",
        ),
    )
    no_tunnelling: bool = field(
        default=True,
        metadata=spec(
            BOOL,
            "",
            "true: no step in which a follower centre crossed a wall or ended inside a "
            "wall or obstacle",
        ),
    )
    min_follow_in_range: float | None = field(
        default=None,
        metadata=spec(
            Number(low=0.0, high=1.0),
            "share",
            "`follow_in_range` >= this: the share of the follow phase in range (a "
            "follow-mode episode; unreached fails)",
            since="v1.4",
        ),
    )
    max_heading_reversals_per_min: float | None = field(
        default=None,
        metadata=spec(
            NON_NEGATIVE,
            "1/min",
            "`heading_reversals_per_min` <= this (while moving)",
            since="v1.4",
        ),
    )
    min_band_share: float | None = field(
        default=None,
        metadata=spec(
            Number(low=0.0, high=1.0),
            "share",
            "`band_share` >= this: the share of the follow phase in the follow band (a "
            "follow-mode episode; unreached fails)",
            since="v1.6",
        ),
    )
    max_blocking_share: float | None = field(
        default=None,
        metadata=spec(
            Number(low=0.0, high=1.0),
            "share",
            "`blocking_share` <= this: the share of the player's walking time a follower "
            "stood in its way",
            since="v1.6",
        ),
    )
    max_player_contacts: int | None = field(
        default=None,
        metadata=spec(
            Integer(0, 1_000_000),
            "events",
            "`player_contacts` <= this: contacts begun with the player's body",
            since="v1.6",
        ),
    )


@dataclass(frozen=True)
class Vary:
    """Format v1.3 `[vary]`: what each episode draws from its seed (model/vary.py).
    Zero radii, unit factors and a zero delay range draw nothing."""

    follower_start: float = field(
        default=0.0,
        metadata=spec(
            NON_NEGATIVE,
            "units",
            "each follower starts uniformly in a disc of this radius around its `position`",
        ),
    )
    player_start: float = field(
        default=0.0,
        metadata=spec(
            NON_NEGATIVE,
            "units",
            "the player starts uniformly in a disc of this radius around its `position` "
            "(its path's waypoints stay)",
        ),
    )
    obstacle_phase: bool = field(
        default=False,
        metadata=spec(
            BOOL,
            "",
            "true: each obstacle starts at a uniform `start_offset` over one cycle of its motion",
        ),
    )
    obstacle_speed: Vec = field(
        default=(1.0, 1.0),
        metadata=spec(
            Span(low_open=True),
            "factor",
            "each obstacle's `speed` is multiplied by a uniform factor in the range",
        ),
    )
    player_delay: Vec = field(
        default=(0.0, 0.0),
        metadata=spec(Span(), "s", "added to `player.delay`, uniform in the range"),
    )

    @property
    def draws_anything(self) -> bool:
        return self != Vary()


@dataclass(frozen=True)
class Level:
    """Bounds, walls, doors and moving obstacles: the geometry every part of a run
    reads (pathfollow/model/level.py).

    The world is the rectangle [0, W] x [0, H] of `size` (units), closed by an implicit
    boundary; `walls` are static, `doors` are walls shut during their intervals, and
    `obstacles` are the moving bodies (kinematic, along their scripts in a scenario;
    wherever the game puts them in a game's space)."""

    size: Vec
    walls: tuple[Wall, ...] = ()
    doors: tuple[Door, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()

    def shut_doors(self, t: float) -> tuple[bool, ...]:
        """Whether each door is shut at time t (s)."""
        return tuple(door.shut_at(t) for door in self.doors)

    def at(self, t: float) -> Level:
        """The level at time t: the walls with every door shut at t added after them,
        and no doors (the geometry a planner searches until the next change)."""
        return self.with_shut(self.shut_doors(t))

    def with_shut(self, shut: Sequence[bool]) -> Level:
        """The level with the doors `shut` flags (one per door) added after the walls,
        and no doors: the snapshot of a world whose doors are in those states (a door
        may shut later than its schedule says, when it waits for its doorway)."""
        if not self.doors:
            return self
        walls = tuple(d.wall for d, flag in zip(self.doors, shut, strict=True) if flag)
        return Level(self.size, self.walls + walls, (), self.obstacles)

    def change_times(self) -> tuple[float, ...]:
        """Every time (s) at which some door opens or shuts, ascending, without repeats."""
        return tuple(sorted({edge for d in self.doors for span in d.shut for edge in span}))

    def wall_pieces(self) -> tuple[tuple[int, Piece], ...]:
        """Every convex piece of every wall, with the index of its wall."""
        return tuple((i, p) for i, w in enumerate(self.walls) for p in w.pieces())


@dataclass(frozen=True)
class Scenario:
    """A whole validated scenario: the world, its agents and what runs them."""

    name: str = field(metadata=spec(TEXT, "", "any string; the `scenario` field of results"))
    size: Vec = field(
        metadata=spec(
            Pair(
                "positive pair", positive=True, max_side=MAX_WORLD_SIZE, max_name="MAX_WORLD_SIZE"
            ),
            "units",
            "`[W, H]`: the world is the rectangle [0, W] x [0, H]",
        )
    )
    player: Player  # the [player] table
    followers: tuple[Follower, ...]  # at least one; `[follower]` is the squad of one
    description: str = field(default="", metadata=spec(TEXT, "", "any string"))
    dt: float = field(
        default=DEFAULT_DT,
        metadata=spec(
            Number(low=0.0, low_open=True, high=MAX_DT, high_name="MAX_DT"),
            "s",
            "the physics step (`DEFAULT_DT` when absent); each step is split into the "
            "substeps the world needs",
        ),
    )
    time_limit: float = field(
        default=60.0,
        metadata=spec(
            POSITIVE,
            "s",
            "an episode runs at most ceil(`time_limit` / `dt`) steps; `time_limit` / `dt` "
            f"<= `MAX_STEPS` ({MAX_STEPS:,} steps)",
        ),
    )
    seed: int = field(
        default=0, metadata=spec(Integer(0, MAX_SEED), "", "the default episode seed")
    )
    flock: FlockParams = field(default_factory=FlockParams)  # the [flock] table
    potential: PotentialParams = field(default_factory=PotentialParams)  # [potential]
    walls: tuple[Wall, ...] = ()  # [[walls]]
    obstacles: tuple[Obstacle, ...] = ()  # [[obstacles]]
    doors: tuple[Door, ...] = ()  # [[doors]]: walls shut during given intervals
    source: str = "<memory>"  # the file it came from, for messages
    expect: Expect | None = None  # v1.2 regression expectations: [expect]
    vary: Vary | None = None  # v1.3 per-episode draws: [vary]
    mode: str = field(
        default="reach",
        metadata=spec(
            Choice(MODES),
            "",
            '`"reach"`: the episode ends when every follower is within reach of its '
            'target; `"follow"`: it runs to `time_limit` (see "Follow mode" below)',
            since="v1.4",
        ),
    )
    formation: str | None = field(
        default=None,
        metadata=spec(
            Choice(FORMATIONS),
            "",
            "in follow mode, the companions of a squad keep a formation turned with the "
            'player\'s heading (see "Companions" below): `"column"`, `"line"`, `"wedge"` '
            'or `"ring"`',
            since="v1.6",
            absent="none: each companion chooses its own spot",
        ),
    )
    crowds: tuple[Crowd, ...] = ()  # v1.7 [[crowds]]: their members end `followers`

    def __post_init__(self) -> None:
        if not self.followers:
            raise ValueError("a scenario needs at least one follower")

    @functools.cached_property
    def level(self) -> Level:
        """The scenario's geometry as a `Level`: what the world, the navigation fields,
        the flock and the controllers read of it."""
        return Level(self.size, self.walls, self.doors, self.obstacles)

    def wall_pieces(self) -> tuple[tuple[int, Piece], ...]:
        """Every convex piece of every wall, with the index of its wall."""
        return tuple((i, p) for i, w in enumerate(self.walls) for p in w.pieces())
