"""Where a crowd's members start (format v1.7 `[[crowds]]`): on free ground in the
crowd's region, drawn from the file's seed, so a file always gives the same world.

The candidates are the sites of a hexagonal lattice in the region (discs SPAWN_GAP
apart: room for about 0.9 of the area's worth of discs), shuffled, then uniform draws
over it (`CrowdRegion.sample`), all from `default_rng([seed, SPAWN_STREAM, k])` for
crowd k; a candidate is kept when the member's
disc lies inside the world and clear of every wall, every door shut at t = 0, every
obstacle where it starts, the player and every follower placed before it (earlier
`[follower]` or `[[followers]]` entries, earlier crowds, earlier members). A spatial
hash of cells two radii wide keeps the overlap test local, so a crowd of thousands
starts in well under a second. A crowd that has not placed every member when the
candidates run out does not fit its region: the loader refuses it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pathfollow.base.geometry import Piece, Vec
from pathfollow.model.types import Crowd

SPAWN_STREAM = 7  # the draws' stream, apart from every other use of the file's seed
SPAWN_TRIES = 20  # uniform draws per member after the lattice, before a region is full
SPAWN_GAP = 0.05  # units between neighbouring lattice sites' discs

Disc = tuple[float, float, float]  # x, y, radius (units)


def spawn(
    crowd: Crowd,
    index: int,
    seed: int,
    size: Vec,
    pieces: Sequence[Piece],
    taken: Sequence[Disc],
) -> list[Vec]:
    """The start of each member of crowd `index` that fits (all `crowd.count` when the
    region has room; fewer means it has not), clear of `pieces` (the solids at t = 0)
    and of the discs `taken` already."""
    rng = np.random.default_rng([seed, SPAWN_STREAM, index])
    r = crowd.radius
    cell = 2.0 * max([r, *(d[2] for d in taken)])
    grid: dict[tuple[int, int], list[Disc]] = {}

    def add(disc: Disc) -> None:
        grid.setdefault((int(disc[0] // cell), int(disc[1] // cell)), []).append(disc)

    for disc in taken:
        add(disc)
    placed: list[Vec] = []
    for x, y in _sites(crowd, rng):
        if len(placed) == crowd.count:
            break
        if not (r <= x <= size[0] - r and r <= y <= size[1] - r):
            continue
        if any(piece.distance_to_segment((x, y), (x, y)) < r for piece in pieces):
            continue
        ix, iy = int(x // cell), int(y // cell)
        near = (
            d
            for jx in (ix - 1, ix, ix + 1)
            for jy in (iy - 1, iy, iy + 1)
            for d in grid.get((jx, jy), ())
        )
        if any(math.hypot(x - d[0], y - d[1]) < r + d[2] for d in near):
            continue
        placed.append((x, y))
        add((x, y, r))
    return placed


def _sites(crowd: Crowd, rng: np.random.Generator) -> list[Vec]:
    """The candidate starts, in the order tried: the sites of a hexagonal lattice
    SPACING apart that lie in the region, shuffled, then uniform draws over it
    (SPAWN_TRIES a member) for what the lattice leaves."""
    region = crowd.region
    step = 2.0 * crowd.radius + SPAWN_GAP
    if region.radius is not None:
        half_w = half_h = region.radius
    else:
        w, h = region.size or (0.0, 0.0)
        half_w, half_h = w / 2.0, h / 2.0
    rows = int(half_h / (step * math.sqrt(3.0) / 2.0))
    cols = int(half_w / step) + 1
    local = [
        ((i + 0.5 * (j % 2)) * step, j * step * math.sqrt(3.0) / 2.0)
        for j in range(-rows, rows + 1)
        for i in range(-cols, cols + 1)
    ]
    cx, cy = region.center
    c, s = math.cos(region.angle), math.sin(region.angle)
    sites = []
    for dx, dy in local:
        if region.radius is not None:
            if math.hypot(dx, dy) <= region.radius:
                sites.append((cx + dx, cy + dy))
        elif abs(dx) <= half_w and abs(dy) <= half_h:
            sites.append((cx + dx * c - dy * s, cy + dx * s + dy * c))
    order = rng.permutation(len(sites)).tolist()
    draws = rng.random((SPAWN_TRIES * crowd.count, 2)).tolist()
    return [sites[k] for k in order] + [region.sample(u, v) for u, v in draws]
