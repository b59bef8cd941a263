"""pf against the engines, world by world, per generated family and difficulty.

Reads a bench directory (`pathfollow bench --scenarios gen:FAMILY:D ... --controllers
pf astar astar-orca`) and writes one markdown table: per family and difficulty, the
worlds, how many each controller reached, pf's mean time to target over the worlds
every controller reached, pf's time over the best of the two engines world by world
(the mean of the ratios, the worst, and how many worlds above 1.5x), and the paired
mean difference against each engine with its 95% interval (the bench's own
paired.json; an unreached episode counts as the time limit there). With `--doc
FILE` it replaces the region between `<!-- engines:begin -->` and
`<!-- engines:end -->` of FILE instead of printing.

    python tools/engine_table.py out/families --doc docs/pf.md
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path

from pathfollow.experiments.bench import read_results

ENGINES = ("astar", "astar-orca")
BEGIN, END = "<!-- engines:begin -->", "<!-- engines:end -->"
SLOW = 1.5  # pf's time over the best engine's above which a world is counted


def table(out: Path, boids: int | None = None) -> list[str]:
    """The markdown lines for the bench in `out`, at flock size `boids` (default: the
    smallest the bench ran)."""
    rows = read_results(out / "results.csv")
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bench", type=Path, help="a bench directory (results.csv, paired.json)")
    parser.add_argument("--doc", type=Path, help="write the table into this markdown file")
    parser.add_argument("--boids", type=int, help="flock size (default: the smallest run)")
    args = parser.parse_args(argv)
    lines = table(args.bench, args.boids)
    if args.doc is None:
        print("\n".join(lines))
        return 0
    text = args.doc.read_text()
    head, begin, rest = text.partition(BEGIN)
    _, end, tail = rest.partition(END)
    if not begin or not end:
        print(f"{args.doc}: no {BEGIN} ... {END} region", file=sys.stderr)
        return 2
    args.doc.write_text(head + BEGIN + "\n" + "\n".join(lines) + "\n" + END + tail)
    return 0


if __name__ == "__main__":
    sys.exit(main())
