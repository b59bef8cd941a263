"""Grid A* against the MovingAI benchmark's optimal lengths, and the `path` command.

The benchmark files are read-only reference data outside the repository: found through
PATHFOLLOW_MOVINGAI, else ../shared/movingai/ beside the checkout (shared/movingai/README).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pathfollow.base.errors import InputError
from pathfollow.io.movingai import check_problems, load_map, load_scen

ROOT = Path(__file__).resolve().parent.parent
MOVINGAI = Path(os.environ.get("PATHFOLLOW_MOVINGAI", ROOT.parent / "shared" / "movingai"))
PAIRS = [
    ("arena.map", "arena.map.scen", 160),
    ("den312d.map", "den312d.map.scen", 320),
    ("maze-32-32-2.map", "maze-32-32-2-even-1.scen", 230),
    ("room-32-32-4.map", "room-32-32-4-even-1.scen", 130),
    ("random-32-32-10.map", "random-32-32-10-even-1.scen", 90),
    ("empty-8-8.map", "empty-8-8-even-1.scen", 32),
]
needs_data = pytest.mark.skipif(
    not MOVINGAI.is_dir(),
    reason=f"MovingAI files not found at {MOVINGAI} (set PATHFOLLOW_MOVINGAI)",
)


@needs_data
@pytest.mark.parametrize(("map_name", "scen_name", "count"), PAIRS, ids=[p[0] for p in PAIRS])
def test_every_problem_matches_the_optimal_length(
    map_name: str, scen_name: str, count: int
) -> None:
    grid_map = load_map(MOVINGAI / map_name)
    problems = load_scen(MOVINGAI / scen_name)
    assert len(problems) == count
    matched, total, worst = check_problems(grid_map, problems)
    assert (matched, total) == (count, count), f"worst relative error {worst:.3g}"
    assert worst <= 1e-5


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pathfollow", *args], capture_output=True, text=True, timeout=300
    )


def write_map(tmp_path: Path, rows: list[str]) -> Path:
    path = tmp_path / "t.map"
    path.write_text(
        f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows) + "\n"
    )
    return path


def test_path_prints_the_length_first(tmp_path: Path) -> None:
    path = write_map(tmp_path, ["....", ".@@.", "...."])
    proc = cli("path", str(path), "0", "0", "3", "2")
    assert proc.returncode == 0, proc.stderr
    assert float(proc.stdout.split()[0]) == 5.0  # round the @@: no diagonal past a corner


def test_no_corner_cutting(tmp_path: Path) -> None:
    """A diagonal move needs both orthogonal neighbours free (the MovingAI rule)."""
    ring = load_map(write_map(tmp_path, ["...", ".@.", "..."]))
    assert ring.shortest((0, 0), (2, 2)) == 4.0  # 1 + sqrt(2) + 1 if corners could be cut
    pinched = load_map(write_map(tmp_path, [".@.", "@..", "..."]))
    assert pinched.shortest((1, 1), (0, 0)) == math.inf  # only a corner-cutting diagonal


def test_unreachable_prints_inf(tmp_path: Path) -> None:
    path = write_map(tmp_path, ["..@..", "..@..", "..@.."])
    proc = cli("path", str(path), "0", "0", "4", "2")
    assert proc.returncode == 0 and proc.stdout.split()[0] == "inf"


@needs_data
def test_scen_summary() -> None:
    proc = cli(
        "path",
        str(MOVINGAI / "maze-32-32-2.map"),
        "--scen",
        str(MOVINGAI / "maze-32-32-2-even-1.scen"),
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("matched 230 / 230")


@pytest.mark.parametrize(
    ("rows", "cells", "fragment"),
    [
        (["...", "..."], ["0", "0", "9", "0"], "outside"),
        ([".@.", "..."], ["1", "0", "2", "1"], "blocked"),
        ([".@.", "..."], ["0", "0", "2"], "4 integers"),
    ],
)
def test_bad_cells_are_bad_input(
    tmp_path: Path, rows: list[str], cells: list[str], fragment: str
) -> None:
    proc = cli("path", str(write_map(tmp_path, rows)), *cells)
    assert proc.returncode == 2
    assert fragment in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    "text",
    [
        "type octile\nheight 2\nwidth 3\nmap\n...\n",  # a row missing
        "type octile\nheight 1\nwidth 3\nmap\n....\n",  # a row too long
        "type hex\nheight 1\nwidth 1\nmap\n.\n",
        "height 1\nwidth 1\n.\n",  # no map line
        "type octile\nheight x\nwidth 1\nmap\n.\n",
    ],
)
def test_bad_map_files(tmp_path: Path, text: str) -> None:
    path = tmp_path / "bad.map"
    path.write_text(text)
    with pytest.raises(InputError, match=r"bad\.map") as caught:
        load_map(path)
    (problem,) = caught.value.problems
    assert problem.file == str(path) and (problem.key == "header" or problem.key.startswith("line"))
    proc = cli("path", str(path), "0", "0", "0", "0")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.splitlines() == [str(problem)]


def test_bad_scen_files(tmp_path: Path) -> None:
    path = tmp_path / "bad.scen"
    path.write_text("version 1\n0\tt.map\t3\t1\t0\t0\t2\n")
    with pytest.raises(InputError, match="line 2"):
        load_scen(path)
    path.write_text("version 1\n0\tt.map\t3\t1\t0\t0\t2\t0\tnan\n")
    with pytest.raises(InputError, match="optimal length"):
        load_scen(path)
    path.write_text("hello\n")
    with pytest.raises(InputError, match="version"):
        load_scen(path)
    with pytest.raises(InputError, match="no such file"):
        load_scen(tmp_path / "missing.scen")


def write_scen(tmp_path: Path, rows: list[tuple[int, int, int, int, float]]) -> Path:
    """A .scen file for write_map's t.map (3 x 4 cells)."""
    path = tmp_path / "t.scen"
    lines = [
        f"0\tt.map\t4\t3\t{sx}\t{sy}\t{gx}\t{gy}\t{length!r}" for sx, sy, gx, gy, length in rows
    ]
    path.write_text("version 1\n" + "\n".join(lines) + "\n")
    return path


def test_scen_matched_exits_0(tmp_path: Path) -> None:
    path = write_map(tmp_path, ["....", ".@@.", "...."])
    scen = write_scen(tmp_path, [(0, 0, 3, 2, 5.0), (0, 0, 3, 0, 3.0)])
    proc = cli("path", str(path), "--scen", str(scen))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "matched 2 / 2, worst relative error 0\n" and proc.stderr == ""


def test_scen_mismatch_exits_1(tmp_path: Path) -> None:
    """A computed length that differs from the file's optimal length is a failure found
    (exit 1), not bad input; the summary line is printed as for a match."""
    path = write_map(tmp_path, ["....", ".@@.", "...."])
    scen = write_scen(tmp_path, [(0, 0, 3, 2, 5.0), (0, 0, 3, 0, 4.0)])  # the second is 3
    proc = cli("path", str(path), "--scen", str(scen))
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout == "matched 1 / 2, worst relative error 0.25\n"
    assert f"{scen}: line 3: ours 3.0, optimal 4.0" in proc.stderr
    assert "internal error" not in proc.stderr and "Traceback" not in proc.stderr


def test_scen_problem_off_the_map_names_its_line(tmp_path: Path) -> None:
    path = write_map(tmp_path, ["....", ".@@.", "...."])
    scen = write_scen(tmp_path, [(0, 0, 3, 2, 5.0), (1, 1, 3, 0, 3.0)])  # (1, 1) is blocked
    proc = cli("path", str(path), "--scen", str(scen))
    assert proc.returncode == 2
    assert proc.stderr == f"{scen}: line 3: start (1, 1) is a blocked cell\n"
