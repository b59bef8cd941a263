"""Short commands start fast: what each imports, and the pure-Python search.

No wall-clock assertions: start-up time is measured by
pathfollow.experiments.bench.startup. What is tested is why it is short, which can
fail on any machine: the modules a command loads (a subprocess runs the command as the
console script does and reports the heavy packages in `sys.modules`), and that the
`path` command's pure-Python search gives the compiled search's cells and length.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pathfollow.cli.main import main
from pathfollow.experiments.bench.startup import path_map_text, startup_markdown
from pathfollow.io.movingai import load_map, load_scen
from pathfollow.nav import octile_search
from pathfollow.nav.navgrid import Grid

ROOT = Path(__file__).resolve().parent.parent
MOVINGAI = Path(os.environ.get("PATHFOLLOW_MOVINGAI", ROOT.parent / "shared" / "movingai"))
HEAVY = ("matplotlib", "pygame", "PIL", "numba", "pymunk", "numpy", "scipy")

# Run the CLI as `python -m pathfollow` does, then print what it imported.
PROBE = """
import json, runpy, sys
sys.argv = ["pathfollow", *sys.argv[1:]]
try:
    runpy.run_module("pathfollow", run_name="__main__")
except SystemExit as exc:
    code = exc.code
else:
    code = 0
packages = sorted({m.split(".")[0] for m in sys.modules})
controllers = sorted(
    m.rsplit(".", 1)[1] for m in sys.modules if m.startswith("pathfollow.agents.controllers.")
)
print(json.dumps({"code": code, "packages": packages, "controllers": controllers}), file=sys.stderr)
"""


def imported(*args: str) -> dict[str, Any]:
    """Exit code, heavy packages and controller modules loaded by `pathfollow ARGS`."""
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    proc = subprocess.run(
        [sys.executable, "-c", PROBE, *args], capture_output=True, text=True, env=env, timeout=300
    )
    report: dict[str, Any] = json.loads(proc.stderr.strip().splitlines()[-1])
    assert report["code"] == 0, proc.stderr
    report["heavy"] = [p for p in report["packages"] if p in HEAVY]
    return report


def test_list_imports_no_numeric_or_simulation_package() -> None:
    assert imported("list")["heavy"] == []


def test_path_imports_numpy_only(tmp_path: Path) -> None:
    """One problem is searched in Python: no numba, no physics, no drawing."""
    map_path = tmp_path / "w.map"
    map_path.write_text(path_map_text())
    assert imported("path", str(map_path), "1", "1", "47", "47")["heavy"] == ["numpy"]


def test_run_json_loads_no_drawing_and_only_its_controller() -> None:
    report = imported("run", "moving", "--json")
    heavy = set(report["heavy"])
    assert heavy.isdisjoint({"matplotlib", "pygame", "PIL"}), heavy
    assert {"numba", "pymunk"} <= heavy  # the simulation itself, or the probe is broken
    assert report["controllers"] == [
        "avoidance",
        "base",
        "intercept",
        "potential",
        "recovery",
        "shuttle",
        "sight",
    ]


def random_problems(count: int, seed: int) -> list[tuple[np.ndarray, int, int]]:
    rng = np.random.default_rng(seed)
    out: list[tuple[np.ndarray, int, int]] = []
    while len(out) < count:
        h, w = (int(n) for n in rng.integers(1, 25, 2))
        free = rng.random((h, w)) > rng.uniform(0.0, 0.45)
        cells = np.flatnonzero(free.ravel())
        if cells.size:
            start, goal = (int(c) for c in rng.choice(cells, 2))
            out.append((free, start, goal))
    return out


def compiled(free: np.ndarray, start: int, goal: int) -> tuple[list[int], float]:
    grid = Grid(free)
    path = grid.astar(start, goal)
    return [int(c) for c in path], grid.path_length(path) if path.shape[0] else math.inf


def test_python_search_is_the_compiled_search_on_random_grids() -> None:
    """Same cells (so ties break alike) and the same float, not just a close one."""
    for free, start, goal in random_problems(400, seed=17):
        cells, length = compiled(free, start, goal)
        assert octile_search.astar_cells(free, start, goal, None) == cells
        ours = octile_search.shortest_length(free, start, goal, None)
        assert repr(ours) == repr(length), (free.shape, start, goal)


@pytest.mark.skipif(not MOVINGAI.is_dir(), reason=f"MovingAI files not found at {MOVINGAI}")
@pytest.mark.parametrize(
    ("map_name", "scen_name"),
    [("arena.map", "arena.map.scen"), ("den312d.map", "den312d.map.scen")],
)
def test_python_search_is_the_compiled_search_on_movingai(map_name: str, scen_name: str) -> None:
    grid_map = load_map(MOVINGAI / map_name)
    for p in load_scen(MOVINGAI / scen_name):
        start = p.start[1] * grid_map.width + p.start[0]
        goal = p.goal[1] * grid_map.width + p.goal[0]
        cells, length = compiled(grid_map.free, start, goal)
        assert octile_search.astar_cells(grid_map.free, start, goal, None) == cells, p.key
        assert octile_search.shortest_length(grid_map.free, start, goal) == length, p.key


def test_python_search_gives_up_past_its_budget() -> None:
    free = np.ones((30, 30), dtype=bool)
    free[:, 20] = False  # the goal is walled off: every reachable cell is expanded
    assert octile_search.astar_cells(free, 0, 29, max_expansions=100) is None
    assert octile_search.astar_cells(free, 0, 29, max_expansions=None) == []
    assert octile_search.shortest_length(free, 0, 29, max_expansions=100) is None


def test_path_falls_back_to_the_compiled_search(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Past the budget the command prints what the Python search would have printed."""
    map_path = tmp_path / "w.map"
    map_path.write_text(path_map_text())
    args = ["path", str(map_path), "1", "1", "47", "47"]
    assert main(args) == 0
    direct = capsys.readouterr().out
    budgeted = octile_search.shortest_length

    def tiny_budget(free: np.ndarray, start: int, goal: int) -> float | None:
        return budgeted(free, start, goal, max_expansions=10)

    monkeypatch.setattr(octile_search, "shortest_length", tiny_budget)
    assert main(args) == 0
    assert capsys.readouterr().out == direct == "166.42640687119285\n"


def test_startup_markdown_marks_targets() -> None:
    rows = [
        {
            "command": "pathfollow list",
            "baseline": "python -c pass",
            "median_s": 0.08,
            "baseline_s": 0.04,
            "ratio": 2.0,
            "target": 3.0,
            "met": True,
            "repeats": 7,
        },
        {
            "command": "floor",
            "baseline": "python -c 'import numba'",
            "median_s": 0.9,
            "baseline_s": 0.5,
            "ratio": 1.8,
            "target": None,
            "met": None,
            "repeats": 7,
        },
    ]
    text = startup_markdown(rows)
    assert "| `pathfollow list` | 0.080 | `python -c pass` | 0.040 | 2.00x | 3.0x | yes |" in text
    assert "| 1.80x | - | - |" in text


def test_the_compiled_search_is_the_python_search_compiled() -> None:
    """One definition: navgrid's kernels are octile_search's own code objects."""
    from pathfollow.nav import navgrid

    for name in ("octile", "moves_of", "before", "search", "trace", "path_length"):
        kernel = navgrid._compiled[name]
        assert kernel.py_func.__code__ is getattr(octile_search, name).__code__, name
