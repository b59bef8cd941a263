"""Contact bookkeeping: how often followers touch walls, obstacles and the player, and
how deep each step's contacts went.

Collision handling uses pymunk 7's `Space.on_collision`: a begin handler counts each
new contact, and a pre-solve handler, run on every substep a contact lasts, measures
its depth (the deepest `contact_point_set` distance, docs/physics.md "Measured contact
depth") per follower, with the name of what the deepest one was pressed into. In a big
squad the stepper measures the depths instead, from each substep's positions
(`deepen`: the centre's distance to the nearest solid less its radius, the same depth). The player's
contacts are only counted. Overlaps between a squad's followers are not measured here
but from their positions after each substep, for the whole squad at once (stepping.py).
"""

from __future__ import annotations

from typing import Any

import pymunk

from pathfollow.sim.categories import FOLLOWER, OBSTACLE, PLAYER, WALL


class ContactLog:
    """The counts since the start and the depths of the last step, kept by the handlers
    it registers on `space` (`start_step` clears the depths)."""

    __slots__ = (
        "_squad",
        "follower_index",
        "obstacle_contacts",
        "player_contacts",
        "shape_labels",
        "step_penetration",
        "step_penetration_label",
        "step_penetrations",
        "wall_contacts",
    )

    def __init__(
        self,
        space: pymunk.Space,
        follower_index: dict[pymunk.Shape, int],
        shape_labels: dict[pymunk.Shape, str],
        depths: bool = True,
    ) -> None:
        self.follower_index = follower_index
        self._squad = len(follower_index)  # followers
        self.shape_labels = shape_labels
        self.step_penetration = 0.0  # units, deepest overlap during the last step
        self.step_penetration_label = ""
        self.step_penetrations = [0.0] * self._squad  # per follower, walls and obstacles
        self.obstacle_contacts = 0  # contact begin events with moving obstacles
        self.wall_contacts = 0  # contact begin events with walls and the boundary
        self.player_contacts = 0  # contact begin events with the player's body
        # A big squad's depths are measured by the stepper from positions (`depths`
        # False): a Python call for every contact of every substep is what a crowd
        # pressed into a wall cannot afford.
        depth = self._on_contact if depths else None
        space.on_collision(FOLLOWER, WALL, begin=self._on_begin, pre_solve=depth)
        space.on_collision(FOLLOWER, OBSTACLE, begin=self._on_begin, pre_solve=depth)
        space.on_collision(FOLLOWER, PLAYER, begin=self._on_player_begin)

    def start_step(self) -> None:
        """Clear the last step's depths (a fresh `step_penetrations` list)."""
        self.step_penetration = 0.0
        self.step_penetration_label = ""
        self.step_penetrations = [0.0] * self._squad

    def _split(self, arbiter: pymunk.Arbiter) -> tuple[int, pymunk.Shape]:
        """The follower's index in a follower-vs-something contact, and the something."""
        a, b = arbiter.shapes
        if a in self.follower_index:
            return self.follower_index[a], b
        return self.follower_index[b], a

    def _on_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        if self._split(arbiter)[1].collision_type == OBSTACLE:
            self.obstacle_contacts += 1
        else:
            self.wall_contacts += 1

    def _on_contact(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        points = arbiter.contact_point_set.points
        if not points:
            return
        depth = -min(p.distance for p in points)
        i, other = self._split(arbiter)
        if depth > self.step_penetrations[i]:
            self.step_penetrations[i] = depth
        if depth > self.step_penetration:
            self.step_penetration = depth
            self.step_penetration_label = self.shape_labels.get(other, "?")

    def deepen(self, i: int, depth: float, label: str | None) -> None:
        """Follower i was `depth` (units) into a wall or obstacle in this step (measured
        from its position); `label` names what, needed only when it is the deepest."""
        if depth > self.step_penetrations[i]:
            self.step_penetrations[i] = depth
        if depth > self.step_penetration:
            self.step_penetration = depth
            self.step_penetration_label = label or "?"

    def _on_player_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self.player_contacts += 1
