"""The squad's step done for all followers at once: the neighbour grid, the batched
body reads and writes, the overlap audit and the tunnelling screen each give what the
follower-by-follower way gives."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pymunk

from pathfollow.episode.runner import run_episode
from pathfollow.model.scenario import parse_scenario
from pathfollow.nav.neighbours import NO_NEIGHBOUR, deepest_overlap, nearest_neighbours
from pathfollow.sim.stepping import BodyTable
from pathfollow.sim.tunnelling import TunnelScreen, tunnelled
from pathfollow.sim.world import World


def test_the_grid_finds_what_every_pair_finds() -> None:
    rng = np.random.default_rng(3)
    points = rng.uniform(0.0, 12.0, size=(300, 2))
    radii = rng.uniform(0.2, 0.5, size=300)
    d = np.hypot(points[:, None, 0] - points[None, :, 0], points[:, None, 1] - points[None, :, 1])
    depth = radii[:, None] + radii[None, :] - d
    np.fill_diagonal(depth, -np.inf)
    assert deepest_overlap(points, radii) == float(depth.max())
    assert math.isclose(deepest_overlap(points + 100.0, radii), float(depth.max()))  # anywhere
    reach, budget = 1.3, 6
    ids, dist = nearest_neighbours(points, reach, budget)
    np.fill_diagonal(d, np.inf)
    for i in range(len(points)):
        near = [j for j in np.argsort(d[i], kind="stable") if d[i, j] < reach][:budget]
        got = [j for j in ids[i] if j != NO_NEIGHBOUR]
        assert got == near
        assert np.allclose(dist[i, : len(near)], d[i, near])


def test_a_crowd_of_discs_apart_does_not_overlap() -> None:
    points = np.array([[0.0, 0.0], [1.0, 0.0], [2.5, 0.0]])
    assert deepest_overlap(points, np.full(3, 0.5)) == 0.0
    assert math.isclose(deepest_overlap(points, np.array([0.5, 0.6, 0.5])), 0.1)


def test_the_batched_reads_and_writes_are_the_bodies_own() -> None:
    space = pymunk.Space()
    bodies = []
    for k in range(5):
        body = pymunk.Body(1.0, math.inf)
        body.position = (k * 1.37, -k * 0.21)
        body.velocity = (k + 0.1, 2.0 - k)
        space.add(body, pymunk.Circle(body, 0.5))
        bodies.append(body)
    kinematic = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    space.add(kinematic, pymunk.Circle(kinematic, 1.0))
    order = [bodies[3], bodies[0], bodies[4]]  # a squad in an order of its own
    table = BodyTable(space, order)
    assert table.read(pymunk.batch.BodyFields.POSITION).tolist() == [
        list(b.position) for b in order
    ]
    assert table.read(pymunk.batch.BodyFields.VELOCITY).tolist() == [
        list(b.velocity) for b in order
    ]
    table.write_forces(np.array([[1.5, -2.0], [0.25, 3.0], [-7.0, 0.5]]))
    assert [tuple(b.force) for b in order] == [(1.5, -2.0), (0.25, 3.0), (-7.0, 0.5)]
    assert tuple(bodies[1].force) == (0.0, 0.0)


CROWD: dict[str, Any] = {
    "scenario": {"name": "pressed", "size": [24.0, 16.0], "time_limit": 6.0, "mode": "follow"},
    "player": {"position": [21.0, 8.0]},
    "crowds": [
        {"count": 40, "region": {"center": [6.0, 8.0], "radius": 4.0}, "controller": "direct"}
    ],
    "walls": [
        {"box": {"center": [12.0, 3.5], "size": [0.6, 7.0]}},
        {"box": {"center": [12.0, 13.0], "size": [0.6, 6.0]}},
    ],
    "doors": [{"box": {"center": [12.0, 8.0], "size": [0.6, 3.0]}, "shut": [[3.0, 9.0]]}],
    "obstacles": [{"circle": {"radius": 0.8}, "path": [[16.0, 4.0], [16.0, 12.0]], "speed": 1.5}],
}


def test_the_screen_clears_only_steps_the_exact_test_clears() -> None:
    """A crowd pressed into walls, a door that shuts and a moving obstacle: at every
    step, each follower the screen clears is one the exact test clears, and some are
    left to it; and a step that does cross a wall is never cleared."""
    scenario = parse_scenario(CROWD, "pressed.toml")
    world = World(scenario)
    screen = TunnelScreen(scenario.level, [ob.shape.bounding_radius for ob in scenario.obstacles])
    queries = world._queries
    judged = cleared = 0
    for _ in range(240):
        before = np.array(world.follower_positions())
        world.step_squad([(5.0, 0.0)] * len(scenario.followers))
        after = np.array(world.follower_positions())
        hops = np.stack([before, (before + after) / 2.0, after])
        suspects = set(screen.suspects(hops, world._motion.obstacle_samples).tolist())
        for i in range(len(after)):
            if i not in suspects:
                cleared += 1
                assert not tunnelled(queries, [tuple(p) for p in hops[:, i].tolist()])
            judged += 1
    assert 0 < cleared < judged
    crossing = np.array([[[11.0, 3.0]], [[12.0, 3.0]], [[13.0, 3.0]]])  # through a wall
    assert screen.suspects(crossing, world._motion.obstacle_samples).tolist() == [0]


def test_a_big_squad_is_audited_as_the_screen_and_the_grid_say() -> None:
    """A squad over the screen's size runs with the audit intact: no tunnelling, the
    overlap audit equal to the deepest overlap of the positions the trace shows."""
    result, recorder = run_episode(parse_scenario(CROWD, "pressed.toml"), record_trace=True)
    assert not result.tunnelled
    assert 0.0 < result.max_follower_overlap <= 0.05
    n = len(result.followers)
    radii = np.full(n, 0.5)
    worst = 0.0
    for row in recorder.rows:
        xy = np.array([[row[3 + 7 * i], row[4 + 7 * i]] for i in range(n)])
        worst = max(worst, deepest_overlap(xy, radii))
    assert worst <= result.max_follower_overlap


def test_a_big_squad_is_measured_as_member_by_member(monkeypatch: Any) -> None:
    """The recorder's arrays give the trace, reach and audit figures the member-by-member
    loop gives on the same crowd episode (the trace bit for bit)."""
    from pathfollow.episode import metrics

    scenario = parse_scenario(CROWD, "pressed.toml")
    vector, vector_rec = run_episode(scenario, record_trace=True)
    monkeypatch.setattr(metrics, "VECTOR_FROM", 10**9)
    scalar, scalar_rec = run_episode(scenario, record_trace=True)
    assert vector_rec.trace_csv() == scalar_rec.trace_csv()
    for a, b in zip(vector.followers, scalar.followers, strict=True):
        assert a["reached"] == b["reached"] and a["time_to_target"] == b["time_to_target"]
        assert a["max_penetration"] == b["max_penetration"] and a["tunnelled"] == b["tunnelled"]
        assert math.isclose(a["path_length"], b["path_length"], rel_tol=1e-12)
    assert vector.reached == scalar.reached and vector.max_penetration == scalar.max_penetration


def test_the_sight_screen_and_its_margins_agree_with_the_physics_query() -> None:
    """Every follower's line of sight to the player as the world screens it, step after
    step of a crowd that walks past walls and a door, is the physics query's."""
    scenario = parse_scenario(CROWD, "pressed.toml")
    world = World(scenario)
    player = world.player_position
    for step in range(200):
        world.step_squad([(4.0, 1.5 if step % 40 < 20 else -1.5)] * len(scenario.followers))
        seen = world.sight_of_player()
        exact = [world.line_of_sight(p, player, 0.0, False) for p in world.follower_positions()]
        assert seen.tolist() == exact


def test_the_crowd_figures_count_arrivals_their_flow_and_jams() -> None:
    from pathfollow.episode.metrics import FollowerMeasures, crowd_figures

    times = [1.0, 1.2, 1.9, 2.5, 4.0, None, None, None]
    measures = [FollowerMeasures(reached_at=t, jammed_steps=k) for k, t in enumerate(times)]
    figures = crowd_figures(measures, 0.5)
    assert figures["arrived_share"] == 5 / 8
    assert figures["arrival_p50"] == 1.9
    assert math.isclose(figures["arrival_p90"], 2.5 + 0.6 * (4.0 - 2.5))
    assert figures["arrival_flow_peak"] == 3.0  # 1.0, 1.2 and 1.9 within one second
    assert figures["jammed_time_mean"] == sum(range(8)) / 8 * 0.5
    none = crowd_figures([FollowerMeasures()], 0.5)
    assert none["arrival_p50"] is None and none["arrival_flow_peak"] == 0.0


def test_a_big_squads_follow_figures_are_the_member_by_member_ones(monkeypatch: Any) -> None:
    """The follow watch's arrays give each member the figures the member-by-member
    loop gives (sight looked at every few steps, so its share only near)."""
    from pathfollow.episode import follow

    scenario = parse_scenario(CROWD, "pressed.toml")
    vector, _ = run_episode(scenario)
    monkeypatch.setattr(follow, "VECTOR_FROM", 10**9)
    scalar, _ = run_episode(scenario)
    exact = ("follow_in_range", "band_share", "follow_mean_distance", "follow_max_lag",
             "heading_reversals_per_min", "sharp_turns_per_min", "rest_speed_mean",
             "min_player_gap", "blocking_time", "path_efficiency")  # fmt: skip
    for a, b in zip(vector.followers, scalar.followers, strict=True):
        for key in exact:
            assert (a[key] is None) == (b[key] is None)
            if a[key] is not None:
                assert math.isclose(a[key], b[key], rel_tol=1e-9, abs_tol=1e-12), key
        assert abs(a["sight_share"] - b["sight_share"]) <= 0.05


def test_the_batched_step_moves_a_squad_as_the_body_by_body_step(monkeypatch: Any) -> None:
    """A squad stepped through `pymunk.batch` and the same squad stepped body by body
    give the same positions, velocities and commands, bit for bit (their contact
    depths are measured two ways, so those only agree closely)."""
    from pathfollow.sim import stepping, tunnelling

    scenario = parse_scenario(CROWD, "pressed.toml")
    _, batched = run_episode(scenario, record_trace=True)
    monkeypatch.setattr(tunnelling, "SCREEN_FROM", 10**9)
    monkeypatch.setattr(stepping, "SCREEN_FROM", 10**9)
    from pathfollow.sim import world as world_module

    monkeypatch.setattr(world_module, "SCREEN_FROM", 10**9)
    _, each = run_episode(scenario, record_trace=True)
    depth = [k for k, name in enumerate(batched.columns) if name.startswith("penetration")]
    for a, b in zip(batched.rows, each.rows, strict=True):
        assert [v for k, v in enumerate(a) if k not in depth] == [
            v for k, v in enumerate(b) if k not in depth
        ]
        assert all(abs(a[k] - b[k]) < 1e-9 for k in depth)
