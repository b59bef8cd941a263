"""`bench speed`: step cost per flock size, start-up of the short commands, grid A*
against pyastar2d, and the speed targets judged from them.

Steps: for each flock size, one episode of the bundled moving scenario with `pf`, seed
0, run to its time limit (after one warm-up episode that loads the compiled kernels),
and `BARE_STEPS` bare physics-engine steps of the same world for the overhead ratio.
Start-up: `bench/startup.py` (each short command as a fresh process against a bare
interpreter). Grid A*: `bench/astar_speed.py`, when a MovingAI directory is given.
`speed.json` and `speed.md` are as docs/cli.md (`pathfollow bench speed`)
describes.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pathfollow.episode.runner import run_episode
from pathfollow.io.atomic import atomic_write_json, atomic_write_text
from pathfollow.model.scenario import load_scenario

SPEED_BOIDS = (70, 90, 1000, 5000)
BARE_STEPS = 2000  # bare space.step calls timed per flock size
# The step targets: (boids, field, bound, "max" or "min").
STEP_TARGETS = (
    (90, "overhead_ratio", 10.0, "max"),
    (1000, "realtime_factor", 150.0, "min"),
    (5000, "realtime_factor", 40.0, "min"),
)
ASTAR_TARGET = 2.0  # grid A* time over pyastar2d's, at most


def step_rows(boids: Sequence[int]) -> list[dict[str, Any]]:
    """Steps per second, realtime factor and overhead over bare `space.step` of `pf` on
    moving.toml per flock size (docs/cli.md, `bench speed`)."""
    from pathfollow.agents import flock
    from pathfollow.sim.world import World

    run_episode(load_scenario("moving"), "pf", 0)  # load the compiled kernels first
    rows = []
    allowed = flock.threads_allowed()
    for n in boids:
        scenario = load_scenario("moving", [f"flock.count={n}"])
        flock.use_threads(False)
        result, _ = run_episode(scenario, "pf", 0, stop_on_reach=False)
        threaded = None
        if n >= flock.PARALLEL_BOIDS:  # the same episode with threads allowed
            flock.use_threads(True)
            run_episode(load_scenario("moving", ["flock.count=600"]), "pf", 0)  # warm-up
            threaded, _ = run_episode(scenario, "pf", 0, stop_on_reach=False)
        flock.use_threads(allowed)
        world = World(scenario)
        t0 = time.perf_counter()
        for _ in range(BARE_STEPS):
            world.bare_substep()  # the bare physics, for the ratio only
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
                "threaded_step_ms": None
                if threaded is None
                else threaded.wall_s / threaded.steps * 1e3,
                "threaded_realtime_factor": None if threaded is None else threaded.realtime_factor,
            }
        )
    return rows


def speed(
    boids: Sequence[int],
    out: Path | None,
    *,
    startup: bool = True,
    movingai: Path | None = None,
) -> dict[str, Any]:
    """The `bench speed` report: `steps` (`step_rows`), `startup` (rows of
    bench/startup.py, empty when `startup` is False), `grid_astar` (bench/astar_speed.py
    on `movingai`, None without it) and `targets` (`speed_targets`); written to `out`
    as speed.json and speed.md when given."""
    report: dict[str, Any] = {"steps": step_rows(boids), "startup": [], "grid_astar": None}
    if startup:
        from pathfollow.experiments.bench.startup import startup_times

        report["startup"] = startup_times()
    if movingai is not None:
        from pathfollow.experiments.bench.astar_speed import astar_speed

        report["grid_astar"] = astar_speed(movingai)
    report["targets"] = speed_targets(report)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_json(out / "speed.json", report)
        atomic_write_text(out / "speed.md", speed_markdown(report))
    return report


def speed_targets(report: dict[str, Any]) -> list[dict[str, Any]]:
    """Each of the speed targets that this report measured: what, the bound, the
    figure and whether it is met. A target whose measurement was not taken is left out."""
    targets = []
    by_boids = {row["boids"]: row for row in report["steps"]}
    for n, field, bound, sense in STEP_TARGETS:
        row = by_boids.get(n)
        if row is None:
            continue
        what = "step time over bare space.step" if field == "overhead_ratio" else "realtime"
        for suffix, value in (
            ("", row[field]),
            (" (PATHFOLLOW_THREADS=1)", row.get(f"threaded_{field}")),
        ):
            if value is None:
                continue
            targets.append(
                {
                    "target": f"{n} boids, pf, moving.toml{suffix}: {what}",
                    "bound": f"{'<=' if sense == 'max' else '>='} {bound:g}x",
                    "measured": f"{value:.1f}x",
                    "met": value <= bound if sense == "max" else value >= bound,
                }
            )
    for row in report["startup"]:
        if row["target"] is not None:
            targets.append(
                {
                    "target": f"`{row['command']}` over `{row['baseline']}`",
                    "bound": f"<= {row['target']:g}x",
                    "measured": f"{row['ratio']:.2f}x",
                    "met": row["met"],
                }
            )
    astar = report["grid_astar"]
    if astar is not None and astar["ratio"] is not None:
        targets.append(
            {
                "target": f"grid A* on {astar['problems']} MovingAI problems over pyastar2d "
                f"({astar['exact']} of {astar['problems']} exact)",
                "bound": f"<= {ASTAR_TARGET:g}x",
                "measured": f"{astar['ratio']:.2f}x",
                "met": astar["ratio"] <= ASTAR_TARGET and astar["exact"] == astar["problems"],
            }
        )
    return targets


def steps_markdown(rows: list[dict[str, Any]]) -> str:
    lines = [
        "| boids | steps/s | realtime factor | step | bare space.step per dt | overhead "
        "| step, threads on | realtime, threads on |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        threaded = r.get("threaded_step_ms")
        on = (
            "- | -"
            if threaded is None
            else (f"{threaded:.3f} ms | {r['threaded_realtime_factor']:.0f}x")
        )
        lines.append(
            f"| {r['boids']} | {r['steps_per_second']:.0f} | {r['realtime_factor']:.0f}x "
            f"| {r['step_ms']:.3f} ms | {r['bare_step_ms']:.4f} ms "
            f"| {r['overhead_ratio']:.0f}x | {on} |"
        )
    return "\n".join(lines) + "\n"


def targets_markdown(targets: list[dict[str, Any]]) -> str:
    lines = ["| target | bound | measured | met |", "|---|---|---|---|"]
    for t in targets:
        lines.append(
            f"| {t['target']} | {t['bound']} | {t['measured']} | {'yes' if t['met'] else 'no'} |"
        )
    return "\n".join(lines) + "\n"


def speed_markdown(report: dict[str, Any]) -> str:
    """speed.md: the targets, then each measurement's table."""
    parts = ["### Targets\n\n" + targets_markdown(report["targets"])]
    parts.append("### Step cost (pf, moving.toml, 60 s)\n\n" + steps_markdown(report["steps"]))
    if report["startup"]:
        from pathfollow.experiments.bench.startup import startup_markdown

        parts.append("### Start-up\n\n" + startup_markdown(report["startup"]))
    if report["grid_astar"] is not None:
        from pathfollow.experiments.bench.astar_speed import astar_speed_markdown

        parts.append("### Grid A*\n\n" + astar_speed_markdown(report["grid_astar"]))
    return "\n".join(parts)
