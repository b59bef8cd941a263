"""What a controller sees: plain arrays, and a small read-only sensing interface.

Controllers never touch the physics engine. The episode builds one `Observation` per
follower and step from the world's state and the flock, and hands each follower a
`Sensing` view bound to its own radius. A test can drive a controller with a fake
`Sensing` (tests/test_controllers.py) and no pymunk space at all.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from pathfollow.base.geometry import Vec

NO_POINTS = np.empty((0, 2))
NO_POINTS.flags.writeable = False


@runtime_checkable
class Sensing(Protocol):
    """Read-only queries about the world as it is now, for one follower."""

    def clear_path(self, a: Vec, b: Vec, obstacles: bool = True) -> bool:
        """The follower's disc can move straight from a to b without touching a wall
        or a moving obstacle (where they are now; with `obstacles` False, a wall)."""
        ...

    def line_of_sight(self, a: Vec, b: Vec, radius: float = 0.0, obstacles: bool = True) -> bool:
        """A disc of `radius` swept from a to b touches no wall (nor obstacle)."""
        ...

    def clearance(self, p: Vec) -> float:
        """Distance (units) from p to the nearest wall or obstacle surface; < 0 inside."""
        ...


@dataclass(frozen=True)
class Observation:
    """Read-only snapshot a controller decides from. Arrays are not writeable."""

    t: float  # s
    follower: np.ndarray  # (2,) units, the follower this controller drives
    follower_velocity: np.ndarray  # (2,) units/s
    player: np.ndarray  # (2,) units: its target, the player or its formation slot
    player_velocity: np.ndarray  # (2,) units/s
    obstacles: np.ndarray  # (M, 2) units, centres
    obstacle_velocities: np.ndarray  # (M, 2) units/s
    boids: np.ndarray  # (N, 2) units, the flock's positions
    sensing: Sensing  # queries bound to this follower's radius
    others: np.ndarray = field(default_factory=lambda: NO_POINTS)  # (K, 2) squad mates
    index: int = 0  # which follower of the squad this is
