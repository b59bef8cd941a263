"""Steps per second of `pathfollow/Follow-v0` (docs/envs.md): one env in-process, and
two async envs through `gymnasium.make_vec`, with and without boids.

`python tools/env_speed.py [STEPS]` prints a Markdown table; random actions, the bundled
`moving` world, episodes reset as they end. Medians of 3 runs each.
"""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time

import gymnasium as gym
import numpy as np

import pathfollow.envs
from pathfollow.envs import FollowEnv

STEPS = 3000  # env steps per measurement (per env)


def single(boids: int, steps: int) -> float:
    env = FollowEnv(scenario="moving", boids=boids)
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, 2)).astype(np.float32)
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


def vector(boids: int, steps: int, n: int = 2) -> float:
    envs = gym.make_vec(
        pathfollow.envs.ENV_ID,
        num_envs=n,
        vectorization_mode="async",
        scenario="moving",
        boids=boids,
    )
    envs.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, n, 2)).astype(np.float32)
    t0 = time.perf_counter()
    for a in actions:
        envs.step(a)  # autoreset: finished envs reset on the next step
    rate = n * steps / (time.perf_counter() - t0)
    envs.close()
    return rate


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else STEPS
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}; date: {time.strftime('%Y-%m-%d')}; {steps} steps\n"
    )
    print("| setting | boids | env steps/s (median of 3) |")
    print("|---|---|---|")
    single(0, 50)  # compile the kernels and warm the caches first
    for boids in (0, 70):
        rate = statistics.median(single(boids, steps) for _ in range(3))
        print(f"| 1 env, in-process | {boids} | {rate:,.0f} |", flush=True)
    for boids in (0, 70):
        rate = statistics.median(vector(boids, steps) for _ in range(3))
        print(f"| 2 envs, async | {boids} | {rate:,.0f} |", flush=True)


if __name__ == "__main__":
    main()
