"""`bench pf`: speed and quality of the flock and `pf` (docs/cli.md, `bench pf`).

Markdown tables of figures measured in this one run (medians; never asserted in tests):
the flock update per step, the `pf` decision cost, the realtime factor of a 60 s
episode of moving.toml at several flock sizes, and, on every bundled scenario where the
player stands, pf's mean time to target against the lower bound. docs/pf.md quotes it.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Iterator, Sequence

from pathfollow.episode.runner import Episode, run_episode
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.model.scenario import bundled_scenarios, load_scenario
from pathfollow.model.vary import draw

FLOCK_SIZES = (70, 90, 1000, 5000)  # boids of the flock-update rows
EPISODE_SIZES = (90, 1000)  # boids of the episode rows
FLOCK_STEPS = 500  # flock updates timed per size
EPISODE_REPEATS = 3  # 60 s episodes timed per size
QUALITY_SEEDS = range(10)


def flock_update_ms(count: int) -> float:
    """Median ms of one flock update with `count` boids, after 60 steps of moving.toml."""
    scenario = load_scenario("moving", [f"flock.count={count}"])
    ep = Episode.start(scenario, "direct", 0)
    for _ in range(60):  # let the flock leave its spawn disc
        ep.step(commands=[(0.0, 0.0)])
    world, flock, rows = ep.world, ep.flock, ep.obstacle_rows
    times = []
    for _ in range(FLOCK_STEPS):
        t0 = time.perf_counter()
        flock.step(world.dt, world.follower_pose(0)[0], world.player_position, rows)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def episode(count: int) -> tuple[float, float, float]:
    """Medians over EPISODE_REPEATS runs of the full 60 s (not stopped at reach)."""
    scenario = load_scenario("moving", [f"flock.count={count}"])
    results = [
        run_episode(scenario, "pf", 0, stop_on_reach=False)[0] for _ in range(EPISODE_REPEATS)
    ]
    return (
        statistics.median(r.realtime_factor for r in results),
        statistics.median(r.decision_ms_median for r in results),
        statistics.median(r.decision_ms_p95 for r in results),
    )


def pf_lines(sizes: Sequence[int] | None = None) -> Iterator[str]:
    """The three tables, line by line, the flock update at `sizes` boids (default
    FLOCK_SIZES)."""
    run_episode(load_scenario("moving"), "pf", 0)  # load the compiled kernels first
    yield (
        f"machine: {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}; date: {time.strftime('%Y-%m-%d')}\n"
    )
    sizes = list(sizes or FLOCK_SIZES)
    yield "| boids | flock update per step (median) |"
    yield "|---|---|"
    for n in sizes:
        yield f"| {n} | {flock_update_ms(n):.3f} ms |"
    yield (
        "\n| boids | 60 s moving.toml episode with pf: realtime factor | pf decision median | p95 |"
    )
    yield "|---|---|---|---|"
    for n in EPISODE_SIZES:
        factor, median, p95 = episode(n)
        yield f"| {n} | {factor:.0f}x | {median:.4f} ms | {p95:.4f} ms |"
    yield "\n| scenario | lower bound | pf mean time (10 seeds, 70 boids) | ratio |"
    yield "|---|---|---|---|"
    for path in bundled_scenarios():
        scenario = load_scenario(path)
        # Each seed's own world ([vary] draws one per seed) and its bound.
        bounds = [lower_bound_time(draw(scenario, s).scenario) for s in QUALITY_SEEDS]
        if None in bounds:
            continue
        runs = [run_episode(scenario, "pf", s)[0].time_to_target for s in QUALITY_SEEDS]
        done = [(t, b) for t, b in zip(runs, bounds, strict=True) if t is not None and b]
        mean = statistics.fmean(t for t, _ in done) if done else float("nan")
        ratio = statistics.fmean(t / b for t, b in done) if done else float("nan")
        bound = statistics.fmean(b for b in bounds if b is not None)
        yield (
            f"| {scenario.name} | {bound:.2f} s | {mean:.2f} s "
            f"({len(done)}/{len(runs)} reached) | {ratio:.2f} |"
        )
