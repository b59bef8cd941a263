"""A world whose bodies another program's physics moves: a game's pymunk space, mirrored.

`pathfollow.Squad` runs its followers inside a game that owns its own pymunk space and
steps it itself. pathfollow never steps, adds to or removes from that space. It keeps
this mirror instead: a `World` built from the level read off the game's space (walls,
the moving obstacles, the followers, the target), whose own space holds the query-only
copies the controllers' `Sensing` asks (clearance.py). The mirror is never stepped:
once a frame `sync` copies what the game's physics did into it (every follower's pose,
the target's, the obstacles'), re-indexes the moved bodies for the queries (pymunk's
`Space.reindex_shapes_for_body`) and measures the frame as `Stepper` measures a step:
each follower's depth into a wall or obstacle (the nearest solid surface from its
centre, `World.clearance`), the overlap of squad mates, contacts begun with walls,
obstacles and the target, and tunnelling (the segment from the last frame's centre to
this frame's, against the walls: tunnelling.py). Everything that reads a `World` (the
episode, the recorder, the follow metrics, squad spacing) reads the mirror the same way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.sim.categories import CAT_OBSTACLE, SOLID_FILTER, SOLID_STRUCT
from pathfollow.sim.chipmunk import (
    body_handle,
    reindex_shapes,
    set_angle,
    set_position,
    set_velocity,
    space_handle,
)
from pathfollow.sim.world import World

SLIDE_MARGIN = 0.01  # units a follower stops short of a surface it moves towards (`slide`)
Pose = tuple[Vec, Vec]  # (position, velocity): units and units/s
ObstacleState = tuple[float, float, float, float, float]  # x, y, angle (rad), vx, vy


class MirrorWorld(World):
    """A `World` moved by `sync` from another program's physics (module docstring)."""

    def player_future(self, times: Sequence[float]) -> list[Vec] | None:
        """None: a game moves the target, and no script says where it goes next."""
        return None

    def __init__(self, scenario: Scenario) -> None:
        super().__init__(scenario)
        self._time = 0.0  # s: the frames' dt added up
        n = len(self.follower_bodies)
        self._radii = [f.radius for f in scenario.followers]
        self._player_radius = scenario.player.radius
        self._penetrations = [0.0] * n
        self._penetration = 0.0
        self._penetration_label = ""
        self._overlap = 0.0
        self._tunnelled_each = [False] * n
        self._touching: list[set[str]] = [set() for _ in range(n)]  # kinds touched now
        self._begun = {"wall": 0, "obstacle": 0, "player": 0}  # contacts begun so far
        self._space_handle = space_handle(self.space)
        self._fastest = 0.0  # units/s: the fastest obstacle at the last sync
        self._player_handle = body_handle(self.player_body)
        self._obstacle_handles = [body_handle(b) for b in self.obstacle_bodies]

    # ------------------------------------------------------------------ moving

    def step_squad(self, commands: Any) -> None:
        """Refused: a mirror is moved by its owner's physics (`sync`), never stepped."""
        raise RuntimeError("a MirrorWorld is moved by sync(), never stepped")

    def sync(
        self,
        dt: float,
        followers: Sequence[Pose],
        player: Pose,
        obstacles: Sequence[ObstacleState],
    ) -> None:
        """Copy one frame of the owner's physics in (`dt` s later than the last):
        every follower's pose, the player's (the target's) and each obstacle's
        (x, y, angle, vx, vy), all in this world's units; then measure the frame."""
        stepper = self._stepper
        previous = [pose[0] for pose in stepper.poses]
        # The followers' own bodies here are never queried (the queries ask the grown
        # copies of the walls and obstacles): their poses are what everything reads.
        stepper.poses = [((p[0], p[1]), (v[0], v[1])) for p, v in followers]
        (px, py), (pvx, pvy) = player
        set_position(self._player_handle, (px, py))
        self._motion.player_sample = (px, py, pvx, pvy, -1)
        samples = []
        fastest = 0.0
        space = self._space_handle
        for handle, (x, y, angle, vx, vy) in zip(self._obstacle_handles, obstacles, strict=True):
            set_position(handle, (x, y))
            set_angle(handle, angle)
            set_velocity(handle, (vx, vy))
            reindex_shapes(space, handle)  # its copies answer the queries where it is now
            samples.append((x, y, vx, vy, -1))
            fastest = max(fastest, math.hypot(vx, vy))
        self._motion.obstacle_samples = samples
        self._fastest = fastest  # units/s: the fastest obstacle this frame
        self.dt = dt
        self._time += dt
        stepper.steps += 1
        self._measure(previous)

    def _measure(self, previous: list[Vec]) -> None:
        """This frame's depths, overlaps, contacts begun and tunnelling."""
        poses = self._stepper.poses
        labels = self.shape_labels
        deepest, deepest_label = 0.0, ""
        for i, ((position, _), radius) in enumerate(zip(poses, self._radii, strict=True)):
            depth, touching = 0.0, set()
            near = self._queries.nearest_distance(position, radius, SOLID_STRUCT)
            # Only a follower that touches something needs pymunk's answer (the shape).
            info = (
                None
                if near is None
                else self.space.point_query_nearest(position, radius, SOLID_FILTER)
            )
            if info is not None and info.shape is not None:
                depth = max(0.0, radius - info.distance)
                kind = "obstacle" if info.shape.filter.categories & CAT_OBSTACLE else "wall"
                if info.distance < radius:
                    touching.add(kind)
                if depth > deepest:
                    deepest, deepest_label = depth, labels.get(info.shape, kind)
            if math.dist(position, self.player_position) < radius + self._player_radius:
                touching.add("player")
            for kind in touching - self._touching[i]:
                self._begun[kind] += 1
            self._touching[i] = touching
            self._penetrations[i] = depth
            self._tunnelled_each[i] = self._tunnelled([previous[i], position])
        self._penetration, self._penetration_label = deepest, deepest_label
        overlap = 0.0
        for i in range(len(poses)):
            for j in range(i + 1, len(poses)):
                gap = math.dist(poses[i][0], poses[j][0]) - self._radii[i] - self._radii[j]
                overlap = max(overlap, -gap)
        self._overlap = overlap

    def slide(self, i: int, velocity: Vec, dt: float) -> Vec:
        """`velocity` for follower i made safe against the nearest wall or obstacle:
        its part towards the surface, relative to the surface's own motion (a moving
        obstacle's velocity), cut to what just closes the gap over the next `dt` s, and
        a follower an obstacle comes at is sent away from it at least as fast (within
        its max_speed). The other physics may let bodies overlap by its collision slop
        (pymunk's default is 0.1 units) before it pushes them apart, and a velocity
        given now moves the body only in the step after the next (pymunk integrates
        positions with the velocity the last step left, then runs the velocity update):
        so the gap is measured where the next step leaves the two."""
        (x, y), (vx, vy) = self._stepper.poses[i]
        radius = self._radii[i]
        px, py, pvx, pvy, _ = self._motion.player_sample
        reach = (math.hypot(*velocity) + max(self._fastest, math.hypot(pvx, pvy))) * dt
        x, y = x + vx * dt, y + vy * dt  # where the next step leaves it, whatever we ask
        out = velocity
        info = self.space.point_query_nearest((x, y), radius + reach, SOLID_FILTER)
        if info is not None and info.shape is not None and info.shape.body is not None:
            ux, uy = info.shape.body.velocity  # the surface's own velocity (0 for a wall)
            if ux or uy:  # where the next step leaves the obstacle, too
                query = (x - ux * dt, y - uy * dt)
                info = self.space.point_query_nearest(query, radius + reach, SOLID_FILTER)
            if info is not None and info.shape is not None:
                gap = info.distance - radius
                out = _kept_apart(out, info.gradient, (ux, uy), gap, dt)
        # The player (the target) is a body the follower never pushes into, either.
        dx, dy = x - (px + pvx * dt), y - (py + pvy * dt)
        d = math.hypot(dx, dy)
        gap = d - radius - self._player_radius
        if d > 1e-12 and gap < reach:
            out = _kept_apart(out, (dx / d, dy / d), (pvx, pvy), gap, dt)
        speed, limit = math.hypot(*out), self.max_speeds[i]
        return out if speed <= limit else (out[0] * limit / speed, out[1] * limit / speed)

    # ------------------------------------------------------------------ reading

    @property
    def t(self) -> float:
        """Time, s: the frames' dt added up (a game's frames need not be equal)."""
        return self._time

    @property
    def step_tunnelled(self) -> bool:
        """Some follower's centre crossed a wall between the last two frames."""
        return any(self._tunnelled_each)

    @property
    def step_tunnelled_each(self) -> list[bool]:
        """`step_tunnelled` per follower."""
        return self._tunnelled_each

    @property
    def step_penetration(self) -> float:
        """Units: the deepest any follower is in a wall or obstacle this frame."""
        return self._penetration

    @property
    def step_penetration_label(self) -> str:
        """What this frame's deepest contact is with (`walls[2]`, `obstacles[0]`, ...)."""
        return self._penetration_label

    @property
    def step_penetrations(self) -> list[float]:
        """Units: each follower's depth in a wall or obstacle this frame."""
        return self._penetrations

    @property
    def step_follower_overlap(self) -> float:
        """Units: the deepest overlap between squad mates this frame."""
        return self._overlap

    @property
    def obstacle_contacts(self) -> int:
        """Contacts of followers with moving obstacles begun so far."""
        return self._begun["obstacle"]

    @property
    def wall_contacts(self) -> int:
        """Contacts of followers with walls begun so far."""
        return self._begun["wall"]

    @property
    def player_contacts(self) -> int:
        """Contacts of followers with the target's body begun so far."""
        return self._begun["player"]


def _kept_apart(velocity: Vec, normal: Vec, surface_velocity: Vec, gap: float, dt: float) -> Vec:
    """`velocity` with its part towards a surface (`normal` points from it to the
    follower; the surface moves at `surface_velocity`) cut to what closes `gap`, less
    SLIDE_MARGIN, in `dt` s: pushed away when the surface comes faster than that."""
    nx, ny = normal
    ux, uy = surface_velocity
    into = (velocity[0] - ux) * nx + (velocity[1] - uy) * ny  # units/s, < 0: closing
    allowed = -max(0.0, gap - SLIDE_MARGIN) / dt
    if into >= allowed:
        return velocity
    cut = allowed - into
    return (velocity[0] + cut * nx, velocity[1] + cut * ny)
