"""Doors in scenario files (format v1.5, `[[doors]]`): what the loader reads, what it
refuses and how it says so, the legality rules a door brings (inside the world, starts
clear of a door shut at t = 0, a scripted player that walks into no shut door, the
substep limit), and the TOML writer writing doors back."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest

from pathfollow.cli.main import main
from pathfollow.model.level import Level
from pathfollow.model.scenario import (
    BoxWall,
    PolygonWall,
    PolylineWall,
    ScenarioError,
    load_scenario,
    parse_scenario,
)
from pathfollow.model.substeps import features
from pathfollow.model.toml_text import to_toml

BASE: dict[str, Any] = {
    "scenario": {"name": "t", "size": [40.0, 40.0]},
    "player": {"position": [35.0, 35.0]},
    "follower": {"position": [5.0, 5.0]},
}
BOX = {"center": [20.0, 20.0], "size": [1.0, 4.0]}
NOT_A_PAIR = "f.toml: doors[0].shut[0]: expected [start, end], two numbers (end may be inf), got"
OUTSIDE = "lies outside the world [0, 40] x [0, 40]"


def scenario_with(doors: Any, **tables: Any) -> dict[str, Any]:
    raw = copy.deepcopy(BASE)
    raw["doors"] = doors
    raw.update(copy.deepcopy(tables))
    return raw


def problems(raw: dict[str, Any]) -> list[str]:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(raw, "f.toml")
    return [str(p) for p in info.value.problems]


def test_each_shape_of_a_wall_is_a_door_with_its_intervals() -> None:
    s = parse_scenario(
        scenario_with(
            [
                {"box": BOX, "shut": [[1.0, 2.0], [2.0, math.inf]]},
                {"polyline": [[10.0, 1.0], [10.0, 3.0]], "thickness": 0.5, "shut": []},
                {"polygon": [[30.0, 10.0], [32.0, 10.0], [31.0, 12.0]], "shut": [[0.5, 9]]},
            ]
        )
    )
    box, line, polygon = s.doors
    assert box.wall == BoxWall((20.0, 20.0), (1.0, 4.0)) and box.shut == (
        (1.0, 2.0),
        (2.0, math.inf),
    )
    assert line.wall == PolylineWall(((10.0, 1.0), (10.0, 3.0)), 0.5) and line.shut == ()
    assert isinstance(polygon.wall, PolygonWall) and polygon.shut == ((0.5, 9.0),)
    assert [box.shut_at(t) for t in (0.99, 1.0, 1.99, 2.0, 1e9)] == [False, True, True, True, True]
    assert not any(line.shut_at(t) for t in (0.0, 5.0))
    assert s.walls == () and s.level.doors == s.doors
    assert s.level.shut_doors(1.5) == (True, False, True)
    assert s.level.change_times() == (0.5, 1.0, 2.0, 9.0, math.inf)


@pytest.mark.parametrize(
    ("shut", "expected"),
    [
        (5, "f.toml: doors[0].shut: expected an array of [start, end] intervals, got 5"),
        (
            [[-1.0, 2.0]],
            "f.toml: doors[0].shut[0]: the start must be a finite number >= 0, got -1.0",
        ),
        (
            [[math.inf, math.inf]],
            "f.toml: doors[0].shut[0]: the start must be a finite number >= 0, got inf",
        ),
        ([[3.0, 2.0]], "f.toml: doors[0].shut[0]: the end must be after the start, got [3, 2]"),
        ([[3.0, 3.0]], "f.toml: doors[0].shut[0]: the end must be after the start, got [3, 3]"),
        (
            [[1.0, 2.0, 3.0]],
            f"{NOT_A_PAIR} [1.0, 2.0, 3.0]",
        ),
        (
            [[math.nan, 1.0]],
            f"{NOT_A_PAIR} [nan, 1.0]",
        ),
        (
            [[0.0, True]],
            f"{NOT_A_PAIR} [0.0, True]",
        ),
        (
            [[0.0, 10**400]],
            f"{NOT_A_PAIR} [0.0, 100000000000000000...0000000000000000000]",
        ),
        (
            [[0.0, 2.0], [1.0, 3.0]],
            "f.toml: doors[0].shut[1]: starts at 1, before the interval before it ends (2): "
            "intervals are ascending and do not overlap",
        ),
        (
            [[5.0, 6.0], [1.0, 3.0]],
            "f.toml: doors[0].shut[1]: starts at 1, before the interval before it ends (6): "
            "intervals are ascending and do not overlap",
        ),
    ],
    ids=lambda v: str(v)[:30],
)
def test_a_bad_interval_is_named_with_its_index(shut: Any, expected: str) -> None:
    assert problems(scenario_with([{"box": BOX, "shut": shut}])) == [expected]


def test_every_bad_interval_of_a_door_is_reported_in_one_pass() -> None:
    found = problems(scenario_with([{"box": BOX, "shut": [[-1.0, 2.0], [3.0, 4.0], "x"]}]))
    assert [p.split(": ")[1] for p in found] == ["doors[0].shut[0]", "doors[0].shut[2]"]


@pytest.mark.parametrize(
    ("door", "expected"),
    [
        ({"box": BOX}, "f.toml: doors[0].shut: required key is missing"),
        (
            {"shut": []},
            "f.toml: doors[0]: expected exactly one shape key of polyline, box, polygon; "
            "found none",
        ),
        (
            {"box": BOX, "polygon": [[1.0, 1.0], [2.0, 1.0], [1.0, 2.0]], "shut": []},
            "f.toml: doors[0]: expected exactly one shape key of polyline, box, polygon; "
            "found box, polygon",
        ),
        (
            {"box": BOX, "thickness": 1.0, "shut": []},
            "f.toml: doors[0].thickness: only a polyline wall has a thickness, not a box",
        ),
        (
            {"box": BOX, "shut": [], "open": []},
            "f.toml: doors[0].open: unknown key (allowed: box, polygon, polyline, shut, thickness)",
        ),
        (
            {"box": {"center": [39.5, 20.0], "size": [2.0, 4.0]}, "shut": []},
            f"f.toml: doors[0].box: point (40.5, 18.0) {OUTSIDE}",
        ),
        (
            {"polyline": [[20.0, 1.0], [20.0, 41.0]], "shut": []},
            f"f.toml: doors[0].polyline[1]: point (20.0, 41.0) {OUTSIDE}",
        ),
        (
            {"box": {"center": [20.0, 20.0], "size": [4.0]}, "shut": []},
            "f.toml: doors[0].box.size: expected 2 positive numbers, got [4.0]",
        ),
    ],
    ids=[
        "no shut",
        "no shape",
        "two shapes",
        "thickness",
        "unknown",
        "outside",
        "line out",
        "size",
    ],
)
def test_a_door_is_read_as_a_wall_is(door: dict[str, Any], expected: str) -> None:
    assert problems(scenario_with([door])) == [expected]


def test_doors_must_be_an_array_of_tables() -> None:
    assert problems(scenario_with({"box": BOX})) == [
        "f.toml: doors: expected an array of tables ([[doors]])"
    ]


def test_a_start_inside_a_door_shut_at_t_0_is_refused_and_one_that_shuts_later_is_not() -> None:
    over = {"box": {"center": [5.0, 5.0], "size": [2.0, 4.0]}}
    assert problems(scenario_with([{**over, "shut": [[0.0, 1.0]]}])) == [
        "f.toml: follower.position: the follower at (5.0, 5.0) starts overlapping doors[0], "
        "shut at t = 0"
    ]
    player = {"box": {"center": [35.0, 35.0], "size": [2.0, 4.0]}, "shut": [[0.0, math.inf]]}
    assert problems(scenario_with([player])) == [
        "f.toml: player.position: the player at (35.0, 35.0) starts overlapping doors[0], "
        "shut at t = 0"
    ]
    assert parse_scenario(scenario_with([{**over, "shut": [[0.5, 1.0]]}])).doors


WALKER = {"position": [35.0, 35.0], "path": [[20.0, 35.0], [5.0, 35.0]], "speed": 3.0}
ACROSS = {"box": {"center": [20.0, 35.0], "size": [1.0, 4.0]}}  # x 19.5-20.5 on its way


@pytest.mark.parametrize(
    ("shut", "walks_into"),
    [
        # At 3 units/s the disc (radius 0.5) reaches x = 21 at t = 14/3 s and clears
        # x = 19 at t = 16/3 s.
        ([[0.5, 100.0]], 4.667),  # shut before it comes: it walks into it
        ([[0.5, 1.0]], None),  # open again long before
        ([[4.5, 10.0]], 4.667),  # shuts just before it comes
        ([[4.8, 10.0]], None),  # due while it is in the doorway: waits till it is through
        ([[5.0, 10.0]], None),
        ([[5.4, 10.0]], None),  # through already
        ([[0.0, 4.6], [4.6, 10.0]], 4.667),  # two intervals that touch: shut throughout
    ],
)
def test_a_player_who_walks_into_a_shut_door_is_refused_with_the_time(
    shut: list[list[float]], walks_into: float | None
) -> None:
    raw = scenario_with([{**ACROSS, "shut": shut}], player=WALKER)
    if walks_into is None:
        assert parse_scenario(raw).doors
        return
    assert problems(raw) == [
        f"f.toml: doors[0].shut: the player walks into doors[0] at t = {walks_into:.3f} s while "
        "it is shut (a scripted player is not stopped by doors: change its path, its delay "
        "or the intervals)"
    ]


def test_a_looping_player_is_followed_round_its_loop_even_in_a_long_episode() -> None:
    # A loop of 65.4 units at 3 units/s (21.8 s a round) in an episode of 10^5 s: the
    # check looks at one round of a stretch, not at 6 million steps.
    walker = {**WALKER, "path": [[20.0, 35.0], [5.0, 35.0], [5.0, 30.0]], "loop": True}
    long = {"name": "t", "size": [40.0, 40.0], "time_limit": 1.0e5}
    raw = scenario_with([{**ACROSS, "shut": [[30.0, math.inf]]}], player=walker, scenario=long)
    found = problems(raw)
    assert len(found) == 1 and "walks into doors[0] at t = 38.533 s" in found[0]
    away = {"box": {"center": [20.0, 10.0], "size": [1.0, 4.0]}, "shut": [[30.0, math.inf]]}
    assert parse_scenario(scenario_with([away], player=walker, scenario=long)).doors


def test_a_thin_door_is_judged_by_the_substep_limit_under_its_own_key() -> None:
    thin = {"box": {"center": [20.0, 20.0], "size": [1e-9, 4.0]}, "shut": [[0.5, 1.0]]}
    (found,) = problems(scenario_with([thin]))
    assert found.startswith(
        "f.toml: doors[0].box.size: too thin: the door's smaller side is 1e-09 units; at this "
        "world's speeds and dt it must be at least 0.000163 units"
    )
    s = parse_scenario(
        scenario_with([{"polyline": [[20, 1], [20, 9]], "thickness": 0.2, "shut": []}])
    )
    assert [f.half_width for f in features(s) if f.kind == "door"] == [pytest.approx(0.1)]


def test_a_written_level_with_doors_loads_back_the_same() -> None:
    raw = scenario_with(
        [
            {"box": BOX, "shut": [[1.0, 2.5], [3.0, math.inf]]},
            {"polyline": [[10.0, 1.0], [10.0, 3.0]], "thickness": 0.5, "shut": []},
        ]
    )
    text = to_toml(raw)
    assert "shut = [[1.0, 2.5], [3.0, inf]]" in text
    again = parse_scenario(tomllib.loads(text), "again.toml")
    assert again.doors == parse_scenario(raw).doors
    assert again.level == Level(again.size, (), again.doors, ())


def test_check_says_what_is_wrong_and_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "doors.toml"
    path.write_text(to_toml(scenario_with([{"box": BOX, "shut": [[2.0, 1.0]]}])), encoding="utf-8")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: doors[0].shut[0]: the end must be after the start, got [2, 1]" in err
    assert load_scenario(path, ["doors[0].shut=[[1.0, 2.0]]"]).doors[0].shut == ((1.0, 2.0),)
