"""Gymnasium and PettingZoo environments (the optional extra `pathfollow[gym]`).

Importing this package registers `pathfollow/Follow-v0` with Gymnasium (nothing is
registered for users who never import it):

    import gymnasium as gym
    import pathfollow.envs
    env = gym.make("pathfollow/Follow-v0", scenario="moving")

`FollowEnv` is the environment (follow_env.py), `ExpertPolicy` any registered
controller as a policy of it (expert.py); docs/envs.md has the spaces, the reward, the
options, determinism and speed.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from pathfollow.envs.expert import ExpertPolicy
from pathfollow.envs.follow_env import FollowEnv

ENV_ID = "pathfollow/Follow-v0"
if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="pathfollow.envs.follow_env:FollowEnv")

__all__ = ["ENV_ID", "ExpertPolicy", "FollowEnv"]
