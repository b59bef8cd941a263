"""MovingAI maps as pathfollow worlds: blocked cells become box walls.

Map cell (x, y) (row y counted from the top, movingai.py) becomes the world square
[x c, (x + 1) c] x [(H - 1 - y) c, (H - y) c] for cell size c, so the map's top row is
at the top of the world (y up). Blocked cells are merged into few rectangles before
they become walls: maximal horizontal runs per row, then runs with the same span in
consecutive rows stacked into one box (a greedy rectangle cover; the usual
first-fit decomposition of a binary grid, cf. Ferrari, Sankar and Sklansky,
"Minimal rectangular partitions of digitized blobs", CVGIP 28(1), 1984, for the optimal
problem this approximates). A scenario problem's start becomes the follower and its
goal a standing player.

The defaults keep a follower able to pass every 1-cell door and corridor of the map:
cell 1 unit and follower radius 0.2. The radius is that small because the grid
controllers' 0.5-unit cells have their centres 0.25 from a 1-cell door's sides: a
follower of radius 0.35 fits the door physically, but no grid cell inside it would be
free (measured: every room-32-32-4 problem failed for pf, astar and dpc). The flock's
bounds become the whole world (the paper's 35 x 35 is for its 40 x 40 terrain) and the
time limit grows with the optimal length.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pathfollow.base.errors import InputError
from pathfollow.io.movingai import GridMap, Problem, load_map, load_scen
from pathfollow.model import toml_text
from pathfollow.model.scenario import Scenario, parse_scenario

DEFAULT_CELL = 1.0  # units per map cell
FOLLOWER_RADIUS = 0.2  # units, for cell 1 (scaled with the cell)
MAX_SPEED = 5.0  # units/s
MIN_TIME_LIMIT = 60.0  # s


def merged_rectangles(blocked: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover the True cells with rectangles (x0, y0, x1, y1), half-open, rows from top."""
    height, width = blocked.shape
    open_runs: dict[tuple[int, int], int] = {}  # (x0, x1) -> first row of the stack
    rects: list[tuple[int, int, int, int]] = []
    for y in range(height + 1):
        runs: set[tuple[int, int]] = set()
        if y < height:
            row = blocked[y]
            x = 0
            while x < width:
                if row[x]:
                    start = x
                    while x < width and row[x]:
                        x += 1
                    runs.add((start, x))
                else:
                    x += 1
        for span in list(open_runs):
            if span not in runs:
                rects.append((span[0], open_runs.pop(span), span[1], y))
        for span in runs:
            open_runs.setdefault(span, y)
    return sorted(rects, key=lambda r: (r[1], r[0]))


def scenario_raw(
    grid_map: GridMap, problem: Problem | None, cell: float, name: str
) -> dict[str, Any]:
    """The raw (TOML-shaped) scenario for a map and one of its problems."""
    h = grid_map.height
    size = [grid_map.width * cell, h * cell]
    walls = [
        {
            "box": {
                "center": [(x0 + x1) / 2 * cell, (h - (y0 + y1) / 2) * cell],
                "size": [(x1 - x0) * cell, (y1 - y0) * cell],
            }
        }
        for x0, y0, x1, y1 in merged_rectangles(~grid_map.free)
    ]

    def centre(x: int, y: int) -> list[float]:
        return [(x + 0.5) * cell, (h - y - 0.5) * cell]

    if problem is None:  # no problem given: the first and last free cells
        free = np.argwhere(grid_map.free)
        if free.shape[0] < 2:
            raise InputError.single(grid_map.name, "map", "fewer than two free cells")
        (sy, sx), (gy, gx) = free[0], free[-1]
        start, goal, optimal = (int(sx), int(sy)), (int(gx), int(gy)), None
    else:
        start, goal, optimal = problem.start, problem.goal, problem.optimal_length
        grid_map.check_cell(*start, "start", problem.file, problem.key)
        grid_map.check_cell(*goal, "goal", problem.file, problem.key)
    expected = (optimal or math.hypot(*size)) * cell / MAX_SPEED
    description = f"MovingAI {Path(grid_map.name).name}"
    if problem is not None:
        description += f", problem at line {problem.line} (optimal length {optimal})"
    return {
        "scenario": {
            "name": name,
            "description": description,
            "size": size,
            "time_limit": max(MIN_TIME_LIMIT, 4.0 * expected),
        },
        "player": {"position": centre(*goal), "radius": FOLLOWER_RADIUS * cell},
        "follower": {
            "position": centre(*start),
            "radius": FOLLOWER_RADIUS * cell,
            "max_speed": MAX_SPEED,
            "reach_distance": 1.5 * cell,
        },
        "flock": {"bounds": size},
        "walls": walls,
    }


def import_map(
    map_path: str | Path,
    scen_path: str | Path | None = None,
    index: int = 0,
    cell: float = DEFAULT_CELL,
) -> tuple[Scenario, dict[str, Any]]:
    """Load a map (and problem `index` of a .scen file) as a validated Scenario."""
    if not (math.isfinite(cell) and cell > 0):
        raise InputError.message(f"--cell must be a positive number, got {cell!r}")
    grid_map = load_map(map_path)
    problem = None
    name = Path(map_path).stem
    if scen_path is not None:
        problems = load_scen(scen_path)
        if not 0 <= index < len(problems):
            valid = f"0..{len(problems) - 1}" if problems else "none: the file has no problems"
            raise InputError.single(str(scen_path), "--index", f"{index} is out of range ({valid})")
        problem = problems[index]
        name = f"{name}-{index}"
    raw = scenario_raw(grid_map, problem, cell, name)
    return parse_scenario(raw, str(map_path)), raw


def to_toml(raw: dict[str, Any]) -> str:
    """TOML text for an imported scenario."""
    return toml_text.to_toml(raw, "Imported from a MovingAI map by `pathfollow import-map`.")
