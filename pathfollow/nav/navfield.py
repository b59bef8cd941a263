"""Navigation function: geodesic cost-to-go to a goal over the static walls.

A numerical potential field without local minima (Barraquand and Latombe, "Robot Motion
Planning: A Distributed Representation Approach", IJRR 10(6), 1991): the free cells of
an occupancy grid (walls inflated by the follower radius) get their shortest 8-connected
path length to the goal cell, by Dijkstra's algorithm with no corner cutting (diagonal
cost sqrt(2) cells, as in the MovingAI convention). `pf` uses it to rank boid waypoints
by cost-to-go, which removes the classic APF failure in U-shaped traps and behind long
walls (docs/pf.md). The static field holds the walls only; `restrict` lets a controller
search a copy with some cells blocked, such as the current footprints of the moving
obstacles (`pf`'s live field: a door a gate has shut is no longer the way).

The search is one numba-compiled function over flat arrays and a binary heap.
"""

from __future__ import annotations

import copy
import heapq
import math

import numba
import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.nav.navgrid import Grid, move, static_grid

DEFAULT_CELL = 0.5  # units


@numba.njit(cache=True)
def _dijkstra(free: np.ndarray, nx: int, ny: int, goals: np.ndarray, cell: float) -> np.ndarray:
    n = nx * ny
    dist = np.full(n, np.inf)
    heap = [(0.0, goals[0])]
    for g in goals:
        dist[g] = 0.0
        heapq.heappush(heap, (0.0, g))
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for k in range(8):
            v, step = move(free, nx, ny, u, k)
            if v < 0:
                continue
            nd = d + step * cell
            if nd < dist[v]:
                dist[v] = nd
                heapq.heappush(heap, (nd, v))
    return dist


@numba.njit(cache=True)
def _downhill(dist: np.ndarray, free: np.ndarray, nx: int, ny: int) -> np.ndarray:
    """For each cell, its lowest-cost legal neighbour (itself at the goal or a dead end)."""
    n = nx * ny
    nxt = np.arange(n)
    for u in range(n):
        if not np.isfinite(dist[u]):
            continue
        best_d = dist[u]
        for k in range(8):
            v, _ = move(free, nx, ny, u, k)
            if v >= 0 and dist[v] < best_d:
                best_d = dist[v]
                nxt[u] = v
    return nxt


class NavigationField:
    """Free-cell grid of a scenario's static walls; `to(goal)` gives cost-to-go fields."""

    def __init__(self, scenario: Scenario, clearance: float, cell: float = DEFAULT_CELL) -> None:
        self.grid = static_grid(scenario, cell, clearance)
        self.cell = cell
        self.nx, self.ny = self.grid.width, self.grid.height
        self.free = self.grid.free
        self._goal_cell = -1
        self.dist = np.full(self.nx * self.ny, np.inf)
        self.next = np.arange(self.nx * self.ny)

    def cell_of(self, p: Vec) -> int:
        return self.grid.cell_of(p)

    def centre(self, index: int) -> Vec:
        return self.grid.centre(index)

    def nearest_free(self, p: Vec) -> int:
        return self.grid.nearest_free(p)

    def copy(self) -> NavigationField:
        """A field over the same grid that can be pointed and restricted on its own
        (`to` and `restrict` replace arrays, never write into shared ones)."""
        return copy.copy(self)

    def restrict(self, free: np.ndarray) -> None:
        """Search over `free` (the static free cells with some blocked, e.g. by moving
        obstacles' current footprints, `WorldGrid.grid`) from now on; the next `to`
        recomputes the field when the cells differ from those it was computed on."""
        if not np.array_equal(free, self.free):
            self.free = free
            self.grid = Grid(free.reshape(self.ny, self.nx), self.cell)
            self._goal_cell = -1

    def reachable_from(self, p: Vec) -> bool:
        """True when the goal the field points at can be reached from p's free cell."""
        return bool(np.isfinite(self.dist[self.nearest_free(p)]))

    def to(self, goal: Vec) -> bool:
        """Point the field at `goal`; True when it had to be recomputed."""
        g = self.nearest_free(goal)
        if g == self._goal_cell:
            return False
        self._goal_cell = g
        self._search(np.array([g], dtype=np.int64))
        return True

    def _search(self, goals: np.ndarray) -> None:
        self.dist = _dijkstra(self.free, self.nx, self.ny, goals, self.cell)
        self.next = _downhill(self.dist, self.free, self.nx, self.ny)

    def cost(self, points: np.ndarray) -> np.ndarray:
        """Cost-to-go (units) of points (N, 2): their cell's value plus the offset to it."""
        i = np.clip((points[:, 0] / self.cell).astype(np.intp), 0, self.nx - 1)
        j = np.clip((points[:, 1] / self.cell).astype(np.intp), 0, self.ny - 1)
        cx, cy = (i + 0.5) * self.cell, (j + 0.5) * self.cell
        offset = np.hypot(points[:, 0] - cx, points[:, 1] - cy)
        result: np.ndarray = self.dist[j * self.nx + i] + offset
        return result

    def cost_at(self, p: Vec) -> float:
        """`cost` of one point, without arrays (the learning env asks once a step)."""
        i = min(max(int(p[0] / self.cell), 0), self.nx - 1)
        j = min(max(int(p[1] / self.cell), 0), self.ny - 1)
        offset = math.hypot(p[0] - (i + 0.5) * self.cell, p[1] - (j + 0.5) * self.cell)
        return float(self.dist[j * self.nx + i]) + offset

    def descend(self, start: Vec, steps: int) -> list[int]:
        """Cells visited walking downhill from start's nearest free cell, up to `steps`."""
        u = self.nearest_free(start)
        path = [u]
        nxt = self.next
        for _ in range(steps):
            v = int(nxt[u])
            if v == u:
                break
            path.append(v)
            u = v
        return path
