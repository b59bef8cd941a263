"""The controller names a scenario file may use (`follower.controller`,
`expect.controllers`): part of the file format's vocabulary, so the loader checks
names without importing the controllers (which sit layers above it).

`pathfollow.agents.controllers` registers one factory per name here, and a test
checks that the two lists agree. A new controller is added in both places
(docs/architecture.md, "Adding a controller").
"""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pathfollow.model.types import Scenario

CONTROLLER_NAMES: tuple[str, ...] = ("astar", "astar-orca", "direct", "dpc", "pf", "pf-paper")
# name -> (the extra that installs it, the module it needs): pathfollow[orca] is RVO2.
OPTIONAL_CONTROLLERS = {"astar-orca": ("orca", "pyrvo")}

# The best controller we have; `run` uses it when neither the file nor a flag names one.
DEFAULT_CONTROLLER = "pf"


def available(name: str) -> bool:
    """This installation can run `name`: its optional module, if any, is installed
    (found without importing it)."""
    needs = OPTIONAL_CONTROLLERS.get(name)
    return needs is None or importlib.util.find_spec(needs[1]) is not None


def controller_names_for(
    scenario: Scenario, override: str | Sequence[str] | None = None
) -> list[str]:
    """Each follower's controller name: the override (one name for all, or one per
    follower), else the follower's own, else the first follower's, else the default."""
    if isinstance(override, str):
        return [override] * len(scenario.followers)
    if override is not None:
        names = list(override)
        if len(names) != len(scenario.followers):
            raise ValueError(
                f"{len(names)} controllers given for {len(scenario.followers)} followers"
            )
        return names
    lead = scenario.followers[0].controller or DEFAULT_CONTROLLER
    return [f.controller or lead for f in scenario.followers]


def squad_label(names: Sequence[str]) -> str:
    """One name for a squad's controllers: the name when all agree, else `a+b+c`."""
    return names[0] if len(set(names)) == 1 else "+".join(names)
