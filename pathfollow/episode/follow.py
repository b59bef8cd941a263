"""Follow metrics: how well a follower walks with the player after it first gets there.

Measured on every step, for every follower, from the world's positions and velocities
(docs/cli.md, `run --mode follow`, lists the fields). The follow phase of a follower
starts at its arrival, the first step within its arrival distance of its target (the
player, or its formation slot; `Follower.arrival_distance`: in follow mode its range,
follow distance + FOLLOW_RANGE_SLACK, when a follow distance is set), and runs to the
end of the episode. A follower that never arrives is measured over the whole episode,
so every member of a squad has every figure (its `reached` stays false):
- `follow_in_range`: share of the follow phase within the far edge of the follow band
  of the target (`Follower.range_distance`: follow distance + IN_RANGE_SLACK without a
  `follow_band`);
- `band_share`: share of the follow phase in the follow band, between its near and far
  edges (`Follower.band`; a formation slot's band runs from the slot out to its range);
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
  player does not move);
- `blocking_time` (s) and `blocking_share`: how long the follower stood in the walking
  player's way, over the whole episode, and that time's share of the player's walking
  time (None when the player never walks). In the way: within BLOCK_AHEAD units ahead
  of the player along its velocity (faster than MOVING_SPEED) and closer to that line
  than the two radii plus BLOCK_SLACK (the player would walk into it);
- `sight_share`: share of the follow phase with a clear line of sight from the
  follower's centre to the player's (walls only: a moving obstacle passing between
  does not hide the player for long). In a squad of VECTOR_FROM or more (a crowd) the
  lines are looked at every SIGHT_EVERY steps, each look standing for the steps up
  to the next; every other figure is measured on every step.
In a reach episode (which ends at the first reach) only `min_player_gap`,
`player_contacts` and the blocking figures are measured; the rest are None. A squad's
top-level figure is the aggregate over all its members: the worst member's (lowest
in-range and in-band share, longest lag, most reversals and sharp turns, highest rest speed, least
gap, longest blocking, lowest sight share) or the mean over all members (distance,
efficiency); `player_contacts` counts begin events with the player's body (the world).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.episode.metrics import VECTOR_FROM
from pathfollow.model.types import FOLLOW_RANGE_SLACK
from pathfollow.sim.world import World

IN_RANGE_SLACK = FOLLOW_RANGE_SLACK  # units beyond the follow distance still in range
MOVING_SPEED = 0.2  # units/s: slower than this, a heading is not judged
REST_AFTER_S = 1.0  # s the player must have stood before the follower should be at rest
REVERSAL_COS = 0.0  # cos 90 degrees, exactly: a right-angle turn is not a reversal
SHARP_COS = 0.5  # cos 60 degrees, exactly
BLOCK_AHEAD = 3.0  # units ahead of the walking player a follower is in its way within
BLOCK_SLACK = 0.1  # units beyond the two radii, across the player's line, still in its way
SIGHT_EVERY = 6  # steps between looks at a big squad's sight of the player (0.1 s at 60 Hz)


@dataclass
class _Phase:
    """Running sums of one stretch of an episode (a follow phase, or the whole of it)."""

    steps: int = 0
    in_range: int = 0
    distance_sum: float = 0.0  # units
    lag_start: float | None = None  # s: when the current stretch out of range began
    max_lag: float = 0.0  # s
    reversals: int = 0
    sharp: int = 0
    rest_speed_sum: float = 0.0  # units/s, over the rest steps
    rest_steps: int = 0
    sight: int = 0  # steps with a line of sight to the player
    in_band: int = 0  # steps within the follow band

    def add(
        self,
        t: float,
        d: float,
        in_range: bool,
        turn: float | None,
        rest: float | None,
        sight: bool,
        in_band: bool,
    ) -> None:
        """One step at time t (s): distance d to the target, the turn cosine from the
        step before (None unless both moved), the speed if the player rests and whether
        the follower sees the player."""
        self.steps += 1
        self.sight += sight
        self.in_band += in_band
        self.distance_sum += d
        if in_range:
            self.in_range += 1
            if self.lag_start is not None:
                self.max_lag = max(self.max_lag, t - self.lag_start)
                self.lag_start = None
        elif self.lag_start is None:
            self.lag_start = t
        if turn is not None:
            self.reversals += turn < REVERSAL_COS
            self.sharp += turn < SHARP_COS
        if rest is not None:
            self.rest_speed_sum += rest
            self.rest_steps += 1

    def figures(self, t_end: float, dt: float) -> dict[str, float | None]:
        """The follow figures of this stretch, ending at t_end (s)."""
        steps = self.steps
        lag = self.max_lag
        if self.lag_start is not None:
            lag = max(lag, t_end - self.lag_start)
        minutes = steps * dt / 60.0
        return {
            "follow_in_range": self.in_range / steps if steps else None,
            "band_share": self.in_band / steps if steps else None,
            "follow_mean_distance": self.distance_sum / steps if steps else None,
            "follow_max_lag": lag if steps else None,
            "heading_reversals_per_min": self.reversals / minutes if minutes else None,
            "sharp_turns_per_min": self.sharp / minutes if minutes else None,
            "rest_speed_mean": self.rest_speed_sum / self.rest_steps if self.rest_steps else None,
            "sight_share": self.sight / steps if steps else None,
        }


@dataclass
class _Member:
    started: float | None = None  # s: the arrival
    follow: _Phase = field(default_factory=_Phase)  # from the arrival on
    whole: _Phase = field(default_factory=_Phase)  # every step, for one that never arrives
    min_gap: float = math.inf
    last_velocity: Vec | None = None
    blocking_steps: int = 0  # steps in the walking player's way


@numba.njit(cache=True)
def _add_phases(
    who: np.ndarray,
    t: float,
    d: np.ndarray,
    in_range: np.ndarray,
    turn: np.ndarray,
    rest: np.ndarray,
    sight: np.ndarray,
    in_band: np.ndarray,
    steps: np.ndarray,
    ranged: np.ndarray,
    distance_sum: np.ndarray,
    lag_start: np.ndarray,
    max_lag: np.ndarray,
    reversals: np.ndarray,
    sharp: np.ndarray,
    rest_speed_sum: np.ndarray,
    rest_steps: np.ndarray,
    seen: np.ndarray,
    banded: np.ndarray,
) -> None:
    """`_Phase.add` member by member, for the members `who`, in one compiled pass."""
    for i in range(len(who)):
        if not who[i]:
            continue
        steps[i] += 1
        seen[i] += sight[i]
        banded[i] += in_band[i]
        distance_sum[i] += d[i]
        if in_range[i]:
            ranged[i] += 1
            if not math.isnan(lag_start[i]):
                max_lag[i] = max(max_lag[i], t - lag_start[i])
                lag_start[i] = math.nan
        elif math.isnan(lag_start[i]):
            lag_start[i] = t
        if not math.isnan(turn[i]):
            reversals[i] += turn[i] < REVERSAL_COS
            sharp[i] += turn[i] < SHARP_COS
        if not math.isnan(rest[i]):
            rest_speed_sum[i] += rest[i]
            rest_steps[i] += 1


class _Phases:
    """`_Phase` for every member of a big squad at once: one array per running sum."""

    def __init__(self, n: int) -> None:
        self.steps = np.zeros(n, dtype=np.int64)
        self.in_range = np.zeros(n, dtype=np.int64)
        self.distance_sum = np.zeros(n)
        self.lag_start = np.full(n, math.nan)  # s, NaN: in range
        self.max_lag = np.zeros(n)
        self.reversals = np.zeros(n, dtype=np.int64)
        self.sharp = np.zeros(n, dtype=np.int64)
        self.rest_speed_sum = np.zeros(n)
        self.rest_steps = np.zeros(n, dtype=np.int64)
        self.sight = np.zeros(n, dtype=np.int64)
        self.in_band = np.zeros(n, dtype=np.int64)

    def add(self, who: np.ndarray, t: float, step: dict[str, np.ndarray]) -> None:
        """`_Phase.add` for the members `who` (bool mask) at time t: `step` holds every
        member's d, in_range, turn (NaN: none), rest (NaN: none), sight, in_band (one
        compiled pass, `_add_phases`)."""
        _add_phases(
            who, t, step["d"], step["in_range"], step["turn"], step["rest"], step["sight"],
            step["in_band"], self.steps, self.in_range, self.distance_sum, self.lag_start,
            self.max_lag, self.reversals, self.sharp, self.rest_speed_sum, self.rest_steps,
            self.sight, self.in_band,
        )  # fmt: skip

    def phase(self, i: int) -> _Phase:
        """Member i's sums as a `_Phase`."""
        lag_start = float(self.lag_start[i])
        return _Phase(
            steps=int(self.steps[i]),
            in_range=int(self.in_range[i]),
            distance_sum=float(self.distance_sum[i]),
            lag_start=None if math.isnan(lag_start) else lag_start,
            max_lag=float(self.max_lag[i]),
            reversals=int(self.reversals[i]),
            sharp=int(self.sharp[i]),
            rest_speed_sum=float(self.rest_speed_sum[i]),
            rest_steps=int(self.rest_steps[i]),
            sight=int(self.sight[i]),
            in_band=int(self.in_band[i]),
        )


class _SquadArrays:
    """The per-member bookkeeping of `FollowWatch` for a big squad, in arrays: each
    step one array operation per measure for all members (the distances np.hypot's)."""

    def __init__(self, world: World, bands: Sequence[tuple[float, float]]) -> None:
        followers = world.scenario.followers
        n = len(followers)
        self.radius = np.array([f.radius for f in followers])
        self.near = np.array([b[0] for b in bands])
        self.far = np.array([b[1] for b in bands])
        self.min_gap = np.full(n, math.inf)
        self.blocking_steps = np.zeros(n, dtype=np.int64)
        self.started = np.full(n, math.nan)  # s, NaN: not yet arrived
        self.last_velocity = np.zeros((n, 2))
        self.has_last = np.zeros(n, dtype=bool)
        self.follow = _Phases(n)
        self.whole = _Phases(n)
        self._seen: np.ndarray | None = None  # the last look's sight of the player
        self._looks = 0  # steps measured

    def record(self, world: World, ctx: dict[str, Any]) -> None:
        """One step's measures of every member (`FollowWatch.record`'s loop)."""
        player = np.array(world.player_position)
        positions, velocities = world.positions_array(), world.velocities_array()
        rel = positions - player
        gap = np.hypot(rel[:, 0], rel[:, 1]) - self.radius - ctx["body"]
        np.minimum(self.min_gap, gap, out=self.min_gap)
        if ctx["walking"]:
            hx, hy = ctx["heading"]
            ahead = rel[:, 0] * hx + rel[:, 1] * hy
            across = np.abs(rel[:, 0] * hy - rel[:, 1] * hx)
            self.blocking_steps += (
                (ahead > 0.0)
                & (ahead <= BLOCK_AHEAD)
                & (across < self.radius + ctx["body"] + BLOCK_SLACK)
            )
        if not ctx["following"]:
            return
        t = ctx["t"]
        to_target = positions - world.targets_array()
        d = np.hypot(to_target[:, 0], to_target[:, 1])
        self.started[np.isnan(self.started) & world.within_reach_all()] = t
        speed = np.hypot(velocities[:, 0], velocities[:, 1])
        last = self.last_velocity
        last_speed = np.hypot(last[:, 0], last[:, 1])
        judged = self.has_last & (speed > MOVING_SPEED) & (last_speed > MOVING_SPEED)
        with np.errstate(invalid="ignore", divide="ignore"):
            cosine = (last[:, 0] * velocities[:, 0] + last[:, 1] * velocities[:, 1]) / (
                last_speed * speed
            )
        step = {
            "d": d,
            "in_range": d <= self.far,
            "in_band": (self.near <= d) & (d <= self.far),
            "turn": np.where(judged, cosine, math.nan),
            "rest": speed if ctx["resting"] else np.full(len(d), math.nan),
            "sight": self._sight(world),
        }
        self.whole.add(np.ones(len(d), dtype=bool), t, step)
        self.follow.add(~np.isnan(self.started), t, step)
        self.last_velocity = velocities.copy()
        self.has_last[:] = True

    def _sight(self, world: World) -> np.ndarray:
        """Each member's line of sight to the player (`World.sight_of_player`), looked
        at every SIGHT_EVERY steps and standing for the steps up to the next look."""
        if self._seen is None or self._looks % SIGHT_EVERY == 0:
            self._seen = world.sight_of_player()
        self._looks += 1
        return self._seen

    def members(self) -> list[_Member]:
        """Each member's bookkeeping as a `_Member`."""
        out = []
        for i in range(len(self.radius)):
            started = float(self.started[i])
            vx, vy = self.last_velocity[i].tolist()
            out.append(
                _Member(
                    started=None if math.isnan(started) else started,
                    follow=self.follow.phase(i),
                    whole=self.whole.phase(i),
                    min_gap=float(self.min_gap[i]),
                    last_velocity=(vx, vy) if self.has_last[i] else None,
                    blocking_steps=int(self.blocking_steps[i]),
                )
            )
        return out


class FollowWatch:
    """Per-step bookkeeping of the follow metrics of one episode (see the module doc);
    a squad of VECTOR_FROM or more is kept in arrays (`_SquadArrays`)."""

    def __init__(
        self, world: World, bands: Sequence[tuple[float, float] | None] | None = None
    ) -> None:
        self.scenario = world.scenario
        self.members = [_Member() for _ in world.scenario.followers]
        self.player_last = world.player_position
        self.player_path = 0.0
        self.player_still_since: float | None = 0.0  # s, None while it walks
        self.walking_steps = 0  # steps on which the player walked
        # Each follower's follow band (units, centre to its target): `bands` gives some
        # (a formation widens its members'); an offset slot's runs from the slot out
        # to its range; else the follower's own.
        given = list(bands) if bands is not None else [None] * len(world.scenario.followers)
        body = world.scenario.player.radius
        self.bands = [
            band if band is not None else (0.0, f.range_distance) if f.offset else f.band(body)
            for f, band in zip(world.scenario.followers, given, strict=True)
        ]
        big = len(self.bands) >= VECTOR_FROM
        self._arrays = _SquadArrays(world, self.bands) if big else None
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
        following = self.scenario.mode == "follow"
        speed = math.hypot(*pv)
        walking = not first and speed > MOVING_SPEED
        bands = self.bands
        self.walking_steps += walking
        if self._arrays is not None:
            heading = (pv[0] / speed, pv[1] / speed) if walking else (0.0, 0.0)
            context = {"t": t, "body": body, "walking": walking, "heading": heading,
                       "following": following, "resting": resting}  # fmt: skip
            self._arrays.record(world, context)
            return
        for i, (m, f) in enumerate(zip(self.members, self.scenario.followers, strict=True)):
            position, velocity = world.follower_pose(i)
            m.min_gap = min(m.min_gap, math.dist(position, player) - f.radius - body)
            if walking:
                hx, hy = pv[0] / speed, pv[1] / speed
                rx, ry = position[0] - player[0], position[1] - player[1]
                ahead, across = rx * hx + ry * hy, abs(rx * hy - ry * hx)
                m.blocking_steps += 0.0 < ahead <= BLOCK_AHEAD and across < (
                    f.radius + body + BLOCK_SLACK
                )
            if not following:  # reach mode: only the gap and blocking are measured
                continue
            d = math.dist(position, world.target_of(i))
            if m.started is None and world.within_reach(i):
                m.started = t
            near, far = bands[i]
            in_range = d <= far
            in_band = near <= d <= far
            turn = None if m.last_velocity is None else _turn_cosine(m.last_velocity, velocity)
            rest = math.hypot(*velocity) if resting else None
            sight = world.line_of_sight(position, player, 0.0, False)
            m.whole.add(t, d, in_range, turn, rest, sight, in_band)
            if m.started is not None:
                m.follow.add(t, d, in_range, turn, rest, sight, in_band)
            m.last_velocity = velocity

    def results(self, world: World, path_lengths: list[float]) -> dict[str, Any]:
        """The follow fields of the episode result: the squad's, and per member."""
        t_end = world.t
        each = []
        following = self.scenario.mode == "follow"
        members = self._arrays.members() if self._arrays is not None else self.members
        for m, path in zip(members, path_lengths, strict=True):
            if following:
                phase = m.follow if m.started is not None else m.whole
                figures = phase.figures(t_end, world.dt)
            else:
                figures = dict.fromkeys(_Phase().figures(t_end, world.dt))
            each.append(
                {
                    **figures,
                    "min_player_gap": m.min_gap,
                    "blocking_time": m.blocking_steps * world.dt,
                    "blocking_share": (
                        m.blocking_steps / self.walking_steps if self.walking_steps else None
                    ),
                    "path_efficiency": (
                        path / self.player_path if following and self.player_path > 0 else None
                    ),
                }
            )
        squad: dict[str, Any] = {}
        picks: tuple[tuple[str, Callable[[list[float]], float]], ...] = (
            ("follow_in_range", min),
            ("band_share", min),
            ("follow_max_lag", max),
            ("heading_reversals_per_min", max),
            ("sharp_turns_per_min", max),
            ("rest_speed_mean", max),
            ("min_player_gap", min),
            ("blocking_time", max),
            ("blocking_share", max),
            ("sight_share", min),
            ("follow_mean_distance", statistics.fmean),
            ("path_efficiency", statistics.fmean),
        )
        for key, pick in picks:
            values = [float(v) for e in each if (v := e[key]) is not None]
            squad[key] = pick(values) if values else None
        squad["player_contacts"] = world.player_contacts
        squad["members"] = each
        return squad


def _turn_cosine(a: Vec, b: Vec) -> float | None:
    """Cosine of the turn from velocity a to velocity b; None unless both move."""
    sa, sb = math.hypot(*a), math.hypot(*b)
    if sa <= MOVING_SPEED or sb <= MOVING_SPEED:
        return None
    return (a[0] * b[0] + a[1] * b[1]) / (sa * sb)
