"""Testing API for users' own tests: run an episode, check expectations, audit a trace.

`run_and_check` runs a scenario and raises `AssertionError` with a readable message
when an expectation fails ("reached after 14.20 s, expected <= 12.0 s"; "penetration
0.310 units at t=3.47 s into walls[2], expected <= 0.1"). The pytest plugin
(pytest_plugin.py) turns each scenario x controller x seed of an `[expect]` table
(format v1.2) into a test item built on it.

`audit_trace` judges a trace by plain geometry, independent of the physics engine's own
contact report, in the spirit of the collision tests of physics engines that check a
solver against an analytic reference: at every row the follower disc is measured
against every wall piece, the world's boundary, and every moving obstacle placed where
its script puts it at that time; between rows the centre's chord is tested against the
walls' solids (tunnelling is the centre touching a wall's solid, or ending inside an
obstacle). It reads a `Recorder` or a trace CSV written by `pathfollow run --trace`.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pathfollow.base.geometry import Piece, Vec, detour_lower_bound
from pathfollow.episode.metrics import EpisodeResult, Recorder, door_column, follower_columns
from pathfollow.episode.runner import FrameOptions, run_episode
from pathfollow.experiments.worlds import resolve_world
from pathfollow.model.controller_names import controller_names_for, squad_label
from pathfollow.model.scenario import Expect, Scenario
from pathfollow.model.vary import draw

DEFAULT_EXPECT = Expect()


# ----------------------------------------------------------------------------- geometry


def solid_pieces(
    scenario: Scenario, obstacle_positions: Sequence[Vec] | None
) -> list[tuple[str, Piece]]:
    """Wall pieces, plus obstacle footprints when their positions are given."""
    pieces: list[tuple[str, Piece]] = [(f"walls[{i}]", p) for i, p in scenario.wall_pieces()]
    if obstacle_positions is None:
        return pieces
    for i, (ob, at) in enumerate(zip(scenario.obstacles, obstacle_positions, strict=True)):
        pieces.append((f"obstacles[{i}]", ob.shape.footprint(at)))
    return pieces


def _first_hit(pieces: Sequence[tuple[str, Piece]], before: Vec, after: Vec) -> str | None:
    """The first piece whose solid the segment before-after touches."""
    return next((k for k, piece in pieces if piece.distance_to_segment(before, after) <= 0.0), None)


AUDIT_TOLERANCE = 0.1  # units: overlap granted before a sampled path counts as "through"


def step_reach(scenario: Scenario, dt: float) -> float:
    """Units any follower can travel in `dt`: the fastest follower plus the fastest
    obstacle (a kinematic obstacle can carry a follower along), with 1 % slack."""
    fastest = max(f.max_speed for f in scenario.followers)
    carried = max((ob.speed for ob in scenario.obstacles), default=0.0)
    return (fastest + carried) * dt * 1.01 + 1e-9


def _passed_through(
    pieces: Sequence[tuple[str, Piece]], before: Vec, after: Vec, radius: float, reach: float
) -> str | None:
    """The piece the follower centre went through between two samples, if any.

    A chord that meets a piece is not proof on its own: a fast follower that slides
    round a corner within one sampled step cuts the corner with its chord. It went
    through only when every path that keeps its disc (less AUDIT_TOLERANCE) off the
    piece is longer than it can travel in the step (`detour_lower_bound`).
    """
    clearance = max(0.0, radius - AUDIT_TOLERANCE)
    for label, piece in pieces:
        if piece.distance_to_segment(before, after) > 0.0:
            continue
        if piece.distance_to_segment(before, before) <= 0.0:
            return label  # the centre sat inside the solid
        if piece.distance_to_segment(after, after) <= 0.0:
            return label
        # A sample deeper than the tolerance (reported as penetration) lies inside the
        # grown hull; the bare piece still bounds the detour.
        detour = detour_lower_bound(before, after, piece, clearance)
        if detour == 0.0:
            detour = detour_lower_bound(before, after, piece, 0.0)
        if detour > reach:
            return label
    return None


def centre_hits(
    scenario: Scenario, before: Vec, after: Vec, dt: float | None = None, follower: int = 0
) -> str | None:
    """The wall follower `follower`'s centre went through moving from before to after
    in one step of `dt` (default the scenario's)."""
    reach = step_reach(scenario, scenario.dt if dt is None else dt)
    radius = scenario.followers[follower].radius
    return _passed_through(solid_pieces(scenario, None), before, after, radius, reach)


def _deepest(
    pieces: Sequence[tuple[str, Piece]], size: Vec, at: Vec, r: float
) -> tuple[float, str | None]:
    w, h = size
    deepest, label = max(r - at[0], r - at[1], at[0] + r - w, at[1] + r - h), "boundary"
    for name, piece in pieces:
        depth = r - piece.distance_to_segment(at, at)
        if depth > deepest:
            deepest, label = depth, name
    return (deepest, label) if deepest > 0.0 else (0.0, None)


def deepest_overlap(
    scenario: Scenario, at: Vec, obstacle_positions: Sequence[Vec], radius: float | None = None
) -> tuple[float, str | None]:
    """Deepest overlap (units) of a follower disc at `at` with any wall, obstacle or the
    boundary, and what it overlaps."""
    r = scenario.followers[0].radius if radius is None else radius
    return _deepest(solid_pieces(scenario, obstacle_positions), scenario.size, at, r)


def overlap(scenario: Scenario, at: Vec, obstacle_positions: Sequence[Vec]) -> float:
    return deepest_overlap(scenario, at, obstacle_positions)[0]


# ----------------------------------------------------------------------------- audit


@dataclass(frozen=True)
class TraceAudit:
    """What the geometry says about a trace (every follower of a squad)."""

    max_penetration: float  # units
    penetration_time: float | None  # s
    penetration_into: str | None  # "walls[2]", "obstacles[0]", "boundary"
    tunnel_steps: int
    first_tunnel_time: float | None  # s
    rows: int
    max_player_overlap: float = 0.0  # units: deepest follower-player overlap (v1.4 body)


# Follower 0's columns under their unnumbered names (`follower_x` for `follower0_x`,
# ...), which a trace CSV may use: read as the numbered ones.
LEGACY_COLUMNS = {name.replace("0", "", 1): name for name in follower_columns(0)}


def _trace_columns(trace: Recorder | str | Path) -> tuple[list[str], list[tuple[float, ...]]]:
    if isinstance(trace, Recorder):
        if not trace.record_trace:
            raise ValueError("the recorder kept no trace (run with record_trace=True)")
        return list(trace.columns), trace.rows
    with Path(trace).open(newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = [LEGACY_COLUMNS.get(name, name) for name in next(reader)]
        return header, [tuple(float(v) for v in row) for row in reader]


def _door_states(
    scenario: Scenario, index: dict[str, int]
) -> Callable[[tuple[float, ...], float], list[bool]]:
    """How to read whether each door was shut during the step that ended at a row:
    the trace's `door{k}_shut` columns (docs/format.md, "Traces"), or for a trace
    without them the doors' schedule at the step's start (the time of the row before;
    0 for row 0), which is the world's unless a door waited for its doorway."""
    columns = [index.get(door_column(k)) for k in range(len(scenario.doors))]
    if all(c is not None for c in columns):
        return lambda row, _before: [row[c] != 0.0 for c in columns if c is not None]
    return lambda _row, before: list(scenario.level.shut_doors(before))


def audit_trace(
    scenario: Scenario, trace: Recorder | str | Path, seed: int | None = None
) -> TraceAudit:
    """Penetration and tunnelling of every follower of a trace, and its deepest overlap
    with the player's body, from geometry alone. A door is a wall of the rows in which
    it was shut: its solid counts for penetration, and a centre that went through it
    between two rows, the door shut during the step, tunnelled.

    A scenario with `[vary]` is a family of worlds: the audit checks the one the trace
    ran, the recorder's own, or for a CSV trace the draw of `seed`.
    """
    if isinstance(trace, Recorder) and trace.scenario is not None:
        scenario = trace.scenario
    elif scenario.vary is not None:
        if seed is None:
            raise ValueError("a [vary] scenario's CSV trace needs the seed it ran with")
        scenario = draw(scenario, seed).scenario
    columns, rows = _trace_columns(trace)
    index = {name: i for i, name in enumerate(columns)}
    squad = scenario.followers
    xy = [(index[f"follower{i}_x"], index[f"follower{i}_y"]) for i in range(len(squad))]
    walls = solid_pieces(scenario, None)  # built once; obstacles move, so per row
    scripts = [(f"obstacles[{i}]", ob, ob.script()) for i, ob in enumerate(scenario.obstacles)]
    door_pieces = [
        [(f"doors[{k}]", piece) for piece in door.pieces()] for k, door in enumerate(scenario.doors)
    ]
    door_state = _door_states(scenario, index)
    deepest, when, into = 0.0, None, None
    player_overlap = 0.0
    body = scenario.player.radius
    px, py = index["player_x"], index["player_y"]
    tunnels, first_tunnel = 0, None
    previous: list[Vec] | None = None
    t_previous = 0.0
    for row in rows:
        t = row[index["t"]]
        reach = step_reach(scenario, t - t_previous)
        t_before, t_previous = t_previous, t
        footprints = [(k, ob.shape.footprint(s.position(t))) for k, ob, s in scripts]
        static = walls
        if door_pieces:  # a shut door is a wall of the rows it was shut in
            shut = door_state(row, t_before)
            static = walls + [
                p for pieces, on in zip(door_pieces, shut, strict=True) if on for p in pieces
            ]
        solids = static + footprints
        now = [(row[ix], row[iy]) for ix, iy in xy]
        tunnelled = False
        player = (row[px], row[py])
        for k, (p, follower) in enumerate(zip(now, squad, strict=True)):
            player_overlap = max(player_overlap, follower.radius + body - math.dist(p, player))
            depth, label = _deepest(solids, scenario.size, p, follower.radius)
            if depth > deepest:
                deepest, when, into = depth, t, label
            crossed = (
                previous is not None
                and _passed_through(static, previous[k], p, follower.radius, reach) is not None
            )
            inside = _first_hit(footprints, p, p) is not None
            tunnelled = tunnelled or crossed or inside
        if tunnelled:
            tunnels += 1
            first_tunnel = t if first_tunnel is None else first_tunnel
        previous = now
    return TraceAudit(deepest, when, into, tunnels, first_tunnel, len(rows), player_overlap)


# ----------------------------------------------------------------------------- checks


@dataclass(frozen=True)
class Failure:
    """One expectation that failed, with the moment that shows it best."""

    expectation: str  # reached | max_time | max_penetration | no_tunnelling
    message: str
    moment: float  # s of simulated time to picture


@dataclass
class CheckedEpisode:
    scenario: Scenario
    controller: str
    seed: int
    result: EpisodeResult
    recorder: Recorder
    failures: list[Failure] = field(default_factory=list)
    choice: str | None = None  # the controller override it ran with (None: each its own)

    @property
    def label(self) -> str:
        return f"{Path(self.scenario.source).name}::{self.controller}::seed{self.seed}"

    def message(self) -> str:
        return f"{self.label}: " + "; ".join(f.message for f in self.failures)


def expectations_of(scenario: Scenario, **overrides: Any) -> Expect:
    """The scenario's [expect] (or the defaults), with keyword overrides applied."""
    base = scenario.expect or DEFAULT_EXPECT
    unknown = set(overrides) - set(Expect.__dataclass_fields__)
    if unknown:
        raise TypeError(f"unknown expectation {sorted(unknown)[0]!r}")
    return Expect(**{**base.__dict__, **overrides})


def check(
    scenario: Scenario, result: EpisodeResult, recorder: Recorder, expect: Expect
) -> list[Failure]:
    """Every expectation `result` fails, as readable messages."""
    failures = []
    end = result.sim_time
    if expect.reached and not result.reached:
        if len(scenario.followers) == 1:
            detail = (
                f"final distance {result.final_distance:.2f} units, "
                f"reach {scenario.followers[0].arrival_distance(scenario.mode):g}"
            )
        else:
            late = [
                f"followers[{i}] ({m['controller']}) {m['final_distance']:.2f} units "
                f"of reach {f.arrival_distance(scenario.mode):g}"
                for i, (m, f) in enumerate(zip(result.followers, scenario.followers, strict=True))
                if m["final_distance"] > f.arrival_distance(scenario.mode)
            ]
            detail = "not within reach at the end: " + ", ".join(late or ["none at once"])
        failures.append(Failure("reached", f"not reached within {end:.2f} s ({detail})", end))
    if not expect.reached and result.reached:
        failures.append(
            Failure(
                "reached",
                f"reached after {result.time_to_target:.2f} s, expected not to reach",
                float(result.time_to_target or 0.0),
            )
        )
    if (
        expect.max_time is not None
        and result.time_to_target is not None
        and result.time_to_target > expect.max_time
    ):
        failures.append(
            Failure(
                "max_time",
                f"reached after {result.time_to_target:.2f} s, expected <= {expect.max_time:g} s",
                expect.max_time,
            )
        )
    if result.max_penetration > expect.max_penetration:
        failures.append(
            Failure(
                "max_penetration",
                f"penetration {result.max_penetration:.3f} units at "
                f"t={result.penetration_time or 0.0:.2f} s into {result.penetration_into}, "
                f"expected <= {expect.max_penetration:g}",
                float(result.penetration_time or 0.0),
            )
        )
    if expect.no_tunnelling and result.tunnel_steps:
        first = recorder.first_tunnel_time
        failures.append(
            Failure(
                "no_tunnelling",
                f"tunnelled in {result.tunnel_steps} step(s), first at t={first or 0.0:.2f} s",
                float(first or 0.0),
            )
        )
    failures += _follow_failures(result, expect)
    failures += _companion_failures(result, expect)
    return failures


def _follow_failures(result: EpisodeResult, expect: Expect) -> list[Failure]:
    """The follow-mode expectations (v1.4): share of the follow phase in range, and
    heading reversals per minute while moving."""
    failures = []
    end = result.sim_time
    if expect.min_follow_in_range is not None:
        failures += _share_too_low(
            "min_follow_in_range",
            result.follow_in_range,
            expect.min_follow_in_range,
            f"in range for {{}} of the follow phase (longest lag "
            f"{result.follow_max_lag or 0.0:.2f} s)",
            end,
        )
    rate = result.heading_reversals_per_min
    if expect.max_heading_reversals_per_min is not None and rate is not None:
        failures += _too_high(
            "max_heading_reversals_per_min",
            rate,
            expect.max_heading_reversals_per_min,
            f"{rate:.1f} heading reversals a minute while moving",
            end,
        )
    return failures


def _share_too_low(
    key: str, share: float | None, bound: float, what: str, end: float
) -> list[Failure]:
    """A failure of `key` when a follow-phase share is below `bound` or missing (no
    follow phase); `what` says it, with {} where the share goes."""
    if share is not None and share >= bound:
        return []
    shown = "no follow phase (never reached)" if share is None else f"{share:.3f}"
    return [Failure(key, f"{what.format(shown)}, expected >= {bound:g}", end)]


def _too_high(
    key: str, value: float, bound: float, said: str, end: float, bound_text: str | None = None
) -> list[Failure]:
    """A failure of `key` when a measured `value` is above `bound`; `said` says the
    value, `bound_text` the bound (default: `bound` as `:g`)."""
    if value <= bound:
        return []
    shown = f"{bound:g}" if bound_text is None else bound_text
    return [Failure(key, f"{said}, expected <= {shown}", end)]


def _companion_failures(result: EpisodeResult, expect: Expect) -> list[Failure]:
    """The companion expectations (v1.6): share of the follow phase in the band, share
    of the player's walking time in its way, contacts with the player."""
    failures = []
    end = result.sim_time
    if expect.min_band_share is not None:
        failures += _share_too_low(
            "min_band_share",
            result.band_share,
            expect.min_band_share,
            "in the follow band for {} of the follow phase",
            end,
        )
    blocking = result.blocking_share
    if expect.max_blocking_share is not None and blocking is not None:
        failures += _too_high(
            "max_blocking_share",
            blocking,
            expect.max_blocking_share,
            f"in the player's way for {blocking:.3f} of its walking time "
            f"({result.blocking_time or 0.0:.2f} s)",
            end,
        )
    if expect.max_player_contacts is not None:
        failures += _too_high(
            "max_player_contacts",
            result.player_contacts,
            expect.max_player_contacts,
            f"{result.player_contacts} contacts with the player's body",
            end,
            str(expect.max_player_contacts),
        )
    return failures


def run_checked(
    scenario: Scenario, controller: str | None = None, seed: int | None = None, **expectations: Any
) -> CheckedEpisode:
    """Run one episode (to the end when expectations need it) and check it."""
    expect = expectations_of(scenario, **expectations)
    label = squad_label(controller_names_for(scenario, controller))
    seed = scenario.seed if seed is None else seed
    result, recorder = run_episode(scenario, controller, seed)  # None: each follower its own
    checked = CheckedEpisode(scenario, label, seed, result, recorder, choice=controller)
    checked.failures = check(scenario, result, recorder, expect)
    return checked


def run_and_check(
    path_or_scenario: str | Path | Scenario,
    controller: str | None = None,
    seed: int | None = None,
    **expectations: Any,
) -> EpisodeResult:
    """Run a scenario and return the result, or raise AssertionError saying which
    expectation failed with the measured value. Keyword expectations (`reached`,
    `max_time`, `max_penetration`, `no_tunnelling`, `min_follow_in_range`,
    `max_heading_reversals_per_min`, `min_band_share`, `max_blocking_share`,
    `max_player_contacts`) override the file's [expect]."""
    scenario = (
        path_or_scenario
        if isinstance(path_or_scenario, Scenario)
        else resolve_world(path_or_scenario)
    )
    checked = run_checked(scenario, controller, seed, **expectations)
    if checked.failures:
        raise AssertionError(checked.message())
    return checked.result


# ----------------------------------------------------------------------------- pictures


def write_artifacts(checked: CheckedEpisode, directory: Path, fps: float = 20.0) -> list[Path]:
    """Re-run a failed episode (runs are deterministic) and write a PNG of its worst
    moment, a GIF of the whole episode and an interactive HTML replay of it (docs/cli.md,
    "Replays"); returns their paths."""
    from pathfollow.viz.frames import GifWriter
    from pathfollow.viz.raster import Renderer
    from pathfollow.viz.replay import ReplayFrames, write_replay

    scenario = checked.scenario
    moment = checked.failures[0].moment if checked.failures else checked.result.sim_time
    worst_step = min(round(moment / scenario.dt), checked.result.steps)
    every = max(1, round(1.0 / (fps * scenario.dt)))
    renderer = Renderer(scenario)
    gif = GifWriter(renderer.size, every * scenario.dt)
    stem = f"{Path(scenario.source).stem}-{checked.controller}-seed{checked.seed}"
    png = directory / f"{stem}-worst.png"
    gif_path = directory / f"{stem}.gif"
    html = directory / f"{stem}.html"
    replay = ReplayFrames()

    def sink(frame: Any) -> None:
        replay.add(frame)
        step = round(frame.t / scenario.dt)
        if step % every and step != worst_step and not frame.finished:
            return
        renderer.draw(frame)
        if step == worst_step:
            renderer.save_png(png)
        if step % every == 0 or frame.finished:
            gif.add(renderer.indexed_bytes())

    result, trace = run_episode(
        scenario, checked.choice, checked.seed, record_trace=True, frames=FrameOptions(sink, 1)
    )
    gif.save(gif_path)
    write_replay(html, trace.scenario or scenario, result, trace, replay)
    return [png, gif_path, html]
