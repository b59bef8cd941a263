"""Lower bound on time to target for a standing player (design.md, "Measuring").

The shortest collision-free path of the follower's centre (walls inflated by the
follower radius) from its start to within `reach_distance` of the player, divided by
`max_speed`. The path is found on a fine grid (navfield.py at 0.1 units) by Dijkstra
from the player, then shortened to the shortest chain of mutually visible points along
it (the world's swept-disc line of sight), so grid zig-zags do not inflate it. Walls
are inflated by the radius less the world's `CLEARANCE_SLACK`, as in the line of
sight, so the bound errs low, never high. Moving obstacles are ignored: it is a bound
no controller can beat, not a prediction.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import FlockParams, Scenario
from pathfollow.nav.navfield import NavigationField
from pathfollow.sim.world import CLEARANCE_SLACK, World

FINE_CELL = 0.1  # units
MAX_CHAIN_POINTS = 160  # grid-path points the shortest visible chain is chosen from


def player_moves(scenario: Scenario) -> bool:
    player = scenario.player
    return player.speed > 0.0 and any(q != player.position for q in player.path)


def shortest_path(scenario: Scenario) -> list[Vec] | None:
    """Start-to-player path, string-pulled; None if the player moves or no path exists.

    The last point is the player; `lower_bound_time` stops the last leg at the reach
    disc.
    """
    if player_moves(scenario):
        return None
    f, p = scenario.follower, scenario.player
    if math.dist(f.position, p.position) <= f.reach_distance:
        return [f.position]
    clearance = max(0.0, f.radius - CLEARANCE_SLACK)  # as the world's line of sight
    nav = NavigationField(scenario, clearance=clearance, cell=FINE_CELL)
    nav.to(p.position)
    start = nav.nearest_free(f.position)
    if not np.isfinite(nav.dist[start]):
        return None
    cells = nav.descend(f.position, nav.nx * nav.ny)
    points = [f.position, *(nav.centre(c) for c in cells[1:]), p.position]
    static = dataclasses.replace(scenario, obstacles=(), flock=FlockParams(count=0))
    return _shortest_chain(points, World(static, np.random.default_rng(0)))


def _shortest_chain(points: list[Vec], world: World) -> list[Vec]:
    """Shortest chain of mutually visible points, in path order (dynamic programming
    over at most MAX_CHAIN_POINTS evenly spaced points of the grid path, ends kept).
    Greedy farthest-visible pulling overshoots around round wall ends; this does not."""
    stride = max(1, math.ceil(len(points) / MAX_CHAIN_POINTS))
    pts = points[::stride]
    if pts[-1] != points[-1]:
        pts.append(points[-1])
    n = len(pts)
    best = [math.inf] * n
    back = [-1] * n
    best[0] = 0.0
    for j in range(1, n):
        for i in range(j - 1, -1, -1):
            if best[i] + math.dist(pts[i], pts[j]) < best[j] and world.clear_path(pts[i], pts[j]):
                best[j] = best[i] + math.dist(pts[i], pts[j])
                back[j] = i
    chain = [n - 1]
    while chain[-1] > 0 and back[chain[-1]] >= 0:
        chain.append(back[chain[-1]])
    return [pts[k] for k in reversed(chain)]


def lower_bound_time(scenario: Scenario) -> float | None:
    """Seconds: shortest path length to within reach of the player / max_speed; None
    when the player moves."""
    path = shortest_path(scenario)
    if path is None:
        return None
    return _length_to_disc(path, scenario.player.position, scenario.follower.reach_distance) / (
        scenario.follower.max_speed
    )


def _length_to_disc(path: list[Vec], centre: Vec, radius: float) -> float:
    """Length along `path` until it first comes within `radius` of `centre`."""
    total = 0.0
    for a, b in itertools.pairwise(path):
        if math.dist(a, centre) <= radius:
            return total
        leg = math.dist(a, b)
        if math.dist(b, centre) <= radius and leg > 0.0:
            # first t in [0, 1] with |a + t (b - a) - centre| = radius
            dx, dy = (b[0] - a[0]) / leg, (b[1] - a[1]) / leg
            fx, fy = a[0] - centre[0], a[1] - centre[1]
            along = -(fx * dx + fy * dy)
            disc = along * along - (fx * fx + fy * fy - radius * radius)
            return total + max(0.0, along - math.sqrt(max(disc, 0.0)))
        total += leg
    return total
