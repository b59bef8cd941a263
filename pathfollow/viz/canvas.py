"""The canvas a world is drawn on: its pixel size at a scale, and the largest allowed.

One rule for every picture (`run --gif`, `run --frames`, the `play` window, the
environments' `rgb_array`): the canvas is ceil(W * scale) x ceil(H * scale) pixels,
each side at most `MAX_SIDE_PX` and the whole at most `MAX_PIXELS`. The side limit
keeps inside the GIF format's 65535 px and SDL's surfaces; the area limit keeps a
frame, and the few copies of it the GIF encoder holds, to a few hundred MB. The user
promise is in docs/cli.md ("Pictures").

Standard library only, so the command line checks a `--scale` before it imports the
renderer or runs anything.
"""

from __future__ import annotations

import math
from typing import Final

MAX_SIDE_PX: Final = 16384  # px a side at most
MAX_PIXELS: Final = 50_000_000  # px in all at most


def canvas_size(world: tuple[float, float], scale: float) -> tuple[int, int]:
    """Pixel size (ceil(W * scale), ceil(H * scale)), ignoring float noise like 300.0000001.

    Raises ValueError for a canvas `canvas_problem` refuses.
    """
    problem = canvas_problem(world, scale)
    if problem is not None:
        raise ValueError(problem)
    return _side(world[0] * scale), _side(world[1] * scale)


def _side(px: float) -> int:
    return max(1, math.ceil(px - 1e-9))


def _shown(length: float, scale: float) -> str:
    """A side as the user asked for it, also when it overflows a float (1e308 px a unit)."""
    px = length * scale
    if math.isfinite(px) and px < 1e12:
        return str(_side(px))
    exponent = math.log10(length) + math.log10(scale)
    whole = math.floor(exponent)
    return f"{10 ** (exponent - whole):.3g}e+{whole}"


def _fits(world: tuple[float, float], scale: float) -> bool:
    fw, fh = world[0] * scale, world[1] * scale
    if not (math.isfinite(fw) and math.isfinite(fh)):
        return False
    w, h = _side(fw), _side(fh)
    return w <= MAX_SIDE_PX and h <= MAX_SIDE_PX and w * h <= MAX_PIXELS


def max_scale(world: tuple[float, float]) -> float:
    """The largest scale with three significant digits that `world` can be drawn at."""
    w, h = world
    bound = min(MAX_SIDE_PX / w, MAX_SIDE_PX / h, math.sqrt(MAX_PIXELS / (w * h)))
    scale = float(f"{bound:.3g}")
    for _ in range(10):  # rounding up, or a pixel more from ceil: one digit lower
        if _fits(world, scale):
            break
        scale = float(f"{scale - 10.0 ** (math.floor(math.log10(scale)) - 2):.3g}")
    return scale


def canvas_problem(world: tuple[float, float], scale: float) -> str | None:
    """Why `world` (W x H units) cannot be drawn at `scale` px a unit, or None.

    The reason names the size asked for and the limit, e.g. "a 40000 x 40000 px canvas
    is too large (at most 16384 px a side and 50,000,000 px in all; at most 409 px a
    unit for this 40 x 40 world)".
    """
    if not (math.isfinite(scale) and scale > 0):
        return f"scale must be a positive number of pixels per unit, got {scale!r}"
    if _fits(world, scale):
        return None
    w, h = world
    return (
        f"a {_shown(w, scale)} x {_shown(h, scale)} px canvas is too large (at most "
        f"{MAX_SIDE_PX} px a side and {MAX_PIXELS:,} px in all; at most "
        f"{max_scale(world):g} px a unit for this {w:g} x {h:g} world)"
    )
