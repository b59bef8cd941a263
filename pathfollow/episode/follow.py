"""Follow metrics: how well a follower walks with the player after it first gets there.

Measured on every step, for every follower, from the world's positions and velocities
(docs/cli.md, `run --mode follow`, lists the fields). The follow phase of a follower
starts at its first reach of its target (the player, or its formation slot) and runs to
the end of the episode:
- `follow_in_range`: share of the follow phase within follow distance + IN_RANGE_SLACK
  of the target;
- `follow_mean_distance` (units): mean centre distance to the target in it;
- `follow_max_lag` (s): the longest stretch out of range in it;
- `heading_reversals_per_min`: steps whose velocity turns by more than 90 degrees from
  the step before, both moving faster than MOVING_SPEED, per minute of follow phase;
  `sharp_turns_per_min` the same for 60 degrees;
- `rest_speed_mean` (units/s): mean speed over the follow-phase steps on which the
  player has stood still for at least REST_AFTER_S (None if it never did);
- `min_player_gap` (units): the least centre distance to the player minus the two
  radii over the whole episode (negative: the bodies overlapped);
- `path_efficiency`: the follower's path length over the player's (None when the
  player does not move).
In a reach episode (which ends at the first reach) only `min_player_gap` and
`player_contacts` are measured; the rest are None. A squad's top-level figure is its
worst member's (lowest in-range share, longest lag,
most reversals and sharp turns, highest rest speed, least gap) or the mean (distance,
efficiency); `player_contacts` counts begin events with the player's body (the world).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pathfollow.base.geometry import Vec
from pathfollow.sim.world import World

IN_RANGE_SLACK = 1.0  # units beyond the follow distance that still count as in range
MOVING_SPEED = 0.2  # units/s: slower than this, a heading is not judged
REST_AFTER_S = 1.0  # s the player must have stood before the follower should be at rest
REVERSAL_COS = 0.0  # cos 90 degrees, exactly: a right-angle turn is not a reversal
SHARP_COS = 0.5  # cos 60 degrees, exactly


@dataclass
class _Member:
    started: float | None = None  # s: the first reach
    steps: int = 0  # steps of the follow phase
    in_range: int = 0
    distance_sum: float = 0.0
    lag_start: float | None = None  # s: when the current stretch out of range began
    max_lag: float = 0.0
    reversals: int = 0
    sharp: int = 0
    rest_speed_sum: float = 0.0  # units/s, over the rest steps
    rest_steps: int = 0
    min_gap: float = math.inf
    last_velocity: Vec | None = None


class FollowWatch:
    """Per-step bookkeeping of the follow metrics of one episode (see the module doc)."""

    def __init__(self, world: World) -> None:
        self.scenario = world.scenario
        self.members = [_Member() for _ in world.scenario.followers]
        self.player_last = world.player_position
        self.player_path = 0.0
        self.player_still_since: float | None = 0.0  # s, None while it walks
        self.record(world, first=True)

    def record(self, world: World, first: bool = False) -> None:
        t = world.t
        player = world.player_position
        pv = world.player_velocity
        if not first:
            self.player_path += math.dist(self.player_last, player)
        self.player_last = player
        if math.hypot(*pv) > 1e-9:
            self.player_still_since = None
        elif self.player_still_since is None:
            self.player_still_since = t
        resting = self.player_still_since is not None and t - self.player_still_since >= (
            REST_AFTER_S
        )
        body = self.scenario.player.radius
        for i, (m, f) in enumerate(zip(self.members, self.scenario.followers, strict=True)):
            position, velocity = world.follower_pose(i)
            m.min_gap = min(m.min_gap, math.dist(position, player) - f.radius - body)
            target = world.target_of(i)
            d = math.dist(position, target)
            if m.started is None and d <= f.reach_distance:
                m.started = t
            if m.started is None:
                m.last_velocity = velocity
                continue
            m.steps += 1
            m.distance_sum += d
            if d <= f.keep_distance + IN_RANGE_SLACK:
                m.in_range += 1
                if m.lag_start is not None:
                    m.max_lag = max(m.max_lag, t - m.lag_start)
                    m.lag_start = None
            elif m.lag_start is None:
                m.lag_start = t
            if m.last_velocity is not None:
                turn = _turn_cosine(m.last_velocity, velocity)
                if turn is not None:
                    m.reversals += turn < REVERSAL_COS
                    m.sharp += turn < SHARP_COS
            m.last_velocity = velocity
            if resting:
                m.rest_speed_sum += math.hypot(*velocity)
                m.rest_steps += 1

    def results(self, world: World, path_lengths: list[float]) -> dict[str, Any]:
        """The follow fields of the episode result: the squad's, and per member."""
        t_end = world.t
        dt = world.dt
        each = []
        following = self.scenario.mode == "follow"
        for m, path in zip(self.members, path_lengths, strict=True):
            steps = m.steps if following else 0  # reach mode: no follow phase, only the gap
            lag = m.max_lag
            if m.lag_start is not None:
                lag = max(lag, t_end - m.lag_start)
            minutes = steps * dt / 60.0
            each.append(
                {
                    "follow_in_range": m.in_range / steps if steps else None,
                    "follow_mean_distance": m.distance_sum / steps if steps else None,
                    "follow_max_lag": lag if steps else None,
                    "heading_reversals_per_min": m.reversals / minutes if minutes else None,
                    "sharp_turns_per_min": m.sharp / minutes if minutes else None,
                    "rest_speed_mean": (
                        m.rest_speed_sum / m.rest_steps if following and m.rest_steps else None
                    ),
                    "min_player_gap": m.min_gap,
                    "path_efficiency": (
                        path / self.player_path if following and self.player_path > 0 else None
                    ),
                }
            )
        worst: dict[str, Any] = {}
        picks: tuple[tuple[str, Callable[[list[float]], float]], ...] = (
            ("follow_in_range", min),
            ("follow_max_lag", max),
            ("heading_reversals_per_min", max),
            ("sharp_turns_per_min", max),
            ("rest_speed_mean", max),
            ("min_player_gap", min),
            ("follow_mean_distance", statistics.fmean),
            ("path_efficiency", statistics.fmean),
        )
        for key, pick in picks:
            values = [float(v) for e in each if (v := e[key]) is not None]
            worst[key] = pick(values) if values else None
        worst["player_contacts"] = world.player_contacts
        worst["members"] = each
        return worst


def _turn_cosine(a: Vec, b: Vec) -> float | None:
    """Cosine of the turn from velocity a to velocity b; None unless both move."""
    sa, sb = math.hypot(*a), math.hypot(*b)
    if sa <= MOVING_SPEED or sb <= MOVING_SPEED:
        return None
    return (a[0] * b[0] + a[1] * b[1]) / (sa * sb)
