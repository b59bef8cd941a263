"""The companion layer (agents/companion.py): followers keep out of the player's way,
in their band and in sight, and rest when the player stands. The worlds here are not
the bundled ones (a vertical corridor, a doorway in a horizontal wall, other widths),
and the figures are audited from the trace rows alone."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pymunk
import pytest

import pathfollow
from pathfollow.episode.follow import BLOCK_AHEAD, BLOCK_SLACK, MOVING_SPEED
from pathfollow.episode.runner import run_episode
from pathfollow.model.scenario import Scenario, ScenarioError, parse_scenario

CONTROLLERS = ["pf", "astar", "astar-orca"]


def corridor(companion: bool = True, width: float = 3.6) -> Scenario:
    """A vertical corridor `width` wide inside (3.6: room for the follower beside the
    player walking up its middle, with 0.05 to spare); the player walks up it, turns
    round, walks down, turns again."""
    half = width / 2.0
    return parse_scenario(
        {
            "scenario": {
                "name": "up_and_down",
                "size": [14.0, 40.0],
                "time_limit": 30.0,
                "mode": "follow",
            },
            "player": {
                "position": [7.0, 8.0],
                "speed": 2.2,
                "path": [[7.0, 33.0], [7.0, 12.0], [7.0, 26.0]],
            },
            "follower": {"position": [7.0, 5.0], "follow_distance": 2.2, "companion": companion},
            "walls": [
                {"box": {"center": [7.0 - half - 0.5, 20.0], "size": [1.0, 32.0]}},
                {"box": {"center": [7.0 + half + 0.5, 20.0], "size": [1.0, 32.0]}},
            ],
        },
        "up_and_down.toml",
    )


def doorway(companion: bool = True) -> Scenario:
    """A horizontal wall with a 1.8-wide doorway; the player walks up through it, stops,
    and walks back down out of it."""
    return parse_scenario(
        {
            "scenario": {
                "name": "back_out",
                "size": [24.0, 36.0],
                "time_limit": 24.0,
                "mode": "follow",
            },
            "player": {
                "position": [13.0, 8.0],
                "speed": 2.8,
                "pause": 1.5,
                "path": [[13.0, 27.0], [13.0, 12.0], [9.0, 8.0]],
            },
            "follower": {
                "position": [13.0, 4.5],
                "follow_band": [1.5, 3.2],
                "companion": companion,
            },
            "walls": [
                {"box": {"center": [6.05, 18.0], "size": [12.1, 1.0]}},
                {"box": {"center": [18.95, 18.0], "size": [10.1, 1.0]}},
            ],
        },
        "back_out.toml",
    )


def audit(scenario: Scenario, rows: list[tuple[float, ...]]) -> dict[str, float]:
    """From the trace rows alone: the share of the follow phase (from the first step
    within the band's far edge) in the band, the share of the player's walking time
    the follower stood in its way, and the least gap between the bodies."""
    a = np.array(rows)
    t, player, follower = a[:, 0], a[:, 1:3], a[:, 3:5]
    f = scenario.followers[0]
    near, far = f.band(scenario.player.radius)
    d = np.hypot(*(follower - player).T)
    arrived = np.flatnonzero(d <= far)
    assert arrived.size, "never came within its band"
    after = d[int(arrived[0]) :]
    step = np.diff(player, axis=0)
    pace = np.hypot(*step.T) / np.diff(t)
    walking = pace > MOVING_SPEED
    heading = step / np.maximum(np.hypot(*step.T), 1e-12)[:, None]
    rel = follower[1:] - player[1:]
    ahead = np.sum(rel * heading, axis=1)
    across = np.abs(rel[:, 0] * heading[:, 1] - rel[:, 1] * heading[:, 0])
    touching = f.radius + scenario.player.radius
    in_way = walking & (ahead > 0.0) & (ahead <= BLOCK_AHEAD) & (across < touching + BLOCK_SLACK)
    return {
        "band": float(np.mean((after >= near) & (after <= far))),
        "in_way": float(np.sum(in_way) / np.sum(walking)),
        "gap": float(np.min(d)) - touching,
    }


def controller_available(name: str) -> None:
    if name == "astar-orca":
        pytest.importorskip("pyrvo", reason="astar-orca needs the optional orca extra")


@pytest.mark.parametrize("world", [corridor, doorway], ids=["corridor", "doorway"])
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_companion_keeps_out_of_the_way_in_its_band(world: Any, controller: str) -> None:
    controller_available(controller)
    scenario = world()
    result, rec = run_episode(scenario, controller, 0, record_trace=True)
    m = audit(scenario, rec.rows)
    assert result.player_contacts == 0 and m["gap"] > 0.0, m
    assert m["in_way"] <= 0.05, m
    assert m["band"] >= 0.95, m
    # The result's own figures say the same as the trace.
    assert result.band_share == pytest.approx(m["band"], abs=0.01)
    assert result.blocking_share == pytest.approx(m["in_way"], abs=0.01)


@pytest.mark.parametrize("world", [corridor, doorway], ids=["corridor", "doorway"])
def test_without_the_companion_layer_the_follower_stands_in_the_way(world: Any) -> None:
    scenario = world(companion=False)
    _, rec = run_episode(scenario, "pf", 0, record_trace=True)
    assert audit(scenario, rec.rows)["in_way"] > 0.05


def test_in_a_corridor_too_narrow_to_pass_it_walks_ahead_and_never_touches() -> None:
    scenario = corridor(width=3.0)  # the player in the middle leaves no room beside it
    result, rec = run_episode(scenario, "pf", 0, record_trace=True)
    assert result.player_contacts == 0 and audit(scenario, rec.rows)["gap"] > 0.0


def test_it_rests_where_it_stands_in_the_band_while_the_player_stands() -> None:
    scenario = parse_scenario(
        {
            "scenario": {
                "name": "stand",
                "size": [20.0, 20.0],
                "time_limit": 8.0,
                "mode": "follow",
            },
            "player": {"position": [10.0, 10.0]},
            "follower": {"position": [13.0, 12.0], "follow_band": [1.5, 4.0]},
        },
        "stand.toml",
    )
    result, rec = run_episode(scenario, "pf", 0, record_trace=True)
    a = np.array(rec.rows)
    # 3.6 units away is in its band: it never moves at all.
    assert np.all(a[:, 3:5] == a[0, 3:5]) and result.rest_speed_mean == 0.0
    assert result.band_share == 1.0


@pytest.mark.parametrize(
    ("band", "extra", "fragment"),
    [
        ([3.0, 2.0], {}, "less than far"),
        ([0.8, 3.0], {}, "inside the player's body"),
        ([1.5, 3.0], {"follow_distance": 4.0}, "outside [1.5, 3]"),
        ([1.5, 3.0], {"offset": [2.0, 0.0]}, "keeps to its slot"),
    ],
)
def test_bad_follow_bands_are_refused(
    band: list[float], extra: dict[str, Any], fragment: str
) -> None:
    follower = {"position": [5.0, 5.0], "follow_band": band, **extra}
    raw: dict[str, Any] = {
        "scenario": {"name": "t", "size": [40.0, 40.0], "mode": "follow"},
        "player": {"position": [35.0, 35.0]},
    }
    if "offset" in extra:
        raw["followers"] = [follower]
        key = "followers[0].follow_band"
    else:
        raw["follower"] = follower
        key = "follower.follow_band"
    with pytest.raises(ScenarioError) as info:
        parse_scenario(raw, "band.toml")
    problems = {p.key: p.reason for p in info.value.problems}
    assert key in problems and fragment in problems[key], problems


def test_a_games_player_walking_at_its_companion_is_let_by() -> None:
    """In a game no script says where the player goes: the companion reads the
    player's velocity. The player walks up a corridor, turns and walks back down."""
    space = pymunk.Space()
    for x in (4.7, 9.3):  # a corridor 4.4 wide inside, x 4.8 to 9.2
        space.add(pymunk.Segment(space.static_body, (x, 2.0), (x, 38.0), 0.1))
    for a, b in [((0, 0), (14, 0)), ((14, 0), (14, 40)), ((14, 40), (0, 40)), ((0, 40), (0, 0))]:
        space.add(pymunk.Segment(space.static_body, a, b, 0.1))
    player = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    player.position = (7.0, 8.0)
    space.add(player, pymunk.Circle(player, 0.5))
    body = pymunk.Body(1.0, math.inf)
    body.position = (7.0, 5.0)
    space.add(body, pymunk.Circle(body, 0.5))
    squad = pathfollow.Squad(space, [body], target=player, follow_distance=2.2)
    dt = 1.0 / 60.0
    in_way = walking = 0
    gap = math.inf
    for frame in range(30 * 60):
        vy = 2.2 if frame < 10 * 60 or frame >= 20 * 60 else -2.2  # up, down, up
        player.velocity = (0.0, vy)
        squad.update(dt)
        space.step(dt)
        rel = body.position - player.position
        gap = min(gap, abs(rel) - 1.0)
        walking += 1
        ahead, across = rel.y * math.copysign(1.0, vy), abs(rel.x)
        in_way += 0.0 < ahead <= BLOCK_AHEAD and across < 1.0 + BLOCK_SLACK
    assert gap > 0.0 and squad.episode.world.player_contacts == 0
    assert in_way / walking <= 0.05


def test_a_games_squad_takes_a_follow_band_and_checks_it() -> None:
    space = pymunk.Space()
    player = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    player.position = (20.0, 20.0)
    space.add(player, pymunk.Circle(player, 0.5))
    body = pymunk.Body(1.0, math.inf)
    body.position = (14.0, 20.0)
    space.add(body, pymunk.Circle(body, 0.5))
    for band, fragment in [((3.0, 2.0), "less than far"), ((0.6, 3.0), "radius and the target's")]:
        with pytest.raises(ValueError, match=fragment):
            pathfollow.Squad(space, [body], target=player, follow_band=band)
    with pytest.raises(ValueError, match="outside its follow_band"):
        pathfollow.Squad(space, [body], target=player, follow_band=(2.0, 3.0), follow_distance=4.0)
    squad = pathfollow.Squad(space, [body], target=player, follow_band=(3.0, 4.5))
    for _ in range(4 * 60):
        squad.update(1.0 / 60.0)
        space.step(1.0 / 60.0)
    # It came from 6 away into its band and rests there, not at some other distance.
    assert 3.0 <= abs(body.position - player.position) <= 4.5
    assert abs(body.velocity) < 1e-9 and squad.followers[0].arrived


def test_the_companion_family_is_a_companions_test_and_the_layer_passes_it() -> None:
    from pathfollow.experiments.bench.companion_table import episode

    for seed in range(3):  # the hardest difficulty: a 3.6-wide corridor, a 2-wide doorway
        on, off = episode((3, seed, "pf", True)), episode((3, seed, "pf", False))
        assert on["contacts"] == 0 and on["gap"] > 0.0, (seed, on)
        assert on["in_way"] <= 0.05 and on["band"] >= 0.95, (seed, on)
        assert off["in_way"] > 0.1, (seed, off)  # without the layer it stands in the way


def behind_a_wall(**follower: Any) -> Scenario:
    """The follower starts far behind a long wall from a player who walks on."""
    return parse_scenario(
        {
            "scenario": {"name": "far", "size": [40.0, 30.0], "time_limit": 14.0, "mode": "follow"},
            "player": {"position": [30.0, 15.0], "speed": 2.0, "path": [[34.0, 25.0], [34.0, 5.0]]},
            "follower": {"position": [5.0, 5.0], "follow_distance": 2.0, **follower},
            "walls": [{"box": {"center": [20.0, 12.0], "size": [1.0, 24.0]}}],
        },
        "far.toml",
    )


def test_beyond_its_leash_it_runs_at_its_catch_up_speed_and_walks_within() -> None:
    plain, _ = run_episode(behind_a_wall(), "pf", 0)
    scenario = behind_a_wall(leash=6.0, catch_up_speed=8.0)
    result, rec = run_episode(scenario, "pf", 0, record_trace=True)
    a = np.array(rec.rows)
    d = np.hypot(*(a[:, 3:5] - a[:, 1:3]).T)
    speed = np.hypot(*a[:, 5:7].T)
    assert speed[d > 7.0].max() > 5.5  # running: faster than max_speed ever goes
    assert speed[1:][d[:-1] < 5.0].max() <= 5.0 + 1e-6  # within its leash: max_speed
    assert result.time_to_target is not None and plain.time_to_target is not None
    assert result.time_to_target < plain.time_to_target - 1.0
    assert not result.tunnelled and result.max_penetration < 0.1


def test_a_companion_lost_out_of_sight_is_moved_behind_the_player_and_counted() -> None:
    scenario = behind_a_wall(teleport_distance=12.0)
    result, rec = run_episode(scenario, "pf", 0, record_trace=True)
    assert result.teleports == 1 and result.followers[0]["teleports"] == 1
    a = np.array(rec.rows)
    jump = int(np.argmax(np.hypot(*np.diff(a[:, 3:5], axis=0).T)))
    landed, player = a[jump + 1, 3:5], a[jump + 1, 1:3]
    near, far = scenario.followers[0].band(scenario.player.radius)
    assert near <= math.dist(landed, player) <= far  # in its band
    assert landed[0] > 20.5  # on the player's side of the wall
    # The path walked leaves the move out; nothing tunnelled or sank.
    assert result.path_length < 40.0 and not result.tunnelled
    assert result.player_contacts == 0 and result.max_penetration < 0.1
    walked, _ = run_episode(behind_a_wall(), "pf", 0)
    assert walked.teleports == 0


@pytest.mark.parametrize(
    ("keys", "key", "fragment"),
    [
        ({"leash": 2.5}, "leash", "inside the follow band"),
        ({"catch_up_speed": 8.0}, "catch_up_speed", "needs a leash"),
        ({"leash": 6.0, "catch_up_speed": 3.0}, "catch_up_speed", "slower than max_speed"),
        ({"leash": 6.0, "teleport_distance": 5.0}, "teleport_distance", "not beyond"),
    ],
)
def test_bad_catch_up_keys_are_refused(keys: dict[str, Any], key: str, fragment: str) -> None:
    with pytest.raises(ScenarioError) as info:
        behind_a_wall(**keys)
    problems = {p.key: p.reason for p in info.value.problems}
    assert fragment in problems.get(f"follower.{key}", ""), problems


def squad_world(formation: str | None, corridor: bool = True) -> Scenario:
    """Three companions and a player who walks east across an open room and on into a
    corridor 3.6 wide (x 22 to 37), then turns round and comes back out."""
    walls = []
    if corridor:
        walls = [
            {"box": {"center": [29.5, 12.7], "size": [15.0, 1.0]}},
            {"box": {"center": [29.5, 17.3], "size": [15.0, 1.0]}},
        ]
    scenario: dict[str, Any] = {"name": "squad", "size": [40.0, 30.0], "time_limit": 34.0}
    scenario["mode"] = "follow"
    if formation is not None:
        scenario["formation"] = formation
    return parse_scenario(
        {
            "scenario": scenario,
            "player": {"position": [6.0, 15.0], "speed": 2.2, "path": [[35.0, 15.0], [8.0, 15.0]]},
            "followers": [
                {"position": [2.0, 13.0], "follow_distance": 2.0},
                {"position": [2.0, 15.0], "follow_distance": 2.0},
                {"position": [2.0, 17.0], "follow_distance": 2.0},
            ],
            "walls": walls,
        },
        "squad.toml",
    )


@pytest.mark.parametrize("formation", ["column", "line", "wedge", "ring"])
def test_a_formation_folds_into_single_file_in_a_corridor_and_keeps_out_of_the_way(
    formation: str,
) -> None:
    scenario = squad_world(formation)
    result, rec = run_episode(scenario, "pf", 0, record_trace=True)
    assert result.player_contacts == 0 and result.blocking_share <= 0.05
    assert result.max_follower_overlap < 0.05 and result.band_share >= 0.95
    a = np.array(rec.rows)
    t, player = a[:, 0], a[:, 1:3]
    members = [a[:, 3 + 7 * k : 5 + 7 * k] for k in range(3)]  # seven columns each
    # Deep in the corridor on the way in: every member behind the player, the slots
    # that do not fit (a line 3 wide, a ring) folded in behind it.
    inside = (player[:, 0] > 28.0) & (t < 13.0)
    assert inside.sum() > 60
    for m in members:
        assert np.all(m[inside, 0] < player[inside, 0] - 1.0)


def test_formation_slots_are_held_and_assigned_again_only_when_the_player_turns_round() -> None:
    from pathfollow.episode.runner import Episode

    episode = Episode.start(squad_world("wedge", corridor=False), "pf")
    assert episode.formation is not None
    held, changes = None, 0
    while not episode.finished:
        episode.step()
        now = episode.formation.assigned
        if now is not None and held is not None and now != held:
            changes += 1
        held = None if now is None else list(now)
    assert held is not None and changes <= 1  # the player turns round once
