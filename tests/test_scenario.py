"""Scenario loader: every rule of docs/format.md rejects a real TOML file.

Each failing case is written to `tmp_path` as TOML text, loaded with `load_scenario`,
and must raise `ScenarioError` whose problems name the file, the exact key path and the
reason. Valid files, defaults, immutability, `--set` overrides and robustness against
odd raw documents are covered after that.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import pytest

from pathfollow.base.geometry import ConvexPolygon
from pathfollow.model.scenario import (
    BoxShape,
    BoxWall,
    CircleShape,
    FlockParams,
    PolygonWall,
    PolylineWall,
    PotentialParams,
    Problem,
    Scenario,
    ScenarioError,
    bundled_scenarios,
    load_scenario,
    parse_scenario,
)

# ----------------------------------------------------------------------------- helpers

SCENARIO = 'name = "t"\nsize = [40.0, 40.0]'
PLAYER = "position = [35.0, 35.0]"
FOLLOWER = "position = [5.0, 5.0]"
HUGE_INT = "1" + "0" * 400  # a valid TOML integer (per tomllib) far beyond float range

BUNDLED_DIR = Path(__file__).resolve().parent.parent / "scenarios"
BUNDLED = sorted(BUNDLED_DIR.glob("*.toml"))


def toml_text(
    *,
    scenario: str | None = SCENARIO,
    player: str | None = PLAYER,
    follower: str | None = FOLLOWER,
    extra: str = "",
    top: str = "",
) -> str:
    """A minimal valid 40x40 scenario; replace a section's body (None drops it), append
    `extra` after the tables, or put root-level `top` keys before them."""
    parts = [top + "\n"] if top else []
    parts += [
        f"[{name}]\n{body}\n"
        for name, body in (("scenario", scenario), ("player", player), ("follower", follower))
        if body is not None
    ]
    if extra:
        parts.append(extra.strip("\n") + "\n")
    return "\n".join(parts)


def write(tmp_path: Path, text: str, name: str = "case.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def problems_of(path: Path, overrides: tuple[str, ...] = ()) -> tuple[Problem, ...]:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, list(overrides))
    problems = info.value.problems
    assert problems, "ScenarioError without problems"
    for p in problems:
        assert p.file == str(path)
        assert str(p) == f"{path}: {p.key}: {p.reason}"
    assert str(info.value) == "\n".join(str(p) for p in problems)
    return problems


def the_problem(problems: tuple[Problem, ...], key: str) -> Problem:
    matches = [p for p in problems if p.key == key]
    assert len(matches) == 1, f"expected one problem at {key!r}, got {problems}"
    return matches[0]


def wall(body: str) -> str:
    return f"[[walls]]\n{body}\n"


def obstacle(body: str) -> str:
    return f"[[obstacles]]\n{body}\n"


def pentagram(cx: float, cy: float, r: float) -> str:
    corners = [
        (cx + r * math.cos(math.radians(90 + 72 * k)), cy + r * math.sin(math.radians(90 + 72 * k)))
        for k in range(5)
    ]
    order = [corners[k] for k in (0, 2, 4, 1, 3)]
    return "[" + ", ".join(f"[{x!r}, {y!r}]" for x, y in order) + "]"


def bad(
    case_id: str, key: str, fragment: str, *, also: tuple[str, ...] = (), **sections: str | None
) -> Any:
    """One failing file: `key` must be reported (with `fragment` in its reason), and the
    problems' keys must be exactly `key` plus `also`."""
    return pytest.param(sections, key, fragment, also, id=case_id)


CIRCLE_OBSTACLE = "circle = { radius = 1.0 }\npath = [[15.0, 20.0], [25.0, 20.0]]\nspeed = 2.0"

# ----------------------------------------------------------------------------- one per rule

BAD_FILES = [
    # unknown keys and sections
    bad("unknown_section", "render", "unknown key", extra="[render]\nfps = 30"),
    bad(
        "unknown_player_key_typo",
        "player.postion",
        "unknown key",
        also=("player.position",),  # the real key is then missing
        player="postion = [35.0, 35.0]",
    ),
    bad(
        "unknown_key_in_wall_box",
        "walls[0].box.angel",
        "unknown key",
        extra=wall("box = { center = [20.0, 20.0], size = [2.0, 2.0], angel = 30.0 }"),
    ),
    bad(
        "unknown_key_in_obstacle",
        "obstacles[0].sped",
        "unknown key",
        also=("obstacles[0].speed",),
        extra=obstacle(
            "circle = { radius = 1.0 }\npath = [[15.0, 20.0], [25.0, 20.0]]\nsped = 2.0"
        ),
    ),
    # required keys
    bad("missing_scenario_name", "scenario.name", "required", scenario="size = [40.0, 40.0]"),
    bad("missing_scenario_size", "scenario.size", "required", scenario='name = "t"'),
    bad("missing_player", "player", "required", player=None),
    bad("missing_follower", "follower", "required", follower=None),
    bad("missing_follower_position", "follower.position", "required", follower="radius = 0.5"),
    bad(
        "missing_obstacle_path",
        "obstacles[0].path",
        "required",
        extra=obstacle("circle = { radius = 1.0 }\nspeed = 2.0"),
    ),
    bad(
        "missing_obstacle_speed",
        "obstacles[0].speed",
        "required",
        extra=obstacle("circle = { radius = 1.0 }\npath = [[15.0, 20.0], [25.0, 20.0]]"),
    ),
    bad(
        "missing_box_center",
        "walls[0].box.center",
        "required",
        extra=wall("box = { size = [2.0, 2.0] }"),
    ),
    # types and counts
    bad(
        "string_for_number",
        "player.radius",
        "expected a number",
        player=PLAYER + '\nradius = "0.5"',
    ),
    bad(
        "bool_for_number",
        "follower.max_speed",
        "expected a number",
        follower=FOLLOWER + "\nmax_speed = true",
    ),
    bad(
        "bool_in_point",
        "follower.position",
        "expected 2 finite numbers",
        follower="position = [true, 5.0]",
    ),
    bad("bool_for_seed", "scenario.seed", "integer", scenario=SCENARIO + "\nseed = true"),
    bad("float_flock_count", "flock.count", "expected an integer", extra="[flock]\ncount = 70.0"),
    bad("string_for_bool", "player.loop", "true or false", player=PLAYER + '\nloop = "yes"'),
    bad(
        "non_list_point",
        "follower.position",
        "expected 2 finite numbers",
        follower="position = 5.0",
    ),
    bad(
        "three_number_point",
        "player.position",
        "expected 2 finite numbers",
        player="position = [35.0, 35.0, 0.0]",
    ),
    bad(
        "one_number_size",
        "scenario.size",
        "expected 2 positive numbers",
        scenario='name = "t"\nsize = [40.0]',
    ),
    bad("name_not_string", "scenario.name", "string", scenario="name = 3\nsize = [40.0, 40.0]"),
    bad("walls_not_array", "walls", "array", top='walls = "x"'),
    bad("flock_not_table", "flock", "table", top="flock = 3"),
    # signs and ranges
    bad("negative_radius", "player.radius", "> 0", player=PLAYER + "\nradius = -0.5"),
    bad(
        "zero_obstacle_speed",
        "obstacles[0].speed",
        "> 0",
        extra=obstacle("circle = { radius = 1.0 }\npath = [[15.0, 20.0], [25.0, 20.0]]\nspeed = 0"),
    ),
    bad("zero_max_speed", "follower.max_speed", "> 0", follower=FOLLOWER + "\nmax_speed = 0.0"),
    bad(
        "negative_flock_weight",
        "flock.separation",
        ">= 0",
        extra="[flock]\nseparation = -1.0",
    ),
    bad("negative_flock_count", "flock.count", "integer in", extra="[flock]\ncount = -1"),
    bad("zero_dt", "scenario.dt", "> 0", scenario=SCENARIO + "\ndt = 0.0"),
    bad("dt_above_max", "scenario.dt", "<= 0.1", scenario=SCENARIO + "\ndt = 0.2"),
    bad("negative_seed", "scenario.seed", "integer in", scenario=SCENARIO + "\nseed = -1"),
    bad(
        "zero_box_size",
        "walls[0].box.size",
        "expected 2 positive numbers",
        extra=wall("box = { center = [20.0, 20.0], size = [0.0, 2.0] }"),
    ),
    bad(
        "zero_thickness",
        "walls[0].thickness",
        "> 0",
        extra=wall("polyline = [[10.0, 10.0], [20.0, 10.0]]\nthickness = 0.0"),
    ),
    # huge TOML integers (tomllib accepts them) must be a ScenarioError, not OverflowError
    bad("huge_int_number", "player.radius", "", player=PLAYER + f"\nradius = {HUGE_INT}"),
    bad("huge_int_in_point", "player.position", "", player=f"position = [{HUGE_INT}, 35.0]"),
    # potential field and controller
    bad(
        "potential_range_above_radius",
        "potential.range",
        "must not exceed",
        extra="[potential]\nradius = 10.0\nrange = 12.0",
    ),
    bad(
        "unknown_controller",
        "follower.controller",
        "direct",  # the message lists the valid names
        follower=FOLLOWER + '\ncontroller = "pff"',
    ),
    bad("loop_without_path", "player.loop", "needs a path", player=PLAYER + "\nloop = true"),
    # wall and obstacle shape keys
    bad(
        "wall_two_shapes",
        "walls[0]",
        "found polyline, box",
        extra=wall(
            "polyline = [[10.0, 10.0], [20.0, 10.0]]\n"
            "box = { center = [20.0, 20.0], size = [2.0, 2.0] }"
        ),
    ),
    bad("wall_no_shape", "walls[0]", "found none", extra=wall("thickness = 1.0")),
    bad(
        "thickness_on_box_wall",
        "walls[0].thickness",
        "only a polyline",
        extra=wall("box = { center = [20.0, 20.0], size = [2.0, 2.0] }\nthickness = 1.0"),
    ),
    bad(
        "obstacle_two_shapes",
        "obstacles[0]",
        "exactly one shape",
        extra=obstacle("box = { size = [1.0, 1.0] }\n" + CIRCLE_OBSTACLE),
    ),
    # paths need 2 points and a length
    bad(
        "obstacle_one_point_path",
        "obstacles[0].path",
        "at least 2 points",
        extra=obstacle("circle = { radius = 1.0 }\npath = [[15.0, 20.0]]\nspeed = 2.0"),
    ),
    bad(
        "player_one_point_path",
        "player.path",
        "at least 2 points",
        player=PLAYER + "\npath = [[35.0, 20.0]]",
    ),
    bad(
        "obstacle_zero_length_path",
        "obstacles[0].path",
        "zero length",
        extra=obstacle(
            "circle = { radius = 1.0 }\npath = [[15.0, 20.0], [15.0, 20.0]]\nspeed = 1.0"
        ),
    ),
    bad(
        "bad_point_in_path",
        "player.path[1]",
        "expected 2 finite numbers",
        player=PLAYER + '\npath = [[35.0, 20.0], "x"]',
    ),
    # polygons: convex, simple, non-degenerate
    bad(
        "polygon_chevron",
        "walls[0].polygon",
        "convex",
        extra=wall("polygon = [[20.0, 10.0], [30.0, 15.0], [20.0, 20.0], [23.0, 15.0]]"),
    ),
    bad(
        "polygon_collinear",
        "walls[0].polygon",
        "convex",
        extra=wall("polygon = [[10.0, 10.0], [15.0, 15.0], [20.0, 20.0]]"),
    ),
    bad(
        "polygon_bow_tie",
        "walls[0].polygon",
        "convex",
        extra=wall("polygon = [[10.0, 10.0], [20.0, 20.0], [20.0, 10.0], [10.0, 16.0]]"),
    ),
    bad(
        "polygon_symmetric_bow_tie",
        "walls[0].polygon",
        "convex",
        extra=wall("polygon = [[10.0, 10.0], [20.0, 20.0], [20.0, 10.0], [10.0, 20.0]]"),
    ),
    bad(
        "polygon_pentagram",
        "walls[0].polygon",
        "convex",
        extra=wall(f"polygon = {pentagram(20.0, 20.0, 5.0)}"),
    ),
    bad(
        "polygon_two_points",
        "walls[0].polygon",
        "at least 3 points",
        extra=wall("polygon = [[10.0, 10.0], [20.0, 20.0]]"),
    ),
    # inside the world
    bad(
        "polyline_point_outside",
        "walls[0].polyline[1]",
        "outside the world",
        extra=wall("polyline = [[10.0, 5.0], [10.0, 45.0]]"),
    ),
    bad(
        "box_corner_outside_by_angle",
        "walls[0].box",
        "outside the world",
        # at angle 0 the box spans x 37..39 (inside); turned 45 degrees a corner reaches 40.8
        extra=wall("box = { center = [38.0, 20.0], size = [2.0, 6.0], angle = 45.0 }"),
    ),
    bad(
        "polygon_point_outside",
        "walls[0].polygon[2]",
        "outside the world",
        extra=wall("polygon = [[2.0, 30.0], [10.0, 30.0], [6.0, 45.0]]"),
    ),
    bad(
        # the same triangle written clockwise: the key must still name the file's index
        "clockwise_polygon_point_outside",
        "walls[0].polygon[0]",
        "outside the world",
        extra=wall("polygon = [[6.0, 45.0], [10.0, 30.0], [2.0, 30.0]]"),
    ),
    bad(
        "obstacle_footprint_leaves_world",
        "obstacles[0].path[1]",
        "outside the world",
        extra=obstacle(
            "circle = { radius = 1.5 }\npath = [[10.0, 10.0], [39.0, 10.0]]\nspeed = 1.0"
        ),
    ),
    bad(
        "obstacle_box_leaves_world_by_angle",
        "obstacles[0].path[0]",
        "outside the world",
        extra=obstacle(
            "box = { size = [1.0, 4.0], angle = 90.0 }\n"
            "path = [[1.0, 10.0], [10.0, 10.0]]\nspeed = 1.0"
        ),
    ),
    bad(
        "follower_circle_crosses_boundary",
        "follower.position",
        "not inside the world",
        follower="position = [0.3, 5.0]",
    ),
    bad(
        "player_outside_world",
        "player.position",
        "not inside the world",
        player="position = [45.0, 35.0]",
    ),
    bad(
        "player_path_point_leaves_world",
        "player.path[1]",
        "leaves the world",
        player=PLAYER + "\npath = [[35.0, 20.0], [39.8, 20.0]]",
    ),
    # no start overlap; the player's swept path keeps clear of walls
    bad(
        "player_overlaps_wall",
        "player.position",
        "overlapping walls[0]",
        extra=wall("box = { center = [35.0, 35.8], size = [4.0, 1.0] }"),
    ),
    bad(
        "follower_overlaps_wall",
        "follower.position",
        "overlapping walls[0]",
        extra=wall("polyline = [[5.0, 0.0], [5.0, 4.8]]"),
    ),
    bad(
        "follower_overlaps_obstacle_at_start",
        "follower.position",
        "overlapping obstacles[0]",
        extra=obstacle("circle = { radius = 1.0 }\npath = [[6.0, 5.0], [20.0, 5.0]]\nspeed = 2.0"),
    ),
    bad(
        "player_overlaps_obstacle_at_start",
        "player.position",
        "overlapping obstacles[0]",
        extra=obstacle(
            "box = { size = [2.0, 2.0] }\npath = [[36.0, 35.0], [36.0, 20.0]]\nspeed = 1.0"
        ),
    ),
    bad(
        # the segment path[0] -> path[1] runs 0.3 from the box; the player radius is 0.5
        "player_path_grazes_wall",
        "player.path[1]",
        "runs into walls[0]",
        player="position = [34.3, 35.0]\npath = [[34.3, 30.0], [34.3, 5.0]]",
        extra=wall("box = { center = [33.0, 20.0], size = [2.0, 2.0] }"),
    ),
    bad(
        "player_first_leg_grazes_wall",
        "player.path[0]",
        "runs into walls[0]",
        player="position = [34.3, 35.0]\npath = [[34.3, 5.0], [30.0, 5.0]]",
        extra=wall("box = { center = [33.0, 20.0], size = [2.0, 2.0] }"),
    ),
    bad(
        # the closing leg of a loop, back from the last waypoint to the start
        "player_loop_closing_leg_grazes_wall",
        "player.path[1]",
        "runs into walls[0]",
        player="position = [30.0, 35.0]\npath = [[38.0, 35.0], [30.0, 5.0]]\nloop = true",
        extra=wall("box = { center = [28.7, 20.0], size = [2.0, 2.0] }"),
    ),
]

# NaN and infinity in a position, a size and a thickness
for _value in ("nan", "inf", "-inf"):
    _tag = _value.replace("-", "minus_")
    BAD_FILES += [
        bad(
            f"{_tag}_in_position",
            "follower.position",
            "expected 2 finite numbers",
            follower=f"position = [{_value}, 5.0]",
        ),
        bad(
            f"{_tag}_in_world_size",
            "scenario.size",
            "expected 2 positive numbers",
            scenario=f'name = "t"\nsize = [40.0, {_value}]',
        ),
        bad(
            f"{_tag}_in_box_size",
            "walls[0].box.size",
            "expected 2 positive numbers",
            extra=wall(f"box = {{ center = [20.0, 20.0], size = [{_value}, 2.0] }}"),
        ),
        bad(
            f"{_tag}_in_thickness",
            "walls[0].thickness",
            "finite",
            extra=wall(f"polyline = [[10.0, 10.0], [20.0, 10.0]]\nthickness = {_value}"),
        ),
        bad(
            f"{_tag}_in_time_limit",
            "scenario.time_limit",
            "finite",
            scenario=SCENARIO + f"\ntime_limit = {_value}",
        ),
    ]


@pytest.mark.parametrize(("sections", "key", "fragment", "also"), BAD_FILES)
def test_each_rule_rejects_a_file(
    tmp_path: Path,
    sections: dict[str, Any],
    key: str,
    fragment: str,
    also: tuple[str, ...],
) -> None:
    path = write(tmp_path, toml_text(**sections))
    problems = problems_of(path)
    assert sorted(p.key for p in problems) == sorted([key, *also])
    problem = the_problem(problems, key)
    assert fragment in problem.reason
    assert str(problem).startswith(f"{path}: {key}: ")


def test_the_box_of_the_angle_case_is_valid_unturned(tmp_path: Path) -> None:
    """Control for `box_corner_outside_by_angle`: only the angle puts it outside."""
    text = toml_text(extra=wall("box = { center = [38.0, 20.0], size = [2.0, 6.0] }"))
    s = load_scenario(write(tmp_path, text))
    assert s.walls == (BoxWall((38.0, 20.0), (2.0, 6.0), 0.0),)


def test_player_path_clear_of_wall_is_valid(tmp_path: Path) -> None:
    """Control for `player_path_grazes_wall`: 0.6 from the box passes with radius 0.5."""
    text = toml_text(
        player="position = [34.6, 35.0]\npath = [[34.6, 30.0], [34.6, 5.0]]",
        extra=wall("box = { center = [33.0, 20.0], size = [2.0, 2.0] }"),
    )
    s = load_scenario(write(tmp_path, text))
    assert s.player.path == ((34.6, 30.0), (34.6, 5.0))


# ----------------------------------------------------------------------------- file level


@pytest.mark.parametrize(
    ("broken", "line"),
    [
        pytest.param("x = = 1", 3, id="double_equals"),
        # tomllib notices the unclosed array at the next token, on the following line
        pytest.param("size = [40.0, 40.0", 4, id="unclosed_array"),
    ],
)
def test_invalid_toml_reports_its_line(tmp_path: Path, broken: str, line: int) -> None:
    text = f'[scenario]\nname = "t"\n{broken}\ndt = 0.01\n\n[player]\n{PLAYER}\n'
    assert text.splitlines()[2] == broken
    path = write(tmp_path, text)
    (problem,) = problems_of(path)
    assert problem.key == "<toml>"
    assert "invalid TOML" in problem.reason
    assert f"line {line}" in problem.reason
    assert str(problem).startswith(f"{path}: <toml>: ")


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.toml"
    (problem,) = problems_of(path)
    assert problem.key == "<file>"
    assert "no such file" in problem.reason
    assert str(problem).startswith(f"{path}: <file>: ")


def test_directory_is_not_a_file(tmp_path: Path) -> None:
    path = tmp_path / "dir.toml"
    path.mkdir()
    (problem,) = problems_of(path)
    assert problem.key == "<file>"


def test_non_utf8_file(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(toml_text(scenario='name = "café"\nsize = [40.0, 40.0]').encode("latin-1"))
    (problem,) = problems_of(path)
    assert problem.key == "<toml>"
    assert "UTF-8" in problem.reason
    assert str(problem).startswith(f"{path}: <toml>: ")


# ----------------------------------------------------------------------------- all problems


def test_all_problems_are_reported(tmp_path: Path) -> None:
    walls = "".join(
        wall(f"box = {{ center = [{x}, 20.0], size = [1.0, 1.0] }}") for x in (10.0, 15.0, 20.0)
    )
    text = toml_text(
        player=PLAYER + "\nradius = -1.0",
        extra="[flock]\ncount = -5\n\n"
        + walls
        + wall("box = { center = [30.0, 20.0], size = [4.0] }"),
    )
    path = write(tmp_path, text, "complex.toml")
    problems = problems_of(path)
    keys = [p.key for p in problems]
    assert len(problems) >= 3
    assert len(set(keys)) == len(keys)
    assert {"player.radius", "flock.count", "walls[3].box.size"} <= set(keys)
    size = the_problem(problems, "walls[3].box.size")
    assert str(size) == f"{path}: walls[3].box.size: expected 2 positive numbers, got [4.0]"


def test_all_problems_within_one_section(tmp_path: Path) -> None:
    text = toml_text(follower='position = [5.0]\nradius = "x"\nmax_speed = -1.0\nfoo = 1')
    problems = problems_of(write(tmp_path, text))
    assert sorted(p.key for p in problems) == sorted(
        ["follower.position", "follower.radius", "follower.max_speed", "follower.foo"]
    )


def test_a_missing_size_does_not_hide_the_other_problems(tmp_path: Path) -> None:
    # The size is missing, a value is out of range, and the follower starts inside a
    # wall: the world rules judge what is valid in the same pass.
    text = toml_text(
        scenario='name = "t"',
        extra="[flock]\ncount = -5\n\n" + wall("box = { center = [5.0, 5.0], size = [2.0, 2.0] }"),
    )
    path = write(tmp_path, text)
    problems = problems_of(path)
    assert [str(p) for p in problems] == [
        f"{path}: scenario.size: required key is missing",
        f"{path}: flock.count: expected an integer in [0, 100000], got -5",
        f"{path}: follower.position: the follower at (5.0, 5.0) starts overlapping walls[0]",
    ]


def test_missing_tables_do_not_hide_the_other_problems(tmp_path: Path) -> None:
    text = toml_text(
        scenario=None,
        follower=None,
        player="position = [5.0, 5.0]\nradius = -1.0",
        extra="[flock]\ncount = -5",
    )
    keys = [p.key for p in problems_of(write(tmp_path, text))]
    assert keys == ["scenario", "follower", "player.radius", "flock.count"]


def test_world_rules_keep_the_file_indices_of_the_valid_parts(tmp_path: Path) -> None:
    # walls[0] is invalid, so walls[1] is the first valid wall: it keeps its index.
    walls = wall("box = { center = [30.0, 20.0], size = [4.0] }") + wall(
        "box = { center = [5.0, 5.0], size = [2.0, 2.0] }"
    )
    problems = problems_of(write(tmp_path, toml_text(extra=walls)))
    assert [p.key for p in problems] == ["walls[0].box.size", "follower.position"]
    assert problems[1].reason.endswith("starts overlapping walls[1]")


# ----------------------------------------------------------------------------- substep limit

# At the default follower speed 5 and dt 1/60, a feature must be 5/60 / (0.25 * 4096) =
# 8.14e-5 units in half-width for 4096 substeps: a wall 1.63e-4 thick, a radius 8.14e-5.


@pytest.mark.parametrize(
    ("extra", "key", "shown", "least"),
    [
        pytest.param(
            wall("box = { center = [20.0, 20.0], size = [5e-10, 4.0] }"),
            "walls[0].box.size",
            "the wall's smaller side is 5e-10 units",
            "0.000163",
            id="box_wall",
        ),
        pytest.param(
            wall("polyline = [[20.0, 18.0], [20.0, 22.0]]\nthickness = 1e-6"),
            "walls[0].thickness",
            "the wall's thickness is 1e-06 units",
            "0.000163",
            id="polyline_wall",
        ),
        pytest.param(
            obstacle(
                "circle = { radius = 1e-6 }\npath = [[15.0, 20.0], [25.0, 20.0]]\nspeed = 0.1"
            ),
            "obstacles[0].circle.radius",
            "the obstacle's radius is 1e-06 units",
            "8.31e-05",  # closing speed 5.1 units/s with the obstacle: 8.30e-5, rounded up
            id="circle_obstacle",
        ),
    ],
)
def test_a_too_thin_feature_is_named_with_the_thickness_that_works(
    tmp_path: Path, extra: str, key: str, shown: str, least: str
) -> None:
    problems = problems_of(write(tmp_path, toml_text(extra=extra)))
    assert [p.key for p in problems] == [key]
    reason = problems[0].reason
    assert reason.startswith(("too thin: " if "radius" not in key else "too small: ") + shown)
    assert f"must be at least {least} units" in reason
    assert "more than 4096 physics substeps per step" in reason
    assert "max_speed" not in reason


def test_the_thickness_named_is_the_smallest_that_works(tmp_path: Path) -> None:
    path = write(
        tmp_path, toml_text(extra=wall("box = { center = [20.0, 20.0], size = [1.0, 4.0] }"))
    )
    least = "walls[0].box.size=[0.000163, 4.0]"
    assert load_scenario(path, [least]).walls[0].size == (0.000163, 4.0)
    thinner = problems_of(path, ("walls[0].box.size=[0.000162, 4.0]",))
    assert [p.key for p in thinner] == ["walls[0].box.size"]


def test_every_too_thin_feature_is_named(tmp_path: Path) -> None:
    walls = "".join(
        wall(f"box = {{ center = [{x}, 20.0], size = [{w}, 4.0] }}")
        for x, w in ((10.0, 1e-6), (20.0, 1.0), (30.0, 1e-5))
    )
    text = toml_text(follower=FOLLOWER + "\nradius = 1e-6", extra=walls)
    keys = [p.key for p in problems_of(write(tmp_path, text))]
    assert keys == ["follower.radius", "walls[0].box.size", "walls[2].box.size"]


@pytest.mark.parametrize(
    ("follower", "extra", "key"),
    [
        pytest.param(FOLLOWER + "\nmax_speed = 1e5", "", "follower.max_speed", id="follower"),
        pytest.param(
            FOLLOWER,
            obstacle(
                "box = { size = [1.0, 1.0] }\npath = [[15.0, 20.0], [25.0, 20.0]]\nspeed = 1e5"
            ),
            "obstacles[0].speed",
            id="obstacle",
        ),
    ],
)
def test_a_too_fast_world_names_the_fastest_speed(
    tmp_path: Path, follower: str, extra: str, key: str
) -> None:
    # The features are sane (a wall 1 unit thick, radius 0.5): the speed is the cause.
    walls = wall("box = { center = [20.0, 30.0], size = [1.0, 4.0] }")
    problems = problems_of(write(tmp_path, toml_text(follower=follower, extra=walls + extra)))
    assert [p.key for p in problems] == [key]
    reason = problems[0].reason
    assert reason.startswith("this world needs 3333")  # 1e5 units/s * 1/60 s / 0.05 units
    assert "physics substeps per step at these speeds (closing speed 100" in reason
    assert "more than the limit 4096 however thick its features" in reason
    assert "thin" not in reason.replace("however thick", "")


def test_a_fast_follower_and_a_thin_wall_blame_the_speed(tmp_path: Path) -> None:
    # No thickness can serve this speed, so the speed is named, not the wall.
    text = toml_text(
        follower=FOLLOWER + "\nmax_speed = 1e5",
        extra=wall("box = { center = [20.0, 20.0], size = [5e-10, 4.0] }"),
    )
    problems = problems_of(write(tmp_path, text))
    assert [p.key for p in problems] == ["follower.max_speed"]


# ----------------------------------------------------------------------------- valid files


def test_bundled_scenarios_are_found() -> None:
    names = {p.stem for p in BUNDLED}
    assert {"moving", "complex"} <= names
    assert {p.name for p in bundled_scenarios()} == {p.name for p in BUNDLED}


@pytest.mark.parametrize("path", BUNDLED, ids=[p.stem for p in BUNDLED])
def test_bundled_scenario_loads(path: Path) -> None:
    s = load_scenario(path)
    assert isinstance(s, Scenario)
    assert s.name == path.stem
    assert s.source == str(path)
    assert s.size[0] > 0 and s.size[1] > 0
    assert isinstance(s.walls, tuple) and isinstance(s.obstacles, tuple)
    assert all(len(ob.path) >= 2 for ob in s.obstacles)


def test_loaded_scenario_is_frozen() -> None:
    s = load_scenario(BUNDLED_DIR / "moving.toml")
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.name = "other"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.followers[0].max_speed = 1.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.flock.count = 1  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.obstacles[0].speed = 1.0  # type: ignore[misc]
    assert isinstance(s.obstacles, tuple)
    assert isinstance(s.obstacles[0].path, tuple)
    assert isinstance(s.player.path, tuple)


def test_angles_are_radians(tmp_path: Path) -> None:
    text = toml_text(
        extra=wall("box = { center = [20.0, 20.0], size = [4.0, 1.0], angle = 90.0 }")
        + obstacle(
            "box = { size = [1.0, 1.0], angle = 30.0 }\n"
            "path = [[10.0, 30.0], [20.0, 30.0]]\nspeed = 1.0"
        )
    )
    s = load_scenario(write(tmp_path, text))
    (w,) = s.walls
    assert isinstance(w, BoxWall)
    assert w.angle == pytest.approx(math.pi / 2)
    # turned 90 degrees, the 4 x 1 box spans 1 in x and 4 in y
    xs = [v[0] for v in w.vertices()]
    ys = [v[1] for v in w.vertices()]
    assert max(xs) - min(xs) == pytest.approx(1.0)
    assert max(ys) - min(ys) == pytest.approx(4.0)
    shape = s.obstacles[0].shape
    assert isinstance(shape, BoxShape)
    assert shape.angle == pytest.approx(math.pi / 6)


def _shoelace(points: tuple[tuple[float, float], ...]) -> float:
    n = len(points)
    return 0.5 * sum(
        points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1]
        for i in range(n)
    )


@pytest.mark.parametrize(
    "polygon",
    [
        pytest.param([(20.0, 10.0), (20.0, 15.0), (25.0, 10.0)], id="clockwise"),
        pytest.param([(20.0, 10.0), (25.0, 10.0), (20.0, 15.0)], id="counter_clockwise"),
    ],
)
def test_polygon_keeps_file_order_and_pieces_are_counter_clockwise(
    tmp_path: Path, polygon: list[tuple[float, float]]
) -> None:
    pts = ", ".join(f"[{x}, {y}]" for x, y in polygon)
    s = load_scenario(write(tmp_path, toml_text(extra=wall(f"polygon = [{pts}]"))))
    (w,) = s.walls
    assert isinstance(w, PolygonWall)
    assert list(w.points) == polygon  # file order, so messages can name the file's index
    (piece,) = w.pieces()
    assert isinstance(piece, ConvexPolygon)
    assert _shoelace(piece.vertices) > 0
    assert sorted(piece.vertices) == sorted(polygon)


def test_polygon_with_collinear_vertex_is_accepted(tmp_path: Path) -> None:
    text = toml_text(
        extra=wall(
            "polygon = [[20.0, 10.0], [22.0, 10.0], [24.0, 10.0], [24.0, 14.0], [20.0, 14.0]]"
        )
    )
    (w,) = load_scenario(write(tmp_path, text)).walls
    assert isinstance(w, PolygonWall)
    assert len(w.points) == 5


def test_defaults_match_contracts(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, toml_text()))
    assert s.name == "t"
    assert s.size == (40.0, 40.0)
    assert s.description == ""
    assert s.dt == pytest.approx(1 / 60)
    assert s.time_limit == 60.0
    assert s.seed == 0
    assert s.player.position == (35.0, 35.0)
    assert s.player.radius == 0.5
    assert s.player.speed == 3.0
    assert s.player.path == ()
    assert s.player.loop is False
    assert s.followers[0].position == (5.0, 5.0)
    assert s.followers[0].radius == 0.5
    assert s.followers[0].max_speed == 5.0
    assert s.followers[0].reach_distance == 1.5
    assert s.followers[0].controller is None
    f = s.flock
    assert (f.count, f.speed, f.max_speed) == (70, 3.0, 5.0)
    assert (f.separation, f.alignment, f.cohesion) == (6.0, 2.0, 5.0)
    assert (f.avoidance, f.goal, f.swarm_radius) == (2.0, 1.0, 15.0)
    assert f.bounds == (35.0, 35.0)
    assert f == FlockParams()
    p = s.potential
    assert (p.k_attract, p.radius, p.range) == (1.0, 30.0, 5.0)
    assert p == PotentialParams()
    assert s.walls == () and s.obstacles == ()


def test_values_are_read_as_written(tmp_path: Path) -> None:
    text = toml_text(
        scenario=SCENARIO + '\ndescription = "d"\ndt = 0.01\ntime_limit = 12\nseed = 7',
        player=PLAYER
        + "\nradius = 0.4\nspeed = 2\npath = [[35.0, 20.0], [20.0, 20.0]]\nloop = true",
        follower=FOLLOWER + '\nmax_speed = 4\nreach_distance = 2.0\ncontroller = "direct"',
        extra="[flock]\ncount = 90\nbounds = [30.0, 20.0]\n\n"
        + wall("polyline = [[10.0, 0.0], [10.0, 10.0]]\nthickness = 0.8")
        + obstacle(
            "circle = { radius = 1.0 }\n"
            "path = [[15.0, 30.0], [25.0, 30.0]]\nspeed = 2.0\nloop = true"
        ),
    )
    s = load_scenario(write(tmp_path, text))
    assert (s.description, s.dt, s.time_limit, s.seed) == ("d", 0.01, 12.0, 7)
    assert isinstance(s.time_limit, float)
    assert s.player.radius == 0.4 and s.player.speed == 2.0 and s.player.loop is True
    assert s.player.path == ((35.0, 20.0), (20.0, 20.0))
    assert s.followers[0].max_speed == 4.0 and s.followers[0].controller == "direct"
    assert s.flock.count == 90 and s.flock.bounds == (30.0, 20.0) and s.flock.goal == 1.0
    assert s.walls == (PolylineWall(((10.0, 0.0), (10.0, 10.0)), 0.8),)
    (ob,) = s.obstacles
    assert ob.shape == CircleShape(1.0) and ob.speed == 2.0 and ob.loop is True


def test_large_convex_polygon_is_accepted() -> None:
    n = 10_000
    pts = [
        [20.0 + 5.0 * math.cos(2 * math.pi * k / n), 20.0 + 5.0 * math.sin(2 * math.pi * k / n)]
        for k in range(n)
    ][::-1]  # clockwise
    raw = _raw(walls=[{"polygon": pts}])
    s = parse_scenario(raw, "big.toml")
    (w,) = s.walls
    assert isinstance(w, PolygonWall)
    assert len(w.points) == n
    (piece,) = w.pieces()
    assert isinstance(piece, ConvexPolygon)
    assert _shoelace(piece.vertices) > 0


# ----------------------------------------------------------------------------- --set


def test_override_changes_the_value() -> None:
    moving = BUNDLED_DIR / "moving.toml"
    assert load_scenario(moving).flock.count == 70
    s = load_scenario(moving, ["flock.count=90"])
    assert s.flock.count == 90
    assert load_scenario(moving).flock.count == 70  # the file is untouched


@pytest.mark.parametrize(
    ("override", "read", "expected"),
    [
        pytest.param(
            "follower.max_speed=4", lambda s: s.followers[0].max_speed, 4.0, id="max_speed"
        ),
        pytest.param("scenario.time_limit=5", lambda s: s.time_limit, 5.0, id="time_limit"),
        pytest.param(
            "follower.controller=direct",
            lambda s: s.followers[0].controller,
            "direct",
            id="bare_str",
        ),
        pytest.param(
            'follower.controller="direct"',
            lambda s: s.followers[0].controller,
            "direct",
            id="quoted",
        ),
        pytest.param("scenario.seed = 12", lambda s: s.seed, 12, id="spaces"),
        pytest.param(
            "flock.bounds=[20.0, 25.0]", lambda s: s.flock.bounds, (20.0, 25.0), id="list"
        ),
        pytest.param(
            "potential.k_attract=2", lambda s: s.potential.k_attract, 2.0, id="creates_section"
        ),
        pytest.param("walls[0].thickness=0.5", lambda s: s.walls[0].thickness, 0.5, id="indexed"),
        pytest.param(
            "walls[0].polyline[1]=[10.0, 20.0]",
            lambda s: s.walls[0].points[1],
            (10.0, 20.0),
            id="indexed_point",
        ),
    ],
)
def test_valid_override(tmp_path: Path, override: str, read: Any, expected: Any) -> None:
    path = write(tmp_path, toml_text(extra=wall("polyline = [[10.0, 0.0], [10.0, 10.0]]")))
    assert "[potential]" not in path.read_text(encoding="utf-8")
    s = load_scenario(path, [override])
    assert read(s) == expected
    if "potential" in override:
        assert s.potential.radius == 30.0 and s.potential.range == 5.0


def test_later_override_wins(tmp_path: Path) -> None:
    path = write(tmp_path, toml_text())
    assert load_scenario(path, ["flock.count=10", "flock.count=20"]).flock.count == 20


@pytest.mark.parametrize(
    ("override", "key", "fragment"),
    [
        pytest.param("flock.count=-1", "flock.count", "integer", id="negative_count"),
        pytest.param("flock.count=abc", "flock.count", "expected an integer", id="not_a_number"),
        pytest.param("flock.count=1.5", "flock.count", "expected an integer", id="float_count"),
        pytest.param("follower.max_spede=4", "follower.max_spede", "unknown key", id="typo"),
        pytest.param("follower.max_speed=nan", "follower.max_speed", "finite", id="nan"),
        pytest.param("follower.max_speed=true", "follower.max_speed", "number", id="bool"),
        pytest.param("scenario.dt=0.5", "scenario.dt", "<= 0.1", id="dt_too_big"),
        pytest.param("render.fps=30", "render", "unknown key", id="unknown_section"),
        pytest.param(
            "walls[0].thickness=0.5", "walls[0].thickness", "only a polyline", id="thickness_on_box"
        ),
        pytest.param(
            "walls[5].thickness=1", "walls[5].thickness", "out of range", id="index_out_of_range"
        ),
        pytest.param("obstacles[0].speed=1", "obstacles[0].speed", "out of range", id="no_list"),
        pytest.param("scenario.name.x=1", "scenario.name.x", "table", id="through_a_string"),
        pytest.param(f"follower.max_speed={HUGE_INT}", "follower.max_speed", "", id="huge_int"),
    ],
)
def test_invalid_override(tmp_path: Path, override: str, key: str, fragment: str) -> None:
    path = write(
        tmp_path, toml_text(extra=wall("box = { center = [20.0, 20.0], size = [1.0, 1.0] }"))
    )
    problems = problems_of(path, (override,))
    problem = the_problem(problems, key)
    assert fragment in problem.reason


@pytest.mark.parametrize(
    "override",
    [
        pytest.param("flock.count", id="no_equals"),
        pytest.param("=5", id="no_key"),
        pytest.param("", id="empty"),
        pytest.param("walls[x].thickness=1", id="bad_index"),
        pytest.param("walls[0.thickness=1", id="unclosed_index"),
    ],
)
def test_malformed_override(tmp_path: Path, override: str) -> None:
    path = write(tmp_path, toml_text())
    (problem,) = problems_of(path, (override,))
    assert "KEY=VALUE" in problem.reason


# ----------------------------------------------------------------------------- robustness


def _raw(**sections: Any) -> dict[str, Any]:
    raw: dict[str, Any] = {
        "scenario": {"name": "t", "size": [40.0, 40.0]},
        "player": {"position": [35.0, 35.0]},
        "follower": {"position": [5.0, 5.0]},
    }
    raw.update(sections)
    return raw


def _deep(depth: int) -> dict[str, Any]:
    root: dict[str, Any] = {}
    node = root
    for _ in range(depth):
        node["a"] = {}
        node = node["a"]
    return root


ODD_DOCUMENTS = [
    pytest.param({"scenario": []}, id="scenario_list"),
    pytest.param({"walls": "x"}, id="walls_string"),
    pytest.param({"scenario": {"name": 3, "size": [1e300, 1]}}, id="name_int_huge_size"),
    pytest.param(_raw(scenario={"name": 3, "size": [1e300, 1]}), id="full_name_int_huge_size"),
    pytest.param(None, id="none"),
    pytest.param([], id="list"),
    pytest.param("scenario", id="string"),
    pytest.param({1: 2, (1, 2): 3}, id="non_string_keys"),
    pytest.param(_raw(walls="x", obstacles={"a": 1}), id="wrong_containers"),
    pytest.param(
        _raw(walls=[None, 3, [], {"box": []}, {"polygon": [[1, 2], [3]]}]), id="bad_walls"
    ),
    pytest.param(
        _raw(obstacles=[{"circle": {"radius": "1"}, "path": "ab", "speed": None, "loop": 1}]),
        id="bad_obstacle",
    ),
    pytest.param(_raw(player={"position": _deep(5_000)}), id="deep_dict_as_position"),
    pytest.param(_raw(flock={"count": _deep(5_000)}), id="deep_dict_as_count"),
    pytest.param(_raw(flock=_deep(5_000)), id="deep_dict_as_section"),
    pytest.param(_raw(player={"position": [10**400, 1.0]}), id="huge_int_in_point"),
    pytest.param(_raw(scenario={"name": "t", "size": [10**400, 1]}), id="huge_int_in_size"),
    pytest.param(
        _raw(scenario={"name": "t", "size": [40.0, 40.0], "seed": 10**400}), id="huge_seed"
    ),
    pytest.param(
        _raw(walls=[{"polygon": [[1e308, 1e308], [-1e308, 1e308], [0.0, -1e308]]}]),
        id="polygon_near_float_max",
    ),
    pytest.param(
        _raw(walls=[{"box": {"center": [20.0, 20.0], "size": [1e308, 1e308], "angle": 45.0}}]),
        id="box_near_float_max",
    ),
    pytest.param(
        _raw(scenario={"name": "t", "size": [40.0, 40.0], "time_limit": 1e308, "dt": 1e-300}),
        id="step_count_overflow",
    ),
    pytest.param(
        _raw(walls=[{"polygon": [[20.0 + (k % 2), 10.0 + k * 1e-3] for k in range(10_000)]}]),
        id="zigzag_10000_points",
    ),
    pytest.param(
        _raw(
            walls=[
                {
                    "polygon": [
                        [
                            20.0 + 5.0 * math.cos(k * 2 * math.pi / 10_000),
                            20.0 + 5.0 * math.sin(k * 2 * math.pi / 10_000),
                        ]
                        for k in range(10_000)
                    ]
                }
            ]
        ),
        id="circle_10000_points",
    ),
]


@pytest.mark.parametrize("raw", ODD_DOCUMENTS)
def test_no_other_exception_escapes(raw: Any) -> None:
    try:
        result = parse_scenario(raw, "odd.toml")
    except ScenarioError as exc:
        assert exc.problems
        assert all(str(p).startswith("odd.toml: ") for p in exc.problems)
    else:
        assert isinstance(result, Scenario)


def test_a_big_polygon_s_width_is_the_loop_s_to_the_bit() -> None:
    """min_half_width takes big polygons with numpy: the same value as the plain loop."""
    from pathfollow.model import substeps

    def loop(vertices: tuple[tuple[float, float], ...]) -> float:
        best, n = math.inf, len(vertices)
        for i in range(n):
            (ax, ay), (bx, by) = vertices[i], vertices[(i + 1) % n]
            length = math.hypot(bx - ax, by - ay)
            if length > 0.0:
                spread = max(
                    abs((bx - ax) * (vy - ay) - (by - ay) * (vx - ax)) / length
                    for vx, vy in vertices
                )
                best = min(best, spread)
        return best / 2.0

    for n, rx, ry, phase in ((64, 5.0, 0.3, 0.1), (300, 0.02, 7.0, 1.3), (1000, 3.0, 3.0, 2.0)):
        pts = tuple(
            (
                20 + rx * math.cos(phase + 2 * math.pi * k / n),
                20 + ry * math.sin(phase + 2 * math.pi * k / n),
            )
            for k in range(n)
        )
        assert n >= substeps.VECTORISE_FROM
        assert substeps.min_half_width(pts) == loop(pts)
