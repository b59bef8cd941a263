"""Run one episode: World + controller + Recorder, optionally feeding a frame sink.

Determinism (Gymnasium and Mesa convention, design.md "Style"): one
`numpy.random.Generator` per episode, made from the seed; the world and the controller
get children of it through `Generator.spawn`, so adding randomness to one never shifts
the other's stream. The same scenario and seed give a bit-identical trace.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pathfollow.agents.controllers import DEFAULT_CONTROLLER, Controller, make_controller
from pathfollow.base import interrupt
from pathfollow.base.geometry import Vec
from pathfollow.episode.frame import Frame
from pathfollow.episode.metrics import EpisodeResult, Recorder
from pathfollow.model.scenario import Scenario
from pathfollow.sim.world import World

FrameSink = Callable[[Frame], None]
LATENCY_MODES = ("ideal", "charged")


@dataclass(frozen=True)
class FrameOptions:
    sink: FrameSink
    every: int = 1  # physics steps between frames


def controller_for(scenario: Scenario, name: str | None) -> Controller:
    """The named controller, else the scenario's, else the project default."""
    return make_controller(name or scenario.follower.controller or DEFAULT_CONTROLLER)


def max_steps(scenario: Scenario) -> int:
    return max(1, math.ceil(scenario.time_limit / scenario.dt - 1e-9))


@dataclass
class Episode:
    """The live objects of one episode, exposed for tests and tools that step by hand."""

    scenario: Scenario
    world: World
    controllers: list[Controller]  # one per follower
    seed: int

    @property
    def controller(self) -> Controller:
        return self.controllers[0]

    @classmethod
    def start(
        cls, scenario: Scenario, controller: Controller | str | None, seed: int | None
    ) -> Episode:
        """Build the world and the controllers. `controller` (a name) overrides every
        follower's own; a Controller instance is only for a single follower."""
        seed = scenario.seed if seed is None else seed
        squad = scenario.squad
        rng = np.random.default_rng(seed)
        world_rng, *controller_rngs = rng.spawn(1 + len(squad))
        if not isinstance(controller, str | None):
            if len(squad) > 1:
                raise ValueError("a squad needs a controller name, not an instance")
            controllers = [controller]
        else:
            controllers = [
                make_controller(
                    controller or f.controller or scenario.follower.controller or DEFAULT_CONTROLLER
                )
                for f in squad
            ]
        world = World(scenario, world_rng)
        for ctrl, child in zip(controllers, controller_rngs, strict=True):
            ctrl.reset(scenario, child)
        return cls(scenario, world, controllers, seed)

    def within_reach(self) -> list[bool]:
        """Each follower within its reach distance of its target (player or slot)."""
        world = self.world
        return [
            math.dist(p, world.target_of(i)) <= f.reach_distance
            for i, (p, f) in enumerate(
                zip(world.follower_positions(), self.scenario.squad, strict=True)
            )
        ]

    def reached(self) -> bool:
        return all(self.within_reach())


SPACING = 0.5  # units of gap squad mates keep by steering (beyond touching)


def keep_apart(commands: list[Vec], world: World) -> list[Vec]:
    """Reynolds' separation between squad mates (Reynolds 1999): each pair closer than
    touching plus SPACING gets opposite pushes, growing linearly to half the max speed
    at contact. Physics keeps them from overlapping; this keeps them from shoving."""
    out = [list(c) for c in commands]
    positions = world.follower_positions()
    squad = world.scenario.squad
    for i in range(len(positions)):
        for j in range(i):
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


def frame_of(ep: Episode, trail: list[Vec], reached: bool, finished: bool) -> Frame:
    """What the renderer needs of the episode's current state."""
    world = ep.world
    hints = ep.controller.debug()
    return Frame(
        t=world.t,
        player=world.player_position,
        follower=world.follower_position,
        obstacles=tuple(world.obstacle_positions()),
        trail=tuple(trail),
        reached=reached,
        controller=ep.controller.name,
        boids=world.flock.positions(),
        others=tuple(world.follower_positions()[1:]),
        waypoint=hints.get("waypoint"),
        force=hints.get("force"),
        finished=finished,
    )


def run_episode(
    scenario: Scenario,
    controller: Controller | str | None = None,
    seed: int | None = None,
    *,
    stop_on_reach: bool = True,
    record_trace: bool = False,
    frames: FrameOptions | None = None,
    latency: str = "ideal",
) -> tuple[EpisodeResult, Recorder]:
    """Run to the time limit or until reached; return the result and its recorder.

    `latency="charged"` spends each decision's measured wall time as simulated time
    (design.md, "Measuring"): the wall time is owed, and for every whole `dt` owed one
    step runs on the previous command without consulting the controller. Charged runs
    depend on the machine's speed, so they are not bit-reproducible.
    """
    if latency not in LATENCY_MODES:
        raise ValueError(f"latency must be one of {', '.join(LATENCY_MODES)}, got {latency!r}")
    charged = latency == "charged"
    owed = 0.0  # s of simulated time the controller's thinking still owes
    wall_start = time.perf_counter()
    ep = Episode.start(scenario, controller, seed)
    world = ep.world
    n = len(ep.controllers)
    rec = Recorder(record_trace, n)
    commands: list[Vec] = [(0.0, 0.0)] * n
    rec.record(world, commands)
    trail: list[Vec] = [world.follower_position]
    reached = ep.reached()
    time_to_target = 0.0 if reached else None
    if frames is not None:
        frames.sink(frame_of(ep, trail, reached, finished=reached))
    limit = max_steps(scenario)
    clock = time.perf_counter
    while world.steps < limit and not (reached and stop_on_reach):
        interrupt.check()
        if charged and owed >= scenario.dt:
            owed -= scenario.dt  # still thinking: the previous commands run on
        else:
            decided = []
            for i, ctrl in enumerate(ep.controllers):
                obs = world.observe(i)
                t0 = clock()
                decided.append(ctrl.act(obs))
                spent = clock() - t0
                rec.decisions.append(spent)
                owed += spent if charged else 0.0
            commands = keep_apart(decided, world) if n > 1 else decided
        world.step_squad(commands)
        rec.record(world, commands)
        now = ep.within_reach()
        if not reached and all(now):
            reached = True
            time_to_target = world.t
        if frames is not None and world.steps % frames.every == 0:
            trail.append(world.follower_position)
            done = world.steps >= limit or (reached and stop_on_reach)
            frames.sink(frame_of(ep, trail, reached, finished=done))
    if frames is not None and world.steps % frames.every != 0:
        trail.append(world.follower_position)
        frames.sink(frame_of(ep, trail, reached, finished=True))
    wall_s = time.perf_counter() - wall_start
    median_ms, p95_ms = rec.decision_ms()
    result = EpisodeResult(
        scenario=scenario.name,
        controller=ep.controller.name,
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
            }
            for i, (ctrl, m, p) in enumerate(
                zip(ep.controllers, rec.followers, world.follower_positions(), strict=True)
            )
        ],
        max_follower_overlap=rec.max_follower_overlap,
    )
    return result, rec
