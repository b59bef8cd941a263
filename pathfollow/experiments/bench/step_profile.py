"""`bench profile`: where a step's time goes, from in-process timers around each part
of `Episode.step` (docs/cli.md, `bench profile`).

moving.toml with `pf` (seed 0, 60 s, not stopping on reach), timed per step in the
parts of `Episode.step`: the observation, the controller's decision (with arrival), the
world's physics step, the flock's update, the recorder (measurements and the reach
test) and the follow bookkeeping. Each part is timed by wrapping the episode's own
object for that part, so the loop timed is the episode's; each figure is the smallest
of `REPEATS` episodes' means (the run least disturbed by the rest of the machine), in
microseconds. docs/performance.md ("The profile of a step") quotes it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from pathfollow.episode.runner import Episode, run_episode
from pathfollow.model.scenario import load_scenario

REPEATS = 5
PARTS = ("observe", "decide", "world", "flock", "record", "follow")
SIZES = (90, 1000)  # boids profiled by default


def timed(owner: Any, method: str, spent: dict[str, float], part: str) -> None:
    """Replace `owner.method` (on that object only) by a wrapper that adds the wall
    time of each call to `spent[part]`."""
    inner: Callable[..., Any] = getattr(owner, method)
    clock = time.perf_counter

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = clock()
        out = inner(*args, **kwargs)
        spent[part] += clock() - t0
        return out

    setattr(owner, method, wrapper)


def profile(boids: int) -> dict[str, float]:
    """Microseconds per step of each part with `boids` boids, the best of REPEATS."""
    scenario = load_scenario("moving", [f"flock.count={boids}"])
    best = {part: math.inf for part in PARTS}
    for _ in range(REPEATS):
        ep = Episode.start(scenario, "pf", 0, stop_on_reach=False)
        spent = dict.fromkeys(PARTS, 0.0)
        for owner, method, part in (
            (ep, "observe", "observe"),
            (ep, "command_of", "decide"),
            (ep.world, "step_squad", "world"),
            (ep.flock, "step", "flock"),
            (ep.recorder, "record", "record"),
            (ep.watch, "record", "follow"),
        ):
            timed(owner, method, spent, part)
        steps = 0
        while not ep.finished:
            ep.step()
            steps += 1
        for part in PARTS:
            best[part] = min(best[part], spent[part] / steps * 1e6)
    return best


def profile_lines(sizes: Sequence[int] | None = None) -> Iterator[str]:
    """The table, a row per flock size in `sizes` (default SIZES), line by line."""
    sizes = list(sizes or SIZES)
    run_episode(load_scenario("moving"), "pf", 0)  # load the compiled kernels first
    yield "| boids | " + " | ".join(PARTS) + " | sum |"
    yield "|---" * (len(PARTS) + 2) + "|"
    for n in sizes:
        best = profile(n)
        cells = " | ".join(f"{best[p]:.1f}" for p in PARTS)
        yield f"| {n} | {cells} | {sum(best.values()):.1f} |"
