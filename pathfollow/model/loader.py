"""Scenario files: raw TOML -> validated, immutable `Scenario` (docs/format.md).

The loader reports all the problems it finds, not only the first, each as
`FILE: KEY: reason` (`complex.toml: walls[3].box.size: expected 2 positive numbers, got
[4.0]`). Format v1.1 (squads) adds `[[followers]]`, an alternative to `[follower]` with
an optional formation `offset`; v1.2 adds `[expect]`, what a regression test of the
scenario checks (pathfollow.testing); v1.5 adds `[[doors]]`, walls shut during given
intervals, each written as a wall plus its `shut` intervals.

Every key's type, default and limits are declared on the dataclass field it fills and
read through the tables of `model/schema.py`. What is left here is what no one key
decides: the top-level tables, shape keys (exactly one of them), the rules between keys
(a loop needs a path, a time to reach needs `reached`), the follower and controller
names of `model/legality.py`, and judging the world rules on whatever is valid.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from typing import Any

from pathfollow.base.errors import InputError as InputError
from pathfollow.base.errors import Problem as Problem
from pathfollow.base.errors import ScenarioError as ScenarioError
from pathfollow.base.geometry import (
    Vec,
    is_convex,
)
from pathfollow.model.crowds import spawn
from pathfollow.model.legality import (
    Parts,
    check_controller,
    check_parts,
    check_substeps,
    check_world_geometry,
)
from pathfollow.model.reader import Reader
from pathfollow.model.schema import (
    CIRCLE,
    CROWD_REGION,
    CROWDS,
    DOORS,
    EXPECT,
    FLOCK,
    FOLLOWER,
    FOLLOWERS,
    OBSTACLE_BOX,
    OBSTACLES,
    PLAYER,
    POTENTIAL,
    SCENARIO,
    TOP,
    TOP_REQUIRED,
    VARY,
    WALL_BOX,
    WALLS,
    Table,
    Values,
    read_keys,
)
from pathfollow.model.types import (
    MAX_STEPS,
    BoxShape,
    BoxWall,
    CircleShape,
    Crowd,
    CrowdRegion,
    Door,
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

# A follower whose follow distance or controller is refused is still judged by the
# world rules (without them); any other refused value leaves it out of them.
_JUDGED_WITHOUT = frozenset({"follow_distance", "controller"})


def _one_shape(r: Reader, table: dict[str, Any], key: str, spec: Table) -> str | None:
    shapes = [k.name for k in spec.keys if k.shape]
    present = [s for s in shapes if s in table]
    if len(present) != 1:
        found = ", ".join(present) if present else "none"
        r.fail(key, f"expected exactly one shape key of {', '.join(shapes)}; found {found}")
        return None
    return present[0]


def _whole(r: Reader, raw: Any, key: str, spec: Table, cls: type[T]) -> T | None:
    """A table read only when it has every required key (a problem is reported else)."""
    table = r.table(raw, key, spec.names(), spec.required())
    if table is None or any(name not in table for name in spec.required()):
        return None
    read = read_keys(r, table, spec.values(), key)
    return cls(**read.values) if read.ok else None


def _read_array(
    r: Reader, top: dict[str, Any], name: str, read: Callable[[Reader, Any, str], T]
) -> list[T]:
    """The array of tables `name` ([[name]]), each read by `read` at `name[i]`; empty,
    with the problem noted, when it is not an array."""
    raw = top.get(name, [])
    if not isinstance(raw, list):
        r.fail(name, f"expected an array of tables ([[{name}]])")
        return []
    return [read(r, item, f"{name}[{i}]") for i, item in enumerate(raw)]


def _read_wall(r: Reader, raw: Any, key: str) -> Wall | None:
    table = r.table(raw, key, WALLS.names())
    if table is None:
        return None
    return _wall_shape(r, table, key)


def _wall_shape(r: Reader, table: dict[str, Any], key: str) -> Wall | None:
    """The wall a table's shape keys give (a `[[walls]]` or a `[[doors]]` element)."""
    shape = _one_shape(r, table, key, WALLS)
    if shape is None:
        return None
    if shape != "polyline" and "thickness" in table:
        r.fail(f"{key}.thickness", f"only a polyline wall has a thickness, not a {shape}")
        return None
    if shape == "polyline":
        read = read_keys(r, table, (WALLS.key("polyline"), WALLS.key("thickness")), key)
        return PolylineWall(**read.values) if read.ok else None
    if shape == "box":
        return _whole(r, table["box"], f"{key}.box", WALL_BOX, BoxWall)
    read = read_keys(r, table, (WALLS.key("polygon"),), key)
    if not read.ok:
        return None
    wall = PolygonWall(**read.values)
    if not is_convex(wall.points):
        r.fail(f"{key}.polygon", "polygon must be convex, simple and of non-zero area")
        return None
    return wall


def _read_door(r: Reader, raw: Any, key: str) -> Door | None:
    """A `[[doors]]` element: a wall's shape keys and the intervals it is shut in."""
    table = r.table(raw, key, DOORS.names(), DOORS.required())
    if table is None:
        return None
    wall = _wall_shape(r, table, key)
    read = read_keys(r, table, (DOORS.key("shut"),), key)
    if wall is None or not read.ok:
        return None
    return Door(wall, **read.values)


_OBSTACLE_SHAPES: dict[str, tuple[Table, type[BoxShape] | type[CircleShape]]] = {
    "box": (OBSTACLE_BOX, BoxShape),
    "circle": (CIRCLE, CircleShape),
}


def _read_obstacle(r: Reader, raw: Any, key: str) -> Obstacle | None:
    table = r.table(raw, key, OBSTACLES.names(), OBSTACLES.required())
    if table is None:
        return None
    kind = _one_shape(r, table, key, OBSTACLES)
    shape: BoxShape | CircleShape | None = None
    if kind is not None:
        spec, cls = _OBSTACLE_SHAPES[kind]
        shape = _whole(r, table[kind], f"{key}.{kind}", spec, cls)
    read = read_keys(r, table, OBSTACLES.values(), key)
    if shape is None or not read.ok:
        return None
    obstacle = Obstacle(shape, **read.values)
    if path_length(obstacle.path, obstacle.loop) <= 0.0:
        r.fail(f"{key}.path", "path has zero length; an obstacle that stands still is a wall")
        return None
    return obstacle


def path_length(points: Sequence[Vec], loop: bool) -> float:
    """Units along `points`, with the closing leg back to the first when `loop`."""
    pts = [*points, points[0]] if loop else list(points)
    return sum(math.dist(a, b) for a, b in itertools.pairwise(pts))


def _read_params(r: Reader, raw: Any, key: str, spec: Table, cls: type[T]) -> T | None:
    """A table of optional parameters (`[flock]`, `[potential]`, `[vary]`)."""
    table = r.table(raw, key, spec.names())
    if table is None:
        return None
    read = read_keys(r, table, spec.values(), key)
    return cls(**read.values) if read.ok else None


def _read_follower(r: Reader, raw: Any, key: str, with_offset: bool) -> Follower | None:
    allowed = FOLLOWERS.names() if with_offset else FOLLOWER.names()
    fo = r.table(raw, key, allowed, FOLLOWERS.required())
    if fo is None or any(name not in fo for name in FOLLOWERS.required()):
        return None
    read = read_keys(r, fo, FOLLOWERS.values(), key)
    controller = read.values["controller"]
    if controller is not None:
        check_controller(r, controller, f"{key}.controller")
    if read.refused - _JUDGED_WITHOUT:
        return None
    return Follower(**read.values)


def _read_expect(r: Reader, raw: Any) -> Expect | None:
    ex = r.table(raw, "expect", EXPECT.names())
    if ex is None:
        return None

    def names_known(values: dict[str, Any]) -> None:
        for i, name in enumerate(values["controllers"] or ()):
            check_controller(r, name, f"expect.controllers[{i}]")

    def time_needs_reach(values: dict[str, Any]) -> None:
        if values["max_time"] is not None and values["reached"] is False:
            r.fail("expect.max_time", "a time to reach needs reached = true")

    after = {"controllers": names_known, "max_time": time_needs_reach}
    read = read_keys(r, ex, EXPECT.values(), "expect", after)
    return Expect(**read.values) if read.ok else None


def _read_table(r: Reader, top: dict[str, Any], spec: Table) -> dict[str, Any]:
    """A required top-level table (`[scenario]`, `[player]`); {} when it is missing or
    not a table (reported), so its keys read as missing."""
    if spec.path not in top:
        return {}
    return r.table(top[spec.path], spec.path, spec.names(), spec.required()) or {}


def parse_scenario(raw: Any, source: str = "<memory>") -> Scenario:
    """Validate a raw TOML document (as from `tomllib`) and build the `Scenario`."""
    r = Reader(source)
    top = r.table(raw, "", TOP, TOP_REQUIRED)
    has_crowds = top is not None and "crowds" in top
    both = top is not None and "follower" in top and "followers" in top
    one_follower_table = (
        top is not None and not both and ("follower" in top or "followers" in top or has_crowds)
    )
    if top is not None and not one_follower_table:
        r.fail(
            "follower",
            "give [follower] or [[followers]], not both"
            if both
            else "required key is missing (or give [[followers]] or [[crowds]])",
        )
    if top is None:
        raise ScenarioError(r.problems)

    # A missing table was reported above; reading goes on without it, so every other
    # problem of the file is reported too.
    meta = read_keys(r, _read_table(r, top, SCENARIO), SCENARIO.values(), "scenario").values
    dt, time_limit = meta["dt"], meta["time_limit"]
    if dt is not None and time_limit is not None and time_limit / dt > MAX_STEPS:
        r.fail("scenario.time_limit", f"time_limit / dt exceeds {MAX_STEPS:g} steps")

    def loop_needs_path(values: dict[str, Any]) -> None:
        if values["loop"] and values["path"] == ():
            r.fail("player.loop", "loop = true needs a path")

    pl = _read_table(r, top, PLAYER)
    player: Values = read_keys(r, pl, PLAYER.values(), "player", {"loop": loop_needs_path})

    squad: list[Follower | None] = []
    if not one_follower_table:
        pass  # reported above
    elif "follower" in top:
        squad.append(_read_follower(r, top["follower"], "follower", with_offset=False))
    elif "followers" not in top:
        pass  # crowds only
    elif not isinstance(top["followers"], list) or not top["followers"]:
        r.fail("followers", "expected a non-empty array of tables ([[followers]])")
    else:
        squad = [
            _read_follower(r, f, f"followers[{i}]", with_offset=True)
            for i, f in enumerate(top["followers"])
        ]
    crowds: list[Crowd | None] = _read_array(r, top, "crowds", _read_crowd) if has_crowds else []

    flock = _read_params(r, top.get("flock", {}), "flock", FLOCK, FlockParams)
    potential = _read_params(r, top.get("potential", {}), "potential", POTENTIAL, PotentialParams)
    if flock is not None and flock.speed > flock.max_speed:
        r.fail("flock.speed", "the cruise speed must not exceed flock.max_speed")
    if potential is not None and potential.range > potential.radius:
        r.fail("potential.range", "the ring width must not exceed the field radius")

    walls: list[Wall | None] = _read_array(r, top, "walls", _read_wall)
    doors: list[Door | None] = _read_array(r, top, "doors", _read_door)
    obstacles: list[Obstacle | None] = _read_array(r, top, "obstacles", _read_obstacle)

    expect = _read_expect(r, top["expect"]) if "expect" in top else None
    vary = _read_params(r, top["vary"], "vary", VARY, Vary) if "vary" in top else None

    single = one_follower_table and "follower" in top
    keys = ["follower"] if single else [f"followers[{i}]" for i in range(len(squad))]
    if not r.problems and crowds:
        members = _crowd_members(r, meta, player.values, squad, crowds, walls, doors, obstacles)
        squad += [f for _, f in members]
        keys += [key for key, _ in members]
    if r.problems:
        # judge the world rules on whatever is valid, so they are reported in the same pass
        check_parts(
            r,
            Parts(
                meta["size"],
                Player(**player.values) if player.ok else None,
                [(key, f) for key, f in zip(keys, squad, strict=True) if f is not None],
                [(i, w) for i, w in enumerate(walls) if w is not None],
                [(i, o) for i, o in enumerate(obstacles) if o is not None],
                [(i, d) for i, d in enumerate(doors) if d is not None],
            ),
        )
        raise ScenarioError(r.problems)
    assert flock is not None and potential is not None and squad and None not in squad
    scenario = Scenario(
        **meta,
        player=Player(**player.values),
        followers=tuple(f for f in squad if f is not None),
        flock=flock,
        potential=potential,
        walls=tuple(w for w in walls if w is not None),
        obstacles=tuple(o for o in obstacles if o is not None),
        doors=tuple(d for d in doors if d is not None),
        source=source,
        expect=expect,
        vary=vary,
        crowds=tuple(c for c in crowds if c is not None),
    )
    check_world_geometry(r, scenario, keys)
    check_substeps(r, scenario, keys)
    if r.problems:
        raise ScenarioError(r.problems)
    return scenario


def _read_crowd(r: Reader, raw: Any, key: str) -> Crowd | None:
    """A `[[crowds]]` table: its keys, and a region that is a box or a disc."""
    table = r.table(raw, key, CROWDS.names(), CROWDS.required())
    if table is None:
        return None
    read = read_keys(r, table, CROWDS.values(), key)
    if read.values["controller"] is not None:
        check_controller(r, read.values["controller"], f"{key}.controller")
    region = None
    if "region" not in table:
        r.fail(f"{key}.region", "required key is missing")
    else:
        region = _whole(r, table["region"], f"{key}.region", CROWD_REGION, CrowdRegion)
        if region is not None and (region.size is None) == (region.radius is None):
            r.fail(f"{key}.region", "give `size` (a box) or `radius` (a disc): exactly one")
            region = None
    if not read.ok or region is None:
        return None
    return Crowd(region=region, **read.values)


def _crowd_members(
    r: Reader,
    meta: dict[str, Any],
    player: dict[str, Any],
    squad: list[Follower | None],
    crowds: list[Crowd | None],
    walls: list[Wall | None],
    doors: list[Door | None],
    obstacles: list[Obstacle | None],
) -> list[tuple[str, Follower]]:
    """Each crowd's members (model/crowds.py), keyed by their crowd, after the other
    followers; a crowd whose members do not all fit is refused."""
    pieces = [piece for w in walls if w is not None for piece in w.pieces()]
    pieces += [p for d in doors if d is not None and d.shut_at(0.0) for p in d.pieces()]
    pieces += [ob.shape.footprint(ob.start) for ob in obstacles if ob is not None]
    taken = [(*player["position"], player["radius"])]
    taken += [(*f.position, f.radius) for f in squad if f is not None]
    members: list[tuple[str, Follower]] = []
    for k, crowd in enumerate(crowds):
        if crowd is None:
            continue
        key = f"crowds[{k}]"
        starts = spawn(crowd, k, meta["seed"], meta["size"], pieces, taken)
        if len(starts) < crowd.count:
            r.fail(
                f"{key}.count",
                f"{crowd.count} followers of radius {crowd.radius:g} do not fit on the free "
                f"ground of the region (room for {len(starts)} found)",
            )
            continue
        members += [(key, crowd.member(p)) for p in starts]
        taken += [(*p, crowd.radius) for p in starts]
    return members


def follower_keys(raw: dict[str, Any]) -> list[str]:
    """The key of each follower of a file's tables: `follower`, or `followers[i]`, then
    `crowds[k]` once for each member of crowd k (a loaded file's tables)."""
    if "follower" in raw:
        keys = ["follower"]
    else:
        followers = raw.get("followers")
        keys = [
            f"followers[{i}]" for i in range(len(followers) if isinstance(followers, list) else 0)
        ]
    for k, crowd in enumerate(raw.get("crowds") or ()):
        keys += [f"crowds[{k}]"] * int(crowd["count"])
    return keys
