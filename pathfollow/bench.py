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

Outputs (in `out`): results.csv (one row per episode, appended and flushed as episodes
finish), summary.json, summary.md (the paper-style table beside the published one) and
plot.png.
"""

from __future__ import annotations

import csv
import json
import math
import os
import statistics
import sys
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from pathfollow.atomic import atomic_write, atomic_write_text
from pathfollow.lower_bound import lower_bound_time
from pathfollow.metrics import EpisodeResult
from pathfollow.runner import run_episode
from pathfollow.scenario import Scenario, load_scenario, resolve_scenario_path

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


MAP_PROBLEM = "#"  # separates map, .scen file and index in a map-problem spec


def expand(spec: str) -> list[str]:
    """Scenario specs for one --scenarios entry: a scenario file or bundled name as it
    is, and a MovingAI .scen file as one `MAP#SCEN#INDEX` spec per problem (the map is
    found beside the .scen file by its base name)."""
    if not spec.endswith(".scen"):
        return [str(resolve_scenario_path(spec))]
    from pathfollow.movingai import load_scen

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
    from pathfollow.mapimport import import_map
    from pathfollow.scenario import apply_overrides, parse_scenario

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
        pool = ProcessPoolExecutor(max_workers=jobs)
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


def run_jobs(
    jobs: Sequence[Job], executor: Executor | None, on_row: Callable[[dict[str, Any]], None]
) -> list[dict[str, Any]]:
    """Run every job (serially when `executor` is None); rows come back in job order."""
    if executor is None:
        rows = []
        for job in jobs:
            rows.append(run_job(job))
            on_row(rows[-1])
        return rows
    futures = [executor.submit(run_job, job) for job in jobs]
    out = []
    for fut in futures:
        out.append(fut.result())
        on_row(out[-1])
    return out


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

    def __call__(self, row: dict[str, Any]) -> None:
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
    """results.csv, one row per finished episode, flushed at once."""

    def __init__(self, path: Path) -> None:
        self.fh = path.open("w", newline="", encoding="utf-8")
        self.writer = csv.DictWriter(self.fh, fieldnames=RESULT_FIELDS)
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
) -> list[dict[str, Any]]:
    """Run `jobs`, write every output file into `out`, return the summary groups."""
    out.mkdir(parents=True, exist_ok=True)
    appender = CsvAppender(out / "results.csv")
    progress = Progress(len(jobs))

    def on_row(row: dict[str, Any]) -> None:
        appender(row)
        progress(row)

    try:
        if executor_kind == "local" and workers <= 1:
            rows = run_jobs(jobs, None, on_row)
        else:
            executor, shutdown = make_executor(executor_kind, workers, scheduler)
            try:
                rows = run_jobs(jobs, executor, on_row)
            finally:
                shutdown()
    finally:
        appender.close()
    summary = summarize(rows)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    atomic_write_text(out / "summary.md", summary_markdown(summary))
    plot(summary, out / "plot.png")
    return summary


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

    from pathfollow.world import World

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
