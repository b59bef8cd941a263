"""`bench ablation`: `pf`'s departures from the paper, each switched off, on every
bundled scenario (docs/cli.md, `bench ablation`).

For each variant (pf, pf with one departure switched off, pf-paper) and each bundled
scenario: success rate over seeds 0..RUNS-1 at 70 and 90 boids, mean time to target of
the successful runs, and the mean ratio of each run's time to the lower bound of the
world its seed drew, where the player stands still. Markdown; docs/pf.md quotes one run.
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from collections.abc import Iterator

from pathfollow.agents.controllers.potential import PAPER, PfOptions, PotentialFieldController
from pathfollow.episode.runner import run_episode
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.model.scenario import bundled_scenarios, load_scenario
from pathfollow.model.vary import draw

RUNS = 10  # seeds per scenario and boid count
BOIDS = (70, 90)

VARIANTS: dict[str, PfOptions] = {
    "pf": PfOptions(),
    "no cost_to_go (largest beta)": dataclasses.replace(PfOptions(), cost_to_go=False),
    "no boids": dataclasses.replace(PfOptions(), boids=False),
    "no full_speed": dataclasses.replace(PfOptions(), full_speed=False),
    "no avoid_moving": dataclasses.replace(PfOptions(), avoid_moving=False),
    "no stall_recovery": dataclasses.replace(PfOptions(), stall_recovery=False),
    "no live_field": dataclasses.replace(PfOptions(), live_field=False),
    "no home_step": dataclasses.replace(PfOptions(), home_step=False),
    "no intercept": dataclasses.replace(PfOptions(), intercept=False),
    "no gate_timing": dataclasses.replace(PfOptions(), gate_timing=False),
    "largest beta, no stall_recovery": dataclasses.replace(
        PfOptions(), cost_to_go=False, stall_recovery=False
    ),
    "pf-paper": PAPER,
}


def ablation_lines(runs: int | None = None) -> Iterator[str]:
    """The table, a row per variant, line by line, `runs` seeds (default RUNS) a cell."""
    runs = runs or RUNS
    scenarios = [load_scenario(p) for p in bundled_scenarios()]
    # The bound of the world each seed runs (its own draw when the file has [vary]).
    bounds = {
        (s.name, seed): lower_bound_time(draw(s, seed).scenario)
        for s in scenarios
        for seed in range(runs)
    }
    started = time.time()
    header = "| variant | " + " | ".join(s.name for s in scenarios) + " | all |"
    yield (
        f"{runs} seeds x {len(BOIDS)} boid counts per cell; each cell: reached %, "
        "mean time to target (s), and / lower bound where the player stands.\n"
    )
    yield header
    yield "|---" * (len(scenarios) + 2) + "|"
    for label, options in VARIANTS.items():
        cells = []
        reached_all = total_all = 0
        for base in scenarios:
            times, ratios = [], []
            reached = total = 0
            for boids in BOIDS:
                s = load_scenario(base.source, [f"flock.count={boids}"])
                for seed in range(runs):
                    ctrl = PotentialFieldController(options, name=label)
                    result, _ = run_episode(s, ctrl, seed)
                    total += 1
                    if result.reached and not result.tunnelled:
                        reached += 1
                        times.append(result.time_to_target or 0.0)
                        bound = bounds[(base.name, seed)]
                        if bound:
                            ratios.append(times[-1] / bound)
            reached_all += reached
            total_all += total
            cell = f"{100 * reached / total:.0f}%"
            if times:
                mean = statistics.fmean(times)
                cell += f", {mean:.2f}"
                if ratios:
                    cell += f" ({statistics.fmean(ratios):.2f}x)"
            cells.append(cell)
        yield f"| {label} | " + " | ".join(cells) + f" | {100 * reached_all / total_all:.0f}% |"
    yield (
        f"\nEach ratio is the mean over reached runs of time / the lower bound of the "
        f"world that seed ran ([vary] draws one per seed). Wall time {time.time() - started:.0f} s."
    )
