"""The grid search: A* (Hart, Nilsson and Raphael, IEEE TSSC 4(2), 1968), one definition.

The search follows the MovingAI benchmark convention (Sturtevant, "Benchmarks for
Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012): 8-connected moves, cost 1 straight
and sqrt(2) diagonal, no corner cutting (a diagonal move needs both orthogonally
adjacent cells free), and the octile distance as the heuristic, which is admissible and
consistent under these costs, so the first expansion of the goal is optimal. The grid
is flat (row-major, index = y * width + x), and so is every per-cell buffer: no object
and no allocation per node.
- The open list is an array-backed binary heap of cells (Williams, "Algorithm 232:
  Heapsort", CACM 7(6), 1964): sift-up moves a hole rather than swapping, and a pop
  sinks the root's hole to a leaf and sifts the last entry up into it (Floyd's
  bottom-up variant, as CPython's heapq pops). Each entry's key sits in its slot and
  each open cell's slot is kept per cell, so a cell whose g improves moves up in place
  (decrease-key, as in Dijkstra's algorithm on an indexed heap) instead of being
  pushed again.
- g, parent, the heap slots and the open/closed state live in flat buffers that a
  batch of searches on one grid shares: `state[v] == gen` means v was reached by the
  current search (its g, parent and key are this search's), `gen + 1` that v is
  closed, anything older that v is unseen, so nothing is cleared between searches (a
  generation counter: the `search(s)` number of Sun, Koenig and Yeoh, "Generalized
  Adaptive A*", AAMAS 2008). The legal moves of a cell (bounds, blocked cells, no
  corner cutting: `moves_of`) are worked out when the cell is first expanded and
  cached per grid, for every search of that grid.
- With no goal (-1) the heuristic is 0 and the search runs until every reachable cell
  is closed: Dijkstra's algorithm, whose g is then the cost of every cell from the
  start (the navigation field's cost-to-go, `pathfollow.nav.navfield`). `scale` is the
  cost of a straight move (1 for lengths in cells, the cell size for units).

Ties on f are broken toward larger g (deeper nodes first), the usual choice that keeps
A* from expanding every node of a plateau; the remaining ties by insertion order, so
results are deterministic. Cells are expanded in exactly the order of a `heapq` of
(f, -g, tie, cell) tuples with lazy deletion (a cell pushed again whenever its g
improved, stale entries skipped when popped), the search the controllers' episode
traces were first recorded with: that heap expands each cell at its earliest-ordered
entry, and here a cell's key is that entry, the new one replacing it only when it
comes first (its f ties the old f when rounding makes g_new + h == g_old + h, and then
the old entry, with the larger g, stays first). The keys are distinct, so every
correct heap pops the same sequence; `tie` counts every improvement, kept or not, as
the tuple heap's pushes did.

One definition, run two ways. Nothing here imports numba or numpy, and the functions
only index what they are given, so CPython runs them on lists (the `path` command's
single problem, `shortest_length`: no numba to import, and a small map's search takes
milliseconds) and `pathfollow.nav.navgrid` compiles these same code objects
(`pathfollow.nav.twins`, which hands them MOVES and STEP as numpy arrays of the same
values) to run on numpy arrays (the controllers' grids, the navigation field, `--scen`
batches). Every operation is on integers, a comparison or
an IEEE addition or multiplication, so both ways give the same cells and the same
floats, bit for bit. A large map's search can take long in CPython, so `shortest_length`
gives up after `max_expansions` expanded cells and its caller falls back to the
compiled search, which repeats the work from scratch: a bounded loss on searches that
were going to take seconds anyway.

Path lengths count the path's straight and diagonal moves and return
`straight + sqrt(2) * diagonal`, in cells: one rounding (`path_length`).
"""

from __future__ import annotations

import math
from typing import Any

SQRT2 = math.sqrt(2.0)  # cells: the length of a diagonal move
# The 8 moves (dx, dy), rows of the grid first: this order fixes how ties break.
MOVES = ((-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1))
STEP = (SQRT2, 1.0, SQRT2, 1.0, 1.0, SQRT2, 1.0, SQRT2)  # cells: the length of each move
# What `search` returns.
FOUND = 1
UNREACHABLE = 0
GAVE_UP = -1
# Expanded cells before `shortest_length` gives up: about 0.3 s of CPython (13-16 us per
# expansion measured on the 49 x 49 map of pathfollow.experiments.bench.startup and on a
# 150 x 150 grid), under what importing numba and loading a kernel costs (0.6 s or
# more), and more than every cell of a 128 x 128 map.
DEFAULT_MAX_EXPANSIONS = 20_000

# A flat per-cell buffer: a list (CPython) or a 1-D numpy array (compiled). The search
# only reads and writes its items.
Cells = Any


def octile(ax: int, ay: int, bx: int, by: int) -> float:
    """The octile distance between cells (ax, ay) and (bx, by), in cells: the length of
    a shortest path when nothing is blocked."""
    dx, dy = abs(ax - bx), abs(ay - by)
    return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)


def moves_of(free: Cells, width: int, height: int, ux: int, uy: int) -> int:
    """The legal moves from cell (ux, uy), as bits: bit k set when MOVES[k] stays on
    the grid, enters a free cell and cuts no corner (a diagonal needs both orthogonal
    neighbours free). The cell left may be blocked (a search may start in one). Every
    user of the moves goes through this one rule."""
    bits = 0
    for k in range(8):
        dx, dy = MOVES[k]
        vx, vy = ux + dx, uy + dy
        if vx < 0 or vx >= width or vy < 0 or vy >= height or not free[vy * width + vx]:
            continue
        if dx != 0 and dy != 0 and (not free[uy * width + vx] or not free[vy * width + ux]):
            continue
        bits |= 1 << k
    return bits


def before(fa: float, ga: float, ta: int, fb: float, gb: float, tb: int) -> bool:
    """Open-list order: smaller f first, then larger g, then the earlier push."""
    if fa != fb:
        return fa < fb
    if ga != gb:
        return ga > gb
    return ta < tb


def search(
    free: Cells,
    width: int,
    height: int,
    moves: Cells,
    buffers: tuple[Cells, ...],
    start: int,
    goal: int,
    gen: int,
    scale: float,
    limit: int,
) -> int:
    """A* from start to goal (module docstring): FOUND, the path then in `parent`
    (parent[start] = -1, `trace`); UNREACHABLE when the open list ran out (with goal
    -1, the end of Dijkstra's search: g is then final for every cell reached, and
    `parent` is not written); GAVE_UP after expanding more than `limit` cells other
    than the goal (-1: no limit).

    `moves[u]` caches `moves_of(u)`: -1 until first needed; it depends on the grid
    only, so every search of a grid may share it. `buffers` (`new_buffers`), per cell:
    g (in units of `scale`); parent; `state[u]` (below `gen`, which is even and >= 2:
    unseen); `pos[u]`, u's slot in the heap while u is open. Per heap slot (the binary
    heap of open cells): the cell, `heap`, and its open-list key (hf, hg, ht) = (f, g,
    tie) of its earliest-ordered push, kept beside it so that sifting reads and moves
    neighbouring slots only."""
    g, parent, state, hf, hg, ht, heap, pos = buffers
    closed = gen + 1
    gx, gy = goal % width, goal // width
    g[start] = 0.0
    parent[start] = -1
    state[start] = gen
    h = octile(start % width, start // width, gx, gy) * scale if goal >= 0 else 0.0
    hf[0], hg[0], ht[0] = h, 0.0, 0
    heap[0] = start
    pos[start] = 0
    size = 1
    tie = 0
    expanded = 0
    while size > 0:
        u = heap[0]
        size -= 1
        if size > 0:  # the root's hole sinks to a leaf, then the last entry fills it
            i, c = 0, 1  # (Floyd's bottom-up sift, as CPython's heapq pops)
            while c < size:
                if c + 1 < size and before(hf[c + 1], hg[c + 1], ht[c + 1], hf[c], hg[c], ht[c]):
                    c += 1
                a = heap[c]
                heap[i] = a
                pos[a] = i
                hf[i], hg[i], ht[i] = hf[c], hg[c], ht[c]
                i, c = c, 2 * c + 1
            last = heap[size]
            lf, lg, lt = hf[size], hg[size], ht[size]
            while i > 0:
                p = (i - 1) >> 1
                if not before(lf, lg, lt, hf[p], hg[p], ht[p]):
                    break
                q = heap[p]
                heap[i] = q
                pos[q] = i
                hf[i], hg[i], ht[i] = hf[p], hg[p], ht[p]
                i = p
            heap[i] = last
            pos[last] = i
            hf[i], hg[i], ht[i] = lf, lg, lt
        state[u] = closed
        if u == goal:
            return FOUND
        expanded += 1
        if 0 <= limit < expanded:
            return GAVE_UP
        gu = g[u]
        ux, uy = u % width, u // width
        bits = moves[u]
        if bits < 0:
            bits = moves[u] = moves_of(free, width, height, ux, uy)
        for k in range(8):
            if not (bits >> k) & 1:
                continue
            dx, dy = MOVES[k]
            vx, vy = ux + dx, uy + dy
            v = vy * width + vx
            sv = state[v]
            if sv == closed:
                continue
            cost = gu + STEP[k] * scale
            if sv == gen and not cost < g[v]:
                continue
            g[v] = cost
            if goal >= 0:
                parent[v] = u
            tie += 1  # a push in the tuple heap: its order, whether or not it is kept
            f = cost + octile(vx, vy, gx, gy) * scale if goal >= 0 else cost
            if sv != gen:  # a new open cell, sifted up from the end
                state[v] = gen
                i = size
                size += 1
            else:  # decrease-key
                i = pos[v]
                if not before(f, cost, tie, hf[i], hg[i], ht[i]):
                    continue  # f ties the old f (rounding) and the old, larger g stays first
            while i > 0:
                p = (i - 1) >> 1
                if not before(f, cost, tie, hf[p], hg[p], ht[p]):
                    break
                q = heap[p]
                heap[i] = q
                pos[q] = i
                hf[i], hg[i], ht[i] = hf[p], hg[p], ht[p]
                i = p
            heap[i] = v
            pos[v] = i
            hf[i], hg[i], ht[i] = f, cost, tie
    return UNREACHABLE


def trace(parent: Cells, start: int, goal: int, out: Cells) -> int:
    """Write the path a search found (`parent`, from goal back to start) into
    out[0:n], start first and goal last; return n, its number of cells."""
    n = 1
    u = goal
    while u != start:
        u = parent[u]
        n += 1
    u = goal
    for i in range(n - 1, -1, -1):
        out[i] = u
        u = parent[u]
    return n


def path_length(cells: Cells, n: int, width: int) -> float:
    """Octile length of the cell path cells[0:n], in cells: `straight + sqrt(2) *
    diagonal` moves, one rounding (0 for fewer than 2 cells)."""
    diagonal = 0
    for i in range(1, n):
        u, v = cells[i - 1], cells[i]
        if u % width != v % width and u // width != v // width:
            diagonal += 1
    straight = n - 1 - diagonal
    return straight + SQRT2 * diagonal if n >= 2 else 0.0


def new_buffers(n: int) -> tuple[list[Any], ...]:
    """`search`'s buffers for a grid of n cells, as lists: g, parent, state (all
    unseen), hf, hg, ht, heap, pos."""
    return ([0.0] * n, [0] * n, [0] * n, [0.0] * n, [0.0] * n, [0] * n, [0] * n, [0] * n)


def astar_cells(
    free: Any,
    start: int,
    goal: int,
    max_expansions: int | None = DEFAULT_MAX_EXPANSIONS,
) -> list[int] | None:
    """Cells of a shortest path from start to goal (inclusive) on the 2-D boolean grid
    `free` (a numpy array; row-major index y * width + x), searched by CPython; [] when
    the goal is unreachable; None when the search expanded `max_expansions` cells
    without finishing (None: no limit)."""
    height, width = int(free.shape[0]), int(free.shape[1])
    n = width * height
    cells: list[bool] = free.ravel().tolist()
    buffers = new_buffers(n)
    limit = -1 if max_expansions is None else max_expansions
    status = search(cells, width, height, [-1] * n, buffers, start, goal, 2, 1.0, limit)
    if status == GAVE_UP:
        return None
    if status == UNREACHABLE:
        return []
    parent, heap = buffers[1], buffers[6]
    return heap[: trace(parent, start, goal, heap)]  # the heap's list is free once done


def shortest_length(
    free: Any,
    start: int,
    goal: int,
    max_expansions: int | None = DEFAULT_MAX_EXPANSIONS,
) -> float | None:
    """Octile length of a shortest path (inf when unreachable), searched by CPython, or
    None when the search gave up after `max_expansions` expanded cells (see the module
    docstring)."""
    cells = astar_cells(free, start, goal, max_expansions)
    if cells is None:
        return None
    return path_length(cells, len(cells), int(free.shape[1])) if cells else math.inf
