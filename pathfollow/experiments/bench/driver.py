"""The bench from plan to output files: `run_bench` and `resume`.

Outputs (in `out`, formats in docs/cli.md, `pathfollow bench`): bench.json (the
experiment, written before the first episode), results.csv (one row per episode,
appended as each episode finishes), summary.json, paired.json, difficulty.json,
difficulty_bins.json, summary.md (the paper-style table beside the published one) and
plot.png. One bench at a time writes a directory (`outdir.locked`), and a new bench
never writes over an earlier one's outputs unless told to (`force`).

Interruption and resumption: Ctrl-C (or SIGTERM) stops the run; every finished episode
is already on disk, and a half-written last line, should the process die mid-write, is
dropped when the run resumes. `resume(out)` reads bench.json, refuses if a scenario file
changed since, runs only the jobs with no row in results.csv and summarizes all rows in
the plan's order, so the summary equals an uninterrupted run's (wall-clock fields
aside): CSV floats are written with repr and read back bit for bit.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pathfollow.base import interrupt
from pathfollow.base.errors import InputError
from pathfollow.experiments.bench.bins import difficulty_bins
from pathfollow.experiments.bench.executors import make_executor, run_jobs
from pathfollow.experiments.bench.outdir import RESULTS, locked, make_dir, refuse_or_clear
from pathfollow.experiments.bench.planning import MANIFEST, Job, load_experiment
from pathfollow.experiments.bench.plotting import plot
from pathfollow.experiments.bench.progress import Progress
from pathfollow.experiments.bench.report import summarize, write_summary
from pathfollow.experiments.bench.results import (
    CsvAppender,
    job_key,
    kept_rows,
    read_results,
    row_key,
)
from pathfollow.io.atomic import atomic_write_json


def run_bench(
    jobs: Sequence[Job],
    out: Path,
    workers: int = 1,
    executor_kind: str = "local",
    scheduler: str | None = None,
    experiment: dict[str, Any] | None = None,
    force: bool = False,
) -> list[dict[str, Any]]:
    """Run `jobs`, write every output file into `out`, return the summary groups.

    Holds `out` locked throughout (`outdir.locked`). A directory that holds an earlier
    bench's outputs is refused, or with `force` cleared first (`outdir.refuse_or_clear`);
    then `experiment` goes to bench.json and results.csv starts afresh."""
    make_dir(out)
    with locked(out):
        refuse_or_clear(out, force)
        if experiment is not None:
            atomic_write_json(out / MANIFEST, experiment)
        return _run(jobs, out, workers, executor_kind, scheduler, (), append=False)


def resume(
    out: Path, workers: int = 1, executor_kind: str = "local", scheduler: str | None = None
) -> list[dict[str, Any]]:
    """Finish the bench in `out`: run only the planned episodes results.csv lacks.

    Never drops a row: every row stays in the file (those the plan does not name are
    left out of the summary), and a results.csv none of whose rows the plan names is
    refused. A missing or empty results.csv starts afresh, with a note on stderr."""
    if not out.is_dir():
        load_experiment(out)  # its "not found (is DIR a bench output directory?)"
    with locked(out):
        _, jobs = load_experiment(out)
        path = out / RESULTS
        rows = read_results(path) if path.exists() else None
        if rows is None or path.stat().st_size == 0:
            why = "missing" if rows is None else "empty"
            print(f"pathfollow: {path} is {why}: starting the bench afresh", file=sys.stderr)
            return _run(jobs, out, workers, executor_kind, scheduler, (), append=False)
        kept = kept_rows(jobs, rows)
        if rows and not kept:
            first = rows[0]
            raise InputError.single(
                str(path),
                None,
                f"none of its {len(rows)} rows is an episode of the experiment in "
                f"{out / MANIFEST} (row 2 is {first['scenario_file']}, "
                f"{first['controller']}, {first['boids']} boids, seed {first['seed']}, "
                f"{first['latency']}); nothing was run and the file is kept as it is",
            )
        return _run(jobs, out, workers, executor_kind, scheduler, kept, append=True)


def _run(
    jobs: Sequence[Job],
    out: Path,
    workers: int,
    executor_kind: str,
    scheduler: str | None,
    kept: Sequence[dict[str, Any]],
    append: bool,
) -> list[dict[str, Any]]:
    """Run the jobs `kept` does not cover, appending their rows to results.csv, then
    write the summary files over every planned row in plan order."""
    rows_by_key = {row_key(row): row for row in kept}
    todo = [job for job in jobs if job_key(job) not in rows_by_key]
    appender = CsvAppender(out / RESULTS, append=append)
    progress = Progress(len(jobs))
    progress.done = len(jobs) - len(todo)

    def on_row(row: dict[str, Any]) -> None:
        appender(row)
        progress(row)

    try:
        if executor_kind == "local" and workers <= 1:
            fresh = run_jobs(todo, None, on_row)
        else:
            executor, shutdown = make_executor(executor_kind, workers, scheduler)
            finished = False
            try:
                fresh = run_jobs(todo, executor, on_row)
                finished = True
            finally:
                shutdown(not finished)  # on a failure or Ctrl-C, stop the workers now
    finally:
        appender.close()
    rows_by_key.update((job_key(job), row) for job, row in zip(todo, fresh, strict=True))
    rows = [rows_by_key[job_key(job)] for job in jobs]
    interrupt.check()  # a Ctrl-C during the last episode: stop before the summaries
    summary = summarize(rows)
    try:
        write_summary(summary, out, rows)
        interrupt.check()
        plot(summary, out / "plot.png", difficulty_bins(rows))
    except OSError as exc:  # a full disk: every row is safe in results.csv
        raise InputError.single(
            str(out),
            None,
            f"cannot write the summary files: {exc.strerror}; every episode is in "
            f"{RESULTS}: free some space, then run: pathfollow bench --resume {out}",
        ) from None
    return summary
