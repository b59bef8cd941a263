"""Doors in the world and the episode (format v1.5): a shut door is a wall in the
physics, the tunnelling check, the sensing queries, the contacts and the planners'
level; an open one is not there; a door does not shut onto a body; the episode shuts
and opens them on schedule, tells the planners, and records them in the trace."""

from __future__ import annotations

import csv
import io
import itertools
import math
from typing import Any

import numpy as np
import pytest

from pathfollow.base.geometry import segments_intersect
from pathfollow.episode.metrics import Recorder
from pathfollow.episode.runner import Episode, run_episode
from pathfollow.model.level import Level
from pathfollow.model.scenario import Scenario, load_scenario
from pathfollow.nav.distance_field import wall_distance_field
from pathfollow.sim.world import World
from pathfollow.testing import audit_trace

from helpers import scenario_from

# A wall across the world at x = 20 with a doorway at y 18-22 that the door closes.
WALL = [
    {"polyline": [[20.0, 0.0], [20.0, 18.0]], "thickness": 1.0},
    {"polyline": [[20.0, 22.0], [20.0, 40.0]], "thickness": 1.0},
]
DOOR = {"box": {"center": [20.0, 20.0], "size": [1.0, 4.0]}}  # x 19.5-20.5, y 18-22


def doorway(shut: list[list[float]], follower: list[float] | None = None, **more: Any) -> Scenario:
    return scenario_from(
        walls=WALL,
        doors=[{**DOOR, "shut": shut}],
        follower={"position": follower or [17.0, 20.0]},
        **more,
    )


def drive(ep: Episode, command: tuple[float, float], steps: int) -> None:
    for _ in range(steps):
        ep.step(commands=[command])


# ----------------------------------------------------------------------------- world


def test_a_shut_door_is_a_wall_and_an_open_one_is_not_there() -> None:
    world = World(doorway([[0.0, math.inf]]))
    assert world.doors_shut == (True,)
    for _ in range(120):  # 2 s at 5 units/s toward the door, 2.5 units away
        world.step((5.0, 0.0))
    x, _ = world.follower_pose(0)[0]
    assert x < 19.5 and x == pytest.approx(19.0, abs=0.1)  # pressed against its face
    assert world.wall_contacts == 1
    assert not world.clear_path((17.0, 20.0), (23.0, 20.0))
    assert not world.line_of_sight((17.0, 20.0), (23.0, 20.0))
    assert world.clearance((18.5, 20.0)) == pytest.approx(1.0)

    open_world = World(doorway([]))
    assert open_world.doors_shut == (False,)
    for _ in range(120):
        open_world.step((5.0, 0.0))
    assert open_world.follower_pose(0)[0][0] > 25.0  # straight through the doorway
    assert open_world.clear_path((17.0, 20.0), (23.0, 20.0))
    assert open_world.wall_contacts == 0


def test_the_door_s_contacts_and_penetration_name_it() -> None:
    world = World(doorway([[0.0, math.inf]], follower=[18.5, 20.0]))
    world.follower_bodies[0].position = (19.2, 20.0)  # 0.2 into the door's face at x = 19.5
    world.step((0.0, 0.0))
    assert world.step_penetration == pytest.approx(0.2, abs=0.02)
    assert world.step_penetration_label == "doors[0]"
    assert world.shape_labels and "doors[0]" in world.shape_labels.values()


def test_a_crossing_of_a_shut_door_is_tunnelling_and_of_an_open_one_is_not() -> None:
    scenario = doorway([[0.0, 1.0]])
    world = World(scenario)
    vec = world.follower_bodies[0].position.__class__
    across = [vec(18.0, 20.0), vec(22.0, 20.0)]
    assert world._tunnelled(across)
    assert world._tunnelled([vec(18.0, 20.0), vec(20.0, 20.0)])  # ends inside it
    assert world.set_doors((False,)) and world.doors_shut == (False,)
    assert not world._tunnelled(across)
    assert world.clear_path((17.0, 20.0), (23.0, 20.0))
    assert world.set_doors((True,)) and world._tunnelled(across)
    assert not world.set_doors((True,))  # nothing to change


@pytest.mark.parametrize("who", ["follower", "player"])
def test_a_door_waits_while_a_body_is_in_its_doorway(who: str) -> None:
    """Due to shut while a disc overlaps it, the door stays open; it shuts at the first
    step at which the doorway is clear."""
    inside = [20.3, 20.0]  # the disc overlaps the door (x 19.5-20.5)
    if who == "follower":
        scenario = doorway([[0.5, math.inf]], follower=inside)
        move: tuple[float, float] = (5.0, 0.0)
    else:
        scenario = doorway(
            [[0.5, math.inf]],
            player={
                "position": inside,
                "path": [[23.0, 20.0], [26.0, 20.0]],
                "delay": 1.0,
                "speed": 2.0,
            },
        )
        move = (0.0, 0.0)
    ep = Episode.start(scenario, "direct", 0, record_trace=True)
    world = ep.world
    drive(ep, (0.0, 0.0), 60)  # 1 s: due since 0.5 s, still open
    assert world.doors_shut == (False,) and ep.level_changes == 0
    shut_at = None
    for _ in range(120):
        ep.step(commands=[move])
        if shut_at is None and world.doors_shut == (True,):
            shut_at = world.t
            p = world.follower_pose(0)[0] if who == "follower" else world.player_position
            # It shut at the start of this step, when the body was where the last step
            # left it, clear of the door by its radius.
    assert shut_at is not None and ep.level_changes == 1
    rows = ep.recorder.rows
    column = ep.recorder.columns.index("door0_shut")
    first = next(k for k, row in enumerate(rows) if row[column] == 1.0)
    x_before = rows[first - 1][3] if who == "follower" else rows[first - 1][1]
    radius = 0.5
    assert x_before - radius >= 20.5 - 1e-9  # clear when it shut
    assert rows[first - 2][3 if who == "follower" else 1] - radius < 20.5  # not one step sooner
    assert p[0] > 20.5


def test_a_driven_player_is_kept_out_of_a_shut_door() -> None:
    scenario = doorway([[0.0, math.inf]], player={"position": [23.0, 20.0], "speed": 2.0})
    world = World(scenario)
    world.drive_player((-2.0, 0.0))
    for _ in range(120):  # 2 s toward the door's face at x = 20.5
        world.step((0.0, 0.0))
    assert world.player_position[0] - scenario.player.radius >= 20.5 - 0.05
    world.set_doors((False,))
    for _ in range(120):
        world.step((0.0, 0.0))
    assert world.player_position[0] < 20.0  # open: through it


# ----------------------------------------------------------------------------- episode


def test_the_episode_shuts_and_opens_the_door_on_schedule_and_tells_the_planners() -> None:
    scenario = doorway([[0.5, 1.0]], follower=[10.0, 10.0])
    ep = Episode.start(scenario, "astar", 0, record_trace=True, stop_on_reach=False)
    states, levels = [], []
    while ep.world.t < 1.5:
        ep.step()
        states.append(ep.world.doors_shut[0])
        levels.append(ep.level)
    dt = scenario.dt
    shut_steps = [k for k, s in enumerate(states) if s]  # step k ran from t = k dt
    assert shut_steps == [k for k in range(len(states)) if 0.5 <= k * dt < 1.0]
    assert ep.level_changes == 2
    shut_level = scenario.level.with_shut((True,))
    assert levels[shut_steps[0]] == shut_level == scenario.level.at(0.7)
    assert len(shut_level.walls) == 3 and shut_level.doors == ()
    assert levels[-1] == scenario.level.at(0.0) == Level(scenario.size, scenario.walls, (), ())
    assert np.array_equal(ep.flock.field.values, wall_distance_field(ep.level).values)
    # The trace: a column for the door, 1.0 in each row whose step it was shut in.
    rows = ep.recorder.rows
    column = ep.recorder.columns.index("door0_shut")
    assert ep.recorder.columns[-1] == "door0_shut"
    assert [k for k, row in enumerate(rows) if row[column] == 1.0] == [k + 1 for k in shut_steps]
    frame = ep.frame()
    assert frame.doors == (False,)


def test_a_world_without_doors_keeps_its_trace_columns() -> None:
    recorder = run_episode(load_scenario("doorway"), "direct", 0, record_trace=True)[1]
    assert not [c for c in recorder.columns if c.startswith("door")]
    assert Recorder(True, 1).columns == recorder.columns


def test_a_door_episode_is_deterministic() -> None:
    scenario = doorway([[0.3, 0.9], [1.2, math.inf]], follower=[10.0, 20.0])
    traces = [
        run_episode(scenario, "pf", 3, record_trace=True, stop_on_reach=False)[1].trace_csv()
        for _ in range(2)
    ]
    assert traces[0] == traces[1]
    assert "door0_shut" in traces[0].splitlines()[0]


def _trace(rows: list[tuple[float, ...]], shut: float | None) -> str:
    """A trace CSV of follower 0 at (x, 20) per row, its door column `shut` (None: none)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    header = ["t", "player_x", "player_y", "follower0_x", "follower0_y", "follower0_vx"]
    header += ["follower0_vy", "command0_x", "command0_y", "penetration0"]
    writer.writerow(header + (["door0_shut"] if shut is not None else []))
    for t, x in rows:
        row = [t, 35.0, 35.0, x, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        writer.writerow([repr(v) for v in row] + ([repr(shut)] if shut is not None else []))
    return out.getvalue()


def test_the_audit_counts_a_crossing_of_a_shut_door(tmp_path: Any) -> None:
    scenario = doorway([[0.0, math.inf]])
    dt = scenario.dt
    steps = [(k * dt, 18.0 + 0.05 * k) for k in range(81)]  # 18 -> 22 across the door
    for shut, tunnels in ((1.0, True), (0.0, False)):
        path = tmp_path / f"t{shut}.csv"
        path.write_text(_trace(steps, shut), encoding="utf-8")
        audit = audit_trace(scenario, path)
        assert (audit.tunnel_steps > 0) is tunnels, (shut, audit)
        assert (audit.penetration_into == "doors[0]") is tunnels
    # Without the column the schedule says: shut from t = 0 on.
    path = tmp_path / "schedule.csv"
    path.write_text(_trace(steps, None), encoding="utf-8")
    assert audit_trace(scenario, path).tunnel_steps > 0
    assert audit_trace(doorway([]), path).tunnel_steps == 0


# ----------------------------------------------------------------------------- door_shuts

# The bundled door_shuts: the door (x 19.5-20.5, y 17-23) on the straight way shuts at
# 1.5 s, when the follower is about 6 units short of it, and opens at 8 s; the long way
# round goes through the gap at y 33-37 of the same dividing wall at x = 20.
PLANNERS = {"pf": 10.0, "astar": 10.0, "astar-orca": 10.0, "dpc": 14.0}  # s to reach, at most
DOOR_LINE = ((20.0, 17.0), (20.0, 23.0))  # the door's centre line


@pytest.mark.parametrize("name", PLANNERS)
def test_each_planner_turns_away_from_the_shut_door_and_goes_round(name: str) -> None:
    if name == "astar-orca":
        pytest.importorskip("pyrvo", reason="astar-orca needs the optional orca extra")
    scenario = load_scenario("door_shuts")
    result, recorder = run_episode(scenario, name, 0, record_trace=True)
    assert result.reached and result.time_to_target is not None
    assert result.time_to_target <= PLANNERS[name]
    assert not result.tunnelled and result.max_penetration <= 0.1
    audit = audit_trace(scenario, recorder)
    assert audit.tunnel_steps == 0 and audit.max_penetration <= 0.1
    columns = recorder.columns
    x, y, door = (columns.index(c) for c in ("follower0_x", "follower0_y", "door0_shut"))
    rows = recorder.rows
    dt = scenario.dt
    # The door was shut in the step of every row whose step started in [1.5, 8) s: it
    # never had to wait, the follower being far from it at 1.5 s.
    shut_rows = [k for k, row in enumerate(rows) if row[door] == 1.0]
    assert shut_rows == [k for k in range(1, len(rows)) if 1.5 <= (k - 1) * dt < 8.0]
    # Its centre never crossed the door's line in a step the door was shut in ...
    for before, after in itertools.pairwise(rows):
        if after[door] == 1.0:
            assert not segments_intersect(
                (before[x], before[y]), (after[x], after[y]), *DOOR_LINE
            ), (name, after[0])
    # ... and it went round: it crossed the dividing wall once, through the gap.
    crossings = [
        (before[y] + after[y]) / 2.0
        for before, after in itertools.pairwise(rows)
        if (before[x] - 20.0) * (after[x] - 20.0) < 0.0
    ]
    assert len(crossings) == 1 and 33.0 < crossings[0] < 37.0, crossings
    # It was heading for the door when it shut (the straight way) and turned at once or
    # soon after, so the door's shutting is what sent it round.
    at_shut = rows[round(1.5 / dt)]
    assert at_shut[y] == pytest.approx(20.0, abs=0.5) and 12.0 < at_shut[x] < 19.0


# ----------------------------------------------------------------------------- drawing


def _pixel(renderer: Any, world: tuple[float, float]) -> int:
    w, h = renderer.size
    return renderer.indexed_bytes()[
        int(h - world[1] * renderer.scale) * w + int(world[0] * renderer.scale)
    ]


def test_the_pictures_draw_a_shut_door_filled_and_an_open_one_as_an_outline() -> None:
    from pathfollow.viz.palette import Ink
    from pathfollow.viz.raster import Renderer

    scenario = load_scenario("door_shuts")
    ep = Episode.start(scenario, "astar", 0, trail_every=1)
    renderer = Renderer(scenario, scale=10.0)
    frames = {}
    while ep.world.t < 3.0:
        ep.step()
        frames.setdefault(ep.world.doors_shut, ep.frame())
    assert set(frames) == {(False,), (True,)}
    centre, edge = (20.0, 20.0), (19.55, 20.0)  # the door's middle, and just inside its face
    renderer.draw(frames[(True,)])
    assert _pixel(renderer, centre) == Ink.DOOR and _pixel(renderer, edge) == Ink.DOOR
    renderer.draw(frames[(False,)])
    assert _pixel(renderer, centre) == Ink.BACKGROUND
    w, h = renderer.size
    column = int(19.5 * renderer.scale)  # the outline of its face at x = 19.5
    rows = range(int(h - 22.5 * renderer.scale), int(h - 17.5 * renderer.scale))
    indices = renderer.indexed_bytes()
    assert sum(indices[y * w + column] == Ink.DOOR for y in rows) >= 40
    assert _pixel(renderer, (20.0, 10.0)) == Ink.WALL  # the walls stay as they are


def test_the_lower_bound_takes_every_door_open() -> None:
    from pathfollow.experiments.lower_bound import lower_bound_time

    scenario = load_scenario("door_shuts")
    bound = lower_bound_time(scenario)  # straight through the doorway, to the reach disc
    assert bound is not None and bound == pytest.approx((34.0 - 6.0 - 1.5) / 5.0, abs=0.05)
    always = load_scenario("door_shuts", ["doors[0].shut=[[0.0, inf]]"])
    assert lower_bound_time(always) == bound  # a bound, whatever the door does
