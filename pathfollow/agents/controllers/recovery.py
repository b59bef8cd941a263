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

from collections import deque

from pathfollow.agents.observation import Sensing
from pathfollow.base.geometry import Vec
from pathfollow.nav.navfield import NavigationField

STALL_WINDOW_S = 1.5  # s
STALL_PROGRESS = 0.5  # units the distance to the player must shrink per window
RECOVERY_S = 1.0  # s spent on the navigation path after a stall
DESCENT_CELLS = 80  # navigation-field cells looked ahead for path waypoints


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
    for c in nav.descend(f, DESCENT_CELLS)[1:]:
        q = nav.centre(c)
        if world.clear_path(f, q):
            best, misses = q, 0
        elif best is not None or misses >= 3:
            break
        else:
            misses += 1
    return best
