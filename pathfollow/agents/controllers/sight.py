"""What hides a follower's way while it plans: the walls, and the moving obstacles that
stay in the way; not those that will have moved on.

pf takes its waypoints among the points it can see and moves straight at one (the
paper's rule). Tested against every moving obstacle where it stands now, a gate moving
along the follower's way hides the door behind it, so the follower takes the point just
behind the gate and trails it at the gate's pace; an obstacle crossing the line of
sight hides a point it will have left by the time the follower gets there. A
`PlanningSight` answers `clear_path` as the follower's own sensing does where nothing
or a wall is in the way; where only moving obstacles are, the way is hidden only when
the bounding disc of one the live cost-to-go plans round lies across it. The others
are left to the velocity-obstacle avoidance, which keeps the follower off them as it
moves (Fiorini and Shiller, IJRR 17(7), 1998). A follower already inside one of those
discs is not hidden by it: seen from inside it every way would be shut, and the
avoidance moves it out.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pathfollow.agents.observation import Sensing
from pathfollow.base.geometry import Vec, point_segment_distance


class PlanningSight:
    """A `Sensing` (pathfollow.agents.observation) for choosing waypoints: the walls,
    and the obstacles flagged in the way, hide it (module doc)."""

    __slots__ = ("_blocking", "_centres", "_reach", "_sensing")

    def __init__(self) -> None:
        self._sensing: Sensing | None = None
        self._centres: list[list[float]] = []
        self._reach: Sequence[float] = ()
        self._blocking: Sequence[bool] = ()

    def look(
        self,
        sensing: Sensing,
        centres: np.ndarray,
        reach: Sequence[float],
        blocking: Sequence[bool],
    ) -> PlanningSight:
        """Bind this step's view: the follower's own `sensing`, the obstacles' centres
        (M, 2), the distance (units) within which each one's centre hides a follower's
        centre, and which of them are in the way. `blocking` is read at every query,
        so a caller that updates it in place is seen at once."""
        self._sensing = sensing
        self._centres = centres.tolist()
        self._reach = reach
        self._blocking = blocking
        return self

    def _bound(self) -> Sensing:
        assert self._sensing is not None, "PlanningSight.look() binds a view first"
        return self._sensing

    def clear_path(self, a: Vec, b: Vec, obstacles: bool = True) -> bool:
        sensing = self._bound()
        if obstacles and sensing.clear_path(a, b):
            return True  # nothing at all in the way
        if not sensing.clear_path(a, b, obstacles=False):
            return False
        if not obstacles:
            return True
        for (x, y), reach, blocks in zip(self._centres, self._reach, self._blocking, strict=True):
            centre = (x, y)
            inside = math.dist(a, centre) < reach
            if blocks and not inside and point_segment_distance(centre, a, b) < reach:
                return False
        return True

    def line_of_sight(self, a: Vec, b: Vec, radius: float = 0.0, obstacles: bool = True) -> bool:
        return self._bound().line_of_sight(a, b, radius, obstacles)

    def clearance(self, p: Vec) -> float:
        return self._bound().clearance(p)
