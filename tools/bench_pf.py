"""Speed and quality benchmark of the flock and `pf`. Run with `make bench-pf`.

Prints Markdown tables of figures measured in this one run (medians; never asserted in
tests): the flock update per step, the `pf` decision cost, the realtime factor of a
60 s episode of moving.toml at several flock sizes, and, on every bundled scenario
where the player stands, pf's mean time to target against the lower bound.
"""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time

from pathfollow.episode.runner import Episode, run_episode
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.model.scenario import bundled_scenarios, load_scenario
from pathfollow.model.vary import draw

FLOCK_SIZES = (70, 90, 1000, 5000)
EPISODE_SIZES = (90, 1000)
FLOCK_STEPS = 500  # flock updates timed per size
EPISODE_REPEATS = 3  # 60 s episodes timed per size
QUALITY_SEEDS = range(10)


def flock_update_ms(count: int) -> float:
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


def main() -> None:
    run_episode(load_scenario("moving"), "pf", 0)  # load the compiled kernels first
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}; date: {time.strftime('%Y-%m-%d')}\n"
    )
    sizes = [int(a) for a in sys.argv[1:]] or list(FLOCK_SIZES)
    print("| boids | flock update per step (median) |")
    print("|---|---|")
    for n in sizes:
        print(f"| {n} | {flock_update_ms(n):.3f} ms |", flush=True)
    print(
        "\n| boids | 60 s moving.toml episode with pf: realtime factor | pf decision median | p95 |"
    )
    print("|---|---|---|---|")
    for n in EPISODE_SIZES:
        factor, median, p95 = episode(n)
        print(f"| {n} | {factor:.0f}x | {median:.4f} ms | {p95:.4f} ms |", flush=True)
    print("\n| scenario | lower bound | pf mean time (10 seeds, 70 boids) | ratio |")
    print("|---|---|---|---|")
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
        print(
            f"| {scenario.name} | {bound:.2f} s | {mean:.2f} s "
            f"({len(done)}/{len(runs)} reached) | {ratio:.2f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
