"""The argument parser's class and the flag value types every subcommand shares.

Light, like the parser (pathfollow.cli.parser): nothing here imports the simulation.
A malformed value is reported by the parser on one line stating the flag's own limit
(docs/cli.md, "Common conventions"), exit 2.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import NoReturn

from pathfollow.cli.common import EXIT_BAD_INPUT


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors exit 2 (bad input), with no usage text."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def positive_float(text: str) -> float:
    """A finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def fps_in(low: float, high: float) -> Callable[[str], float]:
    """A frame rate from `low` to `high` frames per second (docs/cli.md)."""

    def fps(text: str) -> float:
        value = positive_float(text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"expected a number from {low:g} to {high:g}, got {text!r}"
            )
        return value

    return fps


def integer(text: str, low: int) -> int:
    """A decimal integer >= `low`; every bad value is told the same limit."""
    try:
        value = int(text)
    except ValueError:
        value = low - 1
    if value < low:
        raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}")
    return value


def seed(text: str) -> int:
    """A seed, or a count that may be 0: an integer >= 0."""
    return integer(text, 0)


def count_positive(text: str) -> int:
    """A count of at least one: an integer >= 1."""
    return integer(text, 1)


class Once(argparse.Action):
    """Store a flag's value and refuse a second one, which would silently win."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        first = getattr(namespace, self.dest)
        if first is not None:
            parser.error(f"argument {option_string}: given twice ({first}, {values}); give it once")
        setattr(namespace, self.dest, values)
