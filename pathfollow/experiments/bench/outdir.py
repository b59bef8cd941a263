"""A bench's output directory: its lock, the files a bench writes there, and `--force`.

One bench at a time: `locked(out)` holds an exclusive lock (`flock`) on `out/.bench.lock`,
the holder's process id written in it, from before bench.json is written until the
last output (report.html included) is. A second bench or a `--resume` on the same
directory is refused, naming the holder. The kernel releases a lock when its process
dies, however it dies, so a lock file left by a killed bench never blocks: the next
bench takes the file over. The lock is reentrant within one process.

`OUTPUTS` and `REPLAYS` are everything an experiment writes. A new bench refuses a
directory that holds any of them (`refuse_or_clear`), and `--force` removes exactly
those (and their hidden temporary siblings), never a file the bench did not write.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from pathfollow.base.errors import InputError
from pathfollow.base.processes import process_alive
from pathfollow.experiments.bench.planning import MANIFEST
from pathfollow.io.atomic import temp_target

LOCK = ".bench.lock"
RELEASE_WAIT_S = 5.0  # s: how long a lock its dead holder left may take to be released
RELEASE_POLL_S = 0.05  # s between tries meanwhile
RESULTS = "results.csv"
REPORT = "report.html"  # bench --html (viz.bench_report)
REPLAYS = "replays"  # bench --html: the directory of replay files
OUTPUTS = (
    MANIFEST,
    RESULTS,
    "summary.json",
    "paired.json",
    "difficulty.json",
    "difficulty_bins.json",
    "summary.md",
    "plot.png",
    REPORT,
)


_held: dict[str, int] = {}  # directories this process holds locked: how many times


def make_dir(out: Path) -> None:
    """Create `out` (and its parents), a failure as the user's error naming the path."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError.single(str(out), None, f"cannot create: {exc.strerror}") from None


@contextlib.contextmanager
def locked(out: Path) -> Iterator[None]:
    """Hold `out` for this process; refuse (InputError) if another process holds it."""
    key = os.path.realpath(out)
    if key in _held:
        _held[key] += 1
        try:
            yield
        finally:
            _held[key] -= 1
        return
    fd = _acquire(out)
    _held[key] = 1
    try:
        yield
    finally:
        del _held[key]
        with contextlib.suppress(OSError):  # removed while held: no one can be waiting on it
            os.unlink(out / LOCK)
        os.close(fd)


def _acquire(out: Path) -> int:
    path = out / LOCK
    deadline = time.monotonic() + RELEASE_WAIT_S
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            reason = (
                "no such directory"
                if not out.is_dir()
                else f"cannot create its lock file {LOCK}: {exc.strerror}"
            )
            raise InputError.single(str(out), None, reason) from None
        if not _try_lock(fd):
            holder = _holder(fd)
            os.close(fd)
            if _gone(holder) and time.monotonic() < deadline:
                # The holder has died: the kernel releases a dead process's locks when
                # its last open file is put, which can lag its exit a little (the last
                # close of an exiting task is deferred to a work queue).
                time.sleep(RELEASE_POLL_S)
                continue
            raise InputError.single(
                str(out),
                None,
                f"in use by another bench (process {holder}, lock {path}); "
                "wait for it to finish or stop it",
            )
        try:  # the holder before us may have removed the file as we opened it
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if not same:
            os.close(fd)
            continue
        try:
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        except OSError as exc:
            os.close(fd)
            raise InputError.single(
                str(path), None, f"cannot write the lock file: {exc.strerror}"
            ) from None
        return fd


def _gone(holder: str) -> bool:
    """The lock file names a process that no longer exists."""
    return holder.isdigit() and not process_alive(int(holder))


def _holder(fd: int) -> str:
    """The process id the lock file holds ("unknown" while its holder writes it)."""
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        text = os.read(fd, 32).decode("ascii", "replace").strip()
    except OSError:
        text = ""
    return text or "unknown"


def _try_lock(fd: int) -> bool:
    """An exclusive, non-blocking lock on the open file `fd`: False if another holds it."""
    if sys.platform == "win32":  # pragma: no cover - exercised on Windows only
        import msvcrt

        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
        except OSError:
            return False
        return True
    import fcntl

    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def present(out: Path) -> list[str]:
    """The bench outputs `out` holds, in `OUTPUTS` order (`replays/` last)."""
    found = [name for name in OUTPUTS if (out / name).exists()]
    if any(_replay_files(out)):
        found.append(f"{REPLAYS}/")
    return found


def _replay_files(out: Path) -> Iterator[Path]:
    folder = out / REPLAYS
    if folder.is_dir():
        for file in folder.iterdir():
            if file.suffix == ".html" or (temp_target(file.name) or "").endswith(".html"):
                yield file


def refuse_or_clear(out: Path, force: bool) -> None:
    """Before a new bench writes `out`: refuse a directory holding an earlier bench's
    outputs, or with `force` remove them. Call it holding the lock."""
    found = present(out)
    if not found:
        return
    if not force:
        hint = (
            f"finish it with: pathfollow bench --resume {out}, or replace it with --force"
            if MANIFEST in found
            else "replace them with --force"
        )
        raise InputError.single(
            str(out), None, f"holds an earlier bench's outputs ({', '.join(found)}); {hint}"
        )
    clear(out)


def clear(out: Path) -> None:
    """Remove every bench output of `out` (`OUTPUTS`, the replays, their temporary
    siblings); the lock file and any other file stay."""
    doomed = [out / name for name in OUTPUTS]
    doomed += [f for f in out.glob(".*.tmp") if temp_target(f.name) in OUTPUTS]
    doomed += list(_replay_files(out))
    for file in doomed:
        try:
            file.unlink(missing_ok=True)
        except OSError as exc:
            raise InputError.single(str(file), None, f"cannot remove: {exc.strerror}") from None
    with contextlib.suppress(OSError):  # kept when it holds files of the user's
        (out / REPLAYS).rmdir()
