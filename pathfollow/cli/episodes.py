"""`pathfollow run` and `pathfollow play`: one episode, headless or in a window.

The simulation (pathfollow.episode, pathfollow.viz) is imported inside the commands.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from typing import TYPE_CHECKING

from pathfollow.base.errors import InputError
from pathfollow.cli.common import EXIT_OK, check_writable_dir, check_writable_file, load_world
from pathfollow.cli.parser import OVERLAYS
from pathfollow.io.atomic import atomic_write_text
from pathfollow.model.controller_names import controller_names_for

if TYPE_CHECKING:
    from collections.abc import Callable

    from pathfollow.episode.frame import Frame
    from pathfollow.episode.runner import FrameOptions
    from pathfollow.model.scenario import Scenario
    from pathfollow.viz.replay import ReplayRecorder


def cmd_run(args: argparse.Namespace) -> int:
    from pathfollow.episode.runner import run_episode

    overrides = list(args.set)
    if args.boids is not None:
        overrides.append(f"flock.count={args.boids}")
    if args.time_limit is not None:
        overrides.append(f"scenario.time_limit={args.time_limit}")
    if args.mode is not None:
        overrides.append(f"scenario.mode={args.mode}")
    scenario = load_world(args.scenario, overrides, args.scen, args.index, args.cell)
    _check_controllers(scenario, args.controller)
    for flag, path in (("--gif", args.gif), ("--trace", args.trace), ("--html", args.html)):
        if path is not None:
            check_writable_file(path, flag)
    if args.frames is not None:
        check_writable_dir(args.frames, "--frames")

    frames = None
    renderer = gif = frame_dir = None
    sinks: list[Callable[[Frame], None]] = []
    every = 1
    if args.gif is not None or args.frames is not None:
        from pathfollow.viz import render

        every = max(1, round(1.0 / (args.fps * scenario.dt)))
        hidden = set(args.hide)
        renderer = render.Renderer(
            scenario, scale=args.scale, overlays=frozenset(o for o in OVERLAYS if o not in hidden)
        )
        if args.gif is not None:
            gif = render.GifWriter(renderer.size, every * scenario.dt)
        if args.frames is not None:
            args.frames.mkdir(parents=True, exist_ok=True)
            frame_dir = render.FrameDirWriter(args.frames)

        def draw(frame: Frame) -> None:
            assert renderer is not None
            renderer.draw(frame)
            if gif is not None:
                gif.add(renderer.indexed_bytes())
            if frame_dir is not None:
                frame_dir.add(renderer)

        sinks.append(draw)
    replay = None
    if args.html is not None:
        from pathfollow.viz.replay import ReplayRecorder

        replay = ReplayRecorder()
    if sinks or replay is not None:
        frames = _frame_options(sinks, every, replay, scenario.dt)

    result, recorder = run_episode(  # controller None: each follower its own
        scenario,
        args.controller,
        args.seed,
        record_trace=args.trace is not None or replay is not None,
        frames=frames,
    )
    if gif is not None:
        gif.save(args.gif)
    if replay is not None:
        from pathfollow.viz.replay import write_replay

        write_replay(args.html, recorder.scenario or scenario, result, recorder, replay)
    if args.trace is not None:
        atomic_write_text(args.trace, recorder.trace_csv())

    if args.json:
        print(json.dumps(result.to_json()))
    else:
        outcome = (
            f"reached in {result.time_to_target:.2f} s"
            if result.reached
            else f"not reached (distance {result.final_distance:.2f} at {result.sim_time:.1f} s)"
        )
        print(f"{result.scenario} / {result.controller} / seed {result.seed}: {outcome}")
        print(
            f"  path {result.path_length:.2f} units, max penetration {result.max_penetration:.4f}, "
            f"tunnelled {'yes' if result.tunnelled else 'no'}, "
            f"realtime x{result.realtime_factor:.3g}, "
            f"decision median {result.decision_ms_median:.4f} ms"
        )
        if result.mode == "follow" and result.follow_in_range is not None:
            print(
                f"  follow: in range {100 * result.follow_in_range:.1f} %, mean distance "
                f"{result.follow_mean_distance or 0.0:.2f}, longest lag "
                f"{result.follow_max_lag or 0.0:.2f} s, player contacts "
                f"{result.player_contacts}, heading reversals "
                f"{result.heading_reversals_per_min or 0.0:.1f}/min"
            )
        for label, path in (
            ("gif", args.gif),
            ("frames", args.frames),
            ("trace", args.trace),
            ("html", args.html),
        ):
            if path is not None:
                print(f"  {label}: {path}")
    return EXIT_OK


def _frame_options(
    sinks: list[Callable[[Frame], None]], every: int, replay: ReplayRecorder | None, dt: float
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
    scenario = load_world(args.scenario, list(args.set), args.scen, args.index, args.cell)
    _check_controllers(scenario, args.controller)
    check_writable_dir(args.screenshots, "--screenshots")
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
