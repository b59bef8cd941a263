"""`pathfollow/Follow-v0` (issue 16): Gymnasium's own checks, determinism by rollout, and
`ExpertPolicy` reproducing `pathfollow run` step for step."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from pathfollow.envs import ENV_ID, ExpertPolicy, FollowEnv  # noqa: E402
from pathfollow.episode.runner import run_episode  # noqa: E402
from pathfollow.model.scenario import load_scenario  # noqa: E402


@pytest.mark.parametrize(
    "options", [{"scenario": "moving"}, {"family": "gates", "difficulty": 2}], ids=str
)
def test_gymnasium_check_env_passes_without_warnings(options: dict[str, object]) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning of the checker fails the test
        env = gym.make(ENV_ID, **options)
        check_env(env.unwrapped, skip_render_check=True)


def test_rgb_array_render_is_a_picture_of_the_world() -> None:
    env = FollowEnv(scenario="moving", render_mode="rgb_array")
    env.reset(seed=0)
    pixels = env.render()
    assert pixels is not None and pixels.dtype == np.uint8 and pixels.shape == (800, 800, 3)
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 4  # walls, player, follower...


def rollout(env: FollowEnv, seed: int, actions: np.ndarray) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, _, terminated, truncated, _ = env.step(a)
        out.append(obs)
        if terminated or truncated:
            break
    return out


def test_the_same_seed_and_actions_give_bit_identical_observations() -> None:
    actions = np.random.default_rng(7).uniform(-1, 1, size=(300, 2)).astype(np.float32)
    env = FollowEnv(scenario="moving", controller_features=True)
    first = rollout(env, 11, actions)
    second = rollout(FollowEnv(scenario="moving", controller_features=True), 11, actions)
    assert len(first) == len(second) > 100
    assert all(np.array_equal(a, b) for a, b in zip(first, second, strict=True))
    other = rollout(env, 12, actions)  # another seed: another [vary] world and flock
    assert not np.array_equal(first[0], other[0])


@pytest.mark.parametrize(
    ("name", "controller", "mode"),
    [("moving", "pf", "reach"), ("complex", "astar", "reach"), ("follow_patrol", "pf", "follow")],
)
def test_expert_policy_reproduces_pathfollow_run_step_for_step(
    name: str, controller: str, mode: str
) -> None:
    scenario = load_scenario(name)
    env = FollowEnv(scenario=scenario, mode=mode)
    env.reset(seed=5)
    expert = ExpertPolicy(controller)
    expert.reset(env)
    assert env.episode is not None
    positions = [env.episode.world.follower_position]
    done, info = False, {}
    while not done:
        _, _, terminated, truncated, info = env.step(expert(env))
        positions.append(env.episode.world.follower_position)
        done = terminated or truncated
    result, recorder = run_episode(scenario, controller, 5, record_trace=True, mode=mode)
    assert positions == [(row[3], row[4]) for row in recorder.rows]
    assert info["result"]["time_to_target"] == result.time_to_target
    assert info["result"]["path_length"] == result.path_length


def test_progress_reward_pays_for_getting_closer_and_reach_terminates() -> None:
    env = FollowEnv(scenario="doorway", boids=0)
    env.reset(seed=0)
    expert = ExpertPolicy("pf")
    expert.reset(env)
    total, steps, terminated, info = 0.0, 0, False, {}
    while not terminated:
        _, reward, terminated, truncated, info = env.step(expert(env))
        total += reward
        steps += 1
        assert not truncated
    bound = info["lower_bound"]
    # Progress sums to the cost-to-go covered (to the player's centre, on the grid)
    # over max speed: of the order of the bound (to the reach disc), plus the bonus.
    assert bound is not None and info["result"]["reached"]
    assert 0.5 * bound < total - 1.0 < 1.2 * bound
    env.reset(seed=0)
    _, backwards, _, _, _ = env.step(np.array([-1.0, -1.0], dtype=np.float32))
    assert backwards < 0.0  # walking away from the player costs


def test_bad_actions_are_refused() -> None:
    env = FollowEnv(scenario="moving")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="2 finite numbers"):
        env.step(np.array([np.nan, 0.0]))


def test_the_squad_env_passes_pettingzoo_s_parallel_api_test() -> None:
    pytest.importorskip("pettingzoo")
    from pettingzoo.test import parallel_api_test

    from pathfollow.envs import squad_v0

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(squad_v0.parallel_env(), num_cycles=100)


def test_squad_agents_see_their_mates_and_end_together() -> None:
    pytest.importorskip("pettingzoo")
    from pathfollow.envs import squad_v0
    from pathfollow.model.scenario import parse_scenario

    raw = {
        "scenario": {"name": "open_squad", "size": [30.0, 30.0], "time_limit": 30.0},
        "player": {"position": [25.0, 25.0]},
        "followers": [
            {"position": [4.0, 4.0], "offset": [-1.6, 0.0], "reach_distance": 0.8},
            {"position": [4.0, 7.0], "offset": [1.6, 0.0], "reach_distance": 0.8},
        ],
        "flock": {"count": 0},
    }
    env = squad_v0.parallel_env(scenario=parse_scenario(raw, "open.toml"))
    obs, _ = env.reset(seed=0)
    single = FollowEnv(scenario=parse_scenario(raw, "open.toml")).observation_space.shape
    assert obs["follower_0"].shape[0] == single[0] + 2  # one mate's dx, dy
    mate = env.layout.slices()["mates"]
    # follower_1 is 3 units above follower_0: dy / ray_range = 0.3
    assert obs["follower_0"][mate] == pytest.approx([0.0, 0.3], abs=1e-6)
    steps, done = 0, False
    while not done:
        assert env.episode is not None
        world = env.episode.world
        actions = {}
        for k, agent in enumerate(env.possible_agents):
            (fx, fy), (tx, ty) = world.follower_positions()[k], world.target_of(k)
            d = max(np.hypot(tx - fx, ty - fy), 1e-9)
            actions[agent] = np.array([(tx - fx) / d, (ty - fy) / d], dtype=np.float32)
        _, rewards, terms, truncs, _ = env.step(actions)
        assert all(np.isfinite(r) for r in rewards.values())
        steps += 1
        done = any(terms.values()) or any(truncs.values())
    assert all(terms.values()) and not any(truncs.values()) and env.agents == []
    assert env.episode is not None and env.episode.reached()


def test_the_scalar_cost_to_go_equals_the_array_one() -> None:
    from pathfollow.nav.navfield import NavigationField

    nav = NavigationField(load_scenario("complex"), clearance=0.5)
    nav.to((31.0, 31.0))
    points = np.random.default_rng(1).uniform(-1.0, 41.0, size=(500, 2))
    array = nav.cost(points)
    scalar = [nav.cost_at((float(x), float(y))) for x, y in points]
    assert np.array_equal(array, np.array(scalar))  # inf where the array has inf too


def test_the_compiled_range_finder_answers_as_pymunk() -> None:
    import math

    from pathfollow.experiments.families import generate
    from pathfollow.nav.raycast import RayCaster
    from pathfollow.sim.world import World

    worlds = [load_scenario(n) for n in ("complex", "moving", "corridor", "u_trap")]
    worlds += [generate(f, 1, 2).scenario for f in ("maze", "clutter", "sweepers", "crowds")]
    angles = np.arange(16) * (2.0 * math.pi / 16)
    directions = np.column_stack((np.cos(angles), np.sin(angles)))
    rng = np.random.default_rng(0)
    for scenario in worlds:
        world, caster = World(scenario), RayCaster(scenario)
        for _ in range(20):
            for _ in range(7):
                world.step((0.0, 0.0))  # the obstacles move on
            w, h = scenario.size
            origin = (float(rng.uniform(0.5, w - 0.5)), float(rng.uniform(0.5, h - 0.5)))
            expected = world.ray_distances(origin, directions, 10.0)
            got = caster.cast(origin, directions, 10.0, world.obstacle_positions())
            assert np.allclose(got, expected, rtol=0.0, atol=1e-9), scenario.name
