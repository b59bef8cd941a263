"""Scripted waypoint motion at constant speed, for the player and moving obstacles.

Position is a pure function of simulated time (arc length s = speed * t mapped onto the
polyline), so scripted bodies never drift: the world sets them from the script at every
substep instead of integrating a velocity. Modes follow docs/format.md: "once" walks the
waypoints and stands at the last (the player), "bounce" goes back and forth (an obstacle
with loop = false), "loop" walks the closed polygon forever. A script may start `start`
units along its path (an obstacle's phase) and stand for `delay` seconds before it walks
(a player who waits); both are format v1.3 keys, drawn per episode by `[vary]`. A
`pause` (format v1.4, the player's) stands that many seconds at every waypoint it
reaches: a player who stops and starts.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Sequence
from typing import Literal

from pathfollow.base.geometry import Vec

Mode = Literal["once", "bounce", "loop"]


class ScriptedPath:
    def __init__(
        self,
        points: Sequence[Vec],
        speed: float,
        mode: Mode,
        start: float = 0.0,
        delay: float = 0.0,
        pause: float = 0.0,
    ) -> None:
        self.start = start  # units of arc length already covered at t = 0
        self.delay = delay  # s standing at the start point before walking
        self.pause = pause  # s standing at each waypoint reached ("once" and "loop")
        pts = list(points)
        if mode == "loop" and len(pts) > 1:
            pts.append(pts[0])
        self.points: tuple[Vec, ...] = tuple(pts)
        self.speed = speed  # units/s
        self.mode = mode
        cumulative = [0.0]
        for a, b in itertools.pairwise(pts):
            cumulative.append(cumulative[-1] + math.dist(a, b))
        self._cumulative = cumulative
        self.length = cumulative[-1]  # units
        # With pauses: when each leg starts walking (s after the delay), one more entry
        # for the end of the last leg's pause (the period of a loop).
        legs = [b - a for a, b in itertools.pairwise(cumulative)]
        starts = [0.0]
        for seg in legs:
            starts.append(starts[-1] + (seg / speed if speed > 0.0 else 0.0) + pause)
        self._leg_starts = starts
        # The sample of a script that never moves, whatever t is.
        x0, y0 = self.points[0]
        self._still = (
            (x0, y0, 0.0, 0.0, -1) if len(pts) == 1 or self.length <= 0.0 or speed <= 0.0 else None
        )
        self._pausing = pause > 0.0 and mode != "bounce"

    @property
    def period(self) -> float:
        """s: one pass of the motion after the delay: a "once" walk stands at its end
        from `delay + period` on, a "loop" or "bounce" repeats every `period` (0 for a
        script that never moves)."""
        if self._still is not None:
            return 0.0
        if self.mode == "bounce":
            return 2.0 * self.length / self.speed
        return self._leg_starts[-1]

    def sample(self, t: float) -> tuple[float, float, float, float, int]:
        """Position, velocity and leg id at time t.

        The leg id is the same for two times on one straight, constant-velocity stretch
        of the motion (one segment, one direction), so the caller can tell whether the
        motion between them is exactly linear.
        """
        if self._still is not None:
            return self._still
        if t < self.delay:  # standing where it will start: no velocity, a leg of its own
            x, y, _, _, _ = self._at(self.start)
            return x, y, 0.0, 0.0, -2
        if self._pausing:
            return self._paused(t - self.delay)
        return self._at(self.speed * (t - self.delay) + self.start)

    def _paused(self, t: float) -> tuple[float, float, float, float, int]:
        """Position, velocity and leg id t s into a walk that pauses at each waypoint:
        walking leg i, or standing at its end (leg id -3 - i)."""
        starts = self._leg_starts
        if self.mode == "loop":
            t = math.fmod(t, starts[-1])
        elif t >= starts[-1]:
            end = self.points[-1]
            return end[0], end[1], 0.0, 0.0, -1
        i = max(0, min(bisect.bisect_right(starts, t) - 1, len(self.points) - 2))
        walking = t - starts[i]
        seg = self._cumulative[i + 1] - self._cumulative[i]
        if walking * self.speed >= seg:  # at the waypoint, pausing
            (x, y) = self.points[i + 1]
            return x, y, 0.0, 0.0, -3 - i
        return self._at(self._cumulative[i] + walking * self.speed)

    def _at(self, s: float) -> tuple[float, float, float, float, int]:
        """Position, velocity and leg id `s` units along the motion."""
        points = self.points
        length = self.length
        direction = 1.0
        if self.mode == "once":
            if s >= length:
                end = points[-1]
                return end[0], end[1], 0.0, 0.0, -1
        elif self.mode == "loop":
            s = math.fmod(s, length)
        else:
            s = math.fmod(s, 2.0 * length)
            if s > length:
                s, direction = 2.0 * length - s, -1.0
        cumulative = self._cumulative
        i = max(0, min(bisect.bisect_right(cumulative, s) - 1, len(points) - 2))
        (ax, ay), (bx, by) = points[i], points[i + 1]
        seg = cumulative[i + 1] - cumulative[i]
        if seg <= 0.0:
            return ax, ay, 0.0, 0.0, -1
        u = (s - cumulative[i]) / seg
        k = direction * self.speed / seg
        leg = 2 * i + (1 if direction < 0 else 0)
        return ax + (bx - ax) * u, ay + (by - ay) * u, (bx - ax) * k, (by - ay) * k, leg

    def position(self, t: float) -> Vec:
        x, y, _, _, _ = self.sample(t)
        return (x, y)

    def velocity(self, t: float) -> Vec:
        _, _, vx, vy, _ = self.sample(t)
        return (vx, vy)
