"""plot.png: grouped bars of mean time to target with 95% whiskers, the paper's means as markers.

One panel per scenario, one bar per boids x controller and latency, the published
means of Harsadi et al. 2021 (Tables 2 and 3) as black diamonds (docs/cli.md,
`pathfollow bench`, output files). matplotlib (Agg backend) is imported only when a
plot is drawn, so importing the bench costs no matplotlib.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pathfollow.experiments.bench.report import PAPER_TABLES
from pathfollow.io.atomic import atomic_write


def plot(summary: list[dict[str, Any]], path: Path) -> None:
    """Grouped bars of mean time with 95% whiskers; the paper's means as markers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    latencies = list(dict.fromkeys(g["latency"] for g in summary))
    scenarios = list(dict.fromkeys(g["scenario"] for g in summary))
    columns = list(dict.fromkeys((g["boids"], g["controller"]) for g in summary))
    fig, axes = plt.subplots(1, len(scenarios), figsize=(5.5 * len(scenarios), 4.2), squeeze=False)
    width = 0.8 / max(1, len(latencies))
    for ax, scenario in zip(axes[0], scenarios, strict=True):
        for li, latency in enumerate(latencies):
            xs, means, errs = [], [], []
            for ci, (b, c) in enumerate(columns):
                g = next(
                    (
                        g
                        for g in summary
                        if (g["scenario"], g["boids"], g["controller"], g["latency"])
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
        paper = PAPER_TABLES.get(scenario, {})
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
        ax.set_title(scenario)
        ax.set_ylabel("mean time to target (s)")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110), sync=False)
    plt.close(fig)
