"""The scenario model's public face: types, loading and file lookup in one import.

`from pathfollow.model.scenario import load_scenario, Scenario` is what the rest of the
package uses; the jobs live in their own modules: `types` (the dataclasses), `reader`
(typed reading of raw values), `loader` (`parse_scenario`), `legality` (world rules),
`overrides` (`--set`), `files` (bundled names, TOML reading, `load_scenario`),
`toml_text` (a scenario back to TOML), `keys` (how a file key is declared on its field)
and `schema` (the file's tables of keys). The format is specified in docs/format.md.
"""

from __future__ import annotations

from pathfollow.base.errors import InputError, Problem, ScenarioError
from pathfollow.model.files import (
    bundled_scenarios,
    load_scenario,
    read_toml,
    resolve_scenario_path,
)
from pathfollow.model.loader import parse_scenario
from pathfollow.model.overrides import apply_overrides
from pathfollow.model.paths import BUNDLED_DIR
from pathfollow.model.types import (
    ANCHORS,
    DEFAULT_DT,
    MAX_BOIDS,
    MAX_DT,
    MAX_STEPS,
    MAX_WORLD_SIZE,
    BoxShape,
    BoxWall,
    CircleShape,
    Expect,
    FlockParams,
    Follower,
    Obstacle,
    Player,
    PolygonWall,
    PolylineWall,
    PotentialParams,
    Scenario,
    Wall,
)

__all__ = [
    "ANCHORS",
    "BUNDLED_DIR",
    "DEFAULT_DT",
    "MAX_BOIDS",
    "MAX_DT",
    "MAX_STEPS",
    "MAX_WORLD_SIZE",
    "BoxShape",
    "BoxWall",
    "CircleShape",
    "Expect",
    "FlockParams",
    "Follower",
    "InputError",
    "Obstacle",
    "Player",
    "PolygonWall",
    "PolylineWall",
    "PotentialParams",
    "Problem",
    "Scenario",
    "ScenarioError",
    "Wall",
    "apply_overrides",
    "bundled_scenarios",
    "load_scenario",
    "parse_scenario",
    "read_toml",
    "resolve_scenario_path",
]
