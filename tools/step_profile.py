"""Where a step's time goes: in-process timers around each part of `Episode.step`.

`python tools/step_profile.py [BOIDS ...]` runs moving.toml with `pf` (seed 0, 60 s, not
stopping on reach) and times, per step, the parts of `Episode.step`: the observation,
the controller's decision (with arrival), the world's physics step, the flock's update,
the recorder (measurements and the reach test) and the follow bookkeeping. Each part
is timed by wrapping the episode's own object for that part, so the loop timed is the
episode's; each figure is the smallest of `REPEATS` episodes' means (the run least
disturbed by the rest of the machine), in microseconds. docs/performance.md ("The
profile of a step") quotes it.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from typing import Any

from pathfollow.episode.runner import Episode, run_episode
from pathfollow.model.scenario import load_scenario

REPEATS = 5
PARTS = ("observe", "decide", "world", "flock", "record", "follow")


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


def main() -> None:
    sizes = [int(a) for a in sys.argv[1:]] or [90, 1000]
    run_episode(load_scenario("moving"), "pf", 0)  # load the compiled kernels first
    print("| boids | " + " | ".join(PARTS) + " | sum |")
    print("|---" * (len(PARTS) + 2) + "|")
    for n in sizes:
        best = profile(n)
        cells = " | ".join(f"{best[p]:.1f}" for p in PARTS)
        print(f"| {n} | {cells} | {sum(best.values()):.1f} |")


if __name__ == "__main__":
    main()
