"""scaling.png: one log-log panel per sweep of `bench scaling`, points and fitted lines.

Each size sweep's panel has the wall-clock cost of a step (ms, filled points) and of
the start-up (ms, hollow points) against the size, each with its least-squares line in
log-log space (`loglog.fit_line`) and its exponent k in the legend; a point of size 0
has no place on a log axis and is quoted in the corner instead. The controller sweep's
panel has one bar per controller (step cost, log axis) and its start-up as a marker.
matplotlib (Agg backend) is imported only when the plot is drawn (docs/cli.md,
`bench scaling`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pathfollow.experiments.bench.loglog import fit_line
from pathfollow.io.atomic import atomic_write

COLUMNS = 3  # panels per row
SERIES = (  # field, to ms, colour, line, label
    ("step_ms", 1.0, "tab:blue", "-", "step"),
    ("startup_s", 1e3, "tab:red", "--", "start-up"),
)


def plot_scaling(report: dict[str, Any], path: Path) -> None:
    """Draw `report` (`scaling.run_scaling`) into the PNG at `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sweeps = report["sweeps"]
    rows = math.ceil(len(sweeps) / COLUMNS)
    fig, grid = plt.subplots(
        rows, COLUMNS, figsize=(5.0 * COLUMNS, 4.2 * rows), layout="constrained", squeeze=False
    )
    axes = list(grid.ravel())
    for ax in axes[len(sweeps) :]:
        ax.set_visible(False)
    for ax, sweep in zip(axes, sweeps, strict=False):
        ax.set_title(f"{sweep['name']}: {sweep['world']}", fontsize=9)
        if sweep["exponent"] is None and all(p["size"] is None for p in sweep["points"]):
            _controllers(ax, sweep["points"])
        else:
            _sizes(ax, sweep)
        ax.set_ylabel("wall-clock ms")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110), sync=False)
    plt.close(fig)


def _sizes(ax: Any, sweep: dict[str, Any]) -> None:
    points = [p for p in sweep["points"] if p["size"] > 0]
    xs = [p["size"] for p in points]
    for key, scale, colour, line, label in SERIES:
        ys = [p[key] * scale for p in points]
        slope, intercept = fit_line(xs, ys)
        hollow = "none" if key == "startup_s" else colour
        ax.plot(xs, ys, "o", color=colour, mfc=hollow)
        if math.isfinite(slope):
            fitted = [math.exp(intercept) * x**slope for x in xs]
            ax.plot(xs, fitted, line, color=colour, label=f"{label} (ms): k = {slope:.2f}")
    ax.set_xscale("log")
    ax.set_xlabel(sweep["quantity"])
    zero = [p for p in sweep["points"] if p["size"] <= 0]
    if zero:
        quoted = ", ".join(f"{p['step_ms']:.3f}" for p in zero)
        note = f"size 0 (off the log axis): step {quoted} ms"
        ax.text(0.02, 0.02, note, transform=ax.transAxes, fontsize=7)


def _controllers(ax: Any, points: list[dict[str, Any]]) -> None:
    names = [p["controller"] for p in points]
    ax.bar(names, [p["step_ms"] for p in points], color="tab:blue", label="step (ms)")
    startup = [p["startup_s"] * 1e3 for p in points]
    ax.plot(names, startup, "o", color="tab:red", mfc="none", label="start-up (ms)")
    ax.tick_params(axis="x", labelrotation=30)
