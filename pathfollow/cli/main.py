"""Command line (contracts.md section 3): `run`, `check` and `list`.

The CLI only parses and reports; the work lives in scenario.py, runner.py and render.py.
Exit codes: 0 success (an episode that did not reach the player still succeeds),
2 bad input (a one-line message per problem on stderr, never a traceback),
1 an internal error.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from pathfollow.agents.controllers import UnknownControllerError, controller_names, make_controller
from pathfollow.base import interrupt
from pathfollow.io.atomic import atomic_write_text
from pathfollow.io.movingai import MovingAIError
from pathfollow.model.scenario import ScenarioError, bundled_scenarios, load_scenario

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, the shell's convention
DEFAULT_FPS = 20.0  # frames per simulated second in GIFs and frame dumps
DEFAULT_SCALE = 20.0  # pixels per world unit: 800x800 for the 40x40 bundled worlds
OVERLAYS = ("trail", "boids", "rings", "waypoint", "force")


class BadInput(Exception):
    """Bad input found by the CLI itself (flags, output paths)."""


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


def _count(text: str) -> int:
    value = _seed(text)
    return value


def _count_positive(text: str) -> int:
    value = _seed(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return value


def _map_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scen", type=Path, help="MovingAI .scen file: its problem --index")
    parser.add_argument("--index", type=_seed, default=0, help="problem index in --scen")
    parser.add_argument(
        "--cell", type=_positive_float, default=1.0, help="world units per map cell (default 1)"
    )


def load_any(spec: str, overrides: list[str], scen: Path | None, index: int, cell: float) -> Any:
    """A scenario file, a bundled name, or a MovingAI .map (with --scen/--index)."""
    from pathfollow.model.scenario import apply_overrides, parse_scenario

    if spec.endswith(".map"):
        from pathfollow.io.mapimport import import_map

        _, raw = import_map(spec, scen, index, cell)
        apply_overrides(raw, overrides, spec)
        return parse_scenario(raw, spec)
    if scen is not None:
        raise BadInput("--scen and --index apply to a MovingAI .map, not a scenario file")
    return load_scenario(spec, overrides)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="pathfollow", description=__doc__.splitlines()[0] if __doc__ else None)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="run one episode")
    run.add_argument("scenario", help="scenario file, or the name of a bundled scenario")
    run.add_argument("--controller", help="controller name (see `pathfollow list`)")
    run.add_argument("--seed", type=_seed, help="episode seed (default: scenario.seed)")
    run.add_argument("--boids", type=str, help="flock size; short for --set flock.count=N")
    run.add_argument(
        "--time-limit", type=str, help="seconds; short for --set scenario.time_limit=S"
    )
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key by dotted path (repeatable)",
    )
    run.add_argument("--gif", type=Path, help="write an animated GIF of the episode")
    run.add_argument("--frames", type=Path, help="write frame_00000.png ... into this directory")
    run.add_argument("--trace", type=Path, help="write the per-step trace as CSV")
    run.add_argument("--json", action="store_true", help="print the result as one JSON object")
    run.add_argument(
        "--fps",
        type=_positive_float,
        default=DEFAULT_FPS,
        help=f"frames per simulated second for --gif/--frames (default {DEFAULT_FPS:g})",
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

    check = sub.add_parser("check", help="validate scenario files")
    check.add_argument("scenarios", nargs="+")

    sub.add_parser("list", help="list controllers and bundled scenarios")

    bench = sub.add_parser("bench", help="benchmark controllers (contracts.md section 4)")
    bench.add_argument("--scenarios", nargs="+", default=None, metavar="FILE")
    bench.add_argument("--controllers", nargs="+", default=None, metavar="NAME")
    bench.add_argument("--boids", nargs="+", type=_count, default=None, metavar="N")
    bench.add_argument("--runs", type=_count_positive, default=None)
    bench.add_argument("--seed", type=_seed, default=None, help="first seed (default 0)")
    bench.add_argument(
        "--latency", choices=("ideal", "charged"), default=None, help="default: ideal"
    )
    bench.add_argument(
        "--jobs",
        type=_count_positive,
        default=None,
        help="worker processes (default: the CPU count)",
    )
    bench.add_argument("--executor", choices=("local", "dask"), default="local")
    bench.add_argument("--scheduler", help="Dask scheduler address for --executor dask")
    bench.add_argument("--out", type=Path, default=None, help="default: out/bench")
    bench.add_argument(
        "--resume",
        type=Path,
        metavar="DIR",
        help="finish an interrupted bench: run only the episodes DIR/results.csv lacks",
    )
    bench.add_argument("--json", action="store_true", help="print summary.json on stdout")
    bench.add_argument("--speed", action="store_true", help="measure speed instead")

    stress = sub.add_parser("stress", help="random worlds, every controller, failure counts")
    stress.add_argument("--episodes", type=_count_positive, default=200)
    stress.add_argument("--seed", type=_seed, default=0, help="world k is drawn from [S, k]")
    stress.add_argument("--controllers", nargs="+", default=None, metavar="NAME")
    stress.add_argument("--out", type=Path, help="save each failing world here as a scenario")
    stress.add_argument("--json", action="store_true", help="print the counts as one object")

    play = sub.add_parser("play", help="drive the player yourself in a window")
    play.add_argument("scenario", help="scenario file, bundled name or MovingAI .map")
    play.add_argument("--controller", help="controller name (see `pathfollow list`)")
    play.add_argument("--seed", type=_seed, help="episode seed (default: scenario.seed)")
    play.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    play.add_argument("--scale", type=_positive_float, default=DEFAULT_SCALE)
    play.add_argument("--fps", type=_positive_float, default=60.0, help="window frame rate")
    play.add_argument(
        "--screenshots",
        type=Path,
        default=Path("."),
        help="directory for K screenshots (default: here)",
    )
    _map_options(play)

    imp = sub.add_parser("import-map", help="write a scenario from a MovingAI map")
    imp.add_argument("map", type=Path, help="a MovingAI .map file")
    _map_options(imp)
    imp.add_argument("-o", "--output", type=Path, required=True, help="scenario file to write")

    path = sub.add_parser("path", help="shortest octile path on a MovingAI map (grid A*)")
    path.add_argument("map", type=Path, help="a MovingAI .map file")
    path.add_argument("cells", nargs="*", type=int, metavar="N", help="SX SY GX GY")
    path.add_argument("--scen", type=Path, help="check every problem of a .scen file")
    return parser


# ----------------------------------------------------------------------------- outputs


def _check_writable_file(path: Path, flag: str) -> None:
    parent = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise BadInput(f"{flag} {path}: is a directory")
    if not parent.is_dir():
        raise BadInput(f"{flag} {path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise BadInput(f"{flag} {path}: not writable")


def _check_writable_dir(path: Path, flag: str) -> None:
    if path.exists() and not path.is_dir():
        raise BadInput(f"{flag} {path}: exists and is not a directory")
    probe = path
    while not probe.exists():
        probe = probe.parent
    if not os.access(probe, os.W_OK):
        raise BadInput(f"{flag} {path}: not writable")


# ----------------------------------------------------------------------------- commands


def _cmd_run(args: argparse.Namespace) -> int:
    from pathfollow.episode.runner import FrameOptions, controller_for, run_episode

    overrides = list(args.set)
    if args.boids is not None:
        overrides.append(f"flock.count={args.boids}")
    if args.time_limit is not None:
        overrides.append(f"scenario.time_limit={args.time_limit}")
    scenario = load_any(args.scenario, overrides, args.scen, args.index, args.cell)
    controller = controller_for(scenario, args.controller)
    for flag, path in (("--gif", args.gif), ("--trace", args.trace)):
        if path is not None:
            _check_writable_file(path, flag)
    if args.frames is not None:
        _check_writable_dir(args.frames, "--frames")

    frames = None
    renderer = gif = frame_dir = None
    if args.gif is not None or args.frames is not None:
        from pathfollow.viz import render

        every = max(1, round(1.0 / (args.fps * scenario.dt)))
        hidden = set(args.hide)
        renderer = render.Renderer(
            scenario, scale=args.scale, overlays=frozenset(o for o in OVERLAYS if o not in hidden)
        )
        if args.gif is not None:
            gif = render.GifWriter(renderer.size, every * scenario.dt)
        if args.frames is not None:
            args.frames.mkdir(parents=True, exist_ok=True)
            frame_dir = render.FrameDirWriter(args.frames)

        def sink(frame: object) -> None:
            assert renderer is not None
            renderer.draw(frame)  # type: ignore[arg-type]
            if gif is not None:
                gif.add(renderer.indexed_bytes())
            if frame_dir is not None:
                frame_dir.add(renderer)

        frames = FrameOptions(sink, every)

    result, recorder = run_episode(
        scenario, controller, args.seed, record_trace=args.trace is not None, frames=frames
    )
    if gif is not None:
        gif.save(args.gif)
    if args.trace is not None:
        atomic_write_text(args.trace, recorder.trace_csv())

    if args.json:
        print(json.dumps(result.to_json()))
    else:
        outcome = (
            f"reached in {result.time_to_target:.2f} s"
            if result.reached
            else f"not reached (distance {result.final_distance:.2f} at {result.sim_time:.1f} s)"
        )
        print(f"{result.scenario} / {result.controller} / seed {result.seed}: {outcome}")
        print(
            f"  path {result.path_length:.2f} units, max penetration {result.max_penetration:.4f}, "
            f"tunnelled {'yes' if result.tunnelled else 'no'}, "
            f"realtime x{result.realtime_factor:.0f}, "
            f"decision median {result.decision_ms_median:.4f} ms"
        )
        for label, path in (("gif", args.gif), ("frames", args.frames), ("trace", args.trace)):
            if path is not None:
                print(f"  {label}: {path}")
    return EXIT_OK


def _cmd_check(args: argparse.Namespace) -> int:
    status = EXIT_OK
    for name in args.scenarios:
        try:
            load_scenario(name)
        except ScenarioError as exc:
            for problem in exc.problems:
                print(problem, file=sys.stderr)
            status = EXIT_BAD_INPUT
        else:
            print(f"{name}: ok")
    return status


def _cmd_list(args: argparse.Namespace) -> int:
    for name in controller_names():
        make_controller(name)  # every registered name must construct
        print(f"controller\t{name}")
    for path in bundled_scenarios():
        print(f"scenario\t{path.stem}\t{path}")
    return EXIT_OK


def _cmd_play(args: argparse.Namespace) -> int:
    from pathfollow.episode.runner import controller_for
    from pathfollow.viz import render

    if not render.display_available():
        raise BadInput(
            "play needs a display: none found (no DISPLAY or WAYLAND_DISPLAY); "
            "set SDL_VIDEODRIVER to choose a video driver yourself"
        )
    scenario = load_any(args.scenario, list(args.set), args.scen, args.index, args.cell)
    controller = controller_for(scenario, args.controller).name
    _check_writable_dir(args.screenshots, "--screenshots")
    print(render.PLAY_HELP)
    session = render.play(
        scenario, controller, args.seed, args.scale, args.fps, screenshot_dir=args.screenshots
    )
    print(
        f"{session.frames} frames, {session.steps} steps; "
        f"{'reached' if session.reached else 'not reached'} at the end"
    )
    return EXIT_OK


def _cmd_import_map(args: argparse.Namespace) -> int:
    from pathfollow.io.mapimport import import_map, to_toml

    _check_writable_file(args.output, "-o")
    scenario, raw = import_map(args.map, args.scen, args.index, args.cell)
    atomic_write_text(args.output, to_toml(raw))
    print(
        f"{args.output}: {scenario.name}, {len(scenario.walls)} walls, "
        f"{scenario.size[0]:g} x {scenario.size[1]:g} units"
    )
    return EXIT_OK


def _cmd_path(args: argparse.Namespace) -> int:
    from pathfollow.io.movingai import check_problems, load_map, load_scen

    grid_map = load_map(args.map)
    if args.scen is not None:
        if args.cells:
            raise BadInput("path: give either SX SY GX GY or --scen, not both")
        problems = load_scen(args.scen)
        matched, total, worst = check_problems(grid_map, problems)
        print(f"matched {matched} / {total}, worst relative error {worst:.3g}")
        return EXIT_OK
    if len(args.cells) != 4:
        raise BadInput(f"path: expected SX SY GX GY (4 integers), got {len(args.cells)}")
    sx, sy, gx, gy = args.cells
    length = grid_map.shortest((sx, sy), (gx, gy))
    print(f"{length!r}" if math.isfinite(length) else "inf")
    return EXIT_OK


RESUME_CONFLICTS = ("scenarios", "controllers", "boids", "runs", "seed", "latency", "out")


def _cmd_bench(args: argparse.Namespace) -> int:
    from pathfollow.experiments import bench

    if args.resume is not None:
        return _bench_resume(args)
    out = args.out or Path("out/bench")
    _check_writable_dir(out, "--out")
    if args.speed:
        rows = bench.speed(args.boids or bench.SPEED_BOIDS, out)
        print(
            json.dumps(rows) if args.json else bench.speed_markdown(rows),
            end="\n" if args.json else "",
        )
        return EXIT_OK
    controllers = args.controllers or list(bench.DEFAULT_CONTROLLERS)
    for name in controllers:
        make_controller(name)  # unknown names are bad input, before anything runs
    scenarios = args.scenarios or list(bench.DEFAULT_SCENARIOS)
    for name in scenarios:
        for spec in bench.expand(name):
            bench.load_spec(spec)  # validate every scenario before anything runs
    experiment = (
        scenarios,
        controllers,
        args.boids or list(bench.DEFAULT_BOIDS),
        args.runs or bench.DEFAULT_RUNS,
        0 if args.seed is None else args.seed,
        args.latency or "ideal",
    )
    jobs = bench.plan(*experiment)
    return _bench_finish(
        args,
        out,
        lambda: bench.run_bench(
            jobs,
            out,
            args.jobs or bench.default_jobs(),
            args.executor,
            args.scheduler,
            experiment=bench.experiment_of(*experiment),
        ),
    )


def _bench_resume(args: argparse.Namespace) -> int:
    from pathfollow.experiments import bench

    given = [k for k in RESUME_CONFLICTS if getattr(args, k) is not None] + (
        ["speed"] if args.speed else []
    )
    if given:
        raise BadInput(
            f"--resume takes the experiment from {args.resume}/{bench.MANIFEST}; drop --{given[0]}"
        )
    _check_writable_dir(args.resume, "--resume")
    return _bench_finish(
        args,
        args.resume,
        lambda: bench.resume(
            args.resume, args.jobs or bench.default_jobs(), args.executor, args.scheduler
        ),
    )


def _bench_finish(args: argparse.Namespace, out: Path, work: Any) -> int:
    """Run the bench, turning an interruption into a one-line note on how to go on."""
    from pathfollow.experiments import bench

    try:
        summary = work()
    except KeyboardInterrupt:
        print(
            f"pathfollow: interrupted; finished episodes are in {out}/results.csv; "
            f"continue with: pathfollow bench --resume {out}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    except ValueError as exc:  # ResumeError included
        raise BadInput(str(exc)) from None
    if args.json:
        print(json.dumps(summary))
    else:
        print(bench.summary_markdown(summary), end="")
        print(f"results: {out}/results.csv, summary.json, summary.md, plot.png")
    return EXIT_OK


def _cmd_stress(args: argparse.Namespace) -> int:
    from pathfollow.experiments.bench import Progress
    from pathfollow.experiments.stress import run_stress

    controllers = args.controllers or controller_names()
    for name in controllers:
        make_controller(name)
    if args.out is not None:
        _check_writable_dir(args.out, "--out")
        args.out.mkdir(parents=True, exist_ok=True)
    progress = Progress(args.episodes)
    report = run_stress(args.episodes, args.seed, controllers, args.out, progress)
    if args.json:
        print(json.dumps(report.to_json()))
    else:
        for key, value in report.to_json().items():
            if key not in ("failures", "rss_samples_mb"):
                print(f"{key}\t{value}")
        for failure in report.failures:
            print(f"failure\t{json.dumps(failure)}")
    return EXIT_OK if report.clean else EXIT_INTERNAL


COMMANDS = {
    "run": _cmd_run,
    "bench": _cmd_bench,
    "stress": _cmd_stress,
    "import-map": _cmd_import_map,
    "play": _cmd_play,
    "check": _cmd_check,
    "list": _cmd_list,
    "path": _cmd_path,
}


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    interrupt.install()  # Ctrl-C and SIGTERM stop at the next step, never mid-callback
    try:
        return COMMANDS[args.command](args)
    except ScenarioError as exc:
        for problem in exc.problems:
            print(problem, file=sys.stderr)
        return EXIT_BAD_INPUT
    except (UnknownControllerError, BadInput, MovingAIError) as exc:
        print(f"pathfollow: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("pathfollow: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # an internal error: one line, traceback only on request
        if os.environ.get("PATHFOLLOW_DEBUG"):
            raise
        print(
            f"pathfollow: internal error: {type(exc).__name__}: {exc} "
            "(set PATHFOLLOW_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
