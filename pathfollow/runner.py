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

from pathfollow.controllers import DEFAULT_CONTROLLER, Controller, make_controller
from pathfollow.frame import Frame
from pathfollow.geometry import Vec
from pathfollow.metrics import EpisodeResult, Recorder
from pathfollow.scenario import Scenario
from pathfollow.world import World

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
    controller: Controller
    seed: int

    @classmethod
    def start(
        cls, scenario: Scenario, controller: Controller | str | None, seed: int | None
    ) -> Episode:
        seed = scenario.seed if seed is None else seed
        rng = np.random.default_rng(seed)
        world_rng, controller_rng = rng.spawn(2)
        ctrl = (
            controller
            if not isinstance(controller, str | None)
            else controller_for(scenario, controller)
        )
        world = World(scenario, world_rng)
        ctrl.reset(scenario, controller_rng)
        return cls(scenario, world, ctrl, seed)

    def reached(self) -> bool:
        reach = self.scenario.follower.reach_distance
        return math.dist(self.world.follower_position, self.world.player_position) <= reach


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
    rec = Recorder(record_trace)
    command: Vec = (0.0, 0.0)
    rec.record(world, command)
    trail: list[Vec] = [world.follower_position]
    reached = ep.reached()
    time_to_target = 0.0 if reached else None
    if frames is not None:
        frames.sink(frame_of(ep, trail, reached, finished=reached))
    limit = max_steps(scenario)
    reach = scenario.follower.reach_distance
    clock = time.perf_counter
    while world.steps < limit and not (reached and stop_on_reach):
        if charged and owed >= scenario.dt:
            owed -= scenario.dt  # still thinking: the previous command runs on
        else:
            obs = world.observe()
            t0 = clock()
            command = ep.controller.act(obs)
            spent = clock() - t0
            rec.decision_s.append(spent)
            owed += spent if charged else 0.0
        world.step(command)
        rec.record(world, command)
        follower = world.follower_position
        if not reached and math.dist(follower, world.player_position) <= reach:
            reached = True
            time_to_target = world.t
        if frames is not None and world.steps % frames.every == 0:
            trail.append(follower)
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
        path_length=rec.path_length,
        max_penetration=rec.max_penetration,
        tunnelled=rec.tunnel_steps > 0,
        decision_ms_median=median_ms,
        decision_ms_p95=p95_ms,
        wall_s=wall_s,
        realtime_factor=world.t / wall_s if wall_s > 0 else math.inf,
        sim_time=world.t,
        final_distance=math.dist(world.follower_position, world.player_position),
        penetration_time=rec.penetration_time,
        penetration_into=rec.penetration_into,
        tunnel_steps=rec.tunnel_steps,
        obstacle_contacts=world.obstacle_contacts,
        wall_contacts=world.wall_contacts,
        dt=scenario.dt,
        substeps=world.substeps,
    )
    return result, rec
