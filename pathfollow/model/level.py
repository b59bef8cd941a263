"""The level: the geometry every part of a run reads, whoever made it.

`Level` (defined beside the scenario's types in types.py) holds the world's bounds,
its static walls, its doors (walls shut during given intervals) and its moving
obstacles. A scenario file gives one (`Scenario.level`), a
level can be built in code, and `pathfollow.Squad` reads one from a game's pymunk space;
the world, the navigation fields, the flock and the controllers read the level, never
where it came from.

A level whose doors open and shut is a sequence of snapshots: `at(t)` is the level at
time t with each shut door turned into a wall and no doors left, which is what a
planner searches. A game's level changes when the game says so (`Squad.level_changed`),
a scenario's at the ends of its doors' intervals (`change_times`).
"""

from __future__ import annotations

from pathfollow.model.types import Door, Level

__all__ = ["Door", "Level"]
