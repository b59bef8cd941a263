"""A one-line progress bar `[###...] done/total` on stderr, shown only on a terminal.

Used by `pathfollow bench` and `pathfollow stress` (docs/cli.md: results go to stdout,
progress bars to stderr).
"""

from __future__ import annotations

import sys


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
