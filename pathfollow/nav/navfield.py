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

The field is the grid search of `pathfollow.nav.octile_search` (compiled by
`pathfollow.nav.navgrid`) run from the goal with no goal of its own: Dijkstra's
algorithm, its g, in units, the cost-to-go of every cell. Moves are symmetric between
free cells, so the cost from the goal is the cost to it.
"""

from __future__ import annotations

import copy
import heapq
import math

import numba
import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.level import Level
from pathfollow.nav.navgrid import (
    MOVES,
    STEP,
    Grid,
    cell_coords_compiled,
    moves_of,
    new_buffers,
    new_moves,
    search,
    static_grid,
)

DEFAULT_CELL = 0.5  # units
REPAIR_SHARE = 0.25  # of the cells: a change that disturbs more is searched afresh (a repair
# costs about 3 times what a fresh search does per cell it disturbs)


@numba.njit(cache=True)
def _dijkstra(
    free: np.ndarray, nx: int, ny: int, goal: int, cell: float, moves: np.ndarray
) -> np.ndarray:
    """Cost-to-go (units) of every cell to `goal` over the free cells: 8-connected, no
    corner cutting, each move `STEP * cell`; inf where unreachable. `moves` is the
    grid's move cache (`search`), filled in for every cell reached."""
    buffers = new_buffers(nx * ny)
    dist = buffers[0]  # g: the search writes only the cells it reaches
    dist[:] = np.inf
    search(free, nx, ny, moves, buffers, goal, -1, 2, cell, -1)
    return dist


@numba.njit(cache=True, inline="always")
def _cost_at(dist: np.ndarray, nx: int, ny: int, cell: float, x: float, y: float) -> float:
    """The field `dist` sampled at the world point (x, y): the value of its cell
    (`cell_coords`, clamped to the grid) plus the distance to that cell's centre."""
    i, j = cell_coords_compiled(x, y, cell, nx, ny)
    value: float = dist[j * nx + i] + math.hypot(x - (i + 0.5) * cell, y - (j + 0.5) * cell)
    return value


@numba.njit(cache=True)
def _costs(dist: np.ndarray, nx: int, ny: int, cell: float, points: np.ndarray) -> np.ndarray:
    """`_cost_at` of every row (x, y) of `points`."""
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        out[k] = _cost_at(dist, nx, ny, cell, points[k, 0], points[k, 1])
    return out


@numba.njit(cache=True)
def _forget_moves(moves: np.ndarray, changed: np.ndarray, nx: int, ny: int) -> None:
    """Mark unknown the cached moves of every cell at or next to a `changed` cell: a
    cell's moves depend on its 3 x 3 neighbourhood only."""
    for c in changed:
        cx, cy = c % nx, c // nx
        for y in range(max(cy - 1, 0), min(cy + 2, ny)):
            for x in range(max(cx - 1, 0), min(cx + 2, nx)):
                moves[y * nx + x] = -1


@numba.njit(cache=True)
def _downhill(dist: np.ndarray, moves: np.ndarray, nx: int) -> np.ndarray:
    """`_down_one` of every cell, each with its moves from the search's cache (a cell
    the search did not reach has an infinite cost and no downhill step)."""
    nxt = np.empty(dist.shape[0], dtype=np.int64)
    for u in range(dist.shape[0]):
        nxt[u] = _down_one(dist, nx, u, moves[u])
    return nxt


@numba.njit(cache=True, inline="always")
def _down_one(dist: np.ndarray, nx: int, u: int, bits: int) -> int:
    """Cell u's lowest-cost neighbour by its legal moves `bits` (`moves_of`), the first
    in MOVES order among equals; u itself at the goal, at a dead end or where the goal
    is unreachable."""
    best_d = dist[u]
    best = u
    if not np.isfinite(best_d):
        return u
    for k in range(8):
        if (bits >> k) & 1:
            v = u + MOVES[k, 1] * nx + MOVES[k, 0]
            if dist[v] < best_d:
                best_d = dist[v]
                best = v
    return best


@numba.njit(cache=True)
def _repair(
    free: np.ndarray,
    changed: np.ndarray,
    nx: int,
    ny: int,
    goal: int,
    cell: float,
    dist: np.ndarray,
    nxt: np.ndarray,
    limit: int,
) -> bool:
    """Turn `dist` and `nxt` (in place), the field of `goal` over the free cells before
    the cells `changed` flipped, into the field over `free`; False, with the arrays
    half done, when more than `limit` cells are disturbed (then search afresh).

    The dynamic shortest-path update of Ramalingam and Reps ("An incremental algorithm
    for a generalization of the shortest-path problem", J. Algorithms 21(2), 1996):
    1. the cells that lose their shortest path: a blocked cell, then in increasing old
       cost every neighbour left with no supporting neighbour u, one that is not
       itself lost and still reaches it by a legal move with d(u) + step * cell equal
       to its cost (a move's legality depends only on cells next to both ends, so the
       neighbours of the changed cells are where support can go);
    2. those costs are forgotten and searched again (a binary heap) from their
       neighbours, together with the freed cells and the neighbours of every changed
       cell (a freed cell opens moves past its corners), relaxing onward every cost
       that falls;
    3. `nxt` is recomputed around every cell whose cost or freedom changed.
    Bit for bit a fresh `_dijkstra` and `_downhill`: the costs every exact
    label-correcting search ends with satisfy d(v) = min over legal moves u -> v of
    d(u) + step * cell (rounded as written; d = 0 at the goal), and that fixed point
    is unique, since each d(v) is fixed by the d(u) < d(v) below it (a rounded sum
    with step * cell >= cell > 0 exceeds d(u)); a fresh search and the repair both
    end there, and `nxt` depends only on the costs and the free cells."""
    n = nx * ny
    lost = np.zeros(n, dtype=np.bool_)
    queued = np.zeros(n, dtype=np.bool_)
    touched = [goal]  # cells whose cost or freedom changed
    gone = [goal]  # the lost cells
    gone.pop()
    heap = [(0.0, goal)]
    heap.pop()
    for c in changed:
        touched.append(c)
        queued[c] = True
        if not free[c] and np.isfinite(dist[c]):
            lost[c] = True
            gone.append(c)
        cx, cy = c % nx, c // nx
        for k in range(8):
            vx, vy = cx + MOVES[k, 0], cy + MOVES[k, 1]
            if 0 <= vx < nx and 0 <= vy < ny:
                v = vy * nx + vx
                if not queued[v] and np.isfinite(dist[v]):
                    queued[v] = True
                    heapq.heappush(heap, (dist[v], v))
    disturbed = 0
    while heap:
        d, v = heapq.heappop(heap)
        if lost[v] or v == goal:
            continue
        vx, vy = v % nx, v // nx
        supported = False
        if free[v]:
            bits = moves_of(free, nx, ny, vx, vy)
            for k in range(8):
                if not (bits >> k) & 1:
                    continue
                u = v + MOVES[k, 1] * nx + MOVES[k, 0]
                if not lost[u] and dist[u] + STEP[k] * cell == d:
                    supported = True
                    break
        if supported:
            continue
        lost[v] = True
        gone.append(v)
        disturbed += 1
        if disturbed > limit:
            return False
        for k in range(8):
            wx, wy = vx + MOVES[k, 0], vy + MOVES[k, 1]
            if 0 <= wx < nx and 0 <= wy < ny:
                w = wy * nx + wx
                if not queued[w] and dist[w] > d and np.isfinite(dist[w]):
                    queued[w] = True
                    heapq.heappush(heap, (dist[w], w))
    # 2. forget what was lost, then search from whatever can reach it or gained a move.
    seeds = []
    for v in gone:
        dist[v] = np.inf
        touched.append(v)
        seeds.append(v)
    for c in changed:
        seeds.append(c)
        cx, cy = c % nx, c // nx
        for k in range(8):
            vx, vy = cx + MOVES[k, 0], cy + MOVES[k, 1]
            if 0 <= vx < nx and 0 <= vy < ny:
                seeds.append(vy * nx + vx)
    for s in seeds:
        if not free[s]:
            continue
        best = dist[s]
        bits = moves_of(free, nx, ny, s % nx, s // nx)
        for k in range(8):
            if (bits >> k) & 1:
                nd = dist[s + MOVES[k, 1] * nx + MOVES[k, 0]] + STEP[k] * cell
                if nd < best:
                    best = nd
        if best < dist[s]:
            dist[s] = best
            touched.append(s)
            heapq.heappush(heap, (best, s))
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        disturbed += 1
        if disturbed > limit:
            return False
        bits = moves_of(free, nx, ny, u % nx, u // nx)
        for k in range(8):
            if (bits >> k) & 1:
                v = u + MOVES[k, 1] * nx + MOVES[k, 0]
                nd = d + STEP[k] * cell
                if nd < dist[v]:
                    dist[v] = nd
                    touched.append(v)
                    heapq.heappush(heap, (nd, v))
    # 3. the downhill step of every cell next to a change, once each.
    redo = queued  # reused as "recomputed" flags
    redo[:] = False
    for t in touched:
        tx, ty = t % nx, t // nx
        for oy in range(-1, 2):
            for ox in range(-1, 2):
                ux, uy = tx + ox, ty + oy
                if 0 <= ux < nx and 0 <= uy < ny:
                    u = uy * nx + ux
                    if not redo[u]:
                        redo[u] = True
                        nxt[u] = _down_one(dist, nx, u, moves_of(free, nx, ny, ux, uy))
    return True


class NavigationField:
    """Free-cell grid of a scenario's static walls; `to(goal)` gives cost-to-go fields."""

    def __init__(self, level: Level, clearance: float, cell: float = DEFAULT_CELL) -> None:
        self.grid = static_grid(level, cell, clearance)
        self.cell = cell
        self.nx, self.ny = self.grid.width, self.grid.height
        self.free = self.grid.free
        self._goal_cell = -1
        self.dist = np.full(self.nx * self.ny, np.inf)
        self.next = np.arange(self.nx * self.ny)
        # The goal cell and free cells `dist` and `next` were last computed for (free
        # arrays are replaced, never written), and whether this field alone holds them.
        self._computed: tuple[int, np.ndarray] | None = None
        self._owned = True
        # The search's move cache for `free` (`octile_search.moves_of` of every cell a
        # search expanded, -1 elsewhere): kept across the searches of these cells,
        # shared with copies over the same cells (every writer writes the same bits),
        # and carried over by `restrict` but for the cells next to a change.
        self._moves = new_moves(self.nx * self.ny)

    def cell_of(self, p: Vec) -> int:
        return self.grid.cell_of(p)

    def centre(self, index: int) -> Vec:
        return self.grid.centre(index)

    def nearest_free(self, p: Vec) -> int:
        """`Grid.nearest_free` of the cells the field searches over."""
        return self.grid.nearest_free(p)

    def copy(self) -> NavigationField:
        """A field over the same grid that can be pointed and restricted on its own
        (`to` and `restrict` never write into arrays another field holds)."""
        twin = copy.copy(self)
        self._owned = twin._owned = False
        return twin

    def restrict(self, free: np.ndarray) -> None:
        """Search over `free` (the static free cells with some blocked, e.g. by moving
        obstacles' current footprints, `WorldGrid.grid`) from now on; the next `to`
        recomputes the field when the cells differ from those it was computed on."""
        if not np.array_equal(free, self.free):
            moves = self._moves.copy()  # a copy of this field may hold it
            _forget_moves(moves, np.flatnonzero(free != self.free), self.nx, self.ny)
            self._moves = moves
            self.free = free
            self.grid = Grid(free.reshape(self.ny, self.nx), self.cell)
            self._goal_cell = -1

    @property
    def planned(self) -> bool:
        """True once the field points at a goal (`to`)."""
        return self._goal_cell >= 0

    def reachable_from(self, p: Vec) -> bool:
        """True when the goal the field points at can be reached from p's free cell."""
        return bool(np.isfinite(self.dist[self.nearest_free(p)]))

    def to(self, goal: Vec) -> bool:
        """Point the field at `goal`; True when it had to be recomputed. After
        `restrict`, a field last computed for the same goal cell is repaired where the
        cells changed (`_repair`) instead of searched afresh; the result is the same."""
        g = self.nearest_free(goal)
        if g == self._goal_cell:
            return False
        self._goal_cell = g
        if not self._repaired(g):
            self._search(g)
        self._computed = (g, self.free)
        return True

    def _repaired(self, g: int) -> bool:
        """Bring the field computed for goal cell g over other free cells up to date
        over `self.free`; False when it was for another goal or too much changed."""
        if self._computed is None or self._computed[0] != g or not self.free[g]:
            return False
        changed = np.flatnonzero(self._computed[1] != self.free)
        limit = int(REPAIR_SHARE * self.free.size)
        if changed.size > limit:
            return False
        if not self._owned:  # copy on write: another field holds these arrays
            self.dist, self.next = self.dist.copy(), self.next.copy()
            self._owned = True
        free, nx, ny = self.free, self.nx, self.ny
        return bool(_repair(free, changed, nx, ny, g, self.cell, self.dist, self.next, limit))

    def _search(self, goal: int) -> None:
        """Compute the field of goal cell `goal` afresh."""
        self.dist = _dijkstra(self.free, self.nx, self.ny, goal, self.cell, self._moves)
        self.next = _downhill(self.dist, self._moves, self.nx)
        self._owned = True

    def cost(self, points: np.ndarray) -> np.ndarray:
        """Cost-to-go (units) of points (N, 2): their cell's value plus the offset to it
        (`_cost_at`, point by point)."""
        pts = np.asarray(points, dtype=np.float64)
        result: np.ndarray = _costs(self.dist, self.nx, self.ny, self.cell, pts)
        return result

    def cost_at(self, p: Vec) -> float:
        """`cost` of one point, without arrays (the learning env asks once a step)."""
        x, y = float(p[0]), float(p[1])
        return float(_cost_at(self.dist, self.nx, self.ny, self.cell, x, y))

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
