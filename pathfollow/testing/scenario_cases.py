"""Which episodes a scenario's `[expect]` table asks for (format v1.2), without
importing anything heavy: the pytest plugin collects with this, `checks` runs them.

One case per controller choice x seed. The choice is a name from `expect.controllers`,
which then drives every follower of a squad, or, when the table names none, each
follower's own controller (`controller_names_for`): a squad of `pf`, `astar` and
`astar-orca` is one case labelled `pf+astar+astar-orca`, each member with its own.
"""

from __future__ import annotations

from dataclasses import dataclass

from pathfollow.model.controller_names import controller_names_for, squad_label
from pathfollow.model.scenario import Expect, Scenario


@dataclass(frozen=True)
class Case:
    """One episode to check."""

    controller: str | None  # one name for every follower, or None: each its own
    seed: int
    label: str  # the controller part of the test id: `pf`, or `pf+astar` for a mixed squad

    def describe(self, scenario: Scenario) -> str:
        """Who drives whom, in words, for reports."""
        names = controller_names_for(scenario, self.controller)
        if len(names) == 1:
            return f"controller {names[0]}"
        if self.controller is not None:
            return f"{self.controller} for all {len(names)} followers (expect.controllers)"
        return f"each follower its own controller: {', '.join(names)}"


def cases(scenario: Scenario) -> list[Case]:
    """The cases an [expect] table (or its defaults) asks for, in file order."""
    expect = scenario.expect or Expect()
    seeds = list(expect.seeds) or [scenario.seed]
    if expect.controllers:
        return [Case(name, s, name) for name in expect.controllers for s in seeds]
    label = squad_label(controller_names_for(scenario))
    return [Case(None, s, label) for s in seeds]
