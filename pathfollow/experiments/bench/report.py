"""The summary: groups of results rows, summary.json, and summary.md beside the paper.

One group per (scenario file, controller, boids, latency), in plan order, with the fields
of docs/cli.md (`pathfollow bench`, output files). summary.md has, per latency, the
mean time to target +- its 95% confidence interval (Student's t, see `stats`), the
paper's published means (Harsadi et al. 2021, Tables 2 and 3) for comparison, then
success rate, time / lower bound and median decision cost tables, the difficulty
correlations and the outcome by difficulty bin (`bins`).
"""

from __future__ import annotations

import math
import statistics
import unicodedata
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from pathfollow.experiments.bench.bins import bins_markdown, difficulty_bins
from pathfollow.experiments.bench.stats import ci95, paired_difference, wilson
from pathfollow.experiments.difficulty import METRICS, spearman
from pathfollow.io.atomic import atomic_write_json, atomic_write_text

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


GroupKey = tuple[str, str, int, str]  # scenario file, controller, boids, latency


def scenario_file(item: dict[str, Any]) -> str:
    """The scenario spec of a row or group: its file, which tells apart two files that
    share a `scenario.name` (a hand-made row without one: its name)."""
    return str(item.get("scenario_file") or item["scenario"])


def grouped(rows: Iterable[dict[str, Any]]) -> dict[GroupKey, list[dict[str, Any]]]:
    """The rows of each summary group, groups in first-seen order. A group is one
    scenario file (not one name: two files may share a name), controller, boids count
    and latency."""
    groups: dict[GroupKey, list[dict[str, Any]]] = {}
    for row in rows:
        key = (scenario_file(row), row["controller"], int(row["boids"]), row["latency"])
        groups.setdefault(key, []).append(row)
    return groups


def safe_text(text: str) -> str:
    """A name as it goes into a line of text or a Markdown table cell: `|` as `\\|`,
    line breaks and other control or format characters as their escapes (`\\n`,
    `\\u2028`), so a name can neither break a row nor add a column."""
    out = []
    for ch in text:
        if ch == "|":
            out.append("\\|")
        elif unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp"):
            out.append(ch.encode("unicode_escape").decode("ascii"))
        else:
            out.append(ch)
    return "".join(out)


def scenario_labels(items: Iterable[dict[str, Any]]) -> dict[str, str]:
    """How each scenario file of `items` (rows, groups or pairs) is shown: its name, or
    `name (file)` when several files share the name; passed through `safe_text`."""
    files: dict[str, str] = {}
    for item in items:
        files.setdefault(scenario_file(item), str(item["scenario"]))
    names = list(files.values())
    return {
        file: safe_text(name if names.count(name) == 1 else f"{name} ({file})")
        for file, name in files.items()
    }


def summarize(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    groups = grouped(rows)
    summary = []
    for (file, controller, boids, latency), members in groups.items():
        times = [float(r["time_to_target"]) for r in members if r["reached"]]
        ratios = [
            float(r["time_to_target"]) / float(r["lower_bound"])
            for r in members
            if r["reached"] and r["lower_bound"]
        ]
        counted = [counting_time(r) for r in members]
        summary.append(
            {
                "scenario": members[0]["scenario"],
                "scenario_file": file,
                "controller": controller,
                "boids": boids,
                "latency": latency,
                "runs": len(members),
                "reached_rate": len(times) / len(members),
                "reached_ci95": list(wilson(len(times), len(members))),
                "time_mean": statistics.fmean(times) if times else None,
                "time_ci95": ci95(times) if len(times) > 1 else None,
                "time_median": statistics.median(counted),
                "time_counting_failures_mean": statistics.fmean(counted),
                "time_lb_ratio_mean": statistics.fmean(ratios) if ratios else None,
                "path_length_mean": statistics.fmean(float(r["path_length"]) for r in members),
                "decision_ms_median": statistics.median(
                    float(r["decision_ms_median"]) for r in members
                ),
                "max_penetration": max(float(r["max_penetration"]) for r in members),
                **follow_means(members),
            }
        )
    return summary


FOLLOW_FIELDS = (  # results fields of follow mode (episode/follow.py), averaged per group
    "follow_in_range",
    "follow_mean_distance",
    "follow_max_lag",
    "player_contacts",
    "heading_reversals_per_min",
    "sharp_turns_per_min",
    "rest_speed_mean",
    "min_player_gap",
    "path_efficiency",
    "blocking_time",
    "blocking_share",
    "sight_share",
    "band_share",
)


def follow_means(members: list[dict[str, Any]]) -> dict[str, float | None]:
    """`FIELD_mean` of each follow field over the episodes that have it (None with
    none: a reach-mode group has only `min_player_gap` and `player_contacts`)."""
    out: dict[str, float | None] = {}
    for name in FOLLOW_FIELDS:
        values = [float(v) for r in members if (v := r.get(name)) not in (None, "")]
        out[f"{name}_mean"] = statistics.fmean(values) if values else None
    return out


def counting_time(row: dict[str, Any]) -> float:
    """Seconds to reach the player, an unreached run counting as its whole episode (the
    time limit): a controller that fails the hard worlds is not made to look faster."""
    return float(row["time_to_target"]) if row["reached"] else float(row["sim_time"])


REFERENCE = "pf"  # the paper's method: every other controller is paired against it


def paired(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (scenario, boids, latency): `pf` against each other controller on the same
    worlds (the same seeds), time of `pf` minus time of the other (s, failures counted
    as the time limit), with the 95% interval of the mean difference; for follow-mode
    episodes also the differences in each of PAIRED_FOLLOW (metric: the field)."""
    rows = list(rows)
    out = _paired(rows, "time", counting_time)
    following = [r for r in rows if r.get("follow_in_range") not in (None, "")]
    for name in PAIRED_FOLLOW:
        have = [r for r in following if r.get(name) not in (None, "")]
        if have:
            out += _paired(have, name, _field(name))
    return out


def _field(name: str) -> Callable[[dict[str, Any]], float]:
    """A results row's `name` as a number."""
    return lambda row: float(row[name])


# The follow fields paired between controllers: in range, in band, in the player's way.
PAIRED_FOLLOW = ("follow_in_range", "band_share", "blocking_share")


def _paired(
    rows: list[dict[str, Any]], metric: str, value: Callable[[dict[str, Any]], float]
) -> list[dict[str, Any]]:
    cells: dict[tuple[str, int, str], dict[str, dict[int, float]]] = {}
    names: dict[str, str] = {}
    for row in rows:
        key = (scenario_file(row), int(row["boids"]), row["latency"])
        names.setdefault(key[0], row["scenario"])
        cells.setdefault(key, {}).setdefault(row["controller"], {})[int(row["seed"])] = value(row)
    out = []
    for (file, boids, latency), by_controller in cells.items():
        mine = by_controller.get(REFERENCE)
        if mine is None:
            continue
        for other, theirs in by_controller.items():
            if other == REFERENCE:
                continue
            seeds = sorted(set(mine) & set(theirs))
            mean, half = paired_difference([mine[s] for s in seeds], [theirs[s] for s in seeds])
            out.append(
                {
                    "scenario": names[file],
                    "scenario_file": file,
                    "boids": boids,
                    "latency": latency,
                    "metric": metric,
                    "controller": REFERENCE,
                    "against": other,
                    "n": len(seeds),
                    "diff_mean": mean,
                    "diff_ci95": half,
                }
            )
    return out


def paired_words(pairs: list[dict[str, Any]]) -> list[str]:
    """One sentence per pair: which way the difference goes, and whether its 95%
    interval excludes zero (significant) or not."""
    lines = []
    labels = scenario_labels(pairs)
    for p in pairs:
        mean, half = p["diff_mean"], p["diff_ci95"]
        metric = p.get("metric", "time")
        unit, what = (" s", "") if metric == "time" else ("", f" in {metric}")
        where = f"{labels[scenario_file(p)]}, {p['boids']} boids, latency {p['latency']}"
        if math.isnan(mean):
            continue
        if math.isnan(half) or (half == 0.0 and mean == 0.0):
            verdict = "no spread to judge" if math.isnan(half) else "identical on every world"
            lines.append(f"- {where}: pf - {p['against']}{what} = {mean:+.2f}{unit} ({verdict}).")
            continue
        low, high = mean - half, mean + half
        if metric == "time":
            better = "faster" if mean < 0 else "slower"
        else:  # a share in range: more is better
            better = "more in range" if mean > 0 else "less in range"
        if low > 0.0 or high < 0.0:
            verdict = f"pf is significantly {better}"
        else:
            verdict = "not significant (the interval includes 0)"
        lines.append(
            f"- {where}: pf - {p['against']}{what} = {mean:+.2f}{unit}, 95% CI [{low:+.2f}, "
            f"{high:+.2f}] over {p['n']} paired worlds: {verdict}."
        )
    return lines


OUTCOMES = ("reached", "time_lb_ratio")


def correlations(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per controller, Spearman's rank correlation of each difficulty metric with each
    outcome over the episodes: `reached` (1 or 0) and `time_lb_ratio` (reached runs
    with a bound)."""
    by_controller: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        by_controller.setdefault(row["controller"], []).append(row)
    out = []
    for controller, members in by_controller.items():
        for metric in METRICS:
            for outcome in OUTCOMES:
                pairs = []
                for r in members:
                    x = r.get(metric)
                    if x is None:
                        continue
                    if outcome == "reached":
                        pairs.append((float(x), 1.0 if r["reached"] else 0.0))
                    elif r["reached"] and r["lower_bound"]:
                        ratio = float(r["time_to_target"]) / float(r["lower_bound"])
                        pairs.append((float(x), ratio))
                rho = spearman([p[0] for p in pairs], [p[1] for p in pairs])
                out.append(
                    {
                        "controller": controller,
                        "metric": metric,
                        "outcome": outcome,
                        "n": len(pairs),
                        "spearman": rho,
                    }
                )
    return out


def correlation_markdown(table: list[dict[str, Any]]) -> list[str]:
    controllers = list(dict.fromkeys(c["controller"] for c in table))
    lines = []
    for outcome in OUTCOMES:
        lines += [
            "",
            f"## Spearman correlation of difficulty with {outcome}",
            "",
            "| metric | " + " | ".join(controllers) + " |",
            "|---" * (len(controllers) + 1) + "|",
        ]
        for metric in METRICS:
            cells = [
                _fmt(c["spearman"])
                for c in table
                if c["metric"] == metric and c["outcome"] == outcome
            ]
            lines.append(f"| {metric.removeprefix('difficulty_')} | " + " | ".join(cells) + " |")
    return lines


def write_summary(
    summary: list[dict[str, Any]], out: Path, rows: Iterable[dict[str, Any]] = ()
) -> None:
    """summary.json, paired.json, difficulty.json, difficulty_bins.json and summary.md
    in `out`."""
    rows = list(rows)
    pairs = paired(rows)
    table = correlations(rows)
    bins = difficulty_bins(rows)
    atomic_write_json(out / "summary.json", summary)
    atomic_write_json(out / "paired.json", pairs)
    atomic_write_json(out / "difficulty.json", table)
    atomic_write_json(out / "difficulty_bins.json", bins)
    sections = correlation_markdown(table) + bins_markdown(bins)
    text = summary_markdown(summary, pairs) + "\n".join(sections) + "\n"
    atomic_write_text(out / "summary.md", text)


def _fmt(value: float | None, digits: int = 2) -> str:
    return (
        "-"
        if value is None or (isinstance(value, float) and math.isnan(value))
        else f"{value:.{digits}f}"
    )


def summary_markdown(
    summary: list[dict[str, Any]], pairs: list[dict[str, Any]] | None = None
) -> str:
    labels = scenario_labels(summary)
    scenarios = list(labels)
    columns = list(dict.fromkeys((g["boids"], g["controller"]) for g in summary))
    latencies = list(dict.fromkeys(g["latency"] for g in summary))
    by_key = {(scenario_file(g), g["boids"], g["controller"], g["latency"]): g for g in summary}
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
            lines.append(f"| {labels[s]} | " + " | ".join(cells) + " |")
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
        (
            "Mean time counting an unreached run as the time limit (s)",
            "time_counting_failures_mean",
            2,
        ),
        ("Median time, unreached runs at the time limit (s)", "time_median", 2),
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
                lines.append(f"| {labels[s]} | " + " | ".join(cells) + " |")
    if pairs:
        lines += ["", "## Which is faster: pf against each, paired by world", ""]
        lines += paired_words(pairs)
    return "\n".join(lines) + "\n"
