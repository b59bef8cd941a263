"""Two companions follow you through a door you can shut: `pathfollow.Squad` in pygame-ce.

The game owns its pymunk space and steps it; once a frame, before its `space.step`,
`squad.update(dt)` reads the space and sets the companions' velocities. The level is in
pixels (40 x 30 tiles of 24 px): `Squad` picks its own scale from the companions' size.

Keys: arrows or WASD walk, space shuts or opens the door, Esc quits. The companions are
drawn green when they have arrived, yellow on their way, red when stalled (waiting for
the door), with the path each one plans as a thin line.

Run it: `python examples/pygame_companions.py`. A test drives `Game.update` directly.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable

import pygame
import pymunk

import pathfollow

TILE = 24  # px
COLS, ROWS = 40, 30
WIDTH, HEIGHT = COLS * TILE, ROWS * TILE
FPS = 60
DT = 1.0 / FPS  # a fixed frame
WALL_RADIUS = 6  # px: walls are segments this thick either side of their line
DOOR_X, DOOR_TOP, DOOR_BOTTOM = 20 * TILE, 13 * TILE, 17 * TILE  # the doorway, px
PLAYER_RADIUS, PLAYER_SPEED = 12, 200.0  # px, px/s
COMPANION_RADIUS, COMPANION_SPEED = 10, 180.0
FOLLOW_DISTANCE = 2.5 * TILE  # px, centre to centre

# Walls, in tiles: the outer walls, the wall between the rooms (the doorway left open
# from DOOR_TOP to DOOR_BOTTOM) and a crate in each room.
WALLS = [
    ((0, 0), (COLS, 0)),
    ((COLS, 0), (COLS, ROWS)),
    ((COLS, ROWS), (0, ROWS)),
    ((0, ROWS), (0, 0)),
    ((20, 0), (20, 13)),
    ((20, 17), (20, ROWS)),
]
CRATES = [(10, 20, 3, 3), (28, 8, 4, 2)]  # x, y, width, height, tiles
START = {"player": (8, 15), "companions": [(4, 11), (4, 19)]}  # tiles

MOVES = {
    pygame.K_LEFT: (-1, 0),
    pygame.K_a: (-1, 0),
    pygame.K_RIGHT: (1, 0),
    pygame.K_d: (1, 0),
    pygame.K_UP: (0, -1),
    pygame.K_w: (0, -1),
    pygame.K_DOWN: (0, 1),
    pygame.K_s: (0, 1),
}
DOOR_KEY = pygame.K_SPACE
COLOURS = {
    "floor": (30, 32, 40),
    "wall": (150, 150, 165),
    "door": (170, 110, 50),
    "player": (80, 160, 255),
    "arrived": (90, 220, 110),
    "following": (240, 210, 70),
    "stalled": (240, 80, 70),
    "path": (200, 200, 200),
}


def px(x: float, y: float) -> tuple[float, float]:
    """Tiles to pixels."""
    return (x * TILE, y * TILE)


def box(body: pymunk.Body, x0: float, y0: float, x1: float, y1: float) -> pymunk.Poly:
    """A rectangle from (x0, y0) to (x1, y1), px."""
    return pymunk.Poly(body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


def disc(space: pymunk.Space, at: tuple[float, float], radius: float) -> pymunk.Body:
    """A dynamic disc that does not spin (a top-down game has no gravity)."""
    body = pymunk.Body(1.0, math.inf)
    body.position = at
    space.add(body, pymunk.Circle(body, radius))
    return body


class Game:
    """The level, the player, the companions and the door; `update` runs one frame."""

    def __init__(self) -> None:
        self.space = space = pymunk.Space()
        static = space.static_body
        for a, b in WALLS:
            space.add(pymunk.Segment(static, px(*a), px(*b), WALL_RADIUS))
        for x, y, w, h in CRATES:
            space.add(box(static, *px(x, y), *px(x + w, y + h)))
        x0, x1 = DOOR_X - WALL_RADIUS, DOOR_X + WALL_RADIUS
        self.door = box(static, x0, DOOR_TOP, x1, DOOR_BOTTOM)  # open: not in the space yet
        self.player = disc(space, px(*START["player"]), PLAYER_RADIUS)
        self.player.velocity_func = self.walk
        self.walking = (0.0, 0.0)  # px/s, from the keys
        self.companions = [disc(space, px(*at), COMPANION_RADIUS) for at in START["companions"]]
        self.squad = pathfollow.Squad(
            space,
            self.companions,
            target=self.player,
            follow_distance=FOLLOW_DISTANCE,
            max_speed=COMPANION_SPEED,
        )
        self.frame = 0

    def walk(self, body: pymunk.Body, gravity: object, damping: float, dt: float) -> None:
        """The player's velocity update (pymunk's `Body.velocity_func`): the keys'
        velocity, given after collision detection so that contacts still stop the
        player at a wall. (Set `body.velocity` between steps instead and the player
        sinks into what it walks against.) Squad drives the companions the same way."""
        body.velocity = self.walking

    @property
    def door_shut(self) -> bool:
        return self.door in self.space.shapes

    def toggle_door(self) -> bool:
        """Open the door, or shut it unless someone stands in the doorway. The door is
        a static shape: added to or taken out of the space, then the squad is told."""
        if self.door_shut:
            self.space.remove(self.door)
        elif any(
            hit.shape.body != self.space.static_body for hit in self.space.shape_query(self.door)
        ):
            return False  # someone is in the doorway: a door never shuts on anyone
        else:
            self.space.add(self.door)
        self.squad.level_changed()
        return True

    def update(self, held: Collection[int] = (), pressed: Collection[int] = ()) -> None:
        """One frame: `held` are the keys held down, `pressed` those pressed this frame."""
        if DOOR_KEY in pressed:
            self.toggle_door()
        dx = sum(MOVES[k][0] for k in held if k in MOVES)
        dy = sum(MOVES[k][1] for k in held if k in MOVES)
        norm = math.hypot(dx, dy)
        self.walking = (
            (0.0, 0.0) if norm == 0 else (PLAYER_SPEED * dx / norm, PLAYER_SPEED * dy / norm)
        )
        self.squad.update(DT)  # pathfollow decides first ...
        self.space.step(DT)  # ... then the game's physics moves everyone
        self.frame += 1

    def draw(self, screen: pygame.Surface) -> None:
        screen.fill(COLOURS["floor"])
        for shape in self.space.shapes:
            if isinstance(shape, pymunk.Segment):
                pygame.draw.line(screen, COLOURS["wall"], shape.a, shape.b, 2 * WALL_RADIUS)
                for end in (shape.a, shape.b):
                    pygame.draw.circle(screen, COLOURS["wall"], end, WALL_RADIUS)
            elif isinstance(shape, pymunk.Poly) and shape is not self.door:
                pygame.draw.polygon(screen, COLOURS["wall"], shape.get_vertices())
        door = self.door.get_vertices()
        pygame.draw.polygon(screen, COLOURS["door"], door, 0 if self.door_shut else 2)
        pygame.draw.circle(screen, COLOURS["player"], self.player.position, PLAYER_RADIUS)
        for follower in self.squad.followers:
            if len(follower.path) > 1:
                pygame.draw.lines(screen, COLOURS["path"], False, follower.path, 1)
            state = (
                "arrived" if follower.arrived else "stalled" if follower.stalled else "following"
            )
            pygame.draw.circle(screen, COLOURS[state], follower.body.position, COMPANION_RADIUS)


def main(
    frames: int | None = None,
    keys: Iterable[tuple[Collection[int], Collection[int]]] | None = None,
    draw: bool = True,
) -> Game:
    """Play: until the window is closed, or for `frames` frames. `keys`, when given,
    scripts the keys (one `(held, pressed)` pair a frame, on top of the keyboard's) and
    the run ends when it does; scripted runs go as fast as they can."""
    pygame.display.init()  # the window and the keyboard (this game has no sound)
    screen = pygame.display.set_mode((WIDTH, HEIGHT)) if draw else None
    pygame.display.set_caption("pathfollow companions: arrows/WASD walk, space: door")
    clock = pygame.time.Clock()
    script = iter(keys) if keys is not None else None
    game = Game()
    while frames is None or game.frame < frames:
        events = pygame.event.get()
        if any(e.type == pygame.QUIT or getattr(e, "key", None) == pygame.K_ESCAPE for e in events):
            break
        pressed = {e.key for e in events if e.type == pygame.KEYDOWN}
        down = pygame.key.get_pressed()
        held = {k for k in MOVES if down[k]}
        if script is not None:
            scripted = next(script, None)
            if scripted is None:
                break
            held |= set(scripted[0])
            pressed |= set(scripted[1])
        game.update(held, pressed)
        if screen is not None:
            game.draw(screen)
            pygame.display.flip()
        if script is None:
            clock.tick(FPS)
    pygame.quit()
    return game


if __name__ == "__main__":
    main()
