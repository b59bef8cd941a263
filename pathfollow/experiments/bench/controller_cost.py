"""`bench controllers`: the decision cost of every controller, side by side, and the A*
replan cost (docs/cli.md, `bench controllers`).

One run, medians; nothing is asserted. Each controller drives seeds 0-4 of moving.toml
and complex.toml at 90 boids; the table gives the median over those episodes of each
episode's median decision cost, and the mean time to target. The A* replan is timed on
its own too: the full grid rebuild (walls and moving-obstacle footprints) plus the
search on the 80 x 80 grid of complex. docs/comparators.md quotes it.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Iterator

import numpy as np

from pathfollow.agents.controllers import controller_names, make_controller
from pathfollow.agents.controllers.astar import AStarController
from pathfollow.episode.runner import Episode, run_episode
from pathfollow.model.scenario import load_scenario

SEEDS = range(5)
SCENARIOS = ("moving", "complex")
REPLANS = 300  # A* replans timed per scenario


def replan_ms(name: str) -> tuple[float, int]:
    """Median ms of an A* replan (grid rebuild + search) at the start of scenario
    `name`, and the grid's cell count."""
    scenario = load_scenario(name, ["flock.count=90"])
    controller = AStarController()
    ep = Episode.start(scenario, controller, 0)
    obs = ep.observe(0)
    f = (float(obs.follower[0]), float(obs.follower[1]))
    p = (float(obs.player[0]), float(obs.player[1]))
    obstacles = [(float(x), float(y)) for x, y in obs.obstacles.tolist()]
    times = []
    for _ in range(REPLANS):
        t0 = time.perf_counter()
        grid = controller.grids.grid(obstacles)
        grid.astar(grid.nearest_free(f), grid.nearest_free(p))
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), grid.width * grid.height


def controller_lines() -> Iterator[str]:
    """The machine, the table and the replan lines, line by line (numpy's floating-point
    warnings off meanwhile)."""
    with np.errstate(all="ignore"):
        run_episode(load_scenario("moving"), "pf", 0)  # load every compiled kernel first
        run_episode(load_scenario("complex"), "astar", 0)
        yield (
            f"machine: {platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}; date: {time.strftime('%Y-%m-%d')}\n"
        )
        header = " | ".join(
            f"{s}: decision median / p95 / mean time (reached) / obstacle contacts"
            for s in SCENARIOS
        )
        yield f"| controller | {header} |"
        yield "|---|" + "---|" * len(SCENARIOS)
        for name in controller_names():
            cells = []
            for scenario_name in SCENARIOS:
                scenario = load_scenario(scenario_name, ["flock.count=90"])
                results = [run_episode(scenario, make_controller(name), s)[0] for s in SEEDS]
                med = statistics.median(r.decision_ms_median for r in results)
                p95 = statistics.median(r.decision_ms_p95 for r in results)
                done = [r.time_to_target for r in results if r.time_to_target is not None]
                mean = f"{statistics.fmean(done):.2f} s" if done else "not reached"
                contacts = sum(r.obstacle_contacts for r in results)
                cells.append(
                    f"{med:.4f} ms / {p95:.4f} ms / {mean} ({len(done)}/{len(results)}) "
                    f"/ {contacts}"
                )
            yield f"| {name} | " + " | ".join(cells) + " |"
        yield ""
        for scenario_name in SCENARIOS:
            ms, grid_cells = replan_ms(scenario_name)
            yield (
                f"A* replan on {scenario_name} ({grid_cells} cells, grid rebuild + search): "
                f"median {ms:.3f} ms over {REPLANS}"
            )
