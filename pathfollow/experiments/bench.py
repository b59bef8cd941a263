"""Experiments: scenarios x controllers x boid counts x paired seeds (contracts.md, 4).

The default reproduces the paper's Tables 2 and 3 (Harsadi et al. 2021): the bundled
moving and complex environments, controllers pf, dpc and astar, 70 and 90 boids, 100
runs each. Seeds S .. S+runs-1 are shared by every controller (paired seeds: the same
seed gives every controller the same world and the same flock), so differences
between controllers are not differences of luck.

Each episode is an independent job (`run_job`), so the same list of jobs runs serially,
on a local process pool, or on a Dask cluster through `distributed`'s
concurrent.futures executor, with identical results (wall-clock fields aside). Means
carry a 95% confidence interval from Student's t over the reached runs.

Outputs (in `out`): bench.json (the experiment, written before the first episode),
results.csv (one row per episode, appended and flushed as each episode finishes),
summary.json, summary.md (the paper-style table beside the published one) and
plot.png.

Interruption and resumption: Ctrl-C (or SIGTERM) stops the run; every finished episode
is already on disk, and a half-written last line, should the process die mid-write, is
dropped when the run resumes. `resume(out)` reads bench.json, refuses if a scenario file
changed since, runs only the jobs with no row in results.csv and summarizes all rows in
the plan's order, so the summary equals an uninterrupted run's (wall-clock fields
aside): CSV floats are written with repr and read back bit for bit.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import signal
import statistics
import sys
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from dataclasses import astuple, dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from pathfollow.base import interrupt
from pathfollow.episode.metrics import EpisodeResult
from pathfollow.episode.runner import run_episode
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.io.atomic import atomic_write, atomic_write_text
from pathfollow.model.scenario import Scenario, load_scenario, resolve_scenario_path

DEFAULT_SCENARIOS = ("moving", "complex")
DEFAULT_CONTROLLERS = ("pf", "dpc", "astar")
DEFAULT_BOIDS = (70, 90)
DEFAULT_RUNS = 100

# The paper's published means (s), Tables 2 and 3: {environment: {(boids, controller): t}}.
PAPER_TABLES: dict[str, dict[tuple[int | None, str], float]] = {
    "moving": {
        (None, "astar"): 9.906526,
        (70, "dpc"): 7.63544436,
        (70, "pf"): 6.98441418,
        (90, "dpc"): 7.5867491,
        (90, "pf"): 6.83753357,
    },
    "complex": {
        (None, "astar"): 10.25322,
        (70, "dpc"): 8.7916366,
        (70, "pf"): 7.43820206,
        (90, "dpc"): 8.0455804,
        (90, "pf"): 7.13606387,
    },
}

RESULT_FIELDS = [*EpisodeResult.__dataclass_fields__, "lower_bound", "latency", "scenario_file"]
TIMING_FIELDS = {"decision_ms_median", "decision_ms_p95", "wall_s", "realtime_factor"}

# Student's t, two-sided 95%, by degrees of freedom (1..30); 1.96 beyond.
_T95 = (
    12.706,
    4.303,
    3.182,
    2.776,
    2.571,
    2.447,
    2.365,
    2.306,
    2.262,
    2.228,
    2.201,
    2.179,
    2.160,
    2.145,
    2.131,
    2.120,
    2.110,
    2.101,
    2.093,
    2.086,
    2.080,
    2.074,
    2.069,
    2.064,
    2.060,
    2.056,
    2.052,
    2.048,
    2.045,
    2.042,
)


@dataclass(frozen=True)
class Job:
    scenario_file: str
    controller: str
    boids: int
    seed: int
    latency: str


WAKE_S = 0.2  # s: how often the waiting parent looks for a Ctrl-C
MAP_PROBLEM = "#"  # separates map, .scen file and index in a map-problem spec


def expand(spec: str) -> list[str]:
    """Scenario specs for one --scenarios entry: a scenario file or bundled name as it
    is, and a MovingAI .scen file as one `MAP#SCEN#INDEX` spec per problem (the map is
    found beside the .scen file by its base name)."""
    if not spec.endswith(".scen"):
        return [str(resolve_scenario_path(spec))]
    from pathfollow.io.movingai import load_scen

    scen = Path(spec)
    problems = load_scen(scen)
    return [
        f"{scen.parent / Path(p.map_name).name}{MAP_PROBLEM}{scen}{MAP_PROBLEM}{i}"
        for i, p in enumerate(problems)
    ]


def load_spec(spec: str, overrides: Sequence[str] = ()) -> Scenario:
    """The scenario a spec names (see `expand`), with overrides applied."""
    if MAP_PROBLEM not in spec:
        return load_scenario(spec, overrides)
    from pathfollow.io.mapimport import import_map
    from pathfollow.model.scenario import apply_overrides, parse_scenario

    map_path, scen, index = spec.split(MAP_PROBLEM)
    _, raw = import_map(map_path, scen, int(index))
    apply_overrides(raw, overrides, spec)
    return parse_scenario(raw, spec)


def plan(
    scenarios: Sequence[str],
    controllers: Sequence[str],
    boids: Sequence[int],
    runs: int,
    seed: int,
    latency: str,
) -> list[Job]:
    """Every episode of the experiment, in a fixed order."""
    files = [f for s in scenarios for f in expand(s)]
    return [
        Job(f, c, b, s, latency)
        for f in files
        for b in boids
        for c in controllers
        for s in range(seed, seed + runs)
    ]


@lru_cache(maxsize=64)
def _lower_bound(scenario_file: str) -> float | None:
    return lower_bound_time(load_spec(scenario_file))


def run_job(job: Job) -> dict[str, Any]:
    """One episode as a results.csv row (a plain dict, so it pickles to any worker)."""
    scenario = load_spec(job.scenario_file, [f"flock.count={job.boids}"])
    result, _ = run_episode(scenario, job.controller, job.seed, latency=job.latency)
    row = result.to_json()
    row["lower_bound"] = _lower_bound(job.scenario_file)
    row["latency"] = job.latency
    row["scenario_file"] = job.scenario_file
    return row


def make_executor(
    kind: str, jobs: int, scheduler: str | None
) -> tuple[Executor, Callable[[], None]]:
    """An executor and its shutdown. `dask` needs `pathfollow[dask]` and a scheduler."""
    if kind == "local":
        pool = ProcessPoolExecutor(max_workers=jobs, initializer=_ignore_interrupts)
        return pool, lambda: pool.shutdown(cancel_futures=True)
    if kind == "dask":
        try:
            from distributed import Client
        except ImportError:
            raise ValueError(
                "--executor dask needs the optional extra: pip install 'pathfollow[dask]'"
            ) from None
        if not scheduler:
            raise ValueError("--executor dask needs --scheduler ADDRESS (e.g. tcp://host:8786)")
        client = Client(scheduler)  # type: ignore[no-untyped-call]
        return client.get_executor(), client.close  # type: ignore[no-untyped-call]
    raise ValueError(f"unknown executor {kind!r} (valid: local, dask)")


def _ignore_interrupts() -> None:
    """Worker initializer: Ctrl-C reaches the whole process group, and only the parent
    should act on it (it cancels what is queued and keeps what has finished)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_jobs(
    jobs: Sequence[Job], executor: Executor | None, on_row: Callable[[dict[str, Any]], None]
) -> list[dict[str, Any]]:
    """Run every job (serially when `executor` is None) and hand each row to `on_row` as
    soon as its episode finishes; the returned rows are in job order."""
    if executor is None:
        rows = []
        for job in jobs:
            rows.append(run_job(job))
            on_row(rows[-1])
        return rows
    futures: dict[Future[dict[str, Any]], int] = {
        executor.submit(run_job, job): i for i, job in enumerate(jobs)
    }
    done: dict[int, dict[str, Any]] = {}
    pending = set(futures)
    while pending:
        finished, pending = wait(pending, timeout=WAKE_S, return_when=FIRST_COMPLETED)
        for fut in sorted(finished, key=futures.__getitem__):
            done[futures[fut]] = fut.result()
            on_row(done[futures[fut]])
        interrupt.check()
    return [done[i] for i in range(len(jobs))]


# ----------------------------------------------------------------------------- summary


def ci95(values: Sequence[float]) -> float:
    """Half-width of the 95% confidence interval of the mean (Student's t)."""
    n = len(values)
    if n < 2:
        return math.nan
    t = _T95[n - 2] if n - 1 <= len(_T95) else 1.96
    return t * statistics.stdev(values) / math.sqrt(n)


def summarize(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    groups: dict[tuple[str, str, int, str], list[dict[str, Any]]] = {}
    for row in rows:
        key = (row["scenario"], row["controller"], int(row["boids"]), row["latency"])
        groups.setdefault(key, []).append(row)
    summary = []
    for (scenario, controller, boids, latency), members in groups.items():
        times = [float(r["time_to_target"]) for r in members if r["reached"]]
        ratios = [
            float(r["time_to_target"]) / float(r["lower_bound"])
            for r in members
            if r["reached"] and r["lower_bound"]
        ]
        summary.append(
            {
                "scenario": scenario,
                "controller": controller,
                "boids": boids,
                "latency": latency,
                "runs": len(members),
                "reached_rate": len(times) / len(members),
                "time_mean": statistics.fmean(times) if times else None,
                "time_ci95": ci95(times) if len(times) > 1 else None,
                "time_lb_ratio_mean": statistics.fmean(ratios) if ratios else None,
                "path_length_mean": statistics.fmean(float(r["path_length"]) for r in members),
                "decision_ms_median": statistics.median(
                    float(r["decision_ms_median"]) for r in members
                ),
                "max_penetration": max(float(r["max_penetration"]) for r in members),
            }
        )
    return summary


def _fmt(value: float | None, digits: int = 2) -> str:
    return (
        "-"
        if value is None or (isinstance(value, float) and math.isnan(value))
        else f"{value:.{digits}f}"
    )


def summary_markdown(summary: list[dict[str, Any]]) -> str:
    scenarios = list(dict.fromkeys(g["scenario"] for g in summary))
    columns = list(dict.fromkeys((g["boids"], g["controller"]) for g in summary))
    latencies = list(dict.fromkeys(g["latency"] for g in summary))
    by_key = {(g["scenario"], g["boids"], g["controller"], g["latency"]): g for g in summary}
    lines: list[str] = []
    head = " | ".join(f"{b} {c}" for b, c in columns)
    for latency in latencies:
        lines += [
            f"## Mean time to target (s) +- 95% CI, latency {latency}",
            "",
            f"| scenario | {head} |",
            "|---" * (len(columns) + 1) + "|",
        ]
        for s in scenarios:
            cells = []
            for b, c in columns:
                g = by_key.get((s, b, c, latency))
                cells.append(
                    "-"
                    if g is None or g["time_mean"] is None
                    else f"{g['time_mean']:.2f} +- {_fmt(g['time_ci95'])}"
                )
            lines.append(f"| {s} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += [
        "## The paper's published means (s), Tables 2 and 3",
        "",
        "| environment | A* | 70 DPC | 70 PF | 90 DPC | 90 PF |",
        "|---|---|---|---|---|---|",
    ]
    for env, table in PAPER_TABLES.items():
        vals = [
            table[(None, "astar")],
            table[(70, "dpc")],
            table[(70, "pf")],
            table[(90, "dpc")],
            table[(90, "pf")],
        ]
        lines.append(f"| {env} | " + " | ".join(f"{v:.2f}" for v in vals) + " |")
    for title, field, digits in (
        ("Success rate", "reached_rate", 2),
        ("Time / lower bound", "time_lb_ratio_mean", 2),
        ("Decision cost, median ms", "decision_ms_median", 4),
    ):
        for latency in latencies:
            lines += [
                "",
                f"## {title}, latency {latency}",
                "",
                f"| scenario | {head} |",
                "|---" * (len(columns) + 1) + "|",
            ]
            for s in scenarios:
                cells = [
                    _fmt(by_key[(s, b, c, latency)][field], digits)
                    if (s, b, c, latency) in by_key
                    else "-"
                    for b, c in columns
                ]
                lines.append(f"| {s} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot(summary: list[dict[str, Any]], path: Path) -> None:
    """Grouped bars of mean time with 95% whiskers; the paper's means as markers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    latencies = list(dict.fromkeys(g["latency"] for g in summary))
    scenarios = list(dict.fromkeys(g["scenario"] for g in summary))
    columns = list(dict.fromkeys((g["boids"], g["controller"]) for g in summary))
    fig, axes = plt.subplots(1, len(scenarios), figsize=(5.5 * len(scenarios), 4.2), squeeze=False)
    width = 0.8 / max(1, len(latencies))
    for ax, scenario in zip(axes[0], scenarios, strict=True):
        for li, latency in enumerate(latencies):
            xs, means, errs = [], [], []
            for ci, (b, c) in enumerate(columns):
                g = next(
                    (
                        g
                        for g in summary
                        if (g["scenario"], g["boids"], g["controller"], g["latency"])
                        == (scenario, b, c, latency)
                    ),
                    None,
                )
                if g is None or g["time_mean"] is None:
                    continue
                xs.append(ci + (li - (len(latencies) - 1) / 2) * width)
                means.append(g["time_mean"])
                errs.append(g["time_ci95"] or 0.0)
            ax.bar(xs, means, width * 0.95, yerr=errs, capsize=3, label=f"ours, {latency}")
        paper = PAPER_TABLES.get(scenario, {})
        px = [
            ci
            for ci, (b, c) in enumerate(columns)
            if (b, c) in paper or (c == "astar" and (None, "astar") in paper)
        ]
        py = [
            paper.get((b, c), paper.get((None, "astar"), math.nan))
            if c == "astar"
            else paper[(b, c)]
            for b, c in (columns[i] for i in px)
        ]
        ax.scatter(px, py, marker="D", color="black", zorder=5, label="paper")
        ax.set_xticks(range(len(columns)), [f"{c}\n{b} boids" for b, c in columns], fontsize=8)
        ax.set_title(scenario)
        ax.set_ylabel("mean time to target (s)")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110), sync=False)
    plt.close(fig)


# ----------------------------------------------------------------------------- driver


class Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, total: int) -> None:
        self.total, self.done = total, 0
        self.enabled = sys.stderr.isatty()

    def __call__(self, item: object) -> None:
        self.done += 1
        if self.enabled:
            filled = int(30 * self.done / max(1, self.total))
            sys.stderr.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total}")
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def _cell(value: Any) -> Any:
    """A CSV cell: empty for None, JSON for the per-follower list of a squad."""
    if value is None:
        return ""
    return json.dumps(value) if isinstance(value, list | dict) else value


class CsvAppender:
    """results.csv, one row per finished episode, flushed at once. `append` continues
    a file whose header and rows `read_results` has already checked."""

    def __init__(self, path: Path, append: bool = False) -> None:
        self.fh = path.open("a" if append else "w", newline="", encoding="utf-8")
        self.writer = csv.DictWriter(self.fh, fieldnames=RESULT_FIELDS)
        if not append:
            self.writer.writeheader()
        self.fh.flush()

    def __call__(self, row: dict[str, Any]) -> None:
        self.writer.writerow({k: _cell(row.get(k)) for k in RESULT_FIELDS})
        self.fh.flush()

    def close(self) -> None:
        self.fh.close()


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
    summary = summarize(rows_by_key[job_key(job)] for job in jobs)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    atomic_write_text(out / "summary.md", summary_markdown(summary))
    plot(summary, out / "plot.png")
    return summary


# ----------------------------------------------------------------------------- resume

MANIFEST = "bench.json"  # the experiment of an output directory
MANIFEST_FORMAT = 1
EXPERIMENT_KEYS = ("scenarios", "controllers", "boids", "runs", "seed", "latency")


class ResumeError(ValueError):
    """A directory that cannot be resumed; the message names the file and the reason."""


def job_key(job: Job) -> tuple[Any, ...]:
    return astuple(job)


def row_key(row: dict[str, Any]) -> tuple[Any, ...]:
    return (
        row["scenario_file"],
        row["controller"],
        int(row["boids"]),
        int(row["seed"]),
        row["latency"],
    )


def fingerprint(spec: str) -> str:
    """sha256 of the files behind a scenario spec (the map and .scen file of a problem)."""
    digest = hashlib.sha256()
    parts = spec.split(MAP_PROBLEM)[:2] if MAP_PROBLEM in spec else [spec]
    for part in parts:
        digest.update(Path(part).read_bytes())
    return digest.hexdigest()


def experiment_of(
    scenarios: Sequence[str],
    controllers: Sequence[str],
    boids: Sequence[int],
    runs: int,
    seed: int,
    latency: str,
) -> dict[str, Any]:
    """What bench.json records: the plan's inputs and a fingerprint of every file."""
    files = [f for s in scenarios for f in expand(s)]
    return {
        "format": MANIFEST_FORMAT,
        "scenarios": list(scenarios),
        "controllers": list(controllers),
        "boids": list(boids),
        "runs": runs,
        "seed": seed,
        "latency": latency,
        "fingerprints": {f: fingerprint(f) for f in dict.fromkeys(files)},
    }


def _cell_reader(annotation: str) -> Callable[[str], Any]:
    optional = annotation.endswith("| None")
    base = annotation.removesuffix("| None").strip()
    converters: dict[str, Callable[[str], Any]] = {
        "int": int,
        "float": float,
        "bool": lambda text: {"True": True, "False": False}[text],
        "str": str,
    }
    convert = converters.get(base, json.loads)
    return (lambda text: None if text == "" else convert(text)) if optional else convert


_READERS: dict[str, Callable[[str], Any]] = {
    **{name: _cell_reader(str(f.type)) for name, f in EpisodeResult.__dataclass_fields__.items()},
    "lower_bound": _cell_reader("float | None"),
    "latency": str,
    "scenario_file": str,
}


def read_results(path: Path) -> list[dict[str, Any]]:
    """The complete rows of a results.csv, typed as `run_job` returns them. A last line
    cut off mid-write (no newline) is dropped from the file itself."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ResumeError(f"{path}: not found") from None
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
        atomic_write_text(path, text)
    lines = list(csv.reader(text.splitlines()))
    if not lines or lines[0] != RESULT_FIELDS:
        raise ResumeError(f"{path}: header is not this version's results.csv columns")
    rows = []
    for number, cells in enumerate(lines[1:], start=2):
        try:
            row = {k: _READERS[k](v) for k, v in zip(RESULT_FIELDS, cells, strict=True)}
        except (ValueError, KeyError, json.JSONDecodeError):
            raise ResumeError(f"{path}: line {number}: not a complete result row") from None
        rows.append(row)
    return rows


def load_experiment(out: Path) -> tuple[dict[str, Any], list[Job]]:
    """bench.json of `out` and the jobs it plans; refuses a changed scenario file."""
    path = out / MANIFEST
    try:
        experiment = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ResumeError(f"{path}: not found (is {out} a bench output directory?)") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise ResumeError(f"{path}: unreadable: {exc}") from None
    if not isinstance(experiment, dict) or experiment.get("format") != MANIFEST_FORMAT:
        raise ResumeError(f"{path}: format: expected {MANIFEST_FORMAT}")
    missing = [k for k in (*EXPERIMENT_KEYS, "fingerprints") if k not in experiment]
    if missing:
        raise ResumeError(f"{path}: {missing[0]}: missing")
    for spec, digest in experiment["fingerprints"].items():
        try:
            same = fingerprint(spec) == digest
        except OSError:
            raise ResumeError(f"{path}: fingerprints: {spec} is gone") from None
        if not same:
            raise ResumeError(f"{path}: fingerprints: {spec} changed since the bench started")
    jobs = plan(*(experiment[k] for k in EXPERIMENT_KEYS))
    return experiment, jobs


def resume(
    out: Path, workers: int = 1, executor_kind: str = "local", scheduler: str | None = None
) -> list[dict[str, Any]]:
    """Finish the bench in `out`: run only the episodes results.csv lacks."""
    _, jobs = load_experiment(out)
    planned = {job_key(job) for job in jobs}
    kept: dict[tuple[Any, ...], dict[str, Any]] = {}
    for row in read_results(out / "results.csv"):
        if row_key(row) in planned:
            kept.setdefault(row_key(row), row)
    return run_bench(jobs, out, workers, executor_kind, scheduler, kept=list(kept.values()))


def default_jobs() -> int:
    return os.cpu_count() or 1


# ----------------------------------------------------------------------------- --speed

SPEED_BOIDS = (70, 90, 1000, 5000)
BARE_STEPS = 2000  # bare space.step calls timed per flock size


def speed(boids: Sequence[int], out: Path | None) -> list[dict[str, Any]]:
    """Steps per second and realtime factor of `pf` on moving.toml per flock size, and
    the overhead over a bare `space.step` of the same world (contracts.md, 4)."""
    import time

    import numpy as np

    from pathfollow.sim.world import World

    run_episode(load_scenario("moving"), "pf", 0)  # load the compiled kernels first
    rows = []
    for n in boids:
        scenario = load_scenario("moving", [f"flock.count={n}"])
        result, _ = run_episode(scenario, "pf", 0, stop_on_reach=False)
        world = World(scenario, np.random.default_rng(0))
        t0 = time.perf_counter()
        for _ in range(BARE_STEPS):
            world.space.step(world.h)  # the bare physics, for the ratio only
        bare_per_dt = (time.perf_counter() - t0) / BARE_STEPS * world.substeps
        per_step = result.wall_s / result.steps
        rows.append(
            {
                "boids": n,
                "steps_per_second": result.steps / result.wall_s,
                "realtime_factor": result.realtime_factor,
                "bare_step_ms": bare_per_dt * 1e3,
                "step_ms": per_step * 1e3,
                "overhead_ratio": per_step / bare_per_dt,
            }
        )
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "speed.json", json.dumps(rows, indent=2) + "\n")
        atomic_write_text(out / "speed.md", speed_markdown(rows))
    return rows


def speed_markdown(rows: list[dict[str, Any]]) -> str:
    lines = [
        "| boids | steps/s | realtime factor | step | bare space.step per dt | overhead |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['boids']} | {r['steps_per_second']:.0f} | {r['realtime_factor']:.0f}x "
            f"| {r['step_ms']:.3f} ms | {r['bare_step_ms']:.4f} ms "
            f"| {r['overhead_ratio']:.0f}x |"
        )
    return "\n".join(lines) + "\n"
