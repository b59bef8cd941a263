"""`bench crowd`: what a step costs with a crowd of followers, against the bare physics
of the same world, per crowd size and controller, and the crowd targets judged.

The world (`crowd_world`): a square hall split by a wall with a door 4 units wide,
the player standing beyond it, and one `[[crowds]]` table of n followers (radius 0.5,
5 units/s) in a disc on the other side, packed at about half the disc's area, in
follow mode with a follow distance of 2. The hall grows with n so every crowd fits.
For each size and controller the episode is started (its set-up timed), stepped
WARM_STEPS times, then STEPS steps are timed one by one; the bare physics of the same
world (`World.bare_substep`, the substeps of a step) is timed over the same number of
steps. A row: the median step (ms), steps a second, the median bare step, their ratio,
and the set-up. The scaling exponent of a controller is the least-squares slope of log
step time over log n.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Iterator, Sequence
from typing import Any

from pathfollow.episode.runner import Episode
from pathfollow.model.scenario import Scenario, parse_scenario
from pathfollow.sim.world import World

SIZES = (10, 100, 1000)
CONTROLLERS = ("pf", "direct")
WARM_STEPS = 3
STEPS = 20
PACKING = 0.5  # share of the crowd's disc its members' discs cover
RADIUS = 0.5  # units: a member's
# The crowd targets: (followers, controller, the figure, its bound, what it says).
TARGETS = ((1000, "pf", "ratio", 3.0, "a whole step at most 3x the bare space.step"),)


def crowd_world(n: int) -> Scenario:
    """The bench's world for a crowd of n (module docstring)."""
    spread = math.sqrt(n * RADIUS * RADIUS / PACKING)  # units: the crowd's disc
    side = max(40.0, 4.0 * spread + 20.0)
    half = side / 2.0
    door = 4.0
    raw: dict[str, Any] = {
        "scenario": {"name": f"crowd-{n}", "size": [side, side], "mode": "follow"},
        "player": {"position": [side - 6.0, half]},
        "crowds": [
            {
                "count": n,
                "region": {"center": [spread + 2.0, half], "radius": spread},
                "radius": RADIUS,
                "follow_distance": 2.0,
            }
        ],
        "walls": [
            _wall(half, (half - door / 2.0) / 2.0, half - door / 2.0),
            _wall(half, side - (half - door / 2.0) / 2.0, half - door / 2.0),
        ],
    }
    return parse_scenario(raw, f"crowd-{n}")


def _wall(x: float, y: float, height: float) -> dict[str, Any]:
    """A wall box 1 unit thick and `height` tall centred at (x, y)."""
    return {"box": {"center": [x, y], "size": [1.0, height]}}


def crowd_row(n: int, controller: str, steps: int = STEPS) -> dict[str, Any]:
    """One size and controller's figures (module docstring)."""
    scenario = crowd_world(n)
    t0 = time.perf_counter()
    episode = Episode.start(scenario, controller)
    setup = time.perf_counter() - t0
    for _ in range(WARM_STEPS):
        episode.step()
    clock = time.perf_counter
    times = []
    for _ in range(steps):
        t0 = clock()
        episode.step()
        times.append(clock() - t0)
    world = World(scenario)
    bare = []
    for _ in range(steps):
        t0 = clock()
        for _ in range(world.substeps):
            world.bare_substep()
        bare.append(clock() - t0)
    step, base = statistics.median(times), statistics.median(bare)
    return {
        "followers": n,
        "controller": controller,
        "step_ms": step * 1e3,
        "steps_per_second": 1.0 / step,
        "bare_step_ms": base * 1e3,
        "ratio": step / base,
        "setup_s": setup,
    }


def exponent(rows: Sequence[dict[str, Any]]) -> float | None:
    """The least-squares slope of log step time over log followers (None for fewer
    than two sizes)."""
    if len(rows) < 2:
        return None
    xs = [math.log(r["followers"]) for r in rows]
    ys = [math.log(r["step_ms"]) for r in rows]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sum(
        (x - mx) ** 2 for x in xs
    )


def crowd_lines(
    sizes: Sequence[int] = SIZES, controllers: Sequence[str] = CONTROLLERS
) -> Iterator[str]:
    """The table, each controller's scaling exponent and the targets, line by line."""
    rows = [crowd_row(n, c) for c in controllers for n in sizes]
    yield (
        "| followers | controller | step median (ms) | steps a second | bare step median (ms) "
        "| step / bare | set-up (s) |"
    )
    yield "|---" * 7 + "|"
    for r in rows:
        yield (
            f"| {r['followers']} | {r['controller']} | {r['step_ms']:.2f} "
            f"| {r['steps_per_second']:.0f} | {r['bare_step_ms']:.3f} | {r['ratio']:.1f}x "
            f"| {r['setup_s']:.2f} |"
        )
    yield ""
    for c in controllers:
        slope = exponent([r for r in rows if r["controller"] == c])
        if slope is not None:
            yield f"scaling exponent, {c}: {slope:.2f} (step time ~ followers^{slope:.2f})"
    for n, controller, figure, bound, what in TARGETS:
        row = next((r for r in rows if r["followers"] == n and r["controller"] == controller), None)
        if row is None:
            yield f"target {n} {controller}, {what}: not measured"
            continue
        verdict = "met" if row[figure] <= bound else "not met"
        yield f"target {n} {controller}, {what}: {verdict} ({row[figure]:.1f}x)"
