"""Regenerate the measured parts of docs/performance.md and the README's performance table.

    pathfollow bench speed --movingai ../shared/movingai --out out/speed
    pathfollow bench scaling --out out/scaling
    python tools/performance.py out/speed out/scaling

Copies each run's Markdown between the `<!-- NAME:begin -->` and `<!-- NAME:end -->`
markers (`speed` and `scaling` in docs/performance.md, `performance` in README.md: the
targets table), stamps the machine and the date, and copies scaling.png to docs/. The
hand-written parts around the markers (the method, the profile, the reading) stay.
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import sys
import time
from pathlib import Path

from pathfollow.experiments.bench.throughput import speed_markdown, targets_markdown
from pathfollow.io.atomic import atomic_write_text

ROOT = Path(__file__).resolve().parent.parent


def machine() -> str:
    return (
        f"{os.cpu_count()}-core {platform.machine()}, Python {platform.python_version()}, "
        f"{time.strftime('%Y-%m-%d')}"
    )


def replace_between(path: Path, name: str, body: str) -> None:
    text = path.read_text(encoding="utf-8")
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    atomic_write_text(path, f"{head}{begin}\n{body.rstrip()}\n{end}{tail}")


def main() -> None:
    speed_dir, scaling_dir = (Path(a) for a in sys.argv[1:3])
    stamp = f"Measured on {machine()}.\n\n"
    speed = json.loads((speed_dir / "speed.json").read_text(encoding="utf-8"))
    performance = ROOT / "docs" / "performance.md"
    replace_between(performance, "speed", stamp + speed_markdown(speed))
    replace_between(performance, "scaling", stamp + (scaling_dir / "scaling.md").read_text())
    shutil.copyfile(scaling_dir / "scaling.png", ROOT / "docs" / "scaling.png")
    replace_between(
        ROOT / "README.md",
        "performance",
        f"`pathfollow bench speed`, {machine()} "
        "([docs/performance.md](docs/performance.md) has the rest):\n\n"
        + targets_markdown(speed["targets"]),
    )


if __name__ == "__main__":
    main()
