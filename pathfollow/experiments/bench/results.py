"""results.csv: one row per episode, appended as it finishes, and read back for a resume.

Columns and cell encoding are those of docs/cli.md (`pathfollow bench`, output files):
every `EpisodeResult` field, then `lower_bound`, `latency` and `scenario_file`; an
empty cell is None, booleans are `True`/`False`, floats are written with repr (so they
read back bit for bit) and the per-follower list of a squad is JSON. Cells are plain
CSV: a name with commas, quotes or line breaks of any kind is quoted when written and
read back exactly (the file is parsed as CSV, never split into lines first).

Interruption and resumption: every finished episode is already on disk, since each row
goes to the file in one write as it finishes; a write that fails is cut back off, and
a half-written last record, should the process die mid-write, is dropped when the run
resumes (`complete_length`). Rows match the plan's jobs on `row_key` = `job_key`
(scenario file, controller, boids, seed, latency, mode override); `kept_rows` picks
the first row of each planned job, so a resumed run summarizes exactly the plan.
"""

from __future__ import annotations

import contextlib
import csv
import errno
import io
import json
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import astuple
from pathlib import Path
from typing import Any

from pathfollow.base.errors import InputError
from pathfollow.episode.metrics import EpisodeResult
from pathfollow.experiments.bench.planning import Job
from pathfollow.experiments.difficulty import METRICS

RESULT_FIELDS = [
    *EpisodeResult.__dataclass_fields__,
    "lower_bound",
    *METRICS,  # the world's difficulty (experiments.difficulty)
    "latency",
    "scenario_file",
    "mode_override",  # bench --mode: "reach" or "follow" for every scenario; "": their own
]
TIMING_FIELDS = {"decision_ms_median", "decision_ms_p95", "wall_s", "realtime_factor"}


def job_key(job: Job) -> tuple[Any, ...]:
    return astuple(job)


def row_key(row: dict[str, Any]) -> tuple[Any, ...]:
    return (
        row["scenario_file"],
        row["controller"],
        int(row["boids"]),
        int(row["seed"]),
        row["latency"],
        row.get("mode_override") or "",
    )


def kept_rows(jobs: Sequence[Job], rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows a resumed run keeps: the first row of each planned job, others dropped."""
    planned = {job_key(job) for job in jobs}
    kept: dict[tuple[Any, ...], dict[str, Any]] = {}
    for row in rows:
        if row_key(row) in planned:
            kept.setdefault(row_key(row), row)
    return list(kept.values())


# ----------------------------------------------------------------------------- writing


def _cell(value: Any) -> Any:
    """A CSV cell: empty for None, JSON for the per-follower list of a squad."""
    if value is None:
        return ""
    return json.dumps(value) if isinstance(value, list | dict) else value


class CsvAppender:
    """results.csv, one row per finished episode, each row written whole at once.

    `append` continues a file whose header `read_results` has checked; otherwise the
    file starts afresh with the header. A row that cannot be written (a full disk) is
    cut back off, so the file keeps only complete rows, and the failure is raised as
    InputError naming the file and how to go on."""

    def __init__(self, path: Path, append: bool = False) -> None:
        self.path = path
        flags = os.O_WRONLY | os.O_CREAT | os.O_APPEND | getattr(os, "O_BINARY", 0)
        try:
            self.fd = os.open(path, flags if append else flags | os.O_TRUNC, 0o666)
        except OSError as exc:
            raise self._failed(exc) from None
        self.size = os.fstat(self.fd).st_size
        if not append:
            self._write(RESULT_FIELDS)

    def __call__(self, row: dict[str, Any]) -> None:
        self._write([_cell(row.get(k)) for k in RESULT_FIELDS])

    def _write(self, cells: list[Any]) -> None:
        line = io.StringIO()
        csv.writer(line).writerow(cells)
        data = memoryview(line.getvalue().encode("utf-8"))
        try:
            while data:
                data = data[os.write(self.fd, data) :]
        except OSError as exc:
            with contextlib.suppress(OSError):
                os.ftruncate(self.fd, self.size)  # no half row; truncating needs no space
            raise self._failed(exc) from None
        self.size += len(line.getvalue().encode("utf-8"))

    def _failed(self, exc: OSError) -> InputError:
        short = exc.errno in (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC))
        then = "free some space, then" if short else "once it can be written,"
        return InputError.single(
            str(self.path),
            None,
            f"cannot write: {exc.strerror}; the finished episodes are kept: {then} "
            f"continue with: pathfollow bench --resume {self.path.parent}",
        )

    def close(self) -> None:
        os.close(self.fd)


# ----------------------------------------------------------------------------- reading


def _cell_reader(annotation: str) -> Callable[[str], Any]:
    optional = annotation.endswith("| None")
    base = annotation.removesuffix("| None").strip()
    converters: dict[str, Callable[[str], Any]] = {
        "int": int,
        "float": float,
        "bool": lambda text: {"True": True, "False": False}[text],
        "str": str,
    }
    convert = converters.get(base, json.loads)
    return (lambda text: None if text == "" else convert(text)) if optional else convert


_READERS: dict[str, Callable[[str], Any]] = {
    **{name: _cell_reader(str(f.type)) for name, f in EpisodeResult.__dataclass_fields__.items()},
    "lower_bound": _cell_reader("float | None"),
    **{name: _cell_reader("float | None") for name in METRICS},
    "latency": str,
    "scenario_file": str,
    "mode_override": str,
}


def complete_length(data: bytes) -> int:
    """The length of the complete CSV records at the start of `data`: up to the last
    line break outside a quoted cell (a cell may hold line breaks of its own)."""
    end, quotes, start = 0, 0, 0
    newline = data.find(b"\n")
    while newline != -1:
        quotes += data.count(b'"', start, newline)
        if quotes % 2 == 0:
            end = newline + 1
        start, newline = newline, data.find(b"\n", newline + 1)
    return end


def read_results(path: Path) -> list[dict[str, Any]]:
    """The complete rows of a results.csv, typed as `run_job` returns them, cells read
    back exactly (line breaks inside a quoted cell included). A last line cut off
    mid-write is dropped from the file itself; an empty file has no rows."""
    file = str(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError.single(file, None, "not found") from None
    except OSError as exc:
        raise InputError.single(file, None, f"cannot read: {exc.strerror}") from None
    end = complete_length(data)
    if end < len(data):
        os.truncate(path, end)
        data = data[:end]
    if not data:
        return []
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError.single(file, None, "not UTF-8 text") from None
    lines = list(csv.reader(io.StringIO(text, newline="")))
    if lines[0] != RESULT_FIELDS:
        raise InputError.single(file, None, "header is not this version's results.csv columns")
    rows = []
    for number, cells in enumerate(lines[1:], start=2):
        try:
            row = {k: _READERS[k](v) for k, v in zip(RESULT_FIELDS, cells, strict=True)}
        except (ValueError, KeyError, json.JSONDecodeError):
            raise InputError.single(file, f"row {number}", "not a complete result row") from None
        rows.append(row)
    return rows
