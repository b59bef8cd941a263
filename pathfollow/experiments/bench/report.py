"""The summary: groups of results rows, summary.json, and summary.md beside the paper.

One group per (scenario, controller, boids, latency), in plan order, with the fields
of docs/cli.md (`pathfollow bench`, output files). summary.md has, per latency, the
mean time to target +- its 95% confidence interval (Student's t, see `stats`), the
paper's published means (Harsadi et al. 2021, Tables 2 and 3) for comparison, then
success rate, time / lower bound and median decision cost tables.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from pathfollow.experiments.bench.stats import ci95
from pathfollow.io.atomic import atomic_write_text

# The paper's published means (s), Tables 2 and 3: {environment: {(boids, controller): t}}.
PAPER_TABLES: dict[str, dict[tuple[int | None, str], float]] = {
    "moving": {
        (None, "astar"): 9.906526,
        (70, "dpc"): 7.63544436,
        (70, "pf"): 6.98441418,
        (90, "dpc"): 7.5867491,
        (90, "pf"): 6.83753357,
    },
    "complex": {
        (None, "astar"): 10.25322,
        (70, "dpc"): 8.7916366,
        (70, "pf"): 7.43820206,
        (90, "dpc"): 8.0455804,
        (90, "pf"): 7.13606387,
    },
}


def summarize(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    groups: dict[tuple[str, str, int, str], list[dict[str, Any]]] = {}
    for row in rows:
        key = (row["scenario"], row["controller"], int(row["boids"]), row["latency"])
        groups.setdefault(key, []).append(row)
    summary = []
    for (scenario, controller, boids, latency), members in groups.items():
        times = [float(r["time_to_target"]) for r in members if r["reached"]]
        ratios = [
            float(r["time_to_target"]) / float(r["lower_bound"])
            for r in members
            if r["reached"] and r["lower_bound"]
        ]
        summary.append(
            {
                "scenario": scenario,
                "controller": controller,
                "boids": boids,
                "latency": latency,
                "runs": len(members),
                "reached_rate": len(times) / len(members),
                "time_mean": statistics.fmean(times) if times else None,
                "time_ci95": ci95(times) if len(times) > 1 else None,
                "time_lb_ratio_mean": statistics.fmean(ratios) if ratios else None,
                "path_length_mean": statistics.fmean(float(r["path_length"]) for r in members),
                "decision_ms_median": statistics.median(
                    float(r["decision_ms_median"]) for r in members
                ),
                "max_penetration": max(float(r["max_penetration"]) for r in members),
            }
        )
    return summary


def write_summary(summary: list[dict[str, Any]], out: Path) -> None:
    """summary.json and summary.md in `out`."""
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    atomic_write_text(out / "summary.md", summary_markdown(summary))


def _fmt(value: float | None, digits: int = 2) -> str:
    return (
        "-"
        if value is None or (isinstance(value, float) and math.isnan(value))
        else f"{value:.{digits}f}"
    )


def summary_markdown(summary: list[dict[str, Any]]) -> str:
    scenarios = list(dict.fromkeys(g["scenario"] for g in summary))
    columns = list(dict.fromkeys((g["boids"], g["controller"]) for g in summary))
    latencies = list(dict.fromkeys(g["latency"] for g in summary))
    by_key = {(g["scenario"], g["boids"], g["controller"], g["latency"]): g for g in summary}
    lines: list[str] = []
    head = " | ".join(f"{b} {c}" for b, c in columns)
    for latency in latencies:
        lines += [
            f"## Mean time to target (s) +- 95% CI, latency {latency}",
            "",
            f"| scenario | {head} |",
            "|---" * (len(columns) + 1) + "|",
        ]
        for s in scenarios:
            cells = []
            for b, c in columns:
                g = by_key.get((s, b, c, latency))
                cells.append(
                    "-"
                    if g is None or g["time_mean"] is None
                    else f"{g['time_mean']:.2f} +- {_fmt(g['time_ci95'])}"
                )
            lines.append(f"| {s} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += [
        "## The paper's published means (s), Tables 2 and 3",
        "",
        "| environment | A* | 70 DPC | 70 PF | 90 DPC | 90 PF |",
        "|---|---|---|---|---|---|",
    ]
    for env, table in PAPER_TABLES.items():
        vals = [
            table[(None, "astar")],
            table[(70, "dpc")],
            table[(70, "pf")],
            table[(90, "dpc")],
            table[(90, "pf")],
        ]
        lines.append(f"| {env} | " + " | ".join(f"{v:.2f}" for v in vals) + " |")
    for title, field, digits in (
        ("Success rate", "reached_rate", 2),
        ("Time / lower bound", "time_lb_ratio_mean", 2),
        ("Decision cost, median ms", "decision_ms_median", 4),
    ):
        for latency in latencies:
            lines += [
                "",
                f"## {title}, latency {latency}",
                "",
                f"| scenario | {head} |",
                "|---" * (len(columns) + 1) + "|",
            ]
            for s in scenarios:
                cells = [
                    _fmt(by_key[(s, b, c, latency)][field], digits)
                    if (s, b, c, latency) in by_key
                    else "-"
                    for b, c in columns
                ]
                lines.append(f"| {s} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
