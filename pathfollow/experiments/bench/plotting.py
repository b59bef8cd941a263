"""plot.png: grouped bars of mean time to target with 95% whiskers, the paper's means as markers.

First row: one panel per scenario, one bar per boids x controller and latency, the
published means of Harsadi et al. 2021 (Tables 2 and 3) as black diamonds. Second row,
when some world has difficulty bins (`bins`): reached rate and time over the lower
bound against the generator's difficulty knob (or, with no generated world, the
tortuosity tercile), one line per controller (docs/cli.md, `pathfollow bench`, output
files). matplotlib (Agg backend) is imported only when a plot is drawn, so importing
the bench costs no matplotlib.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pathfollow.experiments.bench.bins import GENERATOR, plotted_metric, value_range
from pathfollow.experiments.bench.report import PAPER_TABLES, scenario_file, scenario_labels
from pathfollow.io.atomic import atomic_write


def plot(summary: list[dict[str, Any]], path: Path, bins: Sequence[dict[str, Any]] = ()) -> None:
    """Grouped bars of mean time with 95% whiskers, the paper's means as markers; below
    them, with difficulty `bins` (`bins.difficulty_bins`), outcome against difficulty."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    latencies = list(dict.fromkeys(g["latency"] for g in summary))
    labels = scenario_labels(summary)
    scenarios = list(labels)  # one panel per scenario file
    names = {scenario_file(g): g["scenario"] for g in summary}
    columns = list(dict.fromkeys((g["boids"], g["controller"]) for g in summary))
    metric = plotted_metric(list(bins))
    wide = 5.5 * max(len(scenarios), 2 if metric else 1)
    fig = plt.figure(figsize=(wide, 8.4 if metric else 4.2), layout="constrained")
    grid = fig.add_gridspec(2 if metric else 1, 1)
    top = fig.add_subfigure(grid[0])
    bottom = fig.add_subfigure(grid[1]) if metric else None
    axes = top.subplots(1, len(scenarios), squeeze=False)
    width = 0.8 / max(1, len(latencies))
    for ax, scenario in zip(axes[0], scenarios, strict=True):
        for li, latency in enumerate(latencies):
            xs, means, errs = [], [], []
            for ci, (b, c) in enumerate(columns):
                g = next(
                    (
                        g
                        for g in summary
                        if (scenario_file(g), g["boids"], g["controller"], g["latency"])
                        == (scenario, b, c, latency)
                    ),
                    None,
                )
                if g is None or g["time_mean"] is None:
                    continue
                xs.append(ci + (li - (len(latencies) - 1) / 2) * width)
                means.append(g["time_mean"])
                errs.append(g["time_ci95"] or 0.0)
            ax.bar(xs, means, width * 0.95, yerr=errs, capsize=3, label=f"ours, {latency}")
        paper = PAPER_TABLES.get(names[scenario], {})
        px = [
            ci
            for ci, (b, c) in enumerate(columns)
            if (b, c) in paper or (c == "astar" and (None, "astar") in paper)
        ]
        py = [
            paper.get((b, c), paper.get((None, "astar"), math.nan))
            if c == "astar"
            else paper[(b, c)]
            for b, c in (columns[i] for i in px)
        ]
        ax.scatter(px, py, marker="D", color="black", zorder=5, label="paper")
        ax.set_xticks(range(len(columns)), [f"{c}\n{b} boids" for b, c in columns], fontsize=8)
        ax.set_title(labels[scenario].replace("$", r"\$"))  # no mathtext from a name
        ax.set_ylabel("mean time to target (s)")
    axes[0][0].legend(fontsize=8)
    if metric and bottom is not None:
        _outcome_panels(bottom, [b for b in bins if b["metric"] == metric], metric)
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110), sync=False)
    plt.close(fig)


def _outcome_panels(fig: Any, bins: list[dict[str, Any]], metric: str) -> None:
    """Reached rate and mean time / lower bound per bin of `metric`, one line per
    controller (a gap where a bin has no value)."""
    labels = list(dict.fromkeys(b["bin"] for b in bins))
    ranges = {b["bin"]: (b["low"], b["high"]) for b in bins}
    ticks = [
        label if metric == GENERATOR else f"{label}\n{value_range(*ranges[label])}"
        for label in labels
    ]
    name = (
        "generator difficulty"
        if metric == GENERATOR
        else f"{metric.removeprefix('difficulty_')} tercile"
    )
    controllers = list(dict.fromkeys(b["controller"] for b in bins))
    axes = fig.subplots(1, 2, squeeze=False)[0]
    for ax, field, ylabel in zip(
        axes,
        ("reached_rate", "time_lb_ratio_mean"),
        ("reached rate", "mean time / lower bound (reached)"),
        strict=True,
    ):
        for controller in controllers:
            cell = {b["bin"]: b[field] for b in bins if b["controller"] == controller}
            ys = [math.nan if cell.get(label) is None else cell[label] for label in labels]
            ax.plot(range(len(labels)), ys, marker="o", label=controller)
        ax.set_xticks(range(len(labels)), ticks, fontsize=8)
        ax.set_xlabel(name)
        ax.set_ylabel(ylabel)
        ax.set_title(f"{ylabel} by {name}")
    axes[0].set_ylim(-0.05, 1.05)
    axes[0].legend(fontsize=8)
