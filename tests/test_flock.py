"""The boids flock (pathfollow/flock.py): each steering rule in isolation, containment,
speed limits, spawning, determinism, the `--boids` flag, and the safety promise that no
boid ever ends inside a wall or a moving obstacle.

Wall and obstacle checks use exact geometry computed here with numpy from the piece
definitions (capsule: point-segment distance minus radius; convex polygon: edge cross
products), never the flock's own distance field, so they do not share its errors.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from pathfollow.agents.flock import (
    OBSTACLE_COLUMNS,
    SPAWN_TRIES,
    WALL_MARGIN,
    Flock,
    _flock_step,
    _flock_step_parallel,
    obstacle_rows,
)
from pathfollow.base.geometry import Capsule, ConvexPolygon, Piece
from pathfollow.cli.main import main
from pathfollow.episode.runner import Episode
from pathfollow.model.scenario import (
    BUNDLED_DIR,
    Scenario,
    ScenarioError,
    load_scenario,
)
from pathfollow.nav.distance_field import DistanceField, wall_distance_field

from helpers import SIZE, box_wall, coord, layout, polyline_wall, scenario_from

DT = 1.0 / 60.0
NO_OBSTACLES = np.zeros((0, OBSTACLE_COLUMNS))
FULL_BOUNDS = np.array([0.0, 0.0, 40.0, 40.0])  # the whole empty 40x40 world
# Kernel parameter order, as built in Flock.__init__.
PARAM_NAMES = (
    "neighbour_radius",
    "separation_radius",
    "speed",
    "max_speed",
    "separation",
    "alignment",
    "cohesion",
    "avoidance",
    "goal",
    "swarm_radius",
    "containment",
    "avoid_range",
    "max_force",
    "margin",
    "max_neighbours",
)
P = {name: i for i, name in enumerate(PARAM_NAMES)}
WEIGHTS = ("separation", "alignment", "cohesion", "avoidance", "goal", "containment")
WIDEST_SPAWN = 1.5 ** (SPAWN_TRIES - 1)  # factor: the documented fallback's last disc


# ----------------------------------------------------------------------------- geometry


def _segment_distance(x: Any, y: Any, ax: Any, ay: Any, bx: Any, by: Any) -> np.ndarray:
    """Exact distance from points (x, y) to segments ab (Ericson 5.1.2); every argument
    broadcasts, so one segment per row (time step) works as well as one for all."""
    abx, aby = bx - ax, by - ay
    denom = abx * abx + aby * aby
    safe = np.where(denom == 0.0, 1.0, denom)
    t = np.where(denom == 0.0, 0.0, np.clip(((x - ax) * abx + (y - ay) * aby) / safe, 0.0, 1.0))
    result: np.ndarray = np.hypot(x - (ax + t * abx), y - (ay + t * aby))
    return result


def _polygon_distance(x: Any, y: Any, vx: Sequence[Any], vy: Sequence[Any]) -> np.ndarray:
    """Signed distance to a convex polygon with vertices (vx[i], vy[i]): negative inside,
    0 on the boundary. The winding is worked out here (the stored one is not trusted)."""
    n = len(vx)
    area = sum(vx[i] * vy[(i + 1) % n] - vx[(i + 1) % n] * vy[i] for i in range(n))
    winding = np.where(np.asarray(area) > 0.0, 1.0, -1.0)
    inside = np.ones(np.broadcast(x, vx[0]).shape, dtype=bool)
    edge = np.full(inside.shape, np.inf)
    for i in range(n):
        ax, ay, bx, by = vx[i], vy[i], vx[(i + 1) % n], vy[(i + 1) % n]
        crossing = (bx - ax) * (y - ay) - (by - ay) * (x - ax)
        inside &= winding * crossing >= 0.0  # left of every (ccw) edge, or on it
        edge = np.minimum(edge, _segment_distance(x, y, ax, ay, bx, by))
    result: np.ndarray = np.where(inside, -edge, edge)
    return result


def exact_distance(piece: Piece, x: Any, y: Any) -> np.ndarray:
    """Signed distance from points to a capsule or convex polygon: <= 0 inside or on it."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if isinstance(piece, Capsule):
        (ax, ay), (bx, by) = piece.a, piece.b
        return _segment_distance(x, y, ax, ay, bx, by) - piece.radius
    assert isinstance(piece, ConvexPolygon)
    return _polygon_distance(x, y, [v[0] for v in piece.vertices], [v[1] for v in piece.vertices])


def footprint_distance(pieces: Sequence[Piece], x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Like exact_distance with one piece per row of x, y (steps, N): a moving obstacle's
    footprint at every step, all of one kind and vertex count."""
    first = pieces[0]
    if isinstance(first, Capsule):
        a = np.array([p.a for p in pieces])[:, None, :]  # type: ignore[union-attr]
        b = np.array([p.b for p in pieces])[:, None, :]  # type: ignore[union-attr]
        d = _segment_distance(x, y, a[..., 0], a[..., 1], b[..., 0], b[..., 1])
        return d - first.radius
    verts = np.array([p.vertices for p in pieces])  # type: ignore[union-attr]  # (steps, V, 2)
    v = verts.shape[1]
    return _polygon_distance(
        x,
        y,
        [verts[:, i, 0][:, None] for i in range(v)],
        [verts[:, i, 1][:, None] for i in range(v)],
    )


def wall_clearance(scenario: Scenario, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Exact distance from points to the nearest wall piece (inf with no walls)."""
    best = np.full(np.shape(x), np.inf)
    for _, piece in scenario.wall_pieces():
        best = np.minimum(best, exact_distance(piece, x, y))
    return best


def obstacle_clearance(
    scenario: Scenario, positions: Sequence[tuple[float, float]], x: np.ndarray, y: np.ndarray
) -> np.ndarray:
    """Exact distance from points to the nearest moving-obstacle footprint."""
    best = np.full(np.shape(x), np.inf)
    for ob, at in zip(scenario.obstacles, positions, strict=True):
        best = np.minimum(best, exact_distance(ob.shape.footprint(at), x, y))
    return best


def inside_world(scenario: Scenario, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    w, h = scenario.size
    return (x > 0.0) & (x < w) & (y > 0.0) & (y < h)


def crosses_segment(
    p: np.ndarray, q: np.ndarray, a: Sequence[float], b: Sequence[float]
) -> np.ndarray:
    """Per row, does the move p -> q properly cross segment ab (orientation signs)?"""

    def orient(o: Any, u: Any, v: Any) -> Any:
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (
            v[..., 0] - o[..., 0]
        )

    a_arr, b_arr = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    d1, d2 = orient(a_arr, b_arr, p), orient(a_arr, b_arr, q)
    d3, d4 = orient(p, q, a_arr), orient(p, q, b_arr)
    result: np.ndarray = (d1 * d2 < 0.0) & (d3 * d4 < 0.0)
    return result


def test_exact_geometry_agrees_with_the_piece_definitions() -> None:
    """The oracle used below matches geometry.py's point distances (sign and size)."""
    scenario = load_scenario(BUNDLED_DIR / "complex.toml")
    rng = np.random.default_rng(3)
    x, y = rng.uniform(0.0, 40.0, 400), rng.uniform(0.0, 40.0, 400)
    for _, piece in scenario.wall_pieces():
        mine = exact_distance(piece, x, y)
        theirs = np.array(
            [piece.distance_to_segment((a, b), (a, b)) for a, b in zip(x, y, strict=True)]
        )
        # geometry.py reports 0 (not a negative depth) for points inside a polygon.
        np.testing.assert_allclose(np.maximum(mine, 0.0), np.maximum(theirs, 0.0), atol=1e-9)
        assert np.array_equal(mine <= 0.0, theirs <= 0.0)
    assert (wall_clearance(scenario, x, y) <= 0.0).any(), "the sample must hit some wall"


def test_exact_footprints_agree_with_the_obstacle_shapes() -> None:
    """Per-step footprints (boxes and a circle) match geometry.py, row by row."""
    scenario = load_scenario(BUNDLED_DIR / "moving.toml")
    rng = np.random.default_rng(4)
    x, y = rng.uniform(0.0, 40.0, (5, 300)), rng.uniform(0.0, 40.0, (5, 300))
    hits = 0
    for ob in scenario.obstacles:
        centres = [(float(a), float(b)) for a, b in rng.uniform(5.0, 35.0, (5, 2))]
        pieces = [ob.shape.footprint(c) for c in centres]
        rows = footprint_distance(pieces, x, y)
        for k, piece in enumerate(pieces):
            theirs = np.array(
                [piece.distance_to_segment((a, b), (a, b)) for a, b in zip(x[k], y[k], strict=True)]
            )
            np.testing.assert_allclose(rows[k], exact_distance(piece, x[k], y[k]), atol=1e-12)
            np.testing.assert_allclose(np.maximum(rows[k], 0.0), np.maximum(theirs, 0.0), atol=1e-9)
            assert np.array_equal(rows[k] <= 0.0, theirs <= 0.0)
            hits += int((theirs <= 0.0).sum())
    assert hits > 0, "the sample must hit some footprint"


# ----------------------------------------------------------------------------- kernel


EMPTY = scenario_from(flock={"count": 0})
EMPTY_FIELD = wall_distance_field(EMPTY.level)


def isolated_params(scenario: Scenario = EMPTY, **values: float) -> np.ndarray:
    """Flock.__init__'s params with every rule weight zero except those given."""
    params = Flock(scenario, np.random.default_rng(0)).params.copy()
    for name in WEIGHTS:
        params[P[name]] = 0.0
    for name, value in values.items():
        params[P[name]] = value
    return params


def test_param_order_matches_flock_params() -> None:
    """The index map used by these tests is the order Flock.__init__ builds."""
    scenario = scenario_from(
        flock={
            "count": 0,
            "neighbour_radius": 3.1,
            "separation_radius": 1.1,
            "speed": 2.5,
            "max_speed": 4.5,
            "separation": 6.1,
            "alignment": 2.1,
            "cohesion": 5.1,
            "avoidance": 2.2,
            "goal": 1.1,
            "swarm_radius": 14.0,
            "containment": 9.0,
            "avoid_range": 1.9,
            "max_force": 9.5,
        }
    )
    params = Flock(scenario, np.random.default_rng(0)).params
    assert params.shape == (len(PARAM_NAMES),)
    for name in PARAM_NAMES:
        if name != "margin":
            assert params[P[name]] == getattr(scenario.flock, name), name
    assert params[P["margin"]] == WALL_MARGIN


def state(positions: Any, velocities: Any) -> list[np.ndarray]:
    """Kernel arrays px, py, vx, vy (contiguous float64) from (N, 2) positions, velocities."""
    pos = np.array(positions, dtype=np.float64).reshape(-1, 2)
    vel = np.array(velocities, dtype=np.float64).reshape(-1, 2)
    return [np.ascontiguousarray(a) for a in (pos[:, 0], pos[:, 1], vel[:, 0], vel[:, 1])]


def run_kernel(
    boids: list,
    params: np.ndarray,
    steps: int,
    *,
    goal: tuple[float, float],
    anchor: tuple[float, float] = (20.0, 20.0),
    bounds: np.ndarray = FULL_BOUNDS,
    field: DistanceField = EMPTY_FIELD,
    obstacles: np.ndarray = NO_OBSTACLES,
    dt: float = DT,
) -> tuple[np.ndarray, np.ndarray]:
    """Step the kernel; positions and velocities after every step, (steps, N, 2) each."""
    px, py, vx, vy = boids
    pos = np.empty((steps, px.shape[0], 2))
    vel = np.empty((steps, px.shape[0], 2))
    for k in range(steps):
        _flock_step(
            px,
            py,
            vx,
            vy,
            params,
            field.values,
            field.cell,
            obstacles,
            anchor[0],
            anchor[1],
            goal[0],
            goal[1],
            bounds,
            dt,
        )
        pos[k, :, 0], pos[k, :, 1] = px, py
        vel[k, :, 0], vel[k, :, 1] = vx, vy
    return pos, vel


def reference_step(
    boids: list, params: np.ndarray, goal: tuple[float, float], dt: float = DT
) -> tuple[np.ndarray, np.ndarray]:
    """One kernel step by brute force over all pairs, for boids far from walls and
    inside the swarm radius and bounds (so avoidance and containment are idle)."""
    px, py, vx, vy = (np.array(a) for a in boids)
    n = px.shape[0]
    max_speed, max_force = params[P["max_speed"]], params[P["max_force"]]

    def steer(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
        d = np.hypot(dx, dy)
        safe = np.where(d < 1e-12, 1.0, d)
        fx, fy = dx / safe * max_speed - vx, dy / safe * max_speed - vy
        f = np.hypot(fx, fy)
        k = np.where(f > max_force, max_force / np.where(f > 0, f, 1.0), 1.0)
        out = np.column_stack((fx * k, fy * k))
        out[d < 1e-12] = 0.0
        return out

    dx = px[None, :] - px[:, None]  # dx[i, j] = px[j] - px[i]
    dy = py[None, :] - py[:, None]
    d2 = dx * dx + dy * dy
    near = (d2 < params[P["neighbour_radius"]] ** 2) & ~np.eye(n, dtype=bool)
    close = near & (d2 < params[P["separation_radius"]] ** 2) & (d2 > 1e-12)
    count = near.sum(axis=1)
    safe_d2 = np.where(close, d2, 1.0)
    sep_x = -(np.where(close, dx / safe_d2, 0.0)).sum(axis=1)
    sep_y = -(np.where(close, dy / safe_d2, 0.0)).sum(axis=1)
    has = count > 0
    c = np.where(has, count, 1)
    acc = params[P["cohesion"]] * steer((dx * near).sum(1), (dy * near).sum(1)) * has[:, None]
    ali = steer((near * vx[None, :]).sum(1) / c, (near * vy[None, :]).sum(1) / c)
    acc += params[P["alignment"]] * ali * has[:, None]
    acc += params[P["separation"]] * steer(sep_x, sep_y)
    acc += params[P["goal"]] * steer(goal[0] - px, goal[1] - py)
    w = np.column_stack((vx, vy)) + acc * dt
    s = np.linalg.norm(w, axis=1, keepdims=True)
    w = np.where(s > max_speed, w / s * max_speed, w)
    w = np.where(s < params[P["speed"]], w / s * params[P["speed"]], w)
    return np.column_stack((px, py)) + w * dt, w


@pytest.mark.parametrize(
    ("size", "n", "spread"),
    [(40.0, 400, 6.0), (40.0, 300, 17.0), (2000.0, 600, 990.0)],
    ids=["dense-patch", "whole-world", "huge-span"],
)
def test_cell_list_finds_every_neighbour(size: float, n: int, spread: float) -> None:
    """The kernel's cell list gives the same step as all-pairs neighbour search."""
    scenario = scenario_from(
        scenario={"name": "cells", "size": [size, size]},
        player={"position": [size / 2 + 2.0, size / 2]},  # clear of the follower's disc
        follower={"position": [size / 2, size / 2]},
        flock={"count": 0, "swarm_radius": 10.0 * size},
    )
    field = wall_distance_field(scenario.level)
    rng = np.random.default_rng(12)
    centre = size / 2
    if size > 100.0:  # clusters spread over the world: cells wider than neighbour_radius
        hubs = rng.uniform(centre - spread, centre + spread, (n // 20, 2))
        pos = np.repeat(hubs, 20, axis=0) + rng.uniform(-2.0, 2.0, (n, 2))
    else:
        pos = rng.uniform(centre - spread, centre + spread, (n, 2))
    heading = rng.uniform(0.0, 2.0 * math.pi, n)
    vel = rng.uniform(3.0, 5.0, (n, 1)) * np.column_stack((np.cos(heading), np.sin(heading)))
    params = Flock(scenario, np.random.default_rng(0)).params.copy()
    params[P["max_neighbours"]] = 1e9  # every neighbour counts, as in the all-pairs reference
    boids = state(pos, vel)
    goal = (centre + 3.0, centre - 7.0)
    want_pos, want_vel = reference_step(boids, params, goal)
    bounds = np.array([0.0, 0.0, size, size])
    got_pos, got_vel = run_kernel(boids, params, 1, goal=goal, bounds=bounds, field=field)
    np.testing.assert_allclose(got_vel[0], want_vel, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got_pos[0], want_pos, rtol=0, atol=1e-9)


def heading_spread(vel: np.ndarray) -> float:
    """Circular spread of headings: 1 - |mean unit velocity| (0 when all agree)."""
    unit = vel / np.linalg.norm(vel, axis=-1, keepdims=True)
    return float(1.0 - np.linalg.norm(unit.mean(axis=0)))


def test_separation_pushes_close_boids_apart() -> None:
    start = [[20.0, 20.0], [20.3, 20.0]]
    parallel = [[0.0, 3.0], [0.0, 3.0]]
    pos, _ = run_kernel(state(start, parallel), isolated_params(separation=6.0), 20, goal=(0, 0))
    gaps = np.linalg.norm(pos[:, 0] - pos[:, 1], axis=1)
    assert gaps[-1] > 0.6, f"gap only {gaps[-1]:.3f} after 20 steps"
    assert np.all(np.diff(gaps) > 0.0), "the gap must grow every step"
    # Control: without the rule, parallel boids keep their 0.3 gap.
    pos, _ = run_kernel(state(start, parallel), isolated_params(), 20, goal=(0, 0))
    assert np.linalg.norm(pos[-1, 0] - pos[-1, 1]) == pytest.approx(0.3, abs=1e-9)


def test_separation_ignores_boids_beyond_its_radius() -> None:
    start = [[20.0, 20.0], [21.5, 20.0]]  # 1.5 apart, separation radius 1
    parallel = [[0.0, 3.0], [0.0, 3.0]]
    pos, _ = run_kernel(state(start, parallel), isolated_params(separation=6.0), 20, goal=(0, 0))
    assert np.linalg.norm(pos[-1, 0] - pos[-1, 1]) == pytest.approx(1.5, abs=1e-9)


def test_cohesion_pulls_a_boid_toward_its_neighbours_centroid() -> None:
    start = [[20.0, 20.0], [22.0, 19.0], [22.0, 21.0], [22.5, 20.0]]
    parallel = [[0.0, 3.0]] * 4

    def gap(pos: np.ndarray) -> np.ndarray:
        return np.linalg.norm(pos[:, 0] - pos[:, 1:].mean(axis=1), axis=1)

    before = math.dist(start[0], np.mean(start[1:], axis=0))
    pos, _ = run_kernel(state(start, parallel), isolated_params(cohesion=5.0), 20, goal=(0, 0))
    after = gap(pos)
    assert after[-1] < before - 0.5, f"{before:.3f} -> {after[-1]:.3f}"
    assert np.all(np.diff(np.concatenate(([before], after))) < 0.0)
    # The whole group contracts too.
    spread0 = np.linalg.norm(np.array(start) - np.mean(start, axis=0), axis=1).mean()
    spread1 = np.linalg.norm(pos[-1] - pos[-1].mean(axis=0), axis=1).mean()
    assert spread1 < spread0
    # Control: without the rule the gap does not change.
    pos, _ = run_kernel(state(start, parallel), isolated_params(), 20, goal=(0, 0))
    assert gap(pos)[-1] == pytest.approx(before, abs=1e-9)


def test_cohesion_ignores_boids_beyond_the_neighbour_radius() -> None:
    start = [[10.0, 20.0], [14.0, 20.0]]  # 4 apart, neighbour radius 3
    parallel = [[0.0, 3.0], [0.0, 3.0]]
    pos, _ = run_kernel(state(start, parallel), isolated_params(cohesion=5.0), 20, goal=(0, 0))
    assert np.linalg.norm(pos[-1, 0] - pos[-1, 1]) == pytest.approx(4.0, abs=1e-9)


def test_alignment_equalises_velocities() -> None:
    rng = np.random.default_rng(11)
    start = np.array([20.0, 20.0]) + rng.uniform(-0.75, 0.75, (6, 2))
    heading = rng.uniform(0.0, 2.0 * math.pi, 6)
    vel0 = 3.0 * np.column_stack((np.cos(heading), np.sin(heading)))
    before = heading_spread(vel0)
    assert before > 0.3, "the start headings must disagree"
    _, vel = run_kernel(state(start, vel0), isolated_params(alignment=2.0), 90, goal=(0, 0))
    spreads = [heading_spread(v) for v in vel]
    assert spreads[-1] < 0.2 * before, f"spread {before:.3f} -> {spreads[-1]:.3f}"
    assert spreads[30] < before
    # Control: without the rule nothing turns.
    _, vel = run_kernel(state(start, vel0), isolated_params(), 90, goal=(0, 0))
    np.testing.assert_allclose(vel[-1], vel0, atol=1e-12)


def test_goal_attraction_moves_the_centroid_toward_the_goal() -> None:
    rng = np.random.default_rng(5)
    start = np.array([10.0, 10.0]) + rng.uniform(-1.0, 1.0, (10, 2))
    heading = rng.uniform(0.0, 2.0 * math.pi, 10)
    vel0 = 3.0 * np.column_stack((np.cos(heading), np.sin(heading)))
    goal = (30.0, 30.0)
    pos, _ = run_kernel(state(start, vel0), isolated_params(goal=1.0), 120, goal=goal)
    before = math.dist(start.mean(axis=0), goal)
    after = np.linalg.norm(pos[:, :, :].mean(axis=1) - np.array(goal), axis=1)
    assert after[-1] < before - 5.0, f"centroid {before:.2f} -> {after[-1]:.2f} from the goal"
    assert np.all(np.diff(after[20:]) < 0.0), "once turned, the centroid keeps closing in"
    each_before = np.linalg.norm(start - np.array(goal), axis=1)
    each_after = np.linalg.norm(pos[-1] - np.array(goal), axis=1)
    assert np.all(each_after < each_before)


WALL_AHEAD = scenario_from(
    flock={"count": 0},
    walls=[{"polyline": [[25.0, 5.0], [25.0, 35.0]], "thickness": 1.0}],  # face at x = 24.5
)


@pytest.mark.parametrize("incidence_deg", [20.0, 30.0, 45.0, -30.0])
def test_obstacle_repulsion_turns_a_boid_before_the_wall(incidence_deg: float) -> None:
    field = wall_distance_field(WALL_AHEAD.level)
    th = math.radians(incidence_deg)
    boids = state([[20.0, 20.0]], [[3.0 * math.cos(th), 3.0 * math.sin(th)]])
    pos, vel = run_kernel(
        boids, isolated_params(WALL_AHEAD, avoidance=2.0), 240, goal=(0, 0), field=field
    )
    clearance = wall_clearance(WALL_AHEAD, pos[:, 0, 0], pos[:, 0, 1])
    assert vel[-1, 0, 0] < 0.0, "the boid must end heading away from the wall"
    # Turned by the rule, well before the refuse-and-reflect safety net at WALL_MARGIN.
    assert clearance.min() > 0.5, f"came within {clearance.min():.3f} of the wall"
    moves = np.linalg.norm(np.diff(pos[:, 0], axis=0), axis=1)
    assert np.all(moves > 0.0), "no move may have been refused"
    # Control: without the rule the boid flies on until the safety net stops it.
    pos, _ = run_kernel(
        state([[20.0, 20.0]], [[3.0 * math.cos(th), 3.0 * math.sin(th)]]),
        isolated_params(WALL_AHEAD),
        240,
        goal=(0, 0),
        field=field,
    )
    assert wall_clearance(WALL_AHEAD, pos[:, 0, 0], pos[:, 0, 1]).min() < 0.2


def test_head_on_boid_never_enters_the_wall_and_leaves_it() -> None:
    """Straight at the wall the steering is opposite the velocity; the boid must still
    stay out of the wall and end up heading away from it."""
    field = wall_distance_field(WALL_AHEAD.level)
    pos, vel = run_kernel(
        state([[20.0, 20.0]], [[3.0, 0.0]]),
        isolated_params(WALL_AHEAD, avoidance=2.0),
        240,
        goal=(0, 0),
        field=field,
    )
    clearance = wall_clearance(WALL_AHEAD, pos[:, 0, 0], pos[:, 0, 1])
    assert clearance.min() > 0.0
    assert vel[-1, 0, 0] < 0.0 and pos[-1, 0, 0] < 22.0


@pytest.mark.parametrize("goal", [(140.0, 20.0), (40.0, 40.0), (-60.0, -80.0)])
def test_swarm_radius_contains_the_flock(goal: tuple[float, float]) -> None:
    radius, anchor = 8.0, (15.0, 20.0)
    scenario = scenario_from(
        follower={"position": list(anchor)},
        flock={"count": 40, "swarm_radius": radius, "bounds": [40.0, 40.0]},
    )
    flock = Flock(scenario, np.random.default_rng(1))
    assert np.array_equal(flock.bounds, FULL_BOUNDS)
    worst = 0.0
    for _ in range(900):
        flock.step(DT, anchor, goal, NO_OBSTACLES)
        worst = max(worst, float(np.hypot(flock.px - anchor[0], flock.py - anchor[1]).max()))
    assert worst <= radius + 2.0, f"a boid got {worst:.2f} from the anchor (radius {radius})"
    # The goal pulls the flock out to the rim: the containment is what holds it.
    assert worst > 0.75 * radius
    # Control: without containment the goal takes boids far past the radius.
    free = Flock(scenario, np.random.default_rng(1))
    free.params[P["containment"]] = 0.0
    for _ in range(900):
        free.step(DT, anchor, goal, NO_OBSTACLES)
    assert np.hypot(free.px - anchor[0], free.py - anchor[1]).max() > radius + 2.0


def test_swarm_radius_follows_a_moving_anchor() -> None:
    """anchor = "follower": the radius is measured from where the follower is now."""
    scenario = scenario_from(flock={"count": 30, "swarm_radius": 6.0, "bounds": [40.0, 40.0]})
    flock = Flock(scenario, np.random.default_rng(2))
    for k in range(1200):
        anchor = (5.0 + 30.0 * k / 1200, 5.0 + 30.0 * k / 1200)  # 1.8 units/s along the diagonal
        flock.step(DT, anchor, (38.0, 2.0), NO_OBSTACLES)
        d = np.hypot(flock.px - anchor[0], flock.py - anchor[1])
        assert d.max() <= 6.0 + 2.0, f"step {k}: {d.max():.2f} from the anchor"


@pytest.mark.parametrize("goal", [(100.0, 100.0), (20.0, -50.0), (-30.0, 20.0)])
def test_bounds_contain_the_swarm_even_with_the_goal_outside(goal: tuple[float, float]) -> None:
    scenario = scenario_from(
        follower={"position": [20.0, 20.0]},
        flock={"count": 40, "swarm_radius": 500.0, "bounds": [20.0, 20.0]},
    )
    flock = Flock(scenario, np.random.default_rng(4))
    assert np.array_equal(flock.bounds, [10.0, 10.0, 30.0, 30.0])
    x0, y0, x1, y1 = flock.bounds
    over = 0.0
    for _ in range(900):
        flock.step(DT, (20.0, 20.0), goal, NO_OBSTACLES)
        outside = np.maximum.reduce([x0 - flock.px, flock.px - x1, y0 - flock.py, flock.py - y1])
        over = max(over, float(outside.max()))
    assert over <= 2.0, f"a boid got {over:.3f} outside the bounds"
    # The goal did press boids against the bounds (the test is not vacuous) ...
    assert over > 0.0
    # ... and without containment they leave the bounds far behind.
    free = Flock(scenario, np.random.default_rng(4))
    free.params[P["containment"]] = 0.0
    for _ in range(900):
        free.step(DT, (20.0, 20.0), goal, NO_OBSTACLES)
    outside = np.maximum.reduce([x0 - free.px, free.px - x1, y0 - free.py, free.py - y1])
    assert outside.max() > 2.0


def test_bounds_are_clipped_to_the_world() -> None:
    big = Flock(
        scenario_from(flock={"count": 0, "bounds": [100.0, 10.0]}), np.random.default_rng(0)
    )
    assert np.array_equal(big.bounds, [0.0, 15.0, 40.0, 25.0])


@pytest.mark.parametrize(
    ("name", "speeds"), [("complex", None), ("moving", None), ("moving", (1.0, 2.0))]
)
def test_speeds_stay_within_cruise_and_max(name: str, speeds: tuple[float, float] | None) -> None:
    overrides = (
        [] if speeds is None else [f"flock.speed={speeds[0]}", f"flock.max_speed={speeds[1]}"]
    )
    scenario = load_scenario(BUNDLED_DIR / f"{name}.toml", overrides)
    low, high = scenario.flock.speed, scenario.flock.max_speed
    world = Episode.start(scenario, "direct", 0)
    speeds_seen = []
    for k in range(600):
        # A follower that moves about keeps the anchor and the flock busy.
        world.step(commands=[(3.0 * math.cos(k / 50.0), 3.0 * math.sin(k / 70.0))])
        s = np.hypot(world.flock.vx, world.flock.vy)
        assert np.all(s >= low - 1e-9) and np.all(s <= high + 1e-9), (
            f"step {k}: speeds in [{s.min()}, {s.max()}], allowed [{low}, {high}]"
        )
        speeds_seen.append(s)
    seen = np.concatenate(speeds_seen)
    assert seen.max() > low + 0.5 * (high - low), "the steering must reach past cruise speed"


# ----------------------------------------------------------------------------- walls


def record_world(world: Episode, steps: int) -> dict[str, Any]:
    """Boid positions, velocities and obstacle positions after every zero-command step,
    and every boid's exact clearance from the obstacle footprints at that step."""
    n, m = world.flock.count, len(world.scenario.obstacles)
    xs, ys = np.empty((steps, n)), np.empty((steps, n))
    vs = np.empty((steps, n, 2))
    obs = np.empty((steps, m, 2))
    for k in range(steps):
        world.step(commands=[(0.0, 0.0)])
        xs[k], ys[k] = world.flock.px, world.flock.py
        vs[k] = world.flock.velocities()
        obs[k] = np.reshape(world.world.obstacle_positions(), (m, 2))
    clear = np.full((steps, n), np.inf)
    for j, ob in enumerate(world.scenario.obstacles):
        pieces = [ob.shape.footprint((float(x), float(y))) for x, y in obs[:, j]]
        clear = np.minimum(clear, footprint_distance(pieces, xs, ys))
    return {"x": xs, "y": ys, "v": vs, "obstacles": obs, "obstacle": clear}


def assert_outside_walls(scenario: Scenario, xs: np.ndarray, ys: np.ndarray) -> None:
    """xs, ys: (steps, N). Every boid outside every wall piece and inside the world."""
    assert np.isfinite(xs).all() and np.isfinite(ys).all()
    clear = wall_clearance(scenario, xs, ys)
    bad = np.argwhere(clear <= 0.0)
    if bad.size:
        k, i = bad[0]
        raise AssertionError(
            f"step {k + 1}: boid {i} at ({xs[k, i]:.4f}, {ys[k, i]:.4f}) is "
            f"{-clear[k, i]:.4f} inside a wall ({len(bad)} boid-steps in all)"
        )
    out = np.argwhere(~inside_world(scenario, xs, ys))
    assert not out.size, f"step {out[0][0] + 1}: boid {out[0][1]} left the world"


def test_complex_10000_steps_never_inside_a_wall() -> None:
    scenario = load_scenario(BUNDLED_DIR / "complex.toml")
    world = Episode.start(scenario, "direct", 0)
    start = time.perf_counter()
    rec = record_world(world, 10_000)
    elapsed = time.perf_counter() - start
    print(f"complex: 10000 world steps with {world.flock.count} boids in {elapsed:.2f} s")
    assert_outside_walls(scenario, rec["x"], rec["y"])
    assert np.isfinite(rec["v"]).all()
    # The flock explored (it did not just sit at the spawn point).
    travelled = np.hypot(rec["x"] - rec["x"][0], rec["y"] - rec["y"][0]).max()
    assert travelled > 10.0


@pytest.mark.parametrize(("name", "steps"), [("moving", 4000), ("corridor", 4000)])
def test_moving_obstacles_never_contain_a_boid(name: str, steps: int) -> None:
    scenario = load_scenario(BUNDLED_DIR / f"{name}.toml")
    world = Episode.start(scenario, "direct", 0)
    rec = record_world(world, steps)
    bad = np.argwhere(rec["obstacle"] <= 0.0)
    if bad.size:
        k, i = bad[0]
        raise AssertionError(
            f"{name} step {k + 1}: boid {i} at ({rec['x'][k, i]:.4f}, {rec['y'][k, i]:.4f}) "
            f"is {-rec['obstacle'][k, i]:.4f} inside an obstacle ({len(bad)} boid-steps)"
        )
    assert_outside_walls(scenario, rec["x"], rec["y"])
    # The obstacles did meet the flock: some boid came within avoid range of one.
    assert rec["obstacle"].min() < scenario.flock.avoid_range


def test_an_obstacle_running_into_a_boid_pushes_it_out() -> None:
    """A box sweeping over a boid parked in its path: the boid ends outside it."""
    scenario = scenario_from(
        flock={"count": 0},
        obstacles=[
            {"box": {"size": [3.0, 3.0]}, "path": [[10.0, 20.0], [30.0, 20.0]], "speed": 4.0}
        ],
    )
    params = isolated_params(scenario)
    boids = state([[14.0, 20.2], [14.0, 19.0], [13.0, 21.4]], [[0.0, 3.0], [0.0, -3.0], [3.0, 0.0]])
    rows = obstacle_rows(scenario, [(10.0, 20.0)])
    for k in range(60):
        rows[0, 1] = 10.0 + 4.0 * DT * (k + 1)
        run_kernel(boids, params, 1, goal=(0, 0), obstacles=rows)
        clear = obstacle_clearance(scenario, [(rows[0, 1], 20.0)], boids[0], boids[1])
        assert clear.min() > 0.0, f"step {k + 1}: a boid is inside the box"


# ----------------------------------------------------------------------------- spawn


@pytest.mark.parametrize("path", sorted(BUNDLED_DIR.glob("*.toml")), ids=lambda p: p.stem)
def test_spawn_near_the_follower_and_outside_walls(path: Any) -> None:
    scenario = load_scenario(path)
    flock = Flock(scenario, np.random.default_rng(0))
    p = scenario.flock
    assert flock.count == p.count
    assert flock.positions().shape == (p.count, 2) == flock.velocities().shape
    fx, fy = scenario.followers[0].position
    d = np.hypot(flock.px - fx, flock.py - fy)
    assert d.max() <= p.spawn_radius * WIDEST_SPAWN
    assert_outside_walls(scenario, flock.px[None, :], flock.py[None, :])
    assert wall_clearance(scenario, flock.px, flock.py).min() > WALL_MARGIN
    starts = [ob.path[0] for ob in scenario.obstacles]
    assert obstacle_clearance(scenario, starts, flock.px, flock.py).min() > 0.0
    np.testing.assert_allclose(np.hypot(flock.vx, flock.vy), p.speed)
    # Random headings, not one shared direction.
    assert heading_spread(flock.velocities()) > 0.5


def test_spawn_in_open_space_fills_the_spawn_disc() -> None:
    scenario = load_scenario(BUNDLED_DIR / "complex.toml")  # follower (5, 5), no wall near
    flock = Flock(scenario, np.random.default_rng(9))
    d = np.hypot(flock.px - 5.0, flock.py - 5.0)
    r = scenario.flock.spawn_radius
    assert d.max() <= r
    # Uniform in the disc: about a quarter inside r/2, and some near the rim.
    assert 0.1 < float((d < r / 2).mean()) < 0.45
    assert d.max() > 0.8 * r


def test_zero_boids_world_steps_fine() -> None:
    scenario = load_scenario(BUNDLED_DIR / "moving.toml", ["flock.count=0"])
    world = Episode.start(scenario, "direct", 0)
    assert world.flock.count == 0
    for _ in range(30):
        world.step(commands=[(1.0, 1.0)])
    obs = world.observe(0)
    assert obs.boids.shape == (0, 2)
    assert world.flock.velocities().shape == (0, 2)
    assert world.world.follower_pose(0)[0] != scenario.followers[0].position


CORNER_POCKET = [  # an L of wall around the world's lower-left corner: a 2 x 2 pocket
    {"polyline": [[2.2, 0.0], [2.2, 2.2], [0.0, 2.2]], "thickness": 0.4}
]


@pytest.mark.parametrize("walls", [[], CORNER_POCKET], ids=["bare-corner", "walled-pocket"])
@pytest.mark.parametrize("count", [70, 400])
def test_follower_in_a_corner_gets_all_its_boids(walls: list, count: int) -> None:
    scenario = scenario_from(follower={"position": [0.6, 0.6]}, flock={"count": count}, walls=walls)
    flock = Flock(scenario, np.random.default_rng(0))
    assert flock.count == count
    assert_outside_walls(scenario, flock.px[None, :], flock.py[None, :])
    d = np.hypot(flock.px - 0.6, flock.py - 0.6)
    r = scenario.flock.spawn_radius
    assert d.max() <= r * WIDEST_SPAWN
    assert d.max() > r, "the corner must have needed the widened fallback disc"
    # ... and the world then steps with them, still outside the walls.
    world = Episode.start(scenario, "direct", 0)
    assert world.flock.count == count
    rec = record_world(world, 200)
    assert_outside_walls(scenario, rec["x"], rec["y"])


# ----------------------------------------------------------------------------- determinism


def stepped(scenario: Scenario, seed: int, steps: int = 500) -> Flock:
    flock = Flock(scenario, np.random.default_rng(seed))
    positions = [ob.path[0] for ob in scenario.obstacles]
    rows = obstacle_rows(scenario, positions)
    for k in range(steps):
        follower = (7.0 + 3.0 * math.sin(k / 40.0), 7.0 + 2.0 * k / steps)
        flock.step(scenario.dt, follower, scenario.player.position, rows)
    return flock


def test_same_seed_gives_bit_identical_flocks() -> None:
    scenario = load_scenario(BUNDLED_DIR / "moving.toml")
    a, b = stepped(scenario, 7), stepped(scenario, 7)
    for name in ("px", "py", "vx", "vy"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    c = stepped(scenario, 8)
    assert not np.array_equal(a.positions(), c.positions())
    # Different starts, not only different rounding.
    assert np.abs(a.positions() - c.positions()).max() > 0.1


def test_same_seed_gives_identical_world_boids() -> None:
    scenario = load_scenario(BUNDLED_DIR / "complex.toml")
    worlds = [Episode.start(scenario, "direct", 7) for _ in range(2)]
    for w in worlds:
        for _ in range(300):
            w.step(commands=[(1.0, 0.5)])
    assert np.array_equal(worlds[0].observe(0).boids, worlds[1].observe(0).boids)


# ----------------------------------------------------------------------------- CLI


def test_cli_boids_flag_sets_the_flock_size(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "moving", "--boids", "5", "--time-limit", "0.5", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    result = json.loads(out)
    assert result["boids"] == 5
    assert result["steps"] == round(0.5 / (1.0 / 60.0))


def test_cli_boids_zero_runs(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "moving", "--boids", "0", "--time-limit", "0.2", "--json"])
    assert code == 0
    assert json.loads(capsys.readouterr().out)["boids"] == 0


# ----------------------------------------------------------------------------- properties


polygon_wall = st.builds(
    lambda c, r, a: {
        "polygon": [
            [
                c[0] + r * math.cos(a + 2.0 * math.pi * i / 3),
                c[1] + r * math.sin(a + 2.0 * math.pi * i / 3),
            ]
            for i in range(3)
        ]
    },
    st.tuples(st.floats(5.0, SIZE - 5.0), st.floats(5.0, SIZE - 5.0)),
    st.floats(0.3, 4.0),
    st.floats(0.0, 2.0 * math.pi),
)
point = st.tuples(st.floats(-10.0, SIZE + 10.0), st.floats(-10.0, SIZE + 10.0))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    walls=st.lists(st.one_of(polyline_wall, box_wall, polygon_wall), min_size=1, max_size=6),
    start=st.tuples(coord, coord).map(list),
    goal=point,
    anchor=point,
    dt=st.sampled_from([1.0 / 60.0, 1.0 / 30.0, 1.0 / 15.0]),
    seed=st.integers(0, 2**32 - 1),
)
def test_random_layouts_keep_boids_out_of_walls(
    walls: list[dict[str, Any]],
    start: list[float],
    goal: tuple[float, float],
    anchor: tuple[float, float],
    dt: float,
    seed: int,
) -> None:
    scenario = layout(walls, start, dt, flock={"count": 40})
    assume(scenario is not None)
    assert scenario is not None
    flock = Flock(scenario, np.random.default_rng(seed))
    assert flock.count == 40
    steps = 200
    xs, ys = np.empty((steps + 1, 40)), np.empty((steps + 1, 40))
    xs[0], ys[0] = flock.px, flock.py
    for k in range(steps):
        flock.step(dt, anchor, goal, NO_OBSTACLES)
        assert np.isfinite(flock.vx).all() and np.isfinite(flock.vy).all(), f"step {k + 1}"
        xs[k + 1], ys[k + 1] = flock.px, flock.py
    assert_outside_walls(scenario, xs, ys)


# ----------------------------------------------------------------------------- bugs found


def test_walls_keep_boids_out_in_a_large_world() -> None:
    """Worlds wider than about 102 units get a coarser distance field (cell > 0.1), but
    WALL_MARGIN stays 0.1: a thin wall between grid nodes is invisible to the flock."""
    size = 400.0
    scenario = scenario_from(
        scenario={"name": "big", "size": [size, size]},
        player={"position": [size - 5.0, size / 2]},
        follower={"position": [size / 2 - 3.0, size / 2]},
        walls=[{"polyline": [[size / 2, 1.0], [size / 2, size - 1.0]], "thickness": 0.1}],
        flock={"count": 100},
    )
    flock = Flock(scenario, np.random.default_rng(0))
    xs, ys = np.empty((600, 100)), np.empty((600, 100))
    for k in range(600):
        flock.step(DT, scenario.followers[0].position, scenario.player.position, NO_OBSTACLES)
        xs[k], ys[k] = flock.px, flock.py
    assert_outside_walls(scenario, xs, ys)
    assert np.all(xs < size / 2), "a boid passed through the wall"


def test_no_boid_tunnels_through_a_thin_wall_at_a_coarse_step() -> None:
    """dt = 0.1 (the largest allowed) and max speed 5: a boid moves 0.5 per step, more
    than a 0.05 wall plus twice WALL_MARGIN, and only the end point of a move is tested."""
    scenario = scenario_from(
        scenario={"name": "coarse", "size": [40.0, 40.0], "dt": 0.1},
        player={"position": [35.0, 20.0]},
        follower={"position": [17.0, 20.0]},
        walls=[{"polyline": [[20.0, 1.0], [20.0, 39.0]], "thickness": 0.05}],
        flock={"count": 200},
    )
    ((_, piece),) = scenario.wall_pieces()
    assert isinstance(piece, Capsule)
    flock = Flock(scenario, np.random.default_rng(0))
    for k in range(600):
        before = flock.positions()
        flock.step(
            scenario.dt, scenario.followers[0].position, scenario.player.position, NO_OBSTACLES
        )
        after = flock.positions()
        crossed = crosses_segment(before, after, piece.a, piece.b)
        assert not crossed.any(), (
            f"step {k + 1}: boid {int(np.argmax(crossed))} moved through the wall "
            f"from {before[np.argmax(crossed)]} to {after[np.argmax(crossed)]}"
        )


def test_a_tight_room_still_gets_all_its_boids() -> None:
    """The follower starts in a 1.6 x 1.6 room with the rest of the world solid: the 12
    widening rounds of rejection sampling run out and the flock silently comes up short
    (29 of 70), while the run's JSON still reports `boids = 70`."""
    walls = [
        {"box": {"center": [9.6, 20.0], "size": [19.2, 40.0]}},
        {"box": {"center": [30.4, 20.0], "size": [19.2, 40.0]}},
        {"box": {"center": [20.0, 9.6], "size": [1.6, 19.2]}},
        {"box": {"center": [20.0, 30.4], "size": [1.6, 19.2]}},
    ]
    scenario = scenario_from(
        follower={"position": [20.0, 20.0]},
        player={"position": [20.55, 20.55], "radius": 0.2},  # clear of the follower
        walls=walls,
        flock={"count": 70},
    )
    flock = Flock(scenario, np.random.default_rng(0))
    assert_outside_walls(scenario, flock.px[None, :], flock.py[None, :])
    assert flock.count == scenario.flock.count, f"asked for 70 boids, got {flock.count}"


def test_an_obstacle_pressing_against_a_wall_does_not_swallow_boids() -> None:
    """A box slides up to 0.05 below the top boundary. Boids above it are pushed to its
    surface plus WALL_MARGIN, which is inside the wall margin, so the push is refused and
    they are left inside the box."""
    scenario = scenario_from(
        flock={"count": 0},
        obstacles=[
            {"box": {"size": [6.0, 2.0]}, "path": [[20.0, 30.0], [20.0, 38.95]], "speed": 2.0}
        ],
    )
    params = isolated_params(scenario)
    xs = np.linspace(17.5, 22.5, 11)
    boids = state([[x, 39.5] for x in xs], [[3.0 * (-1) ** i, 0.0] for i in range(11)])
    rows = obstacle_rows(scenario, [(20.0, 36.0)])
    for k in range(240):
        y = min(36.0 + 2.0 * DT * (k + 1), 38.95)
        rows[0, 2] = y
        run_kernel(boids, params, 1, goal=(20.0, 39.5), obstacles=rows)
        clear = obstacle_clearance(scenario, [(20.0, y)], boids[0], boids[1])
        assert clear.min() > 0.0, (
            f"step {k + 1}: {int((clear <= 0).sum())} boids inside the box "
            f"(deepest {-clear.min():.3f}, on or inside) with its top at {y + 1.0:.3f}"
        )
        assert_outside_walls(scenario, boids[0][None, :], boids[1][None, :])


def test_cruise_speed_above_max_speed_is_rejected() -> None:
    """The kernel holds speeds in [speed, max_speed]; with speed > max_speed that range is
    empty (boids end at max_speed, below the cruise speed), so the loader must refuse it."""
    with pytest.raises(ScenarioError, match="speed"):
        load_scenario(BUNDLED_DIR / "moving.toml", ["flock.speed=6", "flock.max_speed=5"])


def test_threaded_update_is_the_serial_one_bit_for_bit() -> None:
    """Big flocks are updated on numba's threads; every position and velocity must be
    the serial kernel's, step after step, among walls and moving obstacles (corridor:
    boids pushed out of obstacles and squeezed against walls are on the branchy paths)."""
    scenario = load_scenario("corridor", ["flock.count=400"])
    ep = Episode.start(scenario, "direct", 0)
    flock = ep.flock
    serial = [np.array(a) for a in (flock.px, flock.py, flock.vx, flock.vy)]
    threaded = [a.copy() for a in serial]
    start = serial[0].copy(), serial[1].copy()
    rows = ep.obstacle_rows
    world = ep.world
    for k in range(120):
        ep.step(commands=[ep.controllers[0].act(ep.observe(0))])
        rows[:, 1:3] = world.obstacle_positions()
        fx, fy = world.follower_pose(0)[0]
        px, py = world.player_position
        for kernel, state in ((_flock_step, serial), (_flock_step_parallel, threaded)):
            kernel(
                *state, flock.params, flock.field.values, flock.field.cell, rows,
                fx, fy, px, py, flock.bounds, scenario.dt,
            )  # fmt: skip
        for a, b in zip(serial, threaded, strict=True):
            assert np.array_equal(a, b), f"step {k + 1}: threaded update differs"
    moved = np.hypot(serial[0] - start[0], serial[1] - start[1])
    assert moved.max() > 1.0, "the flock hardly moved: the comparison proved little"


def test_threads_are_used_only_when_allowed_and_for_big_flocks() -> None:
    from pathfollow.agents import flock as flock_module

    big = load_scenario("moving", [f"flock.count={flock_module.PARALLEL_BOIDS}"])
    small = load_scenario("moving", [f"flock.count={flock_module.PARALLEL_BOIDS - 1}"])
    rng = np.random.default_rng(0)
    allowed = flock_module.threads_allowed()
    try:
        flock_module.use_threads(False)
        assert Flock(big, rng).kernel is _flock_step  # the default: serial
        flock_module.use_threads(True)
        import numba

        threads = int(getattr(numba.config, "NUMBA_NUM_THREADS", 1))
        expected = _flock_step_parallel if threads > 1 else _flock_step  # one core: serial
        assert Flock(big, rng).kernel is expected
        assert Flock(small, rng).kernel is _flock_step
    finally:
        flock_module.use_threads(allowed)
