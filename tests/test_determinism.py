"""The same scenario and seed give a bit-identical trace."""

from __future__ import annotations

from pathlib import Path

from pathfollow.episode.runner import run_episode
from pathfollow.model.scenario import load_scenario


def first_difference(a: list[tuple[float, ...]], b: list[tuple[float, ...]]) -> int | None:
    for i, (ra, rb) in enumerate(zip(a, b, strict=False)):
        if ra != rb:
            return i
    return None if len(a) == len(b) else min(len(a), len(b))


def test_same_seed_same_trace(bundled_path: Path) -> None:
    scenario = load_scenario(bundled_path, ["scenario.time_limit=8"])
    first, rec_a = run_episode(scenario, "direct", 3, record_trace=True)
    second, rec_b = run_episode(scenario, "direct", 3, record_trace=True)
    step = first_difference(rec_a.rows, rec_b.rows)
    assert step is None, (
        f"traces differ first at step {step}: {rec_a.rows[step]} vs {rec_b.rows[step]}"
    )
    assert rec_a.trace_csv() == rec_b.trace_csv()
    assert first.steps == second.steps and first.path_length == second.path_length


def test_trace_rows_are_the_steps() -> None:
    scenario = load_scenario("moving", ["scenario.time_limit=2"])
    result, rec = run_episode(scenario, "direct", 0, record_trace=True)
    assert len(rec.rows) == result.steps + 1
    assert rec.rows[0][0] == 0.0
    assert rec.rows[0][3:5] == scenario.follower.position
    for k in (1, 17, result.steps):
        assert rec.rows[k][0] == k * scenario.dt
