"""Animated GIF encoding of frames that are already palette indices (one byte per pixel).

Written with Pillow's GIF plugin (https://pillow.readthedocs.io, "GIF" in the image file
formats page; `PIL.GifImagePlugin.getheader` / `getdata` encode the header and one frame
each). Frames are encoded as they arrive, as the rectangle that changed since the frame
on screen, with unchanged pixels set to a reserved transparent index (the same trick as
Pillow's `optimize=True`), so memory stays at two frames plus the compressed stream
instead of every raw frame until the end. GIF delays are whole centiseconds and browsers
show delays under 20 ms as 100 ms, so frame start times are rounded from the exact
simulated times (no accumulated drift: 1/30 s gives 30, 40, 30, 30, 40, 30 ms) and a
frame that would be shown for less than 20 ms is replaced by the next one. Identical
consecutive frames are merged into one longer frame. The user-facing promise is in
docs/cli.md ("Pictures").

An image shown longer than the 16-bit delay field holds (655.35 s) is carried on by
empty frames, at most `MAX_HOLD_FRAMES` of them, so one image lasts at most
9 x 655.35 s (about 98 minutes) and a longer stretch is cut to that; the loop that
writes them stops at a Ctrl-C or SIGTERM (pathfollow.base.interrupt).

The encoder knows nothing of the renderer: it is given the palette and the index to
reserve for "unchanged". It imports only numpy, Pillow, the standard library and the
interrupt flag, and writes no files; frames.py binds it to the renderer's palette and
saves it atomically.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from pathfollow.base import interrupt

if TYPE_CHECKING:
    from PIL import Image

MIN_DELAY_CS: Final = 2  # cs: browsers show shorter GIF delays as 100 ms
MAX_DELAY_CS: Final = 65535  # cs: the GIF delay field is 16 bits
MAX_HOLD_FRAMES: Final = 8  # empty frames that extend one image: at most 9 x 655.35 s shown


def _encode_frame(
    indexed: bytes,
    shown: np.ndarray | None,
    size: tuple[int, int],
    delay_cs: int,
    transparent: int,
) -> tuple[bytes, np.ndarray]:
    """One GIF frame (graphic control extension + image) and the image it leaves on screen.

    The first frame is the whole image. Later frames are the rectangle that differs from
    `shown`, with the pixels that did not change set to `transparent`.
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
        params["transparency"] = transparent
        if rows.size == 0:  # nothing changed: a 1-pixel transparent frame carries the delay
            crop, x0, y0 = np.full((1, 1), transparent, dtype=np.uint8), 0, 0
        else:
            y0, y1 = int(rows[0]), int(rows[-1]) + 1
            band = changed[y0:y1]
            cols = np.flatnonzero(band.any(axis=0))
            x0, x1 = int(cols[0]), int(cols[-1]) + 1
            # changed ? cur : transparent, as uint8 arithmetic (wraps): 10x faster than np.where
            t = np.uint8(transparent)
            crop = (cur[y0:y1, x0:x1] - t) * band[:, x0:x1].view(np.uint8) + t
    im = Image.frombytes("P", (crop.shape[1], crop.shape[0]), np.ascontiguousarray(crop).tobytes())
    return b"".join(GifImagePlugin.getdata(im, offset=(x0, y0), **params)), cur


def _palette_image(size: tuple[int, int], indexed: bytes, palette: bytes) -> Image.Image:
    from PIL import Image

    im = Image.frombytes("P", size, indexed)
    im.putpalette(palette)
    return im


class GifEncoder:
    """Collects frames of palette indices and encodes one animated GIF (looping forever).

    `palette` is the global colour table as flat RGB bytes (at most 256 colours);
    `transparent` is an index of it that the frames never use, reserved for "unchanged"
    pixels. `frame_interval_s` is the simulated time between frames; the GIF plays at
    real speed (frame k starts at round(100 * k * interval) cs, so delays for 1/30 s go
    30, 40, 30, ... ms and never drift). A frame that would last under 20 ms is replaced
    by the next frame, and identical consecutive frames become one longer frame, so the
    GIF can hold fewer frames than `frame_count`. Frames are encoded as they are added.
    """

    def __init__(
        self, size: tuple[int, int], frame_interval_s: float, palette: bytes, transparent: int
    ) -> None:
        w, h = size
        if not (0 < w <= 65535 and 0 < h <= 65535):
            raise ValueError(f"GIF size must be 1..65535 px a side, got {size}")
        if not (math.isfinite(frame_interval_s) and frame_interval_s > 0):
            raise ValueError(f"frame_interval_s must be positive, got {frame_interval_s!r}")
        colours, rest = divmod(len(palette), 3)
        if rest or not 0 < colours <= 256:
            raise ValueError(f"palette must be 1..256 RGB triples, got {len(palette)} bytes")
        if not 0 <= transparent < colours:
            raise ValueError(f"transparent index {transparent} is not in the {colours} colours")
        self.size: tuple[int, int] = (int(w), int(h))
        self.frame_interval_s = float(frame_interval_s)
        self.palette = bytes(palette)
        self.transparent = int(transparent)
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
        """Add one image of palette indices, row-major, top row first."""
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

    def _encode(self, data: bytes, delay_cs: int) -> bytes:
        chunk, self._shown = _encode_frame(data, self._shown, self.size, delay_cs, self.transparent)
        return chunk

    def _emit(self, data: bytes, delay_cs: int) -> None:
        holds = 0  # hold the image with empty frames past 655 s, at most MAX_HOLD_FRAMES
        while delay_cs > MAX_DELAY_CS and holds < MAX_HOLD_FRAMES:
            interrupt.check()
            self._chunks.append(self._encode(data, MAX_DELAY_CS))
            delay_cs -= MAX_DELAY_CS
            holds += 1
        self._chunks.append(self._encode(data, min(delay_cs, MAX_DELAY_CS)))

    def _header(self) -> bytes:
        from PIL import GifImagePlugin

        im = _palette_image(self.size, bytes(self.size[0] * self.size[1]), self.palette)
        header, _ = GifImagePlugin.getheader(im, None, {"loop": 0, "background": 0})
        return b"".join(header)

    def parts(self) -> list[bytes]:
        """The whole GIF of the frames so far, as byte strings to write in this order.

        The last frame lasts until the end of its interval. The encoder can keep
        collecting afterwards; the parts are shared, not copied.
        """
        if self._pending is None:
            raise ValueError("no frames to save")
        end = self._start_cs(self._count)
        delay = min(max(MIN_DELAY_CS, end - self._pending_start), MAX_DELAY_CS)
        last, _ = _encode_frame(self._pending, self._shown, self.size, delay, self.transparent)
        return [self._header(), *self._chunks, last, b";"]
