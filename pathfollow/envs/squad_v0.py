"""`pathfollow.envs.squad_v0`, PettingZoo's naming: `squad_v0.parallel_env(...)`."""

from __future__ import annotations

from pathfollow.envs.squad import SquadEnv, default_squad, parallel_env

__all__ = ["SquadEnv", "default_squad", "parallel_env"]
