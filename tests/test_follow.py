"""Follow mode: the player is a body, followers arrive and keep station, and
the follow metrics say so. The bounds are checked from the trace positions alone
(`trace_measures`), not from the project's own numbers."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from pathfollow.agents.arrival import arrive
from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Vec
from pathfollow.episode.runner import run_episode
from pathfollow.model.scenario import Scenario, load_scenario
from pathfollow.sim.world import World
from pathfollow.testing import audit_trace

from helpers import GeometrySensing, scenario_from

CONTROLLERS = ["pf", "astar", "astar-orca", "dpc"]
CONTACT_TOLERANCE = 0.05  # units a follower may press into the player's body


def trace_measures(scenario: Scenario, rows: list[tuple[float, ...]]) -> dict[str, float]:
    """The issue's bounds, from a single follower's trace rows alone."""
    a = np.array(rows)
    t, player, follower, velocity = a[:, 0], a[:, 1:3], a[:, 3:5], a[:, 5:7]
    f = scenario.followers[0]
    d = np.hypot(*(follower - player).T)
    reached = np.flatnonzero(d <= f.arrival_distance("follow"))
    assert reached.size, "never reached the player"
    after = slice(int(reached[0]), None)
    in_range = float(np.mean(d[after] <= f.range_distance))
    speed = np.hypot(*velocity.T)
    moving = (speed[1:] > 0.2) & (speed[:-1] > 0.2)
    dots = np.sum(velocity[1:] * velocity[:-1], axis=1)
    cos = dots / np.maximum(speed[1:] * speed[:-1], 1e-12)
    sharp = moving & (cos < 0.5)  # more than 60 degrees
    minutes = (t[-1] - t[int(reached[0])]) / 60.0
    standing = np.hypot(*np.diff(player, axis=0).T) < 1e-12
    still_for = np.zeros(len(t))
    for k in range(1, len(t)):
        still_for[k] = still_for[k - 1] + (t[k] - t[k - 1]) if standing[k - 1] else 0.0
    resting = still_for >= 1.0
    resting[: int(reached[0]) + 1] = False
    return {
        "min_gap": float(np.min(d)) - f.radius - scenario.player.radius,
        "in_range": in_range,
        "sharp_per_min": float(np.sum(sharp[int(reached[0]) :])) / max(minutes, 1e-9),
        "rest_speed": float(np.mean(speed[resting])) if resting.any() else 0.0,
    }


def follow_run(scenario: Scenario, controller: str) -> tuple[Any, dict[str, float]]:
    result, recorder = run_episode(scenario, controller, 0, mode="follow", record_trace=True)
    return result, trace_measures(scenario, recorder.rows)


@pytest.mark.parametrize("name", ["moving", "complex"])
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_followers_come_to_rest_beside_a_standing_player(name: str, controller: str) -> None:
    scenario = dataclasses.replace(load_scenario(name), time_limit=60.0)
    result, m = follow_run(scenario, controller)
    assert m["min_gap"] >= -CONTACT_TOLERANCE, m
    assert m["in_range"] >= 0.95, m
    assert m["rest_speed"] <= 0.2, m
    # The project's own numbers agree with the trace.
    assert result.follow_in_range == pytest.approx(m["in_range"], abs=0.01)
    assert result.min_player_gap == pytest.approx(m["min_gap"], abs=1e-9)


def patrol_crossed_by_a_blocker() -> Scenario:
    """A loop round a block that a moving disc crosses, in a world of our own."""
    return scenario_from(
        scenario={"name": "patrol_x", "size": [36.0, 36.0], "time_limit": 45.0},
        player={
            "position": [8.0, 8.0],
            "speed": 2.0,
            "path": [[28.0, 8.0], [28.0, 28.0], [8.0, 28.0]],
            "loop": True,
        },
        follower={"position": [3.0, 3.0]},
        walls=[{"box": {"center": [18.0, 18.0], "size": [10.0, 10.0]}}],
        obstacles=[{"circle": {"radius": 1.0}, "path": [[31.5, 3.0], [31.5, 33.0]], "speed": 1.5}],
    )


def walk_that_ends_standing() -> Scenario:
    return scenario_from(
        scenario={"name": "walk_stop", "size": [40.0, 30.0], "time_limit": 40.0},
        player={"position": [5.0, 25.0], "speed": 2.5, "path": [[20.0, 25.0], [34.0, 6.0]]},
        follower={"position": [3.0, 5.0]},
        walls=[{"polyline": [[14.0, 5.0], [14.0, 20.0]], "thickness": 0.6}],
    )


@pytest.mark.parametrize("world", [patrol_crossed_by_a_blocker, walk_that_ends_standing])
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_walking_with_the_player_is_smooth(world: Any, controller: str) -> None:
    scenario = world()
    result, m = follow_run(scenario, controller)
    assert m["sharp_per_min"] <= 30.0, m
    assert m["min_gap"] >= -CONTACT_TOLERANCE, m
    assert m["in_range"] >= 0.9, m
    assert m["rest_speed"] <= 0.2, m
    assert not result.tunnelled


def test_a_follower_cannot_push_or_enter_the_player() -> None:
    scenario = scenario_from(
        scenario={"name": "ram", "size": [20.0, 20.0]},
        player={"position": [10.0, 10.0]},
        follower={"position": [4.0, 10.0], "max_speed": 20.0},
    )
    world = World(scenario)
    closest = math.inf
    for _ in range(120):  # 2 s straight at the player at 20 units/s
        world.step((20.0, 0.0))
        closest = min(closest, math.dist(world.follower_pose(0)[0], world.player_position))
        assert world.player_position == (10.0, 10.0)  # a script, not pushed
    assert closest >= 1.0 - CONTACT_TOLERANCE
    assert world.player_contacts == 1


def test_the_audit_finds_overlap_with_the_player_from_the_trace() -> None:
    scenario = dataclasses.replace(load_scenario("moving"), time_limit=20.0)
    _, recorder = run_episode(scenario, "direct", 0, mode="follow", record_trace=True)
    audit = audit_trace(scenario, recorder, 0)
    assert audit.max_player_overlap <= CONTACT_TOLERANCE
    # A doctored trace with the follower on the player's centre is caught.
    rows = [(*r[:3], r[1], r[2], *r[5:]) for r in recorder.rows]
    recorder.rows = rows
    assert audit_trace(scenario, recorder, 0).max_player_overlap == pytest.approx(1.0)


def test_reach_mode_still_ends_at_the_first_reach_and_follow_runs_on() -> None:
    scenario = load_scenario("moving")
    reach, _ = run_episode(scenario, "pf", 0)
    follow, _ = run_episode(scenario, "pf", 0, mode="follow")
    assert reach.mode == "reach" and reach.sim_time == reach.time_to_target
    assert follow.mode == "follow" and follow.sim_time == pytest.approx(scenario.time_limit)
    assert reach.follow_in_range is None and follow.follow_in_range is not None


def test_a_pausing_player_stands_at_each_waypoint() -> None:
    player = {
        "position": [10.0, 10.0],
        "speed": 2.0,
        "pause": 3.0,
        "path": [[14.0, 10.0], [14.0, 14.0]],
    }
    scenario = scenario_from(player=player)
    script = scenario.player.script()
    assert script.position(1.0) == pytest.approx((12.0, 10.0))
    assert script.position(2.5) == (14.0, 10.0) and script.velocity(2.5) == (0.0, 0.0)
    assert script.position(4.9) == (14.0, 10.0)
    assert script.position(6.0) == pytest.approx((14.0, 12.0))  # walking on after 3 s
    looped = dataclasses.replace(scenario.player, loop=True).script()
    back = 14.0 - math.sqrt(2.0)  # 1 s (2 units) down the diagonal home after two pauses
    assert looped.position(2.0 + 3.0 + 2.0 + 3.0 + 1.0) == pytest.approx((back, back))


def test_a_squad_walks_with_the_player_in_its_formation_slots() -> None:
    from pathfollow.model.scenario import parse_scenario

    raw = {
        "scenario": {"name": "squad_follow", "size": [36.0, 36.0], "time_limit": 40.0},
        "player": {
            "position": [8.0, 8.0],
            "speed": 2.0,
            "path": [[28.0, 8.0], [28.0, 28.0], [8.0, 28.0]],
            "loop": True,
        },
        "followers": [
            {"position": [3.0, 3.0], "offset": [-1.5, -1.5], "reach_distance": 0.6},
            {"position": [3.0, 6.0], "offset": [1.5, -1.5], "reach_distance": 0.6},
        ],
        "walls": [{"box": {"center": [18.0, 18.0], "size": [10.0, 10.0]}}],
    }
    scenario = parse_scenario(raw, "squad.toml")
    result, _ = run_episode(scenario, "pf", 0, mode="follow")
    assert result.follow_in_range is not None and result.follow_in_range >= 0.95
    assert result.min_player_gap is not None and result.min_player_gap >= -CONTACT_TOLERANCE
    assert result.sharp_turns_per_min is not None and result.sharp_turns_per_min <= 30.0
    assert all(m["follow_in_range"] >= 0.95 for m in result.followers)


def test_follow_expectations_fail_with_the_measured_value() -> None:
    from pathfollow.testing import run_and_check

    with pytest.raises(AssertionError, match="no follow phase"):
        run_and_check(load_scenario("moving"), "pf", 0, min_follow_in_range=0.5)  # reach mode
    scenario = dataclasses.replace(load_scenario("follow_patrol"), time_limit=15.0)
    with pytest.raises(AssertionError, match=r"heading reversals a minute while moving"):
        run_and_check(scenario, "pf", 0, max_heading_reversals_per_min=-1.0)
    run_and_check(scenario, "pf", 0)  # the file's own bounds hold


@pytest.mark.parametrize(
    ("follower", "key", "reason"),
    [
        ({"position": [35.5, 35.0]}, "follower.position", "starts overlapping the player"),
        (
            {"position": [5.0, 5.0], "reach_distance": 0.9},
            "follower.reach_distance",
            "can never be reached",
        ),
        (
            {"position": [5.0, 5.0], "follow_distance": 0.6},
            "follower.follow_distance",
            "inside the player's body",
        ),
    ],
)
def test_the_player_body_rules(follower: dict[str, Any], key: str, reason: str) -> None:
    from pathfollow.model.scenario import ScenarioError

    with pytest.raises(ScenarioError, match=f"{key}: .*{reason}"):
        scenario_from(follower=follower)


def test_bench_mode_follow_writes_the_follow_metrics(tmp_path: Any) -> None:
    from pathfollow.experiments import bench
    from pathfollow.experiments.bench.results import read_results

    jobs = bench.plan(["follow_stop_start"], ["pf", "astar"], [0], 2, 0, "ideal", "follow")
    summary = bench.run_bench(jobs, tmp_path, 1)
    rows = read_results(tmp_path / "results.csv")
    assert {r["mode"] for r in rows} == {"follow"} and {r["mode_override"] for r in rows} == {
        "follow"
    }
    assert all(r["follow_in_range"] is not None for r in rows)
    assert all(g["follow_in_range_mean"] is not None for g in summary)
    import json

    pairs = json.loads((tmp_path / "paired.json").read_text())
    assert {p["metric"] for p in pairs} == {
        "time",
        "follow_in_range",
        "band_share",
        "blocking_share",
    }


def test_run_mode_flag_switches_the_episode_from_the_command_line() -> None:
    import json
    import os
    import subprocess
    import sys

    def run(*args: str) -> dict[str, Any]:
        env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
        proc = subprocess.run(
            [sys.executable, "-m", "pathfollow", "run", *args, "--json"],
            capture_output=True,
            text=True,
            env=env,
            timeout=300,
        )
        assert proc.returncode == 0, proc.stderr
        out: dict[str, Any] = json.loads(proc.stdout)
        return out

    follow = run("moving", "--mode", "follow", "--time-limit", "12")
    assert follow["mode"] == "follow" and follow["sim_time"] == pytest.approx(12.0)
    assert follow["follow_in_range"] is not None and follow["follow_in_range"] >= 0.95
    reach = run("follow_stop_start", "--mode", "reach")  # a follow file run to its reach
    assert reach["mode"] == "reach" and reach["sim_time"] == reach["time_to_target"]
    assert reach["follow_in_range"] is None


def test_followers_holding_beyond_their_reach_distance_arrive_and_are_measured() -> None:
    """Follow distances beyond the reach distance: each member arrives in range, has
    its own follow figures, and the squad's figures are the aggregate of all of them
    (worst in-range share and lag, mean distance), computed here from the members."""
    from pathfollow.model.scenario import parse_scenario

    raw = {
        "scenario": {"name": "far_squad", "size": [36.0, 36.0], "time_limit": 15.0},
        "player": {
            "position": [8.0, 8.0],
            "speed": 1.5,
            "path": [[28.0, 8.0], [28.0, 28.0], [8.0, 28.0]],
            "loop": True,
        },
        "followers": [
            {"position": [3.0, 3.0], "follow_distance": 3.0, "reach_distance": 1.2},
            {"position": [3.0, 8.0], "follow_distance": 4.5, "reach_distance": 1.2},
            {"position": [8.0, 3.0], "follow_distance": 6.0, "reach_distance": 1.5},
        ],
        "walls": [{"box": {"center": [18.0, 18.0], "size": [8.0, 8.0]}}],
    }
    scenario = parse_scenario(raw, "far_squad.toml")
    result, recorder = run_episode(scenario, "pf", 0, mode="follow", record_trace=True)
    assert result.reached
    members = result.followers
    for f, m in zip(scenario.followers, members, strict=True):
        assert m["reached"], m
        assert f.follow_distance is not None
        assert m["follow_in_range"] is not None and m["follow_in_range"] >= 0.9
        # it holds near its own follow distance, never inside its reach distance
        assert m["follow_mean_distance"] == pytest.approx(f.follow_distance, abs=0.75)
        assert m["follow_max_lag"] is not None
    assert result.follow_in_range == min(m["follow_in_range"] for m in members)
    assert result.follow_max_lag == max(m["follow_max_lag"] for m in members)
    assert result.follow_mean_distance == pytest.approx(
        sum(m["follow_mean_distance"] for m in members) / len(members)
    )
    # the squad reached when every member was first in range at once, from the trace
    rows = np.array(recorder.rows)
    columns = recorder.columns
    t = rows[:, 0]
    player = rows[:, 1:3]
    within = np.ones(len(rows), dtype=bool)
    for i, f in enumerate(scenario.followers):
        x, y = f"follower{i}_x", f"follower{i}_y"
        pos = rows[:, [columns.index(x), columns.index(y)]]
        assert f.follow_distance is not None
        arrival = max(f.reach_distance, f.follow_distance + 1.0)
        d = np.hypot(*(pos - player).T)
        within &= d <= arrival
        assert not (d <= f.reach_distance).any()  # the old rule would never have arrived
    assert result.time_to_target == t[np.flatnonzero(within)[0]]


def test_a_follower_that_never_arrives_still_has_follow_figures() -> None:
    """A follower that cannot reach the player is measured over the whole episode: not
    reached, never in range, its lag the whole episode."""
    raw = {
        "scenario": {"name": "walled_off", "size": [30.0, 30.0], "time_limit": 3.0},
        "player": {"position": [25.0, 15.0]},
        "follower": {"position": [5.0, 15.0]},
        "walls": [{"box": {"center": [15.0, 15.0], "size": [1.0, 30.0]}}],
    }
    result, _ = run_episode(scenario_from(**raw), "direct", 0, mode="follow")
    assert not result.reached and result.time_to_target is None
    assert result.follow_in_range == 0.0
    assert result.follow_max_lag == pytest.approx(result.sim_time)
    assert result.follow_mean_distance is not None and result.follow_mean_distance > 10.0
    assert result.followers[0]["follow_in_range"] == 0.0


def _arrival_obs(
    scenario: Scenario, follower: Vec, player: Vec, player_velocity: Vec
) -> Observation:
    """An observation of follower 0 at `follower` with the target at `player`."""
    return Observation(
        t=0.0,
        follower=np.array(follower, dtype=np.float64),
        follower_velocity=np.zeros(2),
        player=np.array(player, dtype=np.float64),
        player_velocity=np.array(player_velocity, dtype=np.float64),
        obstacles=np.zeros((0, 2)),
        obstacle_velocities=np.zeros((0, 2)),
        boids=np.zeros((0, 2)),
        sensing=GeometrySensing(scenario),
        others=np.zeros((0, 2)),
        index=0,
    )


def test_a_follower_with_a_wall_behind_it_steps_aside_from_a_player_walking_at_it() -> None:
    wall = scenario_from(walls=[{"polyline": [[10.0, 0.0], [10.0, 40.0]], "thickness": 0.5}])
    # The wall's face is at x = 10.25; the follower (radius 0.5) stands against it, the
    # player walks at it along -x, 1.2 units away with a follow distance of 2.
    obs = _arrival_obs(wall, (10.8, 20.0), (12.0, 20.0), (-3.0, 0.2))
    vx, vy = arrive(obs, (0.0, 0.0), 5.0, 2.0)
    assert abs(vx) < 1e-9 and vy < -1.0  # across the line, away from where the player heads
    free = scenario_from()
    back = arrive(_arrival_obs(free, (10.8, 20.0), (12.0, 20.0), (-3.0, 0.0)), (0, 0), 5.0, 2.0)
    assert back[0] < -3.0 and abs(back[1]) < 1e-9  # with room behind: straight back


def test_within_the_follow_distance_a_hidden_target_is_never_closed_on() -> None:
    block = scenario_from(walls=[{"box": {"center": [11.0, 20.0], "size": [0.4, 0.4]}}])
    obs = _arrival_obs(block, (10.0, 20.0), (11.8, 20.0), (0.0, 0.0))  # the block between
    assert not obs.sensing.clear_path((10.0, 20.0), (11.8, 20.0))
    assert arrive(obs, (5.0, 0.0), 5.0, 2.0) == (0.0, 0.0)  # would close in: holds
    assert arrive(obs, (0.0, 5.0), 5.0, 2.0) == (0.0, 5.0)  # round the block: stands


@pytest.mark.parametrize(("aside", "blocks"), [(0.0, True), (5.0, False)])
def test_a_follower_standing_in_the_walking_players_way_is_counted_as_blocking(
    aside: float, blocks: bool
) -> None:
    from pathfollow.episode.runner import Episode

    scenario = scenario_from(
        scenario={"name": "way", "size": [40.0, 40.0], "mode": "follow", "time_limit": 8.0},
        player={"position": [10.0, 20.0], "path": [[20.0, 20.0], [30.0, 20.0]], "speed": 3.0},
        follower={"position": [20.0, 20.0 + aside], "follow_distance": 2.0},
    )
    ep = Episode.start(scenario, "pf", seed=0)
    while not ep.finished:
        ep.step(commands=[(0.0, 0.0)])  # it stands where it is, whatever comes
    result = ep.result()
    walking_s = 20.0 / 3.0
    assert result.blocking_share is not None and result.blocking_time is not None
    assert result.blocking_share == pytest.approx(result.blocking_time / walking_s, rel=0.02)
    if blocks:  # from 3 units short of it on (the player's body then shoves it along)
        assert result.blocking_time >= 1.0 - 0.05
    else:
        assert result.blocking_time == 0.0
    assert result.sight_share == 1.0  # no wall between them, ever


def test_a_follower_ahead_of_the_walking_player_steps_across_its_line() -> None:
    open_room = scenario_from()
    # The player at (10, 20) walks along +x at 2 units/s; the follower stands 2 ahead,
    # 0.3 left of its line (radii added 1.0): it steps further left, out of the way.
    obs = _arrival_obs(open_room, (12.0, 20.3), (10.0, 20.0), (2.0, 0.0))
    _, vy = arrive(obs, (0.0, 0.0), 5.0, 2.0, clearance=1.0)
    _, vy_without = arrive(obs, (0.0, 0.0), 5.0, 2.0)  # the arrival law alone
    assert vy > vy_without + 0.5  # across the line, on the side it was on
    # Well to the side of the line, or behind the player: nothing to make way for.
    beside = _arrival_obs(open_room, (12.0, 22.0), (10.0, 20.0), (2.0, 0.0))
    assert arrive(beside, (0.0, 0.0), 5.0, 2.0, clearance=1.0) == arrive(
        beside, (0.0, 0.0), 5.0, 2.0
    )
    behind = _arrival_obs(open_room, (8.0, 20.0), (10.0, 20.0), (2.0, 0.0))
    assert arrive(behind, (0.0, 0.0), 5.0, 2.0, clearance=1.0) == arrive(
        behind, (0.0, 0.0), 5.0, 2.0
    )
