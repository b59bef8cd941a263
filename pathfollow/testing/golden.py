"""Golden trace digests: the values every bundled scenario's episode produces under
every controller, as one short hash each, so a change of behaviour cannot pass unseen.

A digest is the SHA-256 of a trace's values, row by row and each float written with
`repr` (which round-trips exactly), without the column names: renaming a column keeps
every digest, a different value in any cell of any step changes one. Each episode is
seed 0 with the scenario's own mode and at most `LIMIT_S` simulated seconds.
`tests/golden/trace_digests.json` holds the digests of the code as it stands and
`tests/test_golden_traces.py` compares; `python tools/trace_digests.py --write`
records them again, in its own commit that says why behaviour changed.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from pathfollow.episode.runner import run_episode
from pathfollow.model.files import bundled_scenarios
from pathfollow.model.scenario import Scenario, load_scenario

LIMIT_S = 20.0  # s of simulated time per episode at most
SEED = 0


def golden_scenario(path: Path) -> Scenario:
    """The bundled scenario at `path` with its time limit capped at `LIMIT_S`."""
    scenario = load_scenario(path)
    return load_scenario(path, [f"scenario.time_limit={min(scenario.time_limit, LIMIT_S)}"])


def trace_digest(scenario: Scenario, controller: str) -> str:
    """The digest (16 hex digits) of the values of `controller`'s trace on `scenario`."""
    _, recorder = run_episode(scenario, controller, SEED, record_trace=True)
    values = "\n".join(",".join(repr(v) for v in row) for row in recorder.rows)
    return hashlib.sha256(values.encode()).hexdigest()[:16]


def digests(controllers: list[str]) -> dict[str, str]:
    """Every bundled scenario x `controllers`, keyed "scenario/controller"."""
    out = {}
    for path in bundled_scenarios():
        scenario = golden_scenario(path)
        for name in controllers:
            out[f"{scenario.name}/{name}"] = trace_digest(scenario, name)
    return out
