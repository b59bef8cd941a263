"""The controller protocol: `reset` once per episode, then `act` once per control tick.

One algorithm per file behind one small base class, as in python-pathfinding and
PythonRobotics. A controller returns the follower's desired
velocity in units/s; the world clips it to `follower.max_speed` and rejects non-finite
values before they reach the physics.

A controller may also have `level_changed(change)`, called when the level's static
walls change at run time (a door shuts or opens, a game calls `Squad.level_changed`)
with a `pathfollow.nav.level_change.LevelChange`: it brings what it planned over the
walls up to date (every bundled controller has one). One without it is `reset` again
for the new level, with a fresh generator: it loses what it had learnt.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

import numpy as np

from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario


@runtime_checkable
class Controller(Protocol):
    """What the episode runner drives. `name` is the registry name."""

    name: str

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        """Prepare for a new episode, driving `scenario.followers[follower]` (its radius,
        speed and start). `rng` is this controller's child of the episode's generator."""

    def act(self, obs: Observation) -> Vec:
        """Return the desired follower velocity (vx, vy) in units/s."""

    def debug(self) -> dict[str, Vec | None]:
        """Optional drawing hints for the renderer, e.g. {"waypoint": (x, y)}."""


def agent_points(obs: Observation) -> tuple[Vec, Vec]:
    """The follower's and the player's positions as plain float pairs."""
    fx, fy = obs.follower.tolist()  # Python floats, the array's values exactly
    px, py = obs.player.tolist()
    return (fx, fy), (px, py)


def agent_velocity(obs: Observation) -> Vec:
    """The player's (the target's) velocity as a plain float pair, units/s."""
    vx, vy = obs.player_velocity.tolist()
    return (vx, vy)


def seek(f: Vec, target: Vec, speed: float) -> Vec:
    """Velocity of magnitude `speed` from f toward target (Reynolds' "seek"); zero on it."""
    dx, dy = target[0] - f[0], target[1] - f[1]
    d = math.hypot(dx, dy)
    if d < 1e-12:
        return (0.0, 0.0)
    return (dx / d * speed, dy / d * speed)
