"""Interactive HTML replays: one self-contained file per episode (`run --html`).

The file opens from disk with no network and no server: `replay.html` (beside this
module) is the page, a canvas player in plain JavaScript, and the episode is embedded
in it as one JSON object whose per-step arrays are base64-encoded little-endian typed
arrays. The page draws in the renderer's palette (`palette.PALETTE`).

What is embedded, per physics step k = 0 .. steps (row 0 is the start):
- `player` and, per follower, `followers[i]`: positions x, y as float64, exactly the
  trace's values (docs/format.md, "Traces"), so the page's positions equal the trace
  rows bit for bit; `states[i]`: vx, vy, command x, command y and penetration, float32;
- `obstacles`: each obstacle's centre, float32;
- `waypoint` and `force` (the first follower's controller hints), float32, NaN when
  there is none;
- `contacts`: obstacle and wall contact events so far, int32;
- `doors`: whether each door was shut, uint8 (1 shut, 0 open), as the frame says, which
  is the trace's `door{k}_shut` (none in a world without doors);
- `boids`: every `boid_every`-th step, the flock's positions quantised to uint16 over
  the world's extent (a step of size / 65535 units: 0.0006 units on a 40-unit world),
  with `boid_every` the smallest power of two that keeps the flock within
  `BOID_BUDGET` bytes.
The static world (walls, each door's pieces, obstacle shapes, radii, the potential
field's rings), each
follower's controller and colour (`palette.follower_ink`, the colour the PNG and GIF
renderer draws it in), the episode's result and the timeline's marks go in as plain
JSON. The marks are the step of the reach (the squad's, all members at once), each
member's own first reach (None where it never reached), and the step of the deepest
penetration (None when nothing touched anything: a maximum depth of 0).

`ReplayFrames` is a frame sink (`FrameOptions(recorder.add, every=1)`); `write_replay`
joins it with the episode's trace recorder into the file.
"""

from __future__ import annotations

import base64
import json
import math
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from pathfollow.base.geometry import Capsule, ConvexPolygon, Piece
from pathfollow.episode.frame import Frame
from pathfollow.episode.metrics import EpisodeResult, Recorder, follower_columns
from pathfollow.io.atomic import atomic_write_text
from pathfollow.model.scenario import BoxShape, Scenario
from pathfollow.model.substeps import BOUNDARY_RADIUS
from pathfollow.viz.palette import Ink, follower_ink, hex_colour

BOID_BUDGET = 500_000  # bytes of quantised boid positions at most (before base64)
TEMPLATE = "replay.html"
DATA_MARK = "/*REPLAY_DATA*/null"  # where the template takes the episode's JSON


def _b64(array: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


class ReplayFrames:
    """Collects, from the episode's frames (one per step), what the trace does not hold."""

    def __init__(self) -> None:
        self.obstacles: list[tuple[tuple[float, float], ...]] = []
        self.hints: list[tuple[float, float, float, float]] = []
        self.contacts: list[tuple[int, int]] = []
        self.doors: list[tuple[bool, ...]] = []  # each door shut, per step
        # The flock every `boid_every`-th step: when the kept steps outgrow BOID_BUDGET,
        # every other one is dropped and the stride doubles (an evenly spaced sample of
        # the whole episode in bounded memory, whatever its length and flock).
        self.boids: list[np.ndarray] = []
        self.boid_every = 1
        self.seen = 0

    def add(self, frame: Frame) -> None:
        self.obstacles.append(tuple(frame.obstacles))
        wx, wy = frame.waypoint if frame.waypoint is not None else (math.nan, math.nan)
        fx, fy = frame.force if frame.force is not None else (math.nan, math.nan)
        self.hints.append((wx, wy, fx, fy))
        self.contacts.append((frame.obstacle_contacts, frame.wall_contacts))
        self.doors.append(frame.doors)
        if self.seen % self.boid_every == 0:
            self.boids.append(np.asarray(frame.boids, dtype=np.float32))
            if len(self.boids) * frame.boids.shape[0] * 4 > BOID_BUDGET:  # 4 bytes a boid
                self.boids = self.boids[::2]
                self.boid_every *= 2
        self.seen += 1


def _pieces(pieces: Sequence[Piece]) -> tuple[list[list[float]], list[list[list[float]]]]:
    """Capsules as [ax, ay, bx, by, radius] and convex polygons as their vertices."""
    capsules, polygons = [], []
    for piece in pieces:
        if isinstance(piece, Capsule):
            capsules.append([*piece.a, *piece.b, piece.radius])
        elif isinstance(piece, ConvexPolygon):
            polygons.append([list(v) for v in piece.vertices])
    return capsules, polygons


def _world(scenario: Scenario, controllers: list[str]) -> dict[str, Any]:
    capsules, polygons = _pieces([piece for _, piece in scenario.wall_pieces()])
    doors = []
    for door in scenario.doors:
        door_capsules, door_polygons = _pieces(door.pieces())
        doors.append({"capsules": door_capsules, "polygons": door_polygons})
    shapes = []
    for ob in scenario.obstacles:
        if isinstance(ob.shape, BoxShape):
            shapes.append({"box": list(ob.shape.size), "angle": ob.shape.angle})
        else:
            shapes.append({"circle": ob.shape.radius})
    pot = scenario.potential
    return {
        "name": scenario.name,
        "size": list(scenario.size),
        "boundary": BOUNDARY_RADIUS,
        "dt": scenario.dt,
        "mode": scenario.mode,
        "capsules": capsules,
        "polygons": polygons,
        "doors": doors,
        "obstacles": shapes,
        "player_radius": scenario.player.radius,
        "followers": [
            {
                "radius": f.radius,
                "reach": f.reach_distance,
                "controller": controllers[i],
                "ink": hex_colour(follower_ink(i)),
            }
            for i, f in enumerate(scenario.followers)
        ],
        "rings": {"radius": pot.radius, "range": pot.range},
    }


def _palette() -> dict[str, str]:
    return {ink.name.lower(): hex_colour(ink) for ink in Ink}


def _step_of(t: float | None, dt: float) -> int | None:
    return None if t is None else round(t / dt)


def _controllers(result: EpisodeResult, members: int) -> list[str]:
    """Each follower's controller name: the result's per-follower entries, else the
    squad's one name for all of them."""
    named = [str(f.get("controller", "")) for f in result.followers]
    if len(named) == members and all(named):
        return named
    return [result.controller] * members


def replay_data(
    scenario: Scenario, result: EpisodeResult, trace: Recorder, frames: ReplayFrames
) -> dict[str, Any]:
    """The JSON object the page reads (module docstring)."""
    rows = np.array(trace.rows, dtype=np.float64)  # (steps + 1, columns)
    steps = rows.shape[0]
    if len(frames.obstacles) != steps:
        raise ValueError(f"{len(frames.obstacles)} frames for {steps} trace rows")
    columns = [follower_columns(i) for i in range(len(scenario.followers))]
    # Per follower: x, y, vx, vy, command x, command y, penetration (docs/format.md).
    followers = [rows[:, [trace.columns.index(name) for name in names]] for names in columns]
    penetration = np.max([f[:, 6] for f in followers], axis=0)
    w, h = scenario.size
    boids = frames.boids
    count = boids[0].shape[0] if boids else 0
    boid_every = frames.boid_every
    kept = np.array(boids, dtype=np.float64).reshape(-1, count, 2) if count else np.zeros((0, 0, 2))
    scale = np.array([65535.0 / max(w, 1e-9), 65535.0 / max(h, 1e-9)])
    quantised = np.clip(np.rint(kept * scale), 0, 65535)
    members = len(scenario.followers)
    member_reach: list[int | None] = [None] * members
    if len(result.followers) == members:
        member_reach = [_step_of(f.get("time_to_target"), scenario.dt) for f in result.followers]
    deepest = int(np.argmax(penetration)) if steps and float(np.max(penetration)) > 0 else None
    return {
        "format": 1,
        "world": _world(scenario, _controllers(result, members)),
        "palette": _palette(),
        "controller": result.controller,
        "seed": result.seed,
        "steps": steps,
        "result": {
            "reached": result.reached,
            "time_to_target": result.time_to_target,
            "max_penetration": result.max_penetration,
        },
        "marks": {
            "reach": _step_of(result.time_to_target, scenario.dt),
            "members": member_reach,
            "worst_penetration": deepest,
        },
        "player": _b64(rows[:, 1:3], "<f8"),
        "followers": [_b64(f[:, 0:2], "<f8") for f in followers],
        "states": [_b64(f[:, 2:7], "<f4") for f in followers],
        "obstacles": _b64(np.array(frames.obstacles).reshape(steps, -1), "<f4"),
        "hints": _b64(np.array(frames.hints), "<f4"),
        "contacts": _b64(np.array(frames.contacts), "<i4"),
        "doors": _b64(
            np.array(frames.doors, dtype=np.uint8).reshape(steps, len(scenario.doors)), "u1"
        ),
        "boid_count": count,
        "boid_every": boid_every,
        "boids": _b64(quantised, "<u2"),
    }


def replay_html(data: dict[str, Any]) -> str:
    """The page with the episode's data in it."""
    page = resources.files("pathfollow.viz").joinpath(TEMPLATE).read_text(encoding="utf-8")
    if DATA_MARK not in page:
        raise RuntimeError(f"{TEMPLATE} has no {DATA_MARK}")
    blob = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    return page.replace(DATA_MARK, blob)


def write_replay(
    path: Path, scenario: Scenario, result: EpisodeResult, trace: Recorder, frames: ReplayFrames
) -> None:
    atomic_write_text(path, replay_html(replay_data(scenario, result, trace, frames)))
