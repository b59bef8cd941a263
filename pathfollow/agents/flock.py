"""The boids flock that explores the world for the follower (paper sections 2.1, 2.5, 3).

Boids are kinematic particles (not pymunk bodies) steered by Reynolds' rules (Reynolds,
"Flocks, herds and schools", SIGGRAPH 1987) plus the two rules the paper adds (Harsadi
et al. 2021, section 2.1): cohesion, separation, alignment, obstacle repulsion and goal
attraction. Each rule is turned into a steering force the usual way (Reynolds,
"Steering Behaviors For Autonomous Characters", GDC 1999): desired velocity (the rule's
direction at max speed) minus current velocity, capped at `max_force`, then scaled by
the rule's weight from the paper's Table 1 (separation 6, alignment 2, cohesion 5,
obstacle avoidance 2; goal 1).

Choices where the paper is silent (all are `[flock]` keys, see docs/format.md):
- `neighbour_radius` 3 units: the radius for cohesion and alignment, about six follower
  radii, so a boid reacts to its local group, not to the whole flock.
- `separation_radius` 1 unit: separation acts only among boids closer than this,
  weighted 1/distance (the push is sum((p - q) / d^2)), so boids spread without
  scattering.
- `speed` 3 is the cruise (minimum) speed and `max_speed` 5 the cap: boids always move.
- `anchor` "follower": the swarm radius (15) is measured from the follower, so the flock
  explores the space around it, where waypoints are needed. "player" and "spawn" are
  the alternatives. A boid outside the radius is steered back with `containment` weight.
- `bounds` 35 x 35 is a rectangle centred on the world's centre (the paper's terrain is
  40 x 40), clipped to the world; boids outside it are steered back the same way.
- `spawn_radius` 2 units: boids start uniformly in a disc around the follower (DPC's
  "flock released from the agent"), outside walls and obstacles, with random headings at
  cruise speed, drawn from the episode's generator.
- Obstacle repulsion acts within `avoid_range` 2 units of a wall (signed distance field,
  distance_field.py) or a moving obstacle (exact box and circle distances). Its
  direction is the sum of the outward normals, each weighted by closeness
  (1 - d / avoid_range); like every rule its strength is the capped steering force.
- `max_neighbours` 12: a boid heeds at most this many neighbours, taken in cell-scan
  order (topological interaction, as measured in starling flocks: Ballerini et al.,
  PNAS 105(4), 2008), so a dense flock costs boids x 12, not boids squared.

Boids never end inside a wall or a moving obstacle: a move that would bring a boid
within the wall margin of a wall is refused (the boid stays and its velocity is
reflected), a boid that a moving obstacle runs into is pushed out to the obstacle's
surface, and a boid squeezed where neither works takes the old place of the next boid
that is still clear. Boid moves are substepped to stay below the margin. The margin is
`WALL_MARGIN`, or 0.75 of the field's cell on huge worlds, above the field's
interpolation error. If spawning finds no room, the remaining boids start on the
follower. Boids may overlap each other.

The per-step update is one numba-compiled kernel (no Python loop over boids), with a
uniform-grid cell list for neighbours (Hockney and Eastwood, *Computer Simulation Using
Particles*, 1988), so cost grows with boids x neighbours, not boids squared.
"""

from __future__ import annotations

import math
import os
import types
from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import BoxShape, Scenario
from pathfollow.nav.box_distance import box_distance
from pathfollow.nav.distance_field import DistanceField, wall_distance_field
from pathfollow.nav.level_change import LevelChange

WALL_MARGIN = 0.1  # units: boids keep this far from walls (> SDF interpolation error 0.071)
SPAWN_TRIES = 12  # rounds of rejection sampling, each with a wider disc
MAX_CELLS = 256  # cell-list cells per side at most
# With threads allowed, flocks at least this big are updated on all of numba's threads
# (bit-identical to the serial update; below it, starting the threads costs more than
# they save: docs/performance.md).
PARALLEL_BOIDS = 600
THREADS_VARIABLE = "PATHFOLLOW_THREADS"  # "1" allows threads from the start
_threads_allowed = [os.environ.get(THREADS_VARIABLE, "") == "1"]


def use_threads(allowed: bool) -> None:
    """Allow or forbid the threaded update of big flocks in this process (off unless
    the environment sets PATHFOLLOW_THREADS=1). Off by default because numba's OpenMP
    threads spin while they wait: with another busy process on the same two cores, a
    1000-boid update was measured at 43 ms instead of 0.14 ms (docs/performance.md). A
    bench's worker processes always turn it off; they already fill the cores."""
    _threads_allowed[0] = allowed


def threads_allowed() -> bool:
    return _threads_allowed[0]


# Obstacle rows passed to the kernel: kind (0 circle, 1 box), cx, cy, a, b, cos, sin,
# bounding radius, where a is the radius or half-width and b the half-height.
OBSTACLE_COLUMNS = 8


@numba.njit(cache=True, error_model="numpy")
def _sdf(values: np.ndarray, cell: float, x: float, y: float) -> float:
    ny, nx = values.shape
    fx = min(max(x / cell, 0.0), nx - 1.000001)
    fy = min(max(y / cell, 0.0), ny - 1.000001)
    ix, iy = int(fx), int(fy)
    tx, ty = fx - ix, fy - iy
    top: float = values[iy, ix] * (1.0 - tx) + values[iy, ix + 1] * tx
    bottom: float = values[iy + 1, ix] * (1.0 - tx) + values[iy + 1, ix + 1] * tx
    value: float = top * (1.0 - ty) + bottom * ty
    return value


@numba.njit(cache=True, error_model="numpy")
def _sdf_normal(values: np.ndarray, cell: float, x: float, y: float) -> tuple[float, float]:
    e = 0.5 * cell
    gx = _sdf(values, cell, x + e, y) - _sdf(values, cell, x - e, y)
    gy = _sdf(values, cell, x, y + e) - _sdf(values, cell, x, y - e)
    g = _norm(gx, gy)
    if g < 1e-12:
        return 0.0, 0.0
    return gx / g, gy / g


@numba.njit(cache=True, error_model="numpy")
def _obstacle_distance(obs: np.ndarray, o: int, x: float, y: float) -> tuple[float, float, float]:
    """Signed distance from (x, y) to one obstacle row, and the outward normal there."""
    dx, dy = x - obs[o, 1], y - obs[o, 2]
    if obs[o, 0] == 0.0:  # circle
        d = _norm(dx, dy)
        if d < 1e-12:
            return -obs[o, 3], 1.0, 0.0
        return d - obs[o, 3], dx / d, dy / d
    return box_distance(dx, dy, obs[o, 5], obs[o, 6], obs[o, 3], obs[o, 4])


@numba.njit(cache=True, error_model="numpy")
def _valid(
    sdf: np.ndarray, sdf_cell: float, obstacles: np.ndarray, x: float, y: float, margin: float
) -> bool:
    """Outside every wall by the margin and outside every moving obstacle."""
    if _sdf(sdf, sdf_cell, x, y) < margin:
        return False
    for o in range(obstacles.shape[0]):
        if not _far(obstacles, o, x, y, 0.0) and _obstacle_distance(obstacles, o, x, y)[0] <= 0.0:
            return False
    return True


@numba.njit(cache=True, error_model="numpy")
def _far(obs: np.ndarray, o: int, x: float, y: float, distance: float) -> bool:
    """True when (x, y) is surely more than `distance` from the obstacle (bounding circle)."""
    dx: float = x - obs[o, 1]
    dy: float = y - obs[o, 2]
    reach: float = obs[o, 7] + distance
    return dx * dx + dy * dy > reach * reach


@numba.njit(cache=True, error_model="numpy", inline="always")
def _norm(x: float, y: float) -> float:
    """|(x, y)| as sqrt(x^2 + y^2): a third of the kernel's time went to libm's
    `hypot` (which guards against overflow no flock coordinate comes near)."""
    return math.sqrt(x * x + y * y)


@numba.njit(cache=True, error_model="numpy")
def _steer(
    dx: float, dy: float, vx: float, vy: float, max_speed: float, max_force: float
) -> tuple[float, float]:
    """Reynolds steering: (unit(d) * max_speed - v), capped at max_force; 0 for d = 0."""
    d = _norm(dx, dy)
    if d < 1e-12:
        return 0.0, 0.0
    fx, fy = dx / d * max_speed - vx, dy / d * max_speed - vy
    f = _norm(fx, fy)
    if f > max_force:
        fx, fy = fx / f * max_force, fy / f * max_force
    return fx, fy


def _flock_step_source(
    px: np.ndarray,
    py: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    params: np.ndarray,
    sdf: np.ndarray,
    sdf_cell: float,
    obstacles: np.ndarray,
    anchor_x: float,
    anchor_y: float,
    goal_x: float,
    goal_y: float,
    bounds: np.ndarray,
    dt: float,
) -> None:
    """Advance every boid by dt, in place: one numba-compiled pass over the flock.

    Compiled twice (below): `_flock_step` runs the boids one after another and
    `_flock_step_parallel` shares them out over numba's threads. Each boid's update
    reads only the flock's old state (new values go to scratch arrays first), so both
    give the same result, bit for bit.
    """
    n = px.shape[0]
    if n == 0:
        return
    neigh_r, sep_r, min_speed, max_speed = params[0], params[1], params[2], params[3]
    w_sep, w_ali, w_coh, w_avoid, w_goal = params[4], params[5], params[6], params[7], params[8]
    swarm_r, w_contain, avoid_range, max_force = params[9], params[10], params[11], params[12]
    margin, max_neighbours = params[13], int(params[14])
    neigh_r2, sep_r2 = neigh_r * neigh_r, sep_r * sep_r
    m = obstacles.shape[0]

    # Cell list over the flock's bounding box (cells at least neigh_r wide).
    x0, y0, x1, y1 = px.min(), py.min(), px.max(), py.max()
    cell = max(neigh_r, (x1 - x0) / MAX_CELLS, (y1 - y0) / MAX_CELLS)
    ncx = int((x1 - x0) / cell) + 1
    ncy = int((y1 - y0) / cell) + 1
    head = np.full(ncx * ncy, -1, dtype=np.int64)
    nxt = np.empty(n, dtype=np.int64)
    cx = np.empty(n, dtype=np.int64)
    cy = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx[i] = min(int((px[i] - x0) / cell), ncx - 1)
        cy[i] = min(int((py[i] - y0) / cell), ncy - 1)
        c = cy[i] * ncx + cx[i]
        nxt[i] = head[c]
        head[c] = i

    npx, npy = np.empty(n), np.empty(n)
    nvx, nvy = np.empty(n), np.empty(n)
    for i in numba.prange(n):  # a plain range when compiled without parallel
        pix, piy, vix, viy = px[i], py[i], vx[i], vy[i]
        count = 0
        coh_x = coh_y = ali_x = ali_y = sep_x = sep_y = 0.0
        for oy in range(-1, 2):
            gy = cy[i] + oy
            if gy < 0 or gy >= ncy:
                continue
            for ox in range(-1, 2):
                gx = cx[i] + ox
                if gx < 0 or gx >= ncx:
                    continue
                j = head[gy * ncx + gx]
                while j != -1 and count < max_neighbours:
                    if j != i:
                        dx, dy = px[j] - pix, py[j] - piy
                        d2 = dx * dx + dy * dy
                        if d2 < neigh_r2:
                            count += 1
                            coh_x += dx
                            coh_y += dy
                            ali_x += vx[j]
                            ali_y += vy[j]
                            if d2 < sep_r2 and d2 > 1e-12:
                                sep_x -= dx / d2
                                sep_y -= dy / d2
                    j = nxt[j]
        ax = ay = 0.0
        if count > 0:
            fx, fy = _steer(coh_x, coh_y, vix, viy, max_speed, max_force)
            ax += w_coh * fx
            ay += w_coh * fy
            fx, fy = _steer(ali_x / count, ali_y / count, vix, viy, max_speed, max_force)
            ax += w_ali * fx
            ay += w_ali * fy
        fx, fy = _steer(sep_x, sep_y, vix, viy, max_speed, max_force)
        ax += w_sep * fx
        ay += w_sep * fy
        fx, fy = _steer(goal_x - pix, goal_y - piy, vix, viy, max_speed, max_force)
        ax += w_goal * fx
        ay += w_goal * fy

        # Obstacle repulsion: walls through the distance field, moving obstacles exactly.
        av_x = av_y = 0.0
        d = _sdf(sdf, sdf_cell, pix, piy)
        if d < avoid_range:
            nx, ny = _sdf_normal(sdf, sdf_cell, pix, piy)
            k = (avoid_range - d) / avoid_range
            av_x += nx * k
            av_y += ny * k
        for o in range(m):
            if _far(obstacles, o, pix, piy, avoid_range):
                continue
            d, nx, ny = _obstacle_distance(obstacles, o, pix, piy)
            if d < avoid_range:
                k = (avoid_range - d) / avoid_range
                av_x += nx * k
                av_y += ny * k
        fx, fy = _steer(av_x, av_y, vix, viy, max_speed, max_force)
        ax += w_avoid * fx
        ay += w_avoid * fy

        # Containment: the swarm radius around the anchor, and the swarm bounds.
        ux, uy = pix - anchor_x, piy - anchor_y
        if ux * ux + uy * uy > swarm_r * swarm_r:
            fx, fy = _steer(anchor_x - pix, anchor_y - piy, vix, viy, max_speed, max_force)
            ax += w_contain * fx
            ay += w_contain * fy
        bx = min(max(pix, bounds[0]), bounds[2])
        by = min(max(piy, bounds[1]), bounds[3])
        if bx != pix or by != piy:
            fx, fy = _steer(bx - pix, by - piy, vix, viy, max_speed, max_force)
            ax += w_contain * fx
            ay += w_contain * fy

        # Integrate with the speed held in [min_speed, max_speed].
        wx, wy = vix + ax * dt, viy + ay * dt
        s = _norm(wx, wy)
        if s < 1e-12:
            wx, wy, s = goal_x - pix, goal_y - piy, _norm(goal_x - pix, goal_y - piy)
            if s < 1e-12:
                wx, wy, s = 1.0, 0.0, 1.0
            wx, wy = wx / s * min_speed, wy / s * min_speed
        elif s > max_speed:
            wx, wy = wx / s * max_speed, wy / s * max_speed
        elif s < min_speed:
            wx, wy = wx / s * min_speed, wy / s * min_speed
        qx, qy = pix + wx * dt, piy + wy * dt

        # Never into a wall: refuse the move and reflect the velocity off the wall.
        if _sdf(sdf, sdf_cell, qx, qy) < margin:
            nx, ny = _sdf_normal(sdf, sdf_cell, pix, piy)
            vn = wx * nx + wy * ny
            if vn < 0.0:
                wx, wy = wx - 2.0 * vn * nx, wy - 2.0 * vn * ny
            qx, qy = pix, piy
        # Never inside a moving obstacle: push out to its surface (plus the margin).
        pushed = False
        for o in range(m):
            if _far(obstacles, o, qx, qy, margin):
                continue
            d, nx, ny = _obstacle_distance(obstacles, o, qx, qy)
            if d < margin:
                pushed = True
                qx, qy = qx + nx * (margin - d), qy + ny * (margin - d)
                vn = wx * nx + wy * ny
                if vn < 0.0:
                    wx, wy = wx - 2.0 * vn * nx, wy - 2.0 * vn * ny
        if pushed and not _valid(sdf, sdf_cell, obstacles, qx, qy, margin):
            # Squeezed between an obstacle and a wall (or two obstacles): take the old
            # place of the next boid that is still clear.
            for k in range(1, n):
                j = (i + k) % n
                if _valid(sdf, sdf_cell, obstacles, px[j], py[j], margin):
                    qx, qy = px[j], py[j]
                    break
        npx[i], npy[i], nvx[i], nvy[i] = qx, qy, wx, wy
    px[:] = npx
    py[:] = npy
    vx[:] = nvx
    vy[:] = nvy


def _compiled(source: Callable[..., None], name: str, parallel: bool) -> Any:
    """`source` compiled under its own name (so each compilation has its own entry in
    numba's on-disk cache, which is keyed by the function's name, not its flags)."""
    twin = types.FunctionType(source.__code__, source.__globals__, name)
    twin.__qualname__ = name
    return numba.njit(cache=True, error_model="numpy", parallel=parallel)(twin)


_flock_step = _compiled(_flock_step_source, "_flock_step", parallel=False)
_flock_step_parallel = _compiled(_flock_step_source, "_flock_step_parallel", parallel=True)


def obstacle_rows(scenario: Scenario, positions: list[Vec]) -> np.ndarray:
    """Kernel rows for the moving obstacles at `positions`."""
    rows = np.zeros((len(positions), OBSTACLE_COLUMNS))
    for row, ob, (x, y) in zip(rows, scenario.level.obstacles, positions, strict=True):
        if isinstance(ob.shape, BoxShape):
            row[:] = (
                1.0,
                x,
                y,
                ob.shape.size[0] / 2,
                ob.shape.size[1] / 2,
                math.cos(ob.shape.angle),
                math.sin(ob.shape.angle),
                math.hypot(*ob.shape.size) / 2,
            )
        else:
            row[:] = (0.0, x, y, ob.shape.radius, 0.0, 1.0, 0.0, ob.shape.radius)
    return rows


class Flock:
    """The flock's state (positions and velocities as numpy arrays) and its update."""

    def __init__(self, scenario: Scenario, rng: np.random.Generator) -> None:
        self.scenario = scenario
        p = scenario.flock
        self.field: DistanceField = wall_distance_field(scenario.level.at(0.0))
        # Interpolation error of the field is at most cell * sqrt(2) / 2: keep clear of it.
        wall_margin = max(WALL_MARGIN, 0.75 * self.field.cell)
        self.margin = wall_margin
        self.params = np.array(
            [
                p.neighbour_radius,
                p.separation_radius,
                p.speed,
                p.max_speed,
                p.separation,
                p.alignment,
                p.cohesion,
                p.avoidance,
                p.goal,
                p.swarm_radius,
                p.containment,
                p.avoid_range,
                p.max_force,
                wall_margin,
                p.max_neighbours,
            ],
            dtype=np.float64,
        )
        w, h = scenario.level.size
        bw, bh = min(p.bounds[0], w), min(p.bounds[1], h)
        self.bounds = np.array([(w - bw) / 2, (h - bh) / 2, (w + bw) / 2, (h + bh) / 2])
        self.spawn_point = scenario.followers[0].position
        px, py, vx, vy = self._spawn(rng, p.count)
        self.pos = np.column_stack((px, py))  # (N, 2) units
        self.vel = np.column_stack((vx, vy))  # (N, 2) units/s
        # Column views the kernel updates in place.
        self.px, self.py = self.pos[:, 0], self.pos[:, 1]
        self.vx, self.vy = self.vel[:, 0], self.vel[:, 1]
        self.kernel = (
            _flock_step_parallel
            if p.count >= PARALLEL_BOIDS
            and _threads_allowed[0]
            and int(getattr(numba.config, "NUMBA_NUM_THREADS", 1)) > 1
            else _flock_step
        )

    def level_changed(self, change: LevelChange) -> None:
        """The static walls changed: the boids steer by the new level's distance field
        (patched where the change reaches, `nav.level_change`) from the next step."""
        self.field = change.field

    def _clear(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        ok = self.field.sample(x, y) >= 2.0 * self.margin
        rows = obstacle_rows(self.scenario, [ob.start for ob in self.scenario.level.obstacles])
        for o in range(rows.shape[0]):
            d = np.array([_obstacle_distance(rows, o, a, b)[0] for a, b in zip(x, y, strict=True)])
            ok &= d >= 2.0 * self.margin
        result: np.ndarray = ok
        return result

    def _spawn(
        self, rng: np.random.Generator, count: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        p = self.scenario.flock
        cx, cy = self.spawn_point
        radius = p.spawn_radius
        xs: list[np.ndarray] = []
        ys: list[np.ndarray] = []
        have = 0
        for _ in range(SPAWN_TRIES):
            if have >= count:
                break
            k = 2 * (count - have) + 8
            r = radius * np.sqrt(rng.random(k))
            a = rng.random(k) * 2.0 * math.pi
            x, y = cx + r * np.cos(a), cy + r * np.sin(a)
            keep = self._clear(x, y)
            xs.append(x[keep])
            ys.append(y[keep])
            have += int(keep.sum())
            radius *= 1.5
        px = np.concatenate(xs)[:count] if xs else np.empty(0)
        py = np.concatenate(ys)[:count] if ys else np.empty(0)
        if px.shape[0] < count:  # no room found: the rest start on the follower itself
            missing = count - px.shape[0]
            px = np.concatenate((px, np.full(missing, cx)))
            py = np.concatenate((py, np.full(missing, cy)))
        heading = rng.random(px.shape[0]) * 2.0 * math.pi
        vx = p.speed * np.cos(heading)
        vy = p.speed * np.sin(heading)
        return (
            np.ascontiguousarray(px),
            np.ascontiguousarray(py),
            np.ascontiguousarray(vx),
            np.ascontiguousarray(vy),
        )

    @property
    def count(self) -> int:
        return int(self.px.shape[0])

    def positions(self) -> np.ndarray:
        """A copy of the (N, 2) positions (the flock keeps updating its own array)."""
        return self.pos.copy()

    def velocities(self) -> np.ndarray:
        return self.vel.copy()

    def anchor(self, follower: Vec, player: Vec) -> Vec:
        mode = self.scenario.flock.anchor
        if mode == "player":
            return player
        if mode == "spawn":
            return self.spawn_point
        return follower

    def step(self, dt: float, follower: Vec, player: Vec, obstacles: np.ndarray) -> None:
        """Advance every boid by dt toward `player`, around walls and `obstacles` rows.

        Substeps keep every boid's move below the wall margin, so no boid can jump a
        wall between two checks, whatever dt and max_speed are.
        """
        ax, ay = self.anchor(follower, player)
        n = max(1, math.ceil(self.scenario.flock.max_speed * dt / self.margin - 1e-9))
        h = dt / n
        kernel = self.kernel
        for _ in range(n):
            kernel(
                self.px,
                self.py,
                self.vx,
                self.vy,
                self.params,
                self.field.values,
                self.field.cell,
                obstacles,
                ax,
                ay,
                player[0],
                player[1],
                self.bounds,
                h,
            )
