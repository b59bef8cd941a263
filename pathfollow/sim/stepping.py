"""The step: one fixed dt in equal substeps, and the project's only call of `space.step`.

`Stepper._physics_step` is the only place that calls `space.step` (pymunk's own advice,
and docs/physics.md: fixed step, one call site). The number of substeps follows the
rule in pathfollow.model.substeps, over every follower of the squad. Per substep: the
scripted bodies that turn within the step are set from their scripts (scripted.py),
each follower gets the force `m (v_cmd - v) / h`, which brings its velocity to the
command during pymunk's velocity integration, before the contact solver removes any
component into a wall (docs/physics.md, "One step"), and the space steps by h. The
contact handlers (contacts.py) measure depths with walls and obstacles inside
`space.step`; after the last substep each follower's path of substep hops is checked
for tunnelling (tunnelling.py) and the squad's deepest overlap is measured from the
substep positions (nav/neighbours.py).

Body state is read and written for the whole squad at once through `pymunk.batch`:
one call reads every body's velocity (or position) into an array and one writes every
force, whatever the squad's size (docs/performance.md, "Crowds"). The values are the
ones pymunk's per-body properties give, bit for bit (tests/test_world.py). The set of
bodies in the space is fixed when the world is built (doors add and remove shapes of
the static body, never bodies), so the bodies' order in the batch is found once.
"""

from __future__ import annotations

import functools
from time import perf_counter
from typing import Any

import numpy as np
import pymunk
import pymunk.batch as batch

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.model.substeps import substeps_for
from pathfollow.nav.neighbours import deepest_overlap_in_step
from pathfollow.sim.categories import SOLID_FILTER, SOLID_STRUCT
from pathfollow.sim.chipmunk import (
    SpaceQueries,
    body_handle,
    get_position,
    get_velocity,
    set_force,
    set_position,
    set_velocity,
)
from pathfollow.sim.contacts import ContactLog
from pathfollow.sim.scripted import ScriptedMotion
from pathfollow.sim.tunnelling import SCREEN_FROM, TunnelScreen, tunnelled

_POSITION = batch.BodyFields.POSITION
_VELOCITY = batch.BodyFields.VELOCITY
_FORCE = batch.BodyFields.FORCE
_STATE = _POSITION | _VELOCITY
BATCH_FROM = SCREEN_FROM  # squad size from which bodies are read and written in batches


class BodyTable:
    """Every body of one space read or written in one call (`pymunk.batch`), with the
    squad's rows picked out: `read(field)` gives the followers' (n, 2) values in squad
    order, `write_forces(forces)` sets every follower's force (and the other bodies'
    to zero, which kinematic and static bodies ignore)."""

    __slots__ = ("_buffer", "_forces", "_rows", "_space", "_updates")

    def __init__(self, space: pymunk.Space, followers: list[pymunk.Body]) -> None:
        self._space = space
        self._buffer = batch.Buffer()
        batch.get_space_bodies(space, batch.BodyFields.BODY_ID, self._buffer)
        ids = np.frombuffer(self._buffer.int_buf(), dtype=np.uintp).tolist()
        row_of = {body_id: row for row, body_id in enumerate(ids)}
        rows = np.array([row_of[body.id] for body in followers], dtype=np.int64)
        # The squad's rows, as a slice where they are consecutive (the usual case: the
        # followers are added one after another), which numpy reads without a gather.
        self._rows: np.ndarray | slice = rows
        if len(rows) and np.array_equal(rows, np.arange(rows[0], rows[0] + len(rows))):
            self._rows = slice(int(rows[0]), int(rows[0]) + len(rows))
        self._forces = np.zeros((len(ids), 2))
        self._updates = batch.Buffer()
        self._updates.set_float_buf(self._forces.reshape(-1))

    def read(self, fields: Any) -> np.ndarray:
        """The followers' positions or velocities now, (n, 2), or with both fields
        asked for, (n, 4): x, y, vx, vy (a fresh array)."""
        buffer = self._buffer
        buffer.clear()
        batch.get_space_bodies(self._space, fields, buffer)
        stride, columns = self._layout(fields)
        values = np.frombuffer(buffer.float_buf(), dtype=np.float64).reshape(-1, stride)
        picked: np.ndarray = values[self._rows][:, columns]
        return picked if picked.base is None else picked.copy()

    @staticmethod
    @functools.cache
    def _layout(fields: Any) -> tuple[int, list[int]]:
        """A record's floats for `fields`, and the columns of x, y (then vx, vy) in it."""
        layout = batch.get_body_layout(fields)
        columns = []
        for f in (_POSITION, _VELOCITY):
            if f in fields:
                columns += [layout[f][0], layout[f][0] + 1]
        return layout.float_stride, columns

    def write_forces(self, forces: np.ndarray) -> None:
        """Set follower i's force to forces[i] (mass units/s^2)."""
        self._forces[self._rows] = forces
        batch.set_space_bodies(self._space, _FORCE, self._updates)


class Stepper:
    """Advances one world's space by whole steps of `scenario.dt`, and keeps what each
    step leaves: the step count, the followers' poses (as arrays, `positions` and
    `velocities`, and as a list of tuples, `poses`), the tunnelling flags and the
    squad's deepest overlap."""

    __slots__ = (
        "_contacts",
        "_fastest_obstacle",
        "_gain_list",
        "_gains",
        "_handles",
        "_motion",
        "_poses",
        "_queries",
        "_radii",
        "_screen",
        "_space",
        "_table",
        "dt",
        "h",
        "physics_s",
        "positions",
        "step_follower_overlap",
        "step_tunnelled",
        "step_tunnelled_each",
        "steps",
        "substeps",
        "velocities",
    )

    def __init__(
        self,
        scenario: Scenario,
        space: pymunk.Space,
        followers: list[pymunk.Body],
        motion: ScriptedMotion,
        contacts: ContactLog,
        queries: SpaceQueries,
    ) -> None:
        self._space = space
        self._motion = motion
        self._contacts = contacts
        self._queries = queries
        self.dt = scenario.dt
        self.substeps = substeps_for(scenario)
        self.h = scenario.dt / self.substeps  # s per substep
        self.steps = 0
        self.physics_s = 0.0  # s of wall time spent in space.step so far (the bench's)
        self._table = BodyTable(space, followers)
        inv_h = 1.0 / self.h  # 1/s
        # mass / h per follower, 1/s: the force per unit velocity error
        self._gains = np.array([[body.mass * inv_h] for body in followers], dtype=np.float64)
        self._gain_list = [body.mass * inv_h for body in followers]
        self._radii = np.array([f.radius for f in scenario.followers], dtype=np.float64)
        self._screen = TunnelScreen.for_squad(scenario)
        # A small squad's bodies, stepped one by one (`_step_each`); None: batched.
        self._handles = [body_handle(body) for body in followers] if self._screen is None else None
        # units/s: the fastest moving obstacle's speed (the depth screen's slack)
        self._fastest_obstacle = max((ob.speed for ob in scenario.level.obstacles), default=0.0)
        # Each follower's position (units) and velocity (units/s) at the last step's end.
        starts = [f.position for f in scenario.followers]
        self.positions = np.array(starts, dtype=np.float64).reshape(-1, 2)
        self.velocities = np.zeros_like(self.positions)
        self._poses: list[tuple[Vec, Vec]] | None = None
        self.step_tunnelled = False
        self.step_tunnelled_each = [False] * len(followers)
        self.step_follower_overlap = 0.0  # units, deepest squad overlap in the last step

    @property
    def poses(self) -> list[tuple[Vec, Vec]]:
        """Each follower's (position, velocity) at the last step's end, as tuples (made
        from the arrays once per step, on the first ask)."""
        poses = self._poses
        if poses is None:
            ps = [(x, y) for x, y in self.positions.tolist()]
            vs = [(x, y) for x, y in self.velocities.tolist()]
            poses = self._poses = list(zip(ps, vs, strict=True))
        return poses

    @poses.setter
    def poses(self, poses: list[tuple[Vec, Vec]]) -> None:
        self.positions = np.array([p for p, _ in poses], dtype=np.float64).reshape(-1, 2)
        self.velocities = np.array([v for _, v in poses], dtype=np.float64).reshape(-1, 2)
        self._poses = None

    def place(self, i: int, point: Vec) -> None:
        """Follower i's pose is now `point` (units), at rest (a teleport's)."""
        self.positions[i] = point
        self.velocities[i] = (0.0, 0.0)
        self._poses = None

    def step(self, velocities: np.ndarray) -> None:
        """Advance by one dt with follower i commanded to velocities[i] (units/s, an
        (n, 2) array, finite and within its max_speed: `World.step_squad` checks them).
        A squad below BATCH_FROM is stepped body by body (`_step_each`), a bigger one
        through `BodyTable`: the same arithmetic, the same bits."""
        if self._handles is not None:
            self._step_each(velocities)
            return
        self._contacts.start_step()
        dt = self.dt
        t0 = self.steps * dt
        t1 = (self.steps + 1) * dt
        h = self.h
        motion = self._motion
        kinematic_v = motion.kinematic_velocity
        turning, samples, player_next = motion.begin_step(t1)
        table = self._table
        commands = velocities
        gains = self._gains
        # Every follower's position after each substep: tunnelling is judged on these
        # short hops, not on the step's chord (which cuts corners a fast follower slid
        # round within the step).
        hops = np.empty((self.substeps + 1, len(commands), 2))
        hops[0] = self.positions
        velocity = self.velocities  # the followers', (n, 2) units/s, as the last step left them
        for k in range(self.substeps):
            _drive_turning(turning, kinematic_v, t0 + k * h, h)
            # A force that brings the velocity to the command during this substep's
            # velocity integration, which pymunk runs before the contact solver: the
            # solver then removes any component into a wall. Setting body.velocity
            # directly would be applied before collision detection and push the body
            # into walls every substep.
            table.write_forces((commands - velocity) * gains)
            self._physics_step(h)
            state = table.read(_STATE)  # positions and velocities, in one read
            hops[k + 1] = state[:, 0:2]
            velocity = state[:, 2:4]
            if self._screen is not None and self._fastest_obstacle > 0.0:
                self._measure_depths(hops[k + 1])
        self.positions = hops[-1].copy()
        self.velocities = np.ascontiguousarray(velocity)
        self._poses = None
        if self._screen is not None and self._fastest_obstacle == 0.0:
            self._measure_wall_depths(hops)
        self.step_follower_overlap = deepest_overlap_in_step(hops, self._radii)
        self._judge_tunnelling(hops)
        self.steps += 1
        motion.end_step(samples, player_next)

    def _step_each(self, velocities: np.ndarray) -> None:
        """`step` for a small squad: each body's state read and its force set by a
        direct Chipmunk call (chipmunk.py), which for a few bodies costs less than the
        batch's arrays."""
        handles = self._handles
        assert handles is not None
        self._contacts.start_step()
        dt, h = self.dt, self.h
        t0 = self.steps * dt
        motion = self._motion
        kinematic_v = motion.kinematic_velocity
        turning, samples, player_next = motion.begin_step((self.steps + 1) * dt)
        hops: list[list[tuple[float, float]]] = [[(x, y)] for x, y in self.positions.tolist()]
        driven = list(zip(handles, velocities.tolist(), self._gain_list, hops, strict=True))
        for k in range(self.substeps):
            _drive_turning(turning, kinematic_v, t0 + k * h, h)
            for handle, (vx, vy), gain, _ in driven:  # the force of `step`, body by body
                v = get_velocity(handle)
                set_force(handle, ((vx - v.x) * gain, (vy - v.y) * gain))
            self._physics_step(h)
            for handle, _, _, trail in driven:
                p = get_position(handle)
                trail.append((p.x, p.y))
        ends, speeds = [], []
        each = self.step_tunnelled_each
        for i, (handle, trail) in enumerate(zip(handles, hops, strict=True)):
            v = get_velocity(handle)
            ends.append(trail[-1])
            speeds.append((v.x, v.y))
            each[i] = tunnelled(self._queries, trail)
        self.positions = np.array(ends, dtype=np.float64).reshape(-1, 2)
        self.velocities = np.array(speeds, dtype=np.float64).reshape(-1, 2)
        self._poses = None
        self.step_follower_overlap = (
            deepest_overlap_in_step(np.array(hops).transpose(1, 0, 2), self._radii)
            if len(hops) > 1
            else 0.0
        )
        self.step_tunnelled = any(each)
        self.steps += 1
        motion.end_step(samples, player_next)

    def _measure_depths(self, points: np.ndarray) -> None:
        """A big squad's contact depths after a substep, from the positions `points`:
        for each follower the screen finds near a solid, its radius less its centre's
        distance to the nearest wall or obstacle surface (a point query), the depth of
        its deepest contact (contacts.py's `deepen`)."""
        slack = self._fastest_obstacle * self.dt  # units an obstacle moves in a step
        assert self._screen is not None
        obstacles = self._motion.obstacle_samples
        near = self._screen.near_solids(points, self._radii, obstacles, slack)
        self._query_depths(points, near)

    def _measure_wall_depths(self, hops: np.ndarray) -> None:
        """`_measure_depths` of every substep of a step at once, after it (`hops`, the
        substep positions): for a world without moving obstacles, whose solids stand
        still within a step, so a query after the step is the query at the substep."""
        assert self._screen is not None
        points = hops[1:].reshape(-1, 2)
        radii = np.tile(self._radii, len(hops) - 1)
        near = self._screen.near_solids(points, radii, (), 0.0)
        if len(near):
            self._query_depths(points, near, len(self._radii))

    def _query_depths(self, points: np.ndarray, near: np.ndarray, squad: int = 0) -> None:
        """The point queries of `_measure_depths` for the rows `near` of `points` (row r
        is follower r % squad, or r itself when `squad` is 0)."""
        if not len(near):
            return
        queries, contacts = self._queries, self._contacts
        radii = self._radii
        for row in near.tolist():
            i = row % squad if squad else row
            x, y = points[row].tolist()
            r = float(radii[i])
            distance = queries.nearest_distance((x, y), r, SOLID_STRUCT)
            if distance is not None and distance < r:
                depth = r - distance
                label = None
                if depth > contacts.step_penetration:  # the deepest yet: name it
                    label = self._label_at((x, y), r)
                contacts.deepen(i, depth, label)

    def _label_at(self, point: Vec, radius: float) -> str | None:
        """The label of the solid nearest `point` within `radius` (units)."""
        info = self._space.point_query_nearest(point, radius, SOLID_FILTER)
        if info is None or info.shape is None:
            return None
        return self._contacts.shape_labels.get(info.shape)

    def _judge_tunnelling(self, hops: np.ndarray) -> None:
        """Each follower's tunnelling flag for the step whose substep positions are
        `hops` (substeps + 1, n, 2): the exact test (tunnelling.py) for every follower
        the screen cannot clear."""
        each = self.step_tunnelled_each
        assert self._screen is not None  # the batched step's squads have one
        each[:] = [False] * len(each)
        queries = self._queries
        for i in self._screen.suspects(hops, self._motion.obstacle_samples).tolist():
            each[i] = tunnelled(queries, [(x, y) for x, y in hops[:, i].tolist()])
        self.step_tunnelled = any(each)

    def bare_substep(self) -> None:
        """One substep of the physics alone: no commands, no scripts, no bookkeeping
        (the bench's measure of pymunk's own cost; it moves the world, so a world
        stepped this way is for timing only)."""
        self._physics_step(self.h)

    def _physics_step(self, h: float) -> None:
        t0 = perf_counter()
        self._space.step(h)  # the only call of space.step in the project
        self.physics_s += perf_counter() - t0


def _drive_turning(turning: Any, kinematic_v: Any, ts: float, h: float) -> None:
    """Set each obstacle that turns within the step (`turning`: script, body handle,
    slot) to its script's position at `ts` and the velocity that takes it to the
    script's position at `ts + h` (s) in the substep."""
    for script, ob_handle, slot in turning:
        xa, ya, _, _, _ = script.sample(ts)
        xb, yb, _, _, _ = script.sample(ts + h)
        set_position(ob_handle, (xa, ya))
        scripted = ((xb - xa) / h, (yb - ya) / h)
        set_velocity(ob_handle, scripted)
        kinematic_v[slot] = scripted
