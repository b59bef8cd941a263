"""The game examples, played headless from a script: examples/pygame_companions.py (a
pygame-ce game in pixels, with a door the player shuts in the companions' faces) and
examples/pymunk_sweeper.py (plain pymunk in metres, with a bar sweeping a room).

Each run is audited from the game's own space, independently of pathfollow's numbers:
the depth of each companion's circle in the walls, the door and the bar
(`Space.shape_query`, pymunk's own contact depths), its gap to the player's body, and,
frame by frame, whether its centre crossed the shut door.
"""

from __future__ import annotations

import importlib.util
import itertools
import math
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import pymunk
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
Vec = tuple[float, float]


def load(name: str) -> ModuleType:
    """An example as a module (examples/ is no package)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def depth(space: pymunk.Space, body: pymunk.Body, into: Any) -> float:
    """How deep the body's shapes are in the shapes `into` accepts (0 when apart)."""
    deepest = 0.0
    for shape in body.shapes:
        for hit in space.shape_query(shape):
            if into(hit.shape):
                for point in hit.contact_point_set.points:
                    deepest = max(deepest, -point.distance)
    return deepest


def gap(a: pymunk.Body, ra: float, b: pymunk.Body, rb: float) -> float:
    """The gap between two discs (negative: they overlap by that much)."""
    return math.dist(a.position, b.position) - ra - rb


def crosses(p0: Vec, p1: Vec, a: Vec, b: Vec) -> bool:
    """The segment p0-p1 crosses or touches the segment a-b."""

    def side(o: Vec, p: Vec, q: Vec) -> float:
        return (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])

    d1, d2 = side(a, b, p0), side(a, b, p1)
    d3, d4 = side(p0, p1, a), side(p0, p1, b)
    return d1 * d2 <= 0 and d3 * d4 <= 0 and (d1, d2) != (0, 0)


def test_crossing_test_itself() -> None:
    door = ((10.0, 0.0), (10.0, 4.0))
    assert crosses((9.0, 2.0), (11.0, 2.0), *door)
    assert crosses((9.0, 4.0), (11.0, 4.0), *door)  # through its end
    assert not crosses((9.0, 5.0), (11.0, 5.0), *door)  # past its end
    assert not crosses((8.0, 2.0), (9.9, 2.0), *door)  # short of it
    assert not crosses((9.0, 1.0), (9.0, 3.0), *door)  # alongside


# ---------------------------------------------------------------------- pygame_companions


@dataclass
class Run:
    """One scripted play of the companions game, frame by frame (after each update)."""

    positions: list[list[Vec]] = field(default_factory=list)  # per frame, per companion
    shut: list[bool] = field(default_factory=list)  # the door during the frame's physics
    wall_depth: list[float] = field(default_factory=list)  # px: the deepest in a static shape
    door_depth: list[float] = field(default_factory=list)  # px: the deepest in the door
    player_gap: list[float] = field(default_factory=list)  # px: the least gap to the player
    distance: list[list[float]] = field(default_factory=list)  # px: centre to the player's
    arrived: list[list[bool]] = field(default_factory=list)
    stalled: list[list[bool]] = field(default_factory=list)
    rests: dict[str, range] = field(default_factory=dict)  # frames the player stood still
    shut_frame: int = -1
    open_frame: int = -1
    shut_toward: list[float] = field(default_factory=list)  # px/s toward the door, at shutting
    max_penetration: float = math.nan  # pathfollow's own measure, its units
    scale: float = math.nan
    collision_slop: float = math.nan


def companions_script(game: Any, run: Run) -> Iterator[tuple[set[int], set[int]]]:
    """The keys, frame by frame, reading the game between frames (the same every run)."""
    import pygame

    g = load("pygame_companions")
    right, left, down_right = {pygame.K_RIGHT}, {pygame.K_a}, {pygame.K_DOWN, pygame.K_d}

    def rest(name: str, frames: int) -> Iterator[tuple[set[int], set[int]]]:
        start = game.frame
        for _ in range(frames):
            yield set(), set()
        run.rests[name] = range(start, game.frame)

    yield from rest("start", 90)  # the companions gather round the player
    # Through the doorway; the door is shut the moment the player is clear of it,
    # with the companions still in the first room on their way to it.
    clear = g.DOOR_X + g.WALL_RADIUS + g.PLAYER_RADIUS + 1
    while game.player.position.x <= clear:
        yield right, set()
    run.shut_frame = game.frame
    run.shut_toward = [c.velocity.x for c in game.companions]
    yield right, {g.DOOR_KEY}
    while game.player.position.x < 28 * g.TILE:
        yield right, set()
    yield from rest("door shut", 240)  # they wait behind it
    run.open_frame = game.frame
    yield set(), {g.DOOR_KEY}
    yield from rest("door open", 180)  # through the door, and round the player again
    for _ in range(60):  # on into the open floor of the second room
        yield down_right, set()
    yield from rest("open floor", 150)
    for _ in range(60):  # back into them: they give way
        yield left, set()
    yield from rest("walked back", 150)


def play_companions() -> tuple[Run, Any]:
    g = load("pygame_companions")
    game = g.Game()
    space, door = game.space, game.door
    run = Run(scale=game.squad.scale, collision_slop=space.collision_slop)
    for held, pressed in companions_script(game, run):
        game.update(held, pressed)
        run.shut.append(game.door_shut)
        run.positions.append([tuple(c.position) for c in game.companions])
        run.wall_depth.append(
            max(depth(space, c, lambda s: s.body is space.static_body) for c in game.companions)
        )
        run.door_depth.append(max(depth(space, c, lambda s: s is door) for c in game.companions))
        run.player_gap.append(
            min(gap(c, g.COMPANION_RADIUS, game.player, g.PLAYER_RADIUS) for c in game.companions)
        )
        run.distance.append([f.distance_to_target for f in game.squad.followers])
        run.arrived.append([f.arrived for f in game.squad.followers])
        run.stalled.append([f.stalled for f in game.squad.followers])
    run.max_penetration = game.squad.episode.recorder.max_penetration
    return run, game


@pytest.fixture(scope="module")
def companions() -> tuple[Run, Any]:
    return play_companions()


def test_companions_game_scales_itself_to_pixels(companions: tuple[Run, Any]) -> None:
    run, game = companions
    g = load("pygame_companions")
    assert run.scale == pytest.approx(0.5 / g.COMPANION_RADIUS)  # a radius reads as 0.5 units
    assert game.squad.followers[0].settings.follow_distance == g.FOLLOW_DISTANCE  # px


def test_companions_arrive_and_keep_their_band(companions: tuple[Run, Any]) -> None:
    run, game = companions
    g = load("pygame_companions")
    # The companions' follow band in pixels: the follow distance plus or minus 1 unit
    # (its near edge at least the radii added plus 0.25 units: docs/format.md).
    bands = [c.band for c in game.squad.episode.companions]
    near = max(b.near for b in bands) / run.scale  # px
    far = min(b.far for b in bands) / run.scale  # px
    assert near < g.FOLLOW_DISTANCE < far
    assert len(run.rests) == 5
    for name, rest in run.rests.items():
        if name == "door shut":
            continue  # test_companions_never_pass_the_shut_door
        # they arrive within 3 s of the player stopping, and hold from then on
        settled = [i for i in rest if all(run.arrived[i])]
        assert settled and settled[0] - rest.start <= 3 * g.FPS, (name, settled[:1])
        first = settled[0] + g.FPS // 2  # half a second to brake and settle
        for i in range(first, rest.stop):
            assert all(run.arrived[i]), (name, i)
            for d in run.distance[i]:
                assert near <= d <= far, (name, i, d)
    assert all(f.arrived for f in game.squad.followers)


def test_companions_never_sink_into_walls(companions: tuple[Run, Any]) -> None:
    run, _ = companions
    g = load("pygame_companions")
    # One physics step a frame: a body meets a wall at most the way it moves in a step
    # deep before the solver has a contact to push back on, and is then pushed out.
    first_contact = g.COMPANION_SPEED * g.DT  # px
    assert max(run.wall_depth) < first_contact
    # Pressed against the shut door they stay at pymunk's slop, not in it.
    assert max(run.wall_depth[run.shut_frame + g.FPS : run.open_frame]) <= 2 * run.collision_slop
    # pathfollow's own measure, in its units, agrees, and is within the bound its own
    # headless squads are held to (tests/test_squad.py: 0.1 units)
    assert run.max_penetration / run.scale == pytest.approx(max(run.wall_depth), abs=0.05)
    assert run.max_penetration <= 0.1


def test_companions_never_overlap_the_player(companions: tuple[Run, Any]) -> None:
    run, _ = companions
    g = load("pygame_companions")
    assert min(run.player_gap) >= -run.collision_slop
    # the player did walk back into them, well inside their follow distance
    back = range(run.rests["open floor"].stop, run.rests["walked back"].start)
    radii = g.COMPANION_RADIUS + g.PLAYER_RADIUS
    assert min(run.player_gap[i] for i in back) < g.FOLLOW_DISTANCE - radii - g.TILE / 2


def test_companions_never_pass_the_shut_door(companions: tuple[Run, Any]) -> None:
    run, game = companions
    g = load("pygame_companions")
    door = ((g.DOOR_X, g.DOOR_TOP), (g.DOOR_X, g.DOOR_BOTTOM))
    # The door was shut while they were on their way to it, in the first room.
    assert run.shut[run.shut_frame] and not run.shut[run.shut_frame - 1]
    assert all(x < g.DOOR_X - 1.5 * g.TILE for x, _ in run.positions[run.shut_frame - 1])
    assert all(v > 0.5 * g.COMPANION_SPEED for v in run.shut_toward)
    shut = [i for i, s in enumerate(run.shut) if s]
    assert shut == list(range(run.shut_frame, run.open_frame))
    for i in shut:
        for c, (p0, p1) in enumerate(zip(run.positions[i - 1], run.positions[i], strict=True)):
            assert not crosses(p0, p1, *door), (i, c, p0, p1)
            assert p1[0] < g.DOOR_X, (i, c, p1)  # the door is the only way through
    # They wait at the door (stalled, standing), and do not sink into it.
    assert all(run.stalled[run.open_frame - 1])
    wait = range(run.open_frame - g.FPS, run.open_frame)
    for c in range(2):
        moved = math.dist(run.positions[wait.start][c], run.positions[wait.stop - 1][c])
        assert moved < 1.0, (c, moved)
    assert max(run.door_depth) < g.COMPANION_SPEED * g.DT
    # Once it opens they come through.
    assert all(x > g.DOOR_X for x, _ in run.positions[-1])
    assert all(f.arrived for f in game.squad.followers)


def test_companions_game_is_deterministic(companions: tuple[Run, Any]) -> None:
    run, _ = companions
    again, _ = play_companions()
    assert again.positions == run.positions  # bit for bit
    assert again.shut == run.shut


def test_companions_game_draws_headless() -> None:
    """The window loop under SDL's dummy driver, the keys scripted: it draws the door
    shut once space is pressed."""
    import pygame

    g = load("pygame_companions")
    keys = [(set(), set())] * 3 + [(set(), {pygame.K_SPACE})] + [({pygame.K_d}, set())] * 3
    game = g.main(keys=keys)
    assert game.frame == len(keys)
    assert game.door_shut
    surface = pygame.Surface((g.WIDTH, g.HEIGHT))
    game.draw(surface)
    middle = (g.DOOR_X, (g.DOOR_TOP + g.DOOR_BOTTOM) // 2)
    assert tuple(surface.get_at(middle))[:3] == g.COLOURS["door"]
    assert (
        tuple(surface.get_at((int(game.player.position.x), int(game.player.position.y))))[:3]
        == (g.COLOURS["player"])
    )


# ---------------------------------------------------------------------- pymunk_sweeper


def test_sweeper_companions_arrive_without_sinking() -> None:
    m = load("pymunk_sweeper")
    game = m.Sweeper()
    space, bar = game.space, game.bar
    walls, moving, heights, gaps = [], [], [], []
    for _ in range(15 * m.FPS):
        game.update()
        heights.append(bar.position.y)
        gaps.append(min(gap(c, 0.5, game.player, 0.5) for c in game.companions))
        walls.append(
            max(depth(space, c, lambda s: s.body is space.static_body) for c in game.companions)
        )
        moving.append(max(depth(space, c, lambda s: s.body is bar) for c in game.companions))
    # the bar bounces inside the room, turning at its two heights
    half = 4.0  # m: half the bar's length
    assert min(heights) == pytest.approx(m.BAR_LOW, abs=m.BAR_SPEED * m.DT)
    assert max(heights) == pytest.approx(m.BAR_HIGH, abs=m.BAR_SPEED * m.DT)
    assert min(heights) - half > 0 and max(heights) + half < m.HEIGHT
    steps = [b - a for a, b in itertools.pairwise(heights)]
    turns = sum(1 for a, b in itertools.pairwise(steps) if a * b < 0)
    assert turns >= 4
    # the companions crossed the bar's sweep and arrived beside the player
    assert all(c.position.x > 30.5 for c in game.companions)
    assert all(f.arrived for f in game.squad.followers)
    for f in game.squad.followers:
        assert abs(f.distance_to_target - 2.5) <= 0.5
    assert max(walls) < 0.05 and max(moving) < 0.05  # m; a companion's radius is 0.5
    assert game.squad.episode.recorder.max_penetration < 0.05
    assert min(gaps) >= -space.collision_slop  # nor into the player
