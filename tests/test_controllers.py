"""Every registered controller: the common contract, determinism; the comparators
`astar` and `dpc` reach the player everywhere; `astar` replans around a blocker."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pathfollow.agents.controllers import controller_names, make_controller
from pathfollow.agents.controllers.astar import AStarController
from pathfollow.agents.controllers.dpc import LINK_RADIUS, build_chain
from pathfollow.base.errors import InputError
from pathfollow.episode.runner import Episode, run_episode
from pathfollow.model.scenario import load_scenario

from helpers import GeometrySensing, scenario_from


@pytest.mark.parametrize("name", controller_names())
def test_common_contract(name: str) -> None:
    """reset, then act gives a finite 2-vector within the speed limit, on every map kind."""
    for scenario_name in ("moving", "complex", "walking_player"):
        ep = Episode.start(load_scenario(scenario_name), name, 0)
        limit = ep.scenario.followers[0].max_speed
        assert ep.controllers[0].name == name
        for _ in range(90):
            command = ep.controllers[0].act(ep.observe(0))
            vx, vy = (float(c) for c in command)
            assert math.isfinite(vx) and math.isfinite(vy)
            assert math.hypot(vx, vy) <= limit * (1 + 1e-9) + 1e-9 or name == "direct"
            ep.step(commands=[command])
        hints = ep.controllers[0].debug()
        assert set(hints) <= {"waypoint", "force"}


@pytest.mark.parametrize("name", controller_names())
def test_deterministic_per_seed(name: str) -> None:
    scenario = load_scenario("moving", ["scenario.time_limit=5"])
    _, a = run_episode(scenario, name, 3, record_trace=True)
    _, b = run_episode(scenario, name, 3, record_trace=True)
    step = next((i for i, (x, y) in enumerate(zip(a.rows, b.rows, strict=True)) if x != y), None)
    assert step is None and len(a.rows) == len(b.rows), f"{name}: traces differ at step {step}"


@pytest.mark.parametrize("boids", [70, 90])
def test_dpc_reaches_every_bundled_scenario(bundled_path: Path, boids: int) -> None:
    """dpc chains boids, so each seed is another run: ten of them per flock size."""
    scenario = load_scenario(bundled_path, [f"flock.count={boids}"])
    for seed in range(10):  # a follow-mode file too ends at the reach
        result, _ = run_episode(scenario, "dpc", seed, stop_on_reach=True)
        where = f"dpc {scenario.name} seed {seed} boids {boids}"
        assert result.reached, f"{where}: {result.final_distance:.2f} away at the end"
        assert not result.tunnelled, where


def test_astar_reaches_every_bundled_scenario(bundled_path: Path) -> None:
    """astar never reads the boids, so the seed (which only moves them) changes nothing:
    one run per world, and a second seed to show it is the same run."""
    scenario = load_scenario(bundled_path)
    result, rec = run_episode(scenario, "astar", 0, record_trace=True)
    assert result.reached, f"astar {scenario.name}: {result.final_distance:.2f} away at the end"
    assert not result.tunnelled
    if scenario.name == "corridor":  # moving obstacles, and no [vary]
        _, other = run_episode(scenario, "astar", 1, record_trace=True)
        assert other.rows == rec.rows


def test_astar_replans_around_a_block_that_closes_its_path() -> None:
    """Two gaps in a wall; the follower starts nearer the lower one, and a block slides
    into the lower gap while the follower heads for it. astar must replan and cross
    through the upper gap."""
    scenario = scenario_from(
        scenario={"name": "blocker", "size": [40.0, 20.0], "time_limit": 30.0},
        player={"position": [35.0, 6.0]},
        follower={"position": [5.0, 6.0]},
        walls=[
            {"polyline": [[20.0, 0.0], [20.0, 3.5]], "thickness": 1.0},
            {"polyline": [[20.0, 7.5], [20.0, 12.5]], "thickness": 1.0},
            {"polyline": [[20.0, 16.5], [20.0, 20.0]], "thickness": 1.0},
        ],
        obstacles=[{"box": {"size": [1.2, 4.0]}, "path": [[17.0, 5.5], [20.0, 5.5]], "speed": 1.2}],
    )
    first = AStarController()
    ep = Episode.start(scenario, first, 0)
    first.act(ep.observe(0))
    assert any(19.0 < x < 21.0 and y < 7.5 for x, y in first.waypoints), "first plan: lower gap"
    controller = AStarController()
    result, rec = run_episode(scenario, controller, 0, record_trace=True)
    assert result.reached and not result.tunnelled
    crossing = [
        row for a, row in zip(rec.rows, rec.rows[1:], strict=False) if a[3] < 20.0 <= row[3]
    ]
    assert crossing, "never crossed the wall"
    assert crossing[0][4] > 12.5, f"crossed at y = {crossing[0][4]:.2f}, through the blocked gap"
    assert len(controller.replan_ms) > 1


def test_astar_goes_straight_when_it_sees_the_player() -> None:
    ep = Episode.start(scenario_from(), "astar", 0)
    vx, vy = ep.controllers[0].act(ep.observe(0))
    assert math.atan2(vy, vx) == pytest.approx(math.atan2(30.0, 30.0))
    assert math.hypot(vx, vy) == pytest.approx(ep.scenario.followers[0].max_speed)


def test_dpc_chain_links_are_visible_within_radius_and_progress() -> None:
    scenario = scenario_from(
        player={"position": [30.0, 20.0]},
        follower={"position": [10.0, 20.0]},
        walls=[{"box": {"center": [20.0, 20.0], "size": [2.0, 12.0]}}],
        flock={"count": 0},
    )
    world = GeometrySensing(scenario)  # a fake: no physics world behind it
    boids = np.array(
        [
            [13.0, 24.0],
            [16.0, 27.5],
            [20.0, 28.0],
            [24.0, 27.0],
            [27.0, 23.0],
            [25.0, 14.0],
            [40.0, 40.0],
        ]
    )
    f, p = (10.0, 20.0), (30.0, 20.0)
    chain = build_chain(boids, world, f, p, 0.5)
    assert chain, "no chain around the wall"
    previous = f
    for link in chain:
        assert math.dist(previous, link) <= LINK_RADIUS
        assert world.clear_path(previous, link)
        assert math.dist(link, p) < math.dist(previous, p)
        previous = link
    assert world.clear_path(chain[-1], p)  # the chain ends where the player is in sight
    assert (25.0, 14.0) not in chain  # hidden behind the wall from every earlier link


def test_pf_decides_from_an_observation_and_a_fake_sensing() -> None:
    """pf driven with no physics world: it seeks the player in sight, and steers to a
    boid round the wall when the wall hides the player."""
    from pathfollow.agents.observation import Observation, Sensing

    scenario = scenario_from(
        player={"position": [30.0, 20.0]},
        follower={"position": [10.0, 20.0]},
        walls=[{"box": {"center": [20.0, 20.0], "size": [2.0, 12.0]}}],
        flock={"count": 0},
    )

    def observe(f: tuple[float, float], boids: np.ndarray, sensing: Sensing) -> Observation:
        zero = np.zeros(2)
        return Observation(
            t=0.0,
            follower=np.array(f),
            follower_velocity=zero,
            player=np.array([30.0, 20.0]),
            player_velocity=zero,
            obstacles=np.empty((0, 2)),
            obstacle_velocities=np.empty((0, 2)),
            boids=boids,
            sensing=sensing,
        )

    sensing = GeometrySensing(scenario)
    ctrl = make_controller("pf")
    ctrl.reset(scenario, 0, np.random.default_rng(0))
    vx, vy = ctrl.act(observe((30.0, 30.0), np.empty((0, 2)), sensing))
    assert vx == pytest.approx(0.0, abs=1e-9) and vy < 0.0  # straight down at the player
    boid = (20.0, 28.5)  # above the wall's end, in sight of both
    vx, vy = ctrl.act(observe((10.0, 20.0), np.array([boid]), sensing))
    assert sensing.queries > 0
    assert vy > 0.0, f"pf did not turn toward the boid above the wall: {(vx, vy)}"


def test_the_registry_is_the_table_of_controllers(monkeypatch: pytest.MonkeyPatch) -> None:
    """One table (model/controller_names.py): every name this installation can run is
    made as its entry's class, under its own name, and an unavailable one names the
    extra that installs it."""
    from pathfollow.agents import controllers
    from pathfollow.model.controller_names import CONTROLLER_NAMES, CONTROLLERS, available

    assert controller_names() == sorted(n for n in CONTROLLER_NAMES if available(n))
    for name in controller_names():
        made = make_controller(name)
        assert type(made).__name__ == CONTROLLERS[name].cls and made.name == name
    monkeypatch.delitem(controllers._REGISTRY, "astar-orca", raising=False)
    with pytest.raises(InputError, match=r"astar-orca needs the optional extra: .*\[orca\]"):
        make_controller("astar-orca")


def test_registry_rejects_unknown_names() -> None:
    valid = r"valid: astar, (astar-orca, )?direct, dpc, flowfield, pf, pf-paper"
    with pytest.raises(InputError, match=valid):
        make_controller("nope")
