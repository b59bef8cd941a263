"""Atomic file output: write to a temporary sibling, then `os.replace` it onto the path.

A reader never sees a half-written file, and a failed or interrupted write leaves any
existing file at the path as it was (POSIX rename semantics; `os.replace` on Windows).
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Callable
from pathlib import Path
from typing import IO


def atomic_write(path: str | Path, write: Callable[[IO[bytes]], object], *, sync: bool) -> None:
    """Write a file through `write(fh)` into a temporary sibling, then rename it onto `path`.

    The temporary file is created with mode 0o666 minus the umask (as `open` would), not
    0o600 as `tempfile.mkstemp` would, so the result has normal permissions. On any failure
    the temporary file is removed and `path` is left as it was.
    """
    target = Path(path)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp")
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


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write UTF-8 text atomically (no newline translation)."""
    atomic_write(path, lambda fh: fh.write(text.encode("utf-8")), sync=False)
