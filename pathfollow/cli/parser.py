"""The argument parser of every subcommand (`bench`'s in bench_parser.py; the flag
value types in flags.py).

Light on purpose: `pathfollow --help` and `pathfollow CMD --help` build this parser
and exit, so nothing here may import the simulation (numba, pymunk, pygame).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TypeAlias

from pathfollow.cli.bench_parser import add_bench
from pathfollow.cli.flags import Parser, count_positive, fps_in, positive_float, seed

DEFAULT_FPS = 20.0  # frames per simulated second in GIFs and frame dumps
RUN_FPS = (0.01, 1000.0)  # run --fps: a frame at least every 100 s, at most every step
PLAY_FPS = (1.0, 1000.0)  # play --fps: the window answers keys at least once a second
DEFAULT_SCALE = 20.0  # pixels per world unit: 800x800 for the 40x40 bundled worlds
OVERLAYS = ("trail", "boids", "rings", "waypoint", "force")
DESCRIPTION = "pathfollow: a physics-backed 2D simulator of NPC followers (docs/cli.md)"


def _map_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scen", type=Path, help="MovingAI .scen file: its problem --index")
    parser.add_argument("--index", type=seed, default=0, help="problem index in --scen")
    parser.add_argument(
        "--cell", type=positive_float, default=1.0, help="world units per map cell (default 1)"
    )


class _Version(argparse.Action):
    """`--version`: prints `pathfollow X.Y.Z` (the installed distribution's version) and
    exits; the version is looked up only when the flag is given."""

    def __init__(self, option_strings: list[str], dest: str, **kwargs: object) -> None:
        super().__init__(option_strings, dest, nargs=0, help="print the version and exit")

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        from importlib.metadata import PackageNotFoundError, version

        try:
            number = version("pathfollow")
        except PackageNotFoundError:  # run from a source tree that is not installed
            from pathfollow import __version__ as number
        print(f"pathfollow {number}")
        parser.exit(0)


# The subcommand registry argparse hands back (a generic only to type checkers).
_Subcommands: TypeAlias = "argparse._SubParsersAction[Parser]"


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="pathfollow", description=DESCRIPTION)
    parser.add_argument("--version", action=_Version)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    _add_run(sub)
    check = sub.add_parser("check", help="validate scenario files")
    check.add_argument(
        "scenarios", nargs="+", metavar="SCENARIO", help="scenario .toml file or bundled name"
    )
    check.add_argument(
        "--seed",
        type=seed,
        default=None,
        help="also draw the world this seed runs (a [vary] scenario) and check it",
    )
    check.add_argument(
        "--print",
        action="store_true",
        dest="print_world",
        help="write the (drawn) world to stdout as a plain scenario file",
    )
    sub.add_parser("list", help="list controllers and bundled scenarios")
    add_bench(sub)
    _add_stress(sub)
    _add_play(sub)
    _add_maps(sub)
    _add_generate(sub)
    _name_values(parser)
    return parser


def _name_values(parser: argparse.ArgumentParser) -> None:
    """Give each flag of every subcommand (and theirs) its METAVARS name."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for command in action.choices.values():
                _name_values(command)
            continue
        flag = next(iter(action.option_strings[-1:]), "")
        if action.metavar is None and action.nargs != 0 and flag in METAVARS:
            action.metavar = METAVARS[flag]


# How --help and the synopses name each flag's value (where argparse's default, the
# flag's name in capitals, says less).
METAVARS = {
    "--controller": "NAME",
    "--seed": "N",
    "--boids": "N",
    "--time-limit": "S",
    "--gif": "PATH",
    "--html": "PATH",
    "--frames": "DIR",
    "--trace": "PATH",
    "--fps": "F",
    "--scale": "PX",
    "--scen": "FILE.scen",
    "--index": "I",
    "--cell": "SIZE",
    "--runs": "N",
    "--jobs": "N",
    "--scheduler": "ADDR",
    "--out": "DIR",
    "--episodes": "N",
    "--screenshots": "DIR",
    "--difficulty": "D",
    "--output": "OUT.toml",
}


def _add_run(sub: _Subcommands) -> None:
    run = sub.add_parser("run", help="run one episode")
    run.add_argument(
        "scenario",
        help="scenario file, bundled name, gen:FAMILY:D (world --seed) or MovingAI .map",
    )
    run.add_argument("--controller", help="controller name (see `pathfollow list`)")
    run.add_argument("--seed", type=seed, help="episode seed (default: scenario.seed)")
    run.add_argument("--boids", type=str, help="flock size; short for --set flock.count=N")
    run.add_argument(
        "--time-limit", type=str, help="seconds; short for --set scenario.time_limit=S"
    )
    run.add_argument(
        "--mode",
        choices=("reach", "follow"),
        help="end at the first reach, or keep following to the time limit; short for "
        "--set scenario.mode=MODE",
    )
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key by dotted path (repeatable)",
    )
    run.add_argument("--gif", type=Path, help="write an animated GIF of the episode")
    run.add_argument(
        "--html", type=Path, help="write an interactive replay of the episode (one HTML file)"
    )
    run.add_argument("--frames", type=Path, help="write frame_00000.png ... into this directory")
    run.add_argument(
        "--trace", type=Path, help="write the per-step trace as CSV (.npz: a NumPy archive)"
    )
    run.add_argument("--json", action="store_true", help="print the result as one JSON object")
    run.add_argument(
        "--fps",
        type=fps_in(*RUN_FPS),
        default=DEFAULT_FPS,
        help=f"frames per simulated second for --gif/--frames, {RUN_FPS[0]:g} to "
        f"{RUN_FPS[1]:g} (default {DEFAULT_FPS:g})",
    )
    run.add_argument(
        "--scale",
        type=positive_float,
        default=DEFAULT_SCALE,
        help=f"pixels per world unit (default {DEFAULT_SCALE:g})",
    )
    run.add_argument(
        "--hide",
        action="append",
        default=[],
        choices=OVERLAYS,
        help="switch off a drawing overlay (repeatable)",
    )
    _map_options(run)


def _add_stress(sub: _Subcommands) -> None:
    stress = sub.add_parser("stress", help="random worlds, every controller, failure counts")
    stress.add_argument(
        "--episodes", type=count_positive, default=200, help="episodes in total (default 200)"
    )
    stress.add_argument("--seed", type=seed, default=0, help="world k is drawn from [S, k]")
    stress.add_argument(
        "--controllers",
        nargs="+",
        default=None,
        metavar="NAME",
        help="controllers, each run on every world in turn (default: every available one)",
    )
    stress.add_argument("--out", type=Path, help="save each failing world here as a scenario")
    stress.add_argument("--json", action="store_true", help="print the counts as one object")


def _add_play(sub: _Subcommands) -> None:
    play = sub.add_parser("play", help="drive the player yourself in a window")
    play.add_argument(
        "scenario",
        help="scenario file, bundled name, gen:FAMILY:D (world --seed) or MovingAI .map",
    )
    play.add_argument("--controller", help="controller name (see `pathfollow list`)")
    play.add_argument("--seed", type=seed, help="episode seed (default: scenario.seed)")
    play.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key by dotted path (repeatable)",
    )
    play.add_argument(
        "--scale",
        type=positive_float,
        default=DEFAULT_SCALE,
        help=f"pixels per world unit (default {DEFAULT_SCALE:g})",
    )
    play.add_argument(
        "--fps", type=fps_in(*PLAY_FPS), default=60.0, help="window frame rate (1 to 1000)"
    )
    play.add_argument(
        "--screenshots",
        type=Path,
        default=Path("."),
        help="directory for K screenshots (default: here)",
    )
    _map_options(play)


def _add_generate(sub: _Subcommands) -> None:
    gen = sub.add_parser("generate", help="write one world of a generated level family")
    gen.add_argument(
        "family",
        help="clutter, rooms, maze, traps, sweepers, gates, crowds or chase",
    )
    gen.add_argument("--seed", type=seed, default=0, help="which world (default 0)")
    gen.add_argument(
        "--difficulty", type=int, default=2, help="1, 2 or 3: the family's knob (default 2)"
    )
    gen.add_argument("-o", "--output", type=Path, required=True, help="scenario file to write")


def _add_maps(sub: _Subcommands) -> None:
    imp = sub.add_parser("import-map", help="write a scenario from a MovingAI map")
    imp.add_argument("map", type=Path, help="a MovingAI .map file")
    _map_options(imp)
    imp.add_argument("-o", "--output", type=Path, required=True, help="scenario file to write")

    path = sub.add_parser("path", help="shortest octile path on a MovingAI map (grid A*)")
    path.add_argument("map", type=Path, help="a MovingAI .map file")
    path.add_argument("cells", nargs="*", type=int, metavar="N", help="SX SY GX GY")
    path.add_argument("--scen", type=Path, help="check every problem of a .scen file")
