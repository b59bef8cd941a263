"""A follower as a game sees it: its settings, and the state it reads every frame.

`Squad.update` brings each `Follower` up to date once a frame; the game reads it for
its animation, its own controller (`Squad(..., drive=False)`) or debug drawing. All
lengths are game units and all speeds game units a second.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import pymunk

from pathfollow.base.geometry import Vec

STALL_SECONDS = 2.0  # s: the window a follower's progress is judged over
STALL_PROGRESS = 0.5  # follower radii: what it must gain on its target, or move, in that time


@dataclass(frozen=True)
class FollowerSettings:
    """One follower's parameters, game units (`Squad` fills in what was not given).

    `controller` is a registered controller name (`pathfollow list`); `max_speed` the
    fastest it is sent (units/s); `follow_distance` the centre distance to the target
    it keeps in follow mode; `reach_distance` the centre distance within which it has
    reached the target (in follow mode: at least `follow_distance` plus a slack);
    `follow_band` the (near, far) centre distances a companion keeps between (None:
    the follow distance plus or minus 1 pathfollow unit, docs/format.md)."""

    controller: str
    max_speed: float
    follow_distance: float
    reach_distance: float
    follow_band: tuple[float, float] | None = None


class Follower:
    """One follower of a `Squad`: its game body, its settings and its state.

    State, read every frame after `Squad.update`:
    - `arrived`: within its arrival distance of the target now (follow mode: in range);
    - `following`: on its way, neither arrived nor stalled;
    - `stalled`: not arrived, and over the last `STALL_SECONDS` it has neither got
      `STALL_PROGRESS` radii nearer the target nor moved that far from where it was
      (blocked, running on the spot, or waiting for a way to open; a follower walking
      a detour, or outpaced by the target, is still following);
    - `distance_to_target`: centre to the target's centre, game units;
    - `desired_velocity`: what its controller asks for this frame (game units/s); with
      `drive=True` it is the velocity its body is given in the game's next steps;
    - `waypoint`: the point it is heading for now (None when it heads for the target);
    - `path`: the points of its current plan, for debug drawing (empty when it has
      none)."""

    def __init__(self, body: pymunk.Body, radius: float, settings: FollowerSettings) -> None:
        self.body = body
        self.radius = radius  # game units, from the body's shapes
        self.settings = settings
        self.arrived = False
        self.stalled = False
        self.distance_to_target = math.inf
        self.desired_velocity: Vec = (0.0, 0.0)
        self.waypoint: Vec | None = None
        self._plan: Callable[[], list[Vec]] | None = None  # makes `path` when asked
        self._path: list[Vec] | None = None
        # (t, x, y, distance) of the updates in the last STALL_SECONDS, oldest first.
        self._recent: deque[tuple[float, float, float, float]] = deque()

    @property
    def path(self) -> list[Vec]:
        """The points of its current plan (game units), for debug drawing; made when
        first read after an update (walking a plan costs more than deciding)."""
        if self._path is None:
            self._path = self._plan() if self._plan is not None else []
        return self._path

    def _planned(self, plan: Callable[[], list[Vec]] | None) -> None:
        """This update's plan, for `path` to make when it is read."""
        self._plan, self._path = plan, None

    @property
    def following(self) -> bool:
        """On its way to the target: neither arrived nor stalled."""
        return not self.arrived and not self.stalled

    def drive_velocity(self, body: pymunk.Body, gravity: Vec, damping: float, dt: float) -> None:
        """The body's velocity update while the squad drives it (pymunk's
        `Body.velocity_func`): it takes the desired velocity in the velocity phase of
        every step, after collision detection, so the contact solver still removes any
        part of it into a wall (docs/physics.md, "One step")."""
        body.velocity = self.desired_velocity

    def _observe(self, t: float, arrived: bool, distance: float) -> None:
        """Bring `arrived`, `stalled` and `distance_to_target` up to date at time t (s)."""
        self.arrived = arrived
        self.distance_to_target = distance
        x, y = float(self.body.position[0]), float(self.body.position[1])
        recent = self._recent
        recent.append((t, x, y, distance))
        while len(recent) > 1 and recent[1][0] <= t - STALL_SECONDS:
            recent.popleft()  # keep the newest sample at least STALL_SECONDS old
        t0, x0, y0, d0 = recent[0]
        need = STALL_PROGRESS * self.radius
        self.stalled = (
            not arrived
            and t - t0 >= STALL_SECONDS
            and d0 - distance < need
            and math.hypot(x - x0, y - y0) < need
        )

    def __repr__(self) -> str:
        state = "arrived" if self.arrived else "stalled" if self.stalled else "following"
        return f"Follower({state}, {self.distance_to_target:.2f} from the target)"
