"""Occupancy grids, and the grid search compiled (A*, Hart, Nilsson and Raphael 1968).

The search is `pathfollow.nav.octile_search`, the one definition of grid A* in the
MovingAI convention (8-connected, diagonal cost sqrt(2), no corner cutting, octile
heuristic; its docstring has the details and the tie-breaking); this module compiles
those same functions with numba (`pathfollow.nav.twins`) and runs them on flat numpy
arrays: `Grid.astar` for one path, `Grid.astar_lengths` for many (start, goal) pairs of
one grid in one compiled call that reuses its buffers (the MovingAI problem sets:
`pathfollow.io.movingai.solve_problems`), and the navigation field's search
(`pathfollow.nav.navfield`). The grid is a flat boolean array (row-major, index =
y * width + x).

`WorldGrid` builds the occupancy grid of a running world: static walls (from the
signed distance field) and the current footprints of the moving obstacles, inflated by
the follower radius.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numba
import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.level import Level
from pathfollow.model.scenario import BoxShape, CircleShape
from pathfollow.nav import octile_search
from pathfollow.nav.box_distance import box_distances
from pathfollow.nav.distance_field import wall_distance_field
from pathfollow.nav.octile_search import FOUND, SQRT2
from pathfollow.nav.twins import twins

__all__ = [
    "MOVES",
    "SQRT2",
    "STEP",
    "WINDOW",
    "Grid",
    "WorldGrid",
    "cell_centres",
    "cell_coords",
    "cell_coords_compiled",
    "moves_of",
    "new_buffers",
    "new_moves",
    "path_length",
    "search",
    "static_grid",
    "trace",
]

WINDOW = 8  # cells: half-width of the first window `Grid.nearest_free` looks in

# octile_search's move tables as arrays, for the kernels here and in navfield.
MOVES = np.array(octile_search.MOVES)  # (8, 2): (dx, dy) of each move
STEP = np.array(octile_search.STEP)  # cells: the length of each move

_compiled = twins(
    octile_search,
    ("octile", "moves_of", "before", "search", "trace", "path_length"),
    tables={"MOVES": MOVES, "STEP": STEP},
)
# octile_search's functions, compiled: callable from Python and from other kernels.
moves_of: Callable[..., int] = _compiled["moves_of"]
search: Callable[..., int] = _compiled["search"]
trace: Callable[..., int] = _compiled["trace"]
path_length: Callable[..., float] = _compiled["path_length"]


def cell_coords(x: float, y: float, cell: float, width: int, height: int) -> tuple[int, int]:
    """Column and row of the cell of size `cell` holding the world point (x, y) (cell
    (0, 0) at the world origin, rows going up), clamped to a grid of width x height
    cells: a point outside is given the nearest edge cell. Plain Python, and compiled
    as `cell_coords_compiled` for kernels: one definition."""
    i = min(max(int(x / cell), 0), width - 1)
    j = min(max(int(y / cell), 0), height - 1)
    return i, j


cell_coords_compiled = numba.njit(cache=True, inline="always")(cell_coords)


@numba.njit(cache=True)
def new_moves(n: int) -> np.ndarray:
    """`search`'s move cache for a grid of n cells: every cell's moves unknown."""
    return np.full(n, -1, dtype=np.int16)


@numba.njit(cache=True)
def new_buffers(
    n: int,
) -> tuple[
    np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray
]:
    """`search`'s buffers for a grid of n cells, as arrays: g, parent, state (all
    unseen), hf, hg, ht, heap, pos. Cell indices, ties and generations are 32-bit
    (grids up to 2**31 / 8 cells): half the memory a large grid's search moves
    through."""
    return (
        np.empty(n),
        np.empty(n, dtype=np.int32),
        np.zeros(n, dtype=np.int32),
        np.empty(n),
        np.empty(n),
        np.empty(n, dtype=np.int32),
        np.empty(n, dtype=np.int32),
        np.empty(n, dtype=np.int32),
    )


@numba.njit(cache=True)
def _astar(free: np.ndarray, width: int, height: int, start: int, goal: int) -> np.ndarray:
    """Cells of a shortest path from start to goal (inclusive), or empty if none."""
    n = width * height
    buffers = new_buffers(n)
    if search(free, width, height, new_moves(n), buffers, start, goal, 2, 1.0, -1) != FOUND:
        return np.empty(0, dtype=np.int64)
    parent, heap = buffers[1], buffers[6]
    return heap[: trace(parent, start, goal, heap)].astype(np.int64)  # the heap is free now


@numba.njit(cache=True)
def _astar_lengths(
    free: np.ndarray, width: int, height: int, starts: np.ndarray, goals: np.ndarray
) -> np.ndarray:
    """Octile length (cells) of a shortest path for every (starts[i], goals[i]); inf
    when unreachable. One move cache and one set of buffers for all, the searches told
    apart by their generation."""
    n = width * height
    moves, buffers = new_moves(n), new_buffers(n)
    parent, heap = buffers[1], buffers[6]
    out = np.empty(starts.shape[0])
    for i in range(starts.shape[0]):
        start, goal, gen = starts[i], goals[i], 2 * (i + 1)
        if search(free, width, height, moves, buffers, start, goal, gen, 1.0, -1) != FOUND:
            out[i] = np.inf
            continue
        out[i] = path_length(heap, trace(parent, start, goal, heap), width)
    return out


class Grid:
    """A boolean occupancy grid (True = free) with cell size `cell` in world units."""

    def __init__(self, free: np.ndarray, cell: float = 1.0) -> None:
        self.height, self.width = int(free.shape[0]), int(free.shape[1])
        self.free = np.ascontiguousarray(free.ravel())
        self.cell = cell

    def astar(self, start: int, goal: int) -> np.ndarray:
        """Cell indices of a shortest path (start and goal included); empty if none."""
        return _astar(self.free, self.width, self.height, start, goal)

    def astar_lengths(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """`path_length(astar(s, g))` for every pair of cell indices (inf when unreachable),
        in one compiled call that reuses its buffers: the same search and tie-breaking."""
        starts = np.ascontiguousarray(starts, dtype=np.int64)
        goals = np.ascontiguousarray(goals, dtype=np.int64)
        if starts.shape != goals.shape or starts.ndim != 1:
            raise ValueError("starts and goals must be 1-D arrays of the same length")
        n = self.width * self.height
        if starts.size and (
            min(starts.min(), goals.min()) < 0 or max(starts.max(), goals.max()) >= n
        ):
            raise ValueError(f"cell indices must lie in [0, {n})")
        return _astar_lengths(self.free, self.width, self.height, starts, goals)

    def path_length(self, path: np.ndarray) -> float:
        """Octile length of a cell path, in cells: straight + sqrt(2) * diagonal moves
        (`octile_search.path_length`)."""
        cells = np.ascontiguousarray(path, dtype=np.int64)
        return float(path_length(cells, cells.shape[0], self.width))

    # world coordinates (cell (0, 0) at the world origin, rows going up) -------------

    def cell_of(self, p: Vec) -> int:
        """Index of the cell holding p (`cell_coords`: clamped to the grid)."""
        i, j = cell_coords(p[0], p[1], self.cell, self.width, self.height)
        return j * self.width + i

    def centre(self, index: int) -> Vec:
        """World position of a cell's centre."""
        return ((index % self.width + 0.5) * self.cell, (index // self.width + 0.5) * self.cell)

    def nearest_free(self, p: Vec) -> int:
        """p's cell if free, else the free cell whose centre is nearest p (the lowest
        index among equals; p's cell when no cell is free). The free cells are looked
        for in a window around p's cell, `WINDOW` cells each way and doubled until no
        cell outside it can be as near, so a point pressed into a wall costs a few cells,
        not a scan of the whole grid; the window that holds the whole grid is that scan."""
        c = self.cell_of(p)
        if self.free[c]:
            return c
        nx, ny, cell = self.width, self.height, self.cell
        px, py = float(p[0]), float(p[1])
        cx, cy = c % nx, c // nx
        half = WINDOW
        while True:
            i0, i1 = max(0, cx - half), min(nx, cx + half + 1)
            j0, j1 = max(0, cy - half), min(ny, cy + half + 1)
            whole = i0 == 0 and j0 == 0 and i1 == nx and j1 == ny
            rows, cols = np.nonzero(self.free.reshape(ny, nx)[j0:j1, i0:i1])
            if rows.size:
                idx = (rows + j0) * nx + (cols + i0)  # ascending, as np.flatnonzero's
                xs = (idx % nx + 0.5) * cell
                ys = (idx // nx + 0.5) * cell
                d2 = (xs - px) ** 2 + (ys - py) ** 2
                k = int(np.argmin(d2))
                if whole:
                    return int(idx[k])
                # The nearest centre outside the window, on each side that has cells.
                gaps = [math.inf]
                if i0 > 0:
                    gaps.append(px - (i0 - 0.5) * cell)
                if i1 < nx:
                    gaps.append((i1 + 0.5) * cell - px)
                if j0 > 0:
                    gaps.append(py - (j0 - 0.5) * cell)
                if j1 < ny:
                    gaps.append((j1 + 0.5) * cell - py)
                gap = min(gaps)
                if gap > 0.0 and float(d2[k]) < gap * gap * (1.0 - 1e-9):
                    return int(idx[k])
            elif whole:
                return c
            half *= 2


def cell_centres(level: Level, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """World x and y of every cell centre, as (rows, columns) arrays."""
    w, h = level.size
    nx, ny = max(1, math.ceil(w / cell)), max(1, math.ceil(h / cell))
    cx, cy = np.meshgrid((np.arange(nx) + 0.5) * cell, (np.arange(ny) + 0.5) * cell)
    return cx, cy


def static_grid(level: Level, cell: float, clearance: float) -> Grid:
    """Free cells: centres at least `clearance` from every wall and the boundary."""
    cx, cy = cell_centres(level, cell)
    return Grid(wall_distance_field(level).sample(cx, cy) >= clearance, cell)


class WorldGrid:
    """Occupancy grid of a scenario: static walls once, moving obstacles per call."""

    def __init__(
        self,
        level: Level,
        cell: float,
        clearance: float,
        static_free: np.ndarray | None = None,
    ) -> None:
        """`static_free`: the static grid's free cells when the caller has them already."""
        self.level = level
        self.cell = cell
        self.clearance = clearance
        self.cx, self.cy = cell_centres(level, cell)
        self.ny, self.nx = self.cx.shape
        if static_free is None:
            static_free = static_grid(level, cell, clearance).free
        self.static_free = static_free.reshape(self.cx.shape)

    def grid(
        self,
        obstacle_positions: list[Vec],
        include: list[bool] | None = None,
        sweeps: Sequence[tuple[int, Vec, Vec]] = (),
    ) -> Grid:
        """The grid with the moving obstacles at `obstacle_positions` marked blocked
        (only those whose `include` flag is set, when given), and each of `sweeps`,
        (obstacle k, a, b): the cells obstacle k covers anywhere from a to b."""
        free = self.static_free.copy()
        for k, (ob, (ox, oy)) in enumerate(
            zip(self.level.obstacles, obstacle_positions, strict=True)
        ):
            if include is None or include[k]:
                self._block(free, ob.shape, ox, oy)
        for k, a, b in sweeps:  # its footprint placed every half cell along a-b
            shape = self.level.obstacles[k].shape
            n = max(1, math.ceil(math.dist(a, b) / (0.5 * self.cell)))
            for j in range(n + 1):
                w = j / n
                self._block(free, shape, a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]))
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
