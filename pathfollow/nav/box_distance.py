"""The signed distance to a rotated box, once for every user (flock kernel, grids).

The exact box distance of Quilez ("2D distance functions", iquilezles.org): in the
box's frame, q = |p| - half; outside, |max(q, 0)|; inside, max(q.x, q.y) (negative).
The outward normal comes with it, rotated back to the world frame.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, error_model="numpy")
def box_distance(
    dx: float, dy: float, c: float, s: float, hx: float, hy: float
) -> tuple[float, float, float]:
    """Signed distance from the point (dx, dy), relative to the centre of a box with
    half sizes (hx, hy) turned by the angle whose cosine and sine are (c, s), and the
    outward unit normal there (world frame)."""
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    qx, qy = abs(lx) - hx, abs(ly) - hy
    sx = 1.0 if lx >= 0.0 else -1.0
    sy = 1.0 if ly >= 0.0 else -1.0
    if qx > 0.0 or qy > 0.0:
        ox, oy = max(qx, 0.0), max(qy, 0.0)
        d = math.hypot(ox, oy)
        nlx, nly = sx * ox / d, sy * oy / d
    elif qx > qy:
        d, nlx, nly = qx, sx, 0.0
    else:
        d, nlx, nly = qy, 0.0, sy
    return d, c * nlx - s * nly, s * nlx + c * nly


@numba.njit(cache=True, error_model="numpy")
def box_distances(
    px: np.ndarray, py: np.ndarray, c: float, s: float, hx: float, hy: float
) -> np.ndarray:
    """`box_distance` at every point of the 2-D arrays px, py (relative to the centre)."""
    out = np.empty(px.shape)
    for j in range(px.shape[0]):
        for i in range(px.shape[1]):
            out[j, i] = box_distance(px[j, i], py[j, i], c, s, hx, hy)[0]
    return out
