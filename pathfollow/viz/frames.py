"""Files of rendered frames: one PNG, a directory of numbered PNGs, or one animated GIF.

Images arrive as palette indices (`Renderer.indexed_bytes()`) and are stored in the fixed
`PALETTE` as they are: PNGs as 8-bit palette images, the GIF through `GifEncoder`
(gif.py) with `Ink.TRANSPARENT` reserved for unchanged pixels. What `--gif` and
`--frames` promise is in docs/cli.md ("Pictures").

Files are written atomically (pathfollow.io.atomic): to a hidden temporary file in the
target directory, then `os.replace`d onto the path, so a reader never sees a half-written
image and a failed save leaves any existing file untouched.
"""

from __future__ import annotations

from pathlib import Path
from typing import IO, Protocol

from pathfollow.io.atomic import atomic_write
from pathfollow.viz.gif import GifEncoder
from pathfollow.viz.palette import PALETTE_BYTES, Ink


class PngSource(Protocol):
    """What a frame directory needs of a renderer (`raster.Renderer` is one)."""

    def save_png(self, path: str | Path) -> None:
        """Save the current image as a PNG at `path`."""
        ...


def save_png(path: str | Path, size: tuple[int, int], indexed: bytes) -> None:
    """Save palette indices (row-major, top row first) as an 8-bit palette PNG, atomically."""
    from PIL import Image

    im = Image.frombytes("P", size, indexed)
    im.putpalette(PALETTE_BYTES)
    atomic_write(path, lambda fh: im.save(fh, format="PNG", compress_level=3), sync=False)


class FrameDirWriter:
    """Writes frame_00000.png, frame_00001.png, ... into a directory (created if missing)."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self._count = 0

    @property
    def frame_count(self) -> int:
        return self._count

    def add(self, renderer: PngSource) -> None:
        """Save `renderer`'s current image as the next frame."""
        renderer.save_png(self.directory / f"frame_{self._count:05d}.png")
        self._count += 1


class GifWriter(GifEncoder):
    """Collects `Renderer.indexed_bytes()` images and writes one animated GIF.

    Timing, frame dropping and merging are `GifEncoder`'s (gif.py).
    """

    def __init__(self, size: tuple[int, int], frame_interval_s: float) -> None:
        super().__init__(size, frame_interval_s, PALETTE_BYTES, Ink.TRANSPARENT)

    def save(self, path: str | Path) -> None:
        """Write the GIF (looping forever) atomically; the writer can keep collecting."""
        parts = self.parts()

        def write(fh: IO[bytes]) -> None:
            for part in parts:
                fh.write(part)

        atomic_write(path, write, sync=True)
