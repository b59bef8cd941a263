"""The simulated world: one pymunk 7 Space per episode, stepped at a fixed dt.

`World` is the object the rest of the package uses; each of its jobs is a module of
its own, and `World` composes them and answers for them:

- build.py builds the space from a validated `Scenario` (walls, the boundary, moving
  obstacles, the player and every follower of the squad), with the query-only copies
  of the solids grown by the followers' radii of clearance.py (one set per distinct
  radius) and the collision types and filters of categories.py;
- stepping.py advances it by whole steps in substeps: the rule of
  pathfollow.model.substeps, and the only call of `space.step` (pymunk's own advice,
  and docs/physics.md: fixed step, one call site), after which tunnelling.py checks
  each follower's substep hops (the segment-query test of docs/physics.md);
- scripted.py moves the kinematic bodies, the obstacles and the player, exactly along
  their scripts (or the player by the keyboard, `drive_player`);
- contacts.py counts contacts and measures each substep's contact depth
  (`Space.on_collision`);
- queries.py answers the read-only queries of the solids (`clear_path`,
  `line_of_sight`, `ray_distances`, `clearance`) and gives each follower's controller
  its `Sensing` view;
- doors.py keeps each door's shapes in the space while it is shut, and does not shut
  a door onto a body (`set_doors`, called by the episode at the start of each step).

`World` itself checks every command before anything moves (`CommandError`) and reads
out the state the parts keep (poses, the player, the obstacles, reach). The flock is
not part of the physics: the episode steps it beside the world
(pathfollow.episode.runner).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.nav.distance_field import DistanceField, wall_distance_field
from pathfollow.nav.segment_screen import CLEAR, UNDECIDED, screen_segments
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
from pathfollow.sim.chipmunk import SpaceQueries
from pathfollow.sim.clearance import (
    CLEARANCE_SLACK,
    FIRST_CLEARANCE_BIT,
    MAX_CLEARANCE_SETS,
    OBSTACLE_COPIES,
    QueryFilters,
)
from pathfollow.sim.contacts import ContactLog
from pathfollow.sim.doors import DoorShapes
from pathfollow.sim.queries import FollowerSensing, SolidQueries
from pathfollow.sim.scripted import ScriptedMotion
from pathfollow.sim.stepping import Stepper
from pathfollow.sim.tunnelling import SCREEN_FROM, tunnelled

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


POSE_ROWS_FROM = 64  # squad size from which one pose is read from the arrays alone


class CommandError(RuntimeError):
    """A controller returned a command the physics must not see (NaN, inf, wrong shape).
    An internal failure (exit 1), never the user's input."""


class World:
    """One episode's physics. `step(command)` advances by exactly `scenario.dt`."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.dt = scenario.dt
        # units: within this of its target a follower has reached it (`within_reach`)
        self._arrival = [f.arrival_distance(scenario.mode) for f in scenario.followers]
        self._arrival_array = np.array(self._arrival, dtype=np.float64)
        self._offsets = np.array(
            [f.offset or (0.0, 0.0) for f in scenario.followers], dtype=np.float64
        ).reshape(-1, 2)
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
        self.max_speeds = [f.top_speed for f in scenario.followers]
        self._limits = np.array(self.max_speeds, dtype=np.float64)  # units/s
        # The doors' shapes, in the space while shut (doors.py), after every other body.
        self._doors = DoorShapes(self.space, scenario, self.shape_labels, self.clearance_sets)
        filters = QueryFilters(scenario, self.clearance_sets)
        self.query_filters = filters.filters
        self._queries = SpaceQueries(self.space)
        self._solids = SolidQueries(self.space, self._queries, scenario, filters)
        self._sensing = [FollowerSensing(self._solids, i) for i in range(len(self.follower_bodies))]
        big = len(self.follower_bodies) >= SCREEN_FROM  # the stepper measures depths
        self._contacts = ContactLog(
            self.space, self.follower_index, self.shape_labels, depths=not big
        )
        self._motion = ScriptedMotion(scenario, bodies)
        self._stepper = Stepper(
            scenario, self.space, self.follower_bodies, self._motion, self._contacts, self._queries
        )
        self.substeps = self._stepper.substeps
        self.h = self._stepper.h  # s per substep
        # The wall fields `sight_of_player` screens with (made on its first call).
        self._sight_fields: tuple[DistanceField, DistanceField] | None = None
        self._sight_cache: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None

    # ------------------------------------------------------------------ stepping

    @property
    def steps(self) -> int:
        """Steps taken so far."""
        return self._stepper.steps

    @property
    def t(self) -> float:
        """Simulated time, s. Computed from the step count so it never drifts."""
        return self._stepper.steps * self.dt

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

    @property
    def physics_s(self) -> float:
        """Wall time (s) spent inside `space.step` so far: pymunk's own share of the
        steps (`pathfollow bench crowd` sets the whole step against it)."""
        return self._stepper.physics_s

    def bare_substep(self) -> None:
        """One substep of pymunk alone (`Stepper.bare_substep`): for timing only."""
        self._stepper.bare_substep()

    def step_squad(self, commands: Any) -> None:
        """Advance by one dt with follower i commanded to velocity commands[i] (units/s).

        Each command is clipped to its follower's max_speed. A non-finite or malformed
        command raises CommandError before anything moves. The step itself is
        `Stepper.step` (stepping.py).
        """
        n = len(self.max_speeds)
        if len(commands) != n:
            raise CommandError(f"expected {n} commands, got {len(commands)}")
        self._stepper.step(self.checked_commands(commands))

    def checked_commands(self, commands: Any) -> np.ndarray:
        """Every follower's command as an (n, 2) float array, each clipped to its
        follower's max_speed as `checked_command` clips it (the same arithmetic, done
        for the whole squad at once); CommandError names the first bad one."""
        array = None
        if len(self.max_speeds) >= SCREEN_FROM:  # a few: one by one costs less
            with contextlib.suppress(TypeError, ValueError):  # malformed: one by one says how
                array = np.array(commands, dtype=np.float64)
        if array is None or array.shape != (len(self.max_speeds), 2):
            return np.array(
                [self.checked_command(i, c) for i, c in enumerate(commands)], dtype=np.float64
            ).reshape(-1, 2)
        bad = ~np.isfinite(array).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            self.checked_command(i, commands[i])  # raises, with the command in its words
        # numpy picks out the commands that may be too fast; each of those is clipped
        # by `checked_command` itself (math.hypot's speed, not np.hypot's, which may
        # differ in the last bit).
        speed = np.hypot(array[:, 0], array[:, 1])
        for i in np.flatnonzero(speed > self._limits * (1.0 - 1e-14)).tolist():
            array[i] = self.checked_command(i, commands[i])
        return array

    def checked_command(self, i: int, command: Any) -> tuple[float, float]:
        """Follower i's command as two finite floats clipped to its max_speed (units/s);
        CommandError when it is not two finite numbers."""
        return self._validated_velocity(command, self.max_speeds[i])

    def teleport(self, i: int, point: Vec) -> None:
        """Move follower i to `point` (units) at rest, between steps: nothing is swept
        on the way (a companion moved out of the player's sight, `teleport_distance`)."""
        body = self.follower_bodies[i]
        body.position = point
        body.velocity = (0.0, 0.0)
        self.space.reindex_shapes_for_body(body)
        self._stepper.place(i, (float(point[0]), float(point[1])))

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

    @property
    def step_tunnelled(self) -> bool:
        """Some follower's centre crossed a wall or ended inside a solid in the last step."""
        return self._stepper.step_tunnelled

    @property
    def step_tunnelled_each(self) -> list[bool]:
        """`step_tunnelled` per follower (one list, updated in place by every step)."""
        return self._stepper.step_tunnelled_each

    def _tunnelled(self, trail: list[tuple[float, float]]) -> bool:
        """tunnelling.py's test of one centre's substep positions `trail`."""
        return tunnelled(self._queries, trail)

    # ------------------------------------------------------------------ doors

    @property
    def doors_shut(self) -> tuple[bool, ...]:
        """Whether each door (`scenario.doors`) is shut now: in the space, a wall."""
        return tuple(self._doors.shut)

    def set_doors(self, due: Sequence[bool]) -> bool:
        """Shut or open each door as `due` says (one flag per door: the schedule's
        states, `scenario.level.shut_doors(t)`), from the next step on. A door does not
        shut onto a body: one due to shut while a follower's or the player's disc
        overlaps it stays open, and shuts at the first call at which its doorway is
        clear (doors.py). True when some door changed."""
        if not self.scenario.level.doors:
            return False
        discs = [
            (pose[0], f.radius)
            for pose, f in zip(self._stepper.poses, self.scenario.followers, strict=True)
        ]
        discs.append((self.player_position, self.scenario.player.radius))
        changed = self._doors.set(due, discs)
        if changed:
            self._motion.level = self.scenario.level.with_shut(self._doors.shut)
        return changed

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
        return self._stepper.step_follower_overlap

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

    # ------------------------------------------------------------------ reading

    def follower_positions(self) -> list[Vec]:
        """Every follower's position (units) at the end of the last step, in squad
        order (cached: pymunk reads cost)."""
        return [pose[0] for pose in self._stepper.poses]

    def positions_array(self) -> np.ndarray:
        """Every follower's position (units) at the end of the last step, (n, 2) in squad
        order (the stepper's own array: read it, do not change it)."""
        return self._stepper.positions

    def velocities_array(self) -> np.ndarray:
        """Every follower's velocity (units/s) at the end of the last step, (n, 2)."""
        return self._stepper.velocities

    def targets_array(self) -> np.ndarray:
        """Every follower's target now (`target_of`), (n, 2) units."""
        px, py, _, _, _ = self._motion.player_sample
        targets: np.ndarray = self._offsets + np.array([px, py])
        return targets

    def within_reach_all(self) -> np.ndarray:
        """`within_reach` for every follower at once, (n,) bool (np.hypot's distance)."""
        gap = self.positions_array() - self.targets_array()
        within: np.ndarray = np.hypot(gap[:, 0], gap[:, 1]) <= self._arrival_array
        return within

    def target_of(self, i: int) -> Vec:
        """Follower i's target: the player, or its formation slot beside the player."""
        px, py, _, _, _ = self._motion.player_sample
        offset = self.scenario.followers[i].offset
        return (px, py) if offset is None else (px + offset[0], py + offset[1])

    def widen_arrival(self, i: int, distance: float) -> None:
        """Follower i arrives within `distance` (units) of its target from now on, where
        that is farther than its own arrival distance (a formation's deeper slots)."""
        self._arrival[i] = max(self._arrival[i], distance)
        self._arrival_array[i] = self._arrival[i]

    def within_reach(self, i: int) -> bool:
        """Follower i is within its arrival distance of its target (player or slot):
        its reach distance, or in follow mode its range (`Follower.arrival_distance`)."""
        return math.dist(self._stepper.poses[i][0], self.target_of(i)) <= self._arrival[i]

    def player_future(self, times: Sequence[float]) -> list[Vec] | None:
        """The player's scripted positions (units) `times` s from now, or None when no
        script drives it (the keyboard's `drive_player`; a game's, in a mirror)."""
        if self._motion.player_command is not None:
            return None
        t = self.t
        script = self.player_script
        return [script.position(t + ahead) for ahead in times]

    @property
    def player_position(self) -> Vec:
        """The player's position (units) now."""
        x, y, _, _, _ = self._motion.player_sample
        return (x, y)

    def obstacle_positions(self) -> list[Vec]:
        """Each obstacle's position (units) now, exactly its script's."""
        return [(x, y) for x, y, _, _, _ in self._motion.obstacle_samples]

    def follower_pose(self, i: int) -> tuple[Vec, Vec]:
        """Follower i's position (units) and velocity (units/s) at the end of the last step."""
        stepper = self._stepper
        if len(stepper.positions) >= POSE_ROWS_FROM:  # one row, not the whole list
            (x, y), (vx, vy) = stepper.positions[i].tolist(), stepper.velocities[i].tolist()
            return (x, y), (vx, vy)
        return stepper.poses[i]

    @property
    def player_velocity(self) -> Vec:
        """The player's velocity (units/s) now."""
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

    def sight_of_player(self) -> np.ndarray:
        """For every follower at once, (n,) bool: `line_of_sight(position, player, 0.0,
        False)`, its centre's clear line to the player's past the walls. The wall
        distance field decides most lines (nav/segment_screen.py: clear is proved with
        every door shut, blocked with every door open); the physics' query decides the
        rest, so the answers are the query's."""
        if self._sight_fields is None:
            level = self.scenario.level
            shut = level.with_shut([True] * len(level.doors))
            opened = level.with_shut([False] * len(level.doors))
            self._sight_fields = (wall_distance_field(shut), wall_distance_field(opened))
        player = self.player_position
        starts = self.positions_array()
        end = np.array(player)
        n = len(starts)
        sight = self._sight_cache
        if sight is None:  # verdicts, margins (units), and the ends they were proved for
            sight = (np.full(n, UNDECIDED, dtype=np.int8), np.zeros(n), starts, starts)
        verdicts, margins, proved_from, proved_to = sight
        moved = np.maximum(np.hypot(*(starts - proved_from).T), np.hypot(*(end - proved_to).T))
        stale = ~(moved < margins)
        if stale.any():  # march again only the lines whose ends moved past their margin
            again, wide = screen_segments(*self._sight_fields, starts[stale], end)
            verdicts, margins = verdicts.copy(), margins.copy()
            verdicts[stale], margins[stale] = again, wide
            proved_from = np.where(stale[:, None], starts, proved_from)
            proved_to = np.where(stale[:, None], end, proved_to)
        self._sight_cache = (verdicts, margins, proved_from, proved_to)
        seen: np.ndarray = verdicts == CLEAR
        for i in np.flatnonzero(verdicts == UNDECIDED).tolist():
            x, y = starts[i].tolist()
            seen[i] = self.line_of_sight((x, y), player, 0.0, False)
        return seen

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
