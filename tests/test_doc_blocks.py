"""Every ```python block of README.md and docs/**/*.md runs as written.

Each block runs in its own interpreter, in a fresh directory that holds
`levels/doorway.toml` (a copy of the bundled doorway: the level the README's testing
examples are about), with SDL's dummy drivers. A block that defines `test_*` functions
is a test module: each function is called as pytest would. A block that needs a
library pathfollow does not install (a trainer such as Stable-Baselines3) carries the
comment `<!-- doc-test: skip (needs LIBRARY) -->` on the line before it and is skipped
with that reason; nothing else is skipped.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from pathfollow.model.scenario import resolve_scenario_path

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^```python\n(.*?)^```", re.M | re.S)
SKIP = re.compile(r"<!-- doc-test: skip \((needs [^)]+)\) -->\n$")
RUN_TESTS = """
for _name, _value in list(globals().items()):
    if _name.startswith("test_") and callable(_value):
        _value()
"""
TIMEOUT_S = 120


@dataclass(frozen=True)
class Block:
    """One python block: where it is, its code, and the reason it is skipped, if any."""

    page: Path
    line: int
    code: str
    skip: str | None

    @property
    def label(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def python_blocks(page: Path) -> list[Block]:
    text = page.read_text(encoding="utf-8")
    blocks = []
    for match in FENCE.finditer(text):
        before = text[: match.start()]
        skip = SKIP.search(before)
        line = before.count("\n") + 1
        blocks.append(Block(page, line, match.group(1), skip.group(1) if skip else None))
    return blocks


BLOCKS = [block for page in PAGES for block in python_blocks(page)]


def test_the_docs_have_python_blocks() -> None:
    labels = [b.label for b in BLOCKS]
    assert any(label.startswith("README.md:") for label in labels), labels
    assert any(label.startswith("docs/envs.md:") for label in labels), labels


def test_skip_markers_name_what_is_needed() -> None:
    markers = [
        (page, m)
        for page in PAGES
        for m in re.finditer(r"<!-- doc-test:.*?-->", page.read_text(encoding="utf-8"))
    ]
    bad = [
        m.group(0)
        for _, m in markers
        if not re.fullmatch(r"<!-- doc-test: skip \(needs [^)]+\) -->", m.group(0))
    ]
    assert not bad, f"malformed doc-test markers: {bad}"
    skipped = sum(b.skip is not None for b in BLOCKS)
    assert skipped == len(markers), "a doc-test marker is not on the line before a python block"


@pytest.mark.parametrize("block", BLOCKS, ids=[b.label for b in BLOCKS])
def test_python_block_runs(block: Block, tmp_path: Path) -> None:
    if block.skip is not None:
        pytest.skip(block.skip)
    (tmp_path / "levels").mkdir()
    shutil.copyfile(resolve_scenario_path("doorway"), tmp_path / "levels" / "doorway.toml")
    script = tmp_path / "block.py"
    script.write_text(block.code + RUN_TESTS, encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if not k.startswith("PATHFOLLOW_")}
    env.update(SDL_VIDEODRIVER="dummy", SDL_AUDIODRIVER="dummy", PYGAME_HIDE_SUPPORT_PROMPT="1")
    done = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    assert done.returncode == 0, f"{block.label} failed:\n{block.code}\n{done.stderr}"
