"""`pathfollow bench SUBCOMMAND`: the measurements and the tables the docs quote
(docs/cli.md, `pathfollow bench`); `bench run`, the experiment, is in experiments.py.

Each command checks its flags and output paths, then imports its module of
pathfollow.experiments.bench (the simulation with it) and runs it; the parser and
`bench SUBCOMMAND --help` import none of them.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
from collections.abc import Callable, Iterable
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


def _checkout(root: Path, pages: tuple[Path, ...], runs: Path) -> None:
    """--root must hold the pages a command rewrites, and let it write its runs."""
    for page in pages:
        if not (root / page).is_file():
            raise InputError.single(
                str(root),
                "--root",
                f"has no {page.as_posix()}: give the checkout whose docs are written",
            )
    check_writable_dir(root / runs, "--root")


def cmd_suite(args: argparse.Namespace) -> int:
    """`bench suite`: the standard suite, then its sections of docs/results.md and the README."""
    from pathfollow.experiments.bench import suite_page

    _checkout(args.root, (suite_page.RESULTS_PAGE, suite_page.README), suite_page.OUT)
    if args.rewrite is not None and not (args.root / suite_page.OUT / "results.csv").is_file():
        raise InputError.single(
            str(args.root / suite_page.OUT),
            "--rewrite",
            "has no results.csv to write the sections from",
        )
    minutes = suite_page.write_suite(args.root, args.runs, args.rewrite)
    print(f"wrote the suite section of docs/results.md and README.md ({minutes:.1f} min)")
    return EXIT_OK


def cmd_results(args: argparse.Namespace) -> int:
    """`bench results`: the paper's experiment and the rest, then docs/results.md."""
    from pathfollow.experiments.bench import results_page

    _checkout(args.root, (results_page.DOCS / "results.md", results_page.READING), results_page.OUT)
    page = results_page.write_results(args.root, args.runs)
    print(f"wrote {page} and {page.with_suffix('.png')}")
    return EXIT_OK


def _print_lines(lines: Iterable[str]) -> int:
    """Print each line as soon as it is measured."""
    for line in lines:
        print(line, flush=True)
    return EXIT_OK


def cmd_profile(args: argparse.Namespace) -> int:
    """`bench profile`: microseconds per step of each part of `Episode.step`."""
    from pathfollow.experiments.bench.step_profile import profile_lines

    return _print_lines(profile_lines(args.boids))


def cmd_core(args: argparse.Namespace) -> int:
    """`bench core`: an episode, a frame and a GIF, timed with the drawing layer's own
    renderer and GIF writer (headless)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    from pathfollow.experiments.bench.core_speed import core_lines
    from pathfollow.viz.frames import GifWriter
    from pathfollow.viz.raster import Renderer

    return _print_lines(core_lines(Renderer, GifWriter))


def cmd_pf(args: argparse.Namespace) -> int:
    """`bench pf`: the flock update, pf's decisions and pf against the lower bound."""
    from pathfollow.experiments.bench.pf_speed import pf_lines

    return _print_lines(pf_lines(args.boids))


def cmd_controllers(args: argparse.Namespace) -> int:
    """`bench controllers`: every controller's decision cost, and the A* replan."""
    from pathfollow.experiments.bench.controller_cost import controller_lines

    return _print_lines(controller_lines())


def cmd_env_speed(args: argparse.Namespace) -> int:
    """`bench env-speed`: steps per second of Follow-v0 (the optional extra `gym`)."""
    if importlib.util.find_spec("gymnasium") is None:
        raise InputError.message(
            "bench env-speed needs the optional extra: pip install 'pathfollow[gym]'"
        )
    from pathfollow.envs import ENV_ID, FollowEnv
    from pathfollow.experiments.bench.env_speed import env_speed_lines

    return _print_lines(env_speed_lines(FollowEnv, ENV_ID, args.steps))


def cmd_ablation(args: argparse.Namespace) -> int:
    """`bench ablation`: pf's variants on every bundled scenario."""
    from pathfollow.experiments.bench.ablation import ablation_lines

    return _print_lines(ablation_lines(args.runs))


def cmd_follow(args: argparse.Namespace) -> int:
    """`bench follow`: docs/follow.md's table, for the controllers asked for."""
    from pathfollow.agents.controllers import make_controller
    from pathfollow.experiments.bench.follow_table import follow_lines

    for name in args.controllers or ():
        make_controller(name)  # unknown names are bad input, before anything runs
    return _print_lines(follow_lines(args.controllers))


def cmd_companion(args: argparse.Namespace) -> int:
    """`bench companion`: the companion family's table, the layer on and off."""
    from pathfollow.agents.controllers import make_controller
    from pathfollow.experiments.bench.companion_table import RUNS, companion_lines
    from pathfollow.experiments.bench.executors import default_jobs

    for name in args.controllers or ():
        make_controller(name)  # unknown names are bad input, before anything runs
    jobs = args.jobs or default_jobs()
    return _print_lines(companion_lines(args.controllers, args.runs or RUNS, jobs))


def cmd_crowd(args: argparse.Namespace) -> int:
    """`bench crowd`: the crowd table, its scaling exponents and targets."""
    from pathfollow.agents.controllers import controller_names, make_controller
    from pathfollow.experiments.bench.crowd_bench import CONTROLLERS, SIZES, STEPS, crowd_lines

    for name in args.controllers or ():
        make_controller(name)  # unknown names are bad input, before anything runs
    controllers = args.controllers or [c for c in CONTROLLERS if c in controller_names()]
    return _print_lines(
        crowd_lines(args.sizes or SIZES, controllers, args.steps or STEPS, args.out)
    )


def cmd_engines(args: argparse.Namespace) -> int:
    """`bench engines`: the table printed, or written into --doc's engines region."""
    from pathfollow.experiments.bench import engine_table

    if not (args.bench / "paired.json").is_file():
        raise InputError.single(str(args.bench), None, "has no paired.json: not a bench directory")
    if args.doc is not None:
        if not args.doc.is_file():
            raise InputError.single(str(args.doc), "--doc", "not a file")
        if not engine_table.has_region(args.doc.read_text()):
            begin, end = engine_table.BEGIN, engine_table.END
            raise InputError.single(str(args.doc), None, f"no {begin} ... {end} region")
    lines = engine_table.table(args.bench, args.boids)
    if args.doc is None:
        print("\n".join(lines))
    else:
        engine_table.write_region(args.doc, lines)
    return EXIT_OK


def cmd_soak(args: argparse.Namespace) -> int:
    """`bench soak`: the stress run and the long episode; soak.json in --out."""
    out = args.out or Path("out/soak")
    check_writable_dir(out, "--out")
    from pathfollow.experiments.bench.soak import soak_lines

    return _print_lines(soak_lines(out, args.episodes, args.steps))


def cmd_game(args: argparse.Namespace) -> int:
    """`bench game`: `Squad.update` in a game's frame, and one door change."""
    from pathfollow.game.frame_cost import game_lines

    return _print_lines(game_lines(args.frames))


COMMANDS: dict[str, Command] = {
    "suite": cmd_suite,
    "results": cmd_results,
    "speed": cmd_speed,
    "scaling": cmd_scaling,
    "profile": cmd_profile,
    "core": cmd_core,
    "pf": cmd_pf,
    "controllers": cmd_controllers,
    "env-speed": cmd_env_speed,
    "ablation": cmd_ablation,
    "follow": cmd_follow,
    "companion": cmd_companion,
    "crowd": cmd_crowd,
    "engines": cmd_engines,
    "soak": cmd_soak,
    "game": cmd_game,
}


def command(name: str) -> Command:
    """The function of the bench subcommand `name`."""
    return COMMANDS[name]
