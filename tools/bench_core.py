"""Core performance benchmark: episode speed, frame drawing and GIF encoding.

Run with `make bench-core`. Prints a Markdown table of medians measured in this one run;
the README quotes it. Nothing here is asserted: wall-clock figures on shared machines
are for documentation, never for tests.
"""

from __future__ import annotations

import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

from pathfollow.episode.frame import Frame
from pathfollow.episode.runner import FrameOptions, run_episode
from pathfollow.model.scenario import load_scenario

REPEATS = 5  # episodes per timing
FRAMES = 300  # frames drawn and encoded


def episode_seconds() -> tuple[float, float, int]:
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


def render_figures() -> tuple[float, float, float, int]:
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    from pathfollow.viz.frames import GifWriter
    from pathfollow.viz.raster import Renderer

    scenario = load_scenario("moving")
    renderer = Renderer(scenario, scale=20.0)
    frames: list[Frame] = []
    run_episode(
        scenario, "direct", 0, stop_on_reach=False, frames=FrameOptions(frames.append, every=2)
    )
    frames = frames[:FRAMES]
    draw_ms = []
    images = []
    for frame in frames:
        t0 = time.perf_counter()
        renderer.draw(frame)
        draw_ms.append((time.perf_counter() - t0) * 1000.0)
        images.append(renderer.indexed_bytes())
    gif = GifWriter(renderer.size, 2 * scenario.dt)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.gif"
        t0 = time.perf_counter()
        for image in images:
            gif.add(image)
        gif.save(path)
        encode_s = time.perf_counter() - t0
        size = path.stat().st_size
    return statistics.median(draw_ms), encode_s, renderer.size[0], size


def main() -> None:
    wall, factor, steps = episode_seconds()
    draw_ms, encode_s, px, gif_bytes = render_figures()
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    )
    print(f"date: {time.strftime('%Y-%m-%d')}")
    print()
    print("| measure | median | target |")
    print("|---|---|---|")
    print(
        f"| 60 s episode of moving.toml with `direct` ({steps} steps), wall time "
        f"| {wall:.3f} s | < 1 s |"
    )
    print(f"| realtime factor of that episode | {factor:.0f}x | |")
    print(f"| draw one {px}x{px} frame | {draw_ms:.2f} ms | <= 2 ms |")
    print(f"| encode a {FRAMES}-frame GIF | {encode_s:.2f} s ({gif_bytes / 1e3:.0f} kB) | <= 3 s |")


if __name__ == "__main__":
    main()
