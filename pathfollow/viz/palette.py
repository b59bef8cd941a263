"""The one fixed palette every picture is drawn in: `Ink` names each entry of `PALETTE`.

Frames are drawn on an 8-bit palettised surface with this palette and no anti-aliasing
(raster.py), so every pixel already *is* a palette index: PNG frames (frames.py) and
GIF frames (gif.py) store those indices as they are, and the GIF needs no colour
quantisation at all. Quantising is what made GIFs slow: during development a 300-frame
GIF took 15.8 s with Pillow's default adaptive quantisation and 2.2 s with a fixed
8-colour palette and no dithering; that is why the palette is fixed (the current figure
is in README.md, "Performance", measured by `pathfollow bench core`).

Standard library only, so the palette can be read without pygame or Pillow.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Final


class Ink(IntEnum):
    """Palette index of each thing drawn (the value is the index into `PALETTE`)."""

    BACKGROUND = 0
    BORDER = 1
    WALL = 2
    OBSTACLE = 3
    RING = 4
    BOID = 5
    TRAIL = 6
    WAYPOINT = 7
    FORCE = 8
    PLAYER = 9
    FOLLOWER = 10
    OUTLINE = 11  # follower outline and caption text
    REACHED = 12
    NOT_REACHED = 13
    CAPTION_BG = 14
    TRANSPARENT = 15  # never drawn: marks "unchanged" pixels in GIF delta frames
    SQUAD_1 = 16  # the squad's second to eighth followers (then they repeat)
    SQUAD_2 = 17
    SQUAD_3 = 18
    SQUAD_4 = 19
    SQUAD_5 = 20
    SQUAD_6 = 21
    SQUAD_7 = 22
    DOOR = 23  # a door: filled while shut, a thin outline while open


_COLOURS: Final[dict[Ink, tuple[int, int, int]]] = {
    Ink.BACKGROUND: (246, 245, 240),
    Ink.BORDER: (150, 150, 150),
    Ink.WALL: (72, 76, 88),
    Ink.OBSTACLE: (196, 140, 84),
    Ink.RING: (214, 222, 238),
    Ink.BOID: (128, 142, 182),
    Ink.TRAIL: (244, 178, 112),
    Ink.WAYPOINT: (150, 60, 190),
    Ink.FORCE: (20, 140, 140),
    Ink.PLAYER: (38, 96, 222),
    Ink.FOLLOWER: (236, 120, 24),
    Ink.OUTLINE: (24, 24, 28),
    Ink.REACHED: (30, 150, 60),
    Ink.NOT_REACHED: (206, 30, 30),
    Ink.CAPTION_BG: (255, 255, 255),
    Ink.TRANSPARENT: (255, 0, 255),
    Ink.SQUAD_1: (46, 160, 67),
    Ink.SQUAD_2: (200, 40, 120),
    Ink.SQUAD_3: (110, 80, 40),
    Ink.SQUAD_4: (212, 170, 0),
    Ink.SQUAD_5: (0, 105, 92),
    Ink.SQUAD_6: (240, 130, 200),
    Ink.SQUAD_7: (128, 128, 0),
    Ink.DOOR: (150, 70, 40),
}
SQUAD_INKS: Final = (
    Ink.SQUAD_1,
    Ink.SQUAD_2,
    Ink.SQUAD_3,
    Ink.SQUAD_4,
    Ink.SQUAD_5,
    Ink.SQUAD_6,
    Ink.SQUAD_7,
)

PALETTE: Final[tuple[tuple[int, int, int], ...]] = tuple(_COLOURS[ink] for ink in Ink)
PALETTE_BYTES: Final[bytes] = bytes(c for rgb in PALETTE for c in rgb)  # as Pillow's putpalette


def follower_ink(index: int) -> Ink:
    """The ink of a squad's follower `index`: `FOLLOWER` for follower 0, then
    `SQUAD_1` ... `SQUAD_7` for followers 1 to 7, repeating from follower 8 on
    (follower 8 is drawn as follower 1; the replay's legend tells them apart). The PNG
    and GIF renderer and the HTML replay both take their member colours from here."""
    if index < 0:
        raise ValueError(f"follower index must be >= 0, got {index}")
    return Ink.FOLLOWER if index == 0 else SQUAD_INKS[(index - 1) % len(SQUAD_INKS)]


def hex_colour(ink: Ink) -> str:
    """The ink's colour as CSS writes it, `#rrggbb`."""
    return "#{:02x}{:02x}{:02x}".format(*PALETTE[ink])
