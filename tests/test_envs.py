"""`pathfollow/Follow-v0`: Gymnasium's own checks, determinism by rollout, and
`ExpertPolicy` reproducing `pathfollow run` step for step."""

from __future__ import annotations

import warnings
from typing import Any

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
    positions = [env.episode.world.follower_pose(0)[0]]
    done, info = False, {}
    while not done:
        _, _, terminated, truncated, info = env.step(expert(env))
        positions.append(env.episode.world.follower_pose(0)[0])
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
    """PettingZoo's API test checks that `reset` takes `options` by passing
    `{"options": 1}`: the env takes exactly that probe as no options, and still refuses
    that key beside any other, and every other unknown key."""
    pytest.importorskip("pettingzoo")
    from pettingzoo.test import parallel_api_test

    from pathfollow.envs.squad import SquadEnv

    with pytest.raises(ValueError, match="unknown reset option 'options'"):
        SquadEnv().reset(seed=0, options={"options": 1, "boids": 0})
    with pytest.raises(ValueError, match="unknown reset option 'nosuch'"):
        SquadEnv().reset(seed=0, options={"nosuch": 1})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(SquadEnv(render_mode="rgb_array"), num_cycles=100)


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
    assert env.episode is not None and env.episode.reached


def test_the_scalar_cost_to_go_equals_the_array_one() -> None:
    from pathfollow.nav.navfield import NavigationField

    nav = NavigationField(load_scenario("complex").level, clearance=0.5)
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
        world, caster = World(scenario), RayCaster(scenario.level)
        for _ in range(20):
            for _ in range(7):
                world.step((0.0, 0.0))  # the obstacles move on
            w, h = scenario.size
            origin = (float(rng.uniform(0.5, w - 0.5)), float(rng.uniform(0.5, h - 0.5)))
            expected = world.ray_distances(origin, directions, 10.0)
            got = caster.cast(origin, directions, 10.0, world.obstacle_positions())
            assert np.allclose(got, expected, rtol=0.0, atol=1e-9), scenario.name


# ---------------------------------------------------------------- episode ends, options


def open_world(follower: list[float], **scenario: object) -> dict[str, object]:
    """A 30 x 30 world without walls or boids, the player standing at (15, 15)."""
    return {
        "scenario": {"name": "open", "size": [30.0, 30.0], "time_limit": 1.0, **scenario},
        "player": {"position": [15.0, 15.0]},
        "follower": {"position": follower, "reach_distance": 1.5},
        "flock": {"count": 0},
    }


def play_out(env: FollowEnv, action: tuple[float, float]) -> list[dict[str, object]]:
    """Every step's info of one episode that always takes `action`."""
    infos, done = [], False
    while not done:
        _, _, terminated, truncated, info = env.step(np.array(action, dtype=np.float32))
        infos.append(info)
        done = terminated or truncated
    return infos


def test_is_success_is_in_the_last_info_of_every_episode_by_the_documented_rule() -> None:
    from pathfollow.model.scenario import parse_scenario

    near, far = (
        parse_scenario(open_world([14.0, 15.0]), "near"),
        parse_scenario(open_world([2.0, 2.0]), "far"),
    )
    cases = [  # (world, mode, action, is_success)
        (near, "reach", (0.0, 0.0), True),  # terminated at once: reached
        (far, "reach", (0.0, 0.0), False),  # truncated at 1 s, never reached
        (near, "follow", (0.0, 0.0), True),  # in range the whole follow phase
        (near, "follow", (-1.0, 0.0), False),  # walks off: in range about 0.3 of it
        (far, "follow", (0.0, 0.0), False),  # never reached
    ]
    for scenario, mode, action, expected in cases:
        env = FollowEnv(scenario=scenario, mode=mode)
        env.reset(seed=0)
        infos = play_out(env, action)
        assert "is_success" not in infos[0] or len(infos) == 1
        assert all("is_success" not in info for info in infos[:-1])
        assert infos[-1]["is_success"] is expected, (scenario.name, mode, action)
        assert infos[-1]["reached"] is (scenario is near)


def test_reset_options_choose_one_episode_s_world_and_unknown_keys_are_refused() -> None:
    env = FollowEnv(scenario="moving")
    env.reset(seed=0)
    assert env.episode is not None and len(env.episode.flock.positions()) > 0
    env.reset(seed=0, options={"boids": 0, "max_episode_seconds": 0.05})
    assert len(env.episode.flock.positions()) == 0 and env.episode.step_limit == 3
    assert len(play_out(env, (0.0, 0.0))) == 3  # truncated at 0.05 s
    env.reset(seed=0, options={"family": "maze", "difficulty": 1})
    assert env.episode.scenario.name == "maze-d1"
    env.reset(seed=0, options={"scenario": "doorway"})
    assert env.episode.scenario.name == "doorway"
    env.reset(seed=0)  # options are for one episode: the constructor's world again
    assert env.episode.scenario.name == "moving" and len(env.episode.flock.positions()) > 0
    valid = "(valid: scenario, family, difficulty, boids, max_episode_seconds)"
    with pytest.raises(ValueError) as info:
        env.reset(seed=0, options={"seed": 3})
    assert str(info.value) == f"unknown reset option 'seed' {valid}"
    refused = {
        "reset option difficulty=7: must be 1, 2 or 3": {"family": "maze", "difficulty": 7},
        "reset option family='nosuch': not a level family": {"family": "nosuch"},
        "reset option boids=-1: must be None or an integer >= 0": {"boids": -1},
        "reset option max_episode_seconds=0: must be None": {"max_episode_seconds": 0},
        "reset option difficulty=3: applies to a family's worlds": {"difficulty": 3},
        "reset options scenario and family: give one, not both": {
            "scenario": "moving",
            "family": "maze",
        },
    }
    for message, options in refused.items():
        with pytest.raises(ValueError) as info:
            env.reset(seed=0, options=options)
        assert str(info.value).startswith(message), options


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"family": "nosuch"}, "family='nosuch': not a level family (valid: clutter, rooms,"),
        ({"family": "maze", "difficulty": 7}, "difficulty=7: must be 1, 2 or 3"),
        ({"difficulty": 0}, "difficulty=0: must be 1, 2 or 3"),
        ({"family": "maze", "difficulty": True}, "difficulty=True: must be 1, 2 or 3"),
        ({"boids": 2.5}, "boids=2.5: must be None or an integer >= 0"),
    ],
    ids=str,
)
def test_bad_world_arguments_are_refused_at_make_in_their_python_words(
    arguments: dict[str, object], message: str
) -> None:
    with pytest.raises(ValueError) as info:
        gym.make(ENV_ID, **arguments)
    assert str(info.value).startswith(message)
    assert "--" not in str(info.value)  # no command-line flag in a Python error


# ---------------------------------------------------------------- the squad env


def squad_env(**options: object) -> Any:
    pytest.importorskip("pettingzoo")
    from pathfollow.envs import squad_v0

    return squad_v0.parallel_env(**options)


def test_squad_reset_infos_have_follow_v0_s_keys_for_every_agent() -> None:
    env = squad_env()
    _, infos = env.reset(seed=0)
    _, single = FollowEnv(scenario="moving").reset(seed=0)
    assert set(infos) == set(env.possible_agents)
    world = env.episode.world
    for k, agent in enumerate(env.possible_agents):
        assert set(infos[agent]) == set(single)
        assert infos[agent]["t"] == 0.0 and infos[agent]["reached"] is False
        assert infos[agent]["distance"] == pytest.approx(
            np.hypot(*np.subtract(world.follower_positions()[k], world.target_of(k)))
        )
    assert len({infos[a]["distance"] for a in env.possible_agents}) == 3  # each its own


def test_squad_is_success_options_and_every_agent_s_last_info() -> None:
    env = squad_env()
    env.reset(seed=0, options={"max_episode_seconds": 0.05, "boids": 0})
    assert env.episode is not None and len(env.episode.flock.positions()) == 0
    steps, infos, truncs = 0, {}, {}
    while env.agents:
        actions = {a: np.zeros(2, dtype=np.float32) for a in env.agents}
        _, _, _, truncs, infos = env.step(actions)
        steps += 1
        if env.agents:
            assert all("is_success" not in info for info in infos.values())
    assert steps == 3 and all(truncs.values())
    assert {a: infos[a]["is_success"] for a in env.possible_agents} == dict.fromkeys(
        env.possible_agents, False
    )
    with pytest.raises(ValueError) as info:
        env.reset(seed=0, options={"family": "maze"})
    valid = "(valid: scenario, boids, max_episode_seconds)"
    assert str(info.value) == f"unknown reset option 'family' {valid}"
    with pytest.raises(ValueError, match="has 1 followers, this env's agents are 3"):
        env.reset(seed=0, options={"scenario": "moving"})
    with pytest.raises(ValueError, match=r"^max_episode_seconds=-1: must be None"):
        squad_env(max_episode_seconds=-1)


def test_squad_is_success_in_reach_mode_is_the_squad_s_reach() -> None:
    from pathfollow.model.scenario import parse_scenario

    raw = {
        "scenario": {"name": "at_slots", "size": [30.0, 30.0], "time_limit": 5.0},
        "player": {"position": [15.0, 15.0]},
        "followers": [
            {"position": [13.4, 15.0], "offset": [-1.6, 0.0], "reach_distance": 0.8},
            {"position": [16.6, 15.0], "offset": [1.6, 0.0], "reach_distance": 0.8},
        ],
        "flock": {"count": 0},
    }
    env = squad_env(scenario=parse_scenario(raw, "at_slots.toml"))
    env.reset(seed=0)
    _, _, terms, _, infos = env.step({a: np.zeros(2, dtype=np.float32) for a in env.agents})
    assert all(terms.values()) and env.agents == []
    assert [infos[a]["is_success"] for a in env.possible_agents] == [True, True]


def test_the_squad_env_renders_every_member_as_follow_v0_does() -> None:
    env = squad_env(render_mode="rgb_array")
    assert env.metadata["render_modes"] == ["rgb_array", "human"]
    assert env.render() is None  # nothing to draw before a reset
    env.reset(seed=0)
    pixels = env.render()
    assert pixels is not None and pixels.dtype == np.uint8 and pixels.shape == (800, 800, 3)
    colours, counts = np.unique(pixels.reshape(-1, 3), axis=0, return_counts=True)
    background = tuple(colours[np.argmax(counts)])
    world, scale = env.episode.world, 20.0
    height = pixels.shape[0]
    at = [
        tuple(pixels[int(height - y * scale), int(x * scale)])
        for x, y in world.follower_positions()
    ]
    assert background not in at and len(set(at)) == 3  # three followers, three colours
    env.step({a: np.ones(2, dtype=np.float32) for a in env.agents})
    assert not np.array_equal(env.render(), pixels)  # the picture follows the world
    human = squad_env(render_mode="human")  # SDL's dummy video driver: nothing shows
    human.reset(seed=0)
    assert human.render() is None
    human.close()
    assert squad_env().render() is None  # no render mode
    for make in (squad_env, FollowEnv):
        with pytest.raises(ValueError) as info:
            make(render_mode="ansi")
        assert str(info.value) == "render_mode='ansi': must be None, 'rgb_array' or 'human'"


def test_supersuit_makes_the_squad_a_vector_env_of_real_observations() -> None:
    ss = pytest.importorskip("supersuit")
    env = squad_env(max_episode_seconds=0.05)
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 2, num_cpus=0)
    assert vec.num_envs == 6  # 2 copies x 3 agents
    obs, infos = vec.reset(seed=0)
    assert obs.shape == (6, env.layout.size) and obs.dtype == np.float32
    for copy in (0, 1):  # ConcatVecEnv seeds its copies seed + i
        own, _ = squad_env(max_episode_seconds=0.05).reset(seed=copy)
        assert np.array_equal(obs[3 * copy : 3 * copy + 3], np.stack(list(own.values())))
    assert len(infos) == 6 and all(set(i) == {"t", "distance", "reached"} for i in infos)
    low, high = env.bounds
    for _ in range(3):
        obs, rewards, terms, truncs, infos = vec.step(np.ones((6, 2), dtype=np.float32))
        assert obs.shape == (6, env.layout.size) and rewards.shape == terms.shape == (6,)
        assert np.isfinite(obs).all() and (obs >= low).all() and (obs <= high).all()
    assert truncs.all() and not terms.any()  # the third step is the 0.05 s limit...
    assert all(info["is_success"] is False for info in infos)  # ...seen as an episode end
    velocity = env.layout.slices()["velocity"]
    assert all(np.abs(info["terminal_observation"][velocity]).max() > 0.1 for info in infos)
    assert (obs[:, velocity] == 0.0).all()  # and the copies started afresh, standing
    vec.close()


def test_pyproject_silences_pettingzoo_s_import_warning_and_nothing_else(
    pytester: pytest.Pytester,
) -> None:
    """Importing pettingzoo.test under pytest warns that PettingZoo's old env creation
    API is deprecated (its api_test imports connect_four_v3 for doctest fixtures):
    pyproject's filterwarnings ignores exactly that, so a test run shows no warning,
    while every other DeprecationWarning still shows."""
    import json
    import tomllib
    from pathlib import Path

    pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
    filters = tomllib.loads(pyproject.read_text())["tool"]["pytest"]["ini_options"].get(
        "filterwarnings", []
    )
    pytester.makepyprojecttoml(
        f"[tool.pytest.ini_options]\nfilterwarnings = {json.dumps(filters)}\n"
    )
    pytester.makepyfile(
        """
        import warnings

        def test_the_squad_env_beside_pettingzoo_s_tests():
            import numpy as np
            import pettingzoo.test
            from pathfollow.envs import squad_v0

            env = squad_v0.parallel_env()
            env.reset(seed=0)
            env.step({a: np.zeros(2, dtype=np.float32) for a in env.agents})

        def test_another_deprecation():
            warnings.warn("still shown", DeprecationWarning)
        """
    )
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-p", "no:xdist")
    result.assert_outcomes(passed=2, warnings=1)
    assert "still shown" in result.stdout.str()
    assert "old environment creation API" not in result.stdout.str()


def envs_md_block(containing: str) -> str:
    """The one Python block of docs/envs.md that contains `containing`."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "docs" / "envs.md").read_text()
    blocks = [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if containing in b]
    assert len(blocks) == 1, containing
    return blocks[0]


def test_the_docs_reset_options_example_runs_as_written() -> None:
    namespace: dict[str, Any] = {}
    exec(envs_md_block("options={"), namespace)
    assert namespace["env"].episode.scenario.name == "doorway"
    assert namespace["obs"].shape == (42,)


def test_the_docs_supersuit_example_runs_as_written() -> None:
    pytest.importorskip("supersuit")
    namespace: dict[str, Any] = {}
    exec(envs_md_block("supersuit"), namespace)
    assert namespace["obs"].shape == (6, 46) and namespace["obs"].dtype == np.float32
    assert np.isfinite(namespace["obs"]).all() and namespace["rewards"].shape == (6,)
    assert namespace["picture"].shape == (800, 800, 3)


def test_rgb_array_draws_each_episode_s_own_world() -> None:
    """A family env draws a new world at every reset; the picture is of that world."""
    env = FollowEnv(family="maze", difficulty=1, boids=0, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    env.reset(seed=1)
    fresh = FollowEnv(family="maze", difficulty=1, boids=0, render_mode="rgb_array")
    fresh.reset(seed=1)
    assert np.array_equal(env.render(), fresh.render())
    assert not np.array_equal(env.render(), first)
