"""What one rendered frame shows: plain data, no pygame (render.py draws it)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pathfollow.base.geometry import Vec


@dataclass(frozen=True)
class Frame:
    """The state of an episode at simulated time `t`, as the renderer needs it."""

    t: float  # s
    player: Vec  # units
    follower: Vec  # units
    obstacles: tuple[Vec, ...]  # units: obstacle centres, in scenario order
    trail: Sequence[Vec]  # units: follower positions so far (one per frame), oldest first
    reached: bool  # the follower has reached the player
    controller: str = ""  # shown in the caption
    boids: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))  # (N, 2) units
    waypoint: Vec | None = None  # the controller's current intermediate target, if any
    force: Vec | None = None  # the controller's command (units/s), drawn as an arrow
    finished: bool = False  # last frame of the episode: caption says reached / not reached
    others: tuple[Vec, ...] = ()  # units: the squad's other followers, in order
    following: bool = False  # follow mode: after the reach the caption says FOLLOWING
    obstacle_contacts: int = 0  # contact begin events with moving obstacles so far
    wall_contacts: int = 0  # contact begin events with walls and the boundary so far
    doors: tuple[bool, ...] = ()  # each door shut now (scenario.doors order; v1.5)
