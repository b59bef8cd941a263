"""Neighbours among many discs in linear time: a uniform spatial grid (a spatial hash on a
bounded world; Ericson, "Real-Time Collision Detection", 2005, section 7.1), built by a
counting sort of the discs' cells each time it is asked, so nothing is kept between steps.

Two compiled questions use it: the deepest overlap of any two discs (the squad's overlap
audit, `deepest_overlap`), and each disc's nearest neighbours within a reach, at most a
fixed budget of them (`nearest_neighbours`: DetourCrowd's fixed neighbour budget, six
per agent, and RVO2's `maxNeighbors`, which bound every agent's work whatever the
crowd's density). Both scan the 3 x 3 cells round a disc's own, so the grid's cell is
at least the reach asked for; cost is O(n) for a crowd of bounded density.
"""

from __future__ import annotations

import math

import numba
import numpy as np

NO_NEIGHBOUR = -1  # an unused slot of a neighbour list


@numba.njit(cache=True)
def _grid(points: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray, float, float, int, int]:
    """The discs' indices sorted by cell (`order`), each cell's first position in it
    (`starts`, one past the last cell included), the grid's origin and its size."""
    n = points.shape[0]
    x0, y0 = math.inf, math.inf
    x1, y1 = -math.inf, -math.inf
    for i in range(n):
        x0 = min(x0, points[i, 0])
        y0 = min(y0, points[i, 1])
        x1 = max(x1, points[i, 0])
        y1 = max(y1, points[i, 1])
    nx = int((x1 - x0) / cell) + 1
    ny = int((y1 - y0) / cell) + 1
    cells = np.empty(n, dtype=np.int64)
    starts = np.zeros(nx * ny + 1, dtype=np.int64)
    for i in range(n):
        c = int((points[i, 0] - x0) / cell) + nx * int((points[i, 1] - y0) / cell)
        cells[i] = c
        starts[c + 1] += 1
    for c in range(nx * ny):
        starts[c + 1] += starts[c]
    fill = starts[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[cells[i]]] = i
        fill[cells[i]] += 1
    return order, starts, x0, y0, nx, ny


def deepest_overlap(points: np.ndarray, radii: np.ndarray) -> float:
    """Units: the most any two discs (centres `points` (n, 2), `radii` (n,)) overlap,
    0.0 when none do: the sum of their radii less their centres' distance."""
    return deepest_overlap_in_step(np.stack([points, points]), radii)


@numba.njit(cache=True, parallel=True)
def _deepest_over_steps(hops: np.ndarray, radii: np.ndarray) -> float:
    steps, n = hops.shape[0], hops.shape[1]
    walked = np.zeros(n)
    for k in range(n):
        for s in range(1, steps):
            walked[k] += math.hypot(
                hops[s, k, 0] - hops[s - 1, k, 0], hops[s, k, 1] - hops[s - 1, k, 1]
            )
    reach = 2.0 * (radii.max() + walked.max()) + 1e-9
    end = hops[steps - 1]
    order, starts, x0, y0, nx, ny = _grid(end, reach)
    each = np.zeros(n)  # each disc's deepest overlap with a later one
    for i in numba.prange(n):  # each disc's pairs alone: the cores share them
        deepest = 0.0
        ci = int((end[i, 0] - x0) / reach)
        cj = int((end[i, 1] - y0) / reach)
        for gj in range(max(cj - 1, 0), min(cj + 2, ny)):
            for gi in range(max(ci - 1, 0), min(ci + 2, nx)):
                c = gi + nx * gj
                for q in range(starts[c], starts[c + 1]):
                    j = order[q]
                    if j <= i:
                        continue
                    # A pair that overlapped after some substep is this near at the end.
                    dx, dy = end[j, 0] - end[i, 0], end[j, 1] - end[i, 1]
                    if math.sqrt(dx * dx + dy * dy) >= radii[i] + radii[j] + walked[i] + walked[j]:
                        continue
                    for s in range(1, steps):
                        dx = hops[s, j, 0] - hops[s, i, 0]
                        dy = hops[s, j, 1] - hops[s, i, 1]
                        depth = radii[i] + radii[j] - math.sqrt(dx * dx + dy * dy)
                        if depth > deepest:
                            deepest = depth
        each[i] = deepest
    worst: float = each.max()
    return worst


def deepest_overlap_in_step(hops: np.ndarray, radii: np.ndarray) -> float:
    """Units: the most any two discs overlapped after any substep of a step whose
    substep positions are `hops` ((substeps + 1, n, 2), the step's start first, which is
    left out): `deepest_overlap` of each substep's positions, in one grid pass (a pair
    that overlapped after some substep is within the two radii and the two paths walked
    of each other at the end)."""
    if hops.shape[1] < 2 or hops.shape[0] < 2:
        return 0.0
    if not np.isfinite(hops).all():
        return math.inf
    return float(_deepest_over_steps(np.ascontiguousarray(hops, dtype=np.float64), radii))


@numba.njit(cache=True, parallel=True)
def _nearest(
    points: np.ndarray, reach: float, budget: int, out: np.ndarray, distances: np.ndarray
) -> None:
    n = points.shape[0]
    order, starts, x0, y0, nx, ny = _grid(points, reach)
    for i in numba.prange(n):  # each point's list alone: the cores share them
        count = 0
        xi, yi = points[i, 0], points[i, 1]
        ci = int((xi - x0) / reach)
        cj = int((yi - y0) / reach)
        for gj in range(max(cj - 1, 0), min(cj + 2, ny)):
            for gi in range(max(ci - 1, 0), min(ci + 2, nx)):
                c = gi + nx * gj
                for k in range(starts[c], starts[c + 1]):
                    j = order[k]
                    if j == i:
                        continue
                    dx = points[j, 0] - xi
                    dy = points[j, 1] - yi
                    d = math.sqrt(dx * dx + dy * dy)
                    if d >= reach:
                        continue
                    # Insertion into the sorted list of the nearest so far; ties go
                    # to the lower index, so the lists do not depend on the scan order.
                    slot = count
                    while slot > 0 and (
                        distances[i, slot - 1] > d
                        or (distances[i, slot - 1] == d and out[i, slot - 1] > j)
                    ):
                        if slot < budget:
                            out[i, slot] = out[i, slot - 1]
                            distances[i, slot] = distances[i, slot - 1]
                        slot -= 1
                    if slot < budget:
                        out[i, slot] = j
                        distances[i, slot] = d
                        if count < budget:
                            count += 1
        for slot in range(count, budget):
            out[i, slot] = -1
            distances[i, slot] = math.inf


def nearest_neighbours(
    points: np.ndarray, reach: float, budget: int
) -> tuple[np.ndarray, np.ndarray]:
    """Each point's nearest other points nearer than `reach` (units), nearest first, at
    most `budget` of them: their indices (n, budget), NO_NEIGHBOUR in unused slots, and
    their distances (n, budget), inf in unused slots."""
    n = len(points)
    out = np.full((n, budget), NO_NEIGHBOUR, dtype=np.int64)
    distances = np.full((n, budget), math.inf)
    if n and budget > 0:
        _nearest(
            np.ascontiguousarray(points, dtype=np.float64), float(reach), budget, out, distances
        )
    return out, distances
