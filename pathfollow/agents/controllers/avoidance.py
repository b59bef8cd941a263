"""Moving-obstacle prediction for velocity-obstacle avoidance (Fiorini and Shiller,
"Motion planning in dynamic environments using velocity obstacles", IJRR 17(7), 1998).

Obstacles and the follower are predicted to move in straight lines at their current
velocities for `HORIZON_S`; a candidate velocity is judged by the first time any
obstacle comes within reach of the follower. Boxes are covered by a row of discs along
their long side (`covering_discs`): a disc test stays exact for circles and, for a long
box, is far tighter than its bounding circle.
"""

from __future__ import annotations

import math

import numpy as np

from pathfollow.model.types import BoxShape, CircleShape

HORIZON_S = 1.0  # s: how far ahead moving obstacles are predicted


def covering_discs(shape: BoxShape | CircleShape) -> list[tuple[float, float, float]]:
    """Discs (dx, dy, radius), offsets from the shape's centre in world axes (units),
    whose union holds the shape: a circle is itself; a box of sides long x short is
    cut into k = ceil(long / short) equal cells along its long side, each inside the
    disc through its corners, radius hypot(long / 2k, short / 2)."""
    if not isinstance(shape, BoxShape):
        return [(0.0, 0.0, shape.bounding_radius)]
    w, h = shape.size
    along = shape.angle if w >= h else shape.angle + math.pi / 2.0
    long, short = max(w, h), min(w, h)
    k = max(1, math.ceil(long / short - 1e-9))
    radius = math.hypot(long / (2 * k), short / 2.0)
    ux, uy = math.cos(along), math.sin(along)
    discs = []
    for i in range(k):
        s = (i + 0.5) * long / k - long / 2.0
        discs.append((s * ux, s * uy, radius))
    return discs


def contact_time(ux: float, uy: float, dx: float, dy: float, reach: float) -> float:
    """First time (s) at which a point at offset (dx, dy), approached at relative
    velocity (ux, uy), comes within `reach`; inf if never (scalar `first_contact`)."""
    dd = dx * dx + dy * dy
    r2 = reach * reach
    if dd < r2:
        return 0.0
    uu = ux * ux + uy * uy
    ud = ux * dx + uy * dy
    if uu <= 1e-12 or ud <= 0.0:
        return math.inf
    disc = ud * ud - uu * (dd - r2)
    if disc < 0.0:
        return math.inf
    return (ud - math.sqrt(disc)) / uu


def first_contact(
    velocities: np.ndarray, rel: np.ndarray, ob_v: np.ndarray, reach: np.ndarray
) -> np.ndarray:
    """For each candidate velocity (K, 2), the first time (s, capped at HORIZON_S) at
    which any obstacle (relative centre rel (M, 2), velocity ob_v, contact distance
    reach) comes within reach, moving in straight lines."""
    u = velocities[:, None, :] - ob_v[None, :, :]  # (K, M, 2) our velocity relative to it
    d = rel[None, :, :]  # (1, M, 2)
    uu = np.sum(u * u, axis=2)
    ud = np.sum(u * d, axis=2)
    dd = np.sum(d * d, axis=2)
    r2 = reach[None, :] ** 2
    # |d - u t|^2 = r^2  ->  uu t^2 - 2 ud t + (dd - r2) = 0 ; earliest root in [0, H]
    disc = ud * ud - uu * (dd - r2)
    with np.errstate(invalid="ignore", divide="ignore"):
        t_hit = np.where(uu > 1e-12, (ud - np.sqrt(np.maximum(disc, 0.0))) / uu, np.inf)
    t_hit = np.where(disc < 0.0, np.inf, t_hit)
    inside = dd < r2
    t_hit = np.where(inside, 0.0, np.where(t_hit < 0.0, np.inf, t_hit))
    first: np.ndarray = np.minimum(t_hit.min(axis=1), HORIZON_S)
    return first
