"""One resolve: every form of world reference gives the scenario its own loader gives,
commands take every form, and a bad reference is one line naming it (exit 2)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_movingai import write_map

from pathfollow.base.errors import InputError
from pathfollow.cli.main import main
from pathfollow.experiments.families import generate
from pathfollow.experiments.worlds import resolve_world
from pathfollow.io.mapimport import import_map
from pathfollow.model.scenario import load_scenario, parse_scenario


def test_every_reference_form_is_the_scenario_its_own_loader_gives(tmp_path: Path) -> None:
    assert resolve_world("moving", ["flock.count=3"]) == load_scenario("moving", ["flock.count=3"])
    assert resolve_world("gen:gates:2", (), 5) == generate("gates", 5, 2).scenario
    assert resolve_world("gen:gates:2", (), 5).walls != resolve_world("gen:gates:2", (), 6).walls
    with_set = resolve_world("gen:gates:2", ["flock.count=4"], 5)
    assert with_set.flock.count == 4 and with_set.walls == generate("gates", 5, 2).scenario.walls
    grid = write_map(tmp_path, ["....@...", "..@.@...", "..@....."])
    scen = tmp_path / "t.scen"
    scen.write_text("version 1\n0\tt.map\t8\t3\t0\t2\t7\t0\t9.41421356\n")
    _, raw = import_map(grid, scen, 0)
    expected = parse_scenario(raw, f"{grid}#{scen}#0")
    assert resolve_world(f"{grid}#{scen}#0") == expected
    assert resolve_world(grid, scen=scen, index=0) == parse_scenario(raw, str(grid))


@pytest.mark.parametrize(
    ("reference", "said"),
    [
        ("gen:nosuch:2", "gen:nosuch:2: family nosuch"),
        ("gen:gates", "gen:gates: expected gen:FAMILY:DIFFICULTY"),
        ("gen:gates:9", "gen:gates:9: difficulty 9"),
    ],
)
def test_a_bad_reference_is_named(reference: str, said: str) -> None:
    with pytest.raises(InputError) as caught:
        resolve_world(reference)
    assert str(caught.value).startswith(said)


def test_run_takes_a_generated_world_and_refuses_scen_for_a_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    args = ["run", "gen:clutter:1", "--seed", "3", "--time-limit", "0.2", "--json"]
    assert main(args) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["scenario"] == generate("clutter", 3, 1).scenario.name and result["seed"] == 3
    scen = tmp_path / "t.scen"
    scen.write_text("version 1\n")
    assert main(["run", "moving", "--scen", str(scen)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["moving: --scen and --index apply to a MovingAI .map, not a scenario file"]


def test_an_env_takes_any_world_reference() -> None:
    from pathfollow.envs.follow_env import FollowEnv

    env = FollowEnv(scenario="gen:gates:2")
    env.reset(seed=7)
    assert env.episode is not None
    assert env.episode.scenario.walls == resolve_world("gen:gates:2").walls  # its world 0
    env = FollowEnv(family="gates", difficulty=2)
    env.reset(seed=7)
    assert env.episode is not None
    assert env.episode.scenario.walls == resolve_world("gen:gates:2", (), 7).walls
