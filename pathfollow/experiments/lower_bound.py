"""Lower bound on time to target for a standing player (docs/results.md, "Measuring").

For each follower: the shortest collision-free path of its centre (walls inflated by its
radius) from its start to within its arrival distance of its target (the player or its
formation slot; `Follower.arrival_distance`: `reach_distance`, or follow mode's range),
divided by its `max_speed`; a squad's bound is the largest of its members' (the
episode ends when all are there). The path is found on a fine grid (navfield.py at 0.1
units) by Dijkstra from the target, then shortened to the shortest
chain of mutually visible points along it (the world's swept-disc line of sight), so
grid zig-zags do not inflate it. Walls are inflated by the radius less the world's
`CLEARANCE_SLACK`, as in the line of sight, so the bound errs low, never high. Moving
obstacles are ignored, and every door is taken open (format v1.5: the fewest walls the
level ever has, whatever the doors' intervals): it is a bound no controller can beat,
not a prediction, and it is loose where a door shuts on the short way.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable

import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import FlockParams, Scenario
from pathfollow.nav.navfield import NavigationField
from pathfollow.sim.world import CLEARANCE_SLACK, World

FINE_CELL = 0.1  # units
GRID_MARGIN = 0.02  # units of room the grid path keeps beyond the visibility test's
MAX_CHAIN_POINTS = 160  # grid-path points the shortest visible chain is chosen from


def player_moves(scenario: Scenario) -> bool:
    player = scenario.player
    return player.speed > 0.0 and any(q != player.position for q in player.path)


def _target(scenario: Scenario, follower: int) -> Vec:
    (px, py), offset = scenario.player.position, scenario.followers[follower].offset
    return (px, py) if offset is None else (px + offset[0], py + offset[1])


def shortest_path(scenario: Scenario, follower: int = 0) -> list[Vec] | None:
    """Follower `follower`'s start-to-target path, string-pulled; None if the player
    moves or no path exists.

    The last point is the target; `lower_bound_time` stops the last leg at the reach
    disc.
    """
    if player_moves(scenario):
        return None
    f, goal = scenario.followers[follower], _target(scenario, follower)
    if math.dist(f.position, goal) <= f.arrival_distance(scenario.mode):
        return [f.position]
    clearance = max(0.0, f.radius - CLEARANCE_SLACK)  # as the world's line of sight
    # The grid path keeps GRID_MARGIN more room, so that no point of it sits exactly on
    # the inflated walls the chain's visibility test uses (the distance field is
    # interpolated; a path hugging a wall end could touch it by a rounding error).
    nav = NavigationField(scenario.level, clearance=clearance + GRID_MARGIN, cell=FINE_CELL)
    nav.to(goal)
    start = nav.nearest_free(f.position)
    if not np.isfinite(nav.dist[start]):
        return None
    cells = nav.descend(f.position, nav.nx * nav.ny)
    points = [f.position, *(nav.centre(c) for c in cells[1:]), goal]
    static = dataclasses.replace(scenario, obstacles=(), doors=(), flock=FlockParams(count=0))
    world = World(static)
    chain = _shortest_chain(points, lambda a, b: world.clear_path(a, b, follower))
    return chain or None


def _shortest_chain(points: list[Vec], clear: Callable[[Vec, Vec], bool]) -> list[Vec]:
    """Shortest chain of mutually visible points, in path order (dynamic programming
    over at most MAX_CHAIN_POINTS evenly spaced points of the grid path, ends kept).
    Greedy farthest-visible pulling overshoots around round wall ends; this does not."""
    stride = max(1, math.ceil(len(points) / MAX_CHAIN_POINTS))
    # Samples every `stride` points, but never two that cannot see each other: on a long
    # winding path an evenly spaced pair can sit either side of a corner, which would
    # leave the chain unconnected. Neighbouring grid points always see each other.
    pts = [points[0]]
    k = 0
    while k < len(points) - 1:
        nxt = min(k + stride, len(points) - 1)
        while nxt > k + 1 and not clear(points[k], points[nxt]):
            nxt -= 1
        pts.append(points[nxt])
        k = nxt
    n = len(pts)
    best = [math.inf] * n
    back = [-1] * n
    best[0] = 0.0
    for j in range(1, n):
        for i in range(j - 1, -1, -1):
            if best[i] + math.dist(pts[i], pts[j]) < best[j] and clear(pts[i], pts[j]):
                best[j] = best[i] + math.dist(pts[i], pts[j])
                back[j] = i
    if not math.isfinite(best[-1]):
        return []  # not connected by sight: no bound, rather than a false one
    chain = [n - 1]
    while chain[-1] > 0 and back[chain[-1]] >= 0:
        chain.append(back[chain[-1]])
    return [pts[k] for k in reversed(chain)]


def lower_bound_time(scenario: Scenario) -> float | None:
    """Seconds: the largest over the squad of each follower's shortest path length to
    within its arrival distance of its target / its max_speed; None when the player moves or some
    follower has no path."""
    bounds = []
    for i, f in enumerate(scenario.followers):
        path = shortest_path(scenario, i)
        if path is None:
            return None
        arrival = f.arrival_distance(scenario.mode)  # units: reach, or follow mode's range
        bounds.append(_length_to_disc(path, _target(scenario, i), arrival) / f.max_speed)
    return max(bounds)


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
