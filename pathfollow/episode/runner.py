"""Run one episode: World + flock + controllers + Recorder, optionally feeding frames.

The flock is a component of the episode, stepped after the physics each step; the
world knows nothing of it. Each controller gets an `Observation` of its own follower
(arrays, and a `Sensing` view bound to that follower's radius), never the world.

Determinism (the Gymnasium and Mesa convention): one `numpy.random.Generator` per
episode, made from the seed; the flock and each controller get children of it through
`Generator.spawn`, so adding randomness to one never shifts another's stream. The same
scenario and seed give a bit-identical trace.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pathfollow.agents.arrival import arrive
from pathfollow.agents.controllers import Controller, make_controller
from pathfollow.agents.flock import Flock, obstacle_rows
from pathfollow.agents.observation import NO_POINTS, Observation
from pathfollow.base import interrupt
from pathfollow.base.geometry import Vec
from pathfollow.episode.follow import FollowWatch
from pathfollow.episode.frame import Frame
from pathfollow.episode.metrics import EpisodeResult, Recorder
from pathfollow.model.controller_names import controller_names_for, squad_label
from pathfollow.model.scenario import Scenario
from pathfollow.model.vary import draw
from pathfollow.sim.world import World

FrameSink = Callable[[Frame], None]
LATENCY_MODES = ("ideal", "charged")
ControllerChoice = Controller | str | None


@dataclass(frozen=True)
class FrameOptions:
    sink: FrameSink
    every: int = 1  # physics steps between frames


def max_steps(scenario: Scenario) -> int:
    return max(1, math.ceil(scenario.time_limit / scenario.dt - 1e-9))


def _frozen(values: object) -> np.ndarray:
    array = np.array(values, dtype=np.float64)
    array.flags.writeable = False
    return array


def episode_generators(seed: int, followers: int) -> list[np.random.Generator]:
    """The flock's generator, then one per follower's controller: the children of the
    episode's one generator (module docstring), spawned afresh from the seed."""
    children: list[np.random.Generator] = np.random.default_rng(seed).spawn(1 + followers)
    return children


@dataclass
class Episode:
    """The live objects of one episode, exposed for tests and tools that step by hand."""

    scenario: Scenario
    world: World
    flock: Flock
    controllers: list[Controller]  # one per follower, in squad order
    seed: int
    obstacle_rows: np.ndarray  # the flock kernel's obstacle rows, kept current
    redraws: int = 0  # illegal [vary] draws thrown away before this episode's world
    # Arrays made once per world step (`_per_step`): name -> (the step, the array).
    _step_arrays: dict[str, tuple[int, np.ndarray]] = dataclasses.field(
        default_factory=dict, repr=False
    )

    @property
    def label(self) -> str:
        """The squad's controllers as one name (`pf`, or `pf+astar` when they differ)."""
        return squad_label([c.name for c in self.controllers])

    @classmethod
    def start(
        cls,
        scenario: Scenario,
        controller: ControllerChoice | Sequence[ControllerChoice] = None,
        seed: int | None = None,
        mode: str | None = None,
    ) -> Episode:
        """Build the world, the flock and the controllers, and reset each controller
        for its follower. `controller` is one choice for every follower (a name, or an
        instance for a squad of one) or a sequence with one per follower; None keeps
        each follower's own (`controller_names_for`). `mode` overrides the scenario's
        `[scenario] mode` ("reach" or "follow")."""
        seed = scenario.seed if seed is None else seed
        if mode is not None and mode != scenario.mode:
            if mode not in ("reach", "follow"):
                raise ValueError(f"mode must be reach or follow, got {mode!r}")
            scenario = dataclasses.replace(scenario, mode=mode)
        drawn = draw(scenario, seed)  # the world of this seed, when the file has [vary]
        scenario = drawn.scenario
        squad = scenario.followers
        flock_rng, *controller_rngs = episode_generators(seed, len(squad))
        choices: list[ControllerChoice]
        if isinstance(controller, str | None) or not isinstance(controller, Sequence):
            if controller is not None and not isinstance(controller, str) and len(squad) > 1:
                raise ValueError("one controller instance cannot drive a squad: give names")
            choices = [controller] * len(squad)
        else:
            choices = list(controller)
            if len(choices) != len(squad):
                raise ValueError(f"{len(choices)} controllers given for {len(squad)} followers")
        own = controller_names_for(scenario)
        controllers = [
            make_controller(c or name) if isinstance(c, str | None) else c
            for c, name in zip(choices, own, strict=True)
        ]
        world = World(scenario)
        flock = Flock(scenario, flock_rng)
        for i, (ctrl, child) in enumerate(zip(controllers, controller_rngs, strict=True)):
            ctrl.reset(scenario, i, child)
        rows = obstacle_rows(scenario, world.obstacle_positions())
        return cls(scenario, world, flock, controllers, seed, rows, drawn.redraws)

    def observe(self, i: int) -> Observation:
        """Follower i's view: itself as `follower`, its target (the player or its slot)
        as `player`, the rest of the squad as `others`."""
        world = self.world
        (fx, fy), (fvx, fvy) = world.follower_pose(i)
        (px, py), (pvx, pvy) = world.target_of(i), world.player_velocity
        agents = _frozen((fx, fy, fvx, fvy, px, py, pvx, pvy))
        obstacles = self._obstacle_view()
        boids = self.flock.positions()
        boids.flags.writeable = False
        if len(world.follower_bodies) > 1:
            others = np.delete(self._squad_view(), i, axis=0)
            others.flags.writeable = False
        else:
            others = NO_POINTS
        return Observation(
            t=world.t,
            follower=agents[0:2],
            follower_velocity=agents[2:4],
            player=agents[4:6],
            player_velocity=agents[6:8],
            obstacles=obstacles[:, 0:2],
            obstacle_velocities=obstacles[:, 2:4],
            boids=boids,
            sensing=world.sensing(i),
            others=others,
            index=i,
        )

    def _per_step(self, name: str, make: Callable[[], np.ndarray]) -> np.ndarray:
        """`make()`, made once per world step and kept under `name` for the rest of it
        (the squad's observations and the flock's obstacle rows share one array)."""
        steps, array = self._step_arrays.get(name, (-1, NO_POINTS))
        if steps != self.world.steps:
            array = make()
            self._step_arrays[name] = (self.world.steps, array)
        return array

    def _squad_view(self) -> np.ndarray:
        """Every follower's position now, (N, 2)."""
        return self._per_step(
            "squad", lambda: np.array(self.world.follower_positions(), dtype=np.float64)
        )

    def _obstacle_view(self) -> np.ndarray:
        """The obstacles' (x, y, vx, vy) rows now, read-only."""
        return self._per_step("obstacles", self.world.obstacle_array)

    def within_reach(self) -> list[bool]:
        """Each follower within its reach distance of its target (player or slot)."""
        return [self.world.within_reach(i) for i in range(len(self.controllers))]

    def reached(self) -> bool:
        return all(self.within_reach())

    def decide(
        self, decision_times: list[float] | None = None, fixed: dict[int, Vec] | None = None
    ) -> list[Vec]:
        """Every controller's command for the current state (squad mates kept apart);
        each decision's wall time (s) is appended to `decision_times` when given. In
        follow mode each command passes through arrival and station-keeping
        (agents/arrival.py) once the follower is near its target and sees it.
        `fixed` gives some followers' commands directly (a learned policy's, in
        pathfollow.envs): their controllers are not asked, and only squad spacing
        applies to them."""
        clock = time.perf_counter
        decided = []
        for i, ctrl in enumerate(self.controllers):
            if fixed is not None and i in fixed:  # commanded from outside (a policy)
                decided.append(fixed[i])
                continue
            obs = self.observe(i)
            t0 = clock()
            decided.append(self.command_of(ctrl, obs))
            if decision_times is not None:
                decision_times.append(clock() - t0)
        return keep_apart(decided, self.world) if len(decided) > 1 else decided

    def command_of(self, ctrl: Controller, obs: Observation) -> Vec:
        """`ctrl`'s command for follower `obs.index`, through arrival and
        station-keeping in follow mode (agents/arrival.py)."""
        command = ctrl.act(obs)
        if self.scenario.mode == "follow":
            f = self.scenario.followers[obs.index]
            command = arrive(obs, command, f.max_speed, f.keep_distance)
        return command

    def advance(self, commands: list[Vec]) -> None:
        """One physics step under `commands` (one per follower), then the flock's."""
        world = self.world
        world.step_squad(commands)
        rows = self.obstacle_rows
        if len(rows):
            rows[:, 1:3] = self._obstacle_view()[:, 0:2]  # the next observation's, too
        self.flock.step(world.dt, world.follower_pose(0)[0], world.player_position, rows)

    def step(self) -> list[Vec]:
        """Decide and advance one step (the loop `run_episode` and `play` share)."""
        commands = self.decide()
        self.advance(commands)
        return commands


SPACING = 0.5  # units of gap squad mates keep by steering (beyond touching)


def keep_apart(commands: list[Vec], world: World) -> list[Vec]:
    """Reynolds' separation between squad mates (Reynolds 1999): each pair closer than
    touching plus SPACING gets opposite pushes, growing linearly to half the max speed
    at contact. Physics keeps them from overlapping; this keeps them from shoving.

    Pairs are taken i by i, j < i; in a big squad numpy first picks out the pairs
    near enough to matter (the others add nothing), so the Python loop is over those."""
    out = [list(c) for c in commands]
    positions = world.follower_positions()
    squad = world.scenario.followers
    for i, j in _near_pairs(positions, squad):
        (xi, yi), (xj, yj) = positions[i], positions[j]
        d = math.hypot(xi - xj, yi - yj)
        touch = squad[i].radius + squad[j].radius
        if d >= touch + SPACING or d < 1e-12:
            continue
        k = (
            0.5
            * min(squad[i].max_speed, squad[j].max_speed)
            * min(1.0, (touch + SPACING - d) / SPACING)
        )
        ux, uy = (xi - xj) / d * k, (yi - yj) / d * k
        out[i][0] += ux
        out[i][1] += uy
        out[j][0] -= ux
        out[j][1] -= uy
    return [(c[0], c[1]) for c in out]


NEAR_PAIRS_FROM = 9  # squad size from which pairs are screened with numpy


def _near_pairs(positions: list[Vec], squad: Sequence[Any]) -> list[tuple[int, int]]:
    """The pairs (i, j), j < i, in that order, that may be closer than touching plus
    SPACING: all of them in a small squad, else those numpy finds within reach (with
    a margin, so no pair the exact test would keep is dropped)."""
    n = len(positions)
    if n < NEAR_PAIRS_FROM:
        return [(i, j) for i in range(n) for j in range(i)]
    p = np.array(positions)
    radii = np.array([f.radius for f in squad])
    d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
    reach = radii[:, None] + radii[None, :] + SPACING + 1e-6  # units
    near = np.tril(d < reach, k=-1)
    return [(int(i), int(j)) for i, j in zip(*np.nonzero(near), strict=True)]


def frame_of(ep: Episode, trail: list[Vec], reached: bool, finished: bool) -> Frame:
    """What the renderer needs of the episode's current state."""
    world = ep.world
    hints = ep.controllers[0].debug()
    return Frame(
        t=world.t,
        player=world.player_position,
        follower=world.follower_pose(0)[0],
        obstacles=tuple(world.obstacle_positions()),
        trail=tuple(trail),
        reached=reached,
        controller=ep.label,
        boids=ep.flock.positions(),
        others=tuple(world.follower_positions()[1:]),
        waypoint=hints.get("waypoint"),
        force=hints.get("force"),
        finished=finished,
        following=ep.scenario.mode == "follow",
        obstacle_contacts=world.obstacle_contacts,
        wall_contacts=world.wall_contacts,
    )


def run_episode(
    scenario: Scenario,
    controller: ControllerChoice | Sequence[ControllerChoice] = None,
    seed: int | None = None,
    *,
    stop_on_reach: bool | None = None,
    record_trace: bool = False,
    frames: FrameOptions | None = None,
    latency: str = "ideal",
    mode: str | None = None,
) -> tuple[EpisodeResult, Recorder]:
    """Run to the time limit or until reached; return the result and its recorder.

    `mode` overrides the scenario's (`reach` or `follow`); `stop_on_reach` defaults to
    the mode's: a reach episode ends at the first reach, a follow episode runs on to
    the time limit with arrival and station-keeping, and its result carries the follow
    metrics (episode/follow.py).

    `latency="charged"` spends each decision's measured wall time as simulated time
    (docs/cli.md, `bench --latency`): the wall time is owed, and for every whole `dt` owed one
    step runs on the previous command without consulting the controller. Charged runs
    depend on the machine's speed, so they are not bit-reproducible.
    """
    if latency not in LATENCY_MODES:
        raise ValueError(f"latency must be one of {', '.join(LATENCY_MODES)}, got {latency!r}")
    charged = latency == "charged"
    owed = 0.0  # s of simulated time the controller's thinking still owes
    wall_start = time.perf_counter()
    ep = Episode.start(scenario, controller, seed, mode)
    if stop_on_reach is None:
        stop_on_reach = ep.scenario.mode == "reach"
    world = ep.world
    n = len(ep.controllers)
    rec = Recorder(record_trace, n)
    rec.scenario = ep.scenario  # the world that ran (its own draw when the file has [vary])
    commands: list[Vec] = [(0.0, 0.0)] * n
    rec.record(world, commands)
    watch = FollowWatch(world)
    trail: list[Vec] = [world.follower_pose(0)[0]]
    reached = ep.reached()
    time_to_target = 0.0 if reached else None
    if frames is not None:
        frames.sink(frame_of(ep, trail, reached, finished=reached))
    limit = max_steps(scenario)
    while world.steps < limit and not (reached and stop_on_reach):
        interrupt.check()
        if charged and owed >= scenario.dt:
            owed -= scenario.dt  # still thinking: the previous commands run on
        else:
            spent: list[float] = []
            commands = ep.decide(spent)
            for seconds in spent:
                rec.decisions.append(seconds)
            owed += sum(spent) if charged else 0.0
        ep.advance(commands)
        rec.record(world, commands)
        watch.record(world)
        if not reached and rec.all_within:  # (Episode.within_reach, as measured by rec)
            reached = True
            time_to_target = world.t
        if frames is not None and world.steps % frames.every == 0:
            trail.append(world.follower_pose(0)[0])
            done = world.steps >= limit or (reached and stop_on_reach)
            frames.sink(frame_of(ep, trail, reached, finished=done))
    if frames is not None and world.steps % frames.every != 0:
        trail.append(world.follower_pose(0)[0])
        frames.sink(frame_of(ep, trail, reached, finished=True))
    wall_s = time.perf_counter() - wall_start
    return result_of(ep, rec, watch, reached, time_to_target, wall_s), rec


def result_of(
    ep: Episode,
    rec: Recorder,
    watch: FollowWatch,
    reached: bool,
    time_to_target: float | None,
    wall_s: float,
) -> EpisodeResult:
    """The `EpisodeResult` of an episode stepped so far (`run_episode`, and the
    Gymnasium environment's final `info`)."""
    scenario = ep.scenario
    world = ep.world
    median_ms, p95_ms = rec.decision_ms()
    follow = watch.results(world, [m.path_length for m in rec.followers])
    members = follow.pop("members")
    result = EpisodeResult(
        scenario=scenario.name,
        controller=ep.label,
        seed=ep.seed,
        boids=scenario.flock.count,
        reached=reached,
        time_to_target=time_to_target,
        steps=world.steps,
        path_length=sum(m.path_length for m in rec.followers),
        max_penetration=rec.max_penetration,
        tunnelled=rec.tunnel_steps > 0,
        decision_ms_median=median_ms,
        decision_ms_p95=p95_ms,
        wall_s=wall_s,
        realtime_factor=world.t / wall_s if wall_s > 0 else math.inf,
        sim_time=world.t,
        final_distance=max(
            math.dist(p, world.target_of(i)) for i, p in enumerate(world.follower_positions())
        ),
        penetration_time=rec.penetration_time,
        penetration_into=rec.penetration_into,
        tunnel_steps=rec.tunnel_steps,
        obstacle_contacts=world.obstacle_contacts,
        wall_contacts=world.wall_contacts,
        dt=scenario.dt,
        substeps=world.substeps,
        followers=[
            {
                "controller": ctrl.name,
                "reached": m.reached_at is not None,
                "time_to_target": m.reached_at,
                "path_length": m.path_length,
                "max_penetration": m.max_penetration,
                "tunnelled": m.tunnel_steps > 0,
                "final_distance": math.dist(p, world.target_of(i)),
                **member,
            }
            for i, (ctrl, m, p, member) in enumerate(
                zip(ep.controllers, rec.followers, world.follower_positions(), members, strict=True)
            )
        ],
        max_follower_overlap=rec.max_follower_overlap,
        vary_redraws=ep.redraws,
        mode=ep.scenario.mode,
        **follow,
    )
    return result
