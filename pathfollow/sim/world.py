"""The simulated world: one pymunk 7 Space per episode, stepped at a fixed dt.

Built from a validated `Scenario`: static walls (pymunk Segments for polylines, Polys
for boxes and polygons), the implicit boundary, kinematic moving obstacles that follow
their script exactly, the player (a kinematic circle moved exactly along its script,
or by the keyboard in `play`: followers collide with it and cannot push it; walls and
obstacles never touch it, its script being checked against the walls), and every
follower of the squad, a dynamic circle driven by its controller's velocity command
and by collision response only. The flock is not part
of the physics: the episode steps it beside the world (pathfollow.episode.runner).

`World._physics_step` is the only place that calls `space.step` (pymunk's own advice,
and docs/physics.md: fixed step, one call site). Collision handling uses pymunk 7's
`Space.on_collision`. Each substep measures every follower's contact depth, and each
step checks on the substep hops that no centre entered or crossed a wall
("tunnelling"; the segment-query test of docs/physics.md).

Substeps follow the rule in pathfollow.model.substeps, over every follower of the squad.
Planning queries (`clear_path`) run against query-only copies of the solids grown by
the follower's radius; a squad gets one set of copies per distinct radius.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.model.substeps import substeps_for
from pathfollow.sim.build import COLLISION_SLOP, build
from pathfollow.sim.categories import (
    CAT_FOLLOWER,
    CAT_OBSTACLE,
    CAT_QUERY,
    CAT_WALL,
    FOLLOWER,
    OBSTACLE,
    OBSTACLE_FILTER,
    PLAYER,
    SOLID_FILTER,
    WALL,
    WALL_FILTER,
)
from pathfollow.sim.categories import SOLID_STRUCT as _SOLID_FILTER
from pathfollow.sim.categories import WALL_STRUCT as _WALL_FILTER
from pathfollow.sim.chipmunk import (
    SpaceQueries,
    body_handle,
    get_position,
    get_velocity,
    set_force,
    set_position,
    set_velocity,
)
from pathfollow.sim.clearance import (
    CLEARANCE_SLACK,
    FIRST_CLEARANCE_BIT,
    MAX_CLEARANCE_SETS,
    OBSTACLE_COPIES,
    QueryFilters,
)
from pathfollow.sim.contacts import ContactLog
from pathfollow.sim.queries import FollowerSensing, SolidQueries
from pathfollow.sim.scripted import ScriptedMotion

__all__ = [
    "CAT_FOLLOWER",
    "CAT_OBSTACLE",
    "CAT_QUERY",
    "CAT_WALL",
    "CLEARANCE_SLACK",
    "COLLISION_SLOP",
    "FIRST_CLEARANCE_BIT",
    "FOLLOWER",
    "MAX_CLEARANCE_SETS",
    "OBSTACLE",
    "OBSTACLE_COPIES",
    "OBSTACLE_FILTER",
    "PLAYER",
    "SOLID_FILTER",
    "WALL",
    "WALL_FILTER",
    "CommandError",
    "FollowerSensing",
    "World",
]


class CommandError(RuntimeError):
    """A controller returned a command the physics must not see (NaN, inf, wrong shape).
    An internal failure (exit 1), never the user's input."""


class World:
    """One episode's physics. `step(command)` advances by exactly `scenario.dt`."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.dt = scenario.dt
        self.substeps = substeps_for(scenario)
        self.h = scenario.dt / self.substeps  # s per substep
        self.steps = 0
        # units: within this of its target a follower has reached it (`within_reach`)
        self._arrival = [f.arrival_distance(scenario.mode) for f in scenario.followers]
        bodies = build(scenario)
        self.space = bodies.space
        self.shape_labels = bodies.shape_labels
        self.clearance_sets = bodies.clearance_sets
        self.obstacle_scripts = bodies.obstacle_scripts
        self.obstacle_bodies = bodies.obstacle_bodies
        self.follower_bodies = bodies.follower_bodies
        self.follower_shapes = bodies.follower_shapes
        self.follower_index = bodies.follower_index
        self.player_script = bodies.player_script
        self.player_body = bodies.player_body
        squad = scenario.followers
        self._poses: list[tuple[Vec, Vec]] = [(f.position, (0.0, 0.0)) for f in squad]
        self.max_speeds = [f.max_speed for f in squad]
        filters = QueryFilters(scenario, self.clearance_sets)
        self.query_filters = filters.filters
        self._queries = SpaceQueries(self.space)
        self._solids = SolidQueries(self.space, self._queries, scenario, filters)
        self._sensing = [FollowerSensing(self._solids, i) for i in range(len(self.follower_bodies))]
        self._follower_handles = [body_handle(body) for body in self.follower_bodies]
        inv_h = 1.0 / self.h  # 1/s
        self._gains = [body.mass * inv_h for body in self.follower_bodies]
        self._motion = ScriptedMotion(scenario, bodies)
        # Per-step measurements, refreshed by step().
        self.step_tunnelled = False
        self.step_tunnelled_each = [False] * len(self.follower_bodies)
        self._contacts = ContactLog(self.space, self.follower_index, self.shape_labels)

    # ------------------------------------------------------------------ contacts

    @property
    def step_penetration(self) -> float:
        """Units: the deepest contact with a wall or obstacle during the last step."""
        return self._contacts.step_penetration

    @property
    def step_penetration_label(self) -> str:
        """What the last step's deepest contact was with (`walls[2]`, `boundary`, ...)."""
        return self._contacts.step_penetration_label

    @property
    def step_penetrations(self) -> list[float]:
        """Units: each follower's deepest contact with a wall or obstacle in the last step."""
        return self._contacts.step_penetrations

    @property
    def step_follower_overlap(self) -> float:
        """Units: the deepest overlap between squad mates during the last step."""
        return self._contacts.step_follower_overlap

    @property
    def obstacle_contacts(self) -> int:
        """Contact begin events of followers with moving obstacles so far."""
        return self._contacts.obstacle_contacts

    @property
    def wall_contacts(self) -> int:
        """Contact begin events of followers with walls and the boundary so far."""
        return self._contacts.wall_contacts

    @property
    def player_contacts(self) -> int:
        """Contact begin events of followers with the player's body so far."""
        return self._contacts.player_contacts

    # ------------------------------------------------------------------ stepping

    @property
    def t(self) -> float:
        """Simulated time, s. Computed from the step count so it never drifts."""
        return self.steps * self.dt

    @staticmethod
    def _validated_velocity(command: Any, limit: float) -> tuple[float, float]:
        """Two finite numbers, scaled down to speed `limit`; CommandError otherwise."""
        try:
            cx, cy = command
            vx, vy = float(cx), float(cy)
        except (TypeError, ValueError):
            raise CommandError(f"command must be 2 numbers (vx, vy), got {command!r}") from None
        if not (math.isfinite(vx) and math.isfinite(vy)):
            raise CommandError(f"command must be finite, got ({vx!r}, {vy!r})")
        speed = math.hypot(vx, vy)
        if speed > limit:
            k = limit / speed if speed > 0 else 0.0
            vx, vy = vx * k, vy * k
        return vx, vy

    def step(self, command: Any) -> None:
        """Advance by one dt with the (first) follower commanded to velocity `command`
        (units/s); other followers of a squad hold still. See `step_squad`."""
        self.step_squad([command] + [(0.0, 0.0)] * (len(self.follower_bodies) - 1))

    def step_squad(self, commands: Any) -> None:
        """Advance by one dt with follower i commanded to velocity commands[i] (units/s).

        Each command is clipped to its follower's max_speed. A non-finite or malformed
        command raises CommandError before anything moves.

        Body state is read and written through `chipmunk` (the same Chipmunk calls as
        pymunk's properties, without their Python overhead: docs/performance.md), and a
        kinematic body's velocity is set only when it changes (scripted.py).
        """
        handles = self._follower_handles
        n = len(handles)
        if len(commands) != n:
            raise CommandError(f"expected {n} commands, got {len(commands)}")
        velocities = [
            self._validated_velocity(c, limit)
            for c, limit in zip(commands, self.max_speeds, strict=True)
        ]
        self._contacts.start_step()
        self.step_tunnelled = False
        dt = self.dt
        t0 = self.t
        t1 = (self.steps + 1) * dt
        h = self.h
        motion = self._motion
        kinematic_v = motion.kinematic_velocity
        turning, samples, player_next = motion.begin_step(t1)
        # Every follower's position after each substep: tunnelling is judged on these
        # short hops, not on the step's chord (which cuts corners a fast follower slid
        # round within the step).
        hops: list[list[tuple[float, float]]] = []
        for handle in handles:
            p = get_position(handle)
            hops.append([(p.x, p.y)])
        gains = self._gains  # mass / h per follower, 1/s: force per unit velocity error
        driven = list(zip(handles, velocities, gains, hops, strict=True))
        for k in range(self.substeps):
            for script, ob_handle, slot in turning:
                ts = t0 + k * h
                xa, ya, _, _, _ = script.sample(ts)
                xb, yb, _, _, _ = script.sample(ts + h)
                set_position(ob_handle, (xa, ya))
                velocity = ((xb - xa) / h, (yb - ya) / h)
                set_velocity(ob_handle, velocity)
                kinematic_v[slot] = velocity
            # A force that brings the velocity to the command during this substep's
            # velocity integration, which pymunk runs before the contact solver: the
            # solver then removes any component into a wall. Setting body.velocity
            # directly would be applied before collision detection and push the body
            # into walls every substep.
            for handle, (vx, vy), gain, _ in driven:
                v = get_velocity(handle)
                set_force(handle, ((vx - v.x) * gain, (vy - v.y) * gain))
            self._physics_step(h)
            for handle, _, _, trail in driven:
                p = get_position(handle)
                trail.append((p.x, p.y))
        poses = []
        tunnelled_each = self.step_tunnelled_each
        for i, (handle, trail) in enumerate(zip(handles, hops, strict=True)):
            v = get_velocity(handle)
            poses.append((trail[-1], (v.x, v.y)))
            tunnelled_each[i] = self._tunnelled(trail)
        self._poses = poses
        self.step_tunnelled = any(tunnelled_each)
        self.steps += 1
        motion.end_step(samples, player_next)

    def drive_player(self, velocity: Vec | None) -> None:
        """Drive the player by hand (units/s, capped at its speed) from the next step on,
        instead of by its script; None hands it back to the script's clock."""
        if velocity is None:
            self._motion.player_command = None
            return
        vx, vy = self._validated_velocity(velocity, max(self.scenario.player.speed, 0.0))
        self._motion.player_command = (vx, vy)

    @property
    def player_command(self) -> tuple[float, float] | None:
        """The player's velocity (units/s) when driven by `drive_player`, else None."""
        return self._motion.player_command

    def _physics_step(self, h: float) -> None:
        self.space.step(h)  # the only call of space.step in the project

    def _tunnelled(self, trail: list[tuple[float, float]]) -> bool:
        """The centre crossed a wall on one of the step's substep hops, or ended inside
        a solid. The whole step's chord is tried first: when it meets no wall, no hop
        can have (the common case, one query)."""
        before, after = trail[0], trail[-1]
        if not (math.isfinite(after[0]) and math.isfinite(after[1])):
            return True
        hits = self._queries.segment_hits
        if before != after and hits(before, after, 0.0, _WALL_FILTER):
            for a, b in itertools.pairwise(trail):
                if a != b and hits(a, b, 0.0, _WALL_FILTER):
                    return True
        inside = self._queries.nearest_distance(after, 0.0, _SOLID_FILTER)
        return inside is not None and inside < 0.0

    # ------------------------------------------------------------------ reading

    def follower_positions(self) -> list[Vec]:
        """Every follower's position (units) at the end of the last step, in squad
        order (cached: pymunk reads cost)."""
        return [pose[0] for pose in self._poses]

    def target_of(self, i: int) -> Vec:
        """Follower i's target: the player, or its formation slot beside the player."""
        px, py, _, _, _ = self._motion.player_sample
        offset = self.scenario.followers[i].offset
        return (px, py) if offset is None else (px + offset[0], py + offset[1])

    def within_reach(self, i: int) -> bool:
        """Follower i is within its arrival distance of its target (player or slot):
        its reach distance, or in follow mode its range (`Follower.arrival_distance`)."""
        return math.dist(self._poses[i][0], self.target_of(i)) <= self._arrival[i]

    @property
    def player_position(self) -> Vec:
        x, y, _, _, _ = self._motion.player_sample
        return (x, y)

    def obstacle_positions(self) -> list[Vec]:
        return [(x, y) for x, y, _, _, _ in self._motion.obstacle_samples]

    def follower_pose(self, i: int) -> tuple[Vec, Vec]:
        """Follower i's position (units) and velocity (units/s) at the end of the last step."""
        return self._poses[i]

    @property
    def player_velocity(self) -> Vec:
        _, _, vx, vy, _ = self._motion.player_sample
        return (vx, vy)

    def obstacle_states(self) -> list[tuple[float, float, float, float]]:
        """Each obstacle's (x, y, vx, vy) now, units and units/s."""
        return [(x, y, vx, vy) for x, y, vx, vy, _ in self._motion.obstacle_samples]

    def obstacle_array(self) -> np.ndarray:
        """`obstacle_states` as a read-only (M, 4) float array."""
        samples = self._motion.obstacle_samples
        states = np.array(samples, dtype=np.float64).reshape(-1, 5)[:, :4]
        states.flags.writeable = False
        return states

    def sensing(self, i: int) -> FollowerSensing:
        """The read-only queries follower i's controller may make (one view per
        follower, made once: it holds no state of its own)."""
        return self._sensing[i]

    def line_of_sight(self, a: Vec, b: Vec, radius: float = 0.0, obstacles: bool = True) -> bool:
        """True when a disc of `radius` swept from a to b touches no wall (nor obstacle):
        `SolidQueries.line_of_sight`."""
        return self._solids.line_of_sight(a, b, radius, obstacles)

    def clear_path(self, a: Vec, b: Vec, follower: int = 0, obstacles: bool = True) -> bool:
        """True when follower `follower`'s disc can move straight from a to b without
        touching a wall or a moving obstacle (as they are now; with `obstacles` False,
        a wall): `SolidQueries.clear_path`."""
        return self._solids.clear_path(a, b, follower, obstacles)

    def ray_distances(self, origin: Vec, directions: np.ndarray, reach: float) -> np.ndarray:
        """Units along each unit direction (K, 2) from `origin` to the first wall,
        boundary or obstacle surface, `reach` where nothing is nearer (a range finder):
        `SolidQueries.ray_distances`."""
        return self._solids.ray_distances(origin, directions, reach)

    def clearance(self, p: Vec) -> float:
        """Distance from point p to the nearest wall or obstacle surface (negative inside):
        `SolidQueries.clearance`."""
        return self._solids.clearance(p)
