"""The paper's controllers: `pf` reaches, escapes traps, stays clear and repeats itself;
`pf-paper` follows the text (largest beta wins among visible boids of its ring)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pathfollow.agents.controllers import make_controller
from pathfollow.agents.controllers.potential import PAPER, PfOptions, PotentialFieldController
from pathfollow.episode.runner import Episode, run_episode
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.model.scenario import bundled_scenarios, load_scenario

from helpers import scenario_from

SEEDS = range(10)
PENETRATION_BOUND = 0.1  # units


@pytest.mark.parametrize("boids", [70, 90])
def test_pf_reaches_every_bundled_scenario(bundled_path: Path, boids: int) -> None:
    scenario = load_scenario(bundled_path, [f"flock.count={boids}"])
    for seed in SEEDS:  # a follow-mode file too ends at the reach: the rest is follow's
        result, _ = run_episode(scenario, "pf", seed, stop_on_reach=True)
        where = f"{scenario.name} seed {seed} boids {boids}"
        assert result.reached, f"{where}: not reached, {result.final_distance:.2f} away"
        assert not result.tunnelled, where
        assert result.max_penetration <= PENETRATION_BOUND, (
            f"{where}: penetration {result.max_penetration:.3f} into {result.penetration_into}"
        )


@pytest.mark.parametrize("name", ["u_trap", "long_wall"])
def test_traps_are_escaped_near_the_lower_bound(name: str) -> None:
    scenario = load_scenario(name)
    bound = lower_bound_time(scenario)
    assert bound is not None
    for seed in (0, 1, 2):
        result, _ = run_episode(scenario, "pf", seed)
        assert result.reached and result.time_to_target is not None
        assert result.time_to_target <= 1.3 * bound, f"seed {seed}: {result.time_to_target:.2f}"


def test_time_is_within_1_3_of_the_lower_bound_where_the_player_stands() -> None:
    for path in bundled_scenarios():
        scenario = load_scenario(path)
        bound = lower_bound_time(scenario)
        if bound is None or scenario.doors:  # the bound takes every door open: no yardstick
            continue
        times = [run_episode(scenario, "pf", seed)[0].time_to_target for seed in (0, 1, 2)]
        assert all(t is not None for t in times), scenario.name
        mean = sum(t for t in times if t is not None) / len(times)
        assert mean <= 1.3 * bound, f"{scenario.name}: {mean:.2f} s vs bound {bound:.2f} s"


def test_direct_and_pf_paper_stall_where_pf_escapes() -> None:
    """The trap is real: without departures from the paper the follower stays caught."""
    scenario = load_scenario("u_trap", ["scenario.time_limit=20"])
    for name in ("direct", "pf-paper"):
        result, _ = run_episode(scenario, name, 0)
        assert not result.reached, name


@pytest.mark.parametrize("controller", ["pf", "pf-paper"])
def test_deterministic_per_seed(controller: str) -> None:
    scenario = load_scenario("moving", ["scenario.time_limit=6"])
    _, a = run_episode(scenario, controller, 5, record_trace=True)
    _, b = run_episode(scenario, controller, 5, record_trace=True)
    step = next((i for i, (x, y) in enumerate(zip(a.rows, b.rows, strict=True)) if x != y), None)
    assert step is None, f"traces differ first at step {step}"


def test_different_seeds_give_different_flocks() -> None:
    scenario = load_scenario("complex")
    first = Episode.start(scenario, "pf", 1).flock.positions()
    second = Episode.start(scenario, "pf", 2).flock.positions()
    assert not np.array_equal(first, second)


def test_moving_blocks_are_avoided() -> None:
    """In the corridor and the moving field pf makes fewer obstacle contacts than the
    same controller without its moving-obstacle avoidance."""
    blind = dataclasses.replace(PfOptions(), avoid_moving=False)
    with_avoid = without = 0
    for name in ("corridor", "moving"):
        scenario = load_scenario(name)
        for seed in range(5):
            with_avoid += run_episode(scenario, "pf", seed)[0].obstacle_contacts
            ctrl = PotentialFieldController(blind, name="pf-blind")
            without += run_episode(scenario, ctrl, seed)[0].obstacle_contacts
    assert without > 0  # the scenarios do put blocks in the way
    assert with_avoid < without


def test_stall_recovery_rescues_the_largest_beta_rule_in_the_u_trap() -> None:
    scenario = load_scenario("u_trap", ["scenario.time_limit=30"])
    beta = dataclasses.replace(PfOptions(), cost_to_go=False)
    stuck = dataclasses.replace(beta, stall_recovery=False)
    rescued, _ = run_episode(scenario, PotentialFieldController(beta, name="beta"), 0)
    caught, _ = run_episode(scenario, PotentialFieldController(stuck, name="stuck"), 0)
    assert rescued.reached
    assert not caught.reached


def test_rings_classify_by_distance_to_the_player() -> None:
    ctrl = make_controller("pf")
    assert isinstance(ctrl, PotentialFieldController)
    ctrl.reset(scenario_from(), 0, np.random.default_rng(0))
    rings = ctrl.ring(np.array([0.0, 4.99, 5.0, 29.99, 30.0, 100.0]))
    assert rings.tolist() == [0, 0, 1, 5, 6, 6]


def test_paper_variant_takes_the_largest_beta_among_visible_ring_boids() -> None:
    """Follower B at the origin side, player C beyond a wall; of three visible boids in
    B's ring or closer, the one with the largest angle at B wins; a boid behind the
    wall (larger beta but hidden) and one in an outer ring are not eligible."""
    scenario = scenario_from(
        player={"position": [30.0, 20.0]},
        follower={"position": [10.0, 20.0]},
        walls=[{"box": {"center": [20.0, 20.0], "size": [2.0, 12.0]}}],
    )
    ep = Episode.start(scenario, PotentialFieldController(PAPER, name="pf-paper"), 0)
    ctrl = ep.controllers[0]
    assert isinstance(ctrl, PotentialFieldController)
    f, p = (10.0, 20.0), (30.0, 20.0)
    boids = np.array(
        [
            [14.0, 24.0],  # beta 45 deg, ring of |A-C| = 16.5 -> 3, visible
            [12.0, 26.0],  # beta ~71.6 deg, ring 3, visible: the winner
            [10.0, 23.0],  # beta 90 deg, |A-C| = 20.2 -> ring 4 (follower's ring 4), visible
            [25.0, 16.0],  # behind the wall: hidden
            [0.0, 40.0],  # beta 116 deg but |A-C| = 36 -> outside the field: ineligible
        ]
    )
    angles = [
        math.degrees(
            math.acos(
                ((b[0] - f[0]) * (p[0] - f[0]) + (b[1] - f[1]) * (p[1] - f[1]))
                / (math.dist(b, f) * math.dist(p, f))
            )
        )
        for b in boids.tolist()
    ]
    assert angles[2] > angles[1] > angles[0]
    chosen = ctrl._largest_beta_boid(boids, ep.world, f, p)
    assert chosen == 2  # same ring as the follower (4) counts as "in its ring or closer"
    assert ctrl.ring(math.dist(boids[4], p)) > ctrl.ring(math.dist(f, p))
