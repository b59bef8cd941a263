"""results.csv: one row per episode, appended as it finishes, and read back for a resume.

Columns and cell encoding are those of docs/cli.md (`pathfollow bench`, output files):
every `EpisodeResult` field, then `lower_bound`, `latency` and `scenario_file`; an
empty cell is None, booleans are `True`/`False`, floats are written with repr (so they
read back bit for bit) and the per-follower list of a squad is JSON.

Interruption and resumption: every finished episode is already on disk, since each row
is flushed as it is written, and a half-written last line, should the process die
mid-write, is dropped when the run resumes. Rows match the plan's jobs on `row_key` =
`job_key` (scenario file, controller, boids, seed, latency, mode override); `kept_rows` picks the
first row of each planned job, so a resumed run summarizes exactly the plan.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable, Iterable, Sequence
from dataclasses import astuple
from pathlib import Path
from typing import Any

from pathfollow.base.errors import InputError
from pathfollow.episode.metrics import EpisodeResult
from pathfollow.experiments.bench.planning import Job
from pathfollow.experiments.difficulty import METRICS
from pathfollow.io.atomic import atomic_write_text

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
    """results.csv, one row per finished episode, flushed at once. `append` continues
    a file whose header and rows `read_results` has already checked."""

    def __init__(self, path: Path, append: bool = False) -> None:
        self.fh = path.open("a" if append else "w", newline="", encoding="utf-8")
        self.writer = csv.DictWriter(self.fh, fieldnames=RESULT_FIELDS)
        if not append:
            self.writer.writeheader()
        self.fh.flush()

    def __call__(self, row: dict[str, Any]) -> None:
        self.writer.writerow({k: _cell(row.get(k)) for k in RESULT_FIELDS})
        self.fh.flush()

    def close(self) -> None:
        self.fh.close()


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


def read_results(path: Path) -> list[dict[str, Any]]:
    """The complete rows of a results.csv, typed as `run_job` returns them. A last line
    cut off mid-write (no newline) is dropped from the file itself."""
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError.single(file, None, "not found") from None
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
        atomic_write_text(path, text)
    lines = list(csv.reader(text.splitlines()))
    if not lines or lines[0] != RESULT_FIELDS:
        raise InputError.single(file, None, "header is not this version's results.csv columns")
    rows = []
    for number, cells in enumerate(lines[1:], start=2):
        try:
            row = {k: _READERS[k](v) for k, v in zip(RESULT_FIELDS, cells, strict=True)}
        except (ValueError, KeyError, json.JSONDecodeError):
            raise InputError.single(file, f"line {number}", "not a complete result row") from None
        rows.append(row)
    return rows
