"""Signed distance field of the static walls and the world boundary, sampled on a grid.

A signed distance field (Frisken et al., "Adaptively Sampled Distance Fields", SIGGRAPH
2000) answers "how far to the nearest wall, and which way is out" in O(1) per point,
which is what the vectorised flock needs for obstacle repulsion and for keeping boids
out of walls. Values are exact at the grid nodes (distance to capsules and convex
polygons, negative inside) and bilinearly interpolated between them; a 1-Lipschitz
function interpolated on cells of size h is off by at most h * sqrt(2) / 2, so users of
the field keep a clearance larger than that (`Flock` keeps `WALL_MARGIN`).

The field depends only on the world size and the walls, so it is built once per layout
and cached. Building and sampling are compiled loops (numba) that do each operation as
numpy expressions would (tests/test_scaling.py holds them to those), so the values are
the same bits; on a 1,000-unit world (10,000 walls) they cost a tenth of the numpy
expressions' time and allocate no temporary array the size of the grid. `bilinear_at`
is the one sampler: one point, from any kernel.
"""

from __future__ import annotations

import functools
import math
from collections import Counter
from dataclasses import dataclass

import numba
import numpy as np

from pathfollow.base.geometry import Capsule, ConvexPolygon, Vec
from pathfollow.model.level import Level
from pathfollow.model.scenario import Wall

TARGET_CELL = 0.1  # units: grid spacing for worlds up to MAX_NODES a side
MAX_NODES = 1024  # nodes per side at most: bounds memory on huge worlds
FIELD_RANGE = 4.0  # units: distances beyond this are stored as this (no user looks
# farther: flock repulsion acts within 2, clearances are a radius), so each wall piece
# only touches the nodes near it and big maps with many walls build fast


@dataclass(frozen=True)
class DistanceField:
    """Signed distances to the walls at the nodes of a regular grid (`sample` between)."""

    values: np.ndarray  # (ny, nx) float64, signed distance at the nodes, units
    origin: Vec  # world position of node (0, 0)
    cell: float  # units between nodes

    def sample(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinearly interpolated signed distance at points (any shapes that
        broadcast): `bilinear_at` point by point in one compiled pass, with no
        temporary arrays the size of the input. A NaN coordinate raises IndexError:
        it has no cell."""
        bx, by = np.broadcast_arrays(
            np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        )
        out = np.empty(bx.shape)
        xs, ys = np.ascontiguousarray(bx).reshape(-1), np.ascontiguousarray(by).reshape(-1)
        ox, oy = self.origin
        if not _bilinear(self.values, float(ox), float(oy), self.cell, xs, ys, out.reshape(-1)):
            raise IndexError("DistanceField.sample: a NaN coordinate has no cell")
        return out


@numba.njit(cache=True, inline="always")
def bilinear_at(values: np.ndarray, ox: float, oy: float, cell: float, x: float, y: float) -> float:
    """The node values `values` ((ny, nx), node (0, 0) at (ox, oy), nodes `cell`
    apart) bilinearly interpolated at (x, y), which is first clamped to the nodes'
    span; x and y must not be NaN. Each operation is numpy's: np.clip's comparisons, a
    truncating cast, the same order of products and sums."""
    ny, nx = values.shape
    hx, hy = nx - 1.000001, ny - 1.000001
    fx = (x - ox) / cell
    fy = (y - oy) / cell
    fx = 0.0 if fx < 0.0 else (hx if fx > hx else fx)  # np.clip's choices
    fy = 0.0 if fy < 0.0 else (hy if fy > hy else fy)
    ix, iy = int(fx), int(fy)
    tx, ty = fx - ix, fy - iy
    top = values[iy, ix] * (1 - tx) + values[iy, ix + 1] * tx
    bottom = values[iy + 1, ix] * (1 - tx) + values[iy + 1, ix + 1] * tx
    value: float = top * (1 - ty) + bottom * ty
    return value


@numba.njit(cache=True)
def _bilinear(
    values: np.ndarray,
    ox: float,
    oy: float,
    cell: float,
    x: np.ndarray,
    y: np.ndarray,
    out: np.ndarray,
) -> bool:
    """`bilinear_at` of every (x[k], y[k]) into `out`; False at the first NaN
    coordinate."""
    for k in range(x.shape[0]):
        if x[k] != x[k] or y[k] != y[k]:
            return False
        out[k] = bilinear_at(values, ox, oy, cell, x[k], y[k])
    return True


@numba.njit(cache=True)
def _clip01(t: float) -> float:
    """np.clip(t, 0.0, 1.0) as numpy computes it (-0.0 stays -0.0)."""
    return 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)


@numba.njit(cache=True)
def _segment_distance(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from (px, py) to the segment a-b (the closest point by clamped
    projection); math.hypot is the C library's hypot, as np.hypot is."""
    abx, aby = bx - ax, by - ay
    denom = abx * abx + aby * aby
    if denom <= 1e-24:
        return math.hypot(px - ax, py - ay)
    t = _clip01(((px - ax) * abx + (py - ay) * aby) / denom)
    return math.hypot(px - (ax + t * abx), py - (ay + t * aby))


@numba.njit(cache=True)
def _capsule_into(
    field: np.ndarray,
    cell: float,
    i0: int,
    i1: int,
    j0: int,
    j1: int,
    ax: float,
    ay: float,
    bx: float,
    by: float,
    r: float,
) -> None:
    """Lower the nodes [i0, i1) x [j0, j1) of `field` to their signed distance to the
    capsule a-b of radius r where that is smaller (np.minimum's choice: the second
    operand on a tie)."""
    for j in range(j0, j1):
        py = j * cell
        for i in range(i0, i1):
            d = _segment_distance(i * cell, py, ax, ay, bx, by) - r
            old = field[j, i]
            field[j, i] = old if old < d else d


@numba.njit(cache=True)
def _polygon_into(
    field: np.ndarray,
    cell: float,
    i0: int,
    i1: int,
    j0: int,
    j1: int,
    verts: np.ndarray,
    lengths: np.ndarray,
) -> None:
    """The same for a counter-clockwise convex polygon (negative inside): outside, the
    distance to the nearest edge; inside, the largest signed edge-plane distance. Edge
    k runs from vertex k to k + 1 and `lengths[k]` is its length as Python's math.hypot
    gives it (an edge of length <= 1e-12 has no plane)."""
    n = verts.shape[0]
    for j in range(j0, j1):
        py = j * cell
        for i in range(i0, i1):
            px = i * cell
            outside = np.inf
            inside = -np.inf
            for k in range(n):
                ax, ay = verts[k, 0], verts[k, 1]
                bx, by = verts[(k + 1) % n, 0], verts[(k + 1) % n, 1]
                seg = _segment_distance(px, py, ax, ay, bx, by)
                outside = outside if outside < seg else seg
                if lengths[k] <= 1e-12:
                    continue
                # outward normal of a counter-clockwise edge is (ey, -ex) / length
                plane = ((px - ax) * (by - ay) - (py - ay) * (bx - ax)) / lengths[k]
                inside = inside if inside > plane else plane
            d = inside if inside <= 0.0 else outside
            old = field[j, i]
            field[j, i] = old if old < d else d


def _span(lo: float, hi: float, cell: float, n: int) -> tuple[int, int]:
    """Node index range [i0, i1) covering world coordinates [lo, hi]."""
    return max(0, math.floor(lo / cell)), min(n, math.ceil(hi / cell) + 1)


def _grid_of(size: Vec) -> tuple[float, int, int]:
    """The node spacing (units) and node counts of a world of `size`'s field."""
    w, h = size
    cell = max(TARGET_CELL, max(w, h) / (MAX_NODES - 1))
    return cell, math.ceil(w / cell) + 1, math.ceil(h / cell) + 1


Window = tuple[int, int, int, int]  # node ranges [i0, i1) x [j0, j1)


def _fill(field: np.ndarray, size: Vec, cell: float, walls: tuple[Wall, ...], box: Window) -> None:
    """Set the nodes of `box` to their distance to the boundary and to `walls` (capped
    at FIELD_RANGE): the same values a build of the whole field gives them."""
    w, h = size
    bi0, bi1, bj0, bj1 = box
    xs = np.arange(bi0, bi1) * cell
    ys = np.arange(bj0, bj1) * cell
    px, py = np.meshgrid(xs, ys)
    part = np.minimum(np.minimum(px, w - px), np.minimum(py, h - py))  # the boundary
    np.minimum(part, FIELD_RANGE, out=part)
    field[bj0:bj1, bi0:bi1] = part
    ny, nx = field.shape
    for wall in walls:
        for piece in wall.pieces():
            x0, y0, x1, y1 = piece.bounds()
            i0, i1 = _span(x0 - FIELD_RANGE, x1 + FIELD_RANGE, cell, nx)
            j0, j1 = _span(y0 - FIELD_RANGE, y1 + FIELD_RANGE, cell, ny)
            i0, i1, j0, j1 = max(i0, bi0), min(i1, bi1), max(j0, bj0), min(j1, bj1)
            if i0 >= i1 or j0 >= j1:
                continue
            if isinstance(piece, Capsule):
                (ax, ay), (bx, by) = piece.a, piece.b
                _capsule_into(field, cell, i0, i1, j0, j1, ax, ay, bx, by, piece.radius)
            else:
                assert isinstance(piece, ConvexPolygon)
                verts = np.array(piece.vertices, dtype=np.float64)
                edges = np.roll(verts, -1, axis=0) - verts
                lengths = np.array([math.hypot(ex, ey) for ex, ey in edges.tolist()])
                _polygon_into(field, cell, i0, i1, j0, j1, verts, lengths)


@functools.lru_cache(maxsize=8)  # a bench runs one world at a time; 8 fields <= 64 MB
def _build(size: Vec, walls: tuple[Wall, ...]) -> DistanceField:
    cell, nx, ny = _grid_of(size)
    field = np.empty((ny, nx))
    _fill(field, size, cell, walls, (0, nx, 0, ny))
    field.flags.writeable = False
    return DistanceField(field, (0.0, 0.0), cell)


# Fields made by `patched` (a level changed at run time), newest last: (size, walls) -> field.
_PATCHED: dict[tuple[Vec, tuple[Wall, ...]], DistanceField] = {}
PATCHED_KEPT = 8  # fields


def wall_distance_field(level: Level) -> DistanceField:
    """The level's distance field, built once per world size and set of walls (or
    patched from an earlier level's, `patched`)."""
    made = _PATCHED.get((level.size, level.walls))
    return made if made is not None else _build(level.size, level.walls)


def changed_box(before: Level, after: Level) -> tuple[float, float, float, float] | None:
    """The world box (x0, y0, x1, y1, units) holding every wall piece one level has and
    the other has not, or None when their walls are the same pieces."""
    old = Counter(p for w in before.walls for p in w.pieces())
    new = Counter(p for w in after.walls for p in w.pieces())
    boxes = [p.bounds() for p in (old - new) + (new - old)]
    if not boxes:
        return None
    return (
        min(b[0] for b in boxes),
        min(b[1] for b in boxes),
        max(b[2] for b in boxes),
        max(b[3] for b in boxes),
    )


def patched(before: Level, after: Level) -> tuple[DistanceField, Window | None]:
    """`after`'s distance field made from `before`'s by recomputing only the nodes
    within FIELD_RANGE of a wall piece that was added or removed (no other node's
    value can change: each piece reaches only that far), and those nodes' range;
    None when nothing changed. The values are those a build of `after` from scratch
    gives; the field is kept, so `wall_distance_field(after)` returns it. A change of
    the world's size is not a patch (every grid's shape changes): ValueError."""
    if before.size != after.size:
        raise ValueError(f"a level change keeps the world's size: {before.size} -> {after.size}")
    field = wall_distance_field(before)
    box = changed_box(before, after)
    if box is None:
        return field, None
    cell = field.cell
    ny, nx = field.values.shape
    i0, i1 = _span(box[0] - FIELD_RANGE, box[2] + FIELD_RANGE, cell, nx)
    j0, j1 = _span(box[1] - FIELD_RANGE, box[3] + FIELD_RANGE, cell, ny)
    values = field.values.copy()
    window = (i0, i1, j0, j1)
    _fill(values, after.size, cell, after.walls, window)
    values.flags.writeable = False
    made = DistanceField(values, field.origin, cell)
    _PATCHED[(after.size, after.walls)] = made
    while len(_PATCHED) > PATCHED_KEPT:
        del _PATCHED[next(iter(_PATCHED))]
    return made, window


def clear_cache() -> None:
    """Forget every cached field, so the next episode builds its own (a benchmark's
    cold start-up)."""
    _build.cache_clear()
    _PATCHED.clear()
