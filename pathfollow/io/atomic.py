"""The one place output files are written: atomically, into folders made as needed.

Every output of pathfollow (traces, GIFs, PNGs, HTML replays, JSON and Markdown
reports, bench folders' files, generated scenarios) is written here, except bench's
`results.csv`, which is appended one row per finished episode so a run can resume. A
file is written to a temporary sibling, then `os.replace`d onto its path: a reader
never sees a half-written file, and a failed or interrupted write leaves any existing
file at the path as it was (POSIX rename semantics; `os.replace` on Windows). Missing
parent folders are made first. Each write returns the path it wrote, for the caller's
report (`Outputs` collects them for a command).

The temporary sibling of `NAME` is `.NAME.PID.XXXXXXXX.tmp`: hidden, with the writing
process's id and 8 random hex digits. A process killed mid-write (SIGKILL, a power cut)
leaves it behind; the next atomic write of the same `NAME` in that directory removes
the ones whose process is gone (POSIX only: a process is gone when `kill(pid, 0)` says
no such process). The directory is listed once per process, at its first write there,
so writing many files into one directory stays linear. `temp_name_extra` is how many
bytes the temporary name adds to `NAME`, for checking names against the filesystem's
limit before anything runs.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
from collections.abc import Callable
from pathlib import Path
from typing import IO, Final

from pathfollow.base.processes import process_alive

_TOKEN_HEX: Final = 8
_TEMP: Final = re.compile(r"\.(?P<name>.+)\.(?P<pid>[0-9]+)\.[0-9a-f]{8}\.tmp")
# directory -> target name -> the temporary names of it found at this process's first
# write into the directory (consumed as each target is written)
_found: dict[str, dict[str, list[tuple[str, int]]]] = {}


def temp_name(name: str) -> str:
    """A fresh temporary name for the file `name` (module docstring)."""
    return f".{name}.{os.getpid()}.{secrets.token_hex(_TOKEN_HEX // 2)}.tmp"


def temp_target(filename: str) -> str | None:
    """The name of the file whose temporary sibling `filename` is, or None."""
    m = _TEMP.fullmatch(filename)
    return None if m is None else m["name"]


def temp_name_extra() -> int:
    """Bytes the temporary name adds to a file's name in this process."""
    return len(os.fsencode(temp_name("")))


def remove_stale_temps(target: str | Path) -> list[Path]:
    """Remove the temporary siblings of `target` left by processes that are gone.

    Returns the paths removed. Only on POSIX (elsewhere there is no safe liveness test
    and nothing is removed).
    """
    if os.name != "posix":
        return []
    target = Path(target)
    parent = target.parent
    key = os.path.abspath(parent)
    found = _found.get(key)
    if found is None:
        found = {}
        with contextlib.suppress(OSError), os.scandir(parent) as entries:
            for entry in entries:
                m = _TEMP.fullmatch(entry.name)
                if m is not None:
                    found.setdefault(m["name"], []).append((entry.name, int(m["pid"])))
        _found[key] = found
    removed = []
    for name, pid in found.pop(target.name, []):
        if pid == os.getpid() or process_alive(pid):
            continue
        path = parent / name
        with contextlib.suppress(OSError):
            path.unlink()
            removed.append(path)
    return removed


def atomic_write(path: str | Path, write: Callable[[IO[bytes]], object], *, sync: bool) -> Path:
    """Write a file through `write(fh)` into a temporary sibling, then rename it onto
    `path`, making its missing parent folders first; returns the path written.

    The temporary file is created with mode 0o666 minus the umask (as `open` would), not
    0o600 as `tempfile.mkstemp` would, so the result has normal permissions. On any failure
    the temporary file is removed and `path` is left as it was. Temporary siblings of
    `path` left by dead processes are removed first (module docstring).
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temps(target)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = target.with_name(temp_name(target.name))
        try:
            fd = os.open(tmp, flags, 0o666)
        except FileExistsError:
            continue
        break
    else:  # pragma: no cover - 100 collisions of 32 random bits
        raise FileExistsError(f"cannot create a temporary file next to {target}")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            if sync:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return target


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write UTF-8 text atomically (no newline translation); returns the path."""
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")), sync=False)


def atomic_write_json(path: str | Path, value: object) -> Path:
    """Write `value` as indented JSON (2 spaces, a final newline) atomically; returns
    the path."""
    return atomic_write_text(path, json.dumps(value, indent=2) + "\n")
