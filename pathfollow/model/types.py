"""The scenario model: immutable dataclasses of a validated scenario (docs/format.md).

Units are world units and seconds; angles are radians here (degrees in files). A
`Scenario` always holds a non-empty tuple of followers: `[follower]` in a file is the
one-member spelling of `[[followers]]` (format v1.1).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import TypeVar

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

DEFAULT_DT = 1.0 / 60.0  # s: physics step (docs/format.md, conventions)
MAX_DT = 0.1  # s: a coarser step is not a simulation of moving bodies any more
MAX_WORLD_SIZE = 1.0e5  # units: far past any game level; keeps float precision sane
FOLLOW_RANGE_SLACK = 1.0  # units beyond the follow distance that still count as in range
MAX_BOIDS = 100_000  # count: memory guard for the flock arrays
MAX_STEPS = 10**9  # physics steps: guard on time_limit / dt
T = TypeVar("T")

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

    @property
    def half_extent(self) -> float:
        """Half the box's smaller side (units): its thinnest dimension."""
        return min(self.size) / 2.0


@dataclass(frozen=True)
class CircleShape:
    radius: float  # units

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

    shape: BoxShape | CircleShape
    path: tuple[Vec, ...]
    speed: float  # units/s
    loop: bool  # False: back and forth; True: closed loop
    start_offset: float = 0.0  # units along the motion at t = 0 (v1.3)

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
    position: Vec
    radius: float  # units
    speed: float  # units/s
    path: tuple[Vec, ...]  # waypoints walked in order from `position`; () stands still
    loop: bool
    delay: float = 0.0  # s standing at `position` before walking the path (v1.3)
    pause: float = 0.0  # s standing at each waypoint it reaches (v1.4)

    def script(self) -> ScriptedPath:
        """Its scripted walk (when the keyboard does not drive it)."""
        mode: Mode = "loop" if self.loop else "once"
        return ScriptedPath(
            (self.position, *self.path), self.speed, mode, delay=self.delay, pause=self.pause
        )


@dataclass(frozen=True)
class Follower:
    position: Vec
    radius: float  # units
    max_speed: float  # units/s
    reach_distance: float  # units, centre to centre
    controller: str | None
    offset: Vec | None = None  # units: formation slot relative to the player (v1.1)
    follow_distance: float | None = None  # units, centre to its target; None: reach (v1.4)

    @property
    def keep_distance(self) -> float:
        """Units, centre to its target: where it holds while following (follow mode)."""
        return self.reach_distance if self.follow_distance is None else self.follow_distance

    def arrival_distance(self, mode: str) -> float:
        """Units, centre to its target: within this the follower has reached it.

        In reach mode, and in follow mode without a `follow_distance`, it is
        `reach_distance`. In follow mode with a `follow_distance` the follower stops at
        that distance (agents/arrival.py), so it arrives when it comes in range: within
        `follow_distance + FOLLOW_RANGE_SLACK`, or `reach_distance` if that is larger
        (docs/format.md, follow mode)."""
        if mode != "follow" or self.follow_distance is None:
            return self.reach_distance
        return max(self.reach_distance, self.follow_distance + FOLLOW_RANGE_SLACK)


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
    min_follow_in_range: float | None = None  # share of the follow phase in range (v1.4)
    max_heading_reversals_per_min: float | None = None  # while moving (v1.4)


@dataclass(frozen=True)
class Vary:
    """Format v1.3 `[vary]`: what each episode draws from its seed (model/vary.py).
    Zero radii, unit factors and a zero delay range draw nothing."""

    follower_start: float = 0.0  # units: each follower starts uniformly in this disc
    player_start: float = 0.0  # units: the player starts uniformly in this disc
    obstacle_phase: bool = False  # each obstacle starts at a uniform offset along its path
    obstacle_speed: Vec = (1.0, 1.0)  # factor range applied to each obstacle's speed
    player_delay: Vec = (0.0, 0.0)  # s: range of the wait before the player walks

    @property
    def draws_anything(self) -> bool:
        return self != Vary()


@dataclass(frozen=True)
class Scenario:
    name: str
    size: Vec  # units: W, H
    player: Player
    followers: tuple[Follower, ...]  # at least one; `[follower]` is the squad of one
    description: str = ""
    dt: float = DEFAULT_DT  # s
    time_limit: float = 60.0  # s
    seed: int = 0
    flock: FlockParams = field(default_factory=FlockParams)
    potential: PotentialParams = field(default_factory=PotentialParams)
    walls: tuple[Wall, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    source: str = "<memory>"  # the file it came from, for messages
    expect: Expect | None = None  # v1.2 regression expectations
    vary: Vary | None = None  # v1.3 per-episode draws
    mode: str = "reach"  # v1.4: "reach" ends at the first reach, "follow" runs on

    def __post_init__(self) -> None:
        if not self.followers:
            raise ValueError("a scenario needs at least one follower")

    def wall_pieces(self) -> tuple[tuple[int, Piece], ...]:
        """Every convex piece of every wall, with the index of its wall."""
        return tuple((i, p) for i, w in enumerate(self.walls) for p in w.pieces())
