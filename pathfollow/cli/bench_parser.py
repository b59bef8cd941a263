"""The parser of `pathfollow bench` and its subcommands (docs/cli.md, `pathfollow bench`).

`pathfollow bench SUBCOMMAND ...` runs one of `SUBCOMMANDS`; `pathfollow bench FLAGS`
without one is `pathfollow bench run FLAGS`, so the bench keeps its flags, and the
deprecated `--speed`/`--scaling` forms of `bench speed` and `bench scaling` are still
parsed there. A flag of `bench` given before a subcommand is refused: the subcommand's
own value (its default) would silently win over it.

Light, like the rest of the parser: nothing here imports the simulation.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias

from pathfollow.cli.flags import Once, Parser, count_positive, positive_float, seed

if TYPE_CHECKING:
    _SubParsers: TypeAlias = argparse._SubParsersAction[Parser]
else:
    _SubParsers = argparse._SubParsersAction

# The bench's subcommands, in the order `bench --help` and docs/cli.md give them, with
# each one's line of help.
SUBCOMMANDS = {
    "run": "run an experiment: scenarios x controllers x boid counts x paired seeds "
    "(what `pathfollow bench FLAGS` runs)",
    "suite": "run the standard suite of generated levels and write its section of "
    "docs/results.md and the README",
    "results": "run the paper's experiment in both latency modes, the contacts and the "
    "speed rows, and write docs/results.md",
    "speed": "time a step and the short commands against the speed targets",
    "scaling": "time a step and the start-up against flock, world, obstacle and squad size",
    "profile": "time each part of a step of moving.toml with pf",
    "core": "time a 60 s episode, drawing a frame and encoding a GIF",
    "pf": "time the flock's update and pf's decisions, and pf's time over the lower bound",
    "controllers": "every controller's decision cost and time side by side, and the A* replan",
    "env-speed": "steps per second of the Gymnasium env Follow-v0, in-process and async",
    "ablation": "pf with each of its departures from the paper switched off, on every "
    "bundled scenario",
    "follow": "every controller in follow mode, measured from the trace alone",
    "companion": "the companion family with the companion layer on and off, every "
    "controller, paired over the same worlds",
    "crowd": "a step's cost with a crowd of followers against the bare physics, per crowd "
    "size and controller, and the crowd targets",
    "engines": "pf against astar and astar-orca world by world, from a bench directory",
    "soak": "a long stress run and one 10^6-step episode, resident memory sampled",
    "game": "Squad.update's cost in a game's frame (1, 3, 10 companions) and one door change",
}
# Deprecated flags of `bench` -> the subcommand that replaces them.
DEPRECATED = {"--speed": "speed", "--scaling": "scaling"}


class _Subcommands(_SubParsers):
    """The bench's subcommands; refuses a flag of `bench` itself given before one."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        name = values[0] if values else ""
        for action in parser._actions:
            given = getattr(namespace, action.dest, action.default) != action.default
            if action.option_strings and given:
                flag = action.option_strings[-1]
                parser.error(
                    f"argument {flag}: give it after the subcommand "
                    f"(pathfollow bench {name} {flag} ...)"
                )
        super().__call__(parser, namespace, values, option_string)


def add_bench(sub: _SubParsers) -> None:
    """`pathfollow bench`: the experiment's flags, the deprecated measurement flags, and
    the subcommands."""
    bench = sub.add_parser(
        "bench",
        help="benchmark controllers and measure speed (docs/cli.md, bench)",
        description="Without a subcommand, `pathfollow bench FLAGS` is `pathfollow bench "
        "run FLAGS` (docs/cli.md, bench).",
    )
    experiment_flags(bench)
    bench.add_argument(
        "--speed", action="store_true", help="deprecated: use pathfollow bench speed"
    )
    bench.add_argument(
        "--scaling", action="store_true", help="deprecated: use pathfollow bench scaling"
    )
    bench.add_argument(
        "--quick",
        action="store_true",
        help="deprecated, with --speed or --scaling: use their --quick",
    )
    bench.add_argument(
        "--movingai",
        type=Path,
        default=None,
        metavar="DIR",
        help="deprecated, with --speed: use pathfollow bench speed --movingai",
    )
    commands = bench.add_subparsers(
        dest="bench_command",
        metavar="SUBCOMMAND",
        parser_class=Parser,
        action=_Subcommands,
    )
    for name, text in SUBCOMMANDS.items():
        command = commands.add_parser(name, help=text, description=text[0].upper() + text[1:])
        FLAGS[name](command)


def experiment_flags(bench: argparse.ArgumentParser) -> None:
    """The flags of an experiment, `bench run` (and `bench` without a subcommand)."""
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
        help="a named set of generated families x difficulties x instances (standard, companion)",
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
        type=seed,
        default=None,
        metavar="N",
        help="flock sizes, each overriding flock.count (default: 70 90)",
    )
    bench.add_argument(
        "--runs", type=count_positive, default=None, help="seeds per cell (default 100)"
    )
    bench.add_argument("--seed", type=seed, default=None, help="first seed (default 0)")
    bench.add_argument(
        "--latency",
        choices=("ideal", "charged"),
        default=None,
        help="charged: each decision's measured wall time passes as simulated time, the "
        "previous command held meanwhile (default: ideal)",
    )
    bench.add_argument(
        "--jobs",
        type=count_positive,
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
    _out(bench, "out/bench")
    bench.add_argument(
        "--resume",
        type=Path,
        action=Once,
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


def _out(parser: argparse.ArgumentParser, default: str) -> None:
    parser.add_argument(
        "--out", type=Path, default=None, action=Once, help=f"output directory (default: {default})"
    )


def _json(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument("--json", action="store_true", help=f"print {what} as one JSON object")


def _speed_flags(speed: argparse.ArgumentParser) -> None:
    speed.add_argument(
        "--boids",
        nargs="+",
        type=seed,
        default=None,
        metavar="N",
        help="flock sizes of the step rows (default: 70 90 1000 5000)",
    )
    speed.add_argument("--quick", action="store_true", help="leave out the start-up runs")
    speed.add_argument(
        "--movingai",
        type=Path,
        default=None,
        metavar="DIR",
        help="also time grid A* against pyastar2d on DIR's .scen problems",
    )
    _out(speed, "out/bench")
    _json(speed, "speed.json")


def _scaling_flags(scaling: argparse.ArgumentParser) -> None:
    scaling.add_argument(
        "--quick", action="store_true", help="small sizes only, each point once (seconds)"
    )
    _out(scaling, "out/bench")
    _json(scaling, "the report")


def _root(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument(
        "--root",
        type=Path,
        default=Path("."),
        metavar="DIR",
        help=f"the checkout whose {what} are written, its runs in DIR/out (default: .)",
    )


def _suite_flags(suite: argparse.ArgumentParser) -> None:
    suite.add_argument(
        "--runs",
        type=count_positive,
        default=None,
        help="worlds per family and difficulty (default: the suite's, 25)",
    )
    suite.add_argument(
        "--rewrite",
        type=positive_float,
        default=None,
        metavar="MINUTES",
        help="run nothing: write the sections again from DIR/out/suite/results.csv, a run "
        "that took MINUTES",
    )
    _root(suite, "docs/results.md and README.md")


def _results_flags(results: argparse.ArgumentParser) -> None:
    results.add_argument(
        "--runs", type=count_positive, default=None, help="paired seeds per cell (default 100)"
    )
    _root(results, "docs/results.md and docs/results.png")


def _boids(parser: argparse.ArgumentParser, rows: str, default: str) -> None:
    parser.add_argument(
        "--boids",
        nargs="+",
        type=seed,
        default=None,
        metavar="N",
        help=f"flock sizes of the {rows} (default: {default})",
    )


def _profile_flags(profile: argparse.ArgumentParser) -> None:
    _boids(profile, "rows", "90 1000")


def _no_flags(parser: argparse.ArgumentParser) -> None:
    """A subcommand measured as it is, with no flags."""


def _pf_flags(pf: argparse.ArgumentParser) -> None:
    _boids(pf, "flock-update rows", "70 90 1000 5000")


def _env_speed_flags(env_speed: argparse.ArgumentParser) -> None:
    env_speed.add_argument(
        "--steps",
        type=count_positive,
        default=None,
        metavar="N",
        help="env steps per run (default 3000)",
    )


def _ablation_flags(ablation: argparse.ArgumentParser) -> None:
    ablation.add_argument(
        "--runs",
        type=count_positive,
        default=None,
        help="seeds per cell and boid count (default 10)",
    )


def _follow_flags(follow: argparse.ArgumentParser) -> None:
    follow.add_argument(
        "--controllers",
        nargs="+",
        default=None,
        metavar="NAME",
        help="controllers, a row each per scenario (default: pf astar astar-orca dpc direct)",
    )


def _companion_flags(companion: argparse.ArgumentParser) -> None:
    companion.add_argument(
        "--controllers",
        nargs="+",
        default=None,
        metavar="NAME",
        help="controllers, a row each per difficulty (default: pf astar astar-orca dpc direct)",
    )
    companion.add_argument(
        "--runs",
        type=count_positive,
        default=None,
        help="worlds per difficulty (default 10)",
    )
    companion.add_argument(
        "--jobs",
        type=count_positive,
        default=None,
        help="worker processes (default: the CPU count)",
    )


def _crowd_flags(crowd: argparse.ArgumentParser) -> None:
    crowd.add_argument(
        "--sizes",
        nargs="+",
        type=count_positive,
        default=None,
        metavar="N",
        help="crowd sizes (default: 10 100 1000 10000)",
    )
    crowd.add_argument(
        "--controllers",
        nargs="+",
        default=None,
        metavar="NAME",
        help="controllers, a row each per size (default: pf flowfield astar astar-orca, "
        "those installed; member-by-member ones up to 1000 followers)",
    )
    crowd.add_argument(
        "--steps",
        type=count_positive,
        default=None,
        metavar="N",
        help="timed steps per row (default: 120)",
    )
    crowd.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="DIR",
        help="also write the table to DIR/crowd.md and the plot to DIR/crowd.png",
    )


def _engines_flags(engines: argparse.ArgumentParser) -> None:
    engines.add_argument(
        "bench", type=Path, metavar="DIR", help="a bench directory (results.csv, paired.json)"
    )
    engines.add_argument(
        "--doc",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the table between the engines markers of this page instead of printing it",
    )
    engines.add_argument(
        "--boids", type=seed, default=None, help="flock size (default: the smallest the bench ran)"
    )


def _soak_flags(soak: argparse.ArgumentParser) -> None:
    soak.add_argument(
        "--episodes",
        type=count_positive,
        default=None,
        help="stress episodes (default 5000)",
    )
    soak.add_argument(
        "--steps",
        type=count_positive,
        default=None,
        metavar="N",
        help="steps of the long episode (default 1000000)",
    )
    _out(soak, "out/soak")


def _game_flags(game: argparse.ArgumentParser) -> None:
    game.add_argument(
        "--frames",
        type=count_positive,
        default=1200,
        metavar="N",
        help="frames timed per squad size, after a warm-up (default 1200)",
    )


# Each subcommand's flags.
FLAGS: dict[str, Callable[[argparse.ArgumentParser], None]] = {
    "run": experiment_flags,
    "suite": _suite_flags,
    "results": _results_flags,
    "speed": _speed_flags,
    "scaling": _scaling_flags,
    "profile": _profile_flags,
    "core": _no_flags,
    "pf": _pf_flags,
    "controllers": _no_flags,
    "env-speed": _env_speed_flags,
    "ablation": _ablation_flags,
    "follow": _follow_flags,
    "companion": _companion_flags,
    "crowd": _crowd_flags,
    "engines": _engines_flags,
    "soak": _soak_flags,
    "game": _game_flags,
}
