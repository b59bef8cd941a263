"""A change of a level's static walls at run time, and the part of each grid it touches.

A door shut or opened, a wall built or broken: the wall distance field is patched only
within `FIELD_RANGE` of the pieces that came or went (`distance_field.patched`), and a
grid's free cells are recomputed only where those nodes are sampled (`free_after`).
A navigation field then repairs its cost-to-go where the free cells flipped
(`NavigationField.restrict`, the Ramalingam and Reps repair of navfield.py) instead of
searching afresh. The result is the same as building everything for the new level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pathfollow.model.level import Level
from pathfollow.nav.distance_field import DistanceField, Window, patched
from pathfollow.nav.navgrid import cell_centres


@dataclass(frozen=True)
class LevelChange:
    """The level before and after a change of its walls, the patched distance field
    of `after`, and the range of its nodes that changed (None: no wall changed)."""

    before: Level
    after: Level
    field: DistanceField
    nodes: Window | None

    @property
    def walls_changed(self) -> bool:
        """True when some wall piece came or went."""
        return self.nodes is not None


def level_change(before: Level, after: Level) -> LevelChange:
    """The change from `before` to `after` (module docstring): the distance field is
    patched once here and shared by every grid that is brought up to date from it."""
    field, nodes = patched(before, after)
    return LevelChange(before, after, field, nodes)


def free_after(change: LevelChange, free: np.ndarray, cell: float, clearance: float) -> np.ndarray:
    """The free cells of a grid of `cell` (units) and `clearance` (units) over
    `change.after`, given its free cells `free` over `change.before` (any shape with
    the grid's cells, returned in the same shape): only the cells whose centres sample
    a changed node are recomputed, the others copied."""
    if change.nodes is None:
        return free
    i0, i1, j0, j1 = change.nodes
    fc = change.field.cell
    cx, cy = cell_centres(change.after, cell)
    ny, nx = cx.shape
    # A centre samples the two nodes either side of it: those within one node of the range.
    ci0 = max(0, math.floor((i0 - 1) * fc / cell - 0.5))
    ci1 = min(nx, math.ceil(i1 * fc / cell + 0.5) + 1)
    cj0 = max(0, math.floor((j0 - 1) * fc / cell - 0.5))
    cj1 = min(ny, math.ceil(j1 * fc / cell + 0.5) + 1)
    grid = np.array(free, dtype=bool).reshape(ny, nx)
    if ci0 < ci1 and cj0 < cj1:
        part = change.field.sample(cx[cj0:cj1, ci0:ci1], cy[cj0:cj1, ci0:ci1])
        grid[cj0:cj1, ci0:ci1] = part >= clearance
    out: np.ndarray = grid.reshape(np.shape(free))
    return out
