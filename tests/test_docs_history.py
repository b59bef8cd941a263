"""README.md and docs/**/*.md describe the software as it is: no issue numbers, no commit
hashes, no "before and after" and no "used to" (the history is in CHANGELOG.md)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
HISTORY = {
    "an issue number": re.compile(r"\bissues? #?\d+", re.I),
    "an issue reference": re.compile(r"(?<![\w&/#])#\d+\b"),
    "a commit hash": re.compile(r"(?<![\w#])(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,40}\b"),
    '"used to"': re.compile(r"\bused to\b", re.I),
    '"before and after"': re.compile(r"\bbefore and after\b", re.I),
}


def history_in(text: str) -> list[str]:
    """Each history mark in the text, as `line N: what: the line`."""
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        for what, pattern in HISTORY.items():
            if pattern.search(line):
                found.append(f"line {number}: {what}: {line.strip()}")
    return found


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_the_docs_tell_no_history(page: Path) -> None:
    found = history_in(page.read_text(encoding="utf-8"))
    assert not found, f"{page.relative_to(ROOT)} (history goes to CHANGELOG.md):\n" + "\n".join(
        found
    )


@pytest.mark.parametrize(
    "line",
    [
        "the paper's speed (issue 17 asked for it)",
        "see #23 for the plan",
        "measured against commit 5966f15",
        "Every episode used to end at the first reach.",
        "## Before and after",
    ],
)
def test_each_kind_of_history_is_caught(line: str) -> None:
    assert history_in(f"fine\n{line}\n")


def test_ordinary_text_passes() -> None:
    text = "sha256 of its file; colour #1f77b4; 1e308 and 5000 boids; before the first step"
    assert history_in(text) == []
