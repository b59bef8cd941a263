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
and `reached` at reset and on every step and, on the last, `is_success` (SuccessCount),
`result`: the `run --json` object of the episode, and `lower_bound` (s, None where the
player walks). `reset(options=...)` takes the world arguments of the constructor for
one episode (envs/options.py).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Vec
from pathfollow.envs.observation import Layout, observe
from pathfollow.envs.options import (
    FOLLOW_RESET_OPTIONS,
    WorldChoice,
    check_boids,
    check_family_arguments,
    check_seconds,
    checked_options,
    scenario_of,
)
from pathfollow.envs.view import RENDER_FPS, RENDER_MODES, EnvView, check_render_mode
from pathfollow.episode.follow import IN_RANGE_SLACK
from pathfollow.episode.runner import Episode
from pathfollow.experiments.lower_bound import lower_bound_time
from pathfollow.model.scenario import Scenario
from pathfollow.nav.navfield import NavigationField
from pathfollow.nav.raycast import RayCaster
from pathfollow.sim.world import World

PENETRATION_PENALTY = 10.0  # per unit of the step's deepest overlap
CONTACT_PENALTY = 0.1  # per new contact
REACH_BONUS = 1.0  # on the step that reaches (reach mode)
REWARDS = ("progress", "sparse")
FOLLOW_SUCCESS_SHARE = 0.95  # follow mode: the in-range share of a successful episode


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


def in_range(world: World, k: int, keep_distance: float) -> bool:
    """Follower k within its follow distance + IN_RANGE_SLACK of its target."""
    near = math.dist(world.follower_positions()[k], world.target_of(k))
    return near <= keep_distance + IN_RANGE_SLACK


def in_range_reward(world: World, k: int, keep_distance: float, reached: bool) -> float:
    """Follow mode's reward: dt for a step within follow distance + IN_RANGE_SLACK of
    the target after the first reach, else 0."""
    return world.dt if reached and in_range(world, k, keep_distance) else 0.0


class SuccessCount:
    """The env's success rule, `info["is_success"]` on an episode's last step. Reach
    mode: the episode reached (it terminated). Follow mode: it reached, and on at
    least FOLLOW_SUCCESS_SHARE of the steps from the first reach on (that step
    included) the follower was in range, the steps that earn follow mode's reward."""

    def __init__(self, mode: str) -> None:
        self.mode = mode
        self.follow_steps = 0
        self.in_range_steps = 0

    def record(self, reached: bool, near: bool) -> None:
        """One step: whether the first reach has happened and the follower is in range."""
        if reached:
            self.follow_steps += 1
            self.in_range_steps += near

    def success(self, reached: bool) -> bool:
        """`is_success` of the episode so far, `reached` its first reach."""
        if self.mode == "reach":
            return reached
        share = self.in_range_steps / self.follow_steps if self.follow_steps else 0.0
        return reached and share >= FOLLOW_SUCCESS_SHARE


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

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": RENDER_FPS}  # noqa: RUF012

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
        check_render_mode(render_mode)
        if family is not None and scenario is not None:
            raise ValueError("give a scenario or a family, not both")
        check_family_arguments(family, difficulty)
        check_boids(boids)
        check_seconds(max_episode_seconds)
        base = None
        if family is None:
            base = scenario_of("moving" if scenario is None else scenario)
        # boids None: the scenario's flock.count; max_episode_seconds None: its time_limit
        self.choice = WorldChoice(base, family, int(difficulty), boids, max_episode_seconds)
        self.mode, self.reward_kind = mode, reward
        self.render_mode = render_mode
        self.view = EnvView(render_mode)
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

    # ------------------------------------------------------------------ episodes

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A new episode: of `seed` (else one drawn from the env's generator), in the
        constructor's world or the one `options` chooses for this episode (keys:
        FOLLOW_RESET_OPTIONS; ValueError for any other)."""
        choice = self.choice.updated(checked_options(options, FOLLOW_RESET_OPTIONS))
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(2**31))
        scenario = choice.world(episode_seed)
        choices: list[Any] = [PolicySlot(), *([None] * (len(scenario.followers) - 1))]
        ep = Episode.start(scenario, choices, episode_seed, self.mode)
        self.episode = ep
        self.caster = RayCaster(ep.scenario.level)
        me = ep.scenario.followers[0]
        self.nav = NavigationField(ep.scenario.level, clearance=me.radius)
        self.to_go = cost_to_go(self.nav, ep.world, 0)
        self.contacts = contact_count(ep.world)
        self.count = SuccessCount(ep.scenario.mode)
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        ep = self.episode
        if ep is None:
            raise RuntimeError("call reset() before step()")
        command = command_from(action, ep.scenario.followers[0].max_speed)
        was_reached = ep.reached
        ep.step(fixed={0: command})
        world = ep.world
        reward = self._reward(ep.reached and not was_reached)
        me = ep.scenario.followers[0]
        self.count.record(ep.reached, in_range(world, 0, me.keep_distance))
        terminated = ep.reached and ep.scenario.mode == "reach"
        truncated = not terminated and ep.out_of_time
        info = self._info()
        if terminated or truncated:
            info["is_success"] = self.count.success(ep.reached)
            info["result"] = ep.result().to_json()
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
            "distance": math.dist(world.follower_pose(0)[0], world.target_of(0)),
            "reached": self.episode.reached,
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
            return reward + in_range_reward(world, 0, me.keep_distance, ep.reached)
        if newly_reached:
            reward += REACH_BONUS
        if self.reward_kind == "progress":
            to_go = cost_to_go(self.nav, world, 0)
            reward += (self.to_go - to_go) / me.max_speed
            self.to_go = to_go
        return reward

    # ------------------------------------------------------------------ drawing

    def render(self) -> np.ndarray | None:
        """The world now (envs/view.py): an (H, W, 3) uint8 array in rgb_array mode,
        None in human mode (shown in a window) or without a render mode."""
        return self.view.render(self.episode)

    def close(self) -> None:
        """Shut the human window, if one is open."""
        self.view.close()
