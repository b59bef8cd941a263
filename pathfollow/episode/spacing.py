"""Squad spacing: Reynolds' separation between squad mates' commands (Reynolds 1999,
"Steering Behaviors For Autonomous Characters", GDC, the separation behaviour).

Physics keeps squad mates from overlapping; this keeps them from shoving: each pair
closer than touching plus SPACING gets opposite pushes on top of their controllers'
commands, growing linearly to half the slower mate's max speed at contact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.nav.neighbours import NO_NEIGHBOUR, nearest_neighbours
from pathfollow.sim.world import World

SPACING = 0.5  # units of gap squad mates keep by steering (beyond touching)
NEAR_PAIRS_FROM = 9  # squad size from which pairs are screened with numpy
GRID_PAIRS_FROM = 64  # squad size from which they are screened through a spatial grid
PAIR_BUDGET = 32  # neighbours the grid lists per follower (a fuller list: numpy screens)


def keep_apart(commands: list[Vec], world: World, batched: np.ndarray | None = None) -> list[Vec]:
    """The squad's commands with the separation pushes added (module docstring).

    Pairs are taken i by i, j < i; in a big squad a screen first picks out the pairs
    near enough to matter (the others add nothing), so the Python loop is over those.
    A pair with a member of a batched crowd (`batched[i]` True) is left out: the
    crowd's own steering keeps its members apart (agents/crowd.py)."""
    if batched is not None and batched.all():
        return list(commands)
    out = [list(c) for c in commands]
    positions = world.follower_positions()
    squad = world.scenario.followers
    for i, j in _near_pairs(positions, squad):
        if batched is not None and (batched[i] or batched[j]):
            continue
        (xi, yi), (xj, yj) = positions[i], positions[j]
        d = math.hypot(xi - xj, yi - yj)
        touch = squad[i].radius + squad[j].radius
        if d >= touch + SPACING or d < 1e-12:
            continue
        k = (
            0.5
            * min(squad[i].max_speed, squad[j].max_speed)
            * min(1.0, (touch + SPACING - d) / SPACING)
        )
        ux, uy = (xi - xj) / d * k, (yi - yj) / d * k
        out[i][0] += ux
        out[i][1] += uy
        out[j][0] -= ux
        out[j][1] -= uy
    return [(c[0], c[1]) for c in out]


def _near_pairs(positions: list[Vec], squad: Sequence[Any]) -> list[tuple[int, int]]:
    """The pairs (i, j), j < i, in that order, that may be closer than touching plus
    SPACING: all of them in a small squad, else those numpy finds within reach (with
    a margin, so no pair the exact test would keep is dropped)."""
    n = len(positions)
    if n < NEAR_PAIRS_FROM:
        return [(i, j) for i in range(n) for j in range(i)]
    p = np.array(positions)
    radii = np.array([f.radius for f in squad])
    if n >= GRID_PAIRS_FROM:
        reach = 2.0 * float(radii.max()) + SPACING + 1e-6  # units
        ids, _ = nearest_neighbours(p, reach, PAIR_BUDGET)
        if (ids[:, -1] == NO_NEIGHBOUR).all():  # no list was full: these are all the pairs
            i, slot = np.nonzero((ids != NO_NEIGHBOUR) & (ids < np.arange(n)[:, None]))
            pairs = sorted(zip(i.tolist(), ids[i, slot].tolist(), strict=True))
            return [(a, b) for a, b in pairs]
    d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
    reach = radii[:, None] + radii[None, :] + SPACING + 1e-6  # units
    near = np.tril(d < reach, k=-1)
    return [(int(i), int(j)) for i, j in zip(*np.nonzero(near), strict=True)]
