"""Typed reading of raw TOML values, collecting every problem with its key path.

Strict in the spirit of "HighwayEnv's typo-swallowing config dicts are the
anti-pattern": unknown keys are errors, numbers must be finite and in range, and each
problem names the file, the key path and the reason.
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Iterable
from typing import Any

from pathfollow.base.errors import InputError as InputError
from pathfollow.base.errors import Problem as Problem
from pathfollow.base.errors import ScenarioError as ScenarioError
from pathfollow.base.geometry import (
    Vec,
)

# ----------------------------------------------------------------------------- reading


SHORT_REPR = reprlib.Repr()
SHORT_REPR.maxlevel, SHORT_REPR.maxlist, SHORT_REPR.maxdict = 3, 6, 4
SHORT_REPR.maxstring = SHORT_REPR.maxother = 40


def show(value: Any) -> str:
    """A short repr for messages: bounded in length and nesting depth."""
    return SHORT_REPR.repr(value)


def is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def finite_float(value: Any) -> float | None:
    """The value as a finite float; None for non-numbers, NaN, inf and huge integers."""
    if not is_number(value):
        return None
    try:
        x = float(value)
    except OverflowError:  # a TOML integer beyond float range
        return None
    return x if math.isfinite(x) else None


class Reader:
    """Collects problems while converting raw TOML values, each under its key path."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.problems: list[Problem] = []

    def fail(self, key: str, reason: str) -> None:
        self.problems.append(Problem(self.file, key, reason))

    def table(
        self, raw: Any, key: str, allowed: Iterable[str], required: Iterable[str] = ()
    ) -> dict[str, Any] | None:
        if not isinstance(raw, dict):
            self.fail(key, f"expected a table, got {show(raw)}")
            return None
        allowed = set(allowed)
        for name in raw:
            if name not in allowed:
                shown = name if isinstance(name, str) and name.strip() else repr(name)
                where = f"{key}.{shown}" if key else shown
                self.fail(where, f"unknown key (allowed: {', '.join(sorted(allowed))})")
        for name in required:
            if name not in raw:
                self.fail(f"{key}.{name}" if key else name, "required key is missing")
        return raw

    def number_value(
        self,
        value: Any,
        key: str,
        *,
        low: float | None = None,
        low_open: bool = False,
        high: float | None = None,
    ) -> float | None:
        """A finite number in [low, high] (or (low, high] with `low_open`)."""
        if not is_number(value):
            self.fail(key, f"expected a number, got {show(value)}")
            return None
        x = finite_float(value)
        if x is None:
            self.fail(key, f"expected a finite number, got {show(value)}")
            return None
        if low is not None and (x < low or (low_open and x == low)):
            bound = f"> {low:g}" if low_open else f">= {low:g}"
            self.fail(key, f"expected a number {bound}, got {show(value)}")
            return None
        if high is not None and x > high:
            self.fail(key, f"expected a number <= {high:g}, got {show(value)}")
            return None
        return x

    def integer_value(self, value: Any, key: str, *, low: int, high: int) -> int | None:
        """A TOML integer (not a bool) in [low, high]."""
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key, f"expected an integer, got {show(value)}")
            return None
        if not low <= value <= high:
            self.fail(key, f"expected an integer in [{low}, {high}], got {show(value)}")
            return None
        return value

    def boolean_value(self, value: Any, key: str) -> bool | None:
        if not isinstance(value, bool):
            self.fail(key, f"expected true or false, got {show(value)}")
            return None
        return value

    def string_value(self, value: Any, key: str) -> str | None:
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {show(value)}")
            return None
        return value

    def pair(self, value: Any, key: str, *, positive: bool = False) -> Vec | None:
        what = "2 positive numbers" if positive else "2 finite numbers"
        if (
            not isinstance(value, list)
            or len(value) != 2
            or not all(finite_float(v) is not None for v in value)
            or (positive and not all(float(v) > 0 for v in value))
        ):
            self.fail(key, f"expected {what}, got {show(value)}")
            return None
        return (float(value[0]), float(value[1]))

    def points(self, value: Any, key: str, minimum: int) -> tuple[Vec, ...] | None:
        if not isinstance(value, list):
            self.fail(key, f"expected a list of [x, y] points, got {show(value)}")
            return None
        if len(value) < minimum:
            self.fail(key, f"expected at least {minimum} points, got {len(value)}")
            return None
        out: list[Vec] = []
        for i, item in enumerate(value):
            p = self.pair(item, f"{key}[{i}]")
            if p is None:
                return None
            out.append(p)
        return tuple(out)
