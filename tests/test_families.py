"""Generated level families: every world is loader-valid, solvable for the follower's
radius, pinch-free and a function of (family, seed, difficulty); gates really shut the
route that is open at the start."""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from pathlib import Path

import pytest

from pathfollow.base.geometry import Capsule
from pathfollow.cli.main import main
from pathfollow.experiments.families import (
    DIFFICULTIES,
    FAMILIES,
    gate_pinch_points,
    generate,
    reachable,
)
from pathfollow.experiments.lower_bound import shortest_path
from pathfollow.experiments.worlds import resolve_world
from pathfollow.model.scenario import PolylineWall, ScenarioError, load_scenario, parse_scenario
from pathfollow.model.toml_text import to_toml
from pathfollow.nav.navfield import NavigationField
from pathfollow.sim.pinch import pinch_points

SEEDS = range(50)


@pytest.mark.parametrize("family", list(FAMILIES))
def test_every_world_is_legal_solvable_and_pinch_free(family: str) -> None:
    for difficulty in DIFFICULTIES:
        for seed in SEEDS:
            made = generate(family, seed, difficulty)
            where = f"{family} d{difficulty} seed {seed}"
            text = to_toml(made.raw)
            again = parse_scenario(tomllib.loads(text), made.scenario.source)
            assert again == made.scenario, where  # the written file is the same world
            check = gate_pinch_points if family == "gates" else pinch_points
            kwargs = {} if family == "gates" else {"exact": False}
            assert check(made.scenario, **kwargs) == [], where
            if seed < 2:  # solvable, by the lower bound's own search (0.1-unit grid)
                static = dataclasses.replace(
                    made.scenario,
                    player=dataclasses.replace(
                        made.scenario.player,
                        position=(made.scenario.player.path or [made.scenario.player.position])[-1],
                        path=(),
                    ),
                )
                assert shortest_path(static) is not None, where
    assert generate(family, 7, 2).raw == generate(family, 7, 2).raw
    assert generate(family, 7, 2).raw != generate(family, 8, 2).raw


def test_difficulty_turns_the_knob() -> None:
    def size(family: str, d: int) -> float:
        s = generate(family, 3, d).scenario
        return len(s.wall_pieces()) + 3 * len(s.obstacles) + len(s.player.path)

    for family in FAMILIES:
        assert size(family, 3) >= size(family, 1), family
    assert sum(size(f, 3) > size(f, 1) for f in FAMILIES) >= 6


def _route_at_start(scenario):  # type: ignore[no-untyped-def]
    """The follower's shortest route with every obstacle frozen where it is at t = 0."""
    frozen = tuple(
        PolylineWall((ob.start, ob.start), 2.0 * ob.shape.bounding_radius)
        for ob in scenario.obstacles
    )
    static = dataclasses.replace(scenario, obstacles=(), walls=scenario.walls + frozen)
    f = scenario.followers[0]
    nav = NavigationField(static.level, clearance=f.radius, cell=0.25)
    nav.to(scenario.player.position)
    return [nav.centre(c) for c in nav.descend(f.position, nav.nx * nav.ny)]


@pytest.mark.parametrize("seed", range(10))
def test_gates_shut_the_route_that_is_open_at_the_start(seed: int) -> None:
    scenario = generate("gates", seed, 2).scenario
    route = _route_at_start(scenario)
    radius = scenario.followers[0].radius
    blockers = []
    for ob in scenario.obstacles:
        script = ob.script()
        shut_at = script.length / ob.speed  # s: the gate reaches its door
        disc = Capsule(script.position(shut_at), script.position(shut_at), ob.shape.radius)
        blocked = any(disc.distance_to_segment(p, p) < radius for p in route)
        open_at_start = all(
            Capsule(ob.start, ob.start, ob.shape.radius).distance_to_segment(p, p) >= radius
            for p in route
        )
        blockers.append(blocked and open_at_start and 0.5 < shut_at < 10.0)
    assert any(blockers), "no gate shuts the route that was open at t = 0"
    # ... and another route stays open with every gate shut
    shut = tuple(
        PolylineWall((ob.path[-1], ob.path[-1]), 2.0 * ob.shape.radius) for ob in scenario.obstacles
    )
    assert reachable(scenario, shut)


def test_generate_writes_a_loadable_file(tmp_path: Path) -> None:
    out = tmp_path / "maze.toml"
    assert main(["generate", "maze", "--seed", "4", "--difficulty", "3", "-o", str(out)]) == 0
    assert load_scenario(out).walls == generate("maze", 4, 3).scenario.walls
    assert main(["generate", "mazes", "-o", str(out)]) == 2
    assert main(["generate", "maze", "--difficulty", "4", "-o", str(out)]) == 2
    with pytest.raises(ScenarioError, match="not a level family"):
        generate("nope", 0)
    assert math.isfinite(load_scenario(out).time_limit)


def test_a_generated_family_is_a_bench_scenario(tmp_path: Path) -> None:
    """`gen:FAMILY:D` in a bench: the seed picks the world, so paired seeds are paired
    worlds; the generator's code is the fingerprint a resume checks."""
    from pathfollow.experiments import bench

    spec = "gen:gates:2"
    world = resolve_world(spec, (), 3)
    assert world.walls == generate("gates", 3, 2).scenario.walls
    assert resolve_world(spec, (), 4).walls != world.walls
    jobs = bench.plan([spec], ["pf", "astar"], [70], 2, 3, "ideal")
    summary = bench.run_bench(jobs, tmp_path, workers=1)
    assert {g["scenario"] for g in summary} == {"gates-d2"} and all(g["runs"] == 2 for g in summary)
    rows = bench.read_results(tmp_path / "results.csv")
    assert sorted({r["seed"] for r in rows}) == [3, 4]
    assert all(r["lower_bound"] is not None and r["lower_bound"] > 0 for r in rows)
    pairs = json.loads((tmp_path / "paired.json").read_text())
    assert [(p["against"], p["n"]) for p in pairs] == [("astar", 2)]
    assert bench.suite_specs("standard")[0] == "gen:clutter:1"
    assert len(bench.suite_specs("standard")) == 24
    with pytest.raises(ScenarioError, match="unknown suite"):
        bench.suite_specs("nope")
    with pytest.raises(ScenarioError, match="not a level family"):
        bench.expand("gen:nope:2")
    assert main(["bench", "--suite", "standard", "--scenarios", "moving", "--out",
                 str(tmp_path / "x")]) == 2  # fmt: skip


def test_difficulty_metrics_rank_open_worlds_below_mazes() -> None:
    from pathfollow.experiments.difficulty import METRICS, difficulty, spearman

    open_field = difficulty(generate("crowds", 0, 1).scenario)
    maze = difficulty(generate("maze", 0, 3).scenario)
    sweepers = difficulty(generate("sweepers", 0, 3).scenario)
    assert set(open_field) == set(METRICS)
    assert open_field["difficulty_tortuosity"] == pytest.approx(1.0, abs=0.02)
    assert maze["difficulty_tortuosity"] > 1.5
    assert maze["difficulty_visibility"] < open_field["difficulty_visibility"]
    assert maze["difficulty_characteristic"] < open_field["difficulty_characteristic"]
    assert maze["difficulty_survivability"] == 1.0 > sweepers["difficulty_survivability"]
    assert spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert spearman([1, 1, 2, 3], [1, 2, 3, 4]) == pytest.approx(0.9487, abs=1e-4)
    assert spearman([1, 1, 1], [1, 2, 3]) is None


def test_results_carry_difficulty_and_its_correlations(tmp_path: Path) -> None:
    from pathfollow.experiments import bench
    from pathfollow.experiments.difficulty import METRICS, difficulty

    jobs = bench.plan(["gen:maze:1"], ["direct", "astar"], [0], 3, 0, "ideal")
    bench.run_bench(jobs, tmp_path, workers=1)
    rows = bench.read_results(tmp_path / "results.csv")
    first = next(r for r in rows if r["seed"] == 1)
    assert {k: first[k] for k in METRICS} == difficulty(generate("maze", 1, 1).scenario)
    table = json.loads((tmp_path / "difficulty.json").read_text())
    assert {(c["controller"], c["outcome"]) for c in table} >= {("astar", "time_lb_ratio")}
    assert all(c["n"] <= 3 for c in table)
    assert (
        "Spearman correlation of difficulty with reached" in (tmp_path / "summary.md").read_text()
    )


def test_a_bad_family_or_difficulty_is_named_as_its_caller_gave_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The CLI names its flag, a bench its `gen:` spec, a Python caller the argument;
    none names a flag it was not given."""
    out = tmp_path / "w.toml"
    assert main(["generate", "maze", "--difficulty", "7", "-o", str(out)]) == 2
    assert capsys.readouterr().err == "pathfollow: --difficulty 7: must be 1, 2 or 3\n"
    assert main(["generate", "mazes", "-o", str(out)]) == 2
    assert capsys.readouterr().err.startswith(
        "pathfollow: family mazes: not a level family (valid: clutter, rooms, maze,"
    )
    assert not out.exists()
    bench_out = tmp_path / "bench"
    assert main(["bench", "--scenarios", "gen:maze:9", "--out", str(bench_out)]) == 2
    assert capsys.readouterr().err == "gen:maze:9: difficulty 9: must be 1, 2 or 3\n"
    assert main(["bench", "--scenarios", "gen:nope:1", "--out", str(bench_out)]) == 2
    assert capsys.readouterr().err.startswith("gen:nope:1: family nope: not a level family")
    assert not bench_out.exists()
    with pytest.raises(ScenarioError) as info:
        generate("maze", 0, 7)
    assert str(info.value) == "pathfollow: difficulty 7: must be 1, 2 or 3"
    for bad in (0, 4, True, 2.0, "2"):
        with pytest.raises(ScenarioError, match="must be 1, 2 or 3"):
            generate("maze", 0, bad)  # type: ignore[arg-type]
