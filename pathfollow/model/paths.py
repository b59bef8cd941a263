"""Where the bundled scenarios live: a constant with no imports behind it, so the fast
commands (`pathfollow list`) can name them without loading the scenario loader."""

from __future__ import annotations

from pathlib import Path

BUNDLED_DIR = Path(__file__).resolve().parent.parent / "scenarios"  # shipped in the wheel
