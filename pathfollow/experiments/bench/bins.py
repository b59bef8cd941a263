"""difficulty_bins.json: per controller, outcomes by difficulty bin (docs/cli.md, bench).

A world is a (scenario spec, seed) pair: a world run by six controllers counts once.
For each metric of `experiments.difficulty.METRICS`, the distinct worlds with a value
are split into terciles `low`, `mid`, `high` by that value. Equal values always share a
bin: the two cuts fall between distinct values, each at the boundary whose count of
worlds below it is nearest to 1/3 and 2/3 of the worlds (the lower one on a tie), with
no bin left empty; a metric with only two distinct values has the bins `low` and
`high`, with one the single bin `all`. When the specs are generated families
(`gen:FAMILY:D`) the worlds are also binned by the generator's knob D
(`generator_difficulty`, one bin per D: "1", "2", "3", families pooled).

For each (metric, bin, controller): the episodes `n` in the bin's worlds, the reached
rate, the mean time to target over the lower bound of its reached runs with a bound,
and the bin's value range [low, high] over its worlds.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from typing import Any

from pathfollow.experiments.difficulty import METRICS
from pathfollow.experiments.worlds import GENERATED

GENERATOR = "generator_difficulty"  # the bin metric of a `gen:FAMILY:D` spec's knob D
TERCILES = ("low", "mid", "high")

World = tuple[str, int]


def world_of(row: dict[str, Any]) -> World:
    """(scenario spec, seed): the spec of results.csv when the row has one, else its
    scenario name."""
    return (str(row.get("scenario_file") or row["scenario"]), int(row["seed"]))


def metric_value(row: dict[str, Any], metric: str) -> float | None:
    """The row's value of a difficulty metric: None when missing, empty (a results.csv
    cell read as text), None or not finite."""
    value = row.get(metric)
    if value is None or value == "":
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def generator_difficulty(row: dict[str, Any]) -> int | None:
    """D of a `gen:FAMILY:D` spec, None for any other scenario."""
    for spec in (row.get("scenario_file"), row.get("scenario")):
        if isinstance(spec, str) and spec.startswith(GENERATED):
            knob = spec.rpartition(":")[2]
            return int(knob) if knob.isdigit() else None
    return None


def reached(row: dict[str, Any]) -> bool:
    return row["reached"] in (True, "True")


def time_lb_ratio(row: dict[str, Any]) -> float | None:
    """time_to_target / lower_bound of a reached run with a bound, else None."""
    bound = row.get("lower_bound")
    if not reached(row) or bound in (None, "") or not float(bound):
        return None
    return float(row["time_to_target"]) / float(bound)


def tercile_bins(values: dict[World, float]) -> list[tuple[str, set[World]]]:
    """The worlds split by value into terciles (fewer bins with fewer distinct values);
    equal values share a bin. In bin order, each with its worlds."""
    distinct = sorted(set(values.values()))
    k = len(distinct)
    if k == 0:
        return []
    counts = [0] * k
    index = {v: i for i, v in enumerate(distinct)}
    for v in values.values():
        counts[index[v]] += 1
    below = [sum(counts[:j]) for j in range(k + 1)]  # worlds with a value < distinct[j]
    n = len(values)
    if k == 1:
        cuts, labels = [], ["all"]
    elif k == 2:
        cuts, labels = [1], ["low", "high"]
    else:
        first = min(range(1, k - 1), key=lambda j: abs(below[j] - n / 3))
        second = min(range(first + 1, k), key=lambda j: abs(below[j] - 2 * n / 3))
        cuts, labels = [first, second], list(TERCILES)
    bounds = [0, *cuts, k]
    out = []
    for label, start, stop in zip(labels, bounds[:-1], bounds[1:], strict=True):
        members = set(distinct[start:stop])
        out.append((label, {w for w, v in values.items() if v in members}))
    return out


def difficulty_bins(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Every (metric, bin, controller) as a difficulty_bins.json entry, `generator_difficulty`
    first (when some spec is generated), then METRICS in their order; bins low to high,
    controllers in the rows' order. `reached_rate` is null with no episode in the bin,
    `time_lb_ratio_mean` with no reached run with a bound."""
    rows = list(rows)
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    by_world: dict[World, list[dict[str, Any]]] = {}
    for row in rows:
        by_world.setdefault(world_of(row), []).append(row)

    binned: list[tuple[str, str, set[World], dict[World, float]]] = []
    knobs = {
        w: float(d)
        for w, members in by_world.items()
        if (d := generator_difficulty(members[0])) is not None
    }
    for knob in sorted(set(knobs.values())):
        worlds = {w for w, d in knobs.items() if d == knob}
        binned.append((GENERATOR, str(int(knob)), worlds, knobs))
    for metric in METRICS:
        values = {}
        for w, members in by_world.items():
            found = [v for r in members if (v := metric_value(r, metric)) is not None]
            if found:
                values[w] = found[0]
        for label, worlds in tercile_bins(values):
            binned.append((metric, label, worlds, values))

    out = []
    for metric, label, worlds, values in binned:
        inside = [values[w] for w in worlds]
        for controller in controllers:
            members = [
                r for w in sorted(worlds) for r in by_world[w] if r["controller"] == controller
            ]
            ratios = [x for r in members if (x := time_lb_ratio(r)) is not None]
            out.append(
                {
                    "metric": metric,
                    "bin": label,
                    "low": min(inside),
                    "high": max(inside),
                    "worlds": len(worlds),
                    "controller": controller,
                    "n": len(members),
                    "reached_rate": (
                        sum(reached(r) for r in members) / len(members) if members else None
                    ),
                    "time_lb_ratio_mean": statistics.fmean(ratios) if ratios else None,
                }
            )
    return out


def plotted_metric(bins: list[dict[str, Any]]) -> str | None:
    """The metric plot.png draws outcomes against: the generator's knob when some world
    is generated, else the tortuosity tercile; None when there is neither."""
    present = {b["metric"] for b in bins}
    for metric in (GENERATOR, "difficulty_tortuosity"):
        if metric in present:
            return metric
    return None


def bins_markdown(bins: list[dict[str, Any]]) -> list[str]:
    """summary.md's section: per metric, bins as rows (with their value range and count
    of worlds), controllers as columns, "reached% / time-LB ratio" in each cell."""
    if not bins:
        return []
    controllers = list(dict.fromkeys(b["controller"] for b in bins))
    lines = [
        "",
        "## Outcome by difficulty bin",
        "",
        "Worlds (scenario, seed), each counted once, in terciles of each metric (equal "
        "values share a bin) and, for generated families, by their difficulty knob D "
        "(families pooled); each cell is reached % / mean time over the lower bound of "
        "the reached runs with one.",
    ]
    cells: dict[tuple[str, str], dict[str, dict[str, Any]]] = {}
    for b in bins:
        cells.setdefault((b["metric"], b["bin"]), {})[b["controller"]] = b
    for metric in dict.fromkeys(b["metric"] for b in bins):
        lines += [
            "",
            f"### {metric.removeprefix('difficulty_')}",
            "",
            "| bin | range | worlds | " + " | ".join(controllers) + " |",
            "|---" * (len(controllers) + 3) + "|",
        ]
        for (m, label), by_controller in cells.items():
            if m != metric:
                continue
            first = next(iter(by_controller.values()))
            span = value_range(first["low"], first["high"])
            row = [_cell(by_controller.get(c)) for c in controllers]
            lines.append(f"| {label} | {span} | {first['worlds']} | " + " | ".join(row) + " |")
    return lines


def value_range(low: float, high: float) -> str:
    """A bin's range as shown: `low - high`, one number when they are equal."""
    return f"{low:.4g}" if low == high else f"{low:.4g} - {high:.4g}"


def _cell(entry: dict[str, Any] | None) -> str:
    if entry is None or entry["reached_rate"] is None:
        return "-"
    ratio = entry["time_lb_ratio_mean"]
    return f"{100 * entry['reached_rate']:.0f}% / " + ("-" if ratio is None else f"{ratio:.2f}")
