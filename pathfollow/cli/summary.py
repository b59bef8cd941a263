"""The text of `pathfollow run` without `--json`: the same result, in lines a person reads.

Every figure printed is a field of the JSON result (docs/cli.md), so the two agree: the
outcome line is the squad's `reached` and `time_to_target`, the follow line the squad's
follow figures, and a squad gets one line per member from its `followers` entries.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pathfollow.episode.metrics import EpisodeResult


def result_lines(result: EpisodeResult) -> list[str]:
    """The lines `run` prints for one episode's result."""
    outcome = (
        f"reached in {result.time_to_target:.2f} s"
        if result.reached and result.time_to_target is not None
        else f"not reached (distance {result.final_distance:.2f} at {result.sim_time:.1f} s)"
    )
    lines = [
        f"{result.scenario} / {result.controller} / seed {result.seed}: {outcome}",
        f"  path {result.path_length:.2f} units, max penetration {result.max_penetration:.4f}, "
        f"tunnelled {'yes' if result.tunnelled else 'no'}, "
        f"realtime x{significant(result.realtime_factor)}, "
        f"decision median {result.decision_ms_median:.4f} ms",
    ]
    if result.mode == "follow" and result.follow_in_range is not None:
        squad = " (squad)" if len(result.followers) > 1 else ""
        lines.append(
            f"  follow{squad}: in range {100 * result.follow_in_range:.1f} %, mean distance "
            f"{_number(result.follow_mean_distance)}, longest lag "
            f"{_number(result.follow_max_lag)} s, player contacts "
            f"{result.player_contacts}, heading reversals "
            f"{_number(result.heading_reversals_per_min, 1)}/min"
        )
    if len(result.followers) > 1:
        lines += [_member_line(i, m, result.mode) for i, m in enumerate(result.followers)]
    return lines


def _member_line(i: int, member: dict[str, Any], mode: str) -> str:
    reached = member["time_to_target"]
    line = f"  follower {i} ({member['controller']}): " + (
        f"reached in {reached:.2f} s"
        if member["reached"] and reached is not None
        else f"not reached (distance {member['final_distance']:.2f})"
    )
    if mode == "follow" and member.get("follow_in_range") is not None:
        line += (
            f", in range {100 * member['follow_in_range']:.1f} %, mean distance "
            f"{_number(member['follow_mean_distance'])}, longest lag "
            f"{_number(member['follow_max_lag'])} s"
        )
    return line


def _number(value: float | None, digits: int = 2) -> str:
    """A figure, or "-" where the result has none (None)."""
    return "-" if value is None else f"{value:.{digits}f}"


def significant(value: float, digits: int = 3) -> str:
    """`value` with at least `digits` significant digits and no exponent (x0.412, x6.21,
    x224, x1530): a short run's realtime factor still means something."""
    if value == 0 or not math.isfinite(value):
        return f"{value:g}"
    decimals = max(0, digits - 1 - math.floor(math.log10(abs(value))))
    return f"{value:.{decimals}f}"
