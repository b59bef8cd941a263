"""pathfollow: a physics-backed 2D simulator of NPC followers.

Implements the method of Harsadi, Asmiatun and Putri, "Dynamic Pathfinding for Non-Player
Character Follower on Game" (JTI C.I.T Medicom 13(2), 2021) on pymunk 7, with its
comparators. See design.md for the architecture.
"""

from pathfollow.controllers import Controller, controller_names, make_controller
from pathfollow.metrics import EpisodeResult
from pathfollow.runner import Episode, run_episode
from pathfollow.scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from pathfollow.world import CommandError, Observation, World

__version__ = "0.1.0"

__all__ = [
    "CommandError",
    "Controller",
    "Episode",
    "EpisodeResult",
    "Observation",
    "Scenario",
    "ScenarioError",
    "World",
    "controller_names",
    "load_scenario",
    "make_controller",
    "parse_scenario",
    "run_episode",
]
