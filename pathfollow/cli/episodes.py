"""`pathfollow run` and `pathfollow play`: one episode, headless or in a window.

The simulation (pathfollow.episode, pathfollow.viz) is imported inside the commands.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from typing import TYPE_CHECKING

from pathfollow.base import interrupt
from pathfollow.base.errors import InputError
from pathfollow.cli.common import (
    EXIT_OK,
    check_canvas,
    check_writable_dir,
    check_writable_file,
    load_world,
)
from pathfollow.cli.parser import OVERLAYS
from pathfollow.cli.summary import result_lines
from pathfollow.io.atomic import atomic_write, atomic_write_text
from pathfollow.io.outputs import Outputs
from pathfollow.model.controller_names import controller_names_for

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path

    from pathfollow.episode.frame import Frame
    from pathfollow.episode.metrics import EpisodeResult, Recorder
    from pathfollow.episode.runner import FrameOptions
    from pathfollow.model.scenario import Scenario
    from pathfollow.viz.frames import FrameDirWriter, GifWriter
    from pathfollow.viz.raster import Renderer
    from pathfollow.viz.replay import ReplayFrames


def cmd_run(args: argparse.Namespace) -> int:
    from pathfollow.episode.runner import run_episode

    overrides = list(args.set)
    if args.boids is not None:
        overrides.append(f"flock.count={args.boids}")
    if args.time_limit is not None:
        overrides.append(f"scenario.time_limit={args.time_limit}")
    if args.mode is not None:
        overrides.append(f"scenario.mode={args.mode}")
    scenario = load_world(args.scenario, overrides, args.scen, args.index, args.cell, args.seed)
    _check_controllers(scenario, args.controller)
    for flag, path in (("--gif", args.gif), ("--trace", args.trace), ("--html", args.html)):
        if path is not None:
            check_writable_file(path, flag)
    if args.frames is not None:
        check_writable_dir(args.frames, "--frames")
    drawing = args.gif is not None or args.frames is not None
    if drawing:
        check_canvas(scenario.size, args.scale)

    outputs = Outputs()
    frames = None
    sinks: list[Callable[[Frame], None]] = []
    every = 1
    gif: GifWriter | None = None
    if drawing:
        from pathfollow.viz import render

        every = max(1, round(1.0 / (args.fps * scenario.dt)))
        hidden = set(args.hide)
        renderer = render.Renderer(
            scenario, scale=args.scale, overlays=frozenset(o for o in OVERLAYS if o not in hidden)
        )
        if args.gif is not None:
            gif = render.GifWriter(renderer.size, every * scenario.dt)
        frame_dir = _frame_dir(args.frames, outputs)
        sinks.append(_drawing_sink(renderer, gif, frame_dir, outputs))
    replay = None
    if args.html is not None:
        from pathfollow.viz.replay import ReplayFrames

        replay = ReplayFrames()
    if sinks or replay is not None:
        frames = _frame_options(sinks, every, replay, scenario.dt)

    result, recorder = run_episode(  # controller None: each follower its own
        scenario,
        args.controller,
        args.seed,
        record_trace=args.trace is not None or replay is not None,
        frames=frames,
    )
    # The episode is over: every output is written (each on its own), whatever signal
    # comes now; a request that came is reported after them.
    if args.frames is not None and "frames" not in outputs.failed:
        outputs.written.append(("frames", args.frames))
    if args.trace is not None:
        outputs.write("trace", args.trace, lambda: _write_trace(args.trace, recorder))
    if replay is not None:
        from pathfollow.viz.replay import write_replay

        world = recorder.scenario or scenario
        outputs.write(
            "html", args.html, lambda: write_replay(args.html, world, result, recorder, replay)
        )
    if gif is not None:
        outputs.write("gif", args.gif, lambda: gif.save(args.gif))

    _print_result(result, args.json, outputs.written)
    if interrupt.take():
        print(
            "pathfollow: interrupt received after the episode ended; "
            "its outputs were written in full",
            file=sys.stderr,
        )
    outputs.finish()
    return EXIT_OK


def _frame_dir(directory: Path | None, outputs: Outputs) -> FrameDirWriter | None:
    """The writer of `--frames`, or None (none asked, or its folder cannot be made)."""
    if directory is None:
        return None
    from pathfollow.viz.frames import FrameDirWriter

    try:
        return FrameDirWriter(directory)
    except OSError as exc:
        outputs.fail("frames", directory, exc)
        return None


def _drawing_sink(
    renderer: Renderer, gif: GifWriter | None, frame_dir: FrameDirWriter | None, outputs: Outputs
) -> Callable[[Frame], None]:
    """Draw each frame into the GIF and the frame folder. A frame file that cannot be
    written ends the frames (reported with its name); the GIF and the rest go on."""
    dirs = [frame_dir] if frame_dir is not None else []

    def draw(frame: Frame) -> None:
        renderer.draw(frame)
        if gif is not None:
            gif.add(renderer.indexed_bytes())
        for writer in dirs:
            try:
                writer.add(renderer)
            except OSError as exc:
                name = writer.directory / f"frame_{writer.frame_count:05d}.png"
                outputs.fail("frames", name, exc)
                dirs.clear()

    return draw


def _print_result(result: EpisodeResult, as_json: bool, written: list[tuple[str, Path]]) -> None:
    """The result (JSON, or the text of cli/summary.py), then a line per output written."""
    if as_json:
        print(json.dumps(result.to_json()))
        return
    for line in result_lines(result):
        print(line)
    order = ("gif", "frames", "trace", "html")
    for label, path in sorted(written, key=lambda item: order.index(item[0])):
        print(f"  {label}: {path}")


def _frame_options(
    sinks: list[Callable[[Frame], None]], every: int, replay: ReplayFrames | None, dt: float
) -> FrameOptions:
    """One frame sink for the drawing sinks (every `every` steps and the last) and the
    replay (every step): with a replay, frames come every step and the drawing sinks
    get the frames they would have got alone."""
    from pathfollow.episode.runner import FrameOptions

    def each(frame: Frame) -> None:
        if replay is not None:
            replay.add(frame)
            step = round(frame.t / dt)
            if step % every != 0 and not frame.finished:
                return
            # The trail as the drawing sinks get it alone: one point per `every` steps.
            trail = list(frame.trail[::every])
            if step % every != 0:
                trail.append(frame.trail[-1])
            frame = dataclasses.replace(frame, trail=trail)
        for sink in sinks:
            sink(frame)

    return FrameOptions(each, 1 if replay is not None else every)


def cmd_play(args: argparse.Namespace) -> int:
    from pathfollow.viz import render

    if not render.display_available():
        raise InputError.message(
            "play needs a display: none found (no DISPLAY or WAYLAND_DISPLAY); "
            "set SDL_VIDEODRIVER to choose a video driver yourself"
        )
    scenario = load_world(
        args.scenario, list(args.set), args.scen, args.index, args.cell, args.seed
    )
    _check_controllers(scenario, args.controller)
    check_writable_dir(args.screenshots, "--screenshots")
    check_canvas(scenario.size, args.scale)
    print(render.PLAY_HELP)
    session = render.play(
        scenario, args.controller, args.seed, args.scale, args.fps, screenshot_dir=args.screenshots
    )
    print(
        f"{session.frames} frames, {session.steps} steps; "
        f"{'reached' if session.reached else 'not reached'} at the end"
    )
    return EXIT_OK


def _check_controllers(scenario: Scenario, override: str | None) -> None:
    """Every controller the episode will use can be made here: an unknown name, or one
    this installation lacks, is bad input before any output is checked or written."""
    from pathfollow.agents.controllers import make_controller

    for name in dict.fromkeys(controller_names_for(scenario, override)):
        make_controller(name)


def _write_trace(path: Path, recorder: Recorder) -> None:
    """The trace to `path`: a compressed NumPy archive for a name ending in .npz
    (`Recorder.write_trace_npz`), else CSV."""
    if str(path).endswith(".npz"):
        atomic_write(path, recorder.write_trace_npz, sync=False)
    else:
        atomic_write_text(path, recorder.trace_csv())
