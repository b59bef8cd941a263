"""`bench --speed`: steps per second and realtime factor of `pf` per flock size.

For each flock size, one episode of the bundled moving scenario with `pf`, seed 0, run
to its time limit (after one warm-up episode that loads the compiled kernels), and
`BARE_STEPS` bare physics-engine steps of the same world for the overhead ratio.
speed.json and speed.md are as docs/cli.md (`pathfollow bench`, `--speed`) describes.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pathfollow.episode.runner import run_episode
from pathfollow.io.atomic import atomic_write_text
from pathfollow.model.scenario import load_scenario

SPEED_BOIDS = (70, 90, 1000, 5000)
BARE_STEPS = 2000  # bare space.step calls timed per flock size


def speed(boids: Sequence[int], out: Path | None) -> list[dict[str, Any]]:
    """Steps per second and realtime factor of `pf` on moving.toml per flock size, and
    the overhead over a bare `space.step` of the same world (docs/cli.md, `--speed`)."""
    import time

    from pathfollow.sim.world import World

    run_episode(load_scenario("moving"), "pf", 0)  # load the compiled kernels first
    rows = []
    for n in boids:
        scenario = load_scenario("moving", [f"flock.count={n}"])
        result, _ = run_episode(scenario, "pf", 0, stop_on_reach=False)
        world = World(scenario)
        t0 = time.perf_counter()
        for _ in range(BARE_STEPS):
            world.space.step(world.h)  # the bare physics, for the ratio only
        bare_per_dt = (time.perf_counter() - t0) / BARE_STEPS * world.substeps
        per_step = result.wall_s / result.steps
        rows.append(
            {
                "boids": n,
                "steps_per_second": result.steps / result.wall_s,
                "realtime_factor": result.realtime_factor,
                "bare_step_ms": bare_per_dt * 1e3,
                "step_ms": per_step * 1e3,
                "overhead_ratio": per_step / bare_per_dt,
            }
        )
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "speed.json", json.dumps(rows, indent=2) + "\n")
        atomic_write_text(out / "speed.md", speed_markdown(rows))
    return rows


def speed_markdown(rows: list[dict[str, Any]]) -> str:
    lines = [
        "| boids | steps/s | realtime factor | step | bare space.step per dt | overhead |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['boids']} | {r['steps_per_second']:.0f} | {r['realtime_factor']:.0f}x "
            f"| {r['step_ms']:.3f} ms | {r['bare_step_ms']:.4f} ms "
            f"| {r['overhead_ratio']:.0f}x |"
        )
    return "\n".join(lines) + "\n"
