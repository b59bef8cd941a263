"""Where a step's time goes: in-process timers around each part of the episode loop.

`python tools/step_profile.py [BOIDS ...]` runs moving.toml with `pf` (seed 0, 60 s, not
stopping on reach) and times, per step, the parts `run_episode` runs: the observation,
the controller's decision (with arrival), the world's physics step, the flock's update,
the recorder, the follow bookkeeping and the reach test. The loop is `run_episode`'s,
taken apart; each figure is the smallest of `REPEATS` episodes' means (the run least
disturbed by the rest of the machine), in microseconds. docs/performance.md ("The
profile of a step") quotes it.
"""

from __future__ import annotations

import math
import sys
import time

from pathfollow.episode.follow import FollowWatch
from pathfollow.episode.metrics import Recorder
from pathfollow.episode.runner import Episode, run_episode
from pathfollow.model.scenario import load_scenario

REPEATS = 5
PARTS = ("observe", "decide", "world", "flock", "record", "follow", "reach")


def profile(boids: int) -> dict[str, float]:
    scenario = load_scenario("moving", [f"flock.count={boids}"])
    best = {part: math.inf for part in PARTS}
    clock = time.perf_counter
    for _ in range(REPEATS):
        ep = Episode.start(scenario, "pf", 0)
        world = ep.world
        rec = Recorder(False, 1)
        watch = FollowWatch(world)
        spent = dict.fromkeys(PARTS, 0.0)
        steps = round(scenario.time_limit / scenario.dt)
        for _ in range(steps):
            t0 = clock()
            obs = ep.observe(0)
            t1 = clock()
            commands = [ep.command_of(ep.controllers[0], obs)]
            t2 = clock()
            world.step_squad(commands)
            t3 = clock()
            rows = ep.obstacle_rows
            rows[:, 1:3] = world.obstacle_positions()
            ep.flock.step(world.dt, world.follower_pose(0)[0], world.player_position, rows)
            t4 = clock()
            rec.record(world, commands)
            t5 = clock()
            watch.record(world)
            t6 = clock()
            ep.within_reach()
            t7 = clock()
            marks = (t0, t1, t2, t3, t4, t5, t6, t7)
            for k, part in enumerate(PARTS):
                spent[part] += marks[k + 1] - marks[k]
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
