"""Warnings of a legal scenario whose distances do not fit together (`pathfollow check`).

A warning is not an error: the file loads and runs. It points at a value that does
not do what its author probably meant, from the arrival rule of
`Follower.arrival_distance` (docs/format.md, follow mode):
- a `follow_distance` in a reach-mode file has no effect unless the episode runs in
  follow mode (`run --mode follow`);
- in follow mode, a `follow_distance` beyond `reach_distance` moves the arrival of a
  follower off the companion layer (`companion = false`, or on a formation slot) out
  to its range (follow distance + FOLLOW_RANGE_SLACK): the reach distance is then used
  only in reach mode (a companion always arrives in range, so it is not warned);
- in follow mode, a `reach_distance` beyond that range counts the follower as arrived
  before it is in range, so its follow phase starts out of range.
"""

from __future__ import annotations

from collections.abc import Sequence

from pathfollow.base.errors import Problem
from pathfollow.model.types import FOLLOW_RANGE_SLACK, Scenario


def distance_warnings(scenario: Scenario, follower_keys: Sequence[str]) -> list[Problem]:
    """Each inconsistent distance of `scenario`, as a Problem naming its key."""
    found: list[Problem] = []
    file = scenario.source
    for key, f in zip(follower_keys, scenario.followers, strict=True):
        if f.follow_distance is None:
            continue
        follow, reach = f.follow_distance, f.reach_distance
        in_range = follow + FOLLOW_RANGE_SLACK
        if scenario.mode != "follow":
            found.append(
                Problem(
                    file,
                    f"{key}.follow_distance",
                    f"warning: {follow:g} has no effect in reach mode (scenario.mode is "
                    f'"{scenario.mode}"); it applies with --mode follow',
                )
            )
        elif follow > reach and not (f.companion and f.offset is None):
            # (a companion arrives in range whatever its reach distance: no surprise)
            found.append(
                Problem(
                    file,
                    f"{key}.follow_distance",
                    f"warning: {follow:g} is beyond reach_distance {reach:g}: in follow mode "
                    f"the follower arrives when in range, within {in_range:g} (follow "
                    f"distance + {FOLLOW_RANGE_SLACK:g}); reach_distance applies in reach mode",
                )
            )
        elif reach > in_range:
            found.append(
                Problem(
                    file,
                    f"{key}.reach_distance",
                    f"warning: {reach:g} is beyond the follower's range {in_range:g} "
                    f"(follow_distance {follow:g} + {FOLLOW_RANGE_SLACK:g}): it counts as "
                    "arrived before it is in range",
                )
            )
    return found
