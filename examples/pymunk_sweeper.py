"""Two companions in a plain pymunk space with a sweeping bar and a door.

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


def build_level() -> tuple[pymunk.Space, pymunk.Body, list[pymunk.Body], pymunk.Body]:
    """A room with a dividing wall, a gap in it, and a bar sweeping across the room."""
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
    bar = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    bar.position = (30, 15)
    space.add(bar, pymunk.Poly.create_box(bar, (1.0, 8.0)))
    return space, player, companions, bar


def main(seconds: float = 20.0, verbose: bool = True) -> list[pathfollow.Follower]:
    space, player, companions, bar = build_level()
    squad = pathfollow.Squad(space, companions, target=player, follow_distance=2.5)
    dt = 1.0 / FPS
    for frame in range(round(seconds * FPS)):
        t = frame * dt
        # The game's own logic: the player walks through the gap to the far side,
        # the bar sweeps up and down the far room.
        goal = (34.0, 15.0) if t > 2.0 else (8.0, 15.0)
        dx, dy = goal[0] - player.position.x, goal[1] - player.position.y
        d = math.hypot(dx, dy)
        player.velocity = (3 * dx / d, 3 * dy / d) if d > 0.1 else (0, 0)
        bar.velocity = (0, 4.0 * math.copysign(1, math.sin(t * 0.8)))
        squad.update(dt)  # pathfollow decides, before the game's physics
        space.step(dt)
        if verbose and frame % FPS == 0:
            states = ", ".join(repr(f) for f in squad.followers)
            print(f"t = {t:4.1f} s: {states}")
    return squad.followers


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 20.0)
