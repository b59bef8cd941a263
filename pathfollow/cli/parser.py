"""The argument parser of every subcommand, and the flag value types.

Light on purpose: `pathfollow --help` and `pathfollow CMD --help` build this parser
and exit, so nothing here may import the simulation (numba, pymunk, pygame).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn, TypeAlias

from pathfollow.cli.common import EXIT_BAD_INPUT

DEFAULT_FPS = 20.0  # frames per simulated second in GIFs and frame dumps
RUN_FPS = (0.01, 1000.0)  # run --fps: a frame at least every 100 s, at most every step
PLAY_FPS = (1.0, 1000.0)  # play --fps: the window answers keys at least once a second
DEFAULT_SCALE = 20.0  # pixels per world unit: 800x800 for the 40x40 bundled worlds
OVERLAYS = ("trail", "boids", "rings", "waypoint", "force")
DESCRIPTION = "pathfollow: a physics-backed 2D simulator of NPC followers (docs/cli.md)"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _fps_in(low: float, high: float) -> Callable[[str], float]:
    """A frame rate from `low` to `high` frames per second (docs/cli.md)."""

    def fps(text: str) -> float:
        value = _positive_float(text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"expected a number from {low:g} to {high:g}, got {text!r}"
            )
        return value

    return fps


def _integer(text: str, low: int) -> int:
    """A decimal integer >= `low`; every bad value is told the same limit."""
    try:
        value = int(text)
    except ValueError:
        value = low - 1
    if value < low:
        raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}")
    return value


def _seed(text: str) -> int:
    return _integer(text, 0)


def _count_positive(text: str) -> int:
    return _integer(text, 1)


class _Once(argparse.Action):
    """Store a flag's value and refuse a second one, which would silently win."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        first = getattr(namespace, self.dest)
        if first is not None:
            parser.error(f"argument {option_string}: given twice ({first}, {values}); give it once")
        setattr(namespace, self.dest, values)


def _map_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scen", type=Path, help="MovingAI .scen file: its problem --index")
    parser.add_argument("--index", type=_seed, default=0, help="problem index in --scen")
    parser.add_argument(
        "--cell", type=_positive_float, default=1.0, help="world units per map cell (default 1)"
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
_Subcommands: TypeAlias = "argparse._SubParsersAction[_Parser]"


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="pathfollow", description=DESCRIPTION)
    parser.add_argument("--version", action=_Version)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add_run(sub)
    check = sub.add_parser("check", help="validate scenario files")
    check.add_argument(
        "scenarios", nargs="+", metavar="SCENARIO", help="scenario .toml file or bundled name"
    )
    check.add_argument(
        "--seed",
        type=_seed,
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
    _add_bench(sub)
    _add_stress(sub)
    _add_play(sub)
    _add_maps(sub)
    _add_generate(sub)
    for command in sub.choices.values():
        for action in command._actions:
            flag = next(iter(action.option_strings[-1:]), "")
            if action.metavar is None and action.nargs != 0 and flag in METAVARS:
                action.metavar = METAVARS[flag]
    return parser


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
    run.add_argument("--seed", type=_seed, help="episode seed (default: scenario.seed)")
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
    run.add_argument("--trace", type=Path, help="write the per-step trace as CSV")
    run.add_argument("--json", action="store_true", help="print the result as one JSON object")
    run.add_argument(
        "--fps",
        type=_fps_in(*RUN_FPS),
        default=DEFAULT_FPS,
        help=f"frames per simulated second for --gif/--frames, {RUN_FPS[0]:g} to "
        f"{RUN_FPS[1]:g} (default {DEFAULT_FPS:g})",
    )
    run.add_argument(
        "--scale",
        type=_positive_float,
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


def _add_bench(sub: _Subcommands) -> None:
    bench = sub.add_parser("bench", help="benchmark controllers (docs/cli.md, bench)")
    bench.add_argument(
        "--scenarios",
        nargs="+",
        default=None,
        metavar="FILE",
        help="scenario files, bundled names, MovingAI .scen files or gen:FAMILY:D "
        "(default: moving complex)",
    )
    bench.add_argument(
        "--suite",
        default=None,
        metavar="NAME",
        help="a named set of generated families x difficulties x instances (standard)",
    )
    bench.add_argument(
        "--controllers",
        nargs="+",
        default=None,
        metavar="NAME",
        help="controllers to compare (default: pf dpc astar)",
    )
    bench.add_argument(
        "--boids",
        nargs="+",
        type=_seed,
        default=None,
        metavar="N",
        help="flock sizes, each overriding flock.count (default: 70 90)",
    )
    bench.add_argument(
        "--runs", type=_count_positive, default=None, help="seeds per cell (default 100)"
    )
    bench.add_argument("--seed", type=_seed, default=None, help="first seed (default 0)")
    bench.add_argument(
        "--latency",
        choices=("ideal", "charged"),
        default=None,
        help="charged: each decision's measured wall time passes as simulated time, the "
        "previous command held meanwhile (default: ideal)",
    )
    bench.add_argument(
        "--jobs",
        type=_count_positive,
        default=None,
        help="worker processes (default: the CPU count)",
    )
    bench.add_argument(
        "--mode",
        choices=("reach", "follow"),
        help="every scenario in this mode (default: each scenario's [scenario] mode)",
    )
    bench.add_argument(
        "--executor",
        choices=("local", "dask"),
        default="local",
        help="run episodes in local worker processes or on a Dask cluster (default: local)",
    )
    bench.add_argument("--scheduler", help="Dask scheduler address for --executor dask")
    bench.add_argument(
        "--out", type=Path, default=None, action=_Once, help="output directory (default: out/bench)"
    )
    bench.add_argument(
        "--resume",
        type=Path,
        action=_Once,
        metavar="DIR",
        help="finish an interrupted bench: run only the episodes DIR/results.csv lacks",
    )
    bench.add_argument(
        "--force",
        action="store_true",
        help="replace the outputs of an earlier bench in --out (default: refuse)",
    )
    bench.add_argument("--json", action="store_true", help="print summary.json on stdout")
    bench.add_argument(
        "--html",
        action="store_true",
        help="also write report.html with replays of each group's worst and median episode",
    )
    bench.add_argument("--speed", action="store_true", help="measure speed instead")
    bench.add_argument(
        "--scaling",
        action="store_true",
        help="measure steps per second against flock, world, obstacle and squad size",
    )
    bench.add_argument(
        "--quick",
        action="store_true",
        help="with --scaling: small sizes only; with --speed: no start-up runs",
    )
    bench.add_argument(
        "--movingai",
        type=Path,
        default=None,
        metavar="DIR",
        help="with --speed: time grid A* against pyastar2d on DIR's .scen problems",
    )


def _add_stress(sub: _Subcommands) -> None:
    stress = sub.add_parser("stress", help="random worlds, every controller, failure counts")
    stress.add_argument(
        "--episodes", type=_count_positive, default=200, help="episodes in total (default 200)"
    )
    stress.add_argument("--seed", type=_seed, default=0, help="world k is drawn from [S, k]")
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
    play.add_argument("--seed", type=_seed, help="episode seed (default: scenario.seed)")
    play.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key by dotted path (repeatable)",
    )
    play.add_argument(
        "--scale",
        type=_positive_float,
        default=DEFAULT_SCALE,
        help=f"pixels per world unit (default {DEFAULT_SCALE:g})",
    )
    play.add_argument(
        "--fps", type=_fps_in(*PLAY_FPS), default=60.0, help="window frame rate (1 to 1000)"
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
    gen.add_argument("--seed", type=_seed, default=0, help="which world (default 0)")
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
