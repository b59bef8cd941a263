"""`bench core`: episode speed, frame drawing and GIF encoding (docs/cli.md, `bench core`).

A Markdown table of medians measured in this one run; the README quotes it. Nothing
here is asserted: wall-clock figures on shared machines are for documentation, never
for tests. The renderer and the GIF writer are the drawing layer's (pathfollow.viz,
above this one): the command hands them in.
"""

from __future__ import annotations

import os
import platform
import statistics
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Protocol

from pathfollow.episode.frame import Frame
from pathfollow.episode.runner import FrameOptions, run_episode
from pathfollow.model.scenario import Scenario, load_scenario

REPEATS = 5  # episodes per timing
FRAMES = 300  # frames drawn and encoded
SCALE = 20.0  # pixels per world unit: 800 x 800 for the 40 x 40 moving.toml


class Renderer(Protocol):
    """What is timed of a renderer (`pathfollow.viz.raster.Renderer` is one)."""

    size: tuple[int, int]

    def draw(self, frame: Frame) -> None:
        """Draw `frame`."""
        ...

    def indexed_bytes(self) -> bytes:
        """The image drawn, as palette indices."""
        ...


class Gif(Protocol):
    """What is timed of a GIF writer (`pathfollow.viz.frames.GifWriter` is one)."""

    def add(self, indexed: bytes) -> None:
        """Add one image."""
        ...

    def save(self, path: Path) -> None:
        """Write the GIF."""
        ...


def episode_seconds() -> tuple[float, float, int]:
    """Median wall time of a 60 s episode of moving.toml with `direct`, its realtime
    factor and its steps."""
    scenario = load_scenario("moving")
    times = []
    steps = 0
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        result, _ = run_episode(scenario, "direct", 0, stop_on_reach=False)
        times.append(time.perf_counter() - t0)
        steps = result.steps
    wall = statistics.median(times)
    return wall, steps * scenario.dt / wall, steps


def render_figures(
    renderer: Callable[[Scenario, float], Renderer],
    gif: Callable[[tuple[int, int], float], Gif],
) -> tuple[float, float, int, int]:
    """Median ms to draw a frame, s to encode FRAMES frames as a GIF, the canvas side
    (px) and the GIF's size (bytes)."""
    scenario = load_scenario("moving")
    drawing = renderer(scenario, SCALE)
    frames: list[Frame] = []
    run_episode(
        scenario, "direct", 0, stop_on_reach=False, frames=FrameOptions(frames.append, every=2)
    )
    frames = frames[:FRAMES]
    draw_ms = []
    images = []
    for frame in frames:
        t0 = time.perf_counter()
        drawing.draw(frame)
        draw_ms.append((time.perf_counter() - t0) * 1000.0)
        images.append(drawing.indexed_bytes())
    writer = gif(drawing.size, 2 * scenario.dt)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.gif"
        t0 = time.perf_counter()
        for image in images:
            writer.add(image)
        writer.save(path)
        encode_s = time.perf_counter() - t0
        size = path.stat().st_size
    return statistics.median(draw_ms), encode_s, drawing.size[0], size


def core_lines(
    renderer: Callable[[Scenario, float], Renderer],
    gif: Callable[[tuple[int, int], float], Gif],
) -> Iterator[str]:
    """The machine, the date and the table, line by line."""
    wall, factor, steps = episode_seconds()
    draw_ms, encode_s, px, gif_bytes = render_figures(renderer, gif)
    yield (
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    )
    yield f"date: {time.strftime('%Y-%m-%d')}"
    yield ""
    yield "| measure | median | target |"
    yield "|---|---|---|"
    yield (
        f"| 60 s episode of moving.toml with `direct` ({steps} steps), wall time "
        f"| {wall:.3f} s | < 1 s |"
    )
    yield f"| realtime factor of that episode | {factor:.0f}x | |"
    yield f"| draw one {px}x{px} frame | {draw_ms:.2f} ms | <= 2 ms |"
    yield f"| encode a {FRAMES}-frame GIF | {encode_s:.2f} s ({gif_bytes / 1e3:.0f} kB) | <= 3 s |"
