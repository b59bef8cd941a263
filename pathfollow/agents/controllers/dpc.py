"""`dpc`: Dynamic Particle Chain, a RECONSTRUCTION.

Espelosin, Acosta and Alonso, "A dynamic particle chain approach for pathfinding",
Applied Soft Computing 13(4), 2013. No public text or code of it was found, so this
follows the description the paper under study gives of it (Harsadi et al. 2021,
section 1: boids explore, "the algorithm method moves from one boid's point to another
according to the nearest radius", "choosing boid in nearest radius with its target and
unimpaired track"), using the same flock as `pf`:

- From the follower, take the visible boid within `LINK_RADIUS` that is nearest the
  target (the player), and repeat from that boid until the target is visible from the
  last link. A link must be strictly nearer the target than the one before it, so the
  chain cannot cycle; it stops after `MAX_LINKS` links or when no boid qualifies.
- The follower seeks the first link at full speed (or the player, when it is in sight
  or the chain is empty).
- The chain is rebuilt at every decision.

Assumptions, since the source is silent:
- link radius 5 units (the paper's area width), measured centre to centre;
- "visible" is the world's swept-disc line of sight for the follower's radius, against
  walls and moving obstacles, so every link is a leg the follower can actually run;
- ties on distance to the target go to the lower boid index (deterministic);
- rebuild period: every decision (every physics step).
- For a fair comparison with `pf` (whose improved variant has it), `dpc` gets the same
  stall recovery (recovery.py): after 1.5 s without 0.5 units of progress it follows
  the navigation field's path for 1 s. Without it a chain of boids that are themselves
  caught in a U-shaped trap never leads out (a strawman).
"""

from __future__ import annotations

import math

import numpy as np

from pathfollow.agents.controllers.base import agent_points, seek
from pathfollow.agents.controllers.recovery import StallWatch, visible_path_point
from pathfollow.agents.observation import Observation, Sensing
from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.nav.level_change import LevelChange, free_after
from pathfollow.nav.navfield import NavigationField

LINK_RADIUS = 5.0  # units
MAX_LINKS = 32  # links per chain at most


class DpcController:
    name = "dpc"

    def __init__(self) -> None:
        self.chain: list[Vec] = []
        self.command: Vec = (0.0, 0.0)

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        me = scenario.followers[follower]
        self.max_speed = me.max_speed
        self.radius = me.radius
        self.nav = NavigationField(scenario.level.at(0.0), clearance=me.radius)
        self.stall = StallWatch(near=2.0 * me.radius)
        self.chain = []
        self.command = (0.0, 0.0)

    def debug(self) -> dict[str, Vec | None]:
        return {"waypoint": self.chain[0] if self.chain else None, "force": self.command}

    def planned_path(self, start: Vec) -> list[Vec]:
        """For drawing: from `start` along the particle chain."""
        return [start, *self.chain] if self.chain else []

    def level_changed(self, change: LevelChange) -> None:
        """The static walls changed: the navigation field is repaired where its free
        cells flipped, and the chain is built again."""
        self.nav.restrict(free_after(change, self.nav.free, self.nav.cell, self.radius))
        self.chain = []

    def act(self, obs: Observation) -> Vec:
        world = obs.sensing
        f, p = agent_points(obs)
        t = obs.t
        if self.stall.update(t, math.dist(f, p)):
            self.chain = []
        if world.clear_path(f, p):
            self.chain = []
            target = p
        elif self.stall.recovering(t):
            point = visible_path_point(self.nav, world, f, p)
            self.chain = [point] if point is not None else []
            target = point if point is not None else p
        else:
            self.chain = build_chain(obs.boids, world, f, p, self.radius)
            target = self.chain[0] if self.chain else p
        self.command = seek(f, target, self.max_speed)
        return self.command


def build_chain(boids: np.ndarray, world: Sensing, f: Vec, p: Vec, reach: float) -> list[Vec]:
    """The particle chain from f toward p through visible boids (see the module doc)."""
    chain: list[Vec] = []
    if boids.shape[0] == 0:
        return chain
    to_target = np.hypot(boids[:, 0] - p[0], boids[:, 1] - p[1])
    order = np.argsort(to_target, kind="stable")  # nearest the target first, ties by index
    xs, ys = boids[order, 0], boids[order, 1]
    dist_sorted = to_target[order]
    current, current_d = f, math.dist(f, p)
    for _ in range(MAX_LINKS):
        if world.clear_path(current, p):
            break
        near = np.hypot(xs - current[0], ys - current[1]) <= LINK_RADIUS
        candidates = np.flatnonzero(near & (dist_sorted < current_d))
        link = None
        for k in candidates:
            q = (float(xs[k]), float(ys[k]))
            if math.dist(q, current) > reach and world.clear_path(current, q):
                link = q
                current_d = float(dist_sorted[k])
                break
        if link is None:
            break
        chain.append(link)
        current = link
    return chain
