"""The same scenario and seed give a bit-identical trace."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pathfollow.episode.runner import Episode, run_episode
from pathfollow.model.scenario import load_scenario


def first_difference(a: list[tuple[float, ...]], b: list[tuple[float, ...]]) -> int | None:
    for i, (ra, rb) in enumerate(zip(a, b, strict=False)):
        if ra != rb:
            return i
    return None if len(a) == len(b) else min(len(a), len(b))


def test_same_seed_same_trace(bundled_path: Path) -> None:
    """pf steers by the boids, so its trace depends on the seed's flock: the same seed
    must give the same trace, and another seed must not (else the test proves nothing)."""
    scenario = load_scenario(bundled_path, ["scenario.time_limit=8"])
    first, rec_a = run_episode(scenario, "pf", 3, record_trace=True)
    second, rec_b = run_episode(scenario, "pf", 3, record_trace=True)
    step = first_difference(rec_a.rows, rec_b.rows)
    assert step is None, (
        f"traces differ first at step {step}: {rec_a.rows[step]} vs {rec_b.rows[step]}"
    )
    assert rec_a.trace_csv() == rec_b.trace_csv()
    assert first.steps == second.steps and first.path_length == second.path_length


def test_same_seed_same_boids_and_another_seed_differs() -> None:
    """Boid positions, follower positions and commands agree bit for bit at every step
    of two episodes with one seed, and the boids differ with another seed."""
    scenario = load_scenario("complex")
    runs = [Episode.start(scenario, "pf", seed) for seed in (5, 5, 6)]
    diverged = False
    for _ in range(240):
        commands = [ep.step() for ep in runs]
        a, b, c = (ep.flock.positions() for ep in runs)
        assert np.array_equal(a, b) and commands[0] == commands[1]
        assert runs[0].world.follower_positions() == runs[1].world.follower_positions()
        diverged = diverged or not np.array_equal(a, c)
    assert diverged, "seed 6 flew the same flock as seed 5"


def test_trace_rows_are_the_steps() -> None:
    scenario = load_scenario("corridor", ["scenario.time_limit=2"])
    result, rec = run_episode(scenario, "direct", 0, record_trace=True)
    assert len(rec.rows) == result.steps + 1
    assert rec.rows[0][0] == 0.0
    assert rec.rows[0][3:5] == scenario.followers[0].position
    for k in (1, 17, result.steps):
        assert rec.rows[k][0] == k * scenario.dt
