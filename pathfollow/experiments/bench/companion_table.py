"""`bench companion`: the companion family with the companion layer on and off, every
controller, paired over the same worlds (docs/follow.md, "The companion family").

World S of `companion` at difficulty D (experiments/families.py) runs seed S, once as
generated (the layer on) and once with `companion = false` for its follower: the pairs
share the world and the seed, so the difference on minus off is the layer's own
effect. The table has one row per difficulty and controller: the means of the
result's companion figures with the layer on (in the player's way, in band, contacts
with the player, the least gap), the same with it off, and the paired difference in
the share of the player's walking time in its way, with its 95% interval (Student's t
over the worlds).
"""

from __future__ import annotations

import dataclasses
import statistics
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from pathfollow.episode.runner import run_episode
from pathfollow.experiments.bench.stats import paired_difference
from pathfollow.experiments.families import DIFFICULTIES, generate

CONTROLLERS = ("pf", "astar", "astar-orca", "dpc", "direct")
RUNS = 10  # worlds per difficulty
FAMILY = "companion"


def episode(task: tuple[int, int, str, bool]) -> dict[str, Any]:
    """The companion figures of world `seed` at difficulty `d` with `controller`, the
    companion layer on or off."""
    d, seed, controller, on = task
    scenario = generate(FAMILY, seed, d).scenario
    if not on:
        followers = tuple(dataclasses.replace(f, companion=False) for f in scenario.followers)
        scenario = dataclasses.replace(scenario, followers=followers)
    result, _ = run_episode(scenario, controller, seed)
    return {
        "in_way": result.blocking_share or 0.0,
        "band": result.band_share or 0.0,
        "contacts": result.player_contacts,
        "gap": result.min_player_gap,
    }


def companion_lines(
    controllers: Sequence[str] | None = None, runs: int = RUNS, jobs: int = 1
) -> Iterator[str]:
    """The table, line by line: a row per difficulty and controller (default
    CONTROLLERS) over `runs` worlds, episodes on `jobs` worker processes."""
    wanted = list(controllers or CONTROLLERS)
    tasks = [
        (d, seed, controller, on)
        for d in DIFFICULTIES
        for controller in wanted
        for on in (True, False)
        for seed in range(runs)
    ]
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            rows = list(pool.map(episode, tasks, chunksize=4))
    else:
        rows = [episode(task) for task in tasks]
    figures = dict(zip(tasks, rows, strict=True))
    yield (
        "| difficulty | controller | in the way, on | off | on - off (95% CI) "
        "| in band, on | off | contacts, on | off | least gap, on | off |"
    )
    yield "|---" * 11 + "|"
    for d in DIFFICULTIES:
        for controller in wanted:
            on = [figures[(d, s, controller, True)] for s in range(runs)]
            off = [figures[(d, s, controller, False)] for s in range(runs)]
            mean, half = paired_difference([r["in_way"] for r in on], [r["in_way"] for r in off])
            yield (
                f"| {d} | {controller} | {_share(on, 'in_way')} | {_share(off, 'in_way')} "
                f"| {100 * mean:+.1f} (+- {100 * half:.1f}) % "
                f"| {_share(on, 'band')} | {_share(off, 'band')} "
                f"| {sum(r['contacts'] for r in on)} | {sum(r['contacts'] for r in off)} "
                f"| {min(r['gap'] for r in on):+.2f} | {min(r['gap'] for r in off):+.2f} |"
            )


def _share(rows: list[dict[str, Any]], key: str) -> str:
    """The mean of a share over the worlds, as a percentage."""
    return f"{100 * statistics.fmean(r[key] for r in rows):.1f} %"
