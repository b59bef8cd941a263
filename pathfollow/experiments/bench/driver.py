"""The bench from plan to output files: `run_bench` and `resume`.

Outputs (in `out`, formats in docs/cli.md, `pathfollow bench`): bench.json (the
experiment, written before the first episode), results.csv (one row per episode,
appended and flushed as each episode finishes), summary.json, paired.json,
difficulty.json, difficulty_bins.json, summary.md (the paper-style table beside the
published one) and plot.png.

Interruption and resumption: Ctrl-C (or SIGTERM) stops the run; every finished episode
is already on disk, and a half-written last line, should the process die mid-write, is
dropped when the run resumes. `resume(out)` reads bench.json, refuses if a scenario file
changed since, runs only the jobs with no row in results.csv and summarizes all rows in
the plan's order, so the summary equals an uninterrupted run's (wall-clock fields
aside): CSV floats are written with repr and read back bit for bit.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pathfollow.experiments.bench.bins import difficulty_bins
from pathfollow.experiments.bench.executors import make_executor, run_jobs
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
from pathfollow.io.atomic import atomic_write_text


def run_bench(
    jobs: Sequence[Job],
    out: Path,
    workers: int = 1,
    executor_kind: str = "local",
    scheduler: str | None = None,
    experiment: dict[str, Any] | None = None,
    kept: Sequence[dict[str, Any]] = (),
) -> list[dict[str, Any]]:
    """Run `jobs`, write every output file into `out`, return the summary groups.

    A new run writes `experiment` to bench.json and starts results.csv afresh; a
    resumed one (see `resume`) passes the rows already `kept`, which stay in the file,
    and runs only the jobs they do not cover."""
    out.mkdir(parents=True, exist_ok=True)
    if experiment is not None:
        atomic_write_text(out / MANIFEST, json.dumps(experiment, indent=2) + "\n")
    rows_by_key = {row_key(row): row for row in kept}
    todo = [job for job in jobs if job_key(job) not in rows_by_key]
    appender = CsvAppender(out / "results.csv", append=bool(kept))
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
            try:
                fresh = run_jobs(todo, executor, on_row)
            finally:
                shutdown()
    finally:
        appender.close()
    rows_by_key.update((job_key(job), row) for job, row in zip(todo, fresh, strict=True))
    rows = [rows_by_key[job_key(job)] for job in jobs]
    summary = summarize(rows)
    write_summary(summary, out, rows)
    plot(summary, out / "plot.png", difficulty_bins(rows))
    return summary


def resume(
    out: Path, workers: int = 1, executor_kind: str = "local", scheduler: str | None = None
) -> list[dict[str, Any]]:
    """Finish the bench in `out`: run only the episodes results.csv lacks."""
    _, jobs = load_experiment(out)
    kept = kept_rows(jobs, read_results(out / "results.csv"))
    return run_bench(jobs, out, workers, executor_kind, scheduler, kept=kept)
