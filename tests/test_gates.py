"""Shuttling gates (pathfollow/agents/controllers/shuttle.py and pf's `gate_timing`):
the model is learnt from observed positions and velocities alone, predicts the motion
it saw, and pf uses it where a gate holds the way."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pathfollow.agents.controllers.potential import (
    COSTLY_S,
    WATCH_STALLS,
    PfOptions,
    PotentialFieldController,
)
from pathfollow.agents.controllers.shuttle import ShuttleTracker, step_aside, threatening_shuttle
from pathfollow.episode.runner import run_episode
from pathfollow.experiments.worlds import resolve_world
from pathfollow.model.scenario import parse_scenario

DT = 1.0 / 60.0  # s


def shuttle_state(t: float, a: float, b: float, speed: float) -> tuple[float, float]:
    """Position along x and velocity of a point going back and forth from a to b."""
    length = b - a
    u = (speed * t) % (2.0 * length)
    return (a + u, speed) if u < length else (b - (u - length), -speed)


def watch(tracker: ShuttleTracker, seconds: float, y: float = 5.0) -> None:
    for k in range(round(seconds / DT) + 1):
        x, vx = shuttle_state(k * DT, 2.0, 8.0, 1.5)
        tracker.observe(np.array([[x, y]]), np.array([[vx, 0.0]]))


def test_a_shuttle_s_ends_are_learnt_and_its_motion_predicted() -> None:
    tracker = ShuttleTracker(1)
    watch(tracker, 3.0)  # out to 6.5 units, still heading on: no end known
    assert tracker.is_shuttle(0) and tracker.known_ends(0) == 0
    watch(tracker, 9.0)  # turned at 8 (t = 4 s) and back at 2 (t = 8 s)
    assert tracker.known_ends(0) == 2
    assert tracker.sweep(0) == (
        pytest.approx((2.0, 5.0), abs=0.05),
        pytest.approx((8.0, 5.0), abs=0.05),
    )
    ahead = np.array([0.5, 2.0, 4.5, 7.0])
    predicted = tracker.position_at(0, ahead)
    truth = [shuttle_state(9.0 + dt, 2.0, 8.0, 1.5)[0] for dt in ahead]
    assert predicted[:, 0] == pytest.approx(truth, abs=0.05)
    assert predicted[:, 1] == pytest.approx([5.0] * 4)


def test_an_obstacle_that_leaves_its_line_is_no_shuttle() -> None:
    tracker = ShuttleTracker(1)
    for k in range(120):  # a quarter circle: never on one line
        a = 0.5 * math.pi * k / 120
        tracker.observe(
            np.array([[10.0 + 5 * math.cos(a), 10.0 + 5 * math.sin(a)]]),
            np.array([[-math.sin(a), math.cos(a)]]),
        )
    assert not tracker.is_shuttle(0)


def test_a_gate_coming_at_the_follower_inside_its_sweep_is_a_threat_to_step_aside_from() -> None:
    tracker = ShuttleTracker(1)
    watch(tracker, 9.0)  # at x = 3.5, heading +x (towards the follower at x = 6)
    reach = [1.4]
    inside = (6.0, 5.3)
    assert threatening_shuttle(tracker, inside, (0.0, 0.0), 2.0, reach, [True]) == 0
    assert threatening_shuttle(tracker, inside, (0.0, 0.0), 2.0, reach, [False]) is None
    outrun = (5.0, 0.0)  # running ahead of it, faster than its 1.5 units/s
    assert threatening_shuttle(tracker, inside, outrun, 2.0, reach, [True]) is None
    behind = (2.5, 5.3)  # it moves away from here
    assert threatening_shuttle(tracker, behind, (0.0, 0.0), 2.0, reach, [True]) is None
    outside = (6.0, 7.0)
    assert threatening_shuttle(tracker, outside, (0.0, 0.0), 2.0, reach, [True]) is None
    first, second = step_aside(tracker, 0, inside)
    assert first == pytest.approx((0.0, 1.0)) and second == pytest.approx((0.0, -1.0))


GATE = """
[scenario]
name = "one_gate"
size = [20.0, 20.0]
[player]
position = [5.0, 18.0]
[follower]
position = [5.0, 2.0]
max_speed = 5.0
radius = 0.5
[[walls]]
polyline = [[0.0, 10.0], [3.9, 10.0]]
thickness = 0.6
[[walls]]
polyline = [[6.1, 10.0], [20.0, 10.0]]
thickness = 0.6
[[obstacles]]
circle = { radius = 0.9 }
path = [[5.0, 4.0], [5.0, 10.0]]
speed = 1.5
"""


def test_the_watchdog_makes_a_sweep_costly_for_a_while_after_repeated_stalls() -> None:
    import tomllib

    scenario = parse_scenario(tomllib.loads(GATE), "one_gate.toml")
    pf = PotentialFieldController()
    pf.reset(scenario, 0, np.random.default_rng(0))
    assert pf.shuttles is not None
    for k in range(round(9.0 / DT) + 1):  # 6 units at 1.5 units/s: both ends by t = 8 s
        t = k * DT
        y, vy = shuttle_state(t, 4.0, 10.0, 1.5)
        pf.shuttles.observe(np.array([[5.0, y]]), np.array([[0.0, vy]]))
    beside = (6.6, 7.0)
    for stall in range(WATCH_STALLS):
        assert pf._costly_sweeps(10.0) == []
        pf._watch_gates(beside, 10.0 + stall)
    (costly,) = pf._costly_sweeps(10.0 + WATCH_STALLS)
    assert costly[0] == 0
    assert pf._costly_sweeps(10.0 + WATCH_STALLS - 1 + COSTLY_S + 0.1) == []


@pytest.mark.parametrize("seed", [300195, 300021])
def test_pf_gets_past_the_gates_that_held_or_turned_it_away(seed: int) -> None:
    """Two generated gates-d3 worlds: with the gates learnt pf reaches far sooner than
    without (held for 54.9 s; sent round to the far door, 14.7 s), and at most 1.5x
    the time grid A* takes."""
    scenario = resolve_world("gen:gates:3", (), seed)
    learnt, _ = run_episode(scenario, "pf", seed)
    blind = PotentialFieldController(dataclasses.replace(PfOptions(), gate_timing=False))
    without, _ = run_episode(scenario, blind, seed)
    engine, _ = run_episode(scenario, "astar", seed)
    assert learnt.reached and without.reached and engine.reached
    assert learnt.time_to_target is not None and without.time_to_target is not None
    assert engine.time_to_target is not None
    assert learnt.time_to_target < 0.8 * without.time_to_target
    assert learnt.time_to_target <= 1.5 * engine.time_to_target


RACE = """
[scenario]
name = "race"
size = [20.0, 30.0]
time_limit = 40.0
[player]
position = [5.0, 28.0]
[follower]
position = [4.5, 2.0]
max_speed = 5.0
radius = 0.5
[[walls]]
polyline = [[0.0, 18.0], [3.9, 18.0]]
thickness = 0.6
[[walls]]
polyline = [[6.1, 18.0], [20.0, 18.0]]
thickness = 0.6
[[obstacles]]
circle = { radius = 0.9 }
path = [[5.0, 10.0], [5.0, 18.0]]
speed = 1.5
"""


def test_pf_overtakes_a_gate_going_to_its_door_instead_of_trailing_it() -> None:
    """The only door, and a gate ahead of the follower rolling into it at 1.5 units/s
    (fast enough to be left to the avoidance): with the gates judged by their motion
    pf goes round the gate and through the door first, as grid A* does; without, it
    trails the gate, is shut out and waits a whole cycle (10.4 s against 5.05 s)."""
    import tomllib

    scenario = parse_scenario(tomllib.loads(RACE), "race.toml")
    learnt, _ = run_episode(scenario, "pf", 0)
    blind = PotentialFieldController(dataclasses.replace(PfOptions(), gate_timing=False))
    without, _ = run_episode(scenario, blind, 0)
    engine, _ = run_episode(scenario, "astar", 0)
    times = [r.time_to_target for r in (learnt, without, engine)]
    assert all(r.reached for r in (learnt, without, engine)), times
    assert learnt.time_to_target is not None and without.time_to_target is not None
    assert engine.time_to_target is not None
    assert learnt.time_to_target <= 1.1 * engine.time_to_target, times
    assert learnt.time_to_target < 0.7 * without.time_to_target, times


def test_planning_sight_is_hidden_by_obstacles_in_the_way_only() -> None:
    """PlanningSight: the walls always hide the way; a moving obstacle only while it is
    flagged in the way (the flags are read at every query), and never from inside it."""
    from pathfollow.agents.controllers.sight import PlanningSight
    from pathfollow.base.geometry import Vec, point_segment_distance

    from helpers import GeometrySensing, scenario_from

    class WithObstacle(GeometrySensing):  # and an obstacle of reach 1.4 at (20, 30)
        def clear_path(self, a: Vec, b: Vec, obstacles: bool = True) -> bool:
            hit = obstacles and point_segment_distance((20.0, 30.0), a, b) < 1.4
            return not hit and super().clear_path(a, b, obstacles)

    scenario = scenario_from(walls=[{"box": {"center": [20.0, 10.0], "size": [2.0, 6.0]}}])
    flags = [False]
    sight = PlanningSight().look(WithObstacle(scenario), np.array([[20.0, 30.0]]), [1.4], flags)
    across = ((10.0, 30.0), (30.0, 30.0))
    assert sight.clear_path(*across)
    flags[0] = True
    assert not sight.clear_path(*across)
    assert sight.clear_path(*across, obstacles=False)
    assert sight.clear_path((20.0, 29.0), (30.0, 30.0))  # from inside its disc
    assert sight.clear_path((10.0, 31.5), (30.0, 31.5))  # passes 1.5 from its centre
    assert not sight.clear_path((10.0, 10.0), (30.0, 10.0))  # the wall
