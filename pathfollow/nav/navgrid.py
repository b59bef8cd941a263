"""Occupancy grids and grid A* (Hart, Nilsson and Raphael, IEEE TSSC 4(2), 1968).

The search follows the MovingAI benchmark convention (Sturtevant, "Benchmarks for
Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012): 8-connected moves, cost 1 straight
and sqrt(2) diagonal, no corner cutting (a diagonal move needs both orthogonally
adjacent cells free), and the octile distance as the heuristic, which is admissible and
consistent under these costs, so the first expansion of the goal is optimal. The grid
is a flat boolean array (row-major, index = y * width + x).

The search is one numba-compiled function over preallocated flat arrays, one entry
per cell: no Python object and no allocation per node.
- The open list is an array-backed binary heap of cells (Williams, "Algorithm 232:
  Heapsort", CACM 7(6), 1964; sift-up and sift-down move a hole rather than swapping)
  with each cell's heap slot kept beside it, so a cell whose g improves moves up in
  place (decrease-key, as in Dijkstra's algorithm on an indexed heap) instead of
  being pushed again.
- g, parent, the open-list keys and the open/closed state live in flat arrays that a
  batch of searches on one grid shares: `state[v] == gen` means v was reached by the
  current search (its g, parent and key are this search's), `gen + 1` that v is
  closed, anything older that v is unseen, so nothing is cleared between searches (a
  generation counter: the `search(s)` number of Sun, Koenig and Yeoh, "Generalized
  Adaptive A*", AAMAS 2008). The legal moves of a cell (bounds, blocked cells, no
  corner cutting) are worked out once per grid, when the cell is first expanded.
- `Grid.astar_lengths` solves many (start, goal) pairs of one grid in one compiled call
  (the MovingAI problem sets: `pathfollow.io.movingai.solve_problems`).

Ties on f are broken toward larger g (deeper nodes first), the usual choice that keeps
A* from expanding every node of a plateau; the remaining ties by insertion order, so
results are deterministic. Cells are expanded in exactly the order of the earlier
search, a `heapq` of (f, -g, tie, cell) tuples with lazy deletion (a cell pushed again
whenever its g improved, stale entries skipped when popped): that heap expands each
cell at its earliest-ordered entry, and here a cell's key is that entry, the new one
replacing it only when it comes first (its f ties the old f when rounding makes
g_new + h == g_old + h, and then the old entry, with the larger g, stays first). The
keys are distinct, so every correct heap pops the same sequence; `tie` counts every
improvement, kept or not, as the tuple heap's pushes did. So the controllers' paths,
and episode traces, are bit-identical to the earlier search's.

Path lengths count the path's straight and diagonal moves and return
`straight + sqrt(2) * diagonal`, in cells: one rounding, the same in the compiled batch
and in `Grid.path_length`.

`WorldGrid` builds the occupancy grid of a running world: static walls (from the
signed distance field) and the current footprints of the moving obstacles, inflated by
the follower radius.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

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
    return move_from(free, width, height, u % width, u // width, k)


@numba.njit(cache=True)
def move_from(
    free: np.ndarray, width: int, height: int, ux: int, uy: int, k: int
) -> tuple[int, float]:
    """`move` from the cell (ux, uy), for loops that already know its coordinates."""
    dx, dy = MOVES[k, 0], MOVES[k, 1]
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
def _moves_of(free: np.ndarray, width: int, height: int, u: int) -> int:
    """Bit k set when `move(free, width, height, u, k)` is legal (a blocked start may
    still move out, as `move` allows)."""
    bits = 0
    for k in range(8):
        v, _ = move(free, width, height, u, k)
        if v >= 0:
            bits |= 1 << k
    return bits


@numba.njit(cache=True)
def _before(fa: float, ga: float, ta: int, fb: float, gb: float, tb: int) -> bool:
    """Open-list order: smaller f first, then larger g, then the earlier push."""
    if fa != fb:
        return fa < fb
    if ga != gb:
        return ga > gb
    return ta < tb


@numba.njit(cache=True)
def _search(
    free: np.ndarray,
    width: int,
    height: int,
    moves: np.ndarray,
    start: int,
    goal: int,
    g: np.ndarray,
    parent: np.ndarray,
    state: np.ndarray,
    gen: int,
    kf: np.ndarray,
    kg: np.ndarray,
    kt: np.ndarray,
    heap: np.ndarray,
    pos: np.ndarray,
) -> bool:
    """A* from start to goal; True when the goal was reached, the path then in `parent`
    (parent[start] = -1).

    Per cell: `moves[u]` caches `_moves_of(u)` (-1 until first needed; it depends on the
    grid only, so the searches of a grid share it); `state[u]` (below `gen`, which is
    even and >= 2: unseen); g, parent; the open-list key (kf, kg, kt) = (f, g, tie) of
    its earliest-ordered push; `pos[u]` its slot in `heap`, the binary heap of open
    cells (module docstring)."""
    closed = gen + 1
    gx, gy = goal % width, goal // width
    g[start] = 0.0
    parent[start] = -1
    state[start] = gen
    kf[start], kg[start], kt[start] = _octile(start % width, start // width, gx, gy), 0.0, 0
    heap[0] = start
    pos[start] = 0
    size = 1
    tie = 0
    while size > 0:
        u = heap[0]
        size -= 1
        if size > 0:  # the last cell fills the hole left at the root and sifts down
            last = heap[size]
            lf, lg, lt = kf[last], kg[last], kt[last]
            i, c = 0, 1
            while c < size:
                a = heap[c]
                if c + 1 < size:
                    b = heap[c + 1]
                    if _before(kf[b], kg[b], kt[b], kf[a], kg[a], kt[a]):
                        c, a = c + 1, b
                if not _before(kf[a], kg[a], kt[a], lf, lg, lt):
                    break
                heap[i] = a
                pos[a] = i
                i, c = c, 2 * c + 1
            heap[i] = last
            pos[last] = i
        state[u] = closed
        if u == goal:
            return True
        gu = g[u]
        ux, uy = u % width, u // width
        bits = moves[u]
        if bits < 0:
            bits = moves[u] = _moves_of(free, width, height, u)
        for k in range(8):
            if not (bits >> k) & 1:
                continue
            vx, vy = ux + MOVES[k, 0], uy + MOVES[k, 1]
            v = vy * width + vx
            sv = state[v]
            if sv == closed:
                continue
            cost = gu + (SQRT2 if k == 0 or k == 2 or k == 5 or k == 7 else 1.0)
            if sv == gen and not cost < g[v]:
                continue
            g[v] = cost
            parent[v] = u
            tie += 1  # a push in the tuple heap: its order, whether or not it is kept
            f = cost + _octile(vx, vy, gx, gy)
            if sv != gen:  # a new open cell, sifted up from the end
                state[v] = gen
                i = size
                size += 1
            elif _before(f, cost, tie, kf[v], kg[v], kt[v]):  # decrease-key
                i = pos[v]
            else:  # f ties the old key and g is smaller: the old key still comes first
                continue
            kf[v], kg[v], kt[v] = f, cost, tie
            while i > 0:
                p = (i - 1) >> 1
                q = heap[p]
                if not _before(f, cost, tie, kf[q], kg[q], kt[q]):
                    break
                heap[i] = q
                pos[q] = i
                i = p
            heap[i] = v
            pos[v] = i
    return False


@numba.njit(cache=True)
def _buffers(
    n: int,
) -> tuple[
    np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray
]:
    """`_search`'s per-cell arrays for n cells: g, parent, state (all unseen), kf, kg,
    kt, heap, pos."""
    return (
        np.empty(n),
        np.empty(n, dtype=np.int64),
        np.zeros(n, dtype=np.int64),
        np.empty(n),
        np.empty(n),
        np.empty(n, dtype=np.int64),
        np.empty(n, dtype=np.int64),
        np.empty(n, dtype=np.int64),
    )


@numba.njit(cache=True)
def _astar(free: np.ndarray, width: int, height: int, start: int, goal: int) -> np.ndarray:
    """Cells of a shortest path from start to goal (inclusive), or empty if none."""
    moves = np.full(width * height, -1, dtype=np.int16)
    g, parent, state, kf, kg, kt, heap, pos = _buffers(width * height)
    if not _search(
        free, width, height, moves, start, goal, g, parent, state, 2, kf, kg, kt, heap, pos
    ):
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


@numba.njit(cache=True)
def _astar_lengths(
    free: np.ndarray, width: int, height: int, starts: np.ndarray, goals: np.ndarray
) -> np.ndarray:
    """Octile length (cells) of a shortest path for every (starts[i], goals[i]); inf
    when unreachable. One move cache and one set of buffers for all, the searches told
    apart by their generation."""
    moves = np.full(width * height, -1, dtype=np.int16)
    g, parent, state, kf, kg, kt, heap, pos = _buffers(width * height)
    out = np.empty(starts.shape[0])
    for i in range(starts.shape[0]):
        start, goal, gen = starts[i], goals[i], 2 * (i + 1)
        if not _search(
            free, width, height, moves, start, goal, g, parent, state, gen, kf, kg, kt, heap, pos
        ):
            out[i] = np.inf
            continue
        straight, diagonal = 0, 0
        u = goal
        while u != start:
            p = parent[u]
            if u % width != p % width and u // width != p // width:
                diagonal += 1
            else:
                straight += 1
            u = p
        out[i] = straight + SQRT2 * diagonal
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
        """Octile length of a cell path, in cells: straight + sqrt(2) * diagonal moves."""
        if path.shape[0] < 2:
            return 0.0
        x, y = path % self.width, path // self.width
        diagonal = int(((np.diff(x) != 0) & (np.diff(y) != 0)).sum())
        straight = int(path.shape[0]) - 1 - diagonal
        return straight + SQRT2 * diagonal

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
            zip(self.scenario.obstacles, obstacle_positions, strict=True)
        ):
            if include is None or include[k]:
                self._block(free, ob.shape, ox, oy)
        for k, a, b in sweeps:  # its footprint placed every half cell along a-b
            shape = self.scenario.obstacles[k].shape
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
