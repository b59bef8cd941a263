"""How a key of the scenario file format is declared: once, on the dataclass field it fills.

A field that is a file key carries a `Spec` in its metadata (`field(default=...,
metadata=spec(KIND, UNIT, MEANING))`): its kind (the type a file gives and the limits
the value must keep), its unit and a one-line meaning. The field's default is the key's
default, and a field without a default is a required key. `model/schema.py` lists the
keys of each TOML table from these fields; the loader reads them through it and
`tools/docs_generate.py` writes docs/format.md's key tables from it.

Each kind reads a value the file gives, reporting a refused one under its key path in
the loader's words (`expected a number > 0, got -1.0`), and says its type and limits
as the docs show them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pathfollow.base.geometry import Vec
from pathfollow.model.reader import Reader, is_number, show

SPEC = "pathfollow.key"  # the metadata entry that makes a dataclass field a file key
MAX_SEED = 2**63 - 1  # the largest seed a file may give (a 64-bit signed integer)


def limit_text(x: float) -> str:
    """A limit as the docs show it: `0`, `0.1`, `100000`, 2^63 - 1 spelt so."""
    if isinstance(x, int):
        return "2^63 - 1" if x == MAX_SEED else str(x)
    return f"{x:g}" if abs(x) < 1e15 else repr(x)


def _bound(x: float, name: str) -> str:
    return f"`{name}` ({limit_text(x)})" if name else limit_text(x)


class Kind:
    """What a key takes: the type the docs name, its limits, and how a value is read."""

    type_name = ""

    def shown_type(self) -> str:
        """The type as docs/format.md names it (its table "File and value types")."""
        return self.type_name

    def read(self, r: Reader, value: Any, key: str) -> Any:
        """The value as the model holds it, or None when refused (reported on `r`)."""
        raise NotImplementedError

    def limits(self) -> str:
        """The limits a value must keep, as docs/format.md shows them ("" for none)."""
        return ""


@dataclass(frozen=True)
class Number(Kind):
    """A finite number, optionally bounded: `low` (excluded with `low_open`), `high`."""

    low: float | None = None
    low_open: bool = False
    high: float | None = None
    high_name: str = ""  # the constant `high` is, shown in the docs
    type_name = "number"

    def read(self, r: Reader, value: Any, key: str) -> float | None:
        return r.number_value(value, key, low=self.low, low_open=self.low_open, high=self.high)

    def limits(self) -> str:
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {limit_text(self.low)}")
        if self.high is not None:
            parts.append(f"<= {_bound(self.high, self.high_name)}")
        return " and ".join(parts) or "any finite number"


@dataclass(frozen=True)
class Integer(Kind):
    """A TOML integer in [low, high]."""

    low: int
    high: int
    high_name: str = ""
    type_name = "integer"

    def read(self, r: Reader, value: Any, key: str) -> int | None:
        return r.integer_value(value, key, low=self.low, high=self.high)

    def limits(self) -> str:
        return f">= {self.low} and <= {_bound(self.high, self.high_name)}"


@dataclass(frozen=True)
class Boolean(Kind):
    """`true` or `false`."""

    type_name = "bool"

    def read(self, r: Reader, value: Any, key: str) -> bool | None:
        return r.boolean_value(value, key)


@dataclass(frozen=True)
class Text(Kind):
    """Any string."""

    type_name = "string"

    def read(self, r: Reader, value: Any, key: str) -> str | None:
        return r.string_value(value, key)


@dataclass(frozen=True)
class Choice(Kind):
    """One of a few strings."""

    options: tuple[str, ...]
    type_name = "string"

    def read(self, r: Reader, value: Any, key: str) -> str | None:
        text = r.string_value(value, key)
        if text is not None and text not in self.options:
            r.fail(key, f"expected one of {', '.join(self.options)}, got {text!r}")
            return None
        return text

    def limits(self) -> str:
        return "one of " + ", ".join(f'`"{o}"`' for o in self.options)


@dataclass(frozen=True)
class Pair(Kind):
    """Two finite numbers `[a, b]` (a point `[x, y]`), each > 0 with `positive`, the
    larger at most `max_side`."""

    type_name: str = "pair"
    positive: bool = False
    max_side: float | None = None
    max_name: str = ""

    def read(self, r: Reader, value: Any, key: str) -> Vec | None:
        pair = r.pair(value, key, positive=self.positive)
        if pair is not None and self.max_side is not None and max(pair) > self.max_side:
            r.fail(key, f"expected sides <= {self.max_side:g}, got {list(pair)}")
            return None
        return pair

    def limits(self) -> str:
        parts = ["> 0"] if self.positive else []
        if self.max_side is not None:
            parts.append(f"<= {_bound(self.max_side, self.max_name)}")
        return f"each {' and '.join(parts)}" if parts else ""


@dataclass(frozen=True)
class Span(Kind):
    """A range `[low, high]` of numbers, low >= 0 (> 0 with `low_open`) and <= high."""

    low_open: bool = False
    type_name = "pair"

    def read(self, r: Reader, value: Any, key: str) -> Vec | None:
        pair = r.pair(value, key)
        if pair is None:
            return None
        lo, hi = pair
        if lo > hi or lo < 0.0 or (self.low_open and lo <= 0.0):
            bound = "> 0" if self.low_open else ">= 0"
            r.fail(key, f"expected [low, high] with {bound} <= low <= high, got {show(value)}")
            return None
        return (lo, hi)

    def limits(self) -> str:
        return f"[low, high] with 0 {'<' if self.low_open else '<='} low <= high"


@dataclass(frozen=True)
class Points(Kind):
    """An array of at least `minimum` points."""

    minimum: int

    def shown_type(self) -> str:
        return f"points (>= {self.minimum})"

    def read(self, r: Reader, value: Any, key: str) -> tuple[Vec, ...] | None:
        return r.points(value, key, self.minimum)


@dataclass(frozen=True)
class Names(Kind):
    """A non-empty array of distinct strings (controller names)."""

    type_name = "array of strings"

    def read(self, r: Reader, value: Any, key: str) -> tuple[str, ...] | None:
        if (
            not isinstance(value, list)
            or not value
            or not all(isinstance(n, str) for n in value)
            or len(set(value)) != len(value)
        ):
            r.fail(key, f"expected distinct controller names, got {show(value)}")
            return None
        return tuple(value)

    def limits(self) -> str:
        return "non-empty, distinct"


@dataclass(frozen=True)
class Seeds(Kind):
    """A non-empty array of distinct seeds, each 0 <= s <= MAX_SEED."""

    type_name = "array of integers"

    def read(self, r: Reader, value: Any, key: str) -> tuple[int, ...] | None:
        if (
            not isinstance(value, list)
            or not value
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
            or not all(0 <= v <= MAX_SEED for v in value)
            or len(set(value)) != len(value)
        ):
            r.fail(key, f"expected distinct integers >= 0, got {show(value)}")
            return None
        return tuple(value)

    def limits(self) -> str:
        return f"non-empty, distinct, each >= 0 and <= {limit_text(MAX_SEED)}"


@dataclass(frozen=True)
class Intervals(Kind):
    """An array of time intervals `[start, end]` (s): each start finite and >= 0, each
    end after its start (`inf`: for good), ascending and not overlapping (one may
    start where the one before ends). Each refused interval is reported at its index."""

    type_name = "intervals"

    def read(self, r: Reader, value: Any, key: str) -> tuple[tuple[float, float], ...] | None:
        if not isinstance(value, list):
            r.fail(key, f"expected an array of [start, end] intervals, got {show(value)}")
            return None
        out: list[tuple[float, float]] = []
        ok = True
        for i, item in enumerate(value):
            where = f"{key}[{i}]"
            span = _interval(r, item, where)
            if span is None:
                ok = False
                continue
            if out and span[0] < out[-1][1]:
                r.fail(
                    where,
                    f"starts at {span[0]:g}, before the interval before it ends "
                    f"({out[-1][1]:g}): intervals are ascending and do not overlap",
                )
                ok = False
            out.append(span)
        return tuple(out) if ok else None

    def limits(self) -> str:
        return (
            "each `[start, end]` with 0 <= start < end (end may be `inf`); ascending, not "
            "overlapping"
        )


def _interval(r: Reader, item: Any, where: str) -> tuple[float, float] | None:
    """One `[start, end]` interval of an `Intervals` key, or None (reported)."""
    times = [_time(v) for v in item] if isinstance(item, list) and len(item) == 2 else []
    if len(times) != 2 or None in times:
        r.fail(where, f"expected [start, end], two numbers (end may be inf), got {show(item)}")
        return None
    start, end = float(item[0]), float(item[1])
    if not math.isfinite(start) or start < 0.0:
        r.fail(where, f"the start must be a finite number >= 0, got {show(item[0])}")
        return None
    if not end > start:
        r.fail(where, f"the end must be after the start, got [{start:g}, {end:g}]")
        return None
    return (start, end)


def _time(value: Any) -> float | None:
    """A number as a float (inf allowed), or None: not a number, NaN, or an integer
    beyond the float range."""
    if not is_number(value):
        return None
    try:
        x = float(value)
    except OverflowError:
        return None
    return None if math.isnan(x) else x


@dataclass(frozen=True)
class SubTable(Kind):
    """A table of keys of its own (a shape: `box`, `circle`), read by the loader."""

    type_name = "table"

    def read(self, r: Reader, value: Any, key: str) -> Any:
        raise TypeError(f"{key}: a sub-table is read by the loader, key by key")


# The kinds most keys use.
TEXT = Text()
BOOL = Boolean()
NUMBER = Number()
NON_NEGATIVE = Number(low=0.0)
POSITIVE = Number(low=0.0, low_open=True)
POINT = Pair("point")
PAIR = Pair("pair")
POSITIVE_PAIR = Pair("positive pair", positive=True)
TABLE = SubTable()


@dataclass(frozen=True)
class Spec:
    """A file key's declaration: all but its default, which is its field's."""

    kind: Kind
    unit: str  # "" for a dimensionless or non-numeric key
    meaning: str  # one line for the docs; may name {controller_names}, {default_controller}
    since: str = ""  # the format version that added it ("" for v1)
    name: str = ""  # its name in the file, where that is not the field's
    absent: str = ""  # what leaving it out means, where its default value does not say
    convert: Callable[[Any], Any] | None = None  # file value -> model value (degrees)


def spec(
    kind: Kind,
    unit: str,
    meaning: str,
    *,
    since: str = "",
    name: str = "",
    absent: str = "",
    convert: Callable[[Any], Any] | None = None,
) -> dict[str, Spec]:
    """The metadata of a dataclass field that is a file key."""
    return {SPEC: Spec(kind, unit, meaning, since, name, absent, convert)}
