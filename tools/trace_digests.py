"""Digests of every bundled scenario's trace under every controller: the check that a
change meant to make a step faster leaves every simulation as it was.

Speed work must keep traces bit-identical. `python tools/trace_digests.py > before.json`
on the old code, the same on the new, and `diff` says which (scenario, controller)
outputs changed. Each digest is the SHA-256 of the episode's trace CSV (seed 0, the
scenario's own time limit and mode, at most `LIMIT_S` simulated seconds).
"""

from __future__ import annotations

import hashlib
import json
import sys

from pathfollow.agents.controllers import controller_names
from pathfollow.episode.runner import run_episode
from pathfollow.model.files import bundled_scenarios
from pathfollow.model.scenario import load_scenario

LIMIT_S = 20.0  # s of simulated time per episode at most


def digests(names: list[str]) -> dict[str, str]:
    out = {}
    for path in bundled_scenarios():
        scenario = load_scenario(path)
        limit = min(scenario.time_limit, LIMIT_S)
        scenario = load_scenario(path, [f"scenario.time_limit={limit}"])
        for name in names:
            _, rec = run_episode(scenario, name, 0, record_trace=True)
            key = f"{scenario.name}/{name}"
            out[key] = hashlib.sha256(rec.trace_csv().encode()).hexdigest()[:16]
    return out


if __name__ == "__main__":
    names = sys.argv[1:] or controller_names()
    json.dump(digests(names), sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")
