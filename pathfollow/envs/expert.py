"""`ExpertPolicy`: a registered controller as a policy of `pathfollow/Follow-v0`.

`ExpertPolicy("pf")` answers each step with the action the controller would command
in `pathfollow run` on the same world: it is reset with the same child generator the
episode would give that controller (`Episode.start` spawns one per follower from the
seed), it sees the same `Observation`, and in follow mode its command passes through
the same arrival law. The action is the command over `max_speed`, chosen so that the
env's `action * max_speed` gives the command back to the last bit (float64; a float32
action could not), so the episode is the run's, step for step.
"""

from __future__ import annotations

import math

import numpy as np

from pathfollow.agents.controllers import make_controller
from pathfollow.envs.follow_env import FollowEnv
from pathfollow.episode.runner import Episode, episode_generators


def exact_fraction(command: float, speed: float) -> float:
    """A float a with a * speed == command exactly, when one exists near command /
    speed (it does for every command a controller makes; else the nearest)."""
    a = command / speed
    for _ in range(4):
        product = a * speed
        if product == command:
            return a
        a = math.nextafter(a, math.inf if product < command else -math.inf)
    return command / speed


class ExpertPolicy:
    """Call `reset(env)` after each `env.reset()`, then `policy(env)` for each action."""

    def __init__(self, controller: str) -> None:
        self.name = controller
        self.controller = make_controller(controller)

    def reset(self, env: FollowEnv) -> None:
        ep = _episode(env)
        generators = episode_generators(ep.seed, len(ep.controllers))
        self.controller.reset(ep.scenario, 0, generators[1])  # follower 0's, as in a run

    def __call__(self, env: FollowEnv) -> np.ndarray:
        ep = _episode(env)
        command = ep.command_of(self.controller, ep.observe(0))
        speed = ep.scenario.followers[0].max_speed
        # Clip as the world will, so the action lies in the action space's [-1, 1].
        vx, vy = (float(c) for c in command)
        norm = math.hypot(vx, vy)
        if norm > speed:
            vx, vy = vx * speed / norm, vy * speed / norm
        return np.array([exact_fraction(vx, speed), exact_fraction(vy, speed)])


def _episode(env: FollowEnv) -> Episode:
    inner = getattr(env, "unwrapped", env)
    ep: Episode | None = getattr(inner, "episode", None)
    if ep is None:
        raise RuntimeError("reset the env before asking the expert")
    return ep
