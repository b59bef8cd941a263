"""Start-up time of the short commands against a bare interpreter.

Each row times one command as a fresh subprocess (`sys.executable -m pathfollow ...`,
the console script's own code path) against a baseline subprocess (`sys.executable -c
...`) and compares the medians:

| command | baseline | target ratio |
|---|---|---|
| `pathfollow list` | `python -c pass` | 3.0 |
| `pathfollow run moving --json` (a ~7 s simulated episode) | `python -c "import numba"` | 1.5 |
| `pathfollow path MAP SX SY GX GY` | `python -c "import numba"` | 1.3 |

Warm caches on purpose: one warm-up run of each command and each baseline first (it
also compiles any numba kernel whose cache is stale), then `repeats` rounds of command
and baseline alternately, so load from other work on the machine falls on both sides
alike. Wall time (`time.perf_counter`) around `subprocess.run`, output discarded; a
command that exits non-zero raises, since its time would mean nothing.

The `path` row runs on a map written here, not on a MovingAI download, so it always
runs: `path_map_text()`, 49 x 49 cells like the benchmark's arena.map, where three
walls with alternating gaps make the shortest path wind across the whole map (155
cells, length 166.43; A* expands 1604 of the 2260 free cells), a harder single problem
than arena.map's longest listed one (205 cells expanded).
Pass `movingai_dir` to time arena.map's longest listed problem instead (its .scen
file's last line: (1, 7) to (47, 46)).

`numba_floor_row` times what any command that calls one compiled kernel cannot get
under: `import numba` plus the first call of one cached kernel (numba's CPU target is
initialised by that first call, whatever the kernel). It has no target; it says how
far `run` is from its target for reasons outside this project's code.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

DEFAULT_REPEATS = 7
NUMBA_BASELINE = ("python -c 'import numba'", "import numba")
ARENA_PROBLEM = ("1", "7", "47", "46")  # arena.map.scen's last line: (1, 7) to (47, 46)

# 49 x 49: open, with walls on rows 12, 24 and 36 leaving a 2-cell gap at alternating
# ends; the problem runs from the top-left corner to the bottom-right one.
PATH_SIZE = 49
PATH_PROBLEM = ("1", "1", "47", "47")
WALL_ROWS = {12: "right", 24: "left", 36: "right"}
FLOOR_CODE = (
    "import numba; from pathfollow.nav.box_distance import box_distance; "
    "box_distance(0.0, 0.0, 1.0, 0.0, 0.5, 0.5)"
)


def path_map_text() -> str:
    """The `path` row's map, in the MovingAI format (pathfollow.io.movingai)."""
    rows = []
    for y in range(PATH_SIZE):
        gap = WALL_ROWS.get(y)
        if gap is None:
            rows.append("." * PATH_SIZE)
        elif gap == "right":
            rows.append("@" * (PATH_SIZE - 2) + "..")
        else:
            rows.append(".." + "@" * (PATH_SIZE - 2))
    header = f"type octile\nheight {PATH_SIZE}\nwidth {PATH_SIZE}\nmap\n"
    return header + "\n".join(rows) + "\n"


def _time_once(argv: Sequence[str]) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(
            f"{' '.join(argv)} exited {proc.returncode}: {proc.stderr.strip()[-500:]}"
        )
    return elapsed


def _row(
    label: str,
    argv: Sequence[str],
    baseline: str,
    baseline_argv: Sequence[str],
    target: float | None,
    repeats: int,
) -> dict[str, Any]:
    """Median wall time of `argv` and of `baseline_argv`, interleaved after a warm-up."""
    _time_once(argv)
    _time_once(baseline_argv)
    times: list[float] = []
    base_times: list[float] = []
    for _ in range(repeats):
        times.append(_time_once(argv))
        base_times.append(_time_once(baseline_argv))
    median, base = statistics.median(times), statistics.median(base_times)
    ratio = median / base
    return {
        "command": label,
        "baseline": baseline,
        "median_s": median,
        "baseline_s": base,
        "ratio": ratio,
        "target": target,
        "met": None if target is None else ratio <= target,
        "repeats": repeats,
    }


def startup_times(
    repeats: int = DEFAULT_REPEATS, movingai_dir: Path | None = None
) -> list[dict[str, Any]]:
    """One row per short command: medians of `repeats` runs of it and of its baseline,
    their ratio, the target and whether it is met (module docstring)."""
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    py = sys.executable
    pf = [py, "-m", "pathfollow"]
    numba_label, numba_code = NUMBA_BASELINE
    numba_argv = [py, "-c", numba_code]
    rows = [
        _row("pathfollow list", [*pf, "list"], "python -c pass", [py, "-c", "pass"], 3.0, repeats),
        _row(
            "pathfollow run moving --json",
            [*pf, "run", "moving", "--json"],
            numba_label,
            numba_argv,
            1.5,
            repeats,
        ),
    ]
    with tempfile.TemporaryDirectory(prefix="pathfollow-startup-") as tmp:
        if movingai_dir is not None:
            map_path, problem = Path(movingai_dir) / "arena.map", ARENA_PROBLEM
            label = f"pathfollow path arena.map {' '.join(problem)}"
        else:
            map_path, problem = Path(tmp) / "winding.map", PATH_PROBLEM
            map_path.write_text(path_map_text(), encoding="utf-8")
            label = f"pathfollow path winding.map {' '.join(problem)}"
        argv = [*pf, "path", str(map_path), *problem]
        rows.append(_row(label, argv, numba_label, numba_argv, 1.3, repeats))
    return rows


def numba_floor_row(repeats: int = DEFAULT_REPEATS) -> dict[str, Any]:
    """`import numba` plus one cached kernel's first call against `import numba` alone:
    the least any command calling a compiled kernel pays (no target)."""
    py = sys.executable
    numba_label, numba_code = NUMBA_BASELINE
    return _row(
        "python -c 'import numba; <one cached kernel>'",
        [py, "-c", FLOOR_CODE],
        numba_label,
        [py, "-c", numba_code],
        None,
        repeats,
    )


def startup_markdown(rows: list[dict[str, Any]]) -> str:
    """The rows as a Markdown table (seconds to 3 decimals, ratios to 2)."""
    lines = [
        "| command | median s | baseline | baseline s | ratio | target | met |",
        "|---|---:|---|---:|---:|---:|---|",
    ]
    for r in rows:
        target = "-" if r["target"] is None else f"{r['target']:.1f}x"
        met = "-" if r["met"] is None else ("yes" if r["met"] else "no")
        lines.append(
            f"| `{r['command']}` | {r['median_s']:.3f} | `{r['baseline']}` | "
            f"{r['baseline_s']:.3f} | {r['ratio']:.2f}x | {target} | {met} |"
        )
    repeats = {r["repeats"] for r in rows}
    lines.append("")
    lines.append(
        f"Medians of {', '.join(str(n) for n in sorted(repeats))} runs each after a warm-up, "
        "command and baseline interleaved (pathfollow.experiments.bench.startup)."
    )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # python -m pathfollow.experiments.bench.startup [MOVINGAI_DIR]
    found = [Path(a) for a in sys.argv[1:]]
    measured = startup_times(movingai_dir=found[0] if found else None)
    measured.append(numba_floor_row())
    sys.stdout.write(startup_markdown(measured))
