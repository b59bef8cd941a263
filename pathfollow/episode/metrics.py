"""Episode measurements: the `Recorder` that watches each step and the `EpisodeResult`.

Every field of `run --json` (docs/cli.md) is an attribute of EpisodeResult;
the extra fields (where the deepest penetration happened, contact counts, substeps)
extend the contract without renaming anything. The trace keeps one row per physics
step, row 0 being the start state, so that two runs can be compared bit for bit.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import asdict, dataclass, field
from typing import IO, Any

import numpy as np

from pathfollow.base.geometry import Vec
from pathfollow.model.scenario import Scenario
from pathfollow.sim.world import World

TRACE_COLUMNS = ("t", "player_x", "player_y")  # then `follower_columns(i)` for each i,
# then `door_column(k)` for each door k of a world with doors


def door_column(k: int) -> str:
    """The trace column of door k (docs/format.md, "Traces"): 1.0 when it was shut
    during the step that ended at the row (row 0: at t = 0), else 0.0."""
    return f"door{k}_shut"


def follower_columns(i: int) -> tuple[str, ...]:
    """The trace columns of follower i, in their order (docs/format.md, "Traces")."""
    return tuple(
        f"{stem}{i}_{axis}" if axis else f"{stem}{i}"
        for stem, axis in (
            ("follower", "x"),
            ("follower", "y"),
            ("follower", "vx"),
            ("follower", "vy"),
            ("command", "x"),
            ("command", "y"),
            ("penetration", ""),
        )
    )


@dataclass(frozen=True)
class EpisodeResult:
    scenario: str
    controller: str
    seed: int
    boids: int
    reached: bool
    time_to_target: float | None  # s of simulated time; None when not reached
    steps: int  # physics steps (each dt long)
    path_length: float  # units travelled by the follower
    max_penetration: float  # units: deepest overlap with any wall or obstacle
    tunnelled: bool  # the follower centre entered or crossed a wall in some step
    decision_ms_median: float  # wall-clock ms per controller decision
    decision_ms_p95: float
    wall_s: float  # wall-clock seconds of the whole episode
    realtime_factor: float  # simulated seconds / wall seconds
    # Extensions beyond contracts section 3.
    sim_time: float  # s simulated
    final_distance: float  # units, follower centre to player centre at the end
    penetration_time: float | None  # s: when the deepest overlap happened
    penetration_into: str | None  # "walls[2]", "obstacles[0]", "boundary"
    tunnel_steps: int  # steps in which tunnelling was detected
    obstacle_contacts: int  # contact begin events with moving obstacles
    wall_contacts: int  # contact begin events with walls and the boundary
    dt: float  # s
    substeps: int  # physics substeps per dt
    # Squads (v1.1): one entry per follower; top-level fields are the squad's (reached:
    # all at once; path_length: summed; penetration and tunnelling: the worst).
    followers: list[dict[str, Any]] = field(default_factory=list)
    max_follower_overlap: float = 0.0  # units, deepest overlap between squad mates
    vary_redraws: int = 0  # illegal [vary] draws thrown away before this world (v1.3)
    # Follow mode (v1.4, episode/follow.py): None where there was no follow phase.
    mode: str = "reach"
    follow_in_range: float | None = None  # share of the follow phase within range
    follow_mean_distance: float | None = None  # units, to the target in the follow phase
    follow_max_lag: float | None = None  # s: the longest stretch out of range
    player_contacts: int = 0  # contact begin events with the player's body
    heading_reversals_per_min: float | None = None  # turns > 90 degrees while moving
    sharp_turns_per_min: float | None = None  # turns > 60 degrees while moving
    rest_speed_mean: float | None = None  # units/s while the player has stood >= 1 s
    min_player_gap: float | None = None  # units: least centre distance minus the radii
    path_efficiency: float | None = None  # follower path length / player path length
    # Companion figures (episode/follow.py): in the walking player's way, line of sight.
    blocking_time: float | None = None  # s in the walking player's way
    blocking_share: float | None = None  # of the player's walking time
    sight_share: float | None = None  # of the follow phase, seeing the player
    band_share: float | None = None  # of the follow phase, within the follow band
    teleports: int = 0  # times a companion was moved out of the player's sight
    # Crowd figures (any squad): arrivals and jams.
    arrived_share: float = 0.0  # of the followers, that came within arrival distance
    arrival_p50: float | None = None  # s: the median first arrival of those that did
    arrival_p90: float | None = None  # s: its 90th percentile
    arrival_flow_peak: float = 0.0  # followers a second first arriving, the busiest second
    jammed_time_mean: float = 0.0  # s a follower stood still short of its target, mean

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class FollowerMeasures:
    """Per-follower measurements of a squad (one entry for a lone follower)."""

    path_length: float = 0.0  # units
    max_penetration: float = 0.0  # units
    tunnel_steps: int = 0
    reached_at: float | None = None  # s: first time within reach of its target
    last: Vec | None = None
    jammed_steps: int = 0  # steps slower than JAM_SPEED while out of its arrival distance


VECTOR_FROM = 16  # squad size from which members are measured with arrays
JAM_SPEED = 0.2  # units/s: slower than this, out of its arrival distance, a follower is jammed

SAMPLE_CAPACITY = 65536  # decision times kept at most (0.5 MB of float64)


class DecisionSample:
    """Decision wall times in bounded memory, so a 10^6-step episode stays flat.

    Every time is kept up to SAMPLE_CAPACITY decisions (a 60 s episode at 60 Hz makes
    3600, so its median and p95 are exact). When the buffer fills, every other kept
    time is dropped and from then on only every `stride`-th decision is kept (the
    stride doubles each time): a deterministic, evenly spaced subsample of the whole
    episode, like the decimation of a long oscilloscope record.
    """

    def __init__(self, capacity: int = SAMPLE_CAPACITY) -> None:
        self.times = np.empty(capacity, dtype=np.float64)  # s
        self.kept = 0
        self.stride = 1  # keep every stride-th decision
        self.seen = 0

    def append(self, seconds: float) -> None:
        if self.seen % self.stride == 0:
            if self.kept == len(self.times):
                half = self.times[::2].copy()
                self.kept = len(half)
                self.times[: self.kept] = half
                self.stride *= 2
            if self.seen % self.stride == 0:
                self.times[self.kept] = seconds
                self.kept += 1
        self.seen += 1

    def median_p95_ms(self) -> tuple[float, float]:
        if self.kept == 0:
            return 0.0, 0.0
        ms = self.times[: self.kept] * 1000.0
        return float(np.median(ms)), float(np.percentile(ms, 95))


class Recorder:
    """Accumulates the per-step measurements of one episode."""

    def __init__(self, record_trace: bool, squad_size: int = 1, doors: int = 0) -> None:
        self.record_trace = record_trace
        self.scenario: Scenario | None = None  # the world recorded, when the runner says
        self.columns = (
            TRACE_COLUMNS
            + tuple(name for i in range(squad_size) for name in follower_columns(i))
            + tuple(door_column(k) for k in range(doors))
        )
        self._doors = doors  # a column each: only a world with doors has them
        self.rows: list[tuple[float, ...]] = []
        self.max_penetration = 0.0
        self.penetration_time: float | None = None
        self.penetration_into: str | None = None
        self.tunnel_steps = 0
        self.first_tunnel_time: float | None = None  # s
        self.max_follower_overlap = 0.0  # units, deepest overlap between squad mates
        self.decisions = DecisionSample()
        self.all_within = False  # as of the last `record`
        # A big squad is measured with arrays, one operation for all members per step.
        self._vector = squad_size >= VECTOR_FROM
        self._measures = [FollowerMeasures() for _ in range(0 if self._vector else squad_size)]
        self._path = np.zeros(squad_size)  # units walked, per member
        self._last: np.ndarray | None = None  # (n, 2): where each member was last step
        self._deepest = np.zeros(squad_size)  # units, per member
        self._tunnels = np.zeros(squad_size, dtype=np.int64)  # steps, per member
        self._reached_at = np.full(squad_size, math.nan)  # s, NaN until it reaches
        self._jammed = np.zeros(squad_size, dtype=np.int64)  # steps, per member

    @property
    def followers(self) -> list[FollowerMeasures]:
        """Each member's measurements so far (made from the arrays in a big squad)."""
        if not self._vector:
            return self._measures
        last = self._last.tolist() if self._last is not None else None
        return [
            FollowerMeasures(
                path_length=float(self._path[i]),
                max_penetration=float(self._deepest[i]),
                tunnel_steps=int(self._tunnels[i]),
                reached_at=None if math.isnan(r) else float(r),
                last=None if last is None else (last[i][0], last[i][1]),
                jammed_steps=int(self._jammed[i]),
            )
            for i, r in enumerate(self._reached_at.tolist())
        ]

    def moved(self, i: int, point: Vec) -> None:
        """Member i was moved to `point` between steps (a teleport): its path goes on
        from there, with nothing added for the jump."""
        if self._vector:
            if self._last is not None:
                self._last[i] = point
        else:
            self._measures[i].last = point

    def record(self, world: World, commands: list[Vec]) -> None:
        """Take the measurements of the step `world` just made under `commands`."""
        if self._vector:
            self._record_arrays(world, commands)
            return
        t = world.t
        positions = world.follower_positions()
        all_within = True
        for i, (m, p) in enumerate(zip(self._measures, positions, strict=True)):
            if m.last is not None:
                m.path_length += math.dist(m.last, p)
            m.last = p
            m.max_penetration = max(m.max_penetration, world.step_penetrations[i])
            m.tunnel_steps += world.step_tunnelled_each[i]
            within = world.within_reach(i)
            all_within = all_within and within
            if m.reached_at is None and within:
                m.reached_at = t
            if not within and math.hypot(*world.follower_pose(i)[1]) < JAM_SPEED:
                m.jammed_steps += 1
        self.all_within = all_within  # every follower within reach of its target now
        self._record_squad(world, t)
        if self.record_trace:
            row: list[float] = [t, *world.player_position]
            for i, command in enumerate(commands):
                position, velocity = world.follower_pose(i)
                row += (*position, *velocity, float(command[0]), float(command[1]))
                row.append(world.step_penetrations[i])
            if self._doors:
                row += [1.0 if shut else 0.0 for shut in world.doors_shut]
            self.rows.append(tuple(row))

    def _record_arrays(self, world: World, commands: Any) -> None:
        """`record` for a big squad: the same measurements, each taken for every member
        in one array operation (the path as the sum of np.hypot of the moves)."""
        t = world.t
        positions = world.positions_array()
        if self._last is not None:
            moves = positions - self._last
            self._path += np.hypot(moves[:, 0], moves[:, 1])
        self._last = positions.copy()
        penetrations = np.array(world.step_penetrations, dtype=np.float64)
        np.maximum(self._deepest, penetrations, out=self._deepest)
        tunnelled = np.array(world.step_tunnelled_each, dtype=bool)
        self._tunnels += tunnelled
        within = world.within_reach_all()
        self._reached_at[within & np.isnan(self._reached_at)] = t
        velocities = world.velocities_array()
        self._jammed += ~within & (np.hypot(velocities[:, 0], velocities[:, 1]) < JAM_SPEED)
        self.all_within = bool(within.all())
        self._record_squad(world, t)
        if self.record_trace:
            cmd = np.array(commands, dtype=np.float64).reshape(-1, 2)
            table = np.column_stack([positions, world.velocities_array(), cmd, penetrations])
            row: list[float] = [t, *world.player_position, *table.ravel().tolist()]
            if self._doors:
                row += [1.0 if shut else 0.0 for shut in world.doors_shut]
            self.rows.append(tuple(row))

    def _record_squad(self, world: World, t: float) -> None:
        """The squad's deepest penetration, tunnelling and overlap of the step."""
        penetration = world.step_penetration
        if penetration > self.max_penetration:
            self.max_penetration = penetration
            self.penetration_time = t
            self.penetration_into = world.step_penetration_label or None
        if world.step_tunnelled:
            self.tunnel_steps += 1
            if self.first_tunnel_time is None:
                self.first_tunnel_time = t
        self.max_follower_overlap = max(self.max_follower_overlap, world.step_follower_overlap)

    def decision_ms(self) -> tuple[float, float]:
        return self.decisions.median_p95_ms()

    def trace_array(self) -> np.ndarray:
        """The trace as one (rows, columns) float64 array, the `columns` in order."""
        return np.array(self.rows, dtype=np.float64).reshape(-1, len(self.columns))

    def write_trace_npz(self, fh: IO[bytes]) -> None:
        """The trace as a compressed NumPy archive (`numpy.load`: `trace`, the array of
        `trace_array`, and `columns`, their names): the same float64 values as the CSV,
        a crowd's trace in a fraction of its size and time."""
        np.savez_compressed(fh, trace=self.trace_array(), columns=np.array(self.columns))

    def trace_csv(self) -> str:
        """The trace as CSV text; floats are written with repr so they round-trip exactly."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(self.columns)
        for row in self.rows:
            writer.writerow([repr(v) for v in row])
        return out.getvalue()


def crowd_figures(measures: list[FollowerMeasures], dt: float) -> dict[str, Any]:
    """The crowd figures of `EpisodeResult` from each follower's measures (`dt`, s, the
    step): the share that arrived, their arrival times' median and 90th percentile, the
    most first arrivals within one second (followers a second: the flow through the
    crowd's bottleneck) and the mean time jammed."""
    times = np.array([m.reached_at for m in measures if m.reached_at is not None])
    peak = 0.0
    if len(times):
        times.sort()
        ends = np.searchsorted(times, times + 1.0 - 1e-9, side="right")
        peak = float((ends - np.arange(len(times))).max())
    return {
        "arrived_share": len(times) / len(measures) if measures else 0.0,
        "arrival_p50": float(np.percentile(times, 50)) if len(times) else None,
        "arrival_p90": float(np.percentile(times, 90)) if len(times) else None,
        "arrival_flow_peak": peak,
        "jammed_time_mean": float(np.mean([m.jammed_steps for m in measures])) * dt,
    }
