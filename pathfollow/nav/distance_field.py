"""Signed distance field of the static walls and the world boundary, sampled on a grid.

A signed distance field (Frisken et al., "Adaptively Sampled Distance Fields", SIGGRAPH
2000) answers "how far to the nearest wall, and which way is out" in O(1) per point,
which is what the vectorised flock needs for obstacle repulsion and for keeping boids
out of walls. Values are exact at the grid nodes (distance to capsules and convex
polygons, negative inside) and bilinearly interpolated between them; a 1-Lipschitz
function interpolated on cells of size h is off by at most h * sqrt(2) / 2, so users of
the field keep a clearance larger than that (`Flock` keeps `WALL_MARGIN`).

The field depends only on the world size and the walls, so it is built once per layout
and cached.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from pathfollow.base.geometry import Capsule, ConvexPolygon, Vec
from pathfollow.model.scenario import Scenario, Wall

TARGET_CELL = 0.1  # units: grid spacing for worlds up to MAX_NODES a side
MAX_NODES = 1024  # nodes per side at most: bounds memory on huge worlds
FIELD_RANGE = 4.0  # units: distances beyond this are stored as this (no user looks
# farther: flock repulsion acts within 2, clearances are a radius), so each wall piece
# only touches the nodes near it and big maps with many walls build fast


@dataclass(frozen=True)
class DistanceField:
    values: np.ndarray  # (ny, nx) float64, signed distance at the nodes, units
    origin: Vec  # world position of node (0, 0)
    cell: float  # units between nodes

    def sample(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinearly interpolated signed distance at points (vectorised)."""
        ny, nx = self.values.shape
        fx = np.clip((x - self.origin[0]) / self.cell, 0.0, nx - 1.000001)
        fy = np.clip((y - self.origin[1]) / self.cell, 0.0, ny - 1.000001)
        ix, iy = fx.astype(np.intp), fy.astype(np.intp)
        tx, ty = fx - ix, fy - iy
        v = self.values
        top = v[iy, ix] * (1 - tx) + v[iy, ix + 1] * tx
        bottom = v[iy + 1, ix] * (1 - tx) + v[iy + 1, ix + 1] * tx
        result: np.ndarray = top * (1 - ty) + bottom * ty
        return result


def _segment_distance(px: np.ndarray, py: np.ndarray, a: Vec, b: Vec) -> np.ndarray:
    abx, aby = b[0] - a[0], b[1] - a[1]
    denom = abx * abx + aby * aby
    if denom <= 1e-24:
        return np.hypot(px - a[0], py - a[1])
    t = np.clip(((px - a[0]) * abx + (py - a[1]) * aby) / denom, 0.0, 1.0)
    return np.hypot(px - (a[0] + t * abx), py - (a[1] + t * aby))


def _polygon_distance(px: np.ndarray, py: np.ndarray, verts: tuple[Vec, ...]) -> np.ndarray:
    """Signed distance to a counter-clockwise convex polygon (negative inside)."""
    n = len(verts)
    outside = np.full(px.shape, np.inf)
    inside = np.full(px.shape, -np.inf)  # max over edges of the signed edge-plane distance
    for i in range(n):
        a, b = verts[i], verts[(i + 1) % n]
        outside = np.minimum(outside, _segment_distance(px, py, a, b))
        ex, ey = b[0] - a[0], b[1] - a[1]
        length = math.hypot(ex, ey)
        if length <= 1e-12:
            continue
        # outward normal of a counter-clockwise edge is (ey, -ex) / length
        plane = ((px - a[0]) * ey - (py - a[1]) * ex) / length
        inside = np.maximum(inside, plane)
    result: np.ndarray = np.where(inside <= 0.0, inside, outside)
    return result


def _span(lo: float, hi: float, cell: float, n: int) -> tuple[int, int]:
    """Node index range [i0, i1) covering world coordinates [lo, hi]."""
    return max(0, math.floor(lo / cell)), min(n, math.ceil(hi / cell) + 1)


@functools.lru_cache(maxsize=8)  # a bench runs one world at a time; 8 fields <= 64 MB
def _build(size: Vec, walls: tuple[Wall, ...]) -> DistanceField:
    w, h = size
    cell = max(TARGET_CELL, max(w, h) / (MAX_NODES - 1))
    nx, ny = math.ceil(w / cell) + 1, math.ceil(h / cell) + 1
    xs = np.arange(nx) * cell
    ys = np.arange(ny) * cell
    px, py = np.meshgrid(xs, ys)
    field = np.minimum(np.minimum(px, w - px), np.minimum(py, h - py))  # the boundary
    np.minimum(field, FIELD_RANGE, out=field)
    for wall in walls:
        for piece in wall.pieces():
            x0, y0, x1, y1 = piece.bounds()
            i0, i1 = _span(x0 - FIELD_RANGE, x1 + FIELD_RANGE, cell, nx)
            j0, j1 = _span(y0 - FIELD_RANGE, y1 + FIELD_RANGE, cell, ny)
            if i0 >= i1 or j0 >= j1:
                continue
            wx, wy = px[j0:j1, i0:i1], py[j0:j1, i0:i1]
            if isinstance(piece, Capsule):
                d = _segment_distance(wx, wy, piece.a, piece.b) - piece.radius
            else:
                assert isinstance(piece, ConvexPolygon)
                d = _polygon_distance(wx, wy, piece.vertices)
            window = field[j0:j1, i0:i1]
            np.minimum(window, d, out=window)
    field.flags.writeable = False
    return DistanceField(field, (0.0, 0.0), cell)


def wall_distance_field(scenario: Scenario) -> DistanceField:
    return _build(scenario.size, scenario.walls)
