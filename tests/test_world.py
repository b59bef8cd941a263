"""World physics: no tunnelling, bounded penetration, exact scripts, guarded commands."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from pathfollow.episode.runner import Episode, max_steps
from pathfollow.model.scenario import load_scenario, parse_scenario
from pathfollow.model.substeps import SAFE_FRACTION
from pathfollow.sim.world import CommandError, World
from pathfollow.testing.checks import centre_hits, overlap

from helpers import scenario_from

PENETRATION_BOUND = 0.1  # units: contact depth in normal motion


def test_bundled_scenario_collisions(bundled_path: Path) -> None:
    """Drive `direct` through a whole bundled scenario and check every step."""
    scenario = load_scenario(bundled_path)
    ep = Episode.start(scenario, "direct", 0)
    world = ep.world
    steps = min(max_steps(scenario), 1800)
    deepest = 0.0
    for k in range(steps):
        before = world.follower_pose(0)[0]
        ep.step(commands=[ep.controllers[0].act(ep.observe(0))])
        after = world.follower_pose(0)[0]
        assert not world.step_tunnelled, f"world reported tunnelling at step {k + 1}"
        hit = centre_hits(scenario, before, after)
        assert hit is None, f"follower centre touched {hit} at step {k + 1}: {after}"
        expected = [script.position(world.t) for script in world.obstacle_scripts]
        actual = [(b.position.x, b.position.y) for b in world.obstacle_bodies]
        assert actual == expected, f"obstacle off its script at step {k + 1}"
        depth = overlap(scenario, after, expected)
        assert depth <= PENETRATION_BOUND, f"overlap {depth:.4f} at step {k + 1}"
        deepest = max(deepest, world.step_penetration)
        if ep.reached:
            break
    assert deepest <= PENETRATION_BOUND


def test_reported_penetration_matches_geometry() -> None:
    scenario = scenario_from(walls=[{"box": {"center": [20.0, 20.0], "size": [4.0, 4.0]}}])
    world = World(scenario)
    world.follower_bodies[0].position = (17.8, 20.0)  # circle overlaps the box face x=18 by 0.3
    world.step((0.0, 0.0))
    assert world.step_penetration == pytest.approx(0.3, abs=0.02)
    assert world.step_penetration_label == "walls[0]"


def test_tunnel_detector_fires_on_a_crossing() -> None:
    scenario = scenario_from(walls=[{"polyline": [[20.0, 0.0], [20.0, 40.0]], "thickness": 0.2}])
    world = World(scenario)
    vec = world.follower_bodies[0].position.__class__
    assert world._tunnelled([vec(19.0, 5.0), vec(21.0, 5.0)])  # across the wall
    assert world._tunnelled([vec(19.0, 5.0), vec(20.0, 5.0)])  # into it
    assert not world._tunnelled([vec(18.0, 5.0), vec(19.0, 5.0)])


def test_substep_rule_on_fast_follower_and_thin_walls() -> None:
    scenario = scenario_from(
        scenario={"name": "fast", "size": [40.0, 40.0], "dt": 1.0 / 15.0},
        follower={"position": [5.0, 20.0], "max_speed": 30.0},
        walls=[{"polyline": [[20.0, 2.0], [20.0, 38.0]], "thickness": 0.05}],
    )
    world = World(scenario)
    per_substep = scenario.followers[0].max_speed * world.h
    assert per_substep <= SAFE_FRACTION * 0.025 + 1e-12
    for k in range(60):
        before = world.follower_pose(0)[0]
        world.step((1e9, 0.0))  # far past max_speed: clipped to 30 units/s
        assert centre_hits(scenario, before, world.follower_pose(0)[0]) is None, k
        assert not world.step_tunnelled
    assert world.follower_pose(0)[0][0] < 20.0
    assert world.follower_pose(0)[0][0] == pytest.approx(20.0 - 0.025 - 0.5, abs=0.05)


def test_speed_is_capped() -> None:
    world = World(scenario_from())
    world.step((300.0, 400.0))
    speed = math.hypot(*world.follower_pose(0)[1])
    assert speed == pytest.approx(world.max_speeds[0])


@pytest.mark.parametrize(
    "command",
    [(math.nan, 0.0), (0.0, math.inf), (-math.inf, 1.0), "fast", (1.0,), (1.0, 2.0, 3.0), None],
    ids=["nan", "inf", "-inf", "string", "one", "three", "none"],
)
def test_bad_command_never_reaches_the_physics(command: object) -> None:
    world = World(scenario_from())
    start = world.follower_pose(0)[0]
    with pytest.raises(CommandError):
        world.step(command)
    assert world.steps == 0
    assert world.follower_pose(0)[0] == start


def test_player_walks_its_path_and_stands() -> None:
    scenario = scenario_from(
        player={"position": [30.0, 30.0], "speed": 2.0, "path": [[30.0, 30.0], [30.0, 20.0]]}
    )
    world = World(scenario)
    for _ in range(150):  # 2.5 s at 2 units/s
        world.step((0.0, 0.0))
    assert world.player_position == pytest.approx((30.0, 25.0))
    for _ in range(600):
        world.step((0.0, 0.0))
    assert world.player_position == (30.0, 20.0)


def test_line_of_sight() -> None:
    scenario = scenario_from(walls=[{"box": {"center": [20.0, 20.0], "size": [2.0, 10.0]}}])
    world = World(scenario)
    assert not world.line_of_sight((10.0, 20.0), (30.0, 20.0))
    assert world.line_of_sight((10.0, 30.0), (30.0, 30.0))
    assert not world.line_of_sight((10.0, 25.6), (30.0, 25.6), radius=0.8)  # swept disc grazes
    assert world.clearance((10.0, 20.0)) == pytest.approx(9.0)


def test_clear_path_can_look_past_moving_obstacles() -> None:
    """`clear_path(..., obstacles=False)` tests the follower's disc against the walls
    alone: an obstacle in the way blocks only the full test, a wall blocks both, and
    both agree with the exact swept-disc test (`line_of_sight` with the radius)."""
    scenario = scenario_from(
        walls=[{"box": {"center": [20.0, 10.0], "size": [2.0, 6.0]}}],
        obstacles=[{"circle": {"radius": 1.0}, "path": [[20.0, 30.0], [20.0, 31.0]], "speed": 0.5}],
    )
    world = World(scenario)
    grow = scenario.followers[0].radius - 0.05
    past_obstacle = ((10.0, 30.0), (30.0, 30.0))
    past_wall = ((10.0, 10.0), (30.0, 10.0))
    grazing = ((10.0, 31.5), (30.0, 31.5))  # 1.5 from the obstacle's centre
    assert not world.clear_path(*past_obstacle)
    assert world.clear_path(*past_obstacle, obstacles=False)
    assert not world.clear_path(*past_wall) and not world.clear_path(*past_wall, obstacles=False)
    for a, b in (past_obstacle, past_wall, grazing):
        for obstacles in (True, False):
            exact = world.line_of_sight(a, b, grow, obstacles)
            assert world.clear_path(a, b, obstacles=obstacles) is exact


def test_direct_chipmunk_calls_agree_with_pymunk_api() -> None:
    """The hot path reads and queries through sim/chipmunk.py, not pymunk's wrappers:
    every value must be the one pymunk's public API gives, bit for bit (positions,
    velocities, swept tests, ray distances, clearances), on a world in motion."""
    import numpy as np

    from pathfollow.sim.world import SOLID_FILTER, WALL_FILTER

    ep = Episode.start(load_scenario("complex"), "pf", 0)
    world = ep.world
    rng = np.random.default_rng(7)
    w, h = world.scenario.size
    contacts = 0
    for k in range(240):
        ep.step()
        body = world.follower_bodies[0]
        assert world.follower_pose(0) == (tuple(body.position), tuple(body.velocity))
        for ob_body, (x, y) in zip(world.obstacle_bodies, world.obstacle_positions(), strict=True):
            assert tuple(ob_body.position) == (x, y)
        if k % 40:
            continue
        for a, b in (rng.random((20, 2, 2)) * (w, h)).tolist():
            a, b = tuple(a), tuple(b)
            sees = world.space.segment_query_first(a, b, 0.0, SOLID_FILTER) is None
            assert world.line_of_sight(a, b) is sees
            walls = world.space.segment_query_first(a, b, 0.0, WALL_FILTER) is None
            assert world.line_of_sight(a, b, obstacles=False) is walls
            grown = world.space.segment_query_first(a, b, 0.0, world.query_filters[0])
            assert world.clear_path(a, b) is (grown is None)
            contacts += not sees
            info = world.space.point_query_nearest(a, 2.0 * max(w, h), SOLID_FILTER)
            assert world.clearance(a) == info.distance
        origin = world.follower_pose(0)[0]
        angles = np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False)
        directions = np.column_stack((np.cos(angles), np.sin(angles)))
        expected = []
        for dx, dy in directions.tolist():
            end = (origin[0] + dx * 8.0, origin[1] + dy * 8.0)
            hit = world.space.segment_query_first(origin, end, 0.0, SOLID_FILTER)
            expected.append(8.0 if hit is None else hit.alpha * 8.0)
        assert world.ray_distances(origin, directions, 8.0).tolist() == expected
    assert contacts > 0, "no random segment met a wall: the query test proved nothing"


def test_a_driven_player_moves_stands_at_walls_and_goes_back_to_its_script() -> None:
    """`drive_player` (the `play` app's keyboard): the player moves at the given
    velocity, capped at its speed, stands rather than enter a wall, and None hands it
    back to its script's clock."""
    scenario = scenario_from(
        player={"position": [30.0, 30.0], "speed": 2.0, "path": [[30.0, 30.0], [30.0, 20.0]]},
        walls=[{"polyline": [[33.0, 25.0], [33.0, 35.0]], "thickness": 0.2}],
    )
    world = World(scenario)
    world.drive_player((10.0, 0.0))  # capped at 2 units/s
    assert world.player_command == pytest.approx((2.0, 0.0))
    world.step((0.0, 0.0))
    assert world.player_position == pytest.approx((30.0 + 2.0 * scenario.dt, 30.0))
    assert world.player_velocity == pytest.approx((2.0, 0.0))
    assert world.player_body.position.x == pytest.approx(world.player_position[0])
    for _ in range(120):  # 2 s towards the wall at x = 32.9: it stops short of it
        world.step((0.0, 0.0))
    x, _ = world.player_position
    assert x + scenario.player.radius <= 32.9 + 1e-9
    assert world.player_velocity == (0.0, 0.0)
    with pytest.raises(CommandError):
        world.drive_player((math.nan, 0.0))
    world.drive_player(None)
    assert world.player_command is None
    world.step((0.0, 0.0))
    assert world.player_position == scenario.player.script().position(world.t)


def test_the_sensing_view_answers_as_the_world() -> None:
    """`sensing(i)` asks what `World`'s own queries answer, with follower i's radius."""
    scenario = parse_scenario(
        {
            "scenario": {"name": "t", "size": [40.0, 40.0]},
            "player": {"position": [35.0, 35.0]},
            "followers": [{"position": [5.0, 5.0]}, {"position": [8.0, 5.0], "radius": 0.9}],
            "walls": [{"box": {"center": [20.0, 20.0], "size": [2.0, 10.0]}}],
        },
        "squad.toml",
    )
    world = World(scenario)
    a, b, grazing = (10.0, 20.0), (30.0, 25.9), ((10.0, 25.6), (30.0, 25.6))
    for i in range(2):
        view = world.sensing(i)
        assert view is world.sensing(i)
        for p, q in ((a, b), grazing, ((10.0, 35.0), (30.0, 35.0))):
            assert view.clear_path(p, q) is world.clear_path(p, q, i)
            assert view.line_of_sight(p, q, 0.5) is world.line_of_sight(p, q, 0.5)
        assert view.clearance(a) == world.clearance(a)
    assert world.clear_path(*grazing, 0) and not world.clear_path(*grazing, 1)
