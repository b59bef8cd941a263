"""The step: one fixed dt in equal substeps, and the project's only call of `space.step`.

`Stepper._physics_step` is the only place that calls `space.step` (pymunk's own advice,
and docs/physics.md: fixed step, one call site). The number of substeps follows the
rule in pathfollow.model.substeps, over every follower of the squad. Per substep: the
scripted bodies that turn within the step are set from their scripts (scripted.py),
each follower gets the force `m (v_cmd - v) / h`, which brings its velocity to the
command during pymunk's velocity integration, before the contact solver removes any
component into a wall (docs/physics.md, "One step"), and the space steps by h. The
contact handlers (contacts.py) measure depths inside `space.step`; after the last
substep each follower's path of substep hops is checked for tunnelling
(tunnelling.py).

Body state is read and written through chipmunk.py (the same Chipmunk calls as
pymunk's properties, without their Python overhead: docs/performance.md). The
substep loop reads only locals, besides its one `_physics_step` call.
"""

from __future__ import annotations

import pymunk

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.model.substeps import substeps_for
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
from pathfollow.sim.tunnelling import tunnelled


class Stepper:
    """Advances one world's space by whole steps of `scenario.dt`, and keeps what each
    step leaves: the step count, the followers' poses and the tunnelling flags."""

    __slots__ = (
        "_contacts",
        "_gains",
        "_handles",
        "_motion",
        "_queries",
        "_space",
        "dt",
        "h",
        "poses",
        "step_tunnelled",
        "step_tunnelled_each",
        "steps",
        "substeps",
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
        self._handles = [body_handle(body) for body in followers]
        inv_h = 1.0 / self.h  # 1/s
        self._gains = [body.mass * inv_h for body in followers]
        # Each follower's position (units) and velocity (units/s) at the last step's end.
        self.poses: list[tuple[Vec, Vec]] = [(f.position, (0.0, 0.0)) for f in scenario.followers]
        self.step_tunnelled = False
        self.step_tunnelled_each = [False] * len(followers)

    def step(self, velocities: list[tuple[float, float]]) -> None:
        """Advance by one dt with follower i commanded to velocities[i] (units/s,
        finite and within its max_speed: `World.step_squad` checks them)."""
        handles = self._handles
        self._contacts.start_step()
        self.step_tunnelled = False
        dt = self.dt
        t0 = self.steps * dt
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
        queries = self._queries
        for i, (handle, trail) in enumerate(zip(handles, hops, strict=True)):
            v = get_velocity(handle)
            poses.append((trail[-1], (v.x, v.y)))
            tunnelled_each[i] = tunnelled(queries, trail)
        self.poses = poses
        self.step_tunnelled = any(tunnelled_each)
        self.steps += 1
        motion.end_step(samples, player_next)

    def bare_substep(self) -> None:
        """One substep of the physics alone: no commands, no scripts, no bookkeeping
        (the bench's measure of pymunk's own cost; it moves the world, so a world
        stepped this way is for timing only)."""
        self._physics_step(self.h)

    def _physics_step(self, h: float) -> None:
        self._space.step(h)  # the only call of space.step in the project
