"""`pathfollow play`: the keyboard drives the player (headless, SDL dummy driver, with
injected key events), and without a display the command says so and exits 2."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from pathfollow.model.scenario import load_scenario
from pathfollow.model.vary import draw

pygame = pytest.importorskip("pygame")


def test_keys_drive_the_player(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # set by the caller: a "display"
    from pathfollow.viz.play import play

    scenario = load_scenario("complex", ["player.speed=3"])
    # The episode's world: complex draws its starts from the seed ([vary]).
    start = draw(scenario, 0).scenario.player.position  # near (34, 34), open to the left

    def keys(frame: int) -> None:
        events = {
            0: [(pygame.KEYDOWN, pygame.K_LEFT)],
            30: [(pygame.KEYUP, pygame.K_LEFT), (pygame.KEYDOWN, pygame.K_s)],
            60: [(pygame.KEYUP, pygame.K_s), (pygame.KEYDOWN, pygame.K_k)],
            61: [(pygame.KEYDOWN, pygame.K_SPACE)],  # pause
        }
        for kind, key in events.get(frame, []):
            pygame.event.post(pygame.event.Event(kind, key=key))

    session = play(
        scenario, "pf", 0, scale=5.0, fps=0, max_frames=80, screenshot_dir=tmp_path, on_frame=keys
    )
    dx = session.player[0] - start[0]
    dy = session.player[1] - start[1]
    step = 3.0 * scenario.dt  # units per step at speed 3
    # 30 frames left (one step each), then 30 frames down (s), then nothing.
    assert dx == pytest.approx(-30 * step, abs=2 * step)
    assert dy == pytest.approx(-30 * step, abs=2 * step)
    assert session.paused and session.steps < 80  # paused at frame 61
    assert [p.name for p in session.screenshots] == ["pathfollow_000.png"]
    assert session.screenshots[0].read_bytes()[:4] == b"\x89PNG"


def test_without_a_display_it_says_so_and_exits_2() -> None:
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")
    }
    proc = subprocess.run(
        [sys.executable, "-m", "pathfollow", "play", "moving"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "display" in proc.stderr and "Traceback" not in proc.stderr


def test_k_makes_a_missing_screenshot_folder(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--screenshots is a directory flag: a missing folder is made at the first K, as
    --frames and --out make theirs; a screenshot that cannot be written is reported
    and the session goes on."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    from pathfollow.viz.play import play

    folder = tmp_path / "some" / "missing" / "dir"
    blocked = tmp_path / "blocked"
    blocked.write_text("a file where the folder would go")

    def keys(frame: int) -> None:
        if frame in (1, 3):
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_k))

    scenario = load_scenario("moving")
    session = play(
        scenario, "direct", 0, 5.0, fps=0, max_frames=5, screenshot_dir=folder, on_frame=keys
    )
    assert session.screenshots == [folder / "pathfollow_000.png", folder / "pathfollow_001.png"]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in session.screenshots)

    session = play(
        scenario,
        "direct",
        0,
        5.0,
        fps=0,
        max_frames=5,
        screenshot_dir=blocked / "sub",
        on_frame=keys,
    )
    assert session.frames == 5 and session.screenshots == []
    shot = blocked / "sub" / "pathfollow_000.png"
    assert f"{shot}: cannot write: " in capsys.readouterr().err


def test_play_refuses_a_screenshot_folder_under_a_file(tmp_path: Path) -> None:
    blocked = tmp_path / "blocked"
    blocked.write_text("x")
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pathfollow",
            "play",
            "moving",
            "--screenshots",
            str(blocked / "sub"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 2
    assert (
        proc.stderr.strip()
        == f"pathfollow: --screenshots {blocked / 'sub'}: {blocked} is not a directory"
    )
