"""The viz layer's public names in one place, for callers that want all of them.

Each job has its own module:

- palette.py: `Ink` and the fixed `PALETTE` every picture is drawn in, and
  `follower_ink`, each squad member's colour;
- canvas.py: `canvas_size` and the largest canvas allowed (`canvas_problem`);
- raster.py: `Renderer`, which draws episode frames with pygame, headless;
- gif.py: `GifEncoder`, animated GIF encoding of palette-index frames (numpy and Pillow);
- frames.py: the files, written atomically: `FrameDirWriter` (numbered PNGs),
  `GifWriter` (one animated GIF in the renderer's palette), `save_png`;
- play.py: `play`, the interactive window.

Importing this module does not import pygame (test_render.py checks that).
"""

from __future__ import annotations

from pathfollow.viz.canvas import MAX_PIXELS, MAX_SIDE_PX, canvas_problem, canvas_size
from pathfollow.viz.frames import FrameDirWriter, GifWriter, save_png
from pathfollow.viz.gif import MAX_DELAY_CS, MAX_HOLD_FRAMES, MIN_DELAY_CS, GifEncoder
from pathfollow.viz.palette import PALETTE, SQUAD_INKS, Ink, follower_ink
from pathfollow.viz.play import PLAY_HELP, TRAIL_LIMIT, PlaySession, display_available, play
from pathfollow.viz.raster import (
    DEFAULT_OVERLAYS,
    FORCE_ARROW_S,
    GRID_CELL,
    MAX_TRAIL_POINTS,
    MIN_AGENT_RADIUS_PX,
    MIN_RING_SPACING_PX,
    OVERLAYS,
    Renderer,
)

__all__ = [
    "DEFAULT_OVERLAYS",
    "FORCE_ARROW_S",
    "GRID_CELL",
    "MAX_DELAY_CS",
    "MAX_HOLD_FRAMES",
    "MAX_PIXELS",
    "MAX_SIDE_PX",
    "MAX_TRAIL_POINTS",
    "MIN_AGENT_RADIUS_PX",
    "MIN_DELAY_CS",
    "MIN_RING_SPACING_PX",
    "OVERLAYS",
    "PALETTE",
    "PLAY_HELP",
    "SQUAD_INKS",
    "TRAIL_LIMIT",
    "FrameDirWriter",
    "GifEncoder",
    "GifWriter",
    "Ink",
    "PlaySession",
    "Renderer",
    "canvas_problem",
    "canvas_size",
    "display_available",
    "follower_ink",
    "play",
    "save_png",
]
