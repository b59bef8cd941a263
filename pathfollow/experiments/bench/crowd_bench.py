"""`bench crowd`: what a step costs with a crowd of followers, against pymunk's own
`space.step` in the same steps, per crowd size and controller, and the crowd targets
judged.

The world (`crowd_world`): a square hall split by a wall with a door 4 units wide,
the player standing beyond it, and one `[[crowds]]` table of n followers (radius 0.5,
5 units/s) in a disc on the other side, packed at about half the disc's area, in
follow mode with a follow distance of 2. The hall grows with n so every crowd fits.
For each size and controller the episode is started (its set-up timed), stepped
WARM_STEPS times, then `steps` steps are timed one by one, and within each the wall
time spent inside `space.step` (`World.physics_s`: the bare physics of the same walls
and bodies, in the same state, doing the same contacts). A row: the median step (ms),
steps a second, the median `space.step` share, their ratio, and the set-up. The
1,000-member target is judged over a whole gathering (`gathering_row`): from the
start until 95 % of the crowd is packed round the player, every step timed. A
controller that decides member by member (every one but the batched crowd
controllers, agents/crowd.py) is run up to PER_MEMBER_UP_TO followers: beyond, a step
takes seconds. The scaling exponent of a controller is the least-squares slope of log
step time over log n. The boid target is one follower with BOIDS boids in the same
world's hall.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pathfollow.agents.crowd import BATCHED
from pathfollow.episode.runner import Episode
from pathfollow.model.scenario import Scenario, parse_scenario

SIZES = (10, 100, 1000, 10000)
CONTROLLERS = ("pf", "flowfield", "astar", "astar-orca")
PER_MEMBER_UP_TO = 1000  # followers: the largest crowd a member-by-member controller runs
WARM_STEPS = 3
STEPS = 120  # timed steps (2 s of simulated time at 60 Hz)
PACKING = 0.5  # share of the crowd's disc its members' discs cover
RADIUS = 0.5  # units: a member's
BOIDS = 90  # the boid target's flock
FOLLOW_DISTANCE = 2.0  # units: the members'
GATHERED = 0.95  # share of the crowd within the packing radius that ends a gathering
GATHER_LIMIT_S = 150.0  # s of simulated time a gathering may take at most
GATHER_CHECK_EVERY = 30  # steps between looks at whether the crowd has gathered
# The ratio targets: (followers, controller, the bound, what it says).
RATIO_TARGET = (1000, "pf", 3.0, "a whole step at most 3x the bare space.step")
RATE_TARGET = (10000, 30.0, "at least 30 steps a second including physics")
BOID_TARGET = (
    10.0,
    f"one follower with {BOIDS} boids, a whole step at most 10x the bare space.step",
)


def crowd_world(n: int, boids: int | None = None) -> Scenario:
    """The bench's world for a crowd of n (module docstring); `boids` sets the flock."""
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
                "follow_distance": FOLLOW_DISTANCE,
            }
        ],
        "walls": [
            _wall(half, (half - door / 2.0) / 2.0, half - door / 2.0),
            _wall(half, side - (half - door / 2.0) / 2.0, half - door / 2.0),
        ],
    }
    if boids is not None:
        raw["flock"] = {"count": boids}
    return parse_scenario(raw, f"crowd-{n}")


def _wall(x: float, y: float, height: float) -> dict[str, Any]:
    """A wall box 1 unit thick and `height` tall centred at (x, y)."""
    return {"box": {"center": [x, y], "size": [1.0, height]}}


def _timed_step(episode: Episode, times: list[float], physics: list[float]) -> None:
    """Step `episode` once; add the step's wall time (s) to `times` and the part of it
    spent inside `space.step` to `physics`."""
    inside = episode.world.physics_s
    t0 = time.perf_counter()
    episode.step()
    times.append(time.perf_counter() - t0)
    physics.append(episode.world.physics_s - inside)


def timed_row(scenario: Scenario, controller: str, steps: int = STEPS) -> dict[str, Any]:
    """One world and controller's figures (module docstring)."""
    t0 = time.perf_counter()
    episode = Episode.start(scenario, controller)
    setup = time.perf_counter() - t0
    for _ in range(WARM_STEPS):
        episode.step()
    times: list[float] = []
    physics: list[float] = []
    for _ in range(steps):
        _timed_step(episode, times, physics)
    step, base = statistics.median(times), statistics.median(physics)
    return {
        "followers": len(scenario.followers),
        "controller": controller,
        "step_ms": step * 1e3,
        "steps_per_second": 1.0 / step,
        "bare_step_ms": base * 1e3,
        "ratio": step / base,
        "setup_s": setup,
    }


def gathering_row(n: int, controller: str, limit_s: float = GATHER_LIMIT_S) -> dict[str, Any]:
    """A whole gathering of the crowd world of n: stepped until GATHERED of the crowd is
    within the packing radius of the player (RADIUS * sqrt(n / PACKING), plus the
    follow distance) or `limit_s` simulated seconds have passed, every step timed with
    the `space.step` inside it. Its figures: the time gathered (None if not), the
    median step and `space.step`, their ratio, and the whole run's time over its
    `space.step` time."""
    scenario = crowd_world(n)
    episode = Episode.start(scenario, controller)
    world = episode.world
    packing = RADIUS * math.sqrt(n / PACKING) + FOLLOW_DISTANCE  # units
    times: list[float] = []
    physics: list[float] = []
    gathered = None
    while world.t < limit_s:
        _timed_step(episode, times, physics)
        if world.steps % GATHER_CHECK_EVERY == 0:
            gap = world.positions_array() - np.array(world.player_position)
            if float(np.mean(np.hypot(gap[:, 0], gap[:, 1]) <= packing)) >= GATHERED:
                gathered = world.t
                break
    step, base = statistics.median(times), statistics.median(physics)
    return {
        "followers": n,
        "controller": controller,
        "gathered_s": gathered,
        "steps": len(times),
        "step_ms": step * 1e3,
        "bare_step_ms": base * 1e3,
        "ratio": step / base,
        "whole_ratio": sum(times) / sum(physics),
    }


def crowd_row(n: int, controller: str, steps: int = STEPS) -> dict[str, Any]:
    """`timed_row` of the crowd world of n."""
    return timed_row(crowd_world(n), controller, steps)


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


def runs(n: int, controller: str) -> bool:
    """Whether the bench runs `controller` at n followers (PER_MEMBER_UP_TO)."""
    return controller in BATCHED or n <= PER_MEMBER_UP_TO


def crowd_lines(
    sizes: Sequence[int] = SIZES,
    controllers: Sequence[str] = CONTROLLERS,
    steps: int = STEPS,
    out: Path | None = None,
) -> Iterator[str]:
    """The table, each controller's scaling exponent and the targets, line by line;
    with `out`, the table is written to out/crowd.md and the plot to out/crowd.png."""
    rows = [crowd_row(n, c, steps) for c in controllers for n in sizes if runs(n, c)]
    lines = [
        "| followers | controller | step median (ms) | steps a second "
        "| space.step median (ms) | step / space.step | set-up (s) |",
        "|---" * 7 + "|",
    ]
    for r in rows:
        lines.append(
            f"| {r['followers']} | {r['controller']} | {r['step_ms']:.2f} "
            f"| {r['steps_per_second']:.0f} | {r['bare_step_ms']:.3f} | {r['ratio']:.1f}x "
            f"| {r['setup_s']:.2f} |"
        )
    yield from lines
    yield ""
    skipped = [f"{c} at {n}" for c in controllers for n in sizes if not runs(n, c)]
    if skipped:
        yield (
            f"not run (member-by-member controllers beyond {PER_MEMBER_UP_TO} followers): "
            + ", ".join(skipped)
        )
    for c in controllers:
        slope = exponent([r for r in rows if r["controller"] == c])
        if slope is not None:
            yield f"scaling exponent, {c}: {slope:.2f} (step time ~ followers^{slope:.2f})"
    yield from _targets(rows, steps)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "crowd.md").write_text("\n".join(lines) + "\n")
        _plot(rows, out / "crowd.png")
        yield f"wrote {out / 'crowd.md'} and {out / 'crowd.png'}"


def _targets(rows: Sequence[dict[str, Any]], steps: int) -> Iterator[str]:
    """Each target, met or not, with its figure."""
    n, controller, bound, what = RATIO_TARGET
    row = next((r for r in rows if r["followers"] == n and r["controller"] == controller), None)
    if row is None:
        yield f"target {n} {controller}, {what}: not measured"
    else:
        whole = gathering_row(n, controller)
        verdict = "met" if whole["ratio"] <= bound else "not met"
        when = (
            f"gathered at {whole['gathered_s']:.1f} s"
            if whole["gathered_s"] is not None
            else f"not gathered in {GATHER_LIMIT_S:.0f} s"
        )
        yield (
            f"target {n} {controller}, {what}, over a whole gathering ({when}, "
            f"{whole['steps']} steps): {verdict} (median step {whole['step_ms']:.2f} ms, "
            f"space.step {whole['bare_step_ms']:.2f} ms: {whole['ratio']:.1f}x; the whole "
            f"run's time over its space.step time {whole['whole_ratio']:.1f}x; the table's "
            f"first {steps} steps {row['ratio']:.1f}x)"
        )
    n, rate, what = RATE_TARGET
    big = [r for r in rows if r["followers"] == n]
    if not big:
        yield f"target {n} followers, {what}: not measured"
    for r in big:
        verdict = "met" if r["steps_per_second"] >= rate else "not met"
        share = r["bare_step_ms"] / r["step_ms"]
        yield (
            f"target {n} {r['controller']}, {what}: {verdict} ({r['steps_per_second']:.1f} "
            f"steps a second; space.step {share:.0%} of the step, "
            f"the rest {r['step_ms'] - r['bare_step_ms']:.1f} ms)"
        )
    bound, what = BOID_TARGET
    boid = timed_row(crowd_world(1, boids=BOIDS), "pf", steps)
    verdict = "met" if boid["ratio"] <= bound else "not met"
    yield f"target {what}: {verdict} ({boid['ratio']:.1f}x; {boid['step_ms']:.3f} ms a step)"


def _plot(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """Step time and space.step time over crowd size, log-log, a line per controller."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=100)
    for controller in dict.fromkeys(r["controller"] for r in rows):
        mine = [r for r in rows if r["controller"] == controller]
        ax.plot(
            [r["followers"] for r in mine], [r["step_ms"] for r in mine], "o-", label=controller
        )
    bare = {r["followers"]: r["bare_step_ms"] for r in rows if r["controller"] in BATCHED}
    if bare:
        sizes = sorted(bare)
        ax.plot(sizes, [bare[n] for n in sizes], "k--", label="space.step")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("followers")
    ax.set_ylabel("ms a step (median)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
