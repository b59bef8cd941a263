"""Crowds: one decision for every member of a crowd, made by compiled kernels over arrays.

A crowd (`[[crowds]]`, docs/format.md) heads for one target, the player. Its members
share what is the same for all of them and each does only its own part, as crowd
systems do (Detour's crowd, RVO2, flow-field tiles):

- one shared field per target: the geodesic cost-to-go over the level's free cells
  (nav/navfield.py: Dijkstra's algorithm from the goal, the integration field of a flow
  field) and each cell's downhill neighbour (the flow directions), recomputed only
  when the target changes cell or the walls change;
- each member's neighbours, found through a spatial grid with a fixed budget of
  NEIGHBOURS (DetourCrowd keeps six per agent; RVO2 calls it `maxNeighbors`):
  nav/neighbours.py;
- one gathering field round the target, made every REVIEW_S (`_basin`): over the free
  cells of a window round the target that no member at rest stands on, the least of
  GATHER_WEIGHT times a cell's own cost-to-go to the target (round the walls) and the
  way to a cell of less (a multi-source Dijkstra: Brian Walker's "Dijkstra maps",
  RogueBasin, 2010). Its downhill way takes a member round the members already
  standing to the free ground nearest the target, so the crowd packs round the
  target from the inside out, on every side, instead of piling up on the side it
  came from;
- its own steering, in one compiled pass over all members (`_steer`):
  1. where to go: inside the gathering field, down it (a member whose cell is taken
     moves to a free cell near it that is MOVE_GAIN nearer the target; one where
     walking on does not pay stands, if the way on is taken by another member standing
     there, and has arrived); elsewhere,
     straight at the target where the member's line to it crosses only free cells
     (the line-of-sight pass of Emerson's flow-field tiles, "Crowd Pathfinding and
     Steering Using Flow Field Tiles", Game AI Pro, 2013, chapter 23), else at the
     point LOOK_AHEAD cells down the flow from its cell; a `pf` crowd first takes the
     paper's boid waypoints (below);
  2. arrival: a member within its stopping distance of the target stands; within
     SLOW_ZONE_S of travel of that distance it slows (Reynolds' arrival);
  3. separation from neighbours nearer than touching plus SPACING (Reynolds 1999);
  4. no shoving: the part of a member's velocity towards a neighbour is cut to half
     of what closes their gap, less GAP_KEPT, in one step (each of the two closes
     half), towards the player's disc or a moving obstacle's bounding disc to all of
     it (they do not give way); two passes over the neighbours. This keeps the
     physics' contacts shallow in a crowd that presses into a door;
  5. the speed limit (a hair under it, UNDER_LIMIT, so the world's clip never acts).

`pf` in a crowd is the paper's method made many (Harsadi et al. 2021, sections 2.6
and 3.1, as `pf` improves it: docs/pf.md): a member out of the target's sight takes a
boid of the shared flock as its waypoint, the one with the least |member - boid| +
cost-to-go(boid) among those within BOID_RANGE it can see (tested in that order, at
most VISIBILITY_CHECKS of them), when that beats the flow's own point LOOK_AHEAD cells
down; it holds it until it is reached, lost from sight, or reviewed (every REVIEW_S,
the members' reviews spread over the interval); the attraction pulls it at full
speed. `flowfield` is the same crowd without boids: the flow alone.

`CrowdBrain` decides for one crowd's members from a `CrowdView`, the arrays all
members observe; the episode calls it once a step. Controllers never see the physics.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numba
import numpy as np

from pathfollow.model.scenario import Scenario
from pathfollow.model.types import Follower
from pathfollow.nav.level_change import LevelChange
from pathfollow.nav.navfield import NavigationField
from pathfollow.nav.neighbours import nearest_neighbours

NEIGHBOURS = 6  # neighbours a member steers by at most (DetourCrowd's budget)
SPACING = 0.3  # units of gap beyond touching that separation keeps
SEPARATION = 0.4  # of a member's max speed: separation's push at touching
GAP_KEPT = 0.02  # units of gap that no command closes
SLOW_ZONE_S = 0.4  # s of travel at max speed over which arrival slows a member
LOOK_AHEAD = 3  # cells down the flow a member aims at
FIELD_CELL = 0.5  # units: the shared field's cells
FIELD_SLACK = 0.05  # units of clearance beyond the members' radius the field keeps
REVIEW_S = 0.25  # s between reviews of a `pf` member's waypoint
VISIBILITY_CHECKS = 6  # boids tested for sight per review, best first
BOID_RANGE = 15.0  # units: the farthest boid a member considers (pf's field is 30 across)
REACHED_WAYPOINT = 0.5  # units beyond its radius: a waypoint this near is reached
GATHER_WEIGHT = 8.0  # units walked worth a unit nearer the target, in the gathering field
MOVE_GAIN = 0.5  # units nearer the target a standing member moves for
REST_SPEED = 0.3  # units/s: slower than this, a member stands on its cells
BASIN_REACH = 1.6  # the gathering field's half width, in packed crowd radii
BASIN_MARGIN = 4.0  # units added to it
UNDER_LIMIT = 1.0 - 1e-12  # of max speed: commands stay a hair under it, never over
BATCHED = ("pf", "flowfield")  # the controllers a crowd runs as one batched decision


@dataclass(frozen=True)
class CrowdView:
    """What every member of a crowd observes in one step, as arrays (read-only): the
    crowd's `Observation`."""

    t: float  # s
    dt: float  # s: the step to come
    positions: np.ndarray  # (n, 2) units, the members'
    velocities: np.ndarray  # (n, 2) units/s
    target: np.ndarray  # (2,) units: the player
    target_velocity: np.ndarray  # (2,) units/s
    boids: np.ndarray  # (k, 2) units: the shared flock
    obstacles: np.ndarray  # (m, 4): x, y (units), vx, vy (units/s) of each moving obstacle


@numba.njit(cache=True, inline="always")
def _cell(x: float, y: float, cell: float, nx: int, ny: int) -> int:
    i = min(max(int(x / cell), 0), nx - 1)
    j = min(max(int(y / cell), 0), ny - 1)
    return j * nx + i


@numba.njit(cache=True)
def _sees(
    free: np.ndarray, nx: int, ny: int, cell: float, ax: float, ay: float, bx: float, by: float
) -> bool:
    """The segment a-b crosses only free cells, sampled every half cell."""
    dx, dy = bx - ax, by - ay
    length = math.sqrt(dx * dx + dy * dy)
    samples = int(length / (0.5 * cell)) + 1
    for s in range(samples + 1):
        f = s / samples
        if not free[_cell(ax + f * dx, ay + f * dy, cell, nx, ny)]:
            return False
    return True


@numba.njit(cache=True)
def _downhill_cell(dist: np.ndarray, nxt: np.ndarray, nx: int, ny: int, u: int) -> int:
    """The cell the flow goes on from at u: u if it has a finite cost, else its lowest
    neighbour of the 3 x 3 (a member pressed into a wall's inflated cells); -1 if none."""
    if np.isfinite(dist[u]):
        return u
    ui, uj = u % nx, u // nx
    best, best_cost = -1, math.inf
    for j in range(max(uj - 1, 0), min(uj + 2, ny)):
        for i in range(max(ui - 1, 0), min(ui + 2, nx)):
            v = j * nx + i
            if dist[v] < best_cost:
                best, best_cost = v, dist[v]
    return best


@numba.njit(cache=True)
def _flow_point(
    dist: np.ndarray, nxt: np.ndarray, nx: int, ny: int, cell: float, x: float, y: float
) -> tuple[float, float, float]:
    """The centre of the cell LOOK_AHEAD cells down the flow from (x, y)'s cell, and its
    cost-to-go (inf where the target cannot be reached)."""
    u = _downhill_cell(dist, nxt, nx, ny, _cell(x, y, cell, nx, ny))
    if u < 0:
        return x, y, math.inf
    for _ in range(LOOK_AHEAD):
        u = nxt[u]
    return (u % nx + 0.5) * cell, (u // nx + 0.5) * cell, dist[u]


@numba.njit(cache=True, parallel=True)
def _review(
    members: np.ndarray,
    pos: np.ndarray,
    boids: np.ndarray,
    boid_cost: np.ndarray,
    free: np.ndarray,
    dist: np.ndarray,
    nxt: np.ndarray,
    nx: int,
    ny: int,
    cell: float,
    sight: np.ndarray,
    basin: np.ndarray,
    waypoint: np.ndarray,
    held: np.ndarray,
) -> None:
    """The boid waypoint of each member in `members` (module docstring): the boid of
    least way-plus-cost-to-go it can see, if that beats the flow's own point; none for
    a member whose cell sees the target or lies in the gathering field."""
    k = boids.shape[0]
    for m in numba.prange(len(members)):
        i = members[m]
        ways = np.empty(k)
        x, y = pos[i, 0], pos[i, 1]
        u = _cell(x, y, cell, nx, ny)
        if sight[u] == 1 or np.isfinite(basin[u]):
            held[i] = False
            continue  # it sees the target, or gathers: no waypoint to look for
        fx, fy, fcost = _flow_point(dist, nxt, nx, ny, cell, x, y)
        best = math.hypot(fx - x, fy - y) + fcost
        held[i] = False
        for b in range(k):
            way = math.hypot(boids[b, 0] - x, boids[b, 1] - y)
            ways[b] = way + boid_cost[b] if way <= BOID_RANGE else math.inf
        order = np.argsort(ways, kind="mergesort")
        for r in range(min(k, VISIBILITY_CHECKS)):
            b = order[r]
            if not ways[b] < best:
                break
            if _sees(free, nx, ny, cell, x, y, boids[b, 0], boids[b, 1]):
                waypoint[i, 0], waypoint[i, 1] = boids[b, 0], boids[b, 1]
                held[i] = True
                break


@numba.njit(cache=True)
def _occupied(
    pos: np.ndarray,
    radius: np.ndarray,
    settled: np.ndarray,
    nx: int,
    ny: int,
    cell: float,
    out: np.ndarray,
) -> None:
    """Write into `out` the member whose settled disc holds each cell's centre (-1:
    none)."""
    out[:] = -1
    for i in range(pos.shape[0]):
        if not settled[i]:
            continue
        x, y, r = pos[i, 0], pos[i, 1], radius[i]
        i0, i1 = max(int((x - r) / cell), 0), min(int((x + r) / cell) + 1, nx)
        j0, j1 = max(int((y - r) / cell), 0), min(int((y + r) / cell) + 1, ny)
        for cj in range(j0, j1):
            for ci in range(i0, i1):
                if math.hypot((ci + 0.5) * cell - x, (cj + 0.5) * cell - y) < r:
                    out[cj * nx + ci] = i


@numba.njit(cache=True)
def _basin(
    free: np.ndarray,
    occupied: np.ndarray,
    to_go: np.ndarray,
    nx: int,
    ny: int,
    cell: float,
    tx: float,
    ty: float,
    half: float,
    stop: float,
    dist: np.ndarray,
    nxt: np.ndarray,
) -> None:
    """The gathering field round (tx, ty) (module docstring): over the free cells no
    settled member stands on, within `half` units each way, the least of GATHER_WEIGHT
    times a cell's own cost-to-go to the target (`to_go`, the shared field's: round
    the walls, so no cell behind a wall looks near; no less than `stop`) and its way to
    a cell of less; `nxt` the neighbour each cell's value comes from (itself for a
    cell where walking on does not pay). A multi-source Dijkstra (Walker's "Dijkstra
    maps"); moves are 8-connected, diagonals only past two free sides."""
    dist[:] = math.inf
    i0, i1 = max(int((tx - half) / cell), 0), min(int((tx + half) / cell) + 1, nx)
    j0, j1 = max(int((ty - half) / cell), 0), min(int((ty + half) / cell) + 1, ny)
    heap = [(0.0, -1)]
    heap.pop()
    for cj in range(j0, j1):
        for ci in range(i0, i1):
            u = cj * nx + ci
            nxt[u] = u
            if free[u] and not occupied[u] and np.isfinite(to_go[u]):
                dist[u] = GATHER_WEIGHT * max(to_go[u], stop)
                heap.append((dist[u], u))
    heapq.heapify(heap)
    diagonal = math.sqrt(2.0) * cell
    while heap:
        du, u = heapq.heappop(heap)
        if du > dist[u]:
            continue
        ui, uj = u % nx, u // nx
        for dj in range(-1, 2):
            for di in range(-1, 2):
                if di == 0 and dj == 0:
                    continue
                vi, vj = ui + di, uj + dj
                if vi < i0 or vi >= i1 or vj < j0 or vj >= j1:
                    continue
                v = vj * nx + vi
                if not free[v] or occupied[v]:
                    continue
                step = cell
                if di != 0 and dj != 0:
                    a, b = uj * nx + vi, vj * nx + ui
                    if not free[a] or occupied[a] or not free[b] or occupied[b]:
                        continue
                    step = diagonal
                if du + step < dist[v]:
                    dist[v] = du + step
                    nxt[v] = u
                    heapq.heappush(heap, (dist[v], v))


@numba.njit(cache=True, inline="always")
def _cut_towards(vx: float, vy: float, ux: float, uy: float, allowed: float) -> tuple[float, float]:
    """(vx, vy) with its part along the unit vector u cut to at most `allowed`."""
    along = vx * ux + vy * uy
    if along > allowed:
        vx -= (along - allowed) * ux
        vy -= (along - allowed) * uy
    return vx, vy


@numba.njit(cache=True)
def _gathering_step(
    basin: np.ndarray,
    basin_next: np.ndarray,
    taken_by: np.ndarray,
    dist: np.ndarray,
    nxt: np.ndarray,
    nx: int,
    ny: int,
    cell: float,
    x: float,
    y: float,
    me: int,
    stop: float,
) -> tuple[int, float, float]:
    """Where the gathering field sends member `me` at (x, y): (1, point) to walk to,
    (0, here) to stand, (-1, ...) nowhere (its own steering decides). It stands only
    where the way on towards the target (the shared field's next cell) is taken by
    another member standing there: a field window's edge, or its own disc, never
    stops it."""
    u = _cell(x, y, cell, nx, ny)
    g = _downhill_cell(dist, nxt, nx, ny, u)
    if g < 0:
        return -1, x, y
    ahead = taken_by[nxt[g]]
    blocked = ahead >= 0 and ahead != me
    if np.isfinite(basin[u]):
        if basin_next[u] == u:
            return (0 if blocked else -1), x, y  # walking on does not pay
        for _ in range(LOOK_AHEAD):
            u = basin_next[u]
        return 1, (u % nx + 0.5) * cell, (u // nx + 0.5) * cell
    # Its cell is taken (it stands on it, or touches one who does): a free cell near
    # it that is worth the move, else it stands if the way on is taken.
    own = GATHER_WEIGHT * max(dist[g], stop)
    ui, uj = u % nx, u // nx
    best, best_value = -1, math.inf
    for j in range(max(uj - 2, 0), min(uj + 3, ny)):
        for i in range(max(ui - 2, 0), min(ui + 3, nx)):
            v = j * nx + i
            if basin[v] < best_value:
                best, best_value = v, basin[v]
    if best >= 0 and best_value < own - GATHER_WEIGHT * MOVE_GAIN:
        return 1, (best % nx + 0.5) * cell, (best // nx + 0.5) * cell
    return (0 if blocked else -1), x, y


@numba.njit(cache=True, parallel=True)
def _steer(
    pos: np.ndarray,
    radius: np.ndarray,
    vmax: np.ndarray,
    stop: np.ndarray,
    target: np.ndarray,
    target_velocity: np.ndarray,
    target_radius: float,
    neighbours: np.ndarray,
    gaps: np.ndarray,
    free: np.ndarray,
    dist: np.ndarray,
    nxt: np.ndarray,
    basin: np.ndarray,
    basin_next: np.ndarray,
    taken_by: np.ndarray,
    nx: int,
    ny: int,
    cell: float,
    sight: np.ndarray,
    waypoint: np.ndarray,
    held: np.ndarray,
    obstacles: np.ndarray,
    obstacle_radius: np.ndarray,
    dt: float,
    out: np.ndarray,
    arrived: np.ndarray,
) -> None:
    """Every member's command (module docstring, steps 1 to 5) into `out`, and whether
    it stands where it gathers into `arrived`; `gaps` are the neighbours' centre
    distances."""
    n = pos.shape[0]
    tx, ty = target[0], target[1]
    for i in numba.prange(n):  # each member's row alone: the two cores share them
        x, y = pos[i, 0], pos[i, 1]
        d = math.hypot(tx - x, ty - y)
        here = d <= stop[i]
        vx, vy = 0.0, 0.0
        gx, gy, room = tx, ty, d - stop[i]
        where = -1
        if not here:
            where, gx, gy = _gathering_step(basin, basin_next, taken_by, dist, nxt, nx, ny,
                                            cell, x, y, i, stop[i])  # fmt: skip
            here = where == 0
        arrived[i] = here
        if not here:
            if where == 1:
                room = math.inf if math.hypot(gx - x, gy - y) > cell else d - stop[i]
                held[i] = False
            else:
                u = _cell(x, y, cell, nx, ny)
                if sight[u] < 0:  # not yet known for this goal: the ray from its centre
                    cx, cy = (u % nx + 0.5) * cell, (u // nx + 0.5) * cell
                    sight[u] = 1 if _sees(free, nx, ny, cell, cx, cy, tx, ty) else 0
                if sight[u] == 1:
                    gx, gy, room = tx, ty, d - stop[i]
                    held[i] = False
                elif held[i] and math.hypot(waypoint[i, 0] - x, waypoint[i, 1] - y) > (
                    radius[i] + REACHED_WAYPOINT
                ):
                    gx, gy, room = waypoint[i, 0], waypoint[i, 1], math.inf
                else:
                    held[i] = False
                    gx, gy, _ = _flow_point(dist, nxt, nx, ny, cell, x, y)
                    room = math.inf
            ex, ey = gx - x, gy - y
            length = math.hypot(ex, ey)
            if length > 1e-9:
                speed = min(vmax[i], max(room, 0.0) / SLOW_ZONE_S)
                vx, vy = ex / length * speed, ey / length * speed
            # Separation from the neighbours nearer than touching plus SPACING.
            for s in range(neighbours.shape[1]):
                j = neighbours[i, s]
                if j < 0:
                    break
                gap = gaps[i, s] - radius[i] - radius[j]
                if gap < SPACING and gaps[i, s] > 1e-9:
                    push = SEPARATION * vmax[i] * (1.0 - max(gap, 0.0) / SPACING)
                    vx += (x - pos[j, 0]) / gaps[i, s] * push
                    vy += (y - pos[j, 1]) / gaps[i, s] * push
        # No shoving: mates share a gap, the player and obstacles do not give way.
        for _ in range(2):
            for s in range(neighbours.shape[1]):
                j = neighbours[i, s]
                if j < 0:
                    break
                if gaps[i, s] > 1e-9:
                    gap = gaps[i, s] - radius[i] - radius[j]
                    ux, uy = (pos[j, 0] - x) / gaps[i, s], (pos[j, 1] - y) / gaps[i, s]
                    vx, vy = _cut_towards(vx, vy, ux, uy, max(gap - GAP_KEPT, 0.0) / (2.0 * dt))
            if d > 1e-9:
                gap = d - radius[i] - target_radius
                ux, uy = (tx - x) / d, (ty - y) / d
                closing = target_velocity[0] * ux + target_velocity[1] * uy
                vx, vy = _cut_towards(vx, vy, ux, uy, max(gap - GAP_KEPT, 0.0) / dt + closing)
            for m in range(obstacles.shape[0]):
                ox, oy = obstacles[m, 0] - x, obstacles[m, 1] - y
                od = math.hypot(ox, oy)
                gap = od - radius[i] - obstacle_radius[m]
                if od > 1e-9 and gap < vmax[i] * 4.0 * dt:
                    ux, uy = ox / od, oy / od
                    closing = obstacles[m, 2] * ux + obstacles[m, 3] * uy
                    vx, vy = _cut_towards(vx, vy, ux, uy, max(gap - GAP_KEPT, 0.0) / dt + closing)
        speed = math.hypot(vx, vy)
        limit = vmax[i] * UNDER_LIMIT
        if speed > limit:
            vx, vy = vx * limit / speed, vy * limit / speed
        out[i, 0], out[i, 1] = vx, vy


class CrowdBrain:
    """The batched controller of one crowd's members (module docstring): `decide(view)`
    gives every member's command for the step, `level_changed` brings the shared field
    up to the level's new walls. `boids` is True for `pf` (the paper's waypoints),
    False for `flowfield`."""

    def __init__(self, name: str, scenario: Scenario, members: np.ndarray) -> None:
        self.name = name
        self.boids = name == "pf"
        followers = [scenario.followers[i] for i in members.tolist()]
        self.members = members
        self.radius = np.array([f.radius for f in followers], dtype=np.float64)
        self.max_speed = np.array([f.max_speed for f in followers], dtype=np.float64)
        self.stop = np.array([_stopping_distance(scenario, f) for f in followers])
        self.target_radius = scenario.player.radius
        self.obstacle_radius = np.array(
            [ob.shape.bounding_radius for ob in scenario.level.obstacles], dtype=np.float64
        )
        self.clearance = float(self.radius.max()) + FIELD_SLACK
        self.field = NavigationField(scenario.level.at(0.0), self.clearance, FIELD_CELL)
        n = len(members)
        self.waypoint = np.zeros((n, 2))
        self.held = np.zeros(n, dtype=np.bool_)
        self.arrived = np.zeros(n, dtype=np.bool_)
        # Each member's first review, spread over REVIEW_S by its place in the crowd.
        self.review_at = np.arange(n, dtype=np.float64) * (REVIEW_S / max(n, 1))
        self.reach = 2.0 * float(self.radius.max()) + SPACING + 1e-6  # units: neighbours
        # The gathering field round the target (`_basin`), made every REVIEW_S over a
        # square window big enough for the crowd packed round it, and its cells taken.
        spacing = 2.0 * float(self.radius.max()) + GAP_KEPT
        packed = spacing * math.sqrt(n * math.sqrt(3.0) / 2.0 / math.pi) + float(self.stop.max())
        self.basin_half = BASIN_REACH * packed + BASIN_MARGIN  # units
        cells = self.field.nx * self.field.ny
        self.basin = np.full(cells, math.inf)
        self.basin_next = np.arange(cells, dtype=np.int64)
        self._taken_by = np.full(cells, -1, dtype=np.int64)  # the member standing on each
        self._basin_at = -math.inf  # s: when the field was last made
        self.last = np.zeros((n, 2))  # the last decision's commands, units/s
        # Per cell of the field, whether its centre sees the goal: -1 not yet known (the
        # line-of-sight pass, done cell by cell as members reach them, once per goal).
        self._sight: np.ndarray | None = None

    def _gathering_field(self, pos: np.ndarray, view: CrowdView, target: np.ndarray) -> None:
        """Make the gathering field afresh: the cells the members at rest stand on are
        taken, and `_basin` runs over the rest of the window round the target."""
        field = self.field
        nx, ny, cell = field.nx, field.ny, field.cell
        velocities = np.asarray(view.velocities, dtype=np.float64)
        settled = np.hypot(velocities[:, 0], velocities[:, 1]) < REST_SPEED
        _occupied(pos, self.radius, settled, nx, ny, cell, self._taken_by)
        tx, ty = float(target[0]), float(target[1])
        _basin(field.free, self._taken_by >= 0, field.dist, nx, ny, cell, tx, ty,
               self.basin_half, float(self.stop.min()), self.basin, self.basin_next)  # fmt: skip
        self._basin_at = view.t

    def level_changed(self, change: LevelChange) -> None:
        """The walls changed: the shared field is made again over the new level."""
        self.field = NavigationField(change.after, self.clearance, FIELD_CELL)
        self._sight = None  # and the places' use, with it

    def decide(self, view: CrowdView) -> np.ndarray:
        """Every member's command (units/s), (n, 2), for the state `view` shows."""
        field = self.field
        target = np.asarray(view.target, dtype=np.float64)
        if field.to((float(target[0]), float(target[1]))) or self._sight is None:
            self._sight = np.full(field.nx * field.ny, -1, dtype=np.int8)  # unknown
        pos = np.ascontiguousarray(view.positions, dtype=np.float64)
        neighbours, gaps = nearest_neighbours(pos, self.reach, NEIGHBOURS)
        free = field.free
        nx, ny, cell = field.nx, field.ny, field.cell
        due = np.flatnonzero(self.review_at <= view.t)
        if len(due):
            self.review_at[due] += REVIEW_S
        if view.t >= self._basin_at + REVIEW_S:
            self._gathering_field(pos, view, target)
        if self.boids and len(view.boids) and len(due):
            boids = np.ascontiguousarray(view.boids, dtype=np.float64)
            cost = field.cost(boids)
            _review(due, pos, boids, cost, free, field.dist, field.next, nx, ny, cell,
                    self._sight, self.basin, self.waypoint, self.held)  # fmt: skip
        out = np.empty_like(pos)
        arrived = np.empty_like(self.arrived)
        obstacles = np.ascontiguousarray(view.obstacles, dtype=np.float64).reshape(-1, 4)
        _steer(pos, self.radius, self.max_speed, self.stop,
               np.asarray(view.target, dtype=np.float64),
               np.asarray(view.target_velocity, dtype=np.float64), self.target_radius,
               neighbours, gaps, free, field.dist, field.next, self.basin, self.basin_next,
               self._taken_by, nx, ny, cell, self._sight, self.waypoint, self.held, obstacles,
               self.obstacle_radius,
               view.dt, out, arrived)  # fmt: skip
        self.arrived = arrived
        return out


def _stopping_distance(scenario: Scenario, follower: Follower) -> float:
    """Units from the target's centre at which a member stops: its follow distance in
    follow mode (`keep_distance`), else touching the target's disc."""
    touching = follower.radius + scenario.player.radius + GAP_KEPT
    if scenario.mode == "follow":
        return max(follower.keep_distance, touching)
    return touching


def crowd_members(scenario: Scenario) -> list[np.ndarray]:
    """Each `[[crowds]]` table's members' indices among the followers (they end the
    followers' list, crowd by crowd)."""
    start = len(scenario.followers) - sum(c.count for c in scenario.crowds)
    out = []
    for crowd in scenario.crowds:
        out.append(np.arange(start, start + crowd.count, dtype=np.int64))
        start += crowd.count
    return out
