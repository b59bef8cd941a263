"""Shared test set-up: headless SDL, the bundled scenarios, a tiny scenario builder."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from pathlib import Path

import pytest

from pathfollow.model.scenario import bundled_scenarios

BUNDLED = bundled_scenarios()
BUNDLED_IDS = [p.stem for p in BUNDLED]


@pytest.fixture(params=BUNDLED, ids=BUNDLED_IDS)
def bundled_path(request: pytest.FixtureRequest) -> Path:
    path: Path = request.param
    return path
