"""MovingAI benchmark files: `.map` grids and `.scen` problem lists.

Format: movingai.com/benchmarks/formats.html (Sturtevant 2012), summarised in
shared/movingai/README.md. A map has the header `type octile`, `height H`, `width W`,
`map`, then H rows of W characters; (0, 0) is the upper-left cell, x the column and y
the row; `.`, `G` and `S` are passable, everything else blocked. A scenario file starts
with `version 1` (or `version 1.0`) and has tab-separated rows `bucket map width height
start_x start_y goal_x goal_y optimal_length`.

Problems are reported as `MovingAIError` naming the file, the line and the reason, so
the CLI can print them on one line and exit 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pathfollow.nav.navgrid import Grid

PASSABLE = frozenset(".GS")


class MovingAIError(ValueError):
    """A MovingAI file (or a cell asked of it) is invalid."""


@dataclass(frozen=True)
class GridMap:
    name: str
    free: np.ndarray  # (height, width) bool, row 0 is the map's top row

    @property
    def width(self) -> int:
        return int(self.free.shape[1])

    @property
    def height(self) -> int:
        return int(self.free.shape[0])

    def grid(self) -> Grid:
        return Grid(self.free)

    def check_cell(self, x: int, y: int, what: str) -> int:
        """Index of cell (x, y); MovingAIError if it is outside the map or blocked."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise MovingAIError(
                f"{self.name}: {what} ({x}, {y}) is outside the {self.width}x{self.height} map"
            )
        if not self.free[y, x]:
            raise MovingAIError(f"{self.name}: {what} ({x}, {y}) is a blocked cell")
        return y * self.width + x

    def shortest(self, start: tuple[int, int], goal: tuple[int, int]) -> float:
        """Octile length of a shortest path (no corner cutting); inf when unreachable."""
        s = self.check_cell(*start, "start")
        g = self.check_cell(*goal, "goal")
        grid = self.grid()
        path = grid.astar(s, g)
        return grid.path_length(path) if path.shape[0] else math.inf


@dataclass(frozen=True)
class Problem:
    line: int
    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def _read(path: Path) -> list[str]:
    try:
        return path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise MovingAIError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise MovingAIError(f"{path}: cannot read: {exc}") from None


def load_map(path: str | Path) -> GridMap:
    path = Path(path)
    lines = _read(path)
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) != 2:
            raise MovingAIError(
                f"{path}: line {i + 1}: expected 'key value' header, got {lines[i]!r}"
            )
        header[parts[0]] = parts[1]
        i += 1
    if i == len(lines):
        raise MovingAIError(f"{path}: no 'map' line after the header")
    try:
        height, width = int(header["height"]), int(header["width"])
    except KeyError as exc:
        raise MovingAIError(f"{path}: header: missing {exc.args[0]!r}") from None
    except ValueError:
        raise MovingAIError(f"{path}: header: height and width must be integers") from None
    if header.get("type") != "octile":
        raise MovingAIError(f"{path}: header: type must be 'octile', got {header.get('type')!r}")
    if height <= 0 or width <= 0:
        raise MovingAIError(f"{path}: header: height and width must be positive")
    rows = lines[i + 1 : i + 1 + height]
    if len(rows) != height:
        raise MovingAIError(f"{path}: expected {height} map rows, found {len(rows)}")
    for k, row in enumerate(rows):
        if len(row) != width:
            raise MovingAIError(
                f"{path}: line {i + 2 + k}: expected {width} characters, got {len(row)}"
            )
    free = np.array([[c in PASSABLE for c in row] for row in rows], dtype=bool)
    return GridMap(str(path), free)


def load_scen(path: str | Path) -> list[Problem]:
    path = Path(path)
    lines = _read(path)
    if not lines or lines[0].split() not in (["version", "1"], ["version", "1.0"]):
        raise MovingAIError(f"{path}: line 1: expected 'version 1'")
    problems = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        f = line.split("\t") if "\t" in line else line.split()
        if len(f) != 9:
            raise MovingAIError(f"{path}: line {n}: expected 9 fields, got {len(f)}")
        try:
            problems.append(
                Problem(
                    n,
                    int(f[0]),
                    f[1],
                    int(f[2]),
                    int(f[3]),
                    (int(f[4]), int(f[5])),
                    (int(f[6]), int(f[7])),
                    float(f[8]),
                )
            )
        except ValueError:
            raise MovingAIError(f"{path}: line {n}: fields must be numbers") from None
    return problems


def check_problems(grid_map: GridMap, problems: list[Problem]) -> tuple[int, int, float]:
    """(matched, total, worst relative error) of our lengths against optimal_length."""
    matched = 0
    worst = 0.0
    own = Path(grid_map.name).name
    for p in problems:
        if Path(p.map_name).name != own or (p.width, p.height) != (grid_map.width, grid_map.height):
            raise MovingAIError(
                f"line {p.line}: problem is for {p.map_name} ({p.width}x{p.height}), "
                f"not {own} ({grid_map.width}x{grid_map.height})"
            )
        length = grid_map.shortest(p.start, p.goal)
        expected = p.optimal_length
        error = (
            abs(length - expected) / max(abs(expected), 1e-12)
            if math.isfinite(length)
            else math.inf
        )
        worst = max(worst, error)
        if error <= 1e-5:
            matched += 1
    return matched, len(problems), worst
