"""The compiled grid A*: the same paths as the earlier search, the benchmark's
lengths from the batch solver, and the `astar_speed` row. No wall-clock assertions.

The earlier search is kept here, in plain Python, as the reference: a `heapq` of
(f, -g, tie, cell) tuples with lazy deletion, which is what the controllers' episode
traces were recorded with. The compiled search must expand cells in its order, so the
paths must be identical, not merely as short.
"""

from __future__ import annotations

import heapq
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from test_movingai import MOVINGAI, needs_data, write_map

from pathfollow.base.errors import InputError
from pathfollow.experiments.bench.astar_speed import astar_speed, astar_speed_markdown
from pathfollow.io.movingai import MATCH_TOLERANCE, load_map, load_scen, solve_problems
from pathfollow.nav.navgrid import Grid

SQRT2 = math.sqrt(2.0)
MOVES = [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)]


def octile(ax: int, ay: int, bx: int, by: int) -> float:
    dx, dy = abs(ax - bx), abs(ay - by)
    return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)


def reference_astar(
    free: list[bool], width: int, height: int, start: int, goal: int, ties: list[int]
) -> list[int]:
    """The earlier heap search, line for line: the reference the compiled search is
    held to. `ties[0]` counts the improvements whose f equals the f of the cell's
    earliest-ordered entry (rounding: g_new + h == g_old + h), the case where the old
    entry must stay first."""
    n = width * height
    g, parent, closed = [math.inf] * n, [-1] * n, [False] * n
    first: dict[int, tuple[float, float, int, int]] = {}
    gx, gy = goal % width, goal // width
    g[start] = 0.0
    tie = 0
    heap = [(octile(start % width, start // width, gx, gy), 0.0, tie, start)]
    while heap:
        _, _, _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = True
        if u == goal:
            path = [goal]
            while path[-1] != start:
                path.append(parent[path[-1]])
            return path[::-1]
        ux, uy = u % width, u // width
        for dx, dy in MOVES:
            vx, vy = ux + dx, uy + dy
            if not (0 <= vx < width and 0 <= vy < height):
                continue
            v = vy * width + vx
            if not free[v] or (
                dx and dy and (not free[uy * width + vx] or not free[vy * width + ux])
            ):
                continue
            if closed[v]:
                continue
            cost = g[u] + (SQRT2 if dx and dy else 1.0)
            if cost < g[v]:
                g[v] = cost
                parent[v] = u
                tie += 1
                key = (cost + octile(vx, vy, gx, gy), -cost, tie, v)
                if v in first and first[v][0] == key[0]:
                    ties[0] += 1
                first[v] = min(first.get(v, key), key)
                heapq.heappush(heap, key)
    return []


def check_paths(grid: Grid, pairs: list[tuple[int, int]]) -> int:
    """Assert the compiled paths and batch lengths equal the reference's; the number of
    rounding ties the pairs went through."""
    free = grid.free.tolist()
    ties = [0]
    expected = []
    for s, g in pairs:
        ref = reference_astar(free, grid.width, grid.height, s, g, ties)
        assert grid.astar(s, g).tolist() == ref, (s, g)
        expected.append(grid.path_length(np.array(ref)) if ref else math.inf)
    starts, goals = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    assert grid.astar_lengths(starts, goals).tolist() == expected
    return ties[0]


def test_paths_match_the_earlier_search_on_random_grids() -> None:
    """Open, cluttered and degenerate grids, random pairs (blocked and unreachable cells
    included, as a controller's boxed-in follower may ask)."""
    rng = np.random.default_rng(17)
    ties = 0
    for height, width, blocked in [(24, 24, 0.0), (20, 31, 0.2), (17, 17, 0.35), (1, 7, 0.0)]:
        grid = Grid(rng.random((height, width)) >= blocked)
        n = height * width
        pairs = [(int(rng.integers(n)), int(rng.integers(n))) for _ in range(60)]
        ties += check_paths(grid, pairs)
    assert ties > 0  # the sample reaches the tie the old entry must win


def test_ties_break_as_the_earlier_search_did() -> None:
    """A mirror-symmetric detour: both ways round the block have the same f and g, cell
    for cell, so only the push order (upper neighbours first, earlier pushes first)
    picks the way over the top. Later pushes first would go underneath."""
    rows = ["........", "........", "...@@...", "........", "........"]
    grid = Grid(np.array([[c == "." for c in row] for row in rows]))
    assert grid.astar(16, 23).tolist() == [16, 17, 10, 11, 12, 13, 22, 23]
    check_paths(grid, [(16, 23), (23, 16), (3, 35), (0, 39)])


@needs_data
@pytest.mark.parametrize("map_name", ["room-32-32-4.map", "maze-32-32-2.map", "arena.map"])
def test_paths_match_the_earlier_search_on_movingai_maps(map_name: str) -> None:
    grid_map = load_map(MOVINGAI / map_name)
    scen = next(MOVINGAI.glob(f"{map_name.removesuffix('.map')}*.scen"))
    problems = load_scen(scen)[::4]
    w = grid_map.width
    pairs = [(p.start[1] * w + p.start[0], p.goal[1] * w + p.goal[0]) for p in problems]
    check_paths(grid_map.grid(), pairs)


@needs_data
@pytest.mark.parametrize(
    ("map_name", "scen_name"),
    [
        ("maze-32-32-2.map", "maze-32-32-2-even-1.scen"),
        ("room-32-32-4.map", "room-32-32-4-even-1.scen"),
    ],
)
def test_batch_lengths_match_the_scen_file(map_name: str, scen_name: str) -> None:
    """Every problem of the file, through the batch solver `solve_problems` uses, within
    the benchmark tolerance of `optimal_length`, and equal to the one-problem search's."""
    grid_map = load_map(MOVINGAI / map_name)
    problems = load_scen(MOVINGAI / scen_name)
    grid, w = grid_map.grid(), grid_map.width
    starts = np.array([p.start[1] * w + p.start[0] for p in problems])
    goals = np.array([p.goal[1] * w + p.goal[0] for p in problems])
    lengths = grid.astar_lengths(starts, goals).tolist()
    for p, length in zip(problems, lengths, strict=True):
        assert abs(length - p.optimal_length) <= MATCH_TOLERANCE * p.optimal_length, p.key
        assert length == grid_map.shortest(p.start, p.goal), p.key
    assert [c.length for c in solve_problems(grid_map, problems)] == lengths


def test_astar_lengths_rejects_bad_cells() -> None:
    grid = Grid(np.ones((3, 4), dtype=bool))
    with pytest.raises(ValueError, match="cell indices"):
        grid.astar_lengths(np.array([0]), np.array([12]))
    with pytest.raises(ValueError, match="same length"):
        grid.astar_lengths(np.array([0, 1]), np.array([2]))
    assert grid.astar_lengths(np.array([], dtype=np.int64), np.array([], dtype=np.int64)).size == 0


@needs_data
def test_astar_speed_row() -> None:
    row = astar_speed(MOVINGAI, repeats=1)
    assert (row["problems"], row["exact"], row["maps"], row["repeats"]) == (962, 962, 6, 1)
    assert row["ours_s"] > 0
    try:
        import pyastar2d  # noqa: F401
    except ImportError:
        assert row["pyastar2d_s"] is None and row["ratio"] is None and row["note"]
    else:
        assert row["pyastar2d_s"] > 0 and row["note"] is None
        assert row["ratio"] == row["ours_s"] / row["pyastar2d_s"]
    assert "| 962 | 962 |" in astar_speed_markdown(row)


def test_astar_speed_without_pyastar2d(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write_map(tmp_path, ["....", ".@@.", "...."])
    (tmp_path / "t.scen").write_text("version 1\n0\tt.map\t4\t3\t0\t0\t3\t2\t5\n")
    monkeypatch.setitem(sys.modules, "pyastar2d", None)  # import now raises ImportError
    row = astar_speed(tmp_path, repeats=2)
    assert (row["problems"], row["exact"], row["maps"]) == (1, 1, 1)
    assert row["pyastar2d_s"] is None and row["ratio"] is None and row["pyastar2d_version"] is None
    assert "not installed" in row["note"]
    text = astar_speed_markdown(row)
    assert "| 1 | 1 |" in text and "n/a" in text and "Note: pyastar2d not installed" in text


def test_astar_speed_needs_scen_files(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"no \.scen files"):
        astar_speed(tmp_path)
