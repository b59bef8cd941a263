"""Whether segments are clear of the walls, told from the wall distance field where it
can tell, for many segments at once (sphere tracing: Hart, "Sphere Tracing", The
Visual Computer 12(10), 1996).

The field (nav/distance_field.py) is exact at its nodes, and a distance is
1-Lipschitz, so at any point p the nearest node's value less the way to it bounds the
distance to the walls from below, and plus the way to it from above. Marching along a
segment by half the lower bound never steps over a wall and keeps every point of the
segment half a bound from the walls: reaching the end proves the segment clear, and
clear with a margin, the least half bound (a segment whose ends moved less than that
lies in the proved tube). A point whose upper bound is below zero is inside a wall: the segment
is blocked: where the bound is too small to step by, the march goes on in half
cells looking for such a point. Anything else (a segment that grazes a wall, or
crosses one thinner than the field can see into) is left undecided, for the exact
query of the physics.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from pathfollow.nav.distance_field import DistanceField
from pathfollow.nav.wall_bounds import distance_bounds

CLEAR, BLOCKED, UNDECIDED = 1, 0, -1
EPSILON = 1e-6  # units: a lower bound this small is no step
MAX_MARCHES = 256  # steps along one segment before it is left undecided


@numba.njit(cache=True, parallel=True)
def _screen(
    clear_values: np.ndarray,
    blocked_values: np.ndarray,
    cell: float,
    starts: np.ndarray,
    ex: float,
    ey: float,
    out: np.ndarray,
    margins: np.ndarray,
) -> None:
    for k in numba.prange(starts.shape[0]):  # each segment alone: the cores share them
        ax, ay = starts[k, 0], starts[k, 1]
        dx, dy = ex - ax, ey - ay
        length = math.hypot(dx, dy)
        margins[k] = 0.0
        if not (math.isfinite(length)):
            out[k] = UNDECIDED
            continue
        ux, uy = (dx / length, dy / length) if length > 0.0 else (0.0, 0.0)
        t = 0.0
        verdict = UNDECIDED
        tube = math.inf  # the least bound marched by: the segment's clear tube
        for _ in range(MAX_MARCHES):
            x, y = ax + t * ux, ay + t * uy
            low, _ = distance_bounds(clear_values, cell, x, y)
            if low > EPSILON:
                # Half the bound a step: every point of the stretch keeps half the bound
                # of clearance, which makes the stretch's tube.
                step = 0.5 * low
                tube = min(tube, step)
                if t + step >= length:
                    verdict = CLEAR
                    margins[k] = tube
                    break
                t += step
                continue
            # Too near a wall to step by the bound: walk on in half cells, looking
            # for a point surely inside a wall, until the bound grows again (then
            # nothing is proved about the stretch walked: undecided).
            while t < length:
                x, y = ax + t * ux, ay + t * uy
                _, high = distance_bounds(blocked_values, cell, x, y)
                if high < 0.0:
                    # Blocked; walk on through the wall for its deepest point, whose
                    # depth is the verdict's margin.
                    verdict = BLOCKED
                    deepest = -high
                    while t < length and high < 0.0:
                        deepest = max(deepest, -high)
                        t += 0.5 * cell
                        _, high = distance_bounds(blocked_values, cell, ax + t * ux, ay + t * uy)
                    margins[k] = deepest
                    break
                low, _ = distance_bounds(clear_values, cell, x, y)
                if low > cell:
                    break
                t += 0.5 * cell
            break
        out[k] = verdict


def screen_segments(
    clear_field: DistanceField, blocked_field: DistanceField, starts: np.ndarray, end: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """For segments from each of `starts` (n, 2) to `end` (2,): CLEAR, BLOCKED or
    UNDECIDED (int8, (n,)), and each verdict's margin (units): a segment whose ends
    both moved less than it has the same verdict (a clear one stays inside the tube
    the march proved free; a blocked one still passes through the point found inside
    a wall, deeper than the margin). Clear is proved against `clear_field` (every wall
    that may be there: every door shut), blocked against `blocked_field` (the walls
    that surely are: every door open); both fields share one grid with its origin at
    (0, 0)."""
    assert clear_field.cell == blocked_field.cell
    assert clear_field.values.shape == blocked_field.values.shape
    out = np.empty(len(starts), dtype=np.int8)
    margins = np.empty(len(starts))
    _screen(
        clear_field.values,
        blocked_field.values,
        clear_field.cell,
        np.ascontiguousarray(starts, dtype=np.float64),
        float(end[0]),
        float(end[1]),
        out,
        margins,
    )
    return out, margins
