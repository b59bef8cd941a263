"""A squad of followers (scenario format v1.1, `[[followers]]`): loading, reaching the
player in every bundled scenario without tunnelling or overlapping, per-follower
metrics, determinism, and drawing each follower in its own colour."""

from __future__ import annotations

import copy
import importlib.util
import itertools
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pathfollow.episode.runner import run_episode
from pathfollow.model.scenario import (
    BUNDLED_DIR,
    Scenario,
    ScenarioError,
    bundled_scenarios,
    load_scenario,
    parse_scenario,
)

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
    assert len(scenario.followers) == 4
    single = load_scenario(bundled_scenarios()[0])  # [follower]: the squad of one
    assert len(single.followers) == 1
    assert single.followers[0].position == scenario.followers[0].position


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
        for f, o in zip(scenario.followers, offsets, strict=True)
    ]
    assert min(spread) > 0.6  # none started in its slot


def test_squads_are_deterministic() -> None:
    scenario = squad(Path("scenarios/complex.toml"))
    _, a = run_episode(scenario, "pf", 2, record_trace=True)
    _, b = run_episode(scenario, "pf", 2, record_trace=True)
    assert a.rows == b.rows and len(a.rows[0]) == len(a.columns) == 10 + 3 * 7


def test_each_follower_has_its_own_colour() -> None:
    from pathfollow.episode.frame import Frame
    from pathfollow.viz.palette import Ink
    from pathfollow.viz.raster import Renderer

    scenario = squad(Path("scenarios/moving.toml"))
    r = Renderer(scenario, 10.0, overlays=frozenset())
    positions = [f.position for f in scenario.followers]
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
    assert inks[0] == Ink.FOLLOWER and inks[1] == Ink.SQUAD_1


# ----------------------------------------------------------------------------- mixed squads

ORCA_OR_DPC = "astar-orca" if importlib.util.find_spec("pyrvo") else "dpc"
MIXED = f"""
[scenario]
name = "mixed"
size = [30.0, 20.0]
time_limit = 20.0

[player]
position = [25.0, 5.0]

[[walls]]
polyline = [[15.0, 0.0], [15.0, 14.0]]
thickness = 0.3

[[followers]]
position = [4.0, 5.0]
controller = "pf"

[[followers]]
position = [4.0, 8.0]
radius = 0.3
max_speed = 8.0
controller = "astar"
offset = [0.0, 2.5]

[[followers]]
position = [6.5, 5.0]
radius = 0.1
max_speed = 30.0
controller = "{ORCA_OR_DPC}"
offset = [-2.5, 0.0]
"""
PUSHER = """
[[followers]]
position = [12.0, 5.0]
radius = 0.05
max_speed = 60.0
controller = "direct"
"""


def test_substeps_serve_the_tiniest_fastest_member() -> None:
    from pathfollow.model.substeps import required_substeps
    from pathfollow.sim.world import World

    squad = parse_scenario(tomllib.loads(MIXED + PUSHER), "mixed.toml")
    head, lead, *_ = MIXED.split("[[followers]]")
    alone = parse_scenario(tomllib.loads(head + "[[followers]]" + lead), "lead.toml")
    world = World(squad)
    # 0.05-unit member at 60 units/s against a 30 units/s mate: 90 units/s closing,
    # 0.0125 units per substep at most, so 120 substeps at dt 1/60.
    assert world.substeps == required_substeps(squad) == 120
    assert World(alone).substeps < world.substeps
    assert len(world.clearance_sets) == 4  # one set of grown copies per distinct radius


def test_a_mixed_squad_runs_through_run_with_every_output(tmp_path: Path) -> None:
    """Each follower with its own controller, radius and speed, one of them tiny and
    fast and pushing into a wall; every output works and an independent audit of
    each follower's trace columns finds no tunnelling and penetration within 0.1."""

    from pathfollow.cli.main import main
    from pathfollow.testing import audit_trace

    path = tmp_path / "mixed.toml"
    path.write_text(MIXED + PUSHER + "\n[expect]\nreached = false\n")
    trace, gif, frames = tmp_path / "t.csv", tmp_path / "m.gif", tmp_path / "frames"
    argv = [
        "run", str(path), "--json", "--trace", str(trace), "--gif", str(gif),
        "--frames", str(frames), "--time-limit", "4", "--fps", "5", "--scale", "8",
    ]  # fmt: skip
    assert main(argv) == 0
    scenario = load_scenario(path)
    header = trace.read_text().splitlines()[0].split(",")
    assert {"follower3_x", "follower3_vx", "command3_x", "penetration3"} <= set(header)
    audit = audit_trace(scenario, trace)
    assert audit.tunnel_steps == 0 and audit.max_penetration <= 0.1, audit
    assert gif.stat().st_size > 0 and len(list(frames.glob("frame_*.png"))) >= 20
    rows = [r.split(",") for r in trace.read_text().splitlines()[1:]]
    pusher_x = [float(r[header.index("follower3_x")]) for r in rows]
    assert max(pusher_x) > 14.0, "the pusher never reached the wall"  # wall face at 14.85
    assert max(pusher_x) < 15.0 - 0.15 - 0.05 + 0.1  # and never sank past the tolerance


def test_a_mixed_squad_is_one_plugin_case_each_with_its_own_controller() -> None:
    from pathfollow.testing import cases, run_checked

    scenario = parse_scenario(tomllib.loads(MIXED), "mixed.toml")
    (case,) = cases(scenario)
    assert case.label == f"pf+astar+{ORCA_OR_DPC}" and case.controller is None
    assert "each follower its own controller" in case.describe(scenario)
    checked = run_checked(scenario, case.controller, case.seed)
    assert not checked.failures, checked.message()
    late = run_checked(scenario, case.controller, case.seed, max_time=0.5)
    assert "reached after" in late.message() and late.controller == case.label
    assert [f["controller"] for f in checked.result.followers] == ["pf", "astar", ORCA_OR_DPC]
    assert all(f["reached"] for f in checked.result.followers)
    # expect.controllers overrides every follower, and says so
    forced = parse_scenario(
        tomllib.loads(MIXED + '\n[expect]\ncontrollers = ["astar"]\n'), "mixed.toml"
    )
    (case,) = cases(forced)
    assert case.label == "astar" and "for all 3 followers" in case.describe(forced)
    result, _ = run_episode(forced, case.controller, case.seed)
    assert [f["controller"] for f in result.followers] == ["astar"] * 3


@pytest.mark.parametrize("member", [0, 2])
def test_a_world_past_the_substep_cap_is_refused(member: int) -> None:
    raw = tomllib.loads(MIXED)
    raw["followers"][member]["max_speed"] = 1e6
    with pytest.raises(ScenarioError) as info:
        parse_scenario(raw, "fast.toml")
    (problem,) = info.value.problems
    assert problem.key == f"followers[{member}].max_speed"
    assert "4096" in problem.reason


def test_big_squad_spacing_screens_pairs_without_changing_a_bit() -> None:
    """From NEAR_PAIRS_FROM followers on, keep_apart screens pairs with numpy: its
    commands must equal the all-pairs loop's bit for bit, step after step, in a packed
    squad of 16 whose mates keep coming within spacing of each other."""
    from pathfollow.episode.runner import Episode
    from pathfollow.episode.spacing import NEAR_PAIRS_FROM, SPACING, keep_apart

    raw = tomllib.loads((BUNDLED_DIR / "moving.toml").read_text())
    raw.pop("vary")  # a packed squad has no room for drawn starts
    base = raw.pop("follower")
    raw["followers"] = [
        {**copy.deepcopy(base), "position": [4.0 + 1.3 * (k % 4), 4.0 + 1.3 * (k // 4)]}
        for k in range(16)
    ]
    assert len(raw["followers"]) >= NEAR_PAIRS_FROM
    ep = Episode.start(parse_scenario(raw, "squad16"), "pf", 0)
    world = ep.world
    squad_ = world.scenario.followers

    def all_pairs(commands: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out = [list(c) for c in commands]
        p = world.follower_positions()
        for i in range(len(p)):
            for j in range(i):
                d = math.hypot(p[i][0] - p[j][0], p[i][1] - p[j][1])
                touch = squad_[i].radius + squad_[j].radius
                if d >= touch + SPACING or d < 1e-12:
                    continue
                k = 0.5 * min(squad_[i].max_speed, squad_[j].max_speed)
                k *= min(1.0, (touch + SPACING - d) / SPACING)
                ux, uy = (p[i][0] - p[j][0]) / d * k, (p[i][1] - p[j][1]) / d * k
                out[i][0] += ux
                out[i][1] += uy
                out[j][0] -= ux
                out[j][1] -= uy
        return [(c[0], c[1]) for c in out]

    pushed = 0
    for _ in range(120):
        raw_commands = [ep.command_of(c, ep.observe(i)) for i, c in enumerate(ep.controllers)]
        screened = keep_apart(raw_commands, world)
        assert screened == all_pairs(raw_commands)
        pushed += screened != raw_commands
        ep.step(commands=screened)
    assert pushed > 10, "the mates never came within spacing: the comparison proved little"
