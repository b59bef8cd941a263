"""`bench --html`: report.html beside summary.md, with replays of chosen episodes.

For each summary group (scenario x controller x boids x latency) these episodes are
replayed: the worst (an unreached one first, else the longest to the target; ties to
the lower seed), the median (by time, an unreached run counting as its time limit,
as the summary's median does), and the first `FAILURES_PER_GROUP` unreached ones.
They are run again from their results.csv row (runs are deterministic; a `charged`
run depends on the machine's speed, so its replay is a fresh run of the same world
and may differ) and written to `replays/` as `run --html` would (viz/replay.py), at
most `MAX_REPLAYS` of them, in group order.

report.html shows summary.md (its headings, tables and paragraphs as HTML), plot.png
beside it, and a table of the groups with links to their replays. It links to files
next to it, so the directory is opened as it is, from disk, with no server.
"""

from __future__ import annotations

import hashlib
import html
import re
import statistics
from pathlib import Path
from typing import Any

from pathfollow.episode.runner import FrameOptions, run_episode
from pathfollow.experiments.bench.outdir import REPLAYS, REPORT, locked
from pathfollow.experiments.bench.report import (
    counting_time,
    grouped,
    scenario_file,
    scenario_labels,
)
from pathfollow.experiments.bench.results import read_results
from pathfollow.experiments.worlds import resolve_world
from pathfollow.io.atomic import atomic_write_text
from pathfollow.viz.replay import ReplayFrames, write_replay

MAX_REPLAYS = 200  # replays written per report at most
FAILURES_PER_GROUP = 5  # unreached episodes replayed per group, beyond the worst
NAME_CHARS = 64  # characters of a scenario's name in a replay's file name at most


def chosen_episodes(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per group, in first-seen order: {"group": key, "worst": row, "median": row,
    "unreached": its first `FAILURES_PER_GROUP` unreached rows by seed, "unreached_count"}."""
    chosen = []
    for key, members in grouped(rows).items():
        worst = max(members, key=lambda r: (not r["reached"], counting_time(r), -r["seed"]))
        ordered = sorted(members, key=lambda r: (counting_time(r), r["seed"]))
        middle = statistics.median_low(range(len(ordered)))
        unreached = sorted((r for r in members if not r["reached"]), key=lambda r: r["seed"])
        chosen.append(
            {
                "group": key,
                "worst": worst,
                "median": ordered[middle],
                "unreached": unreached[:FAILURES_PER_GROUP],
                "unreached_count": len(unreached),
            }
        )
    return chosen


def replay_name(row: dict[str, Any], shared: bool = False) -> str:
    """The replay file of a row: `SCENARIO-CONTROLLER-bBOIDS-LATENCY-seedN.html`, the
    scenario's name reduced to letters, digits, `_.-` and at most `NAME_CHARS` of them.
    A name cut short, or `shared` by several scenario files, is followed by `-` and 8
    hex digits of its file's sha256, so every file has its own replays and every name
    fits in a file name."""
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(row["scenario"]))
    if shared or len(stem) > NAME_CHARS:
        digest = hashlib.sha256(scenario_file(row).encode("utf-8")).hexdigest()[:8]
        stem = f"{stem[:NAME_CHARS]}-{digest}"
    return f"{stem}-{row['controller']}-b{row['boids']}-{row['latency']}-seed{row['seed']}.html"


def replay_row(row: dict[str, Any], path: Path) -> None:
    """Run the episode of a results.csv row again and write its replay."""
    scenario = resolve_world(row["scenario_file"], [f"flock.count={row['boids']}"], row["seed"])
    frames = ReplayFrames()
    result, trace = run_episode(
        scenario,
        row["controller"],
        row["seed"],
        record_trace=True,
        frames=FrameOptions(frames.add, 1),
        latency=row["latency"],
        mode=row["mode_override"] or None,
    )
    write_replay(path, trace.scenario or scenario, result, trace, frames)


def markdown_html(text: str) -> str:
    """The subset of Markdown summary.md uses: `#` headings, `|` tables (the second
    line the separator), paragraphs, and `code`."""

    def inline(s: str) -> str:
        return re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(s))

    out: list[str] = []
    lines = text.splitlines()
    k = 0
    while k < len(lines):
        line = lines[k]
        if line.startswith("#"):
            level = min(len(line) - len(line.lstrip("#")) + 1, 6)
            out.append(f"<h{level}>{inline(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("|"):
            block = []
            while k < len(lines) and lines[k].startswith("|"):
                block.append(table_cells(lines[k]))
                k += 1
            head, body = block[0], block[2:]
            out.append("<table><tr>" + "".join(f"<th>{inline(c)}</th>" for c in head) + "</tr>")
            for cells in body:
                out.append("<tr>" + "".join(f"<td>{inline(c)}</td>" for c in cells) + "</tr>")
            out.append("</table>")
            continue
        elif line.strip():
            out.append(f"<p>{inline(line)}</p>")
        k += 1
    return "\n".join(out)


def table_cells(line: str) -> list[str]:
    """The cells of a Markdown table row; `\\|` is a `|` inside a cell (`safe_text`)."""
    inner = line.strip().removeprefix("|").removesuffix("|")
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", inner)]


def _episode_cell(row: dict[str, Any], link: str | None) -> str:
    what = (
        f"seed {row['seed']}: {float(row['time_to_target']):.2f} s"
        if row["reached"]
        else f"seed {row['seed']}: not reached"
    )
    return f'<a href="{html.escape(link)}">{what}</a>' if link else html.escape(what)


def write_bench_report(out: Path, max_replays: int = MAX_REPLAYS) -> Path:
    """Write out/replays/*.html and out/report.html for the bench in `out`, holding
    the directory locked (`outdir.locked`) while it writes."""
    with locked(out):
        return _write_report(out, max_replays)


def _write_report(out: Path, max_replays: int) -> Path:
    rows = read_results(out / "results.csv")
    chosen = chosen_episodes(rows)
    labels = scenario_labels(rows)
    names = [str(r["scenario"]) for r in {scenario_file(r): r for r in rows}.values()]
    (out / REPLAYS).mkdir(exist_ok=True)
    written: dict[str, str] = {}
    table = [
        "<table><tr><th>scenario</th><th>controller</th><th>boids</th><th>latency</th>"
        "<th>worst episode</th><th>median episode</th><th>unreached</th></tr>"
    ]

    def link(row: dict[str, Any]) -> str:
        name = replay_name(row, names.count(str(row["scenario"])) > 1)
        if name not in written and len(written) < max_replays:
            replay_row(row, out / REPLAYS / name)
            written[name] = f"{REPLAYS}/{name}"
        return _episode_cell(row, written.get(name))

    for group in chosen:
        links = [link(group["worst"]), link(group["median"])]
        failed = [link(row) for row in group["unreached"]]
        more = group["unreached_count"] - len(failed)
        links.append(", ".join(failed + ([f"and {more} more"] if more > 0 else [])) or "none")
        file, controller, boids, latency = group["group"]
        label = labels[file].replace("\\|", "|")  # the Markdown escape is not needed here
        cells = [html.escape(str(v)) for v in (label, controller, boids, latency)]
        table.append("<tr>" + "".join(f"<td>{c}</td>" for c in [*cells, *links]) + "</tr>")
    table.append("</table>")
    summary = (out / "summary.md").read_text(encoding="utf-8")
    capped = (
        f"<p>Replays are capped at {max_replays}; the rest are not linked.</p>"
        if len(written) >= max_replays
        else ""
    )
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>pathfollow bench report</title>
<style>
body {{ font: 14px/1.45 system-ui, sans-serif; margin: 20px; color: #18181c; }}
table {{ border-collapse: collapse; margin: 8px 0 16px; }}
th, td {{ border: 1px solid #ccc; padding: 2px 8px; text-align: left; }}
img {{ max-width: 100%; }}
</style></head><body>
<h1>pathfollow bench report</h1>
<p>{len(rows)} episodes in <code>{html.escape(str(out))}</code>; per group its worst and
median episode and its first unreached ones, each a replay (<code>run --html</code>).</p>
<h2>Episodes</h2>
{capped}
{chr(10).join(table)}
<h2>Plot</h2>
<img src="plot.png" alt="bench plot">
<h2>Summary</h2>
{markdown_html(summary)}
</body></html>
"""
    path = out / REPORT
    atomic_write_text(path, page)
    return path
