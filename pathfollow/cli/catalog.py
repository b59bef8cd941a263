"""`pathfollow list` and `pathfollow check`: the fast commands.

Neither imports the simulation (numba, pymunk, pygame): `list` reads the controller
vocabulary from pathfollow.model.controller_names and checks an optional controller's
dependency with `importlib.util.find_spec`, without importing a controller module or
the scenario loader; `check` needs only the loader (pathfollow.model).
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

from pathfollow.base.errors import InputError
from pathfollow.cli.common import EXIT_BAD_INPUT, EXIT_OK
from pathfollow.model.controller_names import CONTROLLER_NAMES

# The module an optional controller needs (pathfollow.agents.controllers registers it
# only when the module is found); tests/test_cli.py checks `list` against the registry.
NEEDS_MODULE = {"astar-orca": "pyrvo"}
# pathfollow.model.scenario.BUNDLED_DIR, without importing the loader (it imports numpy).
BUNDLED_DIR = Path(__file__).resolve().parent.parent / "scenarios"


def available_controllers() -> list[str]:
    """The controllers this installation can run, sorted, as `controller_names()` says."""
    return sorted(
        name
        for name in CONTROLLER_NAMES
        if name not in NEEDS_MODULE or importlib.util.find_spec(NEEDS_MODULE[name]) is not None
    )


def cmd_list(args: argparse.Namespace) -> int:
    for name in available_controllers():
        print(f"controller\t{name}")
    for path in sorted(BUNDLED_DIR.glob("*.toml")):
        print(f"scenario\t{path.stem}\t{path}")
    return EXIT_OK


def cmd_check(args: argparse.Namespace) -> int:
    from pathfollow.model.scenario import load_scenario

    status = EXIT_OK
    for name in args.scenarios:
        try:
            load_scenario(name)
        except InputError as exc:
            for problem in exc.problems:
                print(problem, file=sys.stderr)
            status = EXIT_BAD_INPUT
        else:
            print(f"{name}: ok")
    return status
