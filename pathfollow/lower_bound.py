"""Lower bound on time to target for a standing player (design.md, "Measuring").

The shortest collision-free path of the follower's centre (walls inflated by the
follower radius) from its start to within `reach_distance` of the player, divided by
`max_speed`. The path is found on a fine grid (navfield.py at 0.1 units) by a
multi-source Dijkstra from every free cell inside the reach disc, then shortened by
string pulling (greedy farthest-visible, with the world's swept-disc line of sight), so
grid zig-zags do not inflate it. Moving obstacles are ignored, so it is a bound no
controller can beat, not a prediction.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from pathfollow.geometry import Vec
from pathfollow.navfield import NavigationField
from pathfollow.scenario import Scenario
from pathfollow.world import World

FINE_CELL = 0.1  # units


def player_moves(scenario: Scenario) -> bool:
    player = scenario.player
    return player.speed > 0.0 and any(q != player.position for q in player.path)


def shortest_path(scenario: Scenario) -> list[Vec] | None:
    """Start-to-reach-disc path, string-pulled; None if the player moves or no path."""
    if player_moves(scenario):
        return None
    f, p = scenario.follower, scenario.player
    if math.dist(f.position, p.position) <= f.reach_distance:
        return [f.position]
    nav = NavigationField(scenario, clearance=f.radius, cell=FINE_CELL)
    nav.to_disc(p.position, f.reach_distance)
    start = nav.nearest_free(f.position)
    if not np.isfinite(nav.dist[start]):
        return None
    cells = nav.descend(f.position, nav.nx * nav.ny)
    points = [f.position, *(nav.centre(c) for c in cells[1:])]
    world = World(scenario, np.random.default_rng(0))
    pulled = [points[0]]
    i = 0
    while i < len(points) - 1:
        j = len(points) - 1
        while j > i + 1 and not world.clear_path(points[i], points[j]):
            j -= 1
        pulled.append(points[j])
        i = j
    return pulled


def lower_bound_time(scenario: Scenario) -> float | None:
    """Seconds: shortest path length / max_speed; None when the player moves."""
    path = shortest_path(scenario)
    if path is None:
        return None
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(path))
    return length / scenario.follower.max_speed
