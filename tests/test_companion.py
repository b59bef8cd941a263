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
