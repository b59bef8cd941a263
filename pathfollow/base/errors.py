"""Whose fault it is: one error type for bad user input, and nothing else subclasses it.

`InputError` is the user's mistake: a file, key or flag that is wrong, reported as one
line per problem, `FILE: KEY: reason`, and exit code 2 by the CLI. Every other
exception is an internal failure (exit 1), however it is spelled: in particular
nothing internal derives from `InputError`, and `InputError` derives from `Exception`,
not `ValueError`, so a stray `ValueError` from inside a run is never taken for bad input.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Problem:
    """One finding: the file (or flag) it is in, the key path, and the reason."""

    file: str
    key: str | None  # None: the problem is the file's (or flag's) as a whole
    reason: str

    def __str__(self) -> str:
        where = self.file if self.key is None else f"{self.file}: {self.key}"
        return f"{where}: {self.reason}"


class InputError(Exception):
    """The user's input is invalid. `problems` lists every finding (at least one)."""

    def __init__(self, problems: Sequence[Problem]) -> None:
        self.problems = tuple(problems)
        super().__init__("\n".join(str(p) for p in self.problems))

    @classmethod
    def single(cls, file: str, key: str | None, reason: str) -> InputError:
        return cls([Problem(file, key, reason)])

    @classmethod
    def message(cls, text: str) -> InputError:
        """A problem with no file or key of its own (a flag, a combination of flags)."""
        return cls([Problem("pathfollow", None, text)])


# The scenario loader's name for it (format v1 onwards): the same type, not a subclass.
ScenarioError = InputError
