"""pathfollow: a physics-backed 2D simulator of NPC followers.

Implements the method of Harsadi, Asmiatun and Putri, "Dynamic Pathfinding for Non-Player
Character Follower on Game" (JTI C.I.T Medicom 13(2), 2021) on pymunk 7, with its
comparators. docs/architecture.md describes the layers; the public names below load
lazily, so `import pathfollow` costs no physics, numba or pygame import.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pathfollow._lazy import lazy_exports

__version__ = "0.1.0"

_EXPORTS = {
    "CommandError": "pathfollow.sim.world",
    "Controller": "pathfollow.agents.controllers",
    "Episode": "pathfollow.episode.runner",
    "EpisodeResult": "pathfollow.episode.metrics",
    "Follower": "pathfollow.game.follower",
    "Level": "pathfollow.model.level",
    "Observation": "pathfollow.agents.observation",
    "Scenario": "pathfollow.model.scenario",
    "ScenarioError": "pathfollow.model.scenario",
    "Squad": "pathfollow.game.squad",
    "World": "pathfollow.sim.world",
    "controller_names": "pathfollow.agents.controllers",
    "load_scenario": "pathfollow.model.scenario",
    "make_controller": "pathfollow.agents.controllers",
    "parse_scenario": "pathfollow.model.scenario",
    "run_episode": "pathfollow.episode.runner",
}
__getattr__ = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "CommandError",
    "Controller",
    "Episode",
    "EpisodeResult",
    "Follower",
    "Level",
    "Observation",
    "Scenario",
    "ScenarioError",
    "Squad",
    "World",
    "controller_names",
    "load_scenario",
    "make_controller",
    "parse_scenario",
    "run_episode",
]

if TYPE_CHECKING:
    from pathfollow.agents.controllers import Controller, controller_names, make_controller
    from pathfollow.agents.observation import Observation
    from pathfollow.episode.metrics import EpisodeResult
    from pathfollow.episode.runner import Episode, run_episode
    from pathfollow.game.follower import Follower
    from pathfollow.game.squad import Squad
    from pathfollow.model.level import Level
    from pathfollow.model.scenario import Scenario, ScenarioError, load_scenario, parse_scenario
    from pathfollow.sim.world import CommandError, World
