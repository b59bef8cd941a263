"""`bench engines`: pf against the engines, world by world, per generated family and
difficulty, from a bench directory (docs/cli.md, `bench engines`).

Reads a bench directory (`pathfollow bench run --scenarios gen:FAMILY:D ...
--controllers pf astar astar-orca`) and makes one markdown table: per family and
difficulty, the worlds, how many each controller reached, pf's mean time to target
over the worlds every controller reached, pf's time over the best of the two engines
world by world (the mean of the ratios, the worst, and how many worlds above 1.5x), and
the paired mean difference against each engine with its 95% interval (the bench's own
paired.json; an unreached episode counts as the time limit there). `write_region`
puts it between `<!-- engines:begin -->` and `<!-- engines:end -->` of a page.
"""

from __future__ import annotations

import json
import statistics
from collections import defaultdict
from pathlib import Path

from pathfollow.base.errors import InputError
from pathfollow.experiments.bench.results import read_results

ENGINES = ("astar", "astar-orca")
BEGIN, END = "<!-- engines:begin -->", "<!-- engines:end -->"
SLOW = 1.5  # pf's time over the best engine's above which a world is counted


def table(out: Path, boids: int | None = None) -> list[str]:
    """The markdown lines for the bench in `out`, at flock size `boids` (default: the
    smallest the bench ran)."""
    rows = read_results(out / "results.csv")
    if not rows:
        raise InputError.single(str(out / "results.csv"), None, "has no episodes")
    boids = min(int(r["boids"]) for r in rows) if boids is None else boids
    rows = [r for r in rows if int(r["boids"]) == boids]
    times: dict[str, dict[int, dict[str, float | None]]] = defaultdict(dict)
    for r in rows:
        reached = r["reached"] in (True, "True")
        time = float(r["time_to_target"]) if reached else None
        times[r["scenario"]].setdefault(int(r["seed"]), {})[r["controller"]] = time
    paired = json.loads((out / "paired.json").read_text())
    pairs = {
        (p["scenario"], p["against"]): p
        for p in paired
        if p["metric"] == "time" and p["latency"] == "ideal" and p["boids"] == boids
    }
    lines = [
        "| family | worlds | reached pf / astar / astar-orca | pf mean (s) "
        "| pf / best engine: mean | worst | worlds > 1.5x "
        "| pf - astar (s, 95% CI) | pf - astar-orca (s, 95% CI) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in sorted(times, key=_order):
        worlds = times[name]
        counts = [sum(w.get(c) is not None for w in worlds.values()) for c in ("pf", *ENGINES)]
        ratios = []
        pf_all = []
        for w in worlds.values():
            engines = [t for c in ENGINES if (t := w.get(c)) is not None]
            pf = w.get("pf")
            if pf is not None and engines:
                ratios.append(pf / min(engines))
            if pf is not None and all(w.get(c) is not None for c in ENGINES):
                pf_all.append(pf)
        cells = [
            name,
            str(len(worlds)),
            " / ".join(map(str, counts)),
            f"{statistics.fmean(pf_all):.2f}" if pf_all else "-",
            f"{statistics.fmean(ratios):.3f}" if ratios else "-",
            f"{max(ratios):.2f}" if ratios else "-",
            str(sum(r > SLOW for r in ratios)),
        ]
        for engine in ENGINES:
            p = pairs.get((name, engine))
            cells.append("-" if p is None else f"{p['diff_mean']:+.2f} +- {p['diff_ci95']:.2f}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _order(name: str) -> tuple[int, str]:
    families = ("clutter", "rooms", "maze", "traps", "sweepers", "gates", "crowds", "chase")
    family, _, level = name.partition("-d")
    return (families.index(family) if family in families else len(families), level)


def has_region(text: str) -> bool:
    """Whether a page's text has the engines region (BEGIN, then END)."""
    _, begin, rest = text.partition(BEGIN)
    return bool(begin) and END in rest


def write_region(doc: Path, lines: list[str]) -> None:
    """Replace the engines region of the page `doc` (it must have one) by `lines`."""
    text = doc.read_text()
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    doc.write_text(head + BEGIN + "\n" + "\n".join(lines) + "\n" + END + tail)
