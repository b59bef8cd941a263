"""The specification lives in the repository and agrees with the code: every key the
loader accepts is documented in docs/format.md (the loader itself says which keys it
accepts), every command-line flag in docs/cli.md, every `run --json` field too, and no
file points readers outside the repository."""

from __future__ import annotations

import argparse
import copy
import re
import subprocess
from pathlib import Path
from typing import Any

import pytest

from pathfollow.cli.parser import build_parser
from pathfollow.episode.metrics import EpisodeResult
from pathfollow.model.scenario import ScenarioError, parse_scenario

ROOT = Path(__file__).resolve().parent.parent
FORMAT = (ROOT / "docs" / "format.md").read_text()
CLI = (ROOT / "docs" / "cli.md").read_text()

FULL: dict[str, Any] = {  # a valid file with every kind of table
    "scenario": {"name": "t", "size": [40.0, 40.0]},
    "player": {"position": [35.0, 35.0]},
    "followers": [{"position": [5.0, 5.0]}],
    "flock": {},
    "potential": {},
    "walls": [
        {"polyline": [[20.0, 0.0], [20.0, 10.0]]},
        {"box": {"center": [10.0, 30.0], "size": [2.0, 2.0]}},
        {"polygon": [[30.0, 10.0], [32.0, 10.0], [31.0, 12.0]]},
    ],
    "doors": [{"box": {"center": [20.0, 20.0], "size": [1.0, 4.0]}, "shut": [[1.0, 2.0]]}],
    "obstacles": [
        {"box": {"size": [1.0, 1.0]}, "path": [[10.0, 15.0], [14.0, 15.0]], "speed": 1.0},
        {"circle": {"radius": 0.5}, "path": [[25.0, 25.0], [25.0, 28.0]], "speed": 1.0},
    ],
    "expect": {},
}
TABLES = [  # key paths of every table the loader reads, as a list of steps into FULL
    [],
    ["scenario"],
    ["player"],
    ["followers", 0],
    ["flock"],
    ["potential"],
    ["walls", 0],
    ["walls", 1, "box"],
    ["doors", 0],
    ["doors", 0, "box"],
    ["obstacles", 0],
    ["obstacles", 0, "box"],
    ["obstacles", 1, "circle"],
    ["expect"],
]


def accepted_keys(steps: list[Any]) -> list[str]:
    """The keys the loader names as allowed when an unknown key is put in this table."""
    raw = copy.deepcopy(FULL)
    node: Any = raw
    for step in steps:
        node = node[step]
    node["zz_not_a_key"] = 1
    with pytest.raises(ScenarioError) as info:
        parse_scenario(raw, "docs.toml")
    reasons = [p.reason for p in info.value.problems if "zz_not_a_key" in (p.key or "")]
    assert reasons, info.value
    match = re.search(r"allowed: ([^)]*)\)", reasons[0])
    assert match, reasons[0]
    return [k.strip() for k in match.group(1).split(",")]


def test_the_full_file_is_valid() -> None:
    assert len(parse_scenario(copy.deepcopy(FULL), "docs.toml").followers) == 1


@pytest.mark.parametrize("steps", TABLES, ids=lambda s: ".".join(map(str, s)) or "top")
def test_every_key_the_loader_accepts_is_in_format_md(steps: list[Any]) -> None:
    keys = accepted_keys(steps)
    assert len(keys) >= 1
    missing = [k for k in keys if f"`{k}`" not in FORMAT]
    assert not missing, f"docs/format.md does not document {missing} (table {steps})"


def _flags(parser: argparse.ArgumentParser) -> set[str]:
    flags: set[str] = set()
    for action in parser._actions:
        flags |= {s for s in action.option_strings if s.startswith("--")}
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                flags |= _flags(sub)
    return flags - {"--help"}


def test_every_flag_and_command_is_in_cli_md() -> None:
    parser = build_parser()
    missing = sorted(f for f in _flags(parser) if f"`{f}" not in CLI and f" {f}" not in CLI)
    assert not missing, f"docs/cli.md does not document {missing}"
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert all(f"pathfollow {c}" in CLI for c in commands.choices)
    bench = commands.choices["bench"]
    subcommands = next(a for a in bench._actions if isinstance(a, argparse._SubParsersAction))
    missing = [c for c in subcommands.choices if f"## `pathfollow bench {c}`" not in CLI]
    assert not missing, f"docs/cli.md has no section on bench {missing}"


def test_every_json_field_is_in_cli_md() -> None:
    missing = [f for f in EpisodeResult.__dataclass_fields__ if f"`{f}`" not in CLI]
    assert not missing, f"docs/cli.md does not document the run --json fields {missing}"


def test_no_file_points_outside_the_repository() -> None:
    files = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    pattern = re.compile(r"design\.md|contracts\.md|field-notes\.md|\.\./shared/design")
    offenders = [
        name
        for name in files
        if name.endswith((".py", ".md", ".toml", ".cfg", "Makefile"))
        and name != "tests/test_docs.py"
        and pattern.search((ROOT / name).read_text(encoding="utf-8", errors="replace"))
    ]
    assert not offenders, f"these files refer readers outside the repository: {offenders}"
