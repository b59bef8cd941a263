"""Occupancy grids and grid A* (Hart, Nilsson and Raphael, IEEE TSSC 4(2), 1968).

The search follows the MovingAI benchmark convention (Sturtevant, "Benchmarks for
Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012): 8-connected moves, cost 1 straight
and sqrt(2) diagonal, no corner cutting (a diagonal move needs both orthogonally
adjacent cells free), and the octile distance as the heuristic, which is admissible and
consistent under these costs, so the first expansion of the goal is optimal. The grid
is a flat boolean array (row-major, index = y * width + x); the open list is a binary
heap of (f, tie, index) tuples; g, parent and closed state live in flat numpy arrays.
The search is one numba-compiled function: no Python object per node.

Ties on f are broken toward larger g (deeper nodes first), the usual choice that keeps
A* from expanding every node of a plateau; the remaining ties by insertion order, so
results are deterministic.

`world_grid` builds the occupancy grid of a running world: static walls (from the
signed distance field) and the current footprints of the moving obstacles, inflated by
the follower radius.
"""

from __future__ import annotations

import heapq
import math

import numba
import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import BoxShape, CircleShape, Scenario
from pathfollow.nav.box_distance import box_distances
from pathfollow.nav.distance_field import wall_distance_field

SQRT2 = math.sqrt(2.0)


# The 8 moves (dx, dy), rows of the grid first: this order fixes how ties break.
MOVES = np.array([(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)])


@numba.njit(cache=True)
def move(free: np.ndarray, width: int, height: int, u: int, k: int) -> tuple[int, float]:
    """Cell reached from u by MOVES[k] and its cost in cells (1 or sqrt(2)); (-1, inf)
    when the move leaves the grid, enters a blocked cell or cuts a corner (a diagonal
    needs both orthogonal neighbours free)."""
    dx, dy = MOVES[k, 0], MOVES[k, 1]
    ux, uy = u % width, u // width
    vx, vy = ux + dx, uy + dy
    if vx < 0 or vx >= width or vy < 0 or vy >= height:
        return -1, np.inf
    v = vy * width + vx
    if not free[v]:
        return -1, np.inf
    if dx != 0 and dy != 0:
        if not free[uy * width + vx] or not free[vy * width + ux]:
            return -1, np.inf
        return v, SQRT2
    return v, 1.0


@numba.njit(cache=True)
def _octile(ax: int, ay: int, bx: int, by: int) -> float:
    dx, dy = abs(ax - bx), abs(ay - by)
    return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)


@numba.njit(cache=True)
def _astar(free: np.ndarray, width: int, height: int, start: int, goal: int) -> np.ndarray:
    """Cells of a shortest path from start to goal (inclusive), or empty if none."""
    n = width * height
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    gx, gy = goal % width, goal // width
    g[start] = 0.0
    tie = 0
    heap = [(_octile(start % width, start // width, gx, gy), 0.0, tie, start)]
    found = False
    while heap:
        _, _neg_g, _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = True
        if u == goal:
            found = True
            break
        gu = g[u]
        for k in range(8):
            v, step = move(free, width, height, u, k)
            if v < 0 or closed[v]:
                continue
            cost = gu + step
            if cost < g[v]:
                g[v] = cost
                parent[v] = u
                tie += 1
                heapq.heappush(heap, (cost + _octile(v % width, v // width, gx, gy), -cost, tie, v))
    if not found:
        return np.empty(0, dtype=np.int64)
    length = 1
    u = goal
    while u != start:
        u = parent[u]
        length += 1
    path = np.empty(length, dtype=np.int64)
    u = goal
    for i in range(length - 1, -1, -1):
        path[i] = u
        u = parent[u]
    return path


class Grid:
    """A boolean occupancy grid (True = free) with cell size `cell` in world units."""

    def __init__(self, free: np.ndarray, cell: float = 1.0) -> None:
        self.height, self.width = int(free.shape[0]), int(free.shape[1])
        self.free = np.ascontiguousarray(free.ravel())
        self.cell = cell

    def astar(self, start: int, goal: int) -> np.ndarray:
        """Cell indices of a shortest path (start and goal included); empty if none."""
        return _astar(self.free, self.width, self.height, start, goal)

    def path_length(self, path: np.ndarray) -> float:
        """Octile length of a cell path, in cells."""
        if path.shape[0] < 2:
            return 0.0
        x, y = path % self.width, path // self.width
        diagonal = (np.diff(x) != 0) & (np.diff(y) != 0)
        return float(np.where(diagonal, SQRT2, 1.0).sum())

    # world coordinates (cell (0, 0) at the world origin, rows going up) -------------

    def cell_of(self, p: Vec) -> int:
        i = min(max(int(p[0] / self.cell), 0), self.width - 1)
        j = min(max(int(p[1] / self.cell), 0), self.height - 1)
        return j * self.width + i

    def centre(self, index: int) -> Vec:
        return ((index % self.width + 0.5) * self.cell, (index // self.width + 0.5) * self.cell)

    def nearest_free(self, p: Vec) -> int:
        c = self.cell_of(p)
        if self.free[c]:
            return c
        idx = np.flatnonzero(self.free)
        if idx.size == 0:
            return c
        xs = (idx % self.width + 0.5) * self.cell
        ys = (idx // self.width + 0.5) * self.cell
        return int(idx[np.argmin((xs - p[0]) ** 2 + (ys - p[1]) ** 2)])


def cell_centres(scenario: Scenario, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """World x and y of every cell centre, as (rows, columns) arrays."""
    w, h = scenario.size
    nx, ny = max(1, math.ceil(w / cell)), max(1, math.ceil(h / cell))
    cx, cy = np.meshgrid((np.arange(nx) + 0.5) * cell, (np.arange(ny) + 0.5) * cell)
    return cx, cy


def static_grid(scenario: Scenario, cell: float, clearance: float) -> Grid:
    """Free cells: centres at least `clearance` from every wall and the boundary."""
    cx, cy = cell_centres(scenario, cell)
    return Grid(wall_distance_field(scenario).sample(cx, cy) >= clearance, cell)


class WorldGrid:
    """Occupancy grid of a scenario: static walls once, moving obstacles per call."""

    def __init__(
        self,
        scenario: Scenario,
        cell: float,
        clearance: float,
        static_free: np.ndarray | None = None,
    ) -> None:
        """`static_free`: the static grid's free cells when the caller has them already."""
        self.scenario = scenario
        self.cell = cell
        self.clearance = clearance
        self.cx, self.cy = cell_centres(scenario, cell)
        self.ny, self.nx = self.cx.shape
        if static_free is None:
            static_free = static_grid(scenario, cell, clearance).free
        self.static_free = static_free.reshape(self.cx.shape)

    def grid(self, obstacle_positions: list[Vec], include: list[bool] | None = None) -> Grid:
        """The grid with the moving obstacles at `obstacle_positions` marked blocked
        (only those whose `include` flag is set, when given)."""
        free = self.static_free.copy()
        for k, (ob, (ox, oy)) in enumerate(
            zip(self.scenario.obstacles, obstacle_positions, strict=True)
        ):
            if include is None or include[k]:
                self._block(free, ob.shape, ox, oy)
        return Grid(free, self.cell)

    def _block(self, free: np.ndarray, shape: BoxShape | CircleShape, ox: float, oy: float) -> None:
        """Mark the cells within `clearance` of `shape` centred at (ox, oy) blocked."""
        r = self.clearance
        extent = shape.bounding_radius + r
        i0 = max(0, int((ox - extent) / self.cell))
        i1 = min(self.nx, int((ox + extent) / self.cell) + 1)
        j0 = max(0, int((oy - extent) / self.cell))
        j1 = min(self.ny, int((oy + extent) / self.cell) + 1)
        if i0 >= i1 or j0 >= j1:
            return
        px = self.cx[j0:j1, i0:i1] - ox
        py = self.cy[j0:j1, i0:i1] - oy
        if isinstance(shape, BoxShape):
            c, s = math.cos(shape.angle), math.sin(shape.angle)
            hx, hy = shape.size[0] / 2, shape.size[1] / 2
            blocked = box_distances(px, py, c, s, hx, hy) < r
        else:
            blocked = np.hypot(px, py) < shape.radius + r
        free[j0:j1, i0:i1] &= ~blocked
