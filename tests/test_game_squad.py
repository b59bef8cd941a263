"""`pathfollow.Squad` on a game's own pymunk space: what it reads, what it leaves alone,
the errors it gives, and that it drives followers as a headless run does."""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Callable

import numpy as np
import pymunk
import pytest

import pathfollow
from pathfollow.game.space_level import read_space
from pathfollow.nav.navfield import NavigationField

DT = 1.0 / 60.0


def room(door: bool = False) -> tuple[pymunk.Space, pymunk.Body, list[pymunk.Body]]:
    """A 40 x 30 room split by a wall with a gap (y 12 to 18), the player on the left,
    two companions: the game's space, as a game would build it."""
    space = pymunk.Space()
    for a, b in [
        ((0, 0), (40, 0)),
        ((40, 0), (40, 30)),
        ((40, 30), (0, 30)),
        ((0, 30), (0, 0)),
        ((20, 0), (20, 12)),
        ((20, 18), (20, 30)),
    ]:
        space.add(pymunk.Segment(space.static_body, a, b, 0.25))
    player = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    player.position = (30, 15)
    space.add(player, pymunk.Circle(player, 0.5))
    companions = []
    for x, y in [(5, 6), (5, 24)]:
        body = pymunk.Body(1.0, math.inf)
        body.position = (x, y)
        space.add(body, pymunk.Circle(body, 0.5))
        companions.append(body)
    return space, player, companions


def play(
    space: pymunk.Space,
    squad: pathfollow.Squad,
    frames: int,
    each: Callable[[int], None] | None = None,
) -> list[list[tuple[float, float]]]:
    """Run the game loop; each frame's companion centres."""
    centres = []
    for frame in range(frames):
        if each is not None:
            each(frame)
        squad.update(DT)
        space.step(DT)
        centres.append([tuple(f.body.position) for f in squad.followers])
    return centres


def depth_in_walls(space: pymunk.Space, body: pymunk.Body) -> float:
    """How deep the body's circle is in any static shape, measured in the game's space."""
    shape = next(iter(body.shapes))
    deepest = 0.0
    for info in space.shape_query(shape):
        if info.shape.body.body_type == pymunk.Body.STATIC:
            for point in info.contact_point_set.points:
                deepest = max(deepest, -point.distance)
    return deepest


def test_companions_reach_the_player_through_the_gap_and_never_sink() -> None:
    space, player, companions = room()
    squad = pathfollow.Squad(space, companions, target=player, follow_distance=2.5)
    deepest = 0.0

    def watch(frame: int) -> None:
        nonlocal deepest
        deepest = max(deepest, *(depth_in_walls(space, b) for b in companions))

    play(space, squad, 8 * 60, watch)
    for f in squad.followers:
        assert f.arrived and not f.stalled
        assert abs(f.distance_to_target - 2.5) < 1.0
    assert deepest < 0.01  # units, measured in the game's own space (its slop is 0.1)
    assert squad.episode.recorder.max_penetration < 0.01
    assert not squad.episode.recorder.tunnel_steps


def test_the_game_space_is_never_stepped_added_to_or_removed_from() -> None:
    space, player, companions = room()
    bodies, shapes = set(space.bodies), set(space.shapes)
    positions = [tuple(b.position) for b in space.bodies]
    squad = pathfollow.Squad(space, companions, target=player)
    squad.update(DT)
    assert set(space.bodies) == bodies and set(space.shapes) == shapes
    assert [tuple(b.position) for b in space.bodies] == positions  # update steps nothing
    squad.close()
    assert all(b.velocity_func == pymunk.Body.update_velocity for b in companions)


def test_same_frames_same_velocities_and_drive_false_only_reports() -> None:
    runs = []
    for drive in (True, True, False):
        space, player, companions = room()
        squad = pathfollow.Squad(space, companions, target=player, seed=3, drive=drive)
        velocities = []
        for _ in range(90):
            squad.update(DT)
            velocities.append([f.desired_velocity for f in squad.followers])
            if not drive:  # the game moves its own bodies: here, as the squad would
                for f in squad.followers:
                    f.body.velocity = f.desired_velocity
            space.step(DT)
        runs.append(velocities)
        if not drive:
            assert all(b.velocity_func == pymunk.Body.update_velocity for b in companions)
    assert runs[0] == runs[1]  # bit-identical
    assert runs[2][0] == runs[0][0]  # the same first decision either way
    assert any(v != (0.0, 0.0) for frame in runs[0] for v in frame)


def test_the_same_controllers_decide_as_in_a_headless_episode() -> None:
    space, player, companions = room()
    squad = pathfollow.Squad(space, companions, target=player, controller=["pf", "astar"])
    assert [c.name for c in squad.episode.controllers] == ["pf", "astar"]
    assert isinstance(squad.episode, pathfollow.Episode)


def test_a_callable_target_and_a_point_target_are_followed() -> None:
    space, _, companions = room()
    spot = [8.0, 15.0]
    squad = pathfollow.Squad(space, companions[:1], target=lambda: tuple(spot), mode="reach")
    play(space, squad, 3 * 60)
    assert squad.followers[0].arrived
    spot[:] = [34.0, 15.0]  # the spot moves across the wall: the follower goes round
    play(space, squad, 10 * 60)
    assert squad.followers[0].arrived
    squad.target = (8.0, 24.0)
    play(space, squad, 6 * 60)
    assert squad.followers[0].arrived and squad.followers[0].distance_to_target < 2.0


def test_a_door_shut_on_the_way_is_never_crossed_and_costs_a_patch() -> None:
    space, player, companions = room()
    squad = pathfollow.Squad(space, companions, target=player, follow_distance=2.5)
    door = pymunk.Segment(space.static_body, (20, 12), (20, 18), 0.25)
    play(space, squad, 60)  # on their way to the gap
    before = [tuple(b.position) for b in companions]
    assert all(x < 19 for x, _ in before)
    space.add(door)
    squad.level_changed()
    episode = squad.episode
    centres = play(space, squad, 6 * 60)
    assert squad.episode is episode  # patched, not set up again
    assert all(x < 20 for frame in centres for x, _ in frame)  # never through the door
    assert squad.episode.recorder.max_penetration < 0.05
    pf = squad.episode.controllers[0]
    fresh = NavigationField(squad.level, clearance=0.5, cell=pf.nav.cell)  # type: ignore[attr-defined]
    assert np.array_equal(pf.nav.free, fresh.free)  # type: ignore[attr-defined]
    space.remove(door)
    squad.level_changed()
    play(space, squad, 10 * 60)
    assert all(f.arrived for f in squad.followers)


def test_moving_bodies_are_obstacles_sensors_and_filtered_shapes_are_not() -> None:
    space, player, companions = room()
    crate = pymunk.Body(1.0, 1.0)
    crate.position = (10, 10)
    space.add(crate, pymunk.Poly.create_box(crate, (2, 1)))
    trigger = pymunk.Segment(space.static_body, (10, 0), (10, 30), 0.5)
    trigger.sensor = True
    ghost = pymunk.Segment(space.static_body, (30, 0), (30, 30), 0.5)
    ghost.filter = pymunk.ShapeFilter(categories=0b100)
    space.add(trigger, ghost)
    read = read_space(space, companions, player, 1.0, pymunk.ShapeFilter(mask=0b011))
    assert len(read.level.walls) == 6  # the room's: no sensor, no filtered shape
    assert [m.body for m in read.moving] == [crate]
    assert read.level.obstacles[0].shape.size == (2.0, 1.0)  # type: ignore[union-attr]
    kept_all = read_space(space, companions, player, 1.0)
    assert len(kept_all.level.walls) == 7  # the ghost is a wall without the filter


def test_followers_can_be_added_and_a_removed_body_is_dropped_with_a_warning() -> None:
    space, player, companions = room()
    squad = pathfollow.Squad(space, companions[:1], target=player)
    third = pymunk.Body(1.0, math.inf)
    third.position = (5, 15)
    space.add(third, pymunk.Circle(third, 0.4))
    follower = squad.add(third, max_speed=4.0)
    assert len(squad.followers) == 2 and follower.radius == pytest.approx(0.4)
    play(space, squad, 30)
    space.remove(third, *third.shapes)
    with pytest.warns(RuntimeWarning, match="removed from the space"):
        squad.update(DT)
    assert [f.body for f in squad.followers] == [companions[0]]
    assert third.velocity_func == pymunk.Body.update_velocity  # given back


@pytest.mark.parametrize(
    ("make", "error", "names"),
    [
        (lambda s, p, c: pathfollow.Squad("space", c, p), TypeError, "space"),
        (lambda s, p, c: pathfollow.Squad(s, [], p), ValueError, "bodies"),
        (lambda s, p, c: pathfollow.Squad(s, [p], c[0]), ValueError, "bodies[0]: a kinematic"),
        (lambda s, p, c: pathfollow.Squad(s, [s.static_body], p), ValueError, "static"),
        (lambda s, p, c: pathfollow.Squad(s, [pymunk.Body(1, 1)], p), ValueError, "not in the"),
        (lambda s, p, c: pathfollow.Squad(s, c, "player"), TypeError, "target"),
        (lambda s, p, c: pathfollow.Squad(s, c, (math.nan, 1.0)), ValueError, "target"),
        (lambda s, p, c: pathfollow.Squad(s, c, c[0]), ValueError, "target"),
        (lambda s, p, c: pathfollow.Squad(s, c, p, follow_distance=-1), ValueError, "follow"),
        (lambda s, p, c: pathfollow.Squad(s, c, p, max_speed=[1.0]), ValueError, "max_speed"),
        (lambda s, p, c: pathfollow.Squad(s, c, p, controller="nope"), ValueError, "controller"),
        (lambda s, p, c: pathfollow.Squad(s, c, p, mode="chase"), ValueError, "mode"),
    ],
)
def test_bad_arguments_are_named_and_leave_the_space_as_it_was(
    make: Callable[..., object], error: type[Exception], names: str
) -> None:
    space, player, companions = room()
    funcs = [b.velocity_func for b in companions]
    with pytest.raises(error, match=names.replace("[", r"\[").replace("]", r"\]")):
        make(space, player, companions)
    assert [b.velocity_func for b in companions] == funcs


@pytest.mark.parametrize("dt", [0.0, -DT, math.nan, math.inf])
def test_a_frame_must_last_a_positive_finite_time(dt: float) -> None:
    space, player, companions = room()
    squad = pathfollow.Squad(space, companions, target=player)
    with pytest.raises(ValueError, match="dt"):
        squad.update(dt)


def test_a_game_in_pixels_is_read_at_a_scale_from_the_followers_size() -> None:
    space = pymunk.Space()
    for a, b in [((0, 0), (960, 0)), ((960, 0), (960, 720)), ((0, 720), (0, 0))]:
        space.add(pymunk.Segment(space.static_body, a, b, 6))
    player = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    player.position = (800, 360)
    space.add(player, pymunk.Circle(player, 12))
    body = pymunk.Body(1.0, math.inf)
    body.position = (100, 360)
    space.add(body, pymunk.Circle(body, 12))
    squad = pathfollow.Squad(space, [body], target=player, follow_distance=60)
    assert squad.scale == pytest.approx(0.5 / 12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        play(space, squad, 6 * 60)
    f = squad.followers[0]
    assert f.arrived and abs(f.distance_to_target - 60) < 24  # game units (pixels)
    assert f.path == [] or all(len(p) == 2 for p in f.path)


def test_the_controllers_see_a_moving_body_where_the_game_has_put_it() -> None:
    space, player, companions = room()
    crate = pymunk.Body(1.0, 1.0)
    crate.position = (10, 15)
    space.add(crate, pymunk.Poly.create_box(crate, (2, 2)))
    squad = pathfollow.Squad(space, companions, target=player)
    world = squad.episode.world
    k = squad.scale
    frame = squad._read.frame

    def across(x: float) -> bool:
        return world.clear_path(frame.to_level((x, 10)), frame.to_level((x, 20)), 0)

    assert not across(10) and across(5)
    crate.position = (5, 15)  # the player kicks it: only the game knows
    crate.velocity = (-2, 0)
    squad.update(DT)
    assert across(10) and not across(5)
    [(x, _, vx, vy)] = world.obstacle_states()
    assert x == pytest.approx(frame.to_level((5, 15))[0])
    assert (vx, vy) == pytest.approx((-2 * k, 0))


def test_a_squad_walking_out_of_an_open_level_is_set_up_again_only_a_few_times() -> None:
    space = pymunk.Space()  # no walls at all
    player = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    space.add(player, pymunk.Circle(player, 0.5))
    body = pymunk.Body(1.0, math.inf)
    body.position = (-3, 0)
    space.add(body, pymunk.Circle(body, 0.5))
    squad = pathfollow.Squad(space, [body], target=player, follow_distance=2.0)
    player.velocity = (3, 1)
    play(space, squad, 20 * 60)  # 60 units away from where it started
    assert squad._rebuilds <= 6  # the bounds double: a logarithmic number of set-ups
    assert squad.followers[0].arrived


@pytest.mark.parametrize("name", pathfollow.controller_names())
def test_every_controller_a_scenario_file_offers_drives_a_game_follower(name: str) -> None:
    space, player, companions = room()
    squad = pathfollow.Squad(space, companions[:1], target=player, controller=name)
    play(space, squad, 10 * 60)
    follower = squad.followers[0]
    assert all(math.isfinite(v) for v in follower.desired_velocity)
    assert squad.episode.recorder.max_penetration < 0.01  # pymunk's slop is 0.1 here
    if name not in ("direct", "pf-paper"):  # those two have no way round a wall
        assert follower.arrived, follower


@pytest.mark.parametrize("name", ["pf", "astar"])
def test_a_follower_on_its_way_round_a_wall_shows_its_plan(name: str) -> None:
    space, player, companions = room()
    # Both high up either side of the dividing wall: no straight way to any spot near
    # the player, the way round goes down through the gap.
    companions[0].position, player.position = (15, 27), (25, 27)
    squad = pathfollow.Squad(space, companions[:1], target=player, controller=name)
    play(space, squad, 30)
    follower = squad.followers[0]
    path = follower.path
    assert len(path) >= 2 and follower.following
    here = tuple(follower.body.position)
    assert math.dist(path[0], here) < 1.0  # from where it is
    far = squad.episode.companions[0].band.far  # type: ignore[union-attr]
    assert math.dist(path[-1], tuple(player.position)) < far + 0.5  # to its spot by the player
    crossings = [  # where the plan crosses the dividing wall's line, x = 20
        a[1] + (b[1] - a[1]) * (20 - a[0]) / (b[0] - a[0])
        for a, b in itertools.pairwise(path)
        if (a[0] - 20) * (b[0] - 20) < 0
    ]
    assert len(crossings) == 1 and 12.5 < crossings[0] < 17.5  # through the gap


def test_stalled_means_blocked_not_outpaced() -> None:
    space, player, companions = room()
    space.add(pymunk.Segment(space.static_body, (20, 12), (20, 18), 0.25))  # no way through
    squad = pathfollow.Squad(space, companions[:1], target=player, max_speed=3.0)
    play(space, squad, 14 * 60)  # it slides along the wall to the nearest spot, and stays
    follower = squad.followers[0]
    assert follower.stalled and not follower.following  # up against the shut wall
    # Outpaced: in an open room the player runs off faster than the follower can go.
    space, player, companions = room()
    for shape in [s for s in space.shapes if isinstance(s, pymunk.Segment) and s.a[0] == 20]:
        space.remove(shape)
    player.position = (8, 15)
    squad = pathfollow.Squad(space, companions[:1], target=player, max_speed=3.0)
    play(space, squad, 60)
    player.velocity = (5.0, 0.0)
    seen = []
    play(space, squad, 4 * 60, lambda frame: seen.append(squad.followers[0].stalled))
    assert not any(seen)  # it keeps following, though the gap grows


def test_bodies_that_come_and_go_every_frame_set_the_squad_up_at_most_twice_a_second() -> None:
    space, player, companions = room()
    squad = pathfollow.Squad(space, companions, target=player)
    bullets: list[pymunk.Body] = []

    def fire(frame: int) -> None:  # a bullet a frame, each gone three frames later
        bullet = pymunk.Body(0.1, 1.0)
        bullet.position = (30, 5 + frame % 20)
        space.add(bullet, pymunk.Circle(bullet, 0.1))
        bullets.append(bullet)
        if len(bullets) > 3:
            old = bullets.pop(0)
            space.remove(old, *old.shapes)

    play(space, squad, 9 * 60, fire)
    assert 1 <= squad._rebuilds <= 19  # 9 s: at most once each 0.5 s (and the first)
    assert all(f.arrived for f in squad.followers)


def test_a_new_target_body_stops_being_an_obstacle_and_the_old_one_becomes_one() -> None:
    space, player, companions = room()
    crate = pymunk.Body(1.0, 1.0)
    crate.position = (10, 15)
    space.add(crate, pymunk.Poly.create_box(crate, (1, 1)))
    squad = pathfollow.Squad(space, companions, target=player)
    assert [m.body for m in squad._read.moving] == [crate]
    squad.target = crate  # follow the crate now
    assert [m.body for m in squad._read.moving] == [player]
    play(space, squad, 4 * 60)
    assert all(f.arrived for f in squad.followers)
    assert all(f.distance_to_target < 4.0 for f in squad.followers)


def test_a_bar_sweeping_at_a_resting_companion_never_sinks_into_it() -> None:
    space = pymunk.Space()
    corners = [(0, 0), (40, 0), (40, 30), (0, 30)]
    for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
        space.add(pymunk.Segment(space.static_body, a, b, 0.25))
    player = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    player.position = (20, 15)
    space.add(player, pymunk.Circle(player, 0.5))
    body = pymunk.Body(1.0, math.inf)
    body.position = (16, 15)
    space.add(body, pymunk.Circle(body, 0.5))
    bar = pymunk.Body(body_type=pymunk.Body.KINEMATIC)  # sweeps up through its spot
    bar.position = (16, 3)
    space.add(bar, pymunk.Poly.create_box(bar, (6, 0.6)))
    squad = pathfollow.Squad(space, [body], target=player, follow_distance=2.5)
    deepest, closest = 0.0, math.inf

    def sweep(frame: int) -> None:
        nonlocal deepest, closest
        bar.velocity = (0, 3) if frame > 120 and bar.position.y < 27 else (0, 0)
        for hit in space.shape_query(next(iter(body.shapes))):
            if hit.shape.body in (bar, space.static_body):
                for point in hit.contact_point_set.points:
                    deepest = max(deepest, -point.distance)
        closest = min(closest, (body.position - player.position).length)

    play(space, squad, 10 * 60, sweep)
    assert bar.position.y > 26.9  # the bar went right through where the companion stood
    assert deepest < 0.01  # units, in the game's space
    assert closest >= 1.0 - 0.01  # and it never pressed into the player getting away
    assert squad.followers[0].arrived
