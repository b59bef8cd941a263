"""The level: the geometry every part of a run reads, whoever made it.

A `Level` holds the world's bounds, its static walls, its doors (walls shut during given
intervals) and its moving obstacles. A scenario file gives one (`Scenario.level`), a
level can be built in code, and `pathfollow.Squad` reads one from a game's pymunk space;
the world, the navigation fields, the flock and the controllers read the level, never
where it came from.

A level whose doors open and shut is a sequence of snapshots: `at(t)` is the level at
time t with each shut door turned into a wall and no doors left, which is what a
planner searches. A game's level changes when the game says so (`Squad.level_changed`),
a scenario's at the ends of its doors' intervals (`change_times`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pathfollow.base.geometry import Piece, Vec
from pathfollow.model.types import Door, Obstacle, Wall


@dataclass(frozen=True)
class Level:
    """Bounds, walls, doors and moving obstacles (module docstring).

    The world is the rectangle [0, W] x [0, H] of `size` (units), closed by an implicit
    boundary; `walls` are static, `doors` are walls shut during their intervals, and
    `obstacles` are the moving bodies (kinematic, along their scripts in a scenario;
    wherever the game puts them in a game's space)."""

    size: Vec
    walls: tuple[Wall, ...] = ()
    doors: tuple[Door, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()

    def shut_doors(self, t: float) -> tuple[bool, ...]:
        """Whether each door is shut at time t (s)."""
        return tuple(door.shut_at(t) for door in self.doors)

    def at(self, t: float) -> Level:
        """The level at time t: the walls with every door shut at t added after them,
        and no doors (the geometry a planner searches until the next change)."""
        return self.with_shut(self.shut_doors(t))

    def with_shut(self, shut: Sequence[bool]) -> Level:
        """The level with the doors `shut` flags (one per door) added after the walls,
        and no doors: the snapshot of a world whose doors are in those states (a door
        may shut later than its schedule says, when it waits for its doorway)."""
        if not self.doors:
            return self
        walls = tuple(d.wall for d, flag in zip(self.doors, shut, strict=True) if flag)
        return Level(self.size, self.walls + walls, (), self.obstacles)

    def change_times(self) -> tuple[float, ...]:
        """Every time (s) at which some door opens or shuts, ascending, without repeats."""
        return tuple(sorted({edge for d in self.doors for span in d.shut for edge in span}))

    def wall_pieces(self) -> tuple[tuple[int, Piece], ...]:
        """Every convex piece of every wall, with the index of its wall."""
        return tuple((i, p) for i, w in enumerate(self.walls) for p in w.pieces())
