"""Small things a newcomer meets first: `--version`, what `check` takes, help for every
option, and a realtime factor with digits that mean something."""

from __future__ import annotations

import argparse
import dataclasses
import re
import subprocess
import sys
from collections.abc import Iterator
from importlib.metadata import version
from pathlib import Path
from typing import Any

import pytest

from pathfollow.cli.main import main
from pathfollow.cli.parser import build_parser

HEAVY = ("numba", "pymunk", "pygame")


def test_version_prints_the_installed_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"pathfollow {version('pathfollow')}\n"
    assert re.fullmatch(r"\d+\.\d+\.\d+\S*", version("pathfollow"))


def test_version_imports_no_simulation() -> None:
    code = (
        "import sys\nimport pathfollow.cli.main as m\n"
        "try:\n    m.main(['--version'])\nexcept SystemExit as e:\n    assert e.code == 0\n"
        f"heavy = set({HEAVY!r}) & set(sys.modules)\nassert not heavy, heavy\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("pathfollow ")


@pytest.mark.parametrize(
    ("name", "kind", "commands"),
    [
        ("x.map", "a MovingAI map", "run, play, path and import-map"),
        ("y.scen", "a MovingAI problem list", "bench --scenarios and the --scen of"),
    ],
)
def test_check_says_which_files_it_takes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, kind: str, commands: str
) -> None:
    path = tmp_path / name
    path.write_text("type octile\nheight 1\nwidth 1\nmap\n.\n", encoding="utf-8")
    assert main(["check", str(path), "moving"]) == 2
    out, err = capsys.readouterr()
    assert out.startswith("moving: ok")  # the next file is still checked
    line = err.strip()
    assert line.startswith(
        f"{path}: <file>: is {kind}, not a scenario: check takes scenario .toml files and "
        "bundled names (pathfollow list); "
    )
    assert commands in line and "TOML" not in line


def _actions(parser: argparse.ArgumentParser, prog: str) -> Iterator[tuple[str, Any]]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for choice in action._choices_actions:
                yield f"{prog} {choice.dest}", choice
            for name, sub in action.choices.items():
                yield from _actions(sub, f"{prog} {name}")
        else:
            yield prog, action


def test_every_option_and_subcommand_has_help() -> None:
    missing = [
        f"{prog}: {'/'.join(action.option_strings) or action.dest}"
        for prog, action in _actions(build_parser(), "pathfollow")
        if not action.help or action.help == argparse.SUPPRESS
    ]
    assert not missing, f"options without help text: {missing}"


@pytest.mark.parametrize(
    ("factor", "shown"),
    [(0.41234, "x0.412"), (1234.4, "x1234"), (13.0, "x13.0"), (7.891, "x7.89")],
)
def test_realtime_factor_has_three_significant_figures(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], factor: float, shown: str
) -> None:
    from pathfollow.episode import runner

    real = runner.Episode.result

    def with_factor(self: Any) -> Any:
        return dataclasses.replace(real(self), realtime_factor=factor)

    monkeypatch.setattr(runner.Episode, "result", with_factor)
    assert main(["run", "moving", "--time-limit", "0.05", "--boids", "0"]) == 0
    assert f", realtime {shown}, decision median" in capsys.readouterr().out
