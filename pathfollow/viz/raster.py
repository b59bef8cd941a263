"""Headless drawing of episode frames onto an 8-bit palettised pygame surface.

This is the module that draws with pygame (pygame-ce, https://pyga.me/docs/); the only
other one that touches pygame is play.py, the interactive window. Both import it lazily:
`import pathfollow.viz.raster` costs nothing, and the simulation core never pulls in SDL.
Before the import the SDL video and audio drivers are set to "dummy" (unless the user
chose others), so no display or sound card is needed. `pygame.init()` is never called
(it prints ALSA errors on machines without a sound card); only `pygame.font.init()` is,
for the caption.

Frames are drawn with the one fixed palette (palette.py, `PALETTE`, 24 entries) and no
anti-aliasing, so every pixel already *is* a palette index:
`pygame.image.tobytes(surface, "P")` hands the indices over in ~0.03 ms, ready for the
PNG and GIF writers (frames.py, gif.py) without any colour quantisation. The canvas and
overlays `--gif` and `--frames` draw are described in docs/cli.md ("Pictures").
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Final

import numpy as np

from pathfollow.base.geometry import Capsule, ConvexPolygon, Piece, Vec
from pathfollow.episode.frame import Frame
from pathfollow.model.scenario import Scenario
from pathfollow.viz.canvas import canvas_size
from pathfollow.viz.frames import save_png
from pathfollow.viz.palette import PALETTE, Ink, follower_ink

if TYPE_CHECKING:
    import pygame

OVERLAYS: Final[frozenset[str]] = frozenset(
    {"trail", "boids", "rings", "waypoint", "force", "grid"}
)
DEFAULT_OVERLAYS: Final[frozenset[str]] = OVERLAYS - {"grid"}  # the grid clutters GIFs

MIN_AGENT_RADIUS_PX: Final = 3.0  # px: player and follower stay visible at small scale
MAX_TRAIL_POINTS: Final = 2000  # longer trails are subsampled (first and last kept)
FORCE_ARROW_S: Final = 0.5  # s: the arrow shows where the command would carry the follower
MIN_RING_SPACING_PX: Final = 2.0  # px: closer rings would fill the disc; draw the outer one only
GRID_CELL: Final = 0.5  # units: the cell of the grid overlay (astar's default cell)

# 3x3 boid dot: pixel offsets around the boid's pixel.
_DOT_DX: Final = np.array([-1, 0, 1, -1, 0, 1, -1, 0, 1], dtype=np.intp)
_DOT_DY: Final = np.array([-1, -1, -1, 0, 0, 0, 1, 1, 1], dtype=np.intp)


def prepare_sdl() -> None:
    """Headless SDL, set before pygame is first imported (later imports are no-ops)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")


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
        w, h = canvas_size(scenario.size, scale)  # ValueError past canvas.py's limits
        self.scenario = scenario
        self.scale = float(scale)
        self.overlays = chosen
        self.size: tuple[int, int] = (w, h)

        prepare_sdl()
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

            level, radius = self.scenario.level.at(0.0), self.scenario.followers[0].radius
            cells = static_grid(level, GRID_CELL, radius)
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
        if self.scenario.doors:
            self._draw_doors(frame)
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

    def _draw_doors(self, frame: Frame) -> None:
        """Each door in the door colour: filled like a wall while shut, a thin outline
        while open. The frame says which are shut (`Frame.doors`); a frame that does
        not (one made by hand) is drawn as the doors' schedule has them at its time."""
        doors = self.scenario.doors
        shut = (
            frame.doors if len(frame.doors) == len(doors) else [d.shut_at(frame.t) for d in doors]
        )
        for door, closed in zip(doors, shut, strict=True):
            for piece in door.pieces():
                if closed:
                    self._draw_piece(piece, Ink.DOOR)
                else:
                    self._outline_piece(piece, Ink.DOOR)

    def _outline_piece(self, piece: Piece, ink: Ink) -> None:
        """A piece's outline, one pixel wide (a capsule's sides and round ends)."""
        import pygame

        surf = self._surface
        if isinstance(piece, ConvexPolygon):
            pygame.draw.polygon(surf, ink, [self._px(v) for v in piece.vertices], 1)
            return
        assert isinstance(piece, Capsule)
        a, b = self._px(piece.a), self._px(piece.b)
        r = piece.radius * self.scale
        dx, dy = b[0] - a[0], b[1] - a[1]
        length = math.hypot(dx, dy)
        if r < 1.0 or length <= 1e-9:
            pygame.draw.circle(surf, ink, a, max(r, 1.0), 1)
            if length > 1e-9:
                pygame.draw.line(surf, ink, a, b, 1)
            return
        nx, ny = -dy / length * r, dx / length * r
        pygame.draw.line(surf, ink, (a[0] + nx, a[1] + ny), (b[0] + nx, b[1] + ny), 1)
        pygame.draw.line(surf, ink, (a[0] - nx, a[1] - ny), (b[0] - nx, b[1] - ny), 1)
        pygame.draw.circle(surf, ink, a, r, 1)
        pygame.draw.circle(surf, ink, b, r, 1)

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
        squad = self.scenario.followers
        positions = (frame.follower, *frame.others)
        for k, (f, position) in enumerate(zip(squad, positions, strict=False)):
            ink = follower_ink(k)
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
            parts.append(self._text("FOLLOWING" if frame.following else "REACHED", Ink.REACHED))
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

    def rgb_array(self) -> np.ndarray:
        """The current image as an (H, W, 3) uint8 RGB array (Gymnasium's rgb_array)."""
        w, h = self.size
        index = np.frombuffer(self.indexed_bytes(), dtype=np.uint8).reshape(h, w)
        colours = np.array(PALETTE, dtype=np.uint8).reshape(-1, 3)
        rgb: np.ndarray = colours[index]
        return rgb

    def save_png(self, path: str | Path) -> None:
        """Save the current image as an 8-bit palette PNG (atomically)."""
        save_png(path, self.size, self.indexed_bytes())
