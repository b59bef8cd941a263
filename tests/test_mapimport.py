"""MovingAI maps as worlds: exact wall cover, y flip, valid files, and the controllers
on a sample of real benchmark problems (success and time against the optimal length)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from test_movingai import MOVINGAI, PAIRS, cli, needs_data, write_map

from pathfollow.episode.runner import run_episode
from pathfollow.io.mapimport import import_map, merged_rectangles
from pathfollow.io.movingai import load_map, load_scen
from pathfollow.model.scenario import load_scenario


def cover(rects: list[tuple[int, int, int, int]], shape: tuple[int, int]) -> np.ndarray:
    counts = np.zeros(shape, dtype=int)
    for x0, y0, x1, y1 in rects:
        counts[y0:y1, x0:x1] += 1
    return counts


@pytest.mark.parametrize("seed", range(5))
def test_rectangles_cover_blocked_cells_exactly_once(seed: int) -> None:
    blocked = np.random.default_rng(seed).random((23, 31)) < 0.35
    counts = cover(merged_rectangles(blocked), blocked.shape)
    assert np.array_equal(counts, blocked.astype(int))


@needs_data
@pytest.mark.parametrize("map_name", [p[0] for p in PAIRS])
def test_real_maps_merge_into_few_walls(map_name: str) -> None:
    grid_map = load_map(MOVINGAI / map_name)
    blocked = ~grid_map.free
    rects = merged_rectangles(blocked)
    assert np.array_equal(cover(rects, blocked.shape), blocked.astype(int))
    # Scattered single cells (random-*) barely merge; structured maps merge well.
    limit = 0.9 if map_name.startswith("random") else 0.5
    assert len(rects) <= limit * max(1, int(blocked.sum()))


def test_top_row_is_at_the_top(tmp_path: Path) -> None:
    path = write_map(tmp_path, ["@...", "....", "...."])
    scenario, _ = import_map(path)
    (wall,) = scenario.walls
    assert wall.center == (0.5, 2.5)  # type: ignore[union-attr]
    assert scenario.size == (4.0, 3.0)


def test_cli_import_writes_a_valid_scenario(tmp_path: Path) -> None:
    path = write_map(tmp_path, ["....@...", "..@.@...", "..@....."])
    scen = tmp_path / "t.scen"
    scen.write_text("version 1\n0\tt.map\t8\t3\t0\t2\t7\t0\t9.41421356\n")
    out = tmp_path / "t.toml"
    proc = cli(
        "import-map", str(path), "--scen", str(scen), "--index", "0", "--cell", "2", "-o", str(out)
    )
    assert proc.returncode == 0, proc.stderr
    written = load_scenario(out)
    memory, _ = import_map(path, scen, 0, cell=2.0)
    assert written.walls == memory.walls and written.size == (16.0, 6.0)
    assert written.followers[0].position == (1.0, 1.0)  # map (0, 2): bottom-left cell
    assert written.player.position == (15.0, 5.0)  # map (7, 0): top-right cell
    bad = cli("import-map", str(path), "--scen", str(scen), "--index", "3", "-o", str(out))
    assert bad.returncode == 2 and "out of range" in bad.stderr


@needs_data
def test_run_a_map_problem_from_the_cli() -> None:
    proc = cli(
        "run",
        str(MOVINGAI / "arena.map"),
        "--scen",
        str(MOVINGAI / "arena.map.scen"),
        "--index",
        "100",
        "--controller",
        "astar",
        "--json",
    )
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert result["reached"] and not result["tunnelled"]


@needs_data
@pytest.mark.parametrize(("map_name", "scen_name", "count"), PAIRS, ids=[p[0] for p in PAIRS])
def test_controllers_on_sampled_problems(map_name: str, scen_name: str, count: int) -> None:
    """Three problems per map (first, middle, last bucket). pf and astar reach all of them
    within 1.1x optimal_length * cell / max_speed (our paths are any-angle, so usually
    below it); dpc is reported and must reach at least two of three."""
    problems = load_scen(MOVINGAI / scen_name)
    sample = [0, len(problems) // 2, len(problems) - 1]
    for name in ("pf", "astar", "dpc"):
        reached, ratios = 0, []
        for i in sample:
            scenario, _ = import_map(MOVINGAI / map_name, MOVINGAI / scen_name, i)
            result, _ = run_episode(scenario, name, 0)
            bound = problems[i].optimal_length * 1.0 / scenario.followers[0].max_speed
            if result.reached and not result.tunnelled:
                reached += 1
                if bound > 0:
                    ratios.append((result.time_to_target or 0.0) / bound)
        print(f"{map_name} {name}: reached {reached}/3, time / optimal {ratios}")
        if name == "dpc":
            assert reached >= 2
        else:
            assert reached == 3 and all(r <= 1.1 for r in ratios), (name, ratios)
