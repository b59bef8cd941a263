"""Scenario files: raw TOML -> validated, immutable `Scenario` (docs/format.md).

The loader reports all the problems it finds, not only the first, each as
`FILE: KEY: reason` (`complex.toml: walls[3].box.size: expected 2 positive numbers, got
[4.0]`). Format v1.1 (squads) adds `[[followers]]`, an alternative to `[follower]` with
an optional formation `offset`; v1.2 adds `[expect]`, what a regression test of the
scenario checks (pathfollow.testing).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

from pathfollow.base.errors import InputError as InputError
from pathfollow.base.errors import Problem as Problem
from pathfollow.base.errors import ScenarioError as ScenarioError
from pathfollow.base.geometry import (
    Vec,
    is_convex,
)
from pathfollow.model.legality import (
    Parts,
    check_controller,
    check_parts,
    check_substeps,
    check_world_geometry,
)
from pathfollow.model.reader import Reader, show
from pathfollow.model.types import (
    DEFAULT_DT,
    MAX_BOIDS,
    MAX_DT,
    MAX_STEPS,
    MAX_WORLD_SIZE,
    BoxShape,
    BoxWall,
    CircleShape,
    Expect,
    FlockParams,
    Follower,
    Obstacle,
    Player,
    PolygonWall,
    PolylineWall,
    PotentialParams,
    Scenario,
    T,
    Vary,
    Wall,
)

# ----------------------------------------------------------------------------- sections

_TOP = {
    "scenario",
    "player",
    "follower",
    "followers",
    "flock",
    "potential",
    "walls",
    "obstacles",
    "expect",
    "vary",
}
_EXPECT_KEYS = set(Expect.__dataclass_fields__)
_SCENARIO_KEYS = {"name", "description", "size", "dt", "time_limit", "seed", "mode"}
MODES = ("reach", "follow")  # [scenario] mode (v1.4)
_PLAYER_KEYS = {"position", "radius", "speed", "path", "loop", "delay", "pause"}
_FOLLOWER_KEYS = {
    "position",
    "radius",
    "max_speed",
    "reach_distance",
    "follow_distance",
    "controller",
}
_FLOCK_KEYS = set(FlockParams.__dataclass_fields__)
_POTENTIAL_KEYS = set(PotentialParams.__dataclass_fields__)
_POSITIVE_PARAMS = {
    "k_attract",
    "radius",
    "range",
    "max_speed",
    "swarm_radius",
    "neighbour_radius",
    "separation_radius",
    "spawn_radius",
    "avoid_range",
    "max_force",
}
ANCHORS = ("follower", "player", "spawn")
_WALL_SHAPES = ("polyline", "box", "polygon")
_OBSTACLE_SHAPES = ("box", "circle")


def _one_shape(r: Reader, table: dict[str, Any], key: str, shapes: Sequence[str]) -> str | None:
    present = [s for s in shapes if s in table]
    if len(present) != 1:
        found = ", ".join(present) if present else "none"
        r.fail(key, f"expected exactly one shape key of {', '.join(shapes)}; found {found}")
        return None
    return present[0]


def _read_wall(r: Reader, raw: Any, key: str) -> Wall | None:
    table = r.table(raw, key, (*_WALL_SHAPES, "thickness"))
    if table is None:
        return None
    shape = _one_shape(r, table, key, _WALL_SHAPES)
    if shape is None:
        return None
    if shape != "polyline" and "thickness" in table:
        r.fail(f"{key}.thickness", f"only a polyline wall has a thickness, not a {shape}")
        return None
    if shape == "polyline":
        pts = r.points(table["polyline"], f"{key}.polyline", 2)
        thickness = r.number(table, "thickness", key, 1.0, low=0.0, low_open=True)
        if pts is None or thickness is None:
            return None
        return PolylineWall(pts, thickness)
    if shape == "box":
        box = r.table(table["box"], f"{key}.box", ("center", "size", "angle"), ("center", "size"))
        if box is None or "center" not in box or "size" not in box:
            return None
        center = r.pair(box["center"], f"{key}.box.center")
        size = r.pair(box["size"], f"{key}.box.size", positive=True)
        angle = r.number(box, "angle", f"{key}.box", 0.0)
        if center is None or size is None or angle is None:
            return None
        return BoxWall(center, size, math.radians(angle))
    pts = r.points(table["polygon"], f"{key}.polygon", 3)
    if pts is None:
        return None
    if not is_convex(pts):
        r.fail(f"{key}.polygon", "polygon must be convex, simple and of non-zero area")
        return None
    return PolygonWall(pts)


def _read_obstacle(r: Reader, raw: Any, key: str) -> Obstacle | None:
    allowed = (*_OBSTACLE_SHAPES, "path", "speed", "loop", "start_offset")
    table = r.table(raw, key, allowed, ("path", "speed"))
    if table is None:
        return None
    kind = _one_shape(r, table, key, _OBSTACLE_SHAPES)
    shape: BoxShape | CircleShape | None = None
    if kind == "box":
        box = r.table(table["box"], f"{key}.box", ("size", "angle"), ("size",))
        if box is not None and "size" in box:
            size = r.pair(box["size"], f"{key}.box.size", positive=True)
            angle = r.number(box, "angle", f"{key}.box", 0.0)
            if size is not None and angle is not None:
                shape = BoxShape(size, math.radians(angle))
    elif kind == "circle":
        circle = r.table(table["circle"], f"{key}.circle", ("radius",), ("radius",))
        if circle is not None and "radius" in circle:
            radius = r.number(circle, "radius", f"{key}.circle", low=0.0, low_open=True)
            if radius is not None:
                shape = CircleShape(radius)
    path = r.points(table["path"], f"{key}.path", 2) if "path" in table else None
    speed = r.number(table, "speed", key, low=0.0, low_open=True) if "speed" in table else None
    loop = r.boolean(table, "loop", key, False)
    start_offset = r.number(table, "start_offset", key, 0.0, low=0.0)
    if shape is None or path is None or speed is None or loop is None or start_offset is None:
        return None
    if path_length(path, loop) <= 0.0:
        r.fail(f"{key}.path", "path has zero length; an obstacle that stands still is a wall")
        return None
    return Obstacle(shape, path, speed, loop, start_offset)


def path_length(points: Sequence[Vec], loop: bool) -> float:
    pts = [*points, points[0]] if loop else list(points)
    return sum(math.dist(a, b) for a, b in itertools.pairwise(pts))


def _read_params(r: Reader, raw: Any, key: str, cls: type[T], allowed: set[str]) -> T | None:
    """Read a table of optional parameters whose defaults live on dataclass `cls`."""
    default = cls()
    table = r.table(raw, key, allowed)
    if table is None:
        return None
    values: dict[str, Any] = {}
    ok = True
    for name in cls.__dataclass_fields__:  # type: ignore[attr-defined]
        current = getattr(default, name)
        if name == "count":
            v: Any = r.integer(table, name, key, current, low=0, high=MAX_BOIDS)
        elif name == "max_neighbours":
            v = r.integer(table, name, key, current, low=1, high=MAX_BOIDS)
        elif name == "anchor":
            v = r.string(table, name, key, current)
            if v is not None and v not in ANCHORS:
                r.fail(f"{key}.anchor", f"expected one of {', '.join(ANCHORS)}, got {v!r}")
                v = None
        elif name == "bounds":
            v = r.pair(table[name], f"{key}.{name}", positive=True) if name in table else current
        elif name in _POSITIVE_PARAMS:
            v = r.number(table, name, key, current, low=0.0, low_open=True)
        else:
            v = r.number(table, name, key, current, low=0.0)
        ok = ok and v is not None
        values[name] = v
    return cls(**values) if ok else None


def _read_follower(r: Reader, raw: Any, key: str, with_offset: bool) -> Follower | None:
    allowed = _FOLLOWER_KEYS | ({"offset"} if with_offset else set())
    fo = r.table(raw, key, allowed, ("position",))
    if fo is None or "position" not in fo:
        return None
    position = r.pair(fo["position"], f"{key}.position")
    radius = r.number(fo, "radius", key, 0.5, low=0.0, low_open=True)
    speed = r.number(fo, "max_speed", key, 5.0, low=0.0, low_open=True)
    reach = r.number(fo, "reach_distance", key, 1.5, low=0.0, low_open=True)
    follow = r.number(fo, "follow_distance", key, None, low=0.0, low_open=True)
    controller = r.string(fo, "controller", key, None)
    offset = r.pair(fo["offset"], f"{key}.offset") if "offset" in fo else None
    if controller is not None:
        check_controller(r, controller, f"{key}.controller")
    if None in (position, radius, speed, reach) or ("offset" in fo and offset is None):
        return None
    return Follower(position, radius, speed, reach, controller, offset, follow)  # type: ignore[arg-type]


_VARY_KEYS = set(Vary.__dataclass_fields__)


def _factor_range(r: Reader, table: dict[str, Any], name: str, low_open: bool) -> Vec | None:
    """A [low, high] range of non-negative numbers (a factor range must be positive)."""
    key = f"vary.{name}"
    value = table.get(name)
    pair = r.pair(value, key) if name in table else getattr(Vary(), name)
    if pair is None:
        return None
    lo, hi = pair
    if lo > hi or lo < 0.0 or (low_open and lo <= 0.0):
        bound = "> 0" if low_open else ">= 0"
        r.fail(key, f"expected [low, high] with {bound} <= low <= high, got {show(value)}")
        return None
    return (lo, hi)


def _read_vary(r: Reader, raw: Any) -> Vary | None:
    """Format v1.3 [vary]: what each episode draws from its seed (model/vary.py)."""
    table = r.table(raw, "vary", _VARY_KEYS)
    if table is None:
        return None
    follower_start = r.number(table, "follower_start", "vary", 0.0, low=0.0)
    player_start = r.number(table, "player_start", "vary", 0.0, low=0.0)
    phase = r.boolean(table, "obstacle_phase", "vary", False)
    speed = _factor_range(r, table, "obstacle_speed", low_open=True)
    delay = _factor_range(r, table, "player_delay", low_open=False)
    values = (follower_start, player_start, phase, speed, delay)
    if any(v is None for v in values):
        return None
    return Vary(follower_start, player_start, bool(phase), speed, delay)  # type: ignore[arg-type]


def _read_expect(r: Reader, raw: Any) -> Expect | None:
    ex = r.table(raw, "expect", _EXPECT_KEYS)
    if ex is None:
        return None
    ok = True
    controllers: tuple[str, ...] = ()
    if "controllers" in ex:
        names = ex["controllers"]
        if (
            not isinstance(names, list)
            or not names
            or not all(isinstance(n, str) for n in names)
            or len(set(names)) != len(names)
        ):
            r.fail("expect.controllers", f"expected distinct controller names, got {show(names)}")
            ok = False
        else:
            for i, name in enumerate(names):
                check_controller(r, name, f"expect.controllers[{i}]")
            controllers = tuple(names)
    seeds: tuple[int, ...] = ()
    if "seeds" in ex:
        values = ex["seeds"]
        if (
            not isinstance(values, list)
            or not values
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in values)
            or not all(0 <= v < 2**63 for v in values)
            or len(set(values)) != len(values)
        ):
            r.fail("expect.seeds", f"expected distinct integers >= 0, got {show(values)}")
            ok = False
        else:
            seeds = tuple(values)
    reached = r.boolean(ex, "reached", "expect", True)
    max_time = r.number(ex, "max_time", "expect", None, low=0.0, low_open=True)
    if max_time is not None and reached is False:
        r.fail("expect.max_time", "a time to reach needs reached = true")
        ok = False
    max_penetration = r.number(ex, "max_penetration", "expect", 0.1, low=0.0)
    no_tunnelling = r.boolean(ex, "no_tunnelling", "expect", True)
    in_range = r.number(ex, "min_follow_in_range", "expect", None, low=0.0, high=1.0)
    reversals = r.number(ex, "max_heading_reversals_per_min", "expect", None, low=0.0)
    if not ok or None in (reached, max_penetration, no_tunnelling):
        return None
    return Expect(
        controllers,
        seeds,
        bool(reached),
        max_time,
        float(max_penetration),  # type: ignore[arg-type]
        bool(no_tunnelling),
        in_range,
        reversals,
    )


def parse_scenario(raw: Any, source: str = "<memory>") -> Scenario:
    """Validate a raw TOML document (as from `tomllib`) and build the `Scenario`."""
    r = Reader(source)
    top = r.table(raw, "", _TOP, ("scenario", "player"))
    one_follower_table = top is not None and ("follower" in top) != ("followers" in top)
    if top is not None and not one_follower_table:
        both = "follower" in top
        r.fail(
            "follower",
            "give [follower] or [[followers]], not both"
            if both
            else "required key is missing (or give [[followers]])",
        )
    if top is None:
        raise ScenarioError(r.problems)

    # A missing table was reported above; reading goes on without it, so every other
    # problem of the file is reported too.
    meta = (
        r.table(top["scenario"], "scenario", _SCENARIO_KEYS, ("name", "size")) or {}
        if "scenario" in top
        else {}
    )
    name = r.string(meta, "name", "scenario", None)
    description = r.string(meta, "description", "scenario", "")
    size = r.pair(meta["size"], "scenario.size", positive=True) if "size" in meta else None
    if size is not None and max(size) > MAX_WORLD_SIZE:
        r.fail("scenario.size", f"expected sides <= {MAX_WORLD_SIZE:g}, got {list(size)}")
        size = None
    dt = r.number(meta, "dt", "scenario", DEFAULT_DT, low=0.0, low_open=True, high=MAX_DT)
    time_limit = r.number(meta, "time_limit", "scenario", 60.0, low=0.0, low_open=True)
    seed = r.integer(meta, "seed", "scenario", 0, low=0, high=2**63 - 1)
    mode = r.string(meta, "mode", "scenario", "reach")
    if mode is not None and mode not in MODES:
        r.fail("scenario.mode", f"expected one of {', '.join(MODES)}, got {mode!r}")
    if dt is not None and time_limit is not None and time_limit / dt > MAX_STEPS:
        r.fail("scenario.time_limit", f"time_limit / dt exceeds {MAX_STEPS:g} steps")
        time_limit = None

    pl = (
        r.table(top["player"], "player", _PLAYER_KEYS, ("position",)) or {}
        if "player" in top
        else {}
    )
    p_pos = r.pair(pl["position"], "player.position") if "position" in pl else None
    p_radius = r.number(pl, "radius", "player", 0.5, low=0.0, low_open=True)
    p_speed = r.number(pl, "speed", "player", 3.0, low=0.0)
    p_path = r.points(pl["path"], "player.path", 2) if "path" in pl else ()
    p_loop = r.boolean(pl, "loop", "player", False)
    if p_loop and p_path == ():
        r.fail("player.loop", "loop = true needs a path")
    p_delay = r.number(pl, "delay", "player", 0.0, low=0.0)
    p_pause = r.number(pl, "pause", "player", 0.0, low=0.0)

    squad: list[Follower | None] = []
    if not one_follower_table:
        pass  # reported above
    elif "follower" in top:
        squad.append(_read_follower(r, top["follower"], "follower", with_offset=False))
    elif not isinstance(top["followers"], list) or not top["followers"]:
        r.fail("followers", "expected a non-empty array of tables ([[followers]])")
    else:
        squad = [
            _read_follower(r, f, f"followers[{i}]", with_offset=True)
            for i, f in enumerate(top["followers"])
        ]

    flock = _read_params(r, top.get("flock", {}), "flock", FlockParams, _FLOCK_KEYS)
    potential = _read_params(
        r, top.get("potential", {}), "potential", PotentialParams, _POTENTIAL_KEYS
    )
    if flock is not None and flock.speed > flock.max_speed:
        r.fail("flock.speed", "the cruise speed must not exceed flock.max_speed")
    if potential is not None and potential.range > potential.radius:
        r.fail("potential.range", "the ring width must not exceed the field radius")

    walls: list[Wall | None] = []
    raw_walls = top.get("walls", [])
    if not isinstance(raw_walls, list):
        r.fail("walls", "expected an array of tables ([[walls]])")
    else:
        walls = [_read_wall(r, w, f"walls[{i}]") for i, w in enumerate(raw_walls)]
    obstacles: list[Obstacle | None] = []
    raw_obs = top.get("obstacles", [])
    if not isinstance(raw_obs, list):
        r.fail("obstacles", "expected an array of tables ([[obstacles]])")
    else:
        obstacles = [_read_obstacle(r, o, f"obstacles[{i}]") for i, o in enumerate(raw_obs)]

    expect = _read_expect(r, top["expect"]) if "expect" in top else None
    vary = _read_vary(r, top["vary"]) if "vary" in top else None

    single = one_follower_table and "follower" in top
    keys = ["follower"] if single else [f"followers[{i}]" for i in range(len(squad))]
    if r.problems:
        # judge the world rules on whatever is valid, so they are reported in the same pass
        player_values = (p_pos, p_radius, p_speed, p_path, p_loop, p_delay, p_pause)
        player = Player(*player_values) if None not in player_values else None  # type: ignore[arg-type]
        check_parts(
            r,
            Parts(
                size,
                player,
                [(key, f) for key, f in zip(keys, squad, strict=True) if f is not None],
                [(i, w) for i, w in enumerate(walls) if w is not None],
                [(i, o) for i, o in enumerate(obstacles) if o is not None],
            ),
        )
        raise ScenarioError(r.problems)
    assert name is not None and size is not None and p_pos is not None
    assert None not in (dt, time_limit, seed, p_radius, p_speed, p_path, p_loop, p_delay, p_pause)
    assert None not in (flock, potential) and squad and None not in squad
    followers = tuple(f for f in squad if f is not None)
    scenario = Scenario(
        name=name,
        description=description or "",
        size=size,
        dt=float(dt),  # type: ignore[arg-type]
        time_limit=float(time_limit),  # type: ignore[arg-type]
        seed=int(seed),  # type: ignore[arg-type]
        player=Player(p_pos, p_radius, p_speed, p_path, bool(p_loop), p_delay, p_pause),  # type: ignore[arg-type]
        followers=followers,
        flock=flock,  # type: ignore[arg-type]
        potential=potential,  # type: ignore[arg-type]
        walls=tuple(w for w in walls if w is not None),
        obstacles=tuple(o for o in obstacles if o is not None),
        source=source,
        expect=expect,
        vary=vary,
        mode=mode if mode in MODES else "reach",
    )
    check_world_geometry(r, scenario, keys)
    check_substeps(r, scenario, keys)
    if r.problems:
        raise ScenarioError(r.problems)
    return scenario


def follower_keys(raw: dict[str, Any]) -> list[str]:
    """The key of each follower of a file's tables: `follower`, or `followers[i]`."""
    if "follower" in raw:
        return ["follower"]
    followers = raw.get("followers")
    return [f"followers[{i}]" for i in range(len(followers) if isinstance(followers, list) else 0)]
