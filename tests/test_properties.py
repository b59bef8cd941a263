"""Property tests: random wall layouts under random and absurd commands.

Whatever the layout and however hard the follower is driven, its centre never enters
or crosses a wall, its state stays finite, and a non-finite command is refused before
it reaches the physics.
"""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from pathfollow.sim.world import CommandError, World
from pathfollow.testing.checks import centre_hits, overlap

from helpers import box_wall, coord, layout, polyline_wall

magnitude = st.sampled_from([0.0, 1.0, 5.0, 1e3, 1e9, 1e300])
command = st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), magnitude).map(
    lambda c: (c[0] * c[2], c[1] * c[2])
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    walls=st.lists(st.one_of(polyline_wall, box_wall), min_size=1, max_size=6),
    start=st.tuples(coord, coord).map(list),
    speed=st.sampled_from([1.0, 5.0, 20.0, 60.0]),
    dt=st.sampled_from([1.0 / 60.0, 1.0 / 30.0, 1.0 / 15.0]),
    commands=st.lists(command, min_size=1, max_size=8),
)
def test_random_layouts_never_tunnel(
    walls: list[dict[str, Any]],
    start: list[float],
    speed: float,
    dt: float,
    commands: list[tuple[float, float]],
) -> None:
    scenario = layout(walls, start, dt, follower={"max_speed": speed})
    assume(scenario is not None)
    world = World(scenario)
    for k in range(120):
        before = world.follower_pose(0)[0]
        world.step(commands[k % len(commands)])
        after = world.follower_pose(0)[0]
        assert all(math.isfinite(v) for v in (*after, *world.follower_pose(0)[1]))
        assert not world.step_tunnelled, f"tunnelled at step {k + 1}"
        assert centre_hits(scenario, before, after) is None, f"centre in a wall at step {k + 1}"
        # Overlap stays well below the radius: the circle never sinks into a wall.
        assert overlap(scenario, after, []) < 0.5 * scenario.followers[0].radius


@given(bad=st.sampled_from([math.nan, math.inf, -math.inf]), other=st.floats(-10, 10))
def test_non_finite_command_is_refused(bad: float, other: float) -> None:
    scenario = layout([], [5.0, 5.0], 1.0 / 60.0)
    world = World(scenario)
    for cmd in ((bad, other), (other, bad)):
        with pytest.raises(CommandError, match="finite"):
            world.step(cmd)
    assert world.steps == 0 and world.follower_pose(0)[0] == (5.0, 5.0)
