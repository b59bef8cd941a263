"""Difficulty metrics of a world, after BARN (Perille et al., "Benchmarking Metric Ground
Navigation", SSRR 2020) and, for moving obstacles, Shi et al. 2024's survivability.

All are measured along the follower's shortest path (experiments.lower_bound), sampled
every SAMPLE_STEP units, with rays cast by sphere tracing the wall distance field:

- `difficulty_clearance` (units): mean distance from the path to the closest wall, each
  capped at the distance field's 4-unit range
  (BARN's "distance to closest obstacle"; lower is harder).
- `difficulty_visibility` (units): mean free length of RAYS rays of at most RAY_RANGE
  from each path point (BARN's "average visibility"; lower is harder).
- `difficulty_dispersion`: mean number of alternations, going round the rays of a
  point, between a ray that reaches RAY_RANGE and one that is blocked (BARN's
  "dispersion": how many openings surround the path).
- `difficulty_characteristic` (units): mean over path points of the width along the
  axis of least visibility, min over axes of ray(theta) + ray(theta + pi) (BARN's
  "characteristic dimension").
- `difficulty_tortuosity`: shortest path length over the straight-line distance.
- `difficulty_survivability`: share of (path point, time) samples over SURVIVE_S at
  which a standing disc of the follower's radius is not touched by a moving obstacle
  (1 without moving obstacles; lower is harder).

A world whose player walks is measured to where the player stops; a world with no
path gets None for every metric.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import Any

import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.experiments.lower_bound import shortest_path
from pathfollow.model.scenario import Scenario
from pathfollow.nav.distance_field import wall_distance_field

SAMPLE_STEP = 0.5  # units between path samples
RAYS = 16  # rays per path point
RAY_RANGE = 10.0  # units: a ray longer than this counts as open
TRACE_STEPS = 48  # sphere-tracing iterations per ray
MIN_STEP = 0.05  # units: smallest tracing step
SURVIVE_S = 20.0  # s of obstacle motion the survivability samples
SURVIVE_DT = 0.25  # s between survivability samples
METRICS = (
    "difficulty_clearance",
    "difficulty_visibility",
    "difficulty_dispersion",
    "difficulty_characteristic",
    "difficulty_tortuosity",
    "difficulty_survivability",
)


def _resample(path: list[Vec], step: float) -> np.ndarray:
    out = [path[0]]
    for a, b in itertools.pairwise(path):
        n = max(1, math.ceil(math.dist(a, b) / step))
        out += [
            (a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(1, n + 1)
        ]
    return np.array(out)


def _rays(scenario: Scenario, points: np.ndarray) -> np.ndarray:
    """(n, RAYS) free length of each ray, capped at RAY_RANGE (sphere tracing)."""
    field = wall_distance_field(scenario.level)
    angles = np.arange(RAYS) * (2.0 * math.pi / RAYS)
    dx, dy = np.cos(angles)[None, :], np.sin(angles)[None, :]
    t = np.zeros((len(points), RAYS))
    done = np.zeros_like(t, dtype=bool)
    for _ in range(TRACE_STEPS):
        x = points[:, :1] + dx * t
        y = points[:, 1:] + dy * t
        d = field.sample(x, y)
        done |= (d <= 0.0) | (t >= RAY_RANGE)
        t = np.where(done, t, t + np.maximum(d, MIN_STEP))
    result: np.ndarray = np.minimum(t, RAY_RANGE)
    return result


def _survivability(scenario: Scenario, points: np.ndarray, radius: float) -> float:
    if not scenario.obstacles:
        return 1.0
    times = np.arange(0.0, SURVIVE_S, SURVIVE_DT)
    safe = np.ones((len(points), len(times)), dtype=bool)
    for ob in scenario.obstacles:
        script = ob.script()
        for k, t in enumerate(times):
            footprint = ob.shape.footprint(script.position(float(t)))
            x0, y0, x1, y1 = footprint.bounds()
            near = np.flatnonzero(
                (points[:, 0] > x0 - radius)
                & (points[:, 0] < x1 + radius)
                & (points[:, 1] > y0 - radius)
                & (points[:, 1] < y1 + radius)
            )
            for i in near:
                p = (float(points[i, 0]), float(points[i, 1]))
                if footprint.distance_to_segment(p, p) < radius:
                    safe[i, k] = False
    return float(safe.mean())


def difficulty(scenario: Scenario) -> dict[str, Any]:
    """The six metrics of `scenario` for its first follower (None when no path)."""
    player = scenario.player
    goal = player.path[-1] if player.path else player.position
    standing = dataclasses.replace(
        scenario, player=dataclasses.replace(player, position=goal, path=())
    )
    path = shortest_path(standing)
    if path is None or len(path) < 2:
        return dict.fromkeys(METRICS)
    points = _resample(path, SAMPLE_STEP)
    rays = _rays(scenario, points)
    clearance = wall_distance_field(scenario.level).sample(points[:, 0], points[:, 1])
    open_ = rays >= RAY_RANGE - 1e-9
    alternations = (open_ != np.roll(open_, 1, axis=1)).sum(axis=1)
    half = RAYS // 2
    widths = (rays[:, :half] + rays[:, half:]).min(axis=1)
    length = float(np.sum(np.hypot(*np.diff(np.array(path), axis=0).T)))
    straight = math.dist(path[0], path[-1])
    return {
        "difficulty_clearance": float(clearance.mean()),
        "difficulty_visibility": float(rays.mean()),
        "difficulty_dispersion": float(alternations.mean()),
        "difficulty_characteristic": float(widths.mean()),
        "difficulty_tortuosity": length / straight if straight > 1e-9 else 1.0,
        "difficulty_survivability": _survivability(scenario, points, scenario.followers[0].radius),
    }


def spearman(xs: list[float], ys: list[float]) -> float | None:
    """Spearman's rank correlation (average ranks for ties); None if undefined."""
    if len(xs) < 3:
        return None

    def ranks(values: list[float]) -> np.ndarray:
        order = np.argsort(values, kind="mergesort")
        r = np.empty(len(values))
        sorted_values = np.asarray(values)[order]
        i = 0
        while i < len(values):
            j = i
            while j + 1 < len(values) and sorted_values[j + 1] == sorted_values[i]:
                j += 1
            r[order[i : j + 1]] = (i + j) / 2.0
            i = j + 1
        return r

    rx, ry = ranks(xs), ranks(ys)
    if rx.std() == 0.0 or ry.std() == 0.0:
        return None
    return float(np.corrcoef(rx, ry)[0, 1])
