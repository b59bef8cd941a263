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

import numpy as np

from pathfollow.episode.runner import Episode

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
) -> np.ndarray:
    """Follower i's observation vector (float32, clipped to `bounds`, which are
    `layout.bounds()`; `directions` are `layout.directions()`)."""
    world = ep.world
    scenario = ep.scenario
    f = scenario.followers[i]
    speed = f.max_speed
    (fx, fy), (fvx, fvy) = world.follower_pose(i)
    px, py = world.target_of(i)
    pvx, pvy = world.player_velocity
    view = math.hypot(*scenario.size)
    reach = layout.ray_range
    out = np.zeros(layout.size, dtype=np.float64)
    sl = layout.slices()
    out[sl["velocity"]] = (fvx / speed, fvy / speed)
    out[sl["player"]] = ((px - fx) / view, (py - fy) / view)
    out[sl["player_velocity"]] = (pvx / speed, pvy / speed)
    if layout.rays:
        out[sl["rays"]] = world.ray_distances((fx, fy), directions, reach) / reach
    if layout.k_obstacles and scenario.obstacles:
        states = np.array(world.obstacle_states(), dtype=np.float64).reshape(-1, 4)
        rel = states[:, 0:2] - (fx, fy)
        order = np.argsort(np.hypot(rel[:, 0], rel[:, 1]), kind="stable")[: layout.k_obstacles]
        block = np.zeros((layout.k_obstacles, 5))
        block[: len(order), 0:2] = rel[order] / reach
        block[: len(order), 2:4] = states[order, 2:4] / speed
        block[: len(order), 4] = 1.0
        out[sl["obstacles"]] = block.ravel()
    if layout.k_boids:
        boids = ep.flock.positions()
        if len(boids):
            rel = boids - (fx, fy)
            order = np.argsort(np.hypot(rel[:, 0], rel[:, 1]), kind="stable")[: layout.k_boids]
            block = np.zeros((layout.k_boids, 2))
            block[: len(order)] = rel[order] / reach
            out[sl["boids"]] = block.ravel()
    if layout.mates:
        others = [p for k, p in enumerate(world.follower_positions()) if k != i][: layout.mates]
        block = np.zeros((layout.mates, 2))
        for k, (ox, oy) in enumerate(others):
            block[k] = ((ox - fx) / reach, (oy - fy) / reach)
        out[sl["mates"]] = block.ravel()
    low, high = bounds
    return np.clip(out, low, high).astype(np.float32)
