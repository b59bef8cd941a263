"""Doors: walls that are in the world's space only while they are shut (format v1.5,
docs/physics.md "Doors").

Each door's shapes are made once, piece by piece as a wall's are (build.py): a static
solid (collision type WALL, the wall category, labelled `doors[k]` in contacts and
penetration) followed by its query-only copies grown by each follower radius
(clearance.py). They are added to the space when the door shuts and removed when it
opens, always in that order, so the followers collide with a shut door, the tunnelling
check (its segment queries against the wall category) counts a centre that crosses it,
and every sensing query sees it; an open door is not in the space at all.

A door does not shut onto a body: when one is due to shut while a follower's or the
player's disc overlaps it (`Door.overlaps`: nearer than the disc's radius), it stays
open, and it shuts at the first later call at which its doorway is clear, if it is
still due then. A door due to open opens at once. The world calls `DoorShapes.set` at
the start of a step (the episode, with the schedule's states at the world's time), so
the bodies are where the last step left them and the outcome is a function of the
run: deterministic.
"""

from __future__ import annotations

from collections.abc import Sequence

import pymunk

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.sim.build import piece_shapes, static_solid
from pathfollow.sim.clearance import clearance_copies

Disc = tuple[Vec, float]  # a body's centre (units) and radius (units)


class DoorShapes:
    """The shapes of one world's doors, and which doors are shut (in the space) now."""

    __slots__ = ("_doors", "_shapes", "_space", "shut")

    def __init__(
        self,
        space: pymunk.Space,
        scenario: Scenario,
        labels: dict[pymunk.Shape, str],
        sets: list[float],
    ) -> None:
        self._space = space
        self._doors = scenario.level.doors
        static = space.static_body
        self._shapes: list[list[pymunk.Shape]] = []  # per door: piece by piece, solid then copies
        for k, door in enumerate(scenario.level.doors):
            shapes: list[pymunk.Shape] = []
            for piece in door.pieces():
                solid, grown = piece_shapes(static, piece)
                shapes.append(static_solid(solid, f"doors[{k}]", labels))
                shapes += clearance_copies(sets, grown)
            self._shapes.append(shapes)
        self.shut = [False] * len(scenario.level.doors)  # each door's state now
        for k, door in enumerate(scenario.level.doors):
            if door.shut_at(0.0):  # the loader has checked that no start overlaps it
                self._put(k, True)

    def set(self, due: Sequence[bool], discs: Sequence[Disc]) -> bool:
        """Shut or open each door as `due` says (one flag per door), except that a door
        due to shut while one of `discs` overlaps it stays open (module docstring).
        True when some door changed."""
        if len(due) != len(self._doors):
            raise ValueError(f"{len(due)} door states given for {len(self._doors)} doors")
        changed = False
        for k, (want, door) in enumerate(zip(due, self._doors, strict=True)):
            if want == self.shut[k]:
                continue
            if want and any(door.overlaps(p, p, radius) for p, radius in discs):
                continue  # it waits for its doorway to clear
            self._put(k, want)
            changed = True
        return changed

    def _put(self, k: int, shut: bool) -> None:
        """Door k's shapes into the space (shut) or out of it (open)."""
        shapes = self._shapes[k]
        if shut:
            self._space.add(*shapes)
        else:
            self._space.remove(*shapes)
        self.shut[k] = shut
