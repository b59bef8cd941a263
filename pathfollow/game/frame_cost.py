"""What `Squad` costs in a game's frame, and what one door change costs (`pathfollow
bench game`).

The game: a 40 x 30 level (outer walls, a dividing wall with two doorways, one of them
with a door, two pillars), a bar sweeping up and down one room, a player walking a loop
through both rooms, and 1, 3 or 10 `pf` companions, at 60 frames a second. Each frame
is the game's own: its logic, `squad.update(dt)`, then one `space.step(dt)`. The
update and the step are timed separately (`time.perf_counter`) after a warm-up, and
each is reported as its median and 95th percentile, the update also as a ratio to the
step of the same frames and as a share of a 60 fps frame (16.7 ms).

A door change is the door's segment added to (or removed from) the space and
`squad.level_changed()`; it is set against setting everything up again for the new
level: a new `Squad` over the same space with pathfollow's caches emptied (the wall
distance field built from scratch). Both are medians over alternate shuts and opens.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass

import pymunk

from pathfollow.game.squad import Squad
from pathfollow.nav import distance_field

FRAME_S = 1.0 / 60.0  # s: the game's frame
WARM_FRAMES = 120  # frames run before timing (numba's kernels load, fields are built)
COMPANIONS = (1, 3, 10)
DOOR = ((20.0, 20.0), (20.0, 26.0))  # the door's segment, in the upper doorway
LOOP = ((8.0, 15.0), (32.0, 8.0), (32.0, 22.0), (8.0, 22.0))  # the player's walk


@dataclass
class Game:
    """The benchmark's game: its space, its player, its bar and its companions."""

    space: pymunk.Space
    player: pymunk.Body
    bar: pymunk.Body
    companions: list[pymunk.Body]
    frame: int = 0

    def logic(self) -> None:
        """The game's own logic for one frame: the player walks its loop at 3 units/s
        and the bar sweeps between y = 4 and y = 12."""
        t = self.frame * FRAME_S
        leg = int(t / 8.0) % len(LOOP)
        gx, gy = LOOP[leg]
        dx, dy = gx - self.player.position.x, gy - self.player.position.y
        d = math.hypot(dx, dy)
        self.player.velocity = (3.0 * dx / d, 3.0 * dy / d) if d > 0.2 else (0.0, 0.0)
        y = self.bar.position.y
        vy = self.bar.velocity.y or 3.0
        if (y > 12.0 and vy > 0) or (y < 4.0 and vy < 0):
            vy = -vy
        self.bar.velocity = (0.0, vy)
        self.frame += 1


def build_game(companions: int) -> Game:
    """The level, the player, the bar and `companions` companion bodies."""
    space = pymunk.Space()
    segments = [
        ((0, 0), (40, 0)),
        ((40, 0), (40, 30)),
        ((40, 30), (0, 30)),
        ((0, 30), (0, 0)),
        ((20, 0), (20, 8)),  # the dividing wall: doorways at y 8-12 and 20-26
        ((20, 12), (20, 20)),
        ((20, 26), (20, 30)),
    ]
    for a, b in segments:
        space.add(pymunk.Segment(space.static_body, a, b, 0.3))
    for cx, cy in [(10, 8), (30, 24)]:
        corners = [(cx - 1, cy - 1), (cx + 1, cy - 1), (cx + 1, cy + 1), (cx - 1, cy + 1)]
        space.add(pymunk.Poly(space.static_body, corners))
    player = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    player.position = LOOP[0]
    space.add(player, pymunk.Circle(player, 0.5))
    bar = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    bar.position = (28.0, 8.0)
    space.add(bar, pymunk.Poly.create_box(bar, (6.0, 0.6)))
    bodies = []
    for k in range(companions):
        body = pymunk.Body(1.0, math.inf)
        body.position = (3.0 + 1.5 * (k % 4), 4.0 + 1.5 * (k // 4))
        space.add(body, pymunk.Circle(body, 0.4))
        bodies.append(body)
    return Game(space, player, bar, bodies)


@dataclass(frozen=True)
class FrameCost:
    """One squad size's figures, µs."""

    companions: int
    update_median: float
    update_p95: float
    step_median: float
    step_p95: float

    @property
    def ratio(self) -> float:
        """Median update over median step of the same frames."""
        return self.update_median / self.step_median

    @property
    def frame_share(self) -> float:
        """Median update as a share of a 60 fps frame."""
        return self.update_median / (FRAME_S * 1e6)


def _p95(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, math.ceil(0.95 * len(ordered)) - 1)]


def frame_cost(companions: int, frames: int, companion: bool = True) -> FrameCost:
    """Time `frames` frames of the game with `companions` companions (`companion`:
    with the companion layer, or following the player's centre)."""
    game = build_game(companions)
    squad = Squad(
        game.space, game.companions, target=game.player, follow_distance=2.5, companion=companion
    )
    clock = time.perf_counter
    updates, steps = [], []
    for k in range(WARM_FRAMES + frames):
        game.logic()
        t0 = clock()
        squad.update(FRAME_S)
        t1 = clock()
        game.space.step(FRAME_S)
        t2 = clock()
        if k >= WARM_FRAMES:
            updates.append((t1 - t0) * 1e6)
            steps.append((t2 - t1) * 1e6)
    return FrameCost(
        companions,
        statistics.median(updates),
        _p95(updates),
        statistics.median(steps),
        _p95(steps),
    )


@dataclass(frozen=True)
class DoorCost:
    """One door change against setting everything up again, ms (medians)."""

    change_ms: float
    rebuild_ms: float
    changes: int


def door_cost(companions: int = 3, changes: int = 10) -> DoorCost:
    """Median cost of a door change (`level_changed`) and of a squad built afresh."""
    game = build_game(companions)
    squad = Squad(game.space, game.companions, target=game.player, follow_distance=2.5)
    for _ in range(WARM_FRAMES):
        game.logic()
        squad.update(FRAME_S)
        game.space.step(FRAME_S)
    door = pymunk.Segment(game.space.static_body, *DOOR, 0.3)
    clock = time.perf_counter
    change, rebuild = [], []
    for k in range(changes):
        if k % 2 == 0:
            game.space.add(door)
        else:
            game.space.remove(door)
        t0 = clock()
        squad.level_changed()
        change.append((clock() - t0) * 1e3)
        distance_field.clear_cache()
        t0 = clock()
        fresh = Squad(game.space, game.companions, target=game.player, follow_distance=2.5)
        rebuild.append((clock() - t0) * 1e3)
        fresh.close()
        for follower in squad.followers:
            squad._take(follower)  # the fresh squad's close() gave the bodies back
        for _ in range(10):
            game.logic()
            squad.update(FRAME_S)
            game.space.step(FRAME_S)
    return DoorCost(statistics.median(change), statistics.median(rebuild), changes)


def game_lines(frames: int = 1200) -> list[str]:
    """The table `pathfollow bench game` prints."""
    lines = [
        "| companions | update median (µs) | update p95 (µs) | space.step median (µs) "
        "| update / step | share of a 60 fps frame |",
        "|---|---|---|---|---|---|",
    ]
    for companion in (True, False):
        for n in COMPANIONS:
            c = frame_cost(n, frames, companion)
            label = f"{n}" if companion else f"{n}, companion=False"
            lines.append(
                f"| {label} | {c.update_median:.0f} | {c.update_p95:.0f} | {c.step_median:.1f} "
                f"| {c.ratio:.0f}x | {100 * c.frame_share:.1f} % |"
            )
    door = door_cost()
    lines += [
        "",
        f"one door change (3 companions, median of {door.changes}): "
        f"level_changed() {door.change_ms:.1f} ms; a new Squad from scratch "
        f"{door.rebuild_ms:.1f} ms ({door.rebuild_ms / door.change_ms:.1f}x)",
    ]
    return lines
