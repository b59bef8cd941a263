"""A compiled range finder: distances along rays to walls, the boundary and obstacles.

The same answer as one pymunk `segment_query_first` per ray against the world's solids
(`sim.world.World.ray_distances`), from one numba kernel over flat arrays: ray against
circle, segment, capsule (a segment swept by a disc: its two end circles and its two
offset sides), convex polygon (its edges) and rotated box (an obstacle's four edges),
0 from inside any of them. The learning environment's observation (pathfollow.envs)
casts 16 rays a step, which cost more through pymunk's Python wrapper than the
physics step; `tests/test_envs.py` checks the two agree.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from pathfollow.base.geometry import Capsule, ConvexPolygon, Vec
from pathfollow.model.level import Level
from pathfollow.model.scenario import BoxShape
from pathfollow.model.substeps import BOUNDARY_RADIUS

INF = math.inf


@numba.njit(cache=True)
def _circle(ox: float, oy: float, ux: float, uy: float, cx: float, cy: float, r: float) -> float:
    dx, dy = ox - cx, oy - cy
    c = dx * dx + dy * dy - r * r
    if c <= 0.0:
        return 0.0
    b = dx * ux + dy * uy
    disc = b * b - c
    if disc < 0.0:
        return INF
    t = -b - math.sqrt(disc)
    return t if t >= 0.0 else INF


@numba.njit(cache=True)
def _segment(
    ox: float, oy: float, ux: float, uy: float, px: float, py: float, qx: float, qy: float
) -> float:
    ex, ey = qx - px, qy - py
    denom = ux * ey - uy * ex
    if abs(denom) < 1e-15:
        return INF
    wx, wy = px - ox, py - oy
    t = (wx * ey - wy * ex) / denom
    s = (wx * uy - wy * ux) / denom
    if t >= 0.0 and 0.0 <= s <= 1.0:
        return t
    return INF


@numba.njit(cache=True)
def _capsule(
    ox: float, oy: float, ux: float, uy: float, ax: float, ay: float, bx: float, by: float, r: float
) -> float:
    ex, ey = bx - ax, by - ay
    length = math.hypot(ex, ey)
    s = 0.0
    if length > 0.0:
        s = min(1.0, max(0.0, ((ox - ax) * ex + (oy - ay) * ey) / (length * length)))
    if math.hypot(ox - (ax + s * ex), oy - (ay + s * ey)) <= r:
        return 0.0  # inside
    t = min(_circle(ox, oy, ux, uy, ax, ay, r), _circle(ox, oy, ux, uy, bx, by, r))
    if length > 0.0:
        nx, ny = -ey / length * r, ex / length * r
        t = min(t, _segment(ox, oy, ux, uy, ax + nx, ay + ny, bx + nx, by + ny))
        t = min(t, _segment(ox, oy, ux, uy, ax - nx, ay - ny, bx - nx, by - ny))
    return t


@numba.njit(cache=True)
def _polygon(ox: float, oy: float, ux: float, uy: float, verts: np.ndarray) -> float:
    """Vertices counter-clockwise; 0 from inside."""
    n = verts.shape[0]
    inside = True
    t = INF
    for i in range(n):
        ax, ay = verts[i, 0], verts[i, 1]
        bx, by = verts[(i + 1) % n, 0], verts[(i + 1) % n, 1]
        if (bx - ax) * (oy - ay) - (by - ay) * (ox - ax) < 0.0:
            inside = False
        t = min(t, _segment(ox, oy, ux, uy, ax, ay, bx, by))
    return 0.0 if inside else t


@numba.njit(cache=True)
def _cast(
    ox: float,
    oy: float,
    dirs: np.ndarray,
    reach: float,
    caps: np.ndarray,
    verts: np.ndarray,
    starts: np.ndarray,
    obstacles: np.ndarray,
) -> np.ndarray:
    """obstacles (N, 6): x, y, kind (0 circle, 1 box), radius or half width, half
    height, angle (radians)."""
    box = np.empty((4, 2))
    out = np.full(dirs.shape[0], reach)
    for k in range(dirs.shape[0]):
        ux, uy = dirs[k, 0], dirs[k, 1]
        best = reach
        for c in range(caps.shape[0]):
            t = _capsule(ox, oy, ux, uy, caps[c, 0], caps[c, 1], caps[c, 2], caps[c, 3], caps[c, 4])
            best = min(best, t)
        for p in range(starts.shape[0] - 1):
            best = min(best, _polygon(ox, oy, ux, uy, verts[starts[p] : starts[p + 1]]))
        for j in range(obstacles.shape[0]):
            x, y = obstacles[j, 0], obstacles[j, 1]
            if obstacles[j, 2] == 0.0:
                best = min(best, _circle(ox, oy, ux, uy, x, y, obstacles[j, 3]))
            else:
                hx, hy, angle = obstacles[j, 3], obstacles[j, 4], obstacles[j, 5]
                cos_a, sin_a = math.cos(angle), math.sin(angle)
                for m, (cx, cy) in enumerate(((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))):
                    box[m, 0] = x + cx * cos_a - cy * sin_a
                    box[m, 1] = y + cx * sin_a + cy * cos_a
                best = min(best, _polygon(ox, oy, ux, uy, box))
        out[k] = best
    return out


class RayCaster:
    """The static solids of a scenario, packed once; `cast` adds the obstacles where
    they are now and returns the distance along each unit direction (reach: none)."""

    def __init__(self, level: Level) -> None:
        caps, polys = [], []
        for _, piece in level.wall_pieces():
            if isinstance(piece, Capsule):
                caps.append((*piece.a, *piece.b, piece.radius))
            elif isinstance(piece, ConvexPolygon):
                polys.append(np.array(piece.vertices, dtype=np.float64))
        w, h = level.size
        r = BOUNDARY_RADIUS
        corners = [(-r, -r), (w + r, -r), (w + r, h + r), (-r, h + r)]
        for i in range(4):
            (ax, ay), (bx, by) = corners[i], corners[(i + 1) % 4]
            caps.append((ax, ay, bx, by, r))
        self.caps = np.array(caps, dtype=np.float64).reshape(-1, 5)
        self.verts = np.concatenate(polys) if polys else np.zeros((0, 2))
        self.starts = np.cumsum([0] + [len(p) for p in polys]).astype(np.int64)
        shapes = []
        for ob in level.obstacles:
            if isinstance(ob.shape, BoxShape):
                sx, sy = ob.shape.size
                shapes.append((1.0, sx / 2.0, sy / 2.0, ob.shape.angle))
            else:
                shapes.append((0.0, ob.shape.radius, 0.0, 0.0))
        self.obstacles = np.zeros((len(shapes), 6))
        if shapes:
            self.obstacles[:, 2:] = shapes

    def cast(self, origin: Vec, directions: np.ndarray, reach: float, at: list[Vec]) -> np.ndarray:
        """Distances (units) along each direction from `origin`, the obstacles at `at`."""
        if len(at):
            self.obstacles[:, 0:2] = at
        result: np.ndarray = _cast(
            origin[0],
            origin[1],
            directions,
            reach,
            self.caps,
            self.verts,
            self.starts,
            self.obstacles,
        )
        return result
