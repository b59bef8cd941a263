"""The observation vector of `pathfollow/Follow-v0`: what a learned follower sees.

Everything is relative to the follower's centre, in world axes (a disc has no heading
to turn them by), scaled so each component lies in [-1, 1] (or [0, 1]) and clipped
there; `layout` gives the Box bounds and names every component, in order:

- `velocity`: the follower's vx, vy (units/s) over max_speed;
- `player`: the target's x, y minus the follower's (units) over the world's diagonal;
- `player_velocity`: the target's vx, vy over max_speed, clipped to [-2, 2];
- `rays`: `rays` range readings at angles 2 pi k / rays from +x: units to the first
  wall, boundary or obstacle over `ray_range`, in [0, 1] (1: nothing in range);
- `obstacles`: the `k_obstacles` nearest moving obstacles, each dx, dy (units, over
  `ray_range`), vx, vy (over max_speed) and present (1, or 0 for an empty slot, whose
  other values are 0);
- `boids` (with `controller_features`): the `k_boids` nearest boids' dx, dy over
  `ray_range` (0 for empty slots);
- `mates` (squad env): the other followers' dx, dy over `ray_range`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pathfollow.episode.runner import Episode
from pathfollow.nav.raycast import RayCaster

PLAYER_SPEED_BOUND = 2.0  # player velocity / max_speed is clipped to this


@dataclass(frozen=True)
class Layout:
    """How the observation vector is made (the env's options), and its bounds."""

    rays: int = 16
    ray_range: float = 10.0  # units
    k_obstacles: int = 4
    k_boids: int = 0  # 0: no boid features
    mates: int = 0  # squad env: other followers observed

    def slices(self) -> dict[str, slice]:
        sizes = {
            "velocity": 2,
            "player": 2,
            "player_velocity": 2,
            "rays": self.rays,
            "obstacles": 5 * self.k_obstacles,
            "boids": 2 * self.k_boids,
            "mates": 2 * self.mates,
        }
        out, at = {}, 0
        for name, n in sizes.items():
            out[name] = slice(at, at + n)
            at += n
        return out

    @property
    def size(self) -> int:
        return int(max(s.stop for s in self.slices().values()))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        low = np.full(self.size, -1.0, dtype=np.float32)
        high = np.full(self.size, 1.0, dtype=np.float32)
        sl = self.slices()
        low[sl["player_velocity"]], high[sl["player_velocity"]] = (
            -PLAYER_SPEED_BOUND,
            PLAYER_SPEED_BOUND,
        )
        low[sl["rays"]] = 0.0
        present = np.arange(sl["obstacles"].start + 4, sl["obstacles"].stop, 5)
        low[present] = 0.0
        return low, high

    def directions(self) -> np.ndarray:
        angles = np.arange(self.rays) * (2.0 * math.pi / max(self.rays, 1))
        return np.column_stack((np.cos(angles), np.sin(angles)))


def observe(
    ep: Episode,
    i: int,
    layout: Layout,
    directions: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray],
    caster: RayCaster,
) -> np.ndarray:
    """Follower i's observation vector (float32, clipped to `bounds`, which are
    `layout.bounds()`; `directions` are `layout.directions()`; `caster` the episode
    world's compiled range finder, which answers as `World.ray_distances`)."""
    world = ep.world
    scenario = ep.scenario
    speed = scenario.followers[i].max_speed
    (fx, fy), (fvx, fvy) = world.follower_pose(i)
    px, py = world.target_of(i)
    pvx, pvy = world.player_velocity
    view = math.hypot(*scenario.size)
    reach = layout.ray_range
    parts: list[Any] = [
        [fvx / speed, fvy / speed, (px - fx) / view, (py - fy) / view, pvx / speed, pvy / speed]
    ]
    if layout.rays:
        parts.append(caster.cast((fx, fy), directions, reach, world.obstacle_positions()) / reach)
    if layout.k_obstacles:
        block = np.zeros((layout.k_obstacles, 5))
        if scenario.obstacles:
            states = world.obstacle_states()
            near = sorted(
                states, key=lambda s: (s[0] - fx) * (s[0] - fx) + (s[1] - fy) * (s[1] - fy)
            )[: layout.k_obstacles]
            for k, (ox, oy, ovx, ovy) in enumerate(near):
                block[k] = ((ox - fx) / reach, (oy - fy) / reach, ovx / speed, ovy / speed, 1.0)
        parts.append(block.ravel())
    if layout.k_boids:
        block = np.zeros((layout.k_boids, 2))
        boids = ep.flock.positions()
        if len(boids):
            rel = boids - (fx, fy)
            order = np.argsort(np.hypot(rel[:, 0], rel[:, 1]), kind="stable")[: layout.k_boids]
            block[: len(order)] = rel[order] / reach
        parts.append(block.ravel())
    if layout.mates:
        block = np.zeros((layout.mates, 2))
        others = [p for k, p in enumerate(world.follower_positions()) if k != i][: layout.mates]
        for k, (ox, oy) in enumerate(others):
            block[k] = ((ox - fx) / reach, (oy - fy) / reach)
        parts.append(block.ravel())
    low, high = bounds
    out = np.concatenate(parts).astype(np.float32)
    clipped: np.ndarray = np.minimum(np.maximum(out, low), high)
    return clipped
