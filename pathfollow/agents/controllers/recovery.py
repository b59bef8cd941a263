"""Stall detection and the navigation-path waypoint, shared by `pf` and `dpc`.

APF's classic failure is the local minimum (Koren and Borenstein, "Potential field
methods and their inherent limitations for mobile robot navigation", ICRA 1991): the
follower stops making progress. `StallWatch` calls it a stall when the distance to the
player has not shrunk by `STALL_PROGRESS` over `STALL_WINDOW_S`, and then asks for
`RECOVERY_S` of recovery. During recovery a controller follows `visible_path_point`:
the farthest point of the navigation field's downhill path (navfield.py) that the
follower can see, which always makes progress around static walls.
"""

from __future__ import annotations

import math
from collections import deque

from pathfollow.agents.observation import Sensing
from pathfollow.base.geometry import Vec
from pathfollow.nav.navfield import NavigationField

STALL_WINDOW_S = 1.5  # s
STALL_PROGRESS = 0.5  # units the distance to the player must shrink per window
RECOVERY_S = 1.0  # s spent on the navigation path after a stall
DESCENT_CELLS = 80  # navigation-field cells looked ahead for path waypoints
HOME_TOLERANCE = 0.25  # cells: closer than this to its cell centre, the follower is home
HOME_PROBE = 0.5  # of the follower radius: the disc a home step must clear


class StallWatch:
    def __init__(self, near: float) -> None:
        self.near = near  # units: closer than this to the player is never a stall
        self.history: deque[tuple[float, float]] = deque()
        self.recover_until = -1.0  # s

    def recovering(self, t: float) -> bool:
        return t < self.recover_until

    def update(self, t: float, distance: float) -> bool:
        """Record the distance to the player at time t; True when a stall starts."""
        history = self.history
        history.append((t, distance))
        while history and t - history[0][0] > STALL_WINDOW_S:
            oldest_t, oldest_d = history.popleft()
            if t - oldest_t >= STALL_WINDOW_S and oldest_d - distance < STALL_PROGRESS:
                history.clear()
                if distance > self.near and t >= self.recover_until:
                    self.recover_until = t + RECOVERY_S
                    return True
                return False
        return False


def visible_path_point(nav: NavigationField, world: Sensing, f: Vec, p: Vec) -> Vec | None:
    """The farthest visible point of the downhill path from f toward p (cell centres).

    Scans from the follower until the path goes out of sight; a farther visible point
    on it is never a worse waypoint, by the triangle inequality.
    """
    nav.to(p)
    best: Vec | None = None
    misses = 0
    path = nav.descend(f, DESCENT_CELLS)
    for c in path[1:]:
        q = nav.centre(c)
        if world.clear_path(f, q):
            best, misses = q, 0
        elif best is not None or misses >= 3:
            break
        else:
            misses += 1
    return best


def home_step(nav: NavigationField, world: Sensing, f: Vec, p: Vec, radius: float) -> Vec | None:
    """Where to go when no point of the downhill path is in sight: the follower is
    pressed against a wall closer than its clearance, and a swept test from inside an
    inflated wall always hits. Heading for the player would press it deeper into the
    same wall, so it steps back to the centre of its own free cell, whose clearance the
    grid guarantees, or, already there, on to the next downhill cell. That step is
    taken only when a disc of half the follower's `radius` can make it: what blocks
    the way is then only the follower's own margin, not a moving obstacle standing in
    it (a gate in its door), which the static field knows nothing of. None otherwise,
    at the goal's cell, or where the goal is unreachable."""
    nav.to(p)
    path = nav.descend(f, 1)
    if len(path) < 2:
        return None
    home = nav.centre(path[0])
    step = home if math.dist(f, home) > HOME_TOLERANCE * nav.cell else nav.centre(path[1])
    return step if world.line_of_sight(f, step, HOME_PROBE * radius) else None
