"""`pf` where the way is not what the static walls say: a door a
slow gate keeps shut is not the way (the live field), a follower pressed against a
wall end is not held there (the home step), and boxes are avoided by the discs that
cover them, not by their bounding circle."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pathfollow.agents.controllers.avoidance import covering_discs
from pathfollow.agents.controllers.potential import PfOptions, PotentialFieldController
from pathfollow.episode.runner import run_episode
from pathfollow.experiments.families import generate
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.model.scenario import Scenario
from pathfollow.model.types import BoxShape, CircleShape

from helpers import scenario_from

WALL = 0.6  # units: thickness of the dividing wall


def two_rooms(gate: dict[str, object]) -> Scenario:
    """A 30 x 20 world split by a wall at x = 15 with a near door (y 2-5) on the
    straight line from the follower to the player and a far door (y 15-18), and one
    gate obstacle."""
    walls = [
        {"polyline": [[15.0, a], [15.0, b]], "thickness": WALL}
        for a, b in ((0.0, 2.0), (5.0, 15.0), (18.0, 20.0))
    ]
    return scenario_from(
        scenario={"name": "two_rooms", "size": [30.0, 20.0], "time_limit": 40.0},
        player={"position": [27.0, 3.0]},
        follower={"position": [3.0, 3.0]},
        walls=walls,
        obstacles=[gate],
    )


SHUT = {"box": {"size": [WALL, 6.0]}, "path": [[15.0, 4.5], [15.0, 3.5]], "speed": 0.2}


def test_a_door_a_slow_gate_keeps_shut_is_not_the_way() -> None:
    scenario = two_rooms(SHUT)  # the gate covers the near door all episode
    pf, _ = run_episode(scenario, "pf", 0)
    astar, _ = run_episode(scenario, "astar", 0)
    static = PotentialFieldController(dataclasses.replace(PfOptions(), live_field=False))
    blind, _ = run_episode(scenario, static, 0)
    assert astar.reached and astar.time_to_target is not None
    assert pf.reached and pf.time_to_target is not None
    assert pf.time_to_target <= 1.05 * astar.time_to_target, (pf.time_to_target, astar)
    # Without the live field the static cost-to-go keeps sending it to the shut door.
    assert not blind.reached or (blind.time_to_target or 0.0) > 1.5 * pf.time_to_target


def test_the_live_field_leaves_fast_crossers_to_local_avoidance() -> None:
    # A gate that sweeps through the door at 3.5 units/s is gone again by the time the
    # follower arrives: pf must not detour round it by the far door.
    scenario = two_rooms(
        {"box": {"size": [WALL, 3.4]}, "path": [[15.0, 9.5], [15.0, 3.5]], "speed": 3.5}
    )
    pf, _ = run_episode(scenario, "pf", 0)
    far, _ = run_episode(two_rooms(SHUT), "astar", 0)  # the far door's route
    assert pf.reached and pf.time_to_target is not None and far.time_to_target is not None
    assert pf.time_to_target < far.time_to_target - 1.0, (pf.time_to_target, far)
    assert pf.obstacle_contacts == 0


def test_a_follower_at_a_wall_end_is_not_held_there() -> None:
    # This maze's route turns round a wall end where the follower used to end up pressed
    # closer than its clearance, see nothing, head for the player and stay (150 s).
    world = generate("maze", 0, 2)
    result, _ = run_episode(world.scenario, "pf", 0)
    bound = lower_bound_time(world.scenario)
    assert result.reached and result.time_to_target is not None and bound is not None
    assert result.time_to_target <= 1.1 * bound, (result.time_to_target, bound)


@pytest.mark.parametrize(
    "shape",
    [BoxShape((2.6, 1.6), 0.0), BoxShape((0.6, 6.0), 0.7), BoxShape((1.0, 1.0), 0.3)],
)
def test_covering_discs_hold_the_box_and_are_tighter_than_its_circle(shape: BoxShape) -> None:
    discs = covering_discs(shape)
    rng = np.random.default_rng(0)
    w, h = shape.size
    c, s = math.cos(shape.angle), math.sin(shape.angle)
    for u, v in rng.uniform(-0.5, 0.5, size=(2000, 2)) * (w, h):
        x, y = u * c - v * s, u * s + v * c  # a point of the box, in world axes
        assert any(math.hypot(x - dx, y - dy) <= r + 1e-9 for dx, dy, r in discs)
    if max(w, h) > 1.5 * min(w, h):
        assert max(r for _, _, r in discs) < 0.8 * shape.bounding_radius
    assert covering_discs(CircleShape(1.5)) == [(0.0, 0.0, 1.5)]


def test_intercept_meets_a_walking_target_and_leaves_a_standing_one() -> None:
    from pathfollow.agents.controllers.intercept import LEAD_S, intercept_point

    f, p, v, speed = (0.0, 0.0), (10.0, 0.0), (0.0, 1.0), 5.0
    q = intercept_point(f, p, v, speed)
    t = (q[1] - p[1]) / v[1]  # the target's time to get there
    assert 0.0 < t <= LEAD_S
    if t < LEAD_S:  # uncapped: the pursuer arrives at the same moment
        assert math.dist(f, q) == pytest.approx(speed * t)
    assert intercept_point(f, p, (0.0, 0.0), speed) == p
    assert intercept_point(f, p, (20.0, 0.0), speed) == p  # it outruns the pursuer


def test_pf_heads_off_a_player_walking_across_its_way() -> None:
    # An open field; the player walks across the follower's line of sight: lead pursuit
    # gets there sooner than heading for where the player is now.
    scenario = scenario_from(
        scenario={"name": "cross", "size": [40.0, 40.0], "time_limit": 30.0},
        player={"position": [30.0, 5.0], "path": [[30.0, 5.0], [30.0, 35.0]], "speed": 3.0},
        follower={"position": [5.0, 20.0]},
    )
    lead, _ = run_episode(scenario, "pf", 0)
    pursue = PotentialFieldController(dataclasses.replace(PfOptions(), intercept=False))
    behind, _ = run_episode(scenario, pursue, 0)
    assert lead.reached and behind.reached
    assert lead.time_to_target is not None and behind.time_to_target is not None
    assert lead.time_to_target < behind.time_to_target - 0.2, (lead, behind)
