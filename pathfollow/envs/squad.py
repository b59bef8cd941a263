"""`pathfollow.envs.squad_v0`: a squad as a PettingZoo `ParallelEnv`, one agent per follower.

Agent `follower_k` drives `followers[k]` of the scenario: its action, observation and
reward are those of `pathfollow/Follow-v0` (follow_env.py) for its own follower and
its own target (the player, or its formation slot), and its observation ends with its
mates' relative positions (`mates`, over `ray_range`). Squad spacing applies to the
agents' commands as it does to controllers'. In reach mode the episode ends for every
agent at once when the squad has reached (every follower within reach of its target at
the same moment); it is truncated at the time limit. Every agent's info has `t`,
`distance` (its follower to its own target) and `reached` (the squad's) at reset and on
every step, and `is_success` on its last step (`SuccessCount`: in reach mode the
squad reached; in follow mode the agent's own in-range share after the squad's first
reach). `reset(options=...)` takes SQUAD_RESET_OPTIONS (envs/options.py);
`render_mode` is Follow-v0's ("rgb_array", "human"). `parallel_env(...)` makes one;
without a `scenario` it is the bundled `moving` world with a squad of three in slots
beside the player.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from pettingzoo import ParallelEnv

from pathfollow.envs.follow_env import (
    CONTACT_PENALTY,
    PENETRATION_PENALTY,
    REACH_BONUS,
    PolicySlot,
    SuccessCount,
    command_from,
    contact_count,
    cost_to_go,
    in_range,
    in_range_reward,
)
from pathfollow.envs.observation import Layout, observe
from pathfollow.envs.options import (
    PETTINGZOO_API_PROBE,
    SQUAD_RESET_OPTIONS,
    WorldChoice,
    check_boids,
    check_seconds,
    checked_options,
    scenario_of,
)
from pathfollow.envs.view import RENDER_FPS, RENDER_MODES, EnvView, check_render_mode
from pathfollow.episode.runner import Episode
from pathfollow.model.scenario import Scenario, bundled_scenarios, parse_scenario
from pathfollow.nav.navfield import NavigationField
from pathfollow.nav.raycast import RayCaster

SQUAD_STARTS = ((0.0, 0.0), (1.3, 0.0), (0.0, 1.3))  # units beside the file's follower
SQUAD_SLOTS = ((-1.6, 0.0), (1.6, 0.0), (0.0, -1.6))  # units from the player


def default_squad() -> Scenario:
    """The bundled `moving` world with its follower turned into a squad of three."""
    path = next(p for p in bundled_scenarios() if p.stem == "moving")
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    base = raw.pop("follower")
    x, y = base["position"]
    raw["followers"] = [
        {**base, "position": [x + dx, y + dy], "offset": list(slot), "reach_distance": 0.8}
        for (dx, dy), slot in zip(SQUAD_STARTS, SQUAD_SLOTS, strict=True)
    ]
    return parse_scenario(raw, str(path))


class SquadEnv(ParallelEnv[str, np.ndarray, np.ndarray]):
    """A squad of learned followers, one agent each; see the module doc."""

    metadata = {  # noqa: RUF012
        "name": "pathfollow_squad_v0",
        "render_modes": list(RENDER_MODES),
        "render_fps": RENDER_FPS,
    }

    def __init__(
        self,
        scenario: str | Path | Scenario | None = None,
        mode: str = "reach",
        rays: int = 16,
        ray_range: float = 10.0,
        k_obstacles: int = 4,
        boids: int | None = None,
        max_episode_seconds: float | None = None,
        render_mode: str | None = None,
    ) -> None:
        if mode not in ("reach", "follow"):
            raise ValueError(f"mode must be reach or follow, got {mode!r}")
        check_render_mode(render_mode)
        check_boids(boids)
        check_seconds(max_episode_seconds)
        base = default_squad() if scenario is None else scenario_of(scenario)
        self.choice = WorldChoice(base, None, 2, boids, max_episode_seconds)
        self.mode = mode
        self.render_mode = render_mode
        self.view = EnvView(render_mode)
        n = len(base.followers)
        self.possible_agents = [f"follower_{k}" for k in range(n)]
        self.agents: list[str] = []
        self.layout = Layout(rays=rays, ray_range=ray_range, k_obstacles=k_obstacles, mates=n - 1)
        self.bounds = self.layout.bounds()
        self.directions = self.layout.directions()
        self._observation_space = gym.spaces.Box(*self.bounds, dtype=np.float32)
        self._action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.episode: Episode | None = None
        self._seed_rng = np.random.default_rng()

    def observation_space(self, agent: str) -> gym.spaces.Space[Any]:
        return self._observation_space

    def action_space(self, agent: str) -> gym.spaces.Space[Any]:
        return self._action_space

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """A new episode: of `seed` (else one drawn from the env's generator), in the
        constructor's world or the one `options` chooses for this episode (keys:
        SQUAD_RESET_OPTIONS, a scenario with as many followers as there are agents;
        ValueError for any other; PETTINGZOO_API_PROBE counts as none)."""
        if options == PETTINGZOO_API_PROBE:  # the API test's probe: no options
            options = None
        choice = self.choice.updated(checked_options(options, SQUAD_RESET_OPTIONS))
        n = len(self.possible_agents)
        assert choice.scenario is not None
        if len(choice.scenario.followers) != n:
            raise ValueError(
                f"reset option scenario={choice.scenario.name!r}: has "
                f"{len(choice.scenario.followers)} followers, this env's agents are {n}"
            )
        if seed is not None:
            self._seed_rng = np.random.default_rng(seed)
        episode_seed = seed if seed is not None else int(self._seed_rng.integers(2**31))
        world = choice.world(episode_seed)
        ep = Episode.start(world, [PolicySlot() for _ in range(n)], episode_seed, self.mode)
        self.episode = ep
        self.caster = RayCaster(ep.scenario.level)
        self.agents = list(self.possible_agents)
        self.navs = [
            NavigationField(ep.scenario.level, clearance=f.radius) for f in ep.scenario.followers
        ]
        self.to_go = [cost_to_go(nav, ep.world, k) for k, nav in enumerate(self.navs)]
        self.contacts = contact_count(ep.world)
        self.counts = [SuccessCount(self.mode) for _ in self.possible_agents]
        if self.render_mode == "human":
            self.render()
        return self._observations(), self._infos()

    def step(
        self, actions: dict[str, np.ndarray]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        ep = self.episode
        if ep is None or not self.agents:
            raise RuntimeError("call reset() before step()")
        fixed = {
            k: command_from(actions[agent], ep.scenario.followers[k].max_speed)
            for k, agent in enumerate(self.possible_agents)
        }
        was_reached = ep.reached
        ep.step(fixed=fixed)
        newly = ep.reached and not was_reached
        world = ep.world
        contacts = contact_count(world)
        shared = -CONTACT_PENALTY * (contacts - self.contacts) / len(self.agents)
        self.contacts = contacts
        rewards = {}
        for k, agent in enumerate(self.possible_agents):
            f = ep.scenario.followers[k]
            r = shared - PENETRATION_PENALTY * world.step_penetrations[k]
            if self.mode == "follow":
                r += in_range_reward(world, k, f.keep_distance, ep.reached)
            else:
                to_go = cost_to_go(self.navs[k], world, k)
                r += (self.to_go[k] - to_go) / f.max_speed + (REACH_BONUS if newly else 0.0)
                self.to_go[k] = to_go
            rewards[agent] = r
        for k, count in enumerate(self.counts):
            count.record(ep.reached, in_range(world, k, ep.scenario.followers[k].keep_distance))
        terminated = ep.reached and self.mode == "reach"
        truncated = not terminated and ep.out_of_time
        observations = self._observations()
        infos = self._infos()
        terminations = {a: terminated for a in self.agents}
        truncations = {a: truncated for a in self.agents}
        if terminated or truncated:
            for k, agent in enumerate(self.possible_agents):
                infos[agent]["is_success"] = self.counts[k].success(ep.reached)
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def render(self) -> np.ndarray | None:
        """The world now, the whole squad in it (envs/view.py): an (H, W, 3) uint8 array
        in rgb_array mode, None in human mode (shown in a window) or without one."""
        return self.view.render(self.episode)

    def close(self) -> None:
        """Shut the human window, if one is open."""
        self.view.close()

    def _infos(self) -> dict[str, dict[str, Any]]:
        """Each agent's `t`, `distance` (units, its follower to its own target) and
        `reached` (the squad's), as Follow-v0's info."""
        assert self.episode is not None
        ep = self.episode
        world = ep.world
        positions = world.follower_positions()
        return {
            agent: {
                "t": world.t,
                "distance": math.dist(positions[k], world.target_of(k)),
                "reached": ep.reached,
            }
            for k, agent in enumerate(self.possible_agents)
            if agent in self.agents
        }

    def _observations(self) -> dict[str, np.ndarray]:
        assert self.episode is not None
        return {
            agent: observe(self.episode, k, self.layout, self.directions, self.bounds, self.caster)
            for k, agent in enumerate(self.possible_agents)
        }


def parallel_env(**options: Any) -> SquadEnv:
    """A new squad environment (PettingZoo's `parallel_env` convention)."""
    return SquadEnv(**options)
