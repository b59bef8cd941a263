"""`pathfollow bench SUBCOMMAND`: the measurements and the tables the docs quote
(docs/cli.md, `pathfollow bench`); `bench run`, the experiment, is in experiments.py.

Each command checks its flags and output paths, then imports its module of
pathfollow.experiments.bench (the simulation with it) and runs it; the parser and
`bench SUBCOMMAND --help` import none of them.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path

from pathfollow.base.errors import InputError
from pathfollow.cli.common import EXIT_OK, check_writable_dir

Command = Callable[[argparse.Namespace], int]


def cmd_speed(args: argparse.Namespace) -> int:
    """`bench speed`: speed.json and speed.md in --out, the Markdown (or JSON) printed."""
    out = args.out or Path("out/bench")
    check_writable_dir(out, "--out")
    if args.movingai is not None and not args.movingai.is_dir():
        raise InputError.single(str(args.movingai), "--movingai", "not a directory")
    from pathfollow.experiments import bench

    speed = bench.speed(
        args.boids or bench.SPEED_BOIDS, out, startup=not args.quick, movingai=args.movingai
    )
    print(
        json.dumps(speed) if args.json else bench.speed_markdown(speed),
        end="\n" if args.json else "",
    )
    return EXIT_OK


def cmd_scaling(args: argparse.Namespace) -> int:
    """`bench scaling`: scaling.json, .md and .png in --out, the Markdown (or JSON) printed."""
    out = args.out or Path("out/bench")
    check_writable_dir(out, "--out")
    from pathfollow.experiments import bench

    report = bench.run_scaling(out, args.quick, bench.Progress(bench.point_count(args.quick)))
    print(
        json.dumps(report) if args.json else bench.scaling_markdown(report),
        end="\n" if args.json else "",
    )
    return EXIT_OK


COMMANDS: dict[str, Command] = {
    "speed": cmd_speed,
    "scaling": cmd_scaling,
}


def command(name: str) -> Command:
    """The function of the bench subcommand `name`."""
    return COMMANDS[name]
