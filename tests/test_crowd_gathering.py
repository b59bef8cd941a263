"""Crowds gather: a crowd of `pf` (or `flowfield`) members walks through a door and
comes to rest packed round the player, as the batched brain decides for all at once
(agents/crowd.py), with the physics' audit intact."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from pathfollow.episode.runner import Episode
from pathfollow.model.scenario import parse_scenario

COUNT = 200
RADIUS = 0.4
FOLLOW = 1.5


def gathering_world(controller: str) -> dict[str, Any]:
    """A 60 x 40 hall split by a wall with a 3-wide door, a crowd on one side in a box,
    the player standing in the open on the other."""
    return {
        "scenario": {
            "name": "gather",
            "size": [60.0, 40.0],
            "time_limit": 36.0,
            "mode": "follow",
            "seed": 11,
        },
        "player": {"position": [42.0, 22.0]},
        "crowds": [
            {
                "count": COUNT,
                "region": {"center": [14.0, 20.0], "size": [14.0, 24.0]},
                "radius": RADIUS,
                "max_speed": 4.0,
                "follow_distance": FOLLOW,
                "controller": controller,
            }
        ],
        "walls": [
            {"box": {"center": [26.0, 9.25], "size": [1.0, 18.5]}},
            {"box": {"center": [26.0, 30.75], "size": [1.0, 18.5]}},
        ],
    }


@pytest.mark.parametrize("controller", ["pf", "flowfield"])
def test_a_crowd_gathers_packed_round_the_player(controller: str) -> None:
    scenario = parse_scenario(gathering_world(controller), "gather.toml")
    episode = Episode.start(scenario)
    assert [b.name for b in episode.brains] == [controller]  # one batched decision
    while not episode.finished:
        episode.step()
    result = episode.result()
    positions = episode.world.positions_array()
    player = np.array(episode.world.player_position)
    packing = RADIUS * math.sqrt(COUNT / 0.5) + FOLLOW  # units
    within = np.hypot(*(positions - player).T) <= packing
    assert within.mean() >= 0.95
    assert not result.tunnelled
    assert result.max_follower_overlap <= 0.05
    assert result.player_contacts == 0 or result.min_player_gap > -0.05
