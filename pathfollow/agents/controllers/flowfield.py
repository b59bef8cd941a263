"""`flowfield`: a flow field to the player (Emerson, "Crowd Pathfinding and Steering
Using Flow Field Tiles", Game AI Pro, 2013, chapter 23; the shared fields of Supreme
Commander 2's crowds).

An integration field, the geodesic cost-to-go to the player's cell over the level's
free cells (nav/navfield.py, Dijkstra's algorithm from the goal), gives each cell its
downhill neighbour, the flow. The follower goes straight at the player where its line
to it crosses only free cells, else at the point a few cells down the flow from its
own cell, and slows over its last stretch to its stopping distance. The field is
recomputed when the player changes cell and when the walls change.

In a crowd (`[[crowds]]` with `controller = "flowfield"`) all members share the one
field and are decided in one batched call, with separation and no-shoving among
neighbours (agents/crowd.py); this controller is the same steering for one follower,
for squads and for every other place a controller goes.
"""

from __future__ import annotations

import numpy as np

from pathfollow.agents.crowd import CrowdBrain, CrowdView
from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.nav.level_change import LevelChange


class FlowFieldController:
    """One follower steered by the flow field of its target (module docstring)."""

    name = "flowfield"

    def __init__(self) -> None:
        self._brain: CrowdBrain | None = None
        self._dt = 1.0 / 60.0  # s: the scenario's, at reset
        self.command: Vec = (0.0, 0.0)

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        self._brain = CrowdBrain(self.name, scenario, np.array([follower], dtype=np.int64))
        self._dt = scenario.dt
        self.command = (0.0, 0.0)

    def act(self, obs: Observation) -> Vec:
        assert self._brain is not None, "reset() first"
        obstacles = np.column_stack([obs.obstacles, obs.obstacle_velocities]).reshape(-1, 4)
        view = CrowdView(
            t=obs.t,
            dt=self._dt,
            positions=obs.follower.reshape(1, 2),
            velocities=obs.follower_velocity.reshape(1, 2),
            target=obs.player,
            target_velocity=obs.player_velocity,
            boids=obs.boids,
            obstacles=obstacles,
        )
        vx, vy = self._brain.decide(view)[0].tolist()
        self.command = (vx, vy)
        return self.command

    def debug(self) -> dict[str, Vec | None]:
        return {"force": self.command}

    def level_changed(self, change: LevelChange) -> None:
        """The shared field is made again over the new walls."""
        if self._brain is not None:
            self._brain.level_changed(change)
