"""The command line: exit codes, one-line errors, JSON fields, trace and outputs."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from pathfollow.cli.main import main
from pathfollow.model.scenario import load_scenario
from pathfollow.model.vary import draw

CONTRACT_FIELDS = {
    "scenario",
    "controller",
    "seed",
    "boids",
    "reached",
    "time_to_target",
    "steps",
    "path_length",
    "max_penetration",
    "tunnelled",
    "decision_ms_median",
    "decision_ms_p95",
    "wall_s",
    "realtime_factor",
}


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    return subprocess.run(
        [sys.executable, "-m", "pathfollow", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )


def test_run_json_has_every_contract_field() -> None:
    proc = cli("run", "scenarios/moving.toml", "--json", "--seed", "4", "--boids", "90")
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)  # exactly one object, nothing else on stdout
    assert result.keys() >= CONTRACT_FIELDS
    assert result["scenario"] == "moving" and result["seed"] == 4 and result["boids"] == 90
    assert result["reached"] is True and result["time_to_target"] > 0
    assert result["tunnelled"] is False and result["max_penetration"] <= 0.1
    assert result["realtime_factor"] > 0


def test_not_reached_is_still_success(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "u_trap", "--time-limit", "2", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["reached"] is False and result["time_to_target"] is None
    assert result["steps"] == 120


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["run", "scenarios/moving.toml", "--controller", "nope"], "valid: astar, "),
        (["run", "scenarios/moving.toml", "--set", "flock.count=-3"], "flock.count"),
        (["run", "scenarios/moving.toml", "--set", "follower.max_sped=3"], "follower.max_sped"),
        (["run", "scenarios/moving.toml", "--boids", "many"], "flock.count"),
        (["run", "scenarios/moving.toml", "--seed", "-1"], "--seed"),
        (["run", "no/such/file.toml"], "no such file"),
        (["run", "scenarios/moving.toml", "--trace", "README.md/t.csv"], "is not a directory"),
        (["run", "scenarios/moving.toml", "--frobnicate"], "unrecognized"),
        (["check", "no/such/file.toml"], "no such file"),
        (["explode"], "invalid choice"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args: list[str], fragment: str) -> None:
    proc = cli(*args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert fragment in lines[0]
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_check(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[scenario]\nname = "b"\nsize = [10.0, 10.0]\n'
        '[player]\nposition = [2.0, 5.0]\nspeed = "fast"\n'
        "[follower]\nposition = [1.0, 1.0]\nradius = -1\n"
    )
    proc = cli("check", "scenarios/moving.toml", str(bad))
    assert proc.returncode == 2
    problems = proc.stderr.strip().splitlines()
    assert {line.split(": ")[1] for line in problems} == {"player.speed", "follower.radius"}
    assert all(line.startswith(str(bad)) for line in problems)
    assert cli("check", *[str(p) for p in Path("scenarios").glob("*.toml")]).returncode == 0


def test_list_names_controllers_and_scenarios(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list"]) == 0
    rows = [line.split("\t") for line in capsys.readouterr().out.splitlines()]
    assert ["controller", "direct"] in rows
    assert {r[1] for r in rows if r[0] == "scenario"} >= {"moving", "complex", "u_trap"}


def test_trace_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trace = tmp_path / "trace.csv"
    assert main(["run", "moving", "--time-limit", "1.5", "--trace", str(trace), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    with trace.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:5] == ["t", "player_x", "player_y", "follower0_x", "follower0_y"]
    assert len(rows) == result["steps"] + 2  # header, start state, one row per step
    assert float(rows[1][0]) == 0.0
    assert float(rows[-1][0]) == pytest.approx(result["steps"] / 60.0)
    drawn = draw(load_scenario("moving"), 0).scenario  # moving varies with the seed
    assert [float(v) for v in rows[1][3:5]] == list(drawn.followers[0].position)


def test_failed_run_keeps_the_old_trace(tmp_path: Path) -> None:
    trace = tmp_path / "trace.csv"
    trace.write_text("precious")
    proc = cli("run", "moving", "--set", "flock.count=-1", "--trace", str(trace))
    assert proc.returncode == 2
    assert trace.read_text() == "precious"
    assert list(tmp_path.iterdir()) == [trace]


# ----------------------------------------------------------------------------- whose fault


@pytest.mark.parametrize(
    "act",
    [
        lambda self, obs: (math.nan, 0.0),  # the world refuses it: CommandError
        lambda self, obs: float("x"),  # a ValueError from inside the run is ours too
    ],
    ids=["nan-command", "value-error"],
)
def test_a_failing_controller_is_an_internal_error(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], act: Any
) -> None:
    from pathfollow.agents.controllers.direct import DirectController

    monkeypatch.delenv("PATHFOLLOW_DEBUG", raising=False)
    monkeypatch.setattr(DirectController, "act", act)
    assert main(["run", "moving", "--controller", "direct", "--time-limit", "1"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pathfollow: internal error: "), err


def test_every_input_problem_on_its_own_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "moving", "--set", "flock.count=-1", "--set", "player.speed=-2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert sorted(line.split(": ")[:2] for line in err) == [
        ["moving", "flock.count"],
        ["moving", "player.speed"],
    ]


def test_nothing_subclasses_input_error() -> None:
    """InputError is the only bad-input type (exit 2): every other exception is ours."""
    import importlib
    import pkgutil

    import pathfollow
    from pathfollow.base.errors import InputError

    for module in pkgutil.walk_packages(pathfollow.__path__, "pathfollow."):
        if module.name != "pathfollow.__main__":  # that one runs the command line
            importlib.import_module(module.name)
    assert InputError.__subclasses__() == []
    assert not issubclass(InputError, ValueError)


# ----------------------------------------------------------------------------- start-up

HEAVY = "{'numba', 'pymunk', 'pygame'}"


@pytest.mark.parametrize(
    "code",
    [
        "import pathfollow.cli.main as m; m.main(['list'])",
        "import pathfollow.cli.main as m; m.main(['check', 'moving'])",
        "import pathfollow.cli.main as m\n"
        "from pathfollow.cli.bench_parser import SUBCOMMANDS\n"
        "for argv in (['--help'], ['run', '--help'], ['bench', '--help'], ['path', '--help'],\n"
        "             *(['bench', name, '--help'] for name in SUBCOMMANDS)):\n"
        "    try:\n        m.main(argv)\n    except SystemExit as e:\n        assert e.code == 0\n",
        "import pathfollow.testing.plugin",
        "import pytest\n"
        "assert pytest.main(['--co', '-q', '-p', 'no:cacheprovider', 'pathfollow/scenarios']) == 0",
    ],
    ids=["list", "check", "help", "plugin", "plugin-collect"],
)
def test_fast_commands_import_no_simulation(code: str) -> None:
    """The import set, not the time (that is measured in docs/cli.md, "Start-up time")."""
    check = f"\nimport sys\nheavy = {HEAVY} & set(sys.modules)\nassert not heavy, heavy\n"
    proc = subprocess.run(
        [sys.executable, "-c", code + check],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=Path(__file__).resolve().parent.parent,
    )
    assert proc.returncode == 0, proc.stderr


def test_list_is_what_the_registry_can_make(capsys: pytest.CaptureFixture[str]) -> None:
    """`list` reads names without importing the controllers; they must agree."""
    from pathfollow.agents.controllers import controller_names, make_controller
    from pathfollow.model.scenario import bundled_scenarios

    assert main(["list"]) == 0
    rows = [line.split("\t") for line in capsys.readouterr().out.splitlines()]
    listed = [r[1] for r in rows if r[0] == "controller"]
    assert listed == controller_names()
    for name in listed:
        assert make_controller(name).name == name  # every listed name constructs
    assert [Path(r[2]) for r in rows if r[0] == "scenario"] == bundled_scenarios()


def test_hide_choices_are_the_renderers_default_overlays() -> None:
    """The parser keeps its own copy (it must not import the renderer)."""
    from pathfollow.cli.parser import OVERLAYS
    from pathfollow.viz.raster import DEFAULT_OVERLAYS

    assert set(OVERLAYS) == DEFAULT_OVERLAYS


def test_a_closed_pipe_ends_the_command_quietly(tmp_path: Path) -> None:
    """`pathfollow run ... | head -1`: the reader leaves after one line; the command
    still writes its files, prints no error, and exits 0 (it was "internal error:
    BrokenPipeError", exit 1)."""
    import subprocess
    import sys

    trace = tmp_path / "t.csv"
    command = [sys.executable, "-m", "pathfollow", "run", "moving", "--time-limit", "1"]
    proc = subprocess.Popen(
        [*command, "--trace", str(trace)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the command prints a word
    err = proc.stderr.read().decode()
    assert proc.wait() == 0, err
    assert err == "" and trace.read_text().startswith("t,player_x")
