"""A squad of followers (scenario format v1.1, `[[followers]]`): loading, reaching the
player in every bundled scenario without tunnelling or overlapping, per-follower
metrics, determinism, and drawing each follower in its own colour."""

from __future__ import annotations

import copy
import itertools
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pathfollow.episode.runner import run_episode
from pathfollow.model.scenario import Scenario, ScenarioError, bundled_scenarios, parse_scenario

CONTACT_BOUND = 0.1  # units: deepest allowed overlap, follower with follower
OFFSETS = [(0.0, 0.0), (1.3, 0.0), (0.0, 1.3), (1.3, 1.3)]  # units, a 2 x 2 block


def squad_raw(path: Path, offsets: list[tuple[float, float]] | None = None) -> dict[str, Any]:
    """The bundled file with its [follower] turned into four [[followers]] beside it."""
    raw = tomllib.loads(path.read_text())
    base = raw.pop("follower")
    x, y = base["position"]
    for sx, sy in itertools.product((1, -1), (1, -1)):
        raw["followers"] = [
            {**copy.deepcopy(base), "position": [x + sx * dx, y + sy * dy]} for dx, dy in OFFSETS
        ]
        if offsets is not None:
            for f, off in zip(raw["followers"], offsets, strict=True):
                f["offset"] = list(off)
        try:
            parse_scenario(raw, str(path))
        except ScenarioError:
            continue
        return raw
    raise AssertionError(f"no room for a 2 x 2 squad beside the follower of {path.name}")


def squad(path: Path) -> Scenario:
    return parse_scenario(squad_raw(path), str(path))


def test_followers_table_loads() -> None:
    scenario = squad(bundled_scenarios()[0])
    assert len(scenario.squad) == 4 and scenario.follower == scenario.squad[0]


@pytest.mark.parametrize(
    ("change", "key", "fragment"),
    [
        (lambda r: r.update(follower={"position": [1.0, 1.0]}), "follower", "not both"),
        (lambda r: r.pop("followers"), "follower", "required"),
        (lambda r: r["followers"][1].update(postion=[1.0, 1.0]), "followers[1].postion", "unknown"),
        (lambda r: r["followers"][2].update(offset=[1.0]), "followers[2].offset", "2 finite"),
        (
            lambda r: r["followers"][3].update(position=r["followers"][0]["position"]),
            "followers[3].position",
            "overlapping followers[0]",
        ),
        (lambda r: r.update(followers=[]), "followers", "non-empty"),
    ],
)
def test_bad_squads_are_rejected(change: Any, key: str, fragment: str) -> None:
    raw = squad_raw(Path("scenarios/moving.toml"))
    change(raw)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(raw, "squad.toml")
    problems = {p.key: p.reason for p in info.value.problems}
    assert key in problems and fragment in problems[key], problems


@pytest.mark.parametrize("path", bundled_scenarios(), ids=[p.stem for p in bundled_scenarios()])
def test_a_squad_of_four_reaches_the_player(path: Path) -> None:
    scenario = squad(path)
    result, _ = run_episode(scenario, "pf", 0)
    assert result.reached, [f["final_distance"] for f in result.followers]
    assert not result.tunnelled and result.max_penetration <= 0.1
    assert result.max_follower_overlap <= CONTACT_BOUND
    assert len(result.followers) == 4 and all(f["reached"] for f in result.followers)
    # reached means all of them: the squad's time is the last follower's arrival or later
    last = max(f["time_to_target"] for f in result.followers)
    assert result.time_to_target is not None and result.time_to_target >= last
    assert result.path_length == pytest.approx(sum(f["path_length"] for f in result.followers))


def test_formation_slots_are_targets() -> None:
    offsets = [(-2.0, -2.0), (2.0, -2.0), (-2.0, 2.0), (2.0, 2.0)]
    raw = squad_raw(Path("scenarios/moving.toml"), offsets)
    for f in raw["followers"]:
        f["reach_distance"] = 0.6
    scenario = parse_scenario(raw, "slots.toml")
    result, _ = run_episode(scenario, "pf", 0)
    assert result.reached
    # final_distance is to each follower's own slot, so all four ended in formation
    assert all(f["final_distance"] <= 0.6 for f in result.followers)
    px, py = scenario.player.position
    spread = [
        math.dist(f.position, (px + o[0], py + o[1]))
        for f, o in zip(scenario.squad, offsets, strict=True)
    ]
    assert min(spread) > 0.6  # none started in its slot


def test_squads_are_deterministic() -> None:
    scenario = squad(Path("scenarios/complex.toml"))
    _, a = run_episode(scenario, "pf", 2, record_trace=True)
    _, b = run_episode(scenario, "pf", 2, record_trace=True)
    assert a.rows == b.rows and len(a.rows[0]) == len(a.columns) == 10 + 6


def test_each_follower_has_its_own_colour() -> None:
    from pathfollow.episode.frame import Frame
    from pathfollow.viz import render

    scenario = squad(Path("scenarios/moving.toml"))
    r = render.Renderer(scenario, 10.0, overlays=frozenset())
    positions = [f.position for f in scenario.squad]
    r.draw(
        Frame(
            t=0.0,
            player=scenario.player.position,
            follower=positions[0],
            obstacles=tuple(ob.path[0] for ob in scenario.obstacles),
            trail=(),
            reached=False,
            others=tuple(positions[1:]),
        )
    )
    w, h = r.size
    pixels = np.frombuffer(r.indexed_bytes(), dtype=np.uint8).reshape(h, w)
    inks = [int(pixels[round(h - y * 10.0), round(x * 10.0)]) for x, y in positions]
    assert len(set(inks)) == 4, inks
    assert inks[0] == render.Ink.FOLLOWER and inks[1] == render.Ink.SQUAD_1
