"""`bench env-speed`: steps per second of `pathfollow/Follow-v0` (docs/envs.md), one env
in-process and two async envs through `gymnasium.make_vec`, with and without boids
(docs/cli.md, `bench env-speed`).

Random actions, the bundled `moving` world, episodes reset as they end; medians of 3
runs each. The environment is the layer above this one's (pathfollow.envs): the command
hands in its class and its registered id. Needs the optional extra `pathfollow[gym]`.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

STEPS = 3000  # env steps per measurement (per env)
BOIDS = (0, 70)  # flock sizes measured
ENVS = 2  # async envs of the vector rows
REPEATS = 3  # runs a median is over


def single(make_env: Callable[..., Any], boids: int, steps: int) -> float:
    """Env steps per second of one env made by `make_env` in this process."""
    env = make_env(scenario="moving", boids=boids)
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, 2)).astype(np.float32)
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


def vector(env_id: str, boids: int, steps: int, n: int = ENVS) -> float:
    """Env steps per second, summed, of `n` async envs of the registered `env_id`."""
    import gymnasium as gym

    envs = gym.make_vec(
        env_id,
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


def env_speed_lines(
    make_env: Callable[..., Any], env_id: str, steps: int | None = None
) -> Iterator[str]:
    """The machine and the table, line by line, `steps` (default STEPS) per run."""
    steps = steps or STEPS
    yield (
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}; date: {time.strftime('%Y-%m-%d')}; {steps} steps\n"
    )
    yield "| setting | boids | env steps/s (median of 3) |"
    yield "|---|---|---|"
    single(make_env, 0, 50)  # compile the kernels and warm the caches first
    for boids in BOIDS:
        rate = statistics.median(single(make_env, boids, steps) for _ in range(REPEATS))
        yield f"| 1 env, in-process | {boids} | {rate:,.0f} |"
    for boids in BOIDS:
        rate = statistics.median(vector(env_id, boids, steps) for _ in range(REPEATS))
        yield f"| {ENVS} envs, async | {boids} | {rate:,.0f} |"
