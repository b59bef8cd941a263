"""Generated level families: worlds nobody chose, whose routes the difficulty changes.

One world per (family, seed, difficulty), drawn from `default_rng([seed, family,
difficulty])`, after BARN (Perille et al. 2020: hundreds of generated worlds ranked by
difficulty) rather than one or two hand-made ones. Every family keeps the follower
(radius 0.5, 5 units/s) in the lower left and the player in the upper right of a 40 x 40
world; difficulty 1 to 3 turns its knob:

- `clutter`: random convex boxes and polygons in an open field (more, bigger).
- `rooms`: a grid of rooms joined by one door per wall (more rooms).
- `maze`: a depth-first maze on 4-unit cells, corridors 3.6 wide (more cells).
- `traps`: U-shapes opening toward the follower and long walls (more, deeper).
- `sweepers`: horizontal corridors crossed by blocks on parallel lanes (more, faster).
- `gates`: two halls split by a wall with a near door that a disc-shaped gate shuts on a
  schedule (open at t = 0, shut within seconds, open again) and a far door that never
  closes (more gates, shut sooner and longer).
- `crowds`: an open hall crossed by many circles on parallel lanes (more, faster).
- `chase`: the player walks away along a long path through clutter (longer, faster).
- `companion` (follow mode): a corridor across the world, narrowed to a doorway from
  difficulty 2, with a player that turns round in it and walks back through the
  doorway (a narrower corridor and doorway, more turns, a faster player). The world
  tests a companion rather than a route: the follower starts behind the player in the
  corridor, and the bench's follow metrics (in the way, in band) say how it did.

A drawn world is kept only when the loader accepts it, the player is reachable for the
follower's radius past the static walls (and, for `gates`, with every gate shut), and
no moving obstacle can pinch the follower (sim.pinch; a gate's own door frame is the
exception: see `gate_pinch_points`). Otherwise the next draw of the same stream is
tried, so a (family, seed, difficulty) always gives the same file.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from pathfollow.base.errors import InputError, Problem
from pathfollow.base.geometry import Piece, Vec, piece_distance
from pathfollow.model.scenario import (
    PolylineWall,
    Scenario,
    ScenarioError,
    parse_scenario,
)
from pathfollow.nav.navfield import NavigationField
from pathfollow.sim.pinch import PINCH_MARGIN, SAMPLE, pinch_points

SIZE = 40.0  # units: every family's world is SIZE x SIZE
RADIUS = 0.5  # units: the follower's radius
DIFFICULTIES = (1, 2, 3)
MAX_TRIES = 200  # draws per world before the family is called broken (an internal error)
SOLVE_CELL = 0.25  # units: grid of the reachability check
SOLVE_MARGIN = 0.15  # units: every passage of a route is this much wider than the follower
Raw = dict[str, Any]


def _base(name: str, start: Vec, goal: Vec, time_limit: float = 90.0) -> Raw:
    return {
        "scenario": {"name": name, "size": [SIZE, SIZE], "time_limit": time_limit},
        "player": {"position": list(goal)},
        "follower": {"position": list(start), "radius": RADIUS, "max_speed": 5.0},
        "walls": [],
        "obstacles": [],
    }


def _corner(rng: np.random.Generator, low: float, high: float) -> Vec:
    return (float(rng.uniform(low, high)), float(rng.uniform(low, high)))


def _box(center: Vec, size: Vec, angle: float = 0.0) -> dict[str, Any]:
    return {"box": {"center": list(center), "size": list(size), "angle": angle}}


def _line(a: Vec, b: Vec, thickness: float = 0.6) -> dict[str, Any]:
    return {"polyline": [list(a), list(b)], "thickness": thickness}


# ----------------------------------------------------------------------------- families


def clutter(rng: np.random.Generator, d: int) -> Raw:
    raw = _base("clutter", _corner(rng, 2.0, 4.0), _corner(rng, 36.0, 38.0))
    for _ in range(8 + 8 * d):
        c = (float(rng.uniform(6.0, 34.0)), float(rng.uniform(6.0, 34.0)))
        if rng.random() < 0.6:
            size = (float(rng.uniform(1.0, 1.5 + d)), float(rng.uniform(1.0, 1.5 + d)))
            raw["walls"].append(_box(c, size, float(rng.uniform(0.0, 180.0))))
        else:
            k, r0 = int(rng.integers(3, 7)), float(rng.uniform(0.8, 1.0 + 0.7 * d))
            angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, k))
            pts = [[c[0] + r0 * math.cos(a), c[1] + r0 * math.sin(a)] for a in angles]
            raw["walls"].append({"polygon": pts})
    return raw


def _door_wall(a: Vec, b: Vec, door_at: float, door: float) -> list[dict[str, Any]]:
    """A wall from a to b with a door `door` wide centred `door_at` units from a."""
    length = math.dist(a, b)
    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length
    s0, s1 = door_at - door / 2.0, door_at + door / 2.0
    out = []
    if s0 > 0.3:
        out.append(_line(a, (a[0] + ux * s0, a[1] + uy * s0)))
    if s1 < length - 0.3:
        out.append(_line((a[0] + ux * s1, a[1] + uy * s1), b))
    return out


def rooms(rng: np.random.Generator, d: int) -> Raw:
    n = 2 + d  # rooms per side
    raw = _base("rooms", _corner(rng, 2.0, 4.0), _corner(rng, 36.0, 38.0))
    step = SIZE / n
    for i in range(1, n):
        for j in range(n):  # a vertical wall segment between rooms (i-1, j) and (i, j)
            x, y0 = i * step, j * step
            at = float(rng.uniform(1.8, step - 1.8))
            raw["walls"] += _door_wall((x, y0), (x, y0 + step), at, 2.2)
            y, x0 = i * step, j * step  # a horizontal one between (j, i-1) and (j, i)
            at = float(rng.uniform(1.8, step - 1.8))
            raw["walls"] += _door_wall((x0, y), (x0 + step, y), at, 2.2)
    return raw


def maze(rng: np.random.Generator, d: int) -> Raw:
    """Recursive-backtracker maze (depth-first search with random neighbour order)."""
    n = 4 + 2 * d  # cells per side; the maze fills an n*4-unit square from the corner
    cell = 4.0
    raw = _base("maze", (2.0, 2.0), ((n - 0.5) * cell, (n - 0.5) * cell), time_limit=150.0)
    open_walls: set[tuple[int, int, int, int]] = set()
    seen, stack = {(0, 0)}, [(0, 0)]
    while stack:
        x, y = stack[-1]
        nbrs = [
            (x + dx, y + dy)
            for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
            if 0 <= x + dx < n and 0 <= y + dy < n and (x + dx, y + dy) not in seen
        ]
        if not nbrs:
            stack.pop()
            continue
        nx, ny = nbrs[int(rng.integers(len(nbrs)))]
        open_walls.add((min(x, nx), min(y, ny), max(x, nx), max(y, ny)))
        seen.add((nx, ny))
        stack.append((nx, ny))
    for x in range(n):
        for y in range(n):
            if x + 1 < n and (x, y, x + 1, y) not in open_walls:
                a, b = ((x + 1) * cell, y * cell), ((x + 1) * cell, (y + 1) * cell)
                raw["walls"].append(_line(a, b, 0.4))
            if y + 1 < n and (x, y, x, y + 1) not in open_walls:
                a, b = (x * cell, (y + 1) * cell), ((x + 1) * cell, (y + 1) * cell)
                raw["walls"].append(_line(a, b, 0.4))
    edge = n * cell
    if edge < SIZE - 0.5:  # close the maze's outer sides, leaving the rest of the world out
        raw["walls"].append(_line((edge, 0.0), (edge, edge), 0.4))
        raw["walls"].append(_line((0.0, edge), (edge, edge), 0.4))
    return raw


def traps(rng: np.random.Generator, d: int) -> Raw:
    raw = _base("traps", _corner(rng, 2.0, 4.0), _corner(rng, 36.0, 38.0))
    for _ in range(1 + d):  # U-shapes opening toward the follower (down and left)
        cx, cy = float(rng.uniform(10.0, 30.0)), float(rng.uniform(10.0, 30.0))
        w, depth = float(rng.uniform(4.0, 5.0 + d)), float(rng.uniform(3.0, 4.0 + d))
        raw["walls"].append(
            {
                "polyline": [[cx - w / 2, cy - depth], [cx - w / 2, cy], [cx + w / 2, cy],
                             [cx + w / 2, cy - depth]],
                "thickness": 0.6,
            }
        )  # fmt: skip
    for _ in range(d):  # long walls across the diagonal, leaving one end open
        y = float(rng.uniform(12.0, 28.0))
        if rng.random() < 0.5:
            raw["walls"].append(_line((0.0, y), (float(rng.uniform(24.0, 32.0)), y)))
        else:
            raw["walls"].append(_line((float(rng.uniform(8.0, 16.0)), y), (SIZE, y)))
    return raw


def sweepers(rng: np.random.Generator, d: int) -> Raw:
    """Horizontal bands with gaps, and blocks sweeping sideways in the bands' lanes."""
    raw = _base("sweepers", (3.0, 2.5), (37.0, 37.5))
    bands = 2 + d
    gap = SIZE / (bands + 1)
    for k in range(1, bands + 1):
        y = k * gap
        hole = float(rng.uniform(6.0, 34.0))
        raw["walls"] += _door_wall((0.0, y), (SIZE, y), hole, 3.0)
        lane = y + gap / 2.0  # a block sweeping along the middle of the band above
        if lane < SIZE - 3.0:  # a 2.6 x 1.6 block: its bounding disc clears every wall
            raw["obstacles"].append(
                {
                    "box": {"size": [2.6, 1.6]},
                    "path": [[4.5, lane], [35.5, lane]],
                    "speed": float(rng.uniform(1.5, 1.5 + 1.2 * d)),
                    "start_offset": float(rng.uniform(0.0, 60.0)),
                }
            )
    return raw


def crowds(rng: np.random.Generator, d: int) -> Raw:
    """Circles on parallel lanes (they never meet each other or a wall)."""
    raw = _base("crowds", _corner(rng, 2.0, 3.0), _corner(rng, 37.0, 38.0))
    lanes = 4 + 2 * d
    spacing = (SIZE - 8.0) / lanes
    vertical = rng.random() < 0.5
    for k in range(lanes):
        at = 4.0 + (k + 0.5) * spacing
        r = min(float(rng.uniform(0.4, 0.9)), spacing / 2.0 - 1.15)
        a, b = (at, 4.0), (at, 36.0)
        raw["obstacles"].append(
            {
                "circle": {"radius": r},
                "path": [list(a), list(b)] if vertical else [[a[1], a[0]], [b[1], b[0]]],
                "speed": float(rng.uniform(1.0, 1.0 + d)),
                "start_offset": float(rng.uniform(0.0, 64.0)),
            }
        )
    return raw


def gates(rng: np.random.Generator, d: int) -> Raw:
    """Two halls split by a wall across the world; the near doors are gated, the far
    door never closes. A gate is a disc that rolls from its parking place in the lower
    hall straight into its door and back: open at t = 0, shut while it is in the door."""
    y = float(rng.uniform(17.0, 23.0))
    start, goal = (float(rng.uniform(4.0, 8.0)), 3.0), (float(rng.uniform(4.0, 8.0)), 37.0)
    raw = _base("gates", start, goal)
    door, plug = 2.2, 1.8  # units: door width, gate diameter (2r = 1 cannot pass 0.4)
    far = float(rng.uniform(33.0, 37.0))
    near = sorted(float(x) for x in rng.uniform(4.0, 24.0, size=d))
    near = [x for i, x in enumerate(near) if i == 0 or x - near[i - 1] > 6.0]
    edges = [0.0]
    for x in [*near, far]:
        edges += [x - door / 2.0, x + door / 2.0]
    edges.append(SIZE)
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        if b - a > 0.3:
            raw["walls"].append(_line((a, y), (b, y), 0.6))
    park = float(rng.uniform(5.0 + 0.5 * (3 - d), 7.0))  # units below the wall
    for x in near:
        raw["obstacles"].append(
            {
                "circle": {"radius": plug / 2.0},
                "path": [[x, y - park], [x, y]],
                "speed": float(rng.uniform(1.0, 1.0 + 0.5 * d)),
            }
        )
    return raw


def chase(rng: np.random.Generator, d: int) -> Raw:
    raw = clutter(rng, 1)
    raw["scenario"]["name"] = "chase"
    raw["scenario"]["time_limit"] = 120.0
    start = raw["player"]["position"]
    path = [start]
    for _ in range(2 + 2 * d):  # waypoints that keep walking away, round the field
        last = path[-1]
        path.append([float(np.clip(last[0] + rng.uniform(-14.0, 6.0), 3.0, 37.0)),
                     float(np.clip(last[1] + rng.uniform(-14.0, 6.0), 3.0, 37.0))])  # fmt: skip
    raw["player"].update(path=path[1:], speed=1.5 + 0.5 * d)
    return raw


COMPANION_CORRIDOR = (5.0, 4.2, 3.6)  # units: the corridor's width at difficulty 1, 2, 3
COMPANION_DOORWAY = (None, 2.4, 2.0)  # units: its doorway's, where there is one


def companion(rng: np.random.Generator, d: int) -> Raw:
    """A follow-mode world that tests a companion: a corridor across the world, CORRIDOR
    wide, narrowed to a doorway DOORWAY wide at a random place (from difficulty 2), and a
    player that walks along it and turns round d + 1 times, through the doorway and back
    out of it, pausing at each turn."""
    width, door = COMPANION_CORRIDOR[d - 1], COMPANION_DOORWAY[d - 1]
    y = float(rng.uniform(12.0, 28.0))  # the corridor's middle
    lane = float(rng.uniform(-0.3, 0.3)) * (d == 1)  # the player's line, off the middle
    raw = _base("companion", (4.5, y + lane), (7.5, y + lane), 0.0)
    raw["scenario"]["mode"] = "follow"
    half = width / 2.0
    for side in (-1.0, 1.0):
        raw["walls"].append(_box((20.0, y + side * (half + 0.5)), (34.0, 1.0)))
    door_x = float(rng.uniform(15.0, 25.0))
    if door is not None:
        jut = half - door / 2.0  # each side of the doorway juts this far in
        for side in (-1.0, 1.0):
            raw["walls"].append(_box((door_x, y + side * (half - jut / 2.0)), (0.6, jut)))
    # Turns alternate beyond and short of the doorway, at least 3 units from it.
    turns, far_side = [], True
    for _ in range(d + 1):
        x = rng.uniform(door_x + 3.0, 34.0) if far_side else rng.uniform(7.0, door_x - 3.0)
        turns.append([float(x), y + lane])
        far_side = not far_side
    speed = 1.5 + 0.5 * d  # units/s
    pause = float(rng.uniform(0.0, 1.5))  # s at each turn
    walk = sum(math.dist(a, b) for a, b in zip([(7.5, y + lane), *turns], turns, strict=False))
    raw["player"].update(path=turns, speed=speed, pause=pause)
    raw["scenario"]["time_limit"] = round(walk / speed + pause * len(turns) + 4.0, 1)
    raw["follower"]["follow_distance"] = 2.0
    return raw


FAMILIES: dict[str, Callable[[np.random.Generator, int], Raw]] = {
    "clutter": clutter,
    "rooms": rooms,
    "maze": maze,
    "traps": traps,
    "sweepers": sweepers,
    "gates": gates,
    "crowds": crowds,
    "chase": chase,
    "companion": companion,
}


# ----------------------------------------------------------------------------- checks


def reachable(scenario: Scenario, extra_walls: tuple[Any, ...] = ()) -> bool:
    """The player's final position is reachable from every follower's start with its
    radius plus SOLVE_MARGIN of room, past the static walls (and `extra_walls`): no
    route may hinge on a gap a grid planner or a solver's slop could close."""
    static = replace(scenario, obstacles=(), walls=scenario.walls + extra_walls)
    goal = scenario.player.path[-1] if scenario.player.path else scenario.player.position
    for f in scenario.followers:
        nav = NavigationField(static.level, clearance=f.radius + SOLVE_MARGIN, cell=SOLVE_CELL)
        start = nav.cell_of(f.position)
        if not nav.free[start] or not nav.free[nav.cell_of(goal)]:
            return False
        nav.to(goal)
        if not np.isfinite(nav.dist[start]):
            return False
    return True


def gate_pinch_points(scenario: Scenario) -> list[str]:
    """Pinch points of a `gates` world (sim.pinch, exact). A gate must touch its door
    frame to close the door, so the wall pieces that frame the door at the end of its
    path are exempt; every other gap (other walls, the boundary, other sweeps) obeys the
    rule. A disc pushed into a door frame squeezes a follower out sideways: the frame's
    ends and the disc meet at points, never between parallel faces that could pin it.
    The margin is widened by the exact check's sampling slack, so a wall or the boundary
    must clear the follower's diameter plus PINCH_MARGIN itself."""
    need = 2.0 * max(f.radius for f in scenario.followers) + PINCH_MARGIN
    doors = [ob.shape.footprint(ob.path[-1]) for ob in scenario.obstacles]

    def own_frame(i: int, piece: Piece) -> bool:
        return piece_distance(piece, doors[i]) < 0.5 * need

    return pinch_points(scenario, margin=PINCH_MARGIN + SAMPLE, exempt=own_frame)


@dataclass(frozen=True)
class Generated:
    raw: Raw  # the scenario file's tables
    scenario: Scenario
    tries: int  # draws thrown away before this one


def family_problems(family: object, difficulty: object) -> dict[str, str]:
    """What keeps `family` and `difficulty` from naming a world generator: the reason
    for each bad one, keyed "family" or "difficulty" (empty when both are good). The
    reasons name no argument: each caller says the argument as its user wrote it."""
    problems = {}
    if not isinstance(family, str) or family not in FAMILIES:
        problems["family"] = f"not a level family (valid: {', '.join(FAMILIES)})"
    if (
        isinstance(difficulty, bool)
        or not isinstance(difficulty, numbers.Integral)
        or int(difficulty) not in DIFFICULTIES
    ):
        problems["difficulty"] = "must be 1, 2 or 3"
    return problems


def check_family(
    family: object,
    difficulty: object,
    source: str = "pathfollow",
    names: tuple[str, str] = ("family", "difficulty"),
) -> None:
    """InputError unless `family` and `difficulty` name a world generator: one problem
    per bad argument, `SOURCE: NAME VALUE: reason`. `source` is where the arguments
    came from (a bench's `gen:FAMILY:D` spec; "pathfollow" for flags) and `names` are
    the two arguments as that source spells them (`--difficulty` for the CLI)."""
    values = {"family": family, "difficulty": difficulty}
    spelt = dict(zip(("family", "difficulty"), names, strict=True))
    problems = family_problems(family, difficulty)
    if problems:
        raise InputError(
            [Problem(source, f"{spelt[arg]} {values[arg]}", why) for arg, why in problems.items()]
        )


def generate(family: str, seed: int, difficulty: int = 2) -> Generated:
    """World `seed` of `family` at `difficulty`: the first draw that is legal, solvable
    and pinch-free. Bad arguments are the user's mistake; a family that cannot produce
    a world in MAX_TRIES draws is a bug (RuntimeError)."""
    check_family(family, difficulty)
    index = list(FAMILIES).index(family)
    rng = np.random.default_rng([seed, index, difficulty])
    for attempt in range(MAX_TRIES):
        raw = FAMILIES[family](rng, difficulty)
        raw["scenario"]["name"] = f"{family}-d{difficulty}"  # one name for the family's worlds
        raw["scenario"]["seed"] = seed
        raw = {k: v for k, v in raw.items() if v != []}
        try:
            scenario = parse_scenario(raw, f"{family} seed {seed}")
        except ScenarioError:
            continue
        if not reachable(scenario):
            continue
        if family == "gates":
            shut = tuple(
                PolylineWall((ob.path[-1], ob.path[-1]), 2.0 * ob.shape.bounding_radius)
                for ob in scenario.obstacles
            )
            if not reachable(scenario, shut) or gate_pinch_points(scenario):
                continue
        elif pinch_points(scenario, exact=False):
            continue
        return Generated(raw, scenario, attempt)
    raise RuntimeError(f"{family}: no legal world in {MAX_TRIES} draws (seed {seed})")
