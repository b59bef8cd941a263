"""`bench soak`: a long stress run and one 10^6-step episode (docs/cli.md, `bench soak`).

1. `pathfollow stress` on STRESS_EPISODES random worlds x every controller (more than
   10^6 physics steps in all), in this process so its memory is the one measured.
2. One episode of LONG_STEPS steps: the bundled moving world with the player walking a
   closed loop forever, its four moving obstacles, 90 boids and `pf`, never stopping at
   the player. Resident memory and the finiteness of every state are sampled every
   SAMPLE_EVERY steps (through the runner's frame sink, so the loop is the real one).

A Markdown report, and soak.json in the output directory. docs/reliability.md quotes it.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pathfollow.episode.frame import Frame
from pathfollow.episode.runner import FrameOptions, run_episode
from pathfollow.experiments.stress import frame_is_finite, resident_bytes, run_stress
from pathfollow.io.atomic import atomic_write_text
from pathfollow.model.scenario import load_scenario

STRESS_EPISODES = 5000
STRESS_SEED = 1
LONG_STEPS = 1_000_000
SAMPLE_EVERY = 100_000  # steps between memory samples
LOOP = "player.path=[[32.0, 8.0], [8.0, 32.0], [32.0, 32.0]]"  # clear of every lane


def long_run(steps: int) -> dict[str, Any]:
    """One `steps`-step episode of the looping moving world, memory sampled."""
    scenario = load_scenario(
        "moving",
        [
            LOOP,
            "player.loop=true",
            "flock.count=90",
            f"scenario.time_limit={steps / 60.0!r}",
        ],
    )
    samples: list[dict[str, Any]] = []
    t0 = time.perf_counter()

    def sample(frame: Frame) -> None:
        samples.append(
            {
                "t": frame.t,
                "rss_mb": resident_bytes() / 2**20,
                "finite": frame_is_finite(frame),
                "wall_s": time.perf_counter() - t0,
            }
        )

    result, _ = run_episode(
        scenario, "pf", 0, stop_on_reach=False, frames=FrameOptions(sample, SAMPLE_EVERY)
    )
    rss = [s["rss_mb"] for s in samples[1:]]  # after the first 10^5 steps
    return {
        "steps": result.steps,
        "sim_time": result.sim_time,
        "wall_s": result.wall_s,
        "tunnel_steps": result.tunnel_steps,
        "max_penetration": result.max_penetration,
        "obstacle_contacts": result.obstacle_contacts,
        "all_finite": all(s["finite"] for s in samples),
        "rss_first_mb": samples[0]["rss_mb"],
        "rss_last_mb": samples[-1]["rss_mb"],
        "rss_growth_after_1e5_mb": (max(rss) - min(rss)) if rss else 0.0,
        "samples": samples,
    }


def soak_lines(out: Path, episodes: int | None = None, steps: int | None = None) -> Iterator[str]:
    """Run both (`episodes` stress episodes, default STRESS_EPISODES; a `steps`-step
    episode, default LONG_STEPS), write out/soak.json, then the report line by line."""
    episodes = episodes or STRESS_EPISODES
    steps = steps or LONG_STEPS
    stress = run_stress(episodes, STRESS_SEED).to_json()
    long = long_run(steps)
    report = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, {platform.system()}",
        "date": time.strftime("%Y-%m-%d"),
        "stress": stress,
        "long_run": long,
    }
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "soak.json", json.dumps(report, indent=2) + "\n")
    yield f"machine: {report['machine']}, {report['date']}\n"
    yield "| stress | value |\n|---|---|"
    for key in (
        "episodes",
        "worlds",
        "steps",
        "tunnelling_events",
        "non_finite",
        "exceptions",
        "max_penetration",
        "substeps_max",
        "rss_before_mb",
        "rss_after_mb",
        "rss_growth_late_mb",
        "wall_s",
    ):
        yield f"| {key} | {stress[key]} |"
    yield "\n| long run | value |\n|---|---|"
    for key, value in long.items():
        if key != "samples":
            yield f"| {key} | {value} |"
    yield "\n| step | RSS MB | finite |\n|---|---|---|"
    for s in long["samples"]:
        yield f"| {round(s['t'] * 60):d} | {s['rss_mb']:.1f} | {s['finite']} |"
