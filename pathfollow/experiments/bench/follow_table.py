"""`bench follow`: the follow-mode table of docs/follow.md, every controller on the
bundled follow scenarios and on moving and complex held for 60 s, measured from the
trace alone (docs/cli.md, `bench follow`).

One Markdown table, the one in docs/follow.md, "Every controller in follow mode". The
metrics are computed here from the trace's positions and velocities, not taken from
the episode result, so the table is an independent reading of what the followers did.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from pathfollow.episode.follow import BLOCK_AHEAD, BLOCK_SLACK, MOVING_SPEED
from pathfollow.episode.runner import run_episode
from pathfollow.model.paths import BUNDLED_DIR
from pathfollow.model.scenario import parse_scenario

CONTROLLERS = ("pf", "astar", "astar-orca", "dpc", "direct")
HELD = {"moving": 60.0, "complex": 60.0}  # reach scenarios held for this long (s)
SCENARIOS = BUNDLED_DIR  # the bundled scenario files


def worlds() -> list[tuple[str, dict[str, Any]]]:
    """(name, raw document) of each follow-mode scenario and each one HELD, by file name."""
    out = []
    for path in sorted(SCENARIOS.glob("*.toml")):
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        name = raw["scenario"]["name"]
        if name in HELD:
            raw["scenario"]["time_limit"] = HELD[name]
        elif raw["scenario"].get("mode") != "follow":
            continue
        out.append((name, raw))
    return out


def measures(scenario: Any, rows: list[tuple[float, ...]]) -> dict[str, float]:
    """The table's figures from the trace rows of follower 0; empty if it never reached."""
    a = np.array(rows)
    t, player, follower, velocity = a[:, 0], a[:, 1:3], a[:, 3:5], a[:, 5:7]
    f = scenario.followers[0]
    near_edge, far_edge = f.band(scenario.player.radius)
    d = np.hypot(*(follower - player).T)
    hits = np.flatnonzero(d <= f.arrival_distance("follow"))
    if not hits.size:
        return {}
    k0 = int(hits[0])
    speed = np.hypot(*velocity.T)
    moving = (speed[1:] > 0.2) & (speed[:-1] > 0.2)
    cos = np.sum(velocity[1:] * velocity[:-1], axis=1) / np.maximum(speed[1:] * speed[:-1], 1e-12)
    minutes = max((t[-1] - t[k0]) / 60.0, 1e-9)
    standing = np.r_[True, np.hypot(*np.diff(player, axis=0).T) < 1e-12]
    still = np.zeros(len(t))
    for k in range(1, len(t)):
        still[k] = still[k - 1] + t[k] - t[k - 1] if standing[k] else 0.0
    rest = (still >= 1.0) & (np.arange(len(t)) > k0)
    # In the walking player's way (episode/follow.py, `blocking_share`): ahead of it
    # along its velocity (from its positions) within BLOCK_AHEAD, across its line
    # nearer than the two radii and BLOCK_SLACK.
    step = np.diff(player, axis=0)
    pace = np.hypot(*step.T) / np.maximum(np.diff(t), 1e-12)
    walking = pace > MOVING_SPEED
    heading = step / np.maximum(np.hypot(*step.T), 1e-12)[:, None]
    rel = follower[1:] - player[1:]
    ahead = np.sum(rel * heading, axis=1)
    across = np.abs(rel[:, 0] * heading[:, 1] - rel[:, 1] * heading[:, 0])
    near = f.radius + scenario.player.radius + BLOCK_SLACK
    in_way = walking & (ahead > 0.0) & (ahead <= BLOCK_AHEAD) & (across < near)
    return {
        "reach": float(t[k0]),
        "in_range": float(np.mean(d[k0:] <= f.range_distance)),
        "in_band": float(np.mean((d[k0:] >= near_edge) & (d[k0:] <= far_edge))),
        "distance": float(np.mean(d[k0:])),
        "gap": float(np.min(d)) - f.radius - scenario.player.radius,
        "reversals": float(np.sum((moving & (cos < 0.0))[k0:])) / minutes,
        "sharp": float(np.sum((moving & (cos < 0.5))[k0:])) / minutes,
        "rest": float(np.mean(speed[rest])) if rest.any() else math.nan,
        "in_way": float(np.sum(in_way) / np.sum(walking)) if walking.any() else math.nan,
    }


def episode(scenario: Any, controller: str) -> list[tuple[float, ...]]:
    """The trace rows of one follow-mode episode, seed 0."""
    _, rec = run_episode(scenario, controller, 0, mode="follow", record_trace=True)
    rows: list[tuple[float, ...]] = rec.rows
    return rows


def follow_lines(controllers: Sequence[str] | None = None) -> Iterator[str]:
    """The table, a row per scenario and controller (default CONTROLLERS), line by line."""
    wanted = list(controllers or CONTROLLERS)
    yield (
        "| scenario | controller | first reach (s) | in range | in band | mean distance "
        "| least gap | reversals/min | sharp turns/min | speed at rest | in the way |"
    )
    yield "|---" * 11 + "|"
    for name, raw in worlds():
        scenario = parse_scenario(raw, f"{name}.toml")
        label = name
        for controller in wanted:
            m = measures(scenario, episode(scenario, controller))
            if not m:
                yield f"| {label} | {controller} | not reached | | | | | | | | |"
                continue
            rest = "-" if math.isnan(m["rest"]) else f"{m['rest']:.2f}"  # never stood
            way = "-" if math.isnan(m["in_way"]) else f"{100 * m['in_way']:.1f} %"  # stands
            yield (
                f"| {label} | {controller} | {m['reach']:.2f} | {m['in_range']:.3f} "
                f"| {m['in_band']:.3f} | {m['distance']:.3f} | {m['gap']:+.3f} "
                f"| {m['reversals']:.0f} "
                f"| {m['sharp']:.0f} | {rest} | {way} |"
            )
