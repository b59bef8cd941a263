"""Running the plan's jobs: serially, on a local process pool, or on a Dask cluster.

Each episode is an independent job (`run_job`), so the same list of jobs runs serially,
on a local process pool, or on a Dask cluster through `distributed`'s
concurrent.futures executor, with identical results (wall-clock fields aside). Worker
processes ignore SIGINT; the parent wakes every `WAKE_S` to act on a Ctrl-C
(`pathfollow.base.interrupt`), cancelling what is queued, ending the running workers
and keeping what has finished. Local workers end with their parent, however it dies.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from functools import lru_cache
from typing import Any

from pathfollow.agents.flock import use_threads
from pathfollow.base import interrupt
from pathfollow.base.errors import InputError
from pathfollow.base.processes import process_alive
from pathfollow.episode.runner import run_episode
from pathfollow.experiments.bench.planning import Job
from pathfollow.experiments.difficulty import difficulty
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.experiments.worlds import resolve_world
from pathfollow.model.scenario import Scenario
from pathfollow.model.vary import draw

WAKE_S = 0.2  # s: how often the waiting parent looks for a Ctrl-C
PARENT_CHECK_S = 0.5  # s: how often a worker looks whether its parent is still there
PR_SET_PDEATHSIG = 1  # prctl option (linux/prctl.h): a signal for when the parent ends


@lru_cache(maxsize=4096)
def _world(scenario_file: str, seed: int) -> Scenario:
    """The world episode `seed` of a spec runs: world `seed` of a generated family, or
    the spec's scenario as its `[vary]` draws it for the seed (itself without one)."""
    return draw(resolve_world(scenario_file, (), seed), seed).scenario


@lru_cache(maxsize=256)
def _measures(world: Scenario) -> tuple[float | None, dict[str, Any]]:
    """Lower bound and difficulty metrics of a world, once per distinct world (a file
    without `[vary]` is one world whatever the seed)."""
    return lower_bound_time(world), difficulty(world)


def run_job(job: Job) -> dict[str, Any]:
    """One episode as a results.csv row (a plain dict, so it pickles to any worker)."""
    scenario = resolve_world(job.scenario_file, [f"flock.count={job.boids}"], job.seed)
    result, _ = run_episode(
        scenario, job.controller, job.seed, latency=job.latency, mode=job.mode or None
    )
    row = result.to_json()
    bound, metrics = _measures(_world(job.scenario_file, job.seed))
    row["lower_bound"] = bound
    row.update(metrics)
    row["latency"] = job.latency
    row["scenario_file"] = job.scenario_file
    row["mode_override"] = job.mode
    return row


def default_jobs() -> int:
    return os.cpu_count() or 1


def make_executor(
    kind: str, jobs: int, scheduler: str | None
) -> tuple[Executor, Callable[[bool], None]]:
    """An executor and its shutdown: `shutdown(False)` once every job is done,
    `shutdown(True)` to stop at once (Ctrl-C, a failure), ending the local workers
    mid-episode. `dask` needs `pathfollow[dask]` and a scheduler."""
    if kind == "local":
        pool = ProcessPoolExecutor(
            max_workers=jobs, initializer=_init_worker, initargs=(os.getpid(),)
        )
        return pool, lambda abort: _shutdown(pool, abort)
    if kind == "dask":
        try:
            from distributed import Client
        except ImportError:
            raise InputError.message(
                "--executor dask needs the optional extra: pip install 'pathfollow[dask]'"
            ) from None
        if not scheduler:
            raise InputError.message(
                "--executor dask needs --scheduler ADDRESS (e.g. tcp://host:8786)"
            )
        client = Client(scheduler)  # type: ignore[no-untyped-call]
        return client.get_executor(), lambda abort: client.close()  # type: ignore[no-untyped-call]
    raise ValueError(f"unknown executor {kind!r} (valid: local, dask)")


def _shutdown(pool: ProcessPoolExecutor, abort: bool) -> None:
    if not abort:
        pool.shutdown(cancel_futures=True)
        return
    # The pool would let each worker finish its episode (up to a whole time limit);
    # the rows of finished episodes are already written, so end the workers now.
    workers = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for worker in workers:
        worker.terminate()
    for worker in workers:
        worker.join()


def _init_worker(parent: int) -> None:
    """Worker initializer. Ctrl-C reaches the whole process group, and only the parent
    should act on it (it cancels what is queued and keeps what has finished); SIGTERM
    ends a worker. A worker never outlives its parent, however the parent dies
    (`kill -9` included): on Linux the kernel sends it SIGKILL (PR_SET_PDEATHSIG), and
    everywhere a watcher thread ends it once its parent process is gone. The workers
    already fill the cores, so a big flock is updated on one thread."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent()
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    use_threads(False)


def _die_with_parent() -> None:
    """Linux: ask the kernel for SIGKILL when the parent process ends."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # no prctl: the watcher thread does it
        return


def _watch_parent(parent: int) -> None:
    """End this worker once its parent is gone: it is then adopted (a new parent id),
    or, when a fork server started it, the bench process `parent` no longer exists."""
    first = os.getppid()
    while os.getppid() == first and (first == parent or process_alive(parent)):
        time.sleep(PARENT_CHECK_S)
    os._exit(1)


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
