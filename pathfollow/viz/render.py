"""Headless drawing of episode frames, saved as PNG files or as one animated GIF.

This is the only module in the project that imports pygame (pygame-ce,
https://pyga.me/docs/), and it imports it lazily: `import pathfollow.viz.render` costs
nothing, and the simulation core never pulls in SDL. Before the import the SDL video and
audio drivers are set to "dummy" (unless the user chose others), so no display or sound
card is needed. `pygame.init()` is never called (it prints ALSA errors on machines
without a sound card); only `pygame.font.init()` is, for the caption.

Frames are drawn on an 8-bit palettised `pygame.Surface` with one fixed palette
(`PALETTE`, 19 entries) and no anti-aliasing, so every pixel already *is* a palette
index: `pygame.image.tobytes(surface, "P")` hands the indices over in ~0.03 ms, and the
GIF needs no colour quantisation at all. The design field notes ("Rendering") measured
15.8 s for a 300-frame GIF with Pillow's default adaptive quantisation against 2.2 s with
a fixed 8-colour palette and no dithering; that is why the palette is fixed.

The GIF is written with Pillow's GIF plugin (https://pillow.readthedocs.io, "GIF" in
the image file formats page; `PIL.GifImagePlugin.getheader` / `getdata` encode the
header and one frame each). Frames are encoded as they arrive, as the rectangle that
changed since the frame on screen, with unchanged pixels set to a reserved transparent
index (the same trick as Pillow's `optimize=True`), so memory stays at two frames plus
the compressed stream instead of every raw frame until the end. GIF delays are whole
centiseconds and browsers show delays under 20 ms as 100 ms, so frame start times are
rounded from the exact simulated times (no accumulated drift: 1/30 s gives
30, 40, 30, 30, 40, 30 ms) and a frame that would be shown for less than 20 ms is
replaced by the next one. Identical consecutive frames are merged into one longer frame.

Files are written atomically: to a hidden temporary file in the target directory, then
`os.replace`d onto the path, so a reader never sees a half-written image and a failed
save leaves any existing file untouched.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import IntEnum
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Final

import numpy as np

from pathfollow.base import interrupt
from pathfollow.base.geometry import Capsule, ConvexPolygon, Piece, Vec
from pathfollow.episode.frame import Frame
from pathfollow.io.atomic import atomic_write
from pathfollow.model.scenario import Scenario

if TYPE_CHECKING:
    import pygame
    from PIL import Image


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
    SQUAD_1 = 16  # the squad's second, third and fourth followers (then they repeat)
    SQUAD_2 = 17
    SQUAD_3 = 18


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
}
SQUAD_INKS: Final = (Ink.SQUAD_1, Ink.SQUAD_2, Ink.SQUAD_3)

PALETTE: Final[tuple[tuple[int, int, int], ...]] = tuple(_COLOURS[ink] for ink in Ink)
_PALETTE_BYTES: Final[bytes] = bytes(c for rgb in PALETTE for c in rgb)

OVERLAYS: Final[frozenset[str]] = frozenset(
    {"trail", "boids", "rings", "waypoint", "force", "grid"}
)
DEFAULT_OVERLAYS: Final[frozenset[str]] = OVERLAYS - {"grid"}  # the grid clutters GIFs

MIN_AGENT_RADIUS_PX: Final = 3.0  # px: player and follower stay visible at small scale
MAX_TRAIL_POINTS: Final = 2000  # longer trails are subsampled (first and last kept)
FORCE_ARROW_S: Final = 0.5  # s: the arrow shows where the command would carry the follower
MIN_RING_SPACING_PX: Final = 2.0  # px: closer rings would fill the disc; draw the outer one only
MAX_PIXELS: Final = 50_000_000  # px: a canvas larger than this is a mistake in --scale
GRID_CELL: Final = 0.5  # units: the cell of the grid overlay (astar's default cell)
MIN_DELAY_CS: Final = 2  # cs: browsers show shorter GIF delays as 100 ms
MAX_DELAY_CS: Final = 65535  # cs: the GIF delay field is 16 bits

# 3x3 boid dot: pixel offsets around the boid's pixel.
_DOT_DX: Final = np.array([-1, 0, 1, -1, 0, 1, -1, 0, 1], dtype=np.intp)
_DOT_DY: Final = np.array([-1, -1, -1, 0, 0, 0, 1, 1, 1], dtype=np.intp)


def _prepare_sdl() -> None:
    """Headless SDL, set before pygame is first imported (later imports are no-ops)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")


def canvas_size(world: Vec, scale: float) -> tuple[int, int]:
    """Pixel size (ceil(W * scale), ceil(H * scale)), ignoring float noise like 300.0000001."""
    return (
        max(1, math.ceil(world[0] * scale - 1e-9)),
        max(1, math.ceil(world[1] * scale - 1e-9)),
    )


def _indexed_image(size: tuple[int, int], indexed: bytes) -> Image.Image:
    from PIL import Image

    im = Image.frombytes("P", size, indexed)
    im.putpalette(_PALETTE_BYTES)
    return im


# ----------------------------------------------------------------------------- renderer


class Renderer:
    """Draws `Frame`s of one scenario onto an 8-bit palettised surface (`PALETTE`)."""

    def __init__(
        self, scenario: Scenario, scale: float = 20.0, overlays: frozenset[str] | None = None
    ) -> None:
        if not (math.isfinite(scale) and scale > 0):
            raise ValueError(f"scale must be a positive number of pixels per unit, got {scale!r}")
        chosen = DEFAULT_OVERLAYS if overlays is None else frozenset(overlays)
        unknown = chosen - OVERLAYS
        if unknown:
            raise ValueError(
                f"unknown overlay(s) {', '.join(sorted(unknown))} "
                f"(valid: {', '.join(sorted(OVERLAYS))})"
            )
        w, h = canvas_size(scenario.size, scale)
        if w * h > MAX_PIXELS:
            raise ValueError(
                f"a {w} x {h} px canvas is too large (limit {MAX_PIXELS:,} px); lower the scale"
            )
        self.scenario = scenario
        self.scale = float(scale)
        self.overlays = chosen
        self.size: tuple[int, int] = (w, h)

        _prepare_sdl()
        import pygame

        self._surface = pygame.Surface(self.size, depth=8)
        self._surface.set_palette(PALETTE)
        self._font: pygame.font.Font | None = None
        self._text_cache: dict[tuple[str, int], pygame.Surface] = {}
        self._backgrounds: dict[bool, bytes] = {}
        self._surface.get_buffer().write(self._background())

    @property
    def surface(self) -> pygame.Surface:
        """The current image (8-bit, palette `PALETTE`), e.g. to blit onto a window."""
        return self._surface

    # -- coordinates

    def _px(self, p: Vec) -> tuple[float, float]:
        return (p[0] * self.scale, self.size[1] - p[1] * self.scale)

    # -- static layer

    def _background(self) -> bytes:
        """Background, walls and border (and the grid overlay), drawn once per kind."""
        grid = "grid" in self.overlays
        if grid not in self._backgrounds:
            self._backgrounds[grid] = self._draw_background(grid)
        return self._backgrounds[grid]

    def _draw_background(self, grid: bool) -> bytes:
        import pygame

        surf = self._surface
        surf.fill(Ink.BACKGROUND)
        if grid:  # the grid controllers' blocked cells (walls inflated by the radius)
            from pathfollow.nav.navgrid import static_grid

            cells = static_grid(self.scenario, GRID_CELL, self.scenario.follower.radius)
            side = max(1, round(GRID_CELL * self.scale))
            for index in np.flatnonzero(~cells.free):
                cx, cy = self._px(cells.centre(int(index)))
                surf.fill(Ink.RING, (round(cx - side / 2), round(cy - side / 2), side, side))
        pygame.draw.rect(surf, Ink.BORDER, (0, 0, *self.size), 1)  # the world's edge
        for wall in self.scenario.walls:
            for piece in wall.pieces():
                self._draw_piece(piece, Ink.WALL)
        return bytes(surf.get_buffer().raw)

    def _draw_piece(self, piece: Piece, ink: Ink) -> None:
        import pygame

        surf = self._surface
        if isinstance(piece, ConvexPolygon):
            pygame.draw.polygon(surf, ink, [self._px(v) for v in piece.vertices])
            return
        assert isinstance(piece, Capsule)
        a, b = self._px(piece.a), self._px(piece.b)
        r = piece.radius * self.scale
        if r < 1.0:
            pygame.draw.line(surf, ink, a, b, 1)
            return
        dx, dy = b[0] - a[0], b[1] - a[1]
        length = math.hypot(dx, dy)
        if length > 1e-9:
            nx, ny = -dy / length * r, dx / length * r
            outline = [
                (a[0] + nx, a[1] + ny),
                (b[0] + nx, b[1] + ny),
                (b[0] - nx, b[1] - ny),
                (a[0] - nx, a[1] - ny),
            ]
            pygame.draw.polygon(surf, ink, outline)
            pygame.draw.circle(surf, ink, b, r)
        pygame.draw.circle(surf, ink, a, r)

    # -- per frame

    def draw(self, frame: Frame) -> None:
        """Draw `frame` onto the internal surface (replacing the previous frame)."""
        surf = self._surface
        surf.get_buffer().write(self._background())
        for ob, centre in zip(self.scenario.obstacles, frame.obstacles, strict=True):
            self._draw_piece(ob.shape.footprint(centre), Ink.OBSTACLE)
        overlays = self.overlays
        if "rings" in overlays:
            self._draw_rings(frame.player)
        if "boids" in overlays and len(frame.boids):
            self._draw_boids(frame.boids)
        if "trail" in overlays and len(frame.trail) >= 2:
            self._draw_trail(frame.trail)
        if "waypoint" in overlays and frame.waypoint is not None:
            self._draw_waypoint(frame.follower, frame.waypoint)
        if "force" in overlays and frame.force is not None:
            self._draw_force(frame.follower, frame.force)
        self._draw_agents(frame)
        self._draw_caption(frame)

    def _draw_rings(self, player: Vec) -> None:
        import pygame

        pot = self.scenario.potential
        step = pot.range * self.scale
        outer = pot.radius * self.scale
        centre = self._px(player)
        w, h = self.size
        # A ring wider than the farthest image corner is entirely off the image.
        farthest = math.hypot(max(centre[0], w - centre[0]), max(centre[1], h - centre[1]))
        if step < MIN_RING_SPACING_PX:
            radii = [outer]
        else:
            n = math.floor(pot.radius / pot.range + 1e-9)
            radii = [k * step for k in range(1, n + 1)]
        for r in radii:
            if r > farthest:
                break
            pygame.draw.circle(self._surface, Ink.RING, centre, r, 1)

    def _draw_boids(self, boids: np.ndarray) -> None:
        import pygame

        pts = np.asarray(boids, dtype=np.float64).reshape(-1, 2)
        w, h = self.size
        x = pts[:, 0] * self.scale
        y = h - pts[:, 1] * self.scale
        ok = np.isfinite(x) & np.isfinite(y) & (x > -2) & (x < w + 2) & (y > -2) & (y < h + 2)
        if not ok.any():
            return
        xi = np.floor(x[ok]).astype(np.intp)
        yi = np.floor(y[ok]).astype(np.intp)
        xs = np.clip((xi[:, None] + _DOT_DX).ravel(), 0, w - 1)
        ys = np.clip((yi[:, None] + _DOT_DY).ravel(), 0, h - 1)
        view = pygame.surfarray.pixels2d(self._surface)  # (w, h) view; locks the surface
        try:
            view[xs, ys] = Ink.BOID
        finally:
            del view  # unlock before anything else draws

    def _draw_trail(self, trail: Sequence[Vec]) -> None:
        import pygame

        n = len(trail)
        if n > MAX_TRAIL_POINTS:
            stride = math.ceil(n / MAX_TRAIL_POINTS)
            pts = list(trail[::stride])
            if (n - 1) % stride:
                pts.append(trail[-1])
        else:
            pts = list(trail)
        s, h = self.scale, self.size[1]
        width = 2 if s >= 10 else 1
        pygame.draw.lines(
            self._surface, Ink.TRAIL, False, [(x * s, h - y * s) for x, y in pts], width
        )

    def _draw_waypoint(self, follower: Vec, waypoint: Vec) -> None:
        import pygame

        surf = self._surface
        f, p = self._px(follower), self._px(waypoint)
        pygame.draw.line(surf, Ink.WAYPOINT, f, p, 1)
        m = max(4.0, 0.4 * self.scale)
        diamond = [(p[0], p[1] - m), (p[0] + m, p[1]), (p[0], p[1] + m), (p[0] - m, p[1])]
        pygame.draw.polygon(surf, Ink.WAYPOINT, diamond, 2)

    def _draw_force(self, follower: Vec, force: Vec) -> None:
        import pygame

        a = self._px(follower)
        dx, dy = force[0] * FORCE_ARROW_S * self.scale, -force[1] * FORCE_ARROW_S * self.scale
        length = math.hypot(dx, dy)
        if not (math.isfinite(length) and length >= 2.0):
            return
        ux, uy = dx / length, dy / length
        tip = (a[0] + dx, a[1] + dy)
        head = min(length, max(6.0, 0.4 * self.scale))
        base = (tip[0] - ux * head, tip[1] - uy * head)
        half = head * 0.5
        surf = self._surface
        pygame.draw.line(surf, Ink.FORCE, a, base, 2)
        pygame.draw.polygon(
            surf,
            Ink.FORCE,
            [
                tip,
                (base[0] - uy * half, base[1] + ux * half),
                (base[0] + uy * half, base[1] - ux * half),
            ],
        )

    def _draw_agents(self, frame: Frame) -> None:
        import pygame

        surf = self._surface
        s = self.scale
        rp = max(MIN_AGENT_RADIUS_PX, self.scenario.player.radius * s)
        pygame.draw.circle(surf, Ink.PLAYER, self._px(frame.player), rp)
        squad = self.scenario.squad
        inks = (Ink.FOLLOWER, *(SQUAD_INKS[k % len(SQUAD_INKS)] for k in range(len(frame.others))))
        for f, position, ink in zip(squad, (frame.follower, *frame.others), inks, strict=False):
            rf = max(MIN_AGENT_RADIUS_PX, f.radius * s)
            centre = self._px(position)
            pygame.draw.circle(surf, ink, centre, rf)
            pygame.draw.circle(surf, Ink.OUTLINE, centre, rf, 1 if rf < 6 else 2)

    # -- caption

    def _text(self, text: str, ink: Ink) -> pygame.Surface:
        """A rendered label; labels that repeat (controller, status) come from the cache."""
        key = (text, int(ink))
        cached = self._text_cache.get(key)
        if cached is not None:
            return cached
        if self._font is None:
            import pygame

            if not pygame.font.get_init():
                pygame.font.init()
            size = min(28, max(12, round(self.size[1] / 40)))
            self._font = pygame.font.Font(None, size)
        label = self._font.render(text, False, PALETTE[ink])
        if len(self._text_cache) >= 64:  # the time label changes every frame
            self._text_cache.clear()
        self._text_cache[key] = label
        return label

    def _draw_caption(self, frame: Frame) -> None:
        parts = [self._text(f"t = {frame.t:.2f} s", Ink.OUTLINE)]
        if frame.controller:
            parts.append(self._text(frame.controller, Ink.OUTLINE))
        if frame.reached:
            parts.append(self._text("REACHED", Ink.REACHED))
        elif frame.finished:
            parts.append(self._text("NOT REACHED", Ink.NOT_REACHED))
        assert self._font is not None
        gap = self._font.get_height() // 2
        pad = 3
        width = sum(p.get_width() for p in parts) + gap * (len(parts) - 1)
        height = max(p.get_height() for p in parts)
        surf = self._surface
        surf.fill(Ink.CAPTION_BG, (0, 0, width + 2 * pad, height + 2 * pad))
        x = pad
        for p in parts:
            surf.blit(p, (x, pad))
            x += p.get_width() + gap

    # -- output

    def indexed_bytes(self) -> bytes:
        """The current image as palette indices (one byte per pixel), row-major, top row first."""
        import pygame

        return pygame.image.tobytes(self._surface, "P")

    def save_png(self, path: str | Path) -> None:
        """Save the current image as an 8-bit palette PNG (atomically)."""
        im = _indexed_image(self.size, self.indexed_bytes())
        atomic_write(path, lambda fh: im.save(fh, format="PNG", compress_level=3), sync=False)


# ----------------------------------------------------------------------------- GIF


def _encode_frame(
    indexed: bytes, shown: np.ndarray | None, size: tuple[int, int], delay_cs: int
) -> tuple[bytes, np.ndarray]:
    """One GIF frame (graphic control extension + image) and the image it leaves on screen.

    The first frame is the whole image. Later frames are the rectangle that differs from
    `shown`, with the pixels that did not change set to `Ink.TRANSPARENT`.
    """
    from PIL import GifImagePlugin, Image

    w, h = size
    cur = np.frombuffer(indexed, dtype=np.uint8).reshape(h, w)
    params: dict[str, Any] = {"duration": delay_cs * 10}
    if shown is None:
        crop, x0, y0 = cur, 0, 0
    else:
        changed = cur != shown
        rows = np.flatnonzero(changed.any(axis=1))
        params["transparency"] = int(Ink.TRANSPARENT)
        if rows.size == 0:  # nothing changed: a 1-pixel transparent frame carries the delay
            crop, x0, y0 = np.full((1, 1), Ink.TRANSPARENT, dtype=np.uint8), 0, 0
        else:
            y0, y1 = int(rows[0]), int(rows[-1]) + 1
            band = changed[y0:y1]
            cols = np.flatnonzero(band.any(axis=0))
            x0, x1 = int(cols[0]), int(cols[-1]) + 1
            # changed ? cur : TRANSPARENT, as uint8 arithmetic (wraps): 10x faster than np.where
            t = np.uint8(Ink.TRANSPARENT)
            crop = (cur[y0:y1, x0:x1] - t) * band[:, x0:x1].view(np.uint8) + t
    im = Image.frombytes("P", (crop.shape[1], crop.shape[0]), np.ascontiguousarray(crop).tobytes())
    return b"".join(GifImagePlugin.getdata(im, offset=(x0, y0), **params)), cur


class GifWriter:
    """Collects frames and writes one animated GIF with Pillow.

    `frame_interval_s` is the simulated time between frames; the GIF plays at real speed
    (frame k starts at round(100 * k * interval) cs, so delays for 1/30 s go
    30, 40, 30, ... ms and never drift). A frame that would last under 20 ms is replaced by
    the next frame, and identical consecutive frames become one longer frame, so the GIF
    can hold fewer frames than `frame_count`. Frames are encoded as they are added.
    """

    def __init__(self, size: tuple[int, int], frame_interval_s: float) -> None:
        w, h = size
        if not (0 < w <= 65535 and 0 < h <= 65535):
            raise ValueError(f"GIF size must be 1..65535 px a side, got {size}")
        if not (math.isfinite(frame_interval_s) and frame_interval_s > 0):
            raise ValueError(f"frame_interval_s must be positive, got {frame_interval_s!r}")
        self.size: tuple[int, int] = (int(w), int(h))
        self.frame_interval_s = float(frame_interval_s)
        self._count = 0
        self._chunks: list[bytes] = []  # encoded frames, in order
        self._shown: np.ndarray | None = None  # the image the encoded frames leave on screen
        self._pending: bytes | None = None  # the newest frame, whose delay is not known yet
        self._pending_start = 0  # cs

    @property
    def frame_count(self) -> int:
        """Frames added so far."""
        return self._count

    def _start_cs(self, k: int) -> int:
        return math.floor(100.0 * k * self.frame_interval_s + 0.5)

    def add(self, indexed: bytes) -> None:
        """Add one image of palette indices (as from `Renderer.indexed_bytes()`)."""
        w, h = self.size
        if len(indexed) != w * h:
            raise ValueError(f"expected {w * h} palette indices for {w} x {h}, got {len(indexed)}")
        data = bytes(indexed)
        start = self._start_cs(self._count)
        self._count += 1
        if self._pending is not None:
            if data == self._pending:
                return  # identical: the pending frame just stays on screen longer
            if start - self._pending_start < MIN_DELAY_CS:
                self._pending = data  # too soon to show another frame: show this one instead
                return
            self._emit(self._pending, start - self._pending_start)
        self._pending = data
        self._pending_start = start

    def _emit(self, data: bytes, delay_cs: int) -> None:
        while delay_cs > MAX_DELAY_CS:  # hold the image with empty frames past 655 s
            chunk, self._shown = _encode_frame(data, self._shown, self.size, MAX_DELAY_CS)
            self._chunks.append(chunk)
            delay_cs -= MAX_DELAY_CS
        chunk, self._shown = _encode_frame(data, self._shown, self.size, delay_cs)
        self._chunks.append(chunk)

    def _header(self) -> bytes:
        from PIL import GifImagePlugin

        im = _indexed_image(self.size, bytes(self.size[0] * self.size[1]))
        header, _ = GifImagePlugin.getheader(im, None, {"loop": 0, "background": 0})
        return b"".join(header)

    def save(self, path: str | Path) -> None:
        """Write the GIF (looping forever) atomically; the writer can keep collecting."""
        if self._pending is None:
            raise ValueError("no frames to save")
        end = self._start_cs(self._count)
        delay = min(max(MIN_DELAY_CS, end - self._pending_start), MAX_DELAY_CS)
        last, _ = _encode_frame(self._pending, self._shown, self.size, delay)
        header = self._header()

        def write(fh: IO[bytes]) -> None:
            fh.write(header)
            for chunk in self._chunks:
                fh.write(chunk)
            fh.write(last)
            fh.write(b";")

        atomic_write(path, write, sync=True)


# ----------------------------------------------------------------------------- PNG frames


class FrameDirWriter:
    """Writes frame_00000.png, frame_00001.png, ... into a directory (created if missing)."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self._count = 0

    @property
    def frame_count(self) -> int:
        return self._count

    def add(self, renderer: Renderer) -> None:
        """Save `renderer`'s current image as the next frame."""
        renderer.save_png(self.directory / f"frame_{self._count:05d}.png")
        self._count += 1


# ----------------------------------------------------------------------------- play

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

    from pathfollow.episode.runner import Episode, frame_of, keep_apart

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
    ep = Episode.start(scenario, controller, seed)
    trail: list[Vec] = [ep.world.follower_position]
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
                    ep = Episode.start(scenario, controller, seed)
                    trail = [ep.world.follower_position]
                elif event.key == pygame.K_k:
                    shot = screenshot_dir / f"pathfollow_{len(session.screenshots):03d}.png"
                    renderer.save_png(shot)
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
                    commands = [c.act(world.observe(i)) for i, c in enumerate(ep.controllers)]
                    world.step_squad(keep_apart(commands, world) if len(commands) > 1 else commands)
                    session.steps += 1
                trail.append(world.follower_position)
                del trail[:-TRAIL_LIMIT]
            session.reached = ep.reached()
            renderer.draw(frame_of(ep, trail, session.reached, finished=False))
            screen.blit(renderer.surface, (0, 0))
            pygame.display.flip()
            session.frames += 1
            session.player, session.follower = world.player_position, world.follower_position
            if fps > 0:
                clock.tick(fps)
        return session
    finally:
        pygame.display.quit()
