"""`pathfollow bench` and `pathfollow stress`: many episodes.

Everything a bench needs is checked before the first episode: flag combinations,
output directories, controller names and every scenario. `--resume` conflicts in the
manifest or results file are raised as InputError by pathfollow.experiments.bench; any
other exception during a bench (a ValueError included) is an internal error.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pathfollow.base.errors import InputError
from pathfollow.cli.common import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, check_writable_dir

RESUME_CONFLICTS = (
    "scenarios",
    "suite",
    "controllers",
    "boids",
    "runs",
    "seed",
    "latency",
    "mode",
    "out",
)


def _check_executor(args: argparse.Namespace) -> None:
    if args.executor != "dask":
        return
    if importlib.util.find_spec("distributed") is None:
        raise InputError.message(
            "--executor dask needs the optional extra: pip install 'pathfollow[dask]'"
        )
    if not args.scheduler:
        raise InputError.message("--executor dask needs --scheduler ADDRESS (e.g. tcp://host:8786)")


def cmd_bench(args: argparse.Namespace) -> int:
    """`pathfollow bench`: a subcommand (pathfollow.cli.bench), or without one the
    experiment of `bench run`, or a deprecated `--speed`/`--scaling` form."""
    if args.bench_command not in (None, "run"):
        from pathfollow.cli.bench import command

        return command(args.bench_command)(args)
    if args.bench_command is None and (
        args.speed or args.scaling or args.quick or args.movingai is not None
    ):
        return _deprecated_measurement(args)
    return _experiment(args)


def _deprecated_measurement(args: argparse.Namespace) -> int:
    """`bench --speed` and `bench --scaling`, as they were: checked as they were, then
    run as `bench speed` and `bench scaling`, with one line on stderr saying so."""
    from pathfollow.cli.bench import command
    from pathfollow.cli.bench_parser import DEPRECATED

    if args.resume is not None:
        return _bench_resume(args)  # which refuses them
    if args.quick and not (args.scaling or args.speed):
        raise InputError.message("bench: --quick applies to --speed and --scaling only")
    if args.movingai is not None and not args.speed:
        raise InputError.message("bench: --movingai applies to --speed only")
    if args.html and (args.speed or args.scaling):
        raise InputError.message("bench: --html applies to an experiment, not --speed or --scaling")
    if args.speed and args.scaling:
        raise InputError.message("bench: give --speed or --scaling, not both")
    if args.force and (args.speed or args.scaling):
        raise InputError.message(
            "bench: --force applies to an experiment, not --speed or --scaling"
        )
    flag = "--scaling" if args.scaling else "--speed"
    name = DEPRECATED[flag]
    print(f"pathfollow: bench {flag} is deprecated: use pathfollow bench {name}", file=sys.stderr)
    return command(name)(args)


def _experiment(args: argparse.Namespace) -> int:
    """`bench run`: every input checked, then the experiment, or its resume."""
    from pathfollow.agents.controllers import make_controller
    from pathfollow.experiments import bench
    from pathfollow.experiments.worlds import resolve_world

    if args.resume is not None:
        return _bench_resume(args)
    out = args.out or Path("out/bench")
    check_writable_dir(out, "--out")
    _check_executor(args)
    controllers = args.controllers or list(bench.DEFAULT_CONTROLLERS)
    scenarios = args.scenarios or list(bench.DEFAULT_SCENARIOS)
    runs, boids = args.runs or bench.DEFAULT_RUNS, args.boids or list(bench.DEFAULT_BOIDS)
    if args.suite is not None:  # families x difficulties; the seeds are the worlds
        from pathfollow.model.controller_names import available

        if args.scenarios:
            raise InputError.message("bench: give --scenarios or --suite, not both")
        scenarios = bench.suite_specs(args.suite)
        _, _, instances, suite_controllers = bench.SUITES[args.suite]
        controllers = args.controllers or [c for c in suite_controllers if available(c)]
        runs, boids = args.runs or instances, args.boids or [70]
    for name in controllers:
        make_controller(name)  # unknown names are bad input, before anything runs
    for name in scenarios:
        for spec in bench.expand(name):
            resolve_world(spec)  # validate every scenario before anything runs
    experiment = (
        scenarios,
        controllers,
        boids,
        runs,
        0 if args.seed is None else args.seed,
        args.latency or "ideal",
        args.mode or "",
    )
    jobs = bench.plan(*experiment)
    _warn_jobs(args)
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
            force=args.force,
        ),
    )


def _warn_jobs(args: argparse.Namespace) -> None:
    """One line on stderr when local workers outnumber the CPUs: each holds its own
    copy of the simulation in memory, and the extra ones add no speed."""
    from pathfollow.experiments.bench import default_jobs

    cpus = default_jobs()
    if args.executor == "local" and args.jobs is not None and args.jobs > cpus:
        print(
            f"pathfollow: warning: --jobs {args.jobs} is more than the {cpus} CPUs; "
            "the extra workers add memory, not speed",
            file=sys.stderr,
        )


def _bench_resume(args: argparse.Namespace) -> int:
    from pathfollow.experiments import bench

    given = [k for k in RESUME_CONFLICTS if getattr(args, k) is not None] + [
        flag
        for flag in ("speed", "scaling", "quick", "movingai", "force")
        if getattr(args, flag, None)
    ]
    if given:
        raise InputError.message(
            f"--resume takes the experiment from {args.resume}/{bench.MANIFEST}; drop --{given[0]}"
        )
    _check_executor(args)
    check_writable_dir(args.resume, "--resume")
    _warn_jobs(args)
    return _bench_finish(
        args,
        args.resume,
        lambda: bench.resume(
            args.resume, args.jobs or bench.default_jobs(), args.executor, args.scheduler
        ),
    )


def _bench_finish(args: argparse.Namespace, out: Path, work: Callable[[], Any]) -> int:
    """Run the bench, turning an interruption into a one-line note on how to go on.
    The directory is held locked (`bench.locked`) from before the first file is written
    to after the last, report.html included. InputError (a `--resume` conflict, a
    directory in use or holding an earlier bench) and internal errors go up to `main`."""
    from pathfollow.experiments import bench

    report = None
    if args.resume is None:
        bench.make_dir(out)
    try:
        with bench.locked(out):
            summary = work()
            if args.html:
                from pathfollow.viz.bench_report import write_bench_report

                report = write_bench_report(out)
    except KeyboardInterrupt:
        print(
            f"pathfollow: interrupted; finished episodes are in {out}/results.csv; "
            f"continue with: pathfollow bench --resume {out}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    if args.json:
        print(json.dumps(summary))
    else:
        print(bench.summary_markdown(summary), end="")
        print(
            f"results: {out}/results.csv, summary.json, paired.json, difficulty.json, "
            "difficulty_bins.json, summary.md, plot.png"
        )
        if report is not None:
            print(f"report: {report} (replays in {report.parent}/replays/)")
    return EXIT_OK


def cmd_stress(args: argparse.Namespace) -> int:
    from pathfollow.agents.controllers import controller_names, make_controller
    from pathfollow.experiments.bench import Progress
    from pathfollow.experiments.stress import run_stress

    controllers = args.controllers or controller_names()
    for name in controllers:
        make_controller(name)  # unknown names are bad input, before anything runs
    if args.out is not None:
        check_writable_dir(args.out, "--out")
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
    return EXIT_OK if report.clean else EXIT_FAILED
