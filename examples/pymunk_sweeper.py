"""Two companions in a plain pymunk space, with a gap in a wall and a bar sweeping a room.

The game owns the space and steps it; pathfollow only reads it and sets the
companions' velocities. Run it: `python examples/pymunk_sweeper.py` prints, every
second of game time, where the companions are and what they are doing.
"""

from __future__ import annotations

import math
import sys

import pymunk

import pathfollow

WIDTH, HEIGHT = 40.0, 30.0  # metres
FPS = 60
DT = 1.0 / FPS
BAR_LOW, BAR_HIGH, BAR_SPEED = 8.0, 22.0, 4.0  # m, m, m/s: the bar's centre bounces between


def build_level() -> tuple[pymunk.Space, pymunk.Body, list[pymunk.Body], pymunk.Body]:
    """A room with a dividing wall, a gap in it, and a bar sweeping across the far room."""
    space = pymunk.Space()
    walls = [
        ((0, 0), (WIDTH, 0)),
        ((WIDTH, 0), (WIDTH, HEIGHT)),
        ((WIDTH, HEIGHT), (0, HEIGHT)),
        ((0, HEIGHT), (0, 0)),
        ((20, 0), (20, 12)),  # the dividing wall, with a gap from y = 12 to 18
        ((20, 18), (20, HEIGHT)),
    ]
    for a, b in walls:
        space.add(pymunk.Segment(space.static_body, a, b, 0.25))
    player = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    player.position = (8, 15)
    space.add(player, pymunk.Circle(player, 0.5))
    companions = []
    for x, y in [(4, 6), (4, 24)]:
        body = pymunk.Body(1.0, math.inf)
        body.position = (x, y)
        space.add(body, pymunk.Circle(body, 0.5))
        companions.append(body)
    bar = pymunk.Body(body_type=pymunk.Body.KINEMATIC)  # 1 m wide, 8 m long
    bar.position = (30, 15)
    bar.velocity = (0, BAR_SPEED)
    space.add(bar, pymunk.Poly.create_box(bar, (1.0, 8.0)))
    return space, player, companions, bar


class Sweeper:
    """The level, the squad and the game's own logic; `update` runs one frame."""

    def __init__(self) -> None:
        self.space, self.player, self.companions, self.bar = build_level()
        self.squad = pathfollow.Squad(
            self.space, self.companions, target=self.player, follow_distance=2.5
        )
        self.t = 0.0

    def update(self) -> None:
        # The game's own logic: the player walks through the gap to the far side of
        # the bar's sweep; the bar turns back at BAR_LOW and BAR_HIGH.
        goal = (34.0, 15.0) if self.t > 2.0 else (8.0, 15.0)
        dx, dy = goal[0] - self.player.position.x, goal[1] - self.player.position.y
        d = math.hypot(dx, dy)
        self.player.velocity = (3 * dx / d, 3 * dy / d) if d > 0.1 else (0, 0)
        y = self.bar.position.y
        if y >= BAR_HIGH or y <= BAR_LOW:
            self.bar.velocity = (0, BAR_SPEED if y <= BAR_LOW else -BAR_SPEED)
        self.squad.update(DT)  # pathfollow decides, before the game's physics
        self.space.step(DT)
        self.t += DT


def main(seconds: float = 20.0, verbose: bool = True) -> Sweeper:
    game = Sweeper()
    for frame in range(round(seconds * FPS)):
        game.update()
        if verbose and frame % FPS == 0:
            states = ", ".join(repr(f) for f in game.squad.followers)
            print(f"t = {game.t:4.1f} s: {states}")
    return game


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 20.0)
