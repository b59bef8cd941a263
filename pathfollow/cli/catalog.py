"""`pathfollow list` and `pathfollow check`: the fast commands.

Neither imports the simulation (numba, pymunk, pygame): `list` reads the controller
vocabulary from pathfollow.model.controller_names (an optional controller's module is
looked for, not imported) and the bundled directory from pathfollow.model.paths,
without importing a controller module or the scenario loader; `check` needs only the
loader (pathfollow.model).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pathfollow.base.errors import InputError
from pathfollow.cli.common import EXIT_BAD_INPUT, EXIT_OK
from pathfollow.model.controller_names import CONTROLLER_NAMES, available
from pathfollow.model.paths import BUNDLED_DIR


def available_controllers() -> list[str]:
    """The controllers this installation can run, sorted, as `controller_names()` says."""
    return sorted(name for name in CONTROLLER_NAMES if available(name))


def cmd_list(args: argparse.Namespace) -> int:
    for name in available_controllers():
        print(f"controller\t{name}")
    for path in sorted(BUNDLED_DIR.glob("*.toml")):
        print(f"scenario\t{path.stem}\t{path}")
    return EXIT_OK


# suffix -> (what the file is, the commands that take it)
MOVINGAI_FILES = {
    ".map": ("a MovingAI map", "run, play, path and import-map (which writes a scenario file)"),
    ".scen": ("a MovingAI problem list", "bench --scenarios and the --scen of run, play and path"),
}


def refuse_map_files(name: str) -> None:
    """A MovingAI file given to `check` is bad input that says which files it takes,
    rather than a TOML parse error."""
    known = MOVINGAI_FILES.get(Path(name).suffix.lower())
    if known is not None:
        kind, commands = known
        raise InputError.single(
            name,
            "<file>",
            f"is {kind}, not a scenario: check takes scenario .toml files and bundled names "
            f"(pathfollow list); a {Path(name).suffix.lower()} file is for {commands}",
        )


def cmd_check(args: argparse.Namespace) -> int:
    """Validate each file; with --seed, also draw the world that seed runs (format v1.3
    [vary]) and judge it; with --print, write that world as a plain scenario file.
    Distances that do not fit together are warned of on stderr (model.consistency);
    a warning does not change the exit status."""
    from pathfollow.model.consistency import distance_warnings
    from pathfollow.model.files import read_toml, resolve_scenario_path
    from pathfollow.model.loader import follower_keys, parse_scenario
    from pathfollow.model.toml_text import to_toml
    from pathfollow.model.vary import draw, drawn_document

    status = EXIT_OK
    for name in args.scenarios:
        try:
            refuse_map_files(str(name))
            raw = read_toml(resolve_scenario_path(name), str(name))
            scenario = parse_scenario(raw, str(name))
            seed = scenario.seed if args.seed is None else args.seed
            drawn = draw(scenario, seed)
        except InputError as exc:
            for problem in exc.problems:
                print(problem, file=sys.stderr)
            status = EXIT_BAD_INPUT
            continue
        for warning in distance_warnings(scenario, follower_keys(raw)):
            print(warning, file=sys.stderr)
        if args.print_world:
            header = f"{name}, seed {seed}" + (
                f" (drawn from [vary]; {drawn.redraws} redraws)"
                if scenario.vary is not None
                else ""
            )
            print(to_toml(drawn_document(raw, drawn.scenario), header=header), end="")
        elif scenario.vary is not None:
            print(f"{name}: ok (seed {seed}: a legal world after {drawn.redraws} redraws)")
        else:
            print(f"{name}: ok")
    return status
