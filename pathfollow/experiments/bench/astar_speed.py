"""Grid A* speed on the MovingAI problems, against pyastar2d as a baseline.

`astar_speed(movingai_dir)` solves every problem of every `.scen` file in the directory
(the map each names, looked up by base name beside it; the six files of
shared/movingai/ hold 962) with our search, `pathfollow.io.movingai.solve_problems`
(the `pathfollow path --scen` code: the problem checks, one compiled batch per file,
the comparison with `optimal_length`), and the same (start, goal) pairs on the same
maps with pyastar2d's `astar_path`, one call per problem, all in this process. Map and
scenario loading are outside the timings, and so is building pyastar2d's weights
(float32, 1 for a free cell and inf for a blocked one, once per map); one untimed
pass of each goes first (it loads the compiled kernels). The timings are the medians
of `repeats` passes, ours and pyastar2d's alternating, and `ratio` is ours / pyastar2d
from the same passes.

pyastar2d (Weideman, github.com/hjweide/pyastar2d, optional extra
`pathfollow[compare]`) is a timing baseline only, not an oracle: it solves a different
problem. It charges the weight of the cell entered for every move, diagonals included
(so diagonals cost 1 and its lengths are Chebyshev, not octile), allows corner cutting
(a diagonal past a blocked corner), uses the L-infinity heuristic, keeps no closed set
and breaks ties as `std::priority_queue` does; its Python wrapper checks `weights.min()`
and copies the weights on every call, which is part of what a caller pays in-process
and so of its time here. Only our lengths are checked (`exact`: within
`MATCH_TOLERANCE` of `optimal_length`). Without pyastar2d, its fields are None and
`note` says why.

    from pathlib import Path
    from pathfollow.experiments.bench.astar_speed import astar_speed, astar_speed_markdown
    row = astar_speed(Path("../shared/movingai"))
    print(astar_speed_markdown(row))

The row: `problems`, `exact`, `maps`, `repeats`, `ours_s`, `pyastar2d_s`, `ratio`,
`pyastar2d_version` (the last three None without pyastar2d) and `note` (None, or why
pyastar2d was not timed). Times are seconds for all problems together.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from pathfollow.base.errors import InputError
from pathfollow.io.movingai import GridMap, Problem, load_map, load_scen, solve_problems

REPEATS = 5  # timed passes over all problems; the medians are reported


def _problem_sets(movingai_dir: Path) -> list[tuple[GridMap, list[Problem]]]:
    """(map, problems) for every .scen file of the directory, in name order."""
    scens = sorted(movingai_dir.glob("*.scen"))
    if not scens:
        raise InputError.single(str(movingai_dir), "<dir>", "no .scen files")
    maps: dict[str, GridMap] = {}
    sets = []
    for scen in scens:
        problems = load_scen(scen)
        if not problems:
            continue
        name = Path(problems[0].map_name).name
        if name not in maps:
            maps[name] = load_map(movingai_dir / name)
        sets.append((maps[name], problems))
    return sets


def _pyastar2d() -> tuple[Callable[..., Any] | None, str | None, str | None]:
    """(astar_path, version, None), or (None, None, why not) when it is not installed."""
    try:
        from pyastar2d import astar_path
    except ImportError as exc:
        return None, None, f"pyastar2d not installed (pip install 'pathfollow[compare]'): {exc}"
    try:
        version: str | None = metadata.version("pyastar2d")
    except metadata.PackageNotFoundError:
        version = None
    return astar_path, version, None


def astar_speed(movingai_dir: Path, repeats: int = REPEATS) -> dict[str, Any]:
    """Our grid A* and pyastar2d on every problem of `movingai_dir` (module docstring)."""
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    sets = _problem_sets(Path(movingai_dir))
    astar_path, version, note = _pyastar2d()
    baseline = [
        (
            np.where(grid_map.free, 1.0, np.inf).astype(np.float32),
            [((p.start[1], p.start[0]), (p.goal[1], p.goal[0])) for p in problems],
        )
        for grid_map, problems in sets
    ]

    def ours() -> tuple[float, int]:
        t0 = time.perf_counter()
        checked = [solve_problems(grid_map, problems) for grid_map, problems in sets]
        elapsed = time.perf_counter() - t0
        return elapsed, sum(c.matched for batch in checked for c in batch)

    def theirs() -> float:
        assert astar_path is not None
        t0 = time.perf_counter()
        for weights, pairs in baseline:
            for start, goal in pairs:  # (row, column) = (y, x)
                astar_path(weights, start, goal, allow_diagonal=True)
        return time.perf_counter() - t0

    _, exact = ours()  # warm-up: loads (or compiles) the numba kernels
    if astar_path is not None:
        theirs()
    ours_times, their_times = [], []
    for _ in range(repeats):
        elapsed, exact = ours()
        ours_times.append(elapsed)
        if astar_path is not None:
            their_times.append(theirs())
    ours_s = statistics.median(ours_times)
    their_s = statistics.median(their_times) if their_times else None
    return {
        "problems": sum(len(problems) for _, problems in sets),
        "exact": exact,
        "maps": len({grid_map.name for grid_map, _ in sets}),
        "repeats": repeats,
        "ours_s": ours_s,
        "pyastar2d_s": their_s,
        "ratio": ours_s / their_s if their_s else None,
        "pyastar2d_version": version,
        "note": note,
    }


def astar_speed_markdown(row: dict[str, Any]) -> str:
    """`row` (from `astar_speed`) as a small Markdown table, and its note if any."""

    def ms(seconds: float | None) -> str:
        return "n/a" if seconds is None else f"{seconds * 1e3:.1f} ms"

    ratio = "n/a" if row["ratio"] is None else f"{row['ratio']:.2f}x"
    baseline = "pyastar2d" + (f" {row['pyastar2d_version']}" if row["pyastar2d_version"] else "")
    lines = [
        f"| problems | exact (ours) | ours | {baseline} | ours / pyastar2d |",
        "|---|---|---|---|---|",
        f"| {row['problems']} | {row['exact']} | {ms(row['ours_s'])} "
        f"| {ms(row['pyastar2d_s'])} | {ratio} |",
        "",
        f"Medians of {row['repeats']} passes over {row['problems']} problems on "
        f"{row['maps']} maps, in process, loading excluded.",
    ]
    if row["note"]:
        lines += ["", f"Note: {row['note']}"]
    return "\n".join(lines) + "\n"
