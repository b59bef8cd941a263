"""The tables of the scenario file format, from the keys the dataclasses declare.

Each key is declared once, on the field of `model/types.py` it fills (`model/keys.py`):
kind and limits, default, unit and meaning. This module says which fields make up each
TOML table of a file, in the order the loader reads them, and reads a table's keys
(`read_keys`); the loader (`model/loader.py`) adds what is not one key's business (shape
keys, cross-key rules, the world rules of `model/legality.py`), and
`tools/docs_generate.py` writes docs/format.md's key tables from `TABLES`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import MISSING, dataclass
from typing import Any

from pathfollow.model.controller_names import CONTROLLERS, DEFAULT_CONTROLLER
from pathfollow.model.keys import SPEC, TABLE, Spec
from pathfollow.model.reader import Reader
from pathfollow.model.types import (
    BoxShape,
    BoxWall,
    CircleShape,
    Crowd,
    CrowdRegion,
    Door,
    Expect,
    FlockParams,
    Follower,
    Level,
    Obstacle,
    Player,
    PolygonWall,
    PolylineWall,
    PotentialParams,
    Scenario,
    Vary,
)


@dataclass(frozen=True)
class Key:
    """One key of a table of the file: its name there, the field it fills (`owner`'s
    `field`; "" for a shape table, which fills the whole `owner`) and its declaration."""

    name: str
    owner: type
    field: str
    spec: Spec
    default: Any  # MISSING: the file must give it (unless it is a shape key)
    shape: bool = False  # one of the table's shape keys, of which exactly one is given

    @property
    def required(self) -> bool:
        """The file must give this key: it has no default and is not a shape key."""
        return self.default is MISSING and not self.shape


@dataclass(frozen=True)
class Table:
    """One table of the file: its key path, and its keys in the order they are read."""

    path: str  # `scenario`, `followers[i]`, `walls[i].box`
    keys: tuple[Key, ...]

    def names(self) -> tuple[str, ...]:
        """Every key the table allows."""
        return tuple(k.name for k in self.keys)

    def required(self) -> tuple[str, ...]:
        """The keys the file must give, in order."""
        return tuple(k.name for k in self.keys if k.required)

    def key(self, name: str) -> Key:
        """The key of this name."""
        return next(k for k in self.keys if k.name == name)

    def values(self) -> tuple[Key, ...]:
        """The keys that hold a value (every key but the shape tables)."""
        return tuple(k for k in self.keys if k.spec.kind is not TABLE)


def fields_of(owner: type, *names: str) -> tuple[Key, ...]:
    """The keys `owner`'s fields declare: those named, in that order, or every field that
    is a key, in field order."""
    fields = {f.name: f for f in dataclasses.fields(owner)}
    chosen = names or tuple(n for n, f in fields.items() if SPEC in f.metadata)
    out = []
    for name in chosen:
        f = fields[name]
        declared: Spec = f.metadata[SPEC]
        out.append(Key(declared.name or name, owner, name, declared, f.default))
    return tuple(out)


def _shape(key: Key) -> Key:
    return dataclasses.replace(key, shape=True)


def _shape_table(name: str, owner: type, meaning: str) -> Key:
    return Key(name, owner, "", Spec(TABLE, "", meaning), MISSING, shape=True)


SCENARIO = Table(
    "scenario",
    fields_of(
        Scenario, "name", "description", "size", "dt", "time_limit", "seed", "mode", "formation"
    ),
)
PLAYER = Table("player", fields_of(Player))
FOLLOWER = Table(
    "follower",
    fields_of(
        Follower,
        "position",
        "radius",
        "max_speed",
        "reach_distance",
        "follow_distance",
        "follow_band",
        "leash",
        "catch_up_speed",
        "teleport_distance",
        "companion",
        "controller",
    ),
)
FOLLOWERS = Table("followers[i]", FOLLOWER.keys + fields_of(Follower, "offset"))
FLOCK = Table("flock", fields_of(FlockParams))
POTENTIAL = Table("potential", fields_of(PotentialParams))
WALLS = Table(
    "walls[i]",
    (
        _shape(*fields_of(PolylineWall, "points")),
        *fields_of(PolylineWall, "thickness"),
        _shape_table(
            "box", BoxWall, "a rotated rectangle, keys below; all four corners inside the world"
        ),
        _shape(*fields_of(PolygonWall)),
    ),
)
WALL_BOX = Table("walls[i].box", fields_of(BoxWall))
# A door is written as a wall (its shape keys, a box's keys those of `walls[i].box`)
# with the intervals it is shut in.
DOORS = Table(
    "doors[i]",
    (
        WALLS.key("polyline"),
        WALLS.key("thickness"),
        _shape_table(
            "box",
            BoxWall,
            "a rotated rectangle with the keys of a wall's `box` (`walls[i].box`); all four "
            "corners inside the world",
        ),
        WALLS.key("polygon"),
        *fields_of(Door, "shut"),
    ),
)
OBSTACLES = Table(
    "obstacles[i]",
    (
        _shape_table("box", BoxShape, "keys `size`, `angle`, below"),
        _shape_table("circle", CircleShape, "key `radius`, below"),
        *fields_of(Obstacle),
    ),
)
CROWDS = Table(
    "crowds[i]",
    (
        *fields_of(Crowd, "count"),
        _shape_table(
            "region",
            CrowdRegion,
            "where they start: `{{ center = [x, y], size = [w, h] }}` (a box, `angle` "
            "optional) or `{{ center = [x, y], radius = r }}` (a disc); keys below",
        ),
        *fields_of(
            Crowd,
            "controller",
            "radius",
            "max_speed",
            "reach_distance",
            "follow_distance",
            "companion",
        ),
    ),
)
CROWD_REGION = Table("crowds[i].region", fields_of(CrowdRegion))
OBSTACLE_BOX = Table("obstacles[i].box", fields_of(BoxShape))
CIRCLE = Table("obstacles[i].circle", fields_of(CircleShape))
VARY = Table("vary", fields_of(Vary))
EXPECT = Table("expect", fields_of(Expect))
TABLES = {
    t.path: t
    for t in (
        SCENARIO,
        PLAYER,
        FOLLOWER,
        FOLLOWERS,
        CROWDS,
        CROWD_REGION,
        FLOCK,
        POTENTIAL,
        WALLS,
        WALL_BOX,
        DOORS,
        OBSTACLES,
        OBSTACLE_BOX,
        CIRCLE,
        VARY,
        EXPECT,
    )
}

# The document's own keys: each a table, or an array of tables.
TOP = (
    "scenario",
    "player",
    "follower",
    "followers",
    "crowds",
    "flock",
    "potential",
    "walls",
    "doors",
    "obstacles",
    "expect",
    "vary",
)
TOP_REQUIRED = ("scenario", "player")  # and follower, or followers and/or crowds

# The fields of the format's dataclasses that no one key fills, and what fills them.
ELSEWHERE: dict[tuple[type, str], str] = {
    (Scenario, "player"): "the [player] table",
    (Scenario, "followers"): "the [follower] table or the [[followers]] array",
    (Scenario, "flock"): "the [flock] table",
    (Scenario, "potential"): "the [potential] table",
    (Scenario, "walls"): "the [[walls]] array",
    (Scenario, "doors"): "the [[doors]] array",
    (Scenario, "obstacles"): "the [[obstacles]] array",
    (Scenario, "expect"): "the [expect] table",
    (Scenario, "vary"): "the [vary] table",
    (Scenario, "source"): "no key: the name the file was given by",
    (Obstacle, "shape"): "the obstacle's `box` or `circle` table",
    (Crowd, "region"): "the crowd's `region` table",
    (Scenario, "crowds"): "the [[crowds]] array (its members are in `followers` too)",
    (Door, "wall"): "the door's shape keys, a wall's: `polyline` (and `thickness`), `box` or "
    "`polygon`",
    (Level, "size"): "no key: a level is a scenario's (`Scenario.level`), a game's or code's",
    (Level, "walls"): "no key: a level is a scenario's (`Scenario.level`), a game's or code's",
    (Level, "doors"): "no key: a level is a scenario's (`Scenario.level`), a game's or code's",
    (Level, "obstacles"): "no key: a level is a scenario's (`Scenario.level`), a game's or code's",
}


# ----------------------------------------------------------------------------- reading

Rule = Callable[[dict[str, Any]], None]  # a check on the values read so far


@dataclass(frozen=True)
class Values:
    """What a table's keys read to: each field's value (its default where the key is
    absent; None where it is refused or a required key is missing), and which fields
    those are."""

    values: dict[str, Any]
    refused: frozenset[str]

    @property
    def ok(self) -> bool:
        """Every key read to a value (its own or its default)."""
        return not self.refused


def read_keys(
    r: Reader,
    table: Mapping[str, Any],
    keys: Sequence[Key],
    where: str,
    after: Mapping[str, Rule] | None = None,
) -> Values:
    """Read `keys` of `table` (the file's table at `where`) in order, reporting each
    refused value on `r`; a missing required key is left to `Reader.table` to report.
    `after[name]` runs right after key `name` is read, on the values read so far."""
    values: dict[str, Any] = {}
    refused: set[str] = set()
    for key in keys:
        if key.name in table:
            value = key.spec.kind.read(r, table[key.name], f"{where}.{key.name}")
            if value is None:
                refused.add(key.field)
            elif key.spec.convert is not None:
                value = key.spec.convert(value)
        elif key.default is MISSING:
            value = None
            refused.add(key.field)
        else:
            value = key.default
        values[key.field] = value
        if after and key.name in after:
            after[key.name](values)
    return Values(values, frozenset(refused))


# ----------------------------------------------------------------------------- showing


def _controller_names() -> str:
    plain = [f"`{n}`" for n, entry in CONTROLLERS.items() if entry.extra is None]
    extra = [
        f"`{n}` when the optional `{entry.extra}` extra is installed"
        for n, entry in CONTROLLERS.items()
        if entry.extra is not None
    ]
    return ", ".join(plain) + (", and " + ", ".join(extra) if extra else "")


def shown(text: str) -> str:
    """A key's meaning or absent text with what it names in braces filled in:
    `{controller_names}` (every name a file may use) and `{default_controller}`."""
    return text.format(controller_names=_controller_names(), default_controller=DEFAULT_CONTROLLER)
