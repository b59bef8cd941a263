"""`pathfollow play`: a window where the keyboard drives the player and the followers run.

The window and its events are pygame's (pygame-ce, https://pyga.me/docs/), imported
lazily as in raster.py, so `import pathfollow.viz.play` costs nothing. The video driver
is the user's (a desktop session, or SDL_VIDEODRIVER); only the audio driver is set to
"dummy", and `pygame.init()` is never called (it prints ALSA errors on machines without a
sound card). Each frame is drawn by `Renderer` (raster.py) and the episode advances with
`Episode.step()` (pathfollow.episode.runner), the same step a headless run takes. The
command, its flags and its keys are described in docs/cli.md ("`pathfollow play`").
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final

from pathfollow.base import interrupt
from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.viz.raster import Renderer

PLAY_HELP: Final = (
    "arrows/WASD move the player | space pause | N one step | R restart | "
    "B boids, O rings, V waypoint and force, T trail, G grid | K screenshot | Esc quit"
)
TRAIL_LIMIT: Final = 2000  # points kept in the interactive trail


def display_available() -> bool:
    """A window can open: a caller-chosen SDL driver, or a desktop session on Linux."""
    if os.environ.get("SDL_VIDEODRIVER"):
        return True
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


@dataclass
class PlaySession:
    """What an interactive session ended with (for the CLI's summary and for tests)."""

    frames: int = 0
    steps: int = 0
    player: Vec = (0.0, 0.0)
    follower: Vec = (0.0, 0.0)
    reached: bool = False
    paused: bool = False
    screenshots: list[Path] = field(default_factory=list)


def _screenshot(renderer: Renderer, directory: Path, index: int) -> Path | None:
    """Save the window's image as `directory/pathfollow_NNN.png`, making the directory
    when it is missing. A screenshot that cannot be written is reported on stderr and
    the session goes on."""
    shot = directory / f"pathfollow_{index:03d}.png"
    try:
        directory.mkdir(parents=True, exist_ok=True)
        renderer.save_png(shot)
    except OSError as exc:
        print(f"{shot}: cannot write: {exc.strerror or exc}", file=sys.stderr)
        return None
    return shot


def play(
    scenario: Scenario,
    controller: str | None,
    seed: int | None,
    scale: float,
    fps: float = 60.0,
    max_frames: int | None = None,
    screenshot_dir: Path = Path("."),
    on_frame: Callable[[int], None] | None = None,
) -> PlaySession:
    """Open a window, let the keyboard drive the player, and run the followers.

    `on_frame(k)` is called before frame k handles its events (tests post key events
    there); `max_frames` ends the session, as does closing the window or Esc. `fps` 0
    runs as fast as possible.
    """
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    from pathfollow.episode.runner import Episode

    pygame.display.init()
    renderer = Renderer(scenario, scale=scale)
    screen = pygame.display.set_mode(renderer.size)
    pygame.display.set_caption(f"pathfollow: {scenario.name} - {PLAY_HELP}")
    toggles = {pygame.K_b: "boids", pygame.K_o: "rings", pygame.K_t: "trail", pygame.K_g: "grid"}
    moves = {
        pygame.K_RIGHT: (1, 0),
        pygame.K_d: (1, 0),
        pygame.K_LEFT: (-1, 0),
        pygame.K_a: (-1, 0),
        pygame.K_UP: (0, 1),
        pygame.K_w: (0, 1),
        pygame.K_DOWN: (0, -1),
        pygame.K_s: (0, -1),
    }
    # Real time at `fps`; one physics step per frame when running flat out (fps 0).
    steps_per_frame = max(1, round(1.0 / (fps * scenario.dt))) if fps > 0 else 1
    session = PlaySession()

    def start() -> Episode:  # a companion walks with you, for as long as you play
        return Episode.start(
            scenario,
            controller,
            seed,
            "follow",
            trail_every=steps_per_frame,
            trail_limit=TRAIL_LIMIT,
            time_limit=False,
        )

    ep = start()
    held: set[int] = set()
    clock = pygame.time.Clock()
    try:
        while max_frames is None or session.frames < max_frames:
            interrupt.check()
            if on_frame is not None:
                on_frame(session.frames)
            single_step = False
            for event in pygame.event.get():
                if event.type == pygame.QUIT:
                    return session
                if event.type == pygame.KEYUP:
                    held.discard(event.key)
                if event.type != pygame.KEYDOWN:
                    continue
                held.add(event.key)
                if event.key in (pygame.K_ESCAPE, pygame.K_q):
                    return session
                if event.key == pygame.K_SPACE:
                    session.paused = not session.paused
                elif event.key == pygame.K_n:
                    single_step = True
                elif event.key == pygame.K_r:
                    ep = start()
                elif event.key == pygame.K_k:
                    shot = _screenshot(renderer, screenshot_dir, len(session.screenshots))
                    if shot is not None:
                        session.screenshots.append(shot)
                elif event.key in toggles:
                    renderer.overlays ^= {toggles[event.key]}
                elif event.key == pygame.K_v:
                    renderer.overlays ^= {"waypoint", "force"}
            dx = sum(moves[k][0] for k in held if k in moves)
            dy = sum(moves[k][1] for k in held if k in moves)
            norm = math.hypot(dx, dy)
            speed = scenario.player.speed
            world = ep.world
            world.drive_player((dx / norm * speed, dy / norm * speed) if norm else (0.0, 0.0))
            if not session.paused or single_step:
                for _ in range(steps_per_frame):
                    ep.step()
                    session.steps += 1
            session.reached = ep.reached
            renderer.draw(ep.frame())
            screen.blit(renderer.surface, (0, 0))
            pygame.display.flip()
            session.frames += 1
            session.player, session.follower = world.player_position, world.follower_pose(0)[0]
            if fps > 0:
                clock.tick(fps)
        return session
    finally:
        pygame.display.quit()
