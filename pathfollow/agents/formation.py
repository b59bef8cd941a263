"""Squad formations for companions: slots relative to the player's heading, members
assigned to them stably, and folding into a column where the level is too narrow.

A formation (`[scenario] formation`, format v1.6) gives each companion of a squad a
slot, an offset from the player's centre turned with the player's heading h (its
lateral l points to the left of h); rank k of n members, `depth` the preferred follow
distance, `spacing` the gap between neighbours' centres:

- `column`: single file behind, -h (depth + k spacing);
- `line`: abreast behind, -h depth + l (k - (n - 1) / 2) spacing;
- `wedge`: a V opening behind, the point first: rank j = ceil(k / 2) back and to
  alternate sides, -h (depth + j spacing cos 45) +- l j spacing sin 45;
- `ring`: round the player at the follow distance, the first behind, evenly spaced.

The companion layer (agents/companion.py) scores a member's slot ahead of every other
candidate; where the slot is refused (the disc does not fit: a corridor narrower
than the formation, a wall; in the player's way), the member falls back to its place
in a column along the player's own trail (folding into single file), and where that
is refused too, to the companion's own choice: each member makes way on its own.

Assignment is stable, after gdx-ai's formations (libgdx/gdx-ai, fma: assign slots
rarely, by cost, and reshuffle only on a change of pattern): members take slots
greedily, nearest first in slot order, when the formation starts, and again only when
the player's heading has turned by more than REASSIGN_TURN since the last assignment (a
player who turns round: the back of the column is now its front). Half-Life 2's
squads, by contrast, hand slots out by priority (source-sdk-2013 ai_behavior_follow).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from pathfollow.agents.companion import Band
from pathfollow.base.geometry import Vec
from pathfollow.model.types import FORMATIONS

REASSIGN_TURN = math.radians(120.0)  # heading change that assigns the slots again
WEDGE_ANGLE = math.radians(45.0)  # a wedge's arms off the heading, backwards


class Formation:
    """The slots of one squad's companions and who holds which (module docstring)."""

    def __init__(self, shape: str, members: int, depth: float, spacing: float) -> None:
        if shape not in FORMATIONS:
            raise ValueError(f"formation must be one of {', '.join(FORMATIONS)}, got {shape!r}")
        self.shape = shape
        self.members = members
        self.depth = depth  # units: the preferred follow distance
        self.spacing = spacing  # units between neighbours' centres
        self.assigned: list[int] | None = None  # member m holds slot assigned[m]
        self._heading_at_assignment: Vec | None = None

    def offsets(self, heading: Vec) -> list[Vec]:
        """Each slot's offset (units) from the player's centre for a heading (unit)."""
        hx, hy = heading
        lx, ly = -hy, hx
        n, depth, gap = self.members, self.depth, self.spacing
        out: list[Vec] = []
        for k in range(n):
            if self.shape == "column":
                back, side = depth + k * gap, 0.0
            elif self.shape == "line":
                back, side = depth, (k - (n - 1) / 2.0) * gap
            elif self.shape == "wedge":
                rank = (k + 1) // 2
                sign = 1.0 if k % 2 else -1.0
                back = depth + rank * gap * math.cos(WEDGE_ANGLE)
                side = sign * rank * gap * math.sin(WEDGE_ANGLE)
            else:  # ring: evenly round, the first straight behind
                angle = math.pi + 2.0 * math.pi * k / n
                back, side = -depth * math.cos(angle), depth * math.sin(angle)
            out.append((-hx * back + lx * side, -hy * back + ly * side))
        return out

    def reach(self) -> float:
        """Units: the farthest any slot lies from the player's centre (the folded
        column's last place included)."""
        slots = max(math.hypot(*o) for o in self.offsets((1.0, 0.0)))
        return max(slots, self.column_depth(self.members - 1))

    def widened(self, band: Band) -> Band:
        """A member's band with its far edge moved out by how much farther than the
        preferred distance the deepest slot lies (the member may hold any slot)."""
        extra = max(0.0, self.reach() - self.depth)
        return Band(band.near, band.far + extra, band.preferred)

    def column_depth(self, slot: int) -> float:
        """Units behind the player along its trail of a slot's place in single file."""
        return self.depth + slot * self.spacing

    def slots(self, player: Vec, heading: Vec, members: Sequence[Vec]) -> list[int]:
        """The slot each member holds (in member order), assigning them again when
        none are or the heading has turned by more than REASSIGN_TURN since."""
        last = self._heading_at_assignment
        turned = last is not None and (
            last[0] * heading[0] + last[1] * heading[1] < math.cos(REASSIGN_TURN)
        )
        if self.assigned is None or turned or len(self.assigned) != len(members):
            self.assigned = _greedy(player, self.offsets(heading), members)
            self._heading_at_assignment = heading
        return self.assigned


def _greedy(player: Vec, offsets: Sequence[Vec], members: Sequence[Vec]) -> list[int]:
    """Slots in order, each to the nearest member still without one."""
    free = list(range(len(members)))
    out = [0] * len(members)
    for slot, (ox, oy) in enumerate(offsets[: len(members)]):
        spot = (player[0] + ox, player[1] + oy)
        m = min(free, key=lambda i: (math.dist(members[i], spot), i))
        out[m] = slot
        free.remove(m)
    return out
