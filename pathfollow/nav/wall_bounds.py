"""Lower bounds on the distance to the walls, many points at a time, from the wall
distance field (nav/distance_field.py): exact at the field's nodes, and a distance is
1-Lipschitz, so the nearest node's value less the way to it bounds the distance from
below anywhere, and plus the way to it from above. The big squad's audits
(sim/tunnelling.py) use them to leave out the followers nowhere near a wall, and the
segment screen (nav/segment_screen.py) to march along lines of sight."""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def distance_bounds(values: np.ndarray, cell: float, x: float, y: float) -> tuple[float, float]:
    """Units: bounds from below and above on the signed distance from the finite point
    (x, y) to the nearest wall: the nearest node's value less and plus the way to it."""
    ny, nx = values.shape
    i = min(max(math.floor(x / cell + 0.5), 0), nx - 1)
    j = min(max(math.floor(y / cell + 0.5), 0), ny - 1)
    off = math.hypot(x - i * cell, y - j * cell)
    return values[j, i] - off, values[j, i] + off


@numba.njit(cache=True, inline="always")
def lower_bound(values: np.ndarray, cell: float, x: float, y: float) -> float:
    """Units: at most the distance from (x, y) to the nearest wall (-inf for NaN)."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return -math.inf
    low: float = distance_bounds(values, cell, x, y)[0]
    return low


@numba.njit(cache=True)
def _near(
    values: np.ndarray, cell: float, points: np.ndarray, reach: np.ndarray, out: np.ndarray
) -> None:
    for k in range(points.shape[0]):
        out[k] = not (lower_bound(values, cell, points[k, 0], points[k, 1]) > reach[k])


def maybe_within(
    values: np.ndarray, cell: float, points: np.ndarray, reach: np.ndarray
) -> np.ndarray:
    """(n,) bool: the points (n, 2) that may be within reach[k] (units) of a wall."""
    out = np.empty(len(points), dtype=np.bool_)
    _near(values, cell, np.ascontiguousarray(points, dtype=np.float64), reach, out)
    return out


@numba.njit(cache=True)
def _walked_clear(
    values: np.ndarray, cell: float, hops: np.ndarray, margin: float, out: np.ndarray
) -> None:
    steps, n = hops.shape[0], hops.shape[1]
    for k in range(n):
        walked = 0.0
        for s in range(1, steps):
            walked += math.hypot(
                hops[s, k, 0] - hops[s - 1, k, 0], hops[s, k, 1] - hops[s - 1, k, 1]
            )
        bound = lower_bound(values, cell, hops[0, k, 0], hops[0, k, 1])
        end_x, end_y = hops[steps - 1, k, 0], hops[steps - 1, k, 1]
        out[k] = walked + margin < bound and math.isfinite(end_x) and math.isfinite(end_y)


def stayed_clear(values: np.ndarray, cell: float, hops: np.ndarray, margin: float) -> np.ndarray:
    """(n,) bool: the followers whose substep hops (steps + 1, n, 2) add up to less than
    their start's bound less `margin`: they stayed in a disc that holds no wall."""
    out = np.empty(hops.shape[1], dtype=np.bool_)
    _walked_clear(values, cell, np.ascontiguousarray(hops, dtype=np.float64), margin, out)
    return out
