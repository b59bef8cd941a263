"""The controllers: one table of every controller name a scenario file may use
(`follower.controller`, `expect.controllers`) and where its controller is made.

The names are part of the file format's vocabulary, so the loader checks them here
without importing the controllers, which sit layers above. Each entry names the
module (under `pathfollow.agents.controllers`) and the class as strings: the registry
there is built from this table and imports a controller's module only when one is
first made. A new controller is one entry here (docs/architecture.md, "Adding a
controller").
"""

from __future__ import annotations

import importlib.util
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pathfollow.model.types import Scenario


@dataclass(frozen=True)
class ControllerEntry:
    """Where a controller comes from: class `cls` of module
    `pathfollow.agents.controllers.<module>`, made with no arguments, or, with a
    `preset`, with that module attribute (its options) and the entry's name. `extra`
    is the optional extra (`pip install 'pathfollow[EXTRA]'`) that installs `needs`,
    the module it cannot run without."""

    module: str
    cls: str
    preset: str | None = None
    extra: str | None = None
    needs: str | None = None


CONTROLLERS: dict[str, ControllerEntry] = {
    "astar": ControllerEntry("astar", "AStarController"),
    # The engine-style baseline: RVO2 via pyrvo, from pathfollow[orca].
    "astar-orca": ControllerEntry("orca", "OrcaController", extra="orca", needs="pyrvo"),
    "direct": ControllerEntry("direct", "DirectController"),
    "dpc": ControllerEntry("dpc", "DpcController"),
    "flowfield": ControllerEntry("flowfield", "FlowFieldController"),
    "pf": ControllerEntry("potential", "PotentialFieldController"),
    "pf-paper": ControllerEntry("potential", "PotentialFieldController", preset="PAPER"),
}
CONTROLLER_NAMES: tuple[str, ...] = tuple(CONTROLLERS)

# The best controller we have; `run` uses it when neither the file nor a flag names one.
DEFAULT_CONTROLLER = "pf"


def available(name: str) -> bool:
    """This installation can run `name`: its optional module, if any, is installed
    (found without importing it). A name not in the table has nothing to miss."""
    entry = CONTROLLERS.get(name)
    return entry is None or entry.needs is None or importlib.util.find_spec(entry.needs) is not None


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
    """One name for a squad's controllers: the name when all agree, else their names in
    squad order joined by `+`, a run of k alike written `name*k` (`astar+flowfield*60`:
    a crowd's members do not make it thousands of names long)."""
    if len(set(names)) == 1:
        return names[0]
    parts = []
    for name, run in itertools.groupby(names):
        k = len(list(run))
        parts.append(name if k == 1 else f"{name}*{k}")
    return "+".join(parts)
