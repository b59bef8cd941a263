"""Scripted motion: the moving obstacles and the player, kinematic bodies that follow
their scripts exactly (pathfollow.base.motion), or for the player, the keyboard.

Each step, a body that stays on one straight leg of its script for the whole dt (or a
driven player) gets one velocity for the step; one that turns within the dt is set
from the script on every substep (`begin_step` lists those for the substep loop of
stepping.py). After the step every body is snapped to its script's sample, so at every
step it sits exactly (bit for bit) where the script puts it (docs/physics.md, "One
step"). A kinematic body's velocity is set only when it changes: a repeat costs a
Chipmunk setter and changes nothing.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pathfollow.base.motion import ScriptedPath
from pathfollow.model.scenario import Scenario
from pathfollow.nav.distance_field import wall_distance_field
from pathfollow.sim.build import Bodies
from pathfollow.sim.chipmunk import body_handle, set_position, set_velocity

Sample = tuple[float, float, float, float, int]  # a script's (x, y, vx, vy, leg) at a time
Turning = list[tuple[ScriptedPath, Any, int]]  # (script, body handle, kinematic slot)


class ScriptedMotion:
    """Where the obstacles and the player are, and how their bodies get to the next step."""

    __slots__ = (
        "_dt",
        "_obstacle_handles",
        "_player_handle",
        "_scenario",
        "kinematic_velocity",
        "level",
        "obstacle_samples",
        "obstacle_scripts",
        "player_command",
        "player_sample",
        "player_script",
    )

    def __init__(self, scenario: Scenario, bodies: Bodies) -> None:
        self._scenario = scenario
        self._dt = scenario.dt
        self.obstacle_scripts = bodies.obstacle_scripts
        self.player_script = bodies.player_script
        self._obstacle_handles = [body_handle(body) for body in bodies.obstacle_bodies]
        self._player_handle = body_handle(bodies.player_body)
        # The velocity each kinematic body (the obstacles, then the player) was last
        # given; all start at rest.
        self.kinematic_velocity: list[tuple[float, float]] = [(0.0, 0.0)] * (
            len(bodies.obstacle_bodies) + 1
        )
        # Script samples at the current time, refreshed by `end_step`.
        self.obstacle_samples: list[Sample] = [s.sample(0.0) for s in self.obstacle_scripts]
        self.player_sample: Sample = self.player_script.sample(0.0)
        self.player_command: tuple[float, float] | None = None  # units/s, when driven
        # The walls a driven player is kept out of: the static ones and the shut doors
        # (`World.set_doors` keeps it up to date).
        self.level = scenario.level.at(0.0)

    def begin_step(self, t1: float) -> tuple[Turning, list[Sample], Sample]:
        """Set the velocities of the bodies that move linearly until time `t1` (s, the
        step's end); return those to be set on every substep, and every obstacle's and
        the player's sample at `t1`."""
        dt = self._dt
        kinematic_v = self.kinematic_velocity
        # The player's sample at the end of the step, and how its body gets there: at
        # one velocity when it stays on one straight leg (or is driven), else set from
        # the script on every substep, as the obstacles are.
        x0, y0, _, _, leg0 = self.player_sample
        if self.player_command is None:
            player_next = self.player_script.sample(t1)
        else:
            player_next = self._driven_player(*self.player_command)
        player_turns = self.player_command is None and player_next[4] != leg0
        player_slot = len(self._obstacle_handles)  # the player's entry in kinematic_v
        if not player_turns:
            velocity = ((player_next[0] - x0) / dt, (player_next[1] - y0) / dt)
            if kinematic_v[player_slot] != velocity:  # a repeat costs a setter: skip it
                set_velocity(self._player_handle, velocity)
                kinematic_v[player_slot] = velocity
        # Obstacles on one straight leg for the whole step move linearly: one velocity
        # does it. Those that turn within the step are set from the script per substep.
        turning: Turning = []
        samples = [script.sample(t1) for script in self.obstacle_scripts]
        for k, (script, ob_handle, (x0, y0, _, _, leg0), (x1, y1, _, _, leg1)) in enumerate(
            zip(
                self.obstacle_scripts,
                self._obstacle_handles,
                self.obstacle_samples,
                samples,
                strict=True,
            )
        ):
            if leg0 == leg1:
                velocity = ((x1 - x0) / dt, (y1 - y0) / dt)
                if kinematic_v[k] != velocity:
                    set_velocity(ob_handle, velocity)
                    kinematic_v[k] = velocity
            else:
                turning.append((script, ob_handle, k))
        if player_turns:
            turning.append((self.player_script, self._player_handle, player_slot))
        return turning, samples, player_next

    def end_step(self, samples: list[Sample], player_next: Sample) -> None:
        """Snap every body to its sample at the step's end (from `begin_step`), so the
        obstacles sit exactly where their scripts put them at every step."""
        for ob_handle, (x1, y1, _, _, _) in zip(self._obstacle_handles, samples, strict=True):
            set_position(ob_handle, (x1, y1))
        self.obstacle_samples = samples
        self.player_sample = player_next
        set_position(self._player_handle, player_next[:2])

    def _driven_player(self, vx: float, vy: float) -> Sample:
        """The player's next sample when driven: it moves unless that would put its disc
        into a wall, a shut door or out of the world (it then stands)."""
        x, y, _, _, _ = self.player_sample
        nx, ny = x + vx * self._dt, y + vy * self._dt
        radius = self._scenario.player.radius
        field = wall_distance_field(self.level)
        inside = float(field.sample(np.array([nx]), np.array([ny]))[0]) >= radius
        if inside and (vx or vy):
            return nx, ny, vx, vy, -1
        return x, y, 0.0, 0.0, -1
