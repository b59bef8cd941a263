"""Shuttles: moving obstacles that go back and forth along a line, learnt by watching.

A game's follower does not read the level's scripts: it sees where each moving
obstacle is and how fast it goes (`Observation.obstacles`, `obstacle_velocities`).
`ShuttleTracker` keeps, for each obstacle, the line it moves on (the direction of its
first motion), the extremes of its position along that line, its speed, and which
extremes it has turned back at: a reversal of its velocity along the line marks that
end of its travel as known. An obstacle seen off its line (a loop, a bend) is not a
shuttle and is never predicted here.

From this model `position_at` predicts where a shuttle will be: moving on at its speed
and turning back at each known end (an end it has not turned at yet is taken to lie
beyond reach, so before its first reversal the prediction is the straight line a
velocity-obstacle check uses; Fiorini and Shiller, IJRR 17(7), 1998). `pf` uses it three
ways (docs/pf.md, "Gates"): to weigh waiting for a slow gate to move on against a
detour through another door, to step out of a gate's sweep while the gate comes at it
(`threatening_shuttle`, `step_aside`), and to make a sweep it keeps stalling beside
costly for a while (`sweep`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pathfollow.base.geometry import Vec

STILL_SPEED = 1e-6  # units/s: slower than this an obstacle is not moving
OFF_LINE = 0.05  # units: farther than this from its line, an obstacle is no shuttle
UNKNOWN_END = 1.0e3  # units: how far an end not yet turned at is taken to lie


@dataclass
class _Track:
    origin: Vec | None = None  # units: where its line was fixed
    axis: Vec | None = None  # unit vector along its line
    low: float = 0.0  # units along the axis: the least position seen
    high: float = 0.0  # units: the greatest
    low_end: bool = False  # it has turned back at `low`
    high_end: bool = False  # and at `high`
    speed: float = 0.0  # units/s: the fastest seen along the axis
    s: float = 0.0  # units: where it is now along the axis
    heading: float = 0.0  # +1, -1 along the axis (0: not yet moved)
    straight: bool = True  # never seen off its line


class ShuttleTracker:
    """Per-obstacle shuttle models, updated from every observation (module doc)."""

    def __init__(self, count: int) -> None:
        self.tracks = [_Track() for _ in range(count)]

    def observe(self, positions: np.ndarray, velocities: np.ndarray) -> None:
        """Take this step's obstacle positions (M, 2) and velocities (M, 2)."""
        for track, (x, y), (vx, vy) in zip(
            self.tracks, positions.tolist(), velocities.tolist(), strict=True
        ):
            if not track.straight:
                continue
            speed = math.hypot(vx, vy)
            if track.axis is None:
                if speed <= STILL_SPEED:
                    continue
                track.origin, track.axis = (x, y), (vx / speed, vy / speed)
            ox, oy = track.origin  # type: ignore[misc]
            ux, uy = track.axis
            dx, dy = x - ox, y - oy
            if abs(dx * uy - dy * ux) > OFF_LINE:
                track.straight = False
                continue
            s = dx * ux + dy * uy
            along = vx * ux + vy * uy
            track.s = s
            track.low, track.high = min(track.low, s), max(track.high, s)
            track.speed = max(track.speed, abs(along))
            if abs(along) <= STILL_SPEED:
                continue
            heading = 1.0 if along > 0.0 else -1.0
            if track.heading > 0.0 > heading:
                track.high_end = True
            elif track.heading < 0.0 < heading:
                track.low_end = True
            track.heading = heading

    def is_shuttle(self, i: int) -> bool:
        """Obstacle i moves on one line and has moved: its motion can be predicted."""
        track = self.tracks[i]
        return track.straight and track.axis is not None and track.speed > STILL_SPEED

    def known_ends(self, i: int) -> int:
        """How many ends of its travel obstacle i has been seen to turn back at (0-2)."""
        track = self.tracks[i]
        return int(track.low_end) + int(track.high_end)

    def _span(self, track: _Track) -> tuple[float, float]:
        low = track.low if track.low_end else track.low - UNKNOWN_END
        high = track.high if track.high_end else track.high + UNKNOWN_END
        return low, high

    def region(self, track: _Track) -> tuple[float, float]:
        """The part of its line a shuttle covers, as far as it is known: what it has
        been seen to cover, and beyond an end it has not turned at yet only on the
        side it is heading (behind it, only what it has been seen on)."""
        low = track.low if track.low_end or track.heading > 0.0 else track.low - UNKNOWN_END
        high = track.high if track.high_end or track.heading < 0.0 else track.high + UNKNOWN_END
        return low, high

    def closing(self, i: int, p: Vec, velocity: Vec) -> bool:
        """Shuttle i is heading towards p along its line (p is ahead of it) and a body
        at p moving at `velocity` does not outrun it along the line."""
        track = self.tracks[i]
        assert track.axis is not None
        ux, uy = track.axis
        ahead = _along(track, p) - track.s
        away = (velocity[0] * ux + velocity[1] * uy) * track.heading  # units/s
        return ahead * track.heading > 0.0 and away < track.speed

    def position_at(self, i: int, ahead: np.ndarray) -> np.ndarray:
        """Where shuttle i is predicted to be `ahead` seconds from now: (K, 2) units."""
        track = self.tracks[i]
        assert track.origin is not None and track.axis is not None
        low, high = self._span(track)
        length = high - low
        travel = track.heading * track.speed * np.asarray(ahead, dtype=np.float64)
        if length <= 0.0:
            s = np.full(travel.shape, track.s)
        else:
            # Unfold the back-and-forth motion onto a line of period 2 * length.
            u = np.mod(track.s - low + travel, 2.0 * length)
            s = low + np.where(u <= length, u, 2.0 * length - u)
        ox, oy = track.origin
        ux, uy = track.axis
        return np.column_stack((ox + s * ux, oy + s * uy))

    def sweep_distance(self, i: int, p: Vec) -> float:
        """Units from p to the part of its line shuttle i covers (`region`)."""
        track = self.tracks[i]
        low, high = self.region(track)
        return math.dist(p, _point(track, min(max(_along(track, p), low), high)))

    def ends(self, i: int) -> list[Vec]:
        """The ends of shuttle i's travel it has been seen to turn back at."""
        track = self.tracks[i]
        if track.origin is None or track.axis is None:
            return []
        known = ((track.low, track.low_end), (track.high, track.high_end))
        return [_point(track, s) for s, turned in known if turned]

    def sweep(self, i: int) -> tuple[Vec, Vec] | None:
        """The two ends of shuttle i's travel, once it has turned back at both."""
        ends = self.ends(i)
        return (ends[0], ends[1]) if len(ends) == 2 else None


def _along(track: _Track, p: Vec) -> float:
    """Units along the track's line from its origin to p's projection on it."""
    assert track.origin is not None and track.axis is not None
    ox, oy = track.origin
    ux, uy = track.axis
    return (p[0] - ox) * ux + (p[1] - oy) * uy


def _point(track: _Track, s: float) -> Vec:
    """The point `s` units along the track's line from its origin."""
    assert track.origin is not None and track.axis is not None
    ox, oy = track.origin
    ux, uy = track.axis
    return (ox + s * ux, oy + s * uy)


def threatening_shuttle(
    tracker: ShuttleTracker,
    start: Vec,
    velocity: Vec,
    duration: float,
    reach: list[float],
    gates: list[bool],
    step: float = 0.05,
) -> int | None:
    """A gate (a shuttle i with `gates[i]`) coming towards a disc at `start` inside its
    sweep, which would meet it (within `reach[i]`) if it went on at `velocity` for
    `duration` s, by its predicted motion."""
    ahead: np.ndarray | None = None  # the times and the disc's path, made when needed
    path = ahead
    for i in range(len(tracker.tracks)):
        if not tracker.is_shuttle(i):
            continue
        r = reach[i]
        if tracker.sweep_distance(i, start) >= r or not tracker.closing(i, start, velocity):
            continue
        if not gates[i]:  # a shuttle in the open (a lane): the avoidance dodges it
            continue
        if ahead is None or path is None:
            ahead = np.arange(step, max(duration, step) + step, step)
            path = np.column_stack((start[0] + velocity[0] * ahead, start[1] + velocity[1] * ahead))
        where = tracker.position_at(i, ahead)
        if np.any(np.hypot(*(path - where).T) < r):
            return i
    return None


def step_aside(tracker: ShuttleTracker, i: int, p: Vec) -> list[Vec]:
    """Unit directions out of shuttle i's sweep, across its line: the side p is on
    first, then the other."""
    track = tracker.tracks[i]
    assert track.origin is not None and track.axis is not None
    ux, uy = track.axis
    nx, ny = -uy, ux
    side = (p[0] - track.origin[0]) * nx + (p[1] - track.origin[1]) * ny
    first = (nx, ny) if side >= 0.0 else (-nx, -ny)
    return [first, (-first[0], -first[1])]
