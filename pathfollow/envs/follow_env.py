"""`pathfollow/Follow-v0`: one follower driven by a policy, as a Gymnasium environment.

The world, the physics, the substeps and the clipping are those of `pathfollow run`:
the action is a velocity command in units of the follower's `max_speed`, handed to the
same `World.step_squad` a controller's command goes to (the world clips it to
`max_speed`). Squad mates, if the scenario has any, are driven by their own
controllers. Observation: `pathfollow.envs.observation` (documented there and in
docs/envs.md). Reward (`reward="progress"`, the default), per step:

    (D_before - D_after) / max_speed - PENETRATION_PENALTY * penetration
    - CONTACT_PENALTY * new contacts (+ REACH_BONUS on the step that reaches)

where D is the geodesic cost-to-go to the player over the static walls (the navigation
field of `pf`, nav/navfield.py, for the follower's radius; units), so an episode's
progress sums to about the seconds of running saved, penetration is the step's deepest
overlap with walls and obstacles (units) and contacts are new contacts with obstacles,
walls and the player's body. `reward="sparse"` keeps only the bonus and the
penalties. In follow mode (`mode="follow"`) the progress term is replaced by `dt` for
each step within follow distance + 1 unit of the target after the first reach (an
episode's reward is then about its seconds in range), and nothing terminates it.

`terminated` is the reach (reach mode); `truncated` the time limit
(`max_episode_seconds`, else the scenario's `time_limit`). `info` has `t`, `distance`
and `reached` on every step and, on the last, `result`: the `run --json` object of the
episode, and `lower_bound` (s, None where the player walks).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Vec
from pathfollow.envs.observation import Layout, observe
from pathfollow.episode.follow import IN_RANGE_SLACK, FollowWatch
from pathfollow.episode.metrics import Recorder
from pathfollow.episode.runner import Episode, max_steps, result_of
from pathfollow.experiments.families import generate
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.model.scenario import Scenario, load_scenario
from pathfollow.nav.navfield import NavigationField
from pathfollow.nav.raycast import RayCaster
from pathfollow.sim.world import World

PENETRATION_PENALTY = 10.0  # per unit of the step's deepest overlap
CONTACT_PENALTY = 0.1  # per new contact
REACH_BONUS = 1.0  # on the step that reaches (reach mode)
REWARDS = ("progress", "sparse")


def with_options(
    scenario: Scenario, max_episode_seconds: float | None, boids: int | None
) -> Scenario:
    """The scenario with the env's time limit and flock size, where given."""
    if max_episode_seconds is not None:
        scenario = dataclasses.replace(scenario, time_limit=float(max_episode_seconds))
    if boids is not None:
        scenario = dataclasses.replace(
            scenario, flock=dataclasses.replace(scenario.flock, count=int(boids))
        )
    return scenario


def command_from(action: Any, speed: float) -> Vec:
    """An action in [-1, 1]^2 as a velocity command (units/s); ValueError unless it is 2
    finite numbers. Components beyond the box are clipped to it."""
    try:
        ax, ay = (float(v) for v in np.ravel(action))
    except (TypeError, ValueError):
        raise ValueError(f"action must be 2 finite numbers, got {action!r}") from None
    if not (math.isfinite(ax) and math.isfinite(ay)):
        raise ValueError(f"action must be 2 finite numbers, got {action!r}")
    return (min(max(ax, -1.0), 1.0) * speed, min(max(ay, -1.0), 1.0) * speed)


def contact_count(world: World) -> int:
    """Contacts begun so far with obstacles, walls and the player's body."""
    return world.obstacle_contacts + world.wall_contacts + world.player_contacts


def cost_to_go(nav: NavigationField, world: World, k: int) -> float:
    """Follower k's geodesic cost-to-go to its target (units); the straight distance
    where the field has none (its cell cut off)."""
    here, target = world.follower_positions()[k], world.target_of(k)
    nav.to(target)
    cost = nav.cost_at(here)
    return cost if math.isfinite(cost) else math.dist(here, target)


def in_range_reward(world: World, k: int, keep_distance: float, reached: bool) -> float:
    """Follow mode's reward: dt for a step within follow distance + IN_RANGE_SLACK of
    the target after the first reach, else 0."""
    near = math.dist(world.follower_positions()[k], world.target_of(k))
    return world.dt if reached and near <= keep_distance + IN_RANGE_SLACK else 0.0


class PolicySlot:
    """The controller seat of the follower the policy drives: it is never asked (the
    env passes the policy's command as fixed), it only satisfies `Episode.start`."""

    name = "policy"

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        pass

    def act(self, obs: Observation) -> Vec:
        return (0.0, 0.0)

    def debug(self) -> dict[str, Vec | None]:
        return {}


class FollowEnv(gym.Env[np.ndarray, np.ndarray]):
    """A follower learns to reach (or to keep following) the player; see the module doc."""

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}  # noqa: RUF012

    def __init__(
        self,
        scenario: str | Path | Scenario | None = None,
        family: str | None = None,
        difficulty: int = 2,
        mode: str = "reach",
        controller_features: bool = False,
        rays: int = 16,
        ray_range: float = 10.0,
        k_obstacles: int = 4,
        k_boids: int = 8,
        boids: int | None = None,
        reward: str = "progress",
        max_episode_seconds: float | None = None,
        render_mode: str | None = None,
    ) -> None:
        if mode not in ("reach", "follow"):
            raise ValueError(f"mode must be reach or follow, got {mode!r}")
        if reward not in REWARDS:
            raise ValueError(f"reward must be one of {', '.join(REWARDS)}, got {reward!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be rgb_array or human, got {render_mode!r}")
        if family is not None and scenario is not None:
            raise ValueError("give a scenario or a family, not both")
        self.family, self.difficulty = family, difficulty
        self.base: Scenario | None = None
        if family is None:
            source = "moving" if scenario is None else scenario
            self.base = source if isinstance(source, Scenario) else load_scenario(source)
        self.mode, self.reward_kind = mode, reward
        self.max_episode_seconds = max_episode_seconds
        self.boids = boids  # None: the scenario's flock.count
        self.render_mode = render_mode
        self.layout = Layout(
            rays=rays,
            ray_range=ray_range,
            k_obstacles=k_obstacles,
            k_boids=k_boids if controller_features else 0,
        )
        self.bounds = self.layout.bounds()
        self.directions = self.layout.directions()
        self.observation_space = gym.spaces.Box(*self.bounds, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.episode: Episode | None = None
        self._renderer: Any = None
        self._window: Any = None

    # ------------------------------------------------------------------ episodes

    def _world_for(self, seed: int) -> Scenario:
        if self.family is not None:
            scenario = generate(self.family, seed, self.difficulty).scenario
        else:
            assert self.base is not None
            scenario = self.base
        return with_options(scenario, self.max_episode_seconds, self.boids)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(2**31))
        scenario = self._world_for(episode_seed)
        choices: list[Any] = [PolicySlot(), *([None] * (len(scenario.followers) - 1))]
        ep = Episode.start(scenario, choices, episode_seed, self.mode)
        self.episode = ep
        self.caster = RayCaster(ep.scenario)
        self.limit = max_steps(ep.scenario)
        self.recorder = Recorder(False, len(ep.controllers))
        self.recorder.scenario = ep.scenario
        self.recorder.record(ep.world, [(0.0, 0.0)] * len(ep.controllers))
        self.watch = FollowWatch(ep.world)
        me = ep.scenario.followers[0]
        self.nav = NavigationField(ep.scenario, clearance=me.radius)
        self.to_go = cost_to_go(self.nav, ep.world, 0)
        self.reached = ep.reached()
        self.time_to_target: float | None = 0.0 if self.reached else None
        self.contacts = contact_count(ep.world)
        self.wall_start = time.perf_counter()
        return self._observation(), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        ep = self.episode
        if ep is None:
            raise RuntimeError("call reset() before step()")
        command = command_from(action, ep.scenario.followers[0].max_speed)
        commands = ep.decide(fixed={0: command})
        ep.advance(commands)
        world = ep.world
        self.recorder.record(world, commands)
        self.watch.record(world)
        newly = not self.reached and all(ep.within_reach())
        if newly:
            self.reached, self.time_to_target = True, world.t
        reward = self._reward(newly)
        terminated = self.reached and ep.scenario.mode == "reach"
        truncated = not terminated and world.steps >= self.limit
        info = self._info()
        if terminated or truncated:
            wall_s = time.perf_counter() - self.wall_start
            result = result_of(
                ep, self.recorder, self.watch, self.reached, self.time_to_target, wall_s
            )
            info["result"] = result.to_json()
            info["lower_bound"] = lower_bound_time(ep.scenario)
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, truncated, info

    # ------------------------------------------------------------------ pieces

    def _observation(self) -> np.ndarray:
        assert self.episode is not None
        return observe(self.episode, 0, self.layout, self.directions, self.bounds, self.caster)

    def _info(self) -> dict[str, Any]:
        assert self.episode is not None
        world = self.episode.world
        return {
            "t": world.t,
            "distance": math.dist(world.follower_position, world.target_of(0)),
            "reached": self.reached,
        }

    def _reward(self, newly_reached: bool) -> float:
        assert self.episode is not None
        ep = self.episode
        world = ep.world
        me = ep.scenario.followers[0]
        contacts = contact_count(world)
        reward = -PENETRATION_PENALTY * world.step_penetrations[0]
        reward -= CONTACT_PENALTY * (contacts - self.contacts)
        self.contacts = contacts
        if ep.scenario.mode == "follow":
            return reward + in_range_reward(world, 0, me.keep_distance, self.reached)
        if newly_reached:
            reward += REACH_BONUS
        if self.reward_kind == "progress":
            to_go = cost_to_go(self.nav, world, 0)
            reward += (self.to_go - to_go) / me.max_speed
            self.to_go = to_go
        return reward

    # ------------------------------------------------------------------ drawing

    def render(self) -> np.ndarray | None:
        if self.render_mode is None or self.episode is None:
            return None
        from pathfollow.episode.runner import frame_of
        from pathfollow.viz.raster import Renderer

        ep = self.episode
        if self._renderer is None:
            self._renderer = Renderer(ep.scenario)
        frame = frame_of(ep, [ep.world.follower_position], self.reached, finished=False)
        self._renderer.draw(frame)
        pixels: np.ndarray = self._renderer.rgb_array()
        if self.render_mode == "rgb_array":
            return pixels
        self._show(pixels)
        return None

    def _show(self, pixels: np.ndarray) -> None:
        if self._window is None:
            from pathfollow.viz.window import RgbWindow

            self._window = RgbWindow()
        self._window.show(pixels)

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None
