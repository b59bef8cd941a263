"""A command's output files, each written on its own: one that fails does not stop the
others, and the paths written are reported (`Outputs.written`).

A write that fails for a reason of the machine's (a full disk, a folder removed, a
permission taken away: an `OSError`) is reported as `FILE: cannot write: REASON` and the
command exits 2 after the other outputs are written; any other exception is an internal
error (exit 1), raised after the other outputs are written. Writes are atomic
(pathfollow.io.atomic), so a failed one leaves any earlier file at its path as it was.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from pathfollow.base.errors import InputError, Problem


def write_failure(path: Path, exc: OSError) -> Problem:
    """The one-line report of a failed write of `path`."""
    return Problem(str(path), None, f"cannot write: {exc.strerror or exc}")


@dataclass
class Outputs:
    """What was written, and what failed, of one command's output files."""

    written: list[tuple[str, Path]] = field(default_factory=list)  # (label, path), in order
    failed: set[str] = field(default_factory=set)  # labels of the outputs that failed
    problems: list[Problem] = field(default_factory=list)
    internal: Exception | None = None  # the first internal failure, raised by `finish`

    def write(self, label: str, path: Path, write: Callable[[], object]) -> None:
        """Run `write()` for the output `path`, recording how it went."""
        try:
            write()
        except OSError as exc:
            self.fail(label, path, exc)
        except Exception as exc:  # an internal failure: the other outputs still go out
            self.failed.add(label)
            if self.internal is None:
                self.internal = exc
        else:
            self.written.append((label, path))

    def fail(self, label: str, path: Path, exc: OSError) -> None:
        """Record that writing `path`, part of the output `label`, failed."""
        self.failed.add(label)
        self.problems.append(write_failure(path, exc))

    def finish(self) -> None:
        """Raise the first internal failure (after printing any failed write on stderr),
        else every failed write as one `InputError`."""
        if self.internal is not None:
            for problem in self.problems:
                print(problem, file=sys.stderr)
            raise self.internal
        if self.problems:
            raise InputError(self.problems)
