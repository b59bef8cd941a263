"""Worlds that vary with the seed (format v1.3 `[vary]`): each seed its own legal world,
the same seed the same world, illegal draws redrawn and counted, and a drawn world
written out as a plain scenario file that loads back to it."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest

from pathfollow.base.motion import ScriptedPath
from pathfollow.cli.main import main
from pathfollow.episode.runner import Episode, run_episode
from pathfollow.model.scenario import ScenarioError, load_scenario, parse_scenario
from pathfollow.model.vary import draw

from helpers import scenario_from


def test_two_seeds_two_worlds_one_seed_one_world() -> None:
    moving = load_scenario("moving")
    a, b, c = (draw(moving, seed).scenario for seed in (4, 4, 5))
    assert a == b and a != c
    assert a.vary is None and a.walls == moving.walls
    for drawn in (a, c):
        assert math.dist(drawn.followers[0].position, moving.followers[0].position) <= 1.0
        assert math.dist(drawn.player.position, moving.player.position) <= 1.0
        assert all(ob.start_offset > 0.0 for ob in drawn.obstacles)  # phases drawn
    assert [ob.start_offset for ob in a.obstacles] != [ob.start_offset for ob in c.obstacles]
    # the episode runs the drawn world
    ep = Episode.start(moving, "direct", 4)
    assert ep.scenario == a and ep.world.follower_pose(0)[0] == a.followers[0].position


def test_seeds_now_change_the_outcome_of_seed_blind_controllers() -> None:
    """astar ignores the boids, so before [vary] every seed was the same run."""
    moving = load_scenario("moving")
    times = {run_episode(moving, "astar", seed)[0].time_to_target for seed in range(4)}
    assert len(times) > 1, times


def test_an_illegal_draw_is_redrawn_and_counted() -> None:
    raw: dict[str, Any] = {
        "scenario": {"name": "v", "size": [20.0, 20.0]},
        "player": {"position": [18.0, 18.0]},
        "follower": {"position": [3.0, 3.0]},
        "walls": [{"box": {"center": [3.0, 5.2], "size": [6.0, 2.0]}}],
        "vary": {"follower_start": 2.5},  # the disc reaches well into the wall
    }
    scenario = parse_scenario(raw, "v.toml")
    drawn = [draw(scenario, seed) for seed in range(30)]
    assert any(d.redraws > 0 for d in drawn)
    for d in drawn:  # every world kept is legal: outside the wall, inside the world
        (x, y), r = d.scenario.followers[0].position, d.scenario.followers[0].radius
        assert not (-r < x < 6.0 + r and 4.2 - r < y < 6.2 + r) and r <= x and r <= y
    result, _ = run_episode(scenario, "direct", next(i for i, d in enumerate(drawn) if d.redraws))
    assert result.vary_redraws > 0
    raw["vary"]["follower_start"] = 0.0
    raw["follower"]["position"] = [3.0, 3.0]
    raw["walls"][0]["box"]["center"] = [3.0, 3.6]  # now no draw can be legal
    raw["vary"]["player_start"] = 1.0
    with pytest.raises(ScenarioError, match=r"follower\.position"):
        parse_scenario(raw, "v.toml")  # the file itself is judged first


def test_an_impossible_vary_table_is_the_users_error() -> None:
    raw = tomllib.loads(Path("scenarios/complex.toml").read_text())
    raw["vary"] = {"follower_start": 1000.0}  # nearly every draw is outside the world
    with pytest.raises(ScenarioError) as info:
        draw(parse_scenario(raw, "c.toml"), 0)
    (problem,) = info.value.problems
    assert problem.key == "vary" and "no legal world in 100 draws" in problem.reason
    assert main(["check", "--seed", "0", "complex", "--print"]) == 0  # the bundled one is fine


@pytest.mark.parametrize(
    ("table", "key", "fragment"),
    [
        ("obstacle_speed = [1.2, 0.8]", "vary.obstacle_speed", "low <= high"),
        ("obstacle_speed = [0.0, 1.0]", "vary.obstacle_speed", "> 0"),
        ("player_delay = [-1.0, 1.0]", "vary.player_delay", ">= 0"),
        ("follower_start = -1.0", "vary.follower_start", ">= 0"),
        ("obstacle_phase = 1", "vary.obstacle_phase", "true or false"),
        ("obstacle_phases = true", "vary.obstacle_phases", "unknown key"),
    ],
)
def test_vary_is_validated_like_the_rest(table: str, key: str, fragment: str) -> None:
    text = Path("scenarios/complex.toml").read_text().split("[vary]")[0]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(tomllib.loads(text + "[vary]\n" + table + "\n"), "c.toml")
    problems = {p.key: p.reason for p in info.value.problems}
    assert key in problems and fragment in problems[key], problems


def test_keys_that_do_not_apply_do_nothing() -> None:
    complex_ = load_scenario("complex")  # no obstacles, a standing player
    raw = tomllib.loads(Path("scenarios/complex.toml").read_text())
    raw["vary"] = {"obstacle_phase": True, "obstacle_speed": [0.5, 2.0]}
    scenario = parse_scenario(raw, "c.toml")
    assert draw(scenario, 3).scenario.followers == complex_.followers


def test_check_prints_the_drawn_world_as_a_plain_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    raw = tomllib.loads(Path("scenarios/moving.toml").read_text())
    raw["vary"]["obstacle_speed"] = [0.8, 1.2]
    raw["vary"]["player_delay"] = [0.0, 2.0]
    raw["player"]["path"] = [[32.0, 20.0], [20.0, 20.0]]
    from pathfollow.model.toml_text import to_toml

    source = tmp_path / "family.toml"
    source.write_text(to_toml(raw))
    assert main(["check", str(source), "--seed", "7", "--print"]) == 0
    plain = tmp_path / "seed7.toml"
    plain.write_text(capsys.readouterr().out)
    written, family = load_scenario(plain), load_scenario(source)
    assert written.vary is None
    drawn = draw(family, 7).scenario
    assert dataclasses.replace(written, source=drawn.source) == drawn
    assert 0.0 < drawn.player.delay <= 2.0
    speeds = [
        ob.speed / base.speed for ob, base in zip(drawn.obstacles, family.obstacles, strict=True)
    ]
    assert all(0.8 <= k <= 1.2 for k in speeds) and len(set(speeds)) > 1
    # the plain file runs the same episode as the family at that seed
    _, rec_a = run_episode(family, "pf", 7, record_trace=True)
    _, rec_b = run_episode(written, "pf", 7, record_trace=True)
    assert rec_a.rows == rec_b.rows


def test_scripts_start_along_the_path_and_wait_before_walking() -> None:
    back_and_forth = ScriptedPath([(0.0, 0.0), (10.0, 0.0)], 2.0, "bounce", start=13.0)
    assert back_and_forth.position(0.0) == (7.0, 0.0)  # 10 out, 3 back
    assert back_and_forth.velocity(0.0) == (-2.0, 0.0)
    walker = ScriptedPath([(0.0, 0.0), (10.0, 0.0)], 2.0, "once", delay=1.5)
    assert walker.position(1.0) == (0.0, 0.0) and walker.velocity(1.0) == (0.0, 0.0)
    assert walker.position(2.5) == (2.0, 0.0)
    scenario = scenario_from(
        player={"position": [35.0, 35.0], "path": [[35.0, 20.0], [30.0, 20.0]], "delay": 1.0},
        obstacles=[
            {"circle": {"radius": 1.0}, "path": [[20.0, 5.0], [20.0, 15.0]], "speed": 2.0,
             "start_offset": 4.0}
        ],
    )  # fmt: skip
    ep = Episode.start(scenario, "direct", 0)
    assert ep.world.obstacle_positions() == [(20.0, 9.0)]
    for _ in range(30):  # half a second: the player still waits
        ep.step()
    assert ep.world.player_position == (35.0, 35.0)
    for _ in range(60):
        ep.step()
    assert ep.world.player_position[1] < 35.0
