"""One episode, owned by one object: `Episode` builds the world, the flock and the
controllers, steps them, measures every step, decides when the squad has reached and
when the episode is over, keeps the trail for drawing, and produces the result.

Callers (`run_episode` here, both environments, `pathfollow play`, the pytest checks,
the bench) only start an episode, step it (its controllers decide, or a policy gives
some or all of the commands), read its state (`reached`, `finished`, `frame()`) and
read its result; none of them measures or tests reach on its own.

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
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from pathfollow.agents.arrival import arrive, keep_out
from pathfollow.agents.companion import (
    LOOK_EVERY_S,
    PREDICTION_TIMES,
    Band,
    Companion,
    PlayerTrack,
    PlayerWatch,
    Slot,
)
from pathfollow.agents.controllers import Controller, make_controller
from pathfollow.agents.crowd import BATCHED, CrowdBrain, CrowdView, crowd_members
from pathfollow.agents.flock import Flock, obstacle_rows
from pathfollow.agents.formation import Formation
from pathfollow.agents.observation import NO_POINTS, Observation
from pathfollow.base import interrupt
from pathfollow.base.geometry import Vec
from pathfollow.episode.follow import FollowWatch
from pathfollow.episode.frame import Frame
from pathfollow.episode.metrics import EpisodeResult, Recorder, crowd_figures
from pathfollow.episode.spacing import keep_apart
from pathfollow.model.controller_names import controller_names_for, squad_label
from pathfollow.model.level import Level
from pathfollow.model.scenario import Scenario
from pathfollow.model.vary import draw
from pathfollow.nav.level_change import level_change
from pathfollow.sim.world import World

FrameSink = Callable[[Frame], None]
LATENCY_MODES = ("ideal", "charged")
ControllerChoice = Controller | str | None


@dataclass(frozen=True)
class FrameOptions:
    """Where `run_episode` sends its frames, and how often."""

    sink: FrameSink
    every: int = 1  # physics steps between frames


def max_steps(scenario: Scenario) -> int:
    """The steps of an episode that runs to the scenario's time limit."""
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


def _choices_for(
    scenario: Scenario, controller: ControllerChoice | Sequence[ControllerChoice]
) -> list[Controller | str]:
    """Each follower's controller from the caller's choice (see `Episode.start`): an
    instance, or the name of one to make."""
    squad = scenario.followers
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
    return [c or name for c, name in zip(choices, own, strict=True)]


def _crowd_brains(scenario: Scenario, choices: Sequence[Controller | str]) -> list[CrowdBrain]:
    """The batched brains of the crowds (agents/crowd.py): for each `[[crowds]]` table,
    one per batched controller name among its members, over the members that are
    neither companions in follow mode nor on a formation slot."""
    brains = []
    for members in crowd_members(scenario):
        by_name: dict[str, list[int]] = {}
        for i in members.tolist():
            name, f = choices[i], scenario.followers[i]
            companion = scenario.mode == "follow" and f.companion
            if isinstance(name, str) and name in BATCHED and not companion and f.offset is None:
                by_name.setdefault(name, []).append(i)
        for name, picked in by_name.items():
            brains.append(CrowdBrain(name, scenario, np.array(picked, dtype=np.int64)))
    return brains


class CrowdMember:
    """A crowd member's entry among the episode's controllers: its crowd's brain
    decides for it, with every other member, in one batched call a step; `act` gives
    the command that decision made for it."""

    def __init__(self, brain: CrowdBrain, slot: int) -> None:
        self.name = brain.name
        self.brain = brain
        self.slot = slot  # its row in the brain's arrays

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        """Nothing of its own: the brain holds the crowd's state."""

    def act(self, obs: Observation) -> Vec:
        """The command the brain's last decision gave this member (units/s)."""
        vx, vy = self.brain.last[self.slot].tolist()
        return (vx, vy)

    def debug(self) -> dict[str, Vec | None]:
        """No drawing hints."""
        return {}

    def level_changed(self, change: object) -> None:
        """Nothing: the brain is told (`Episode.change_level`)."""


FORMATION_GAP = 0.5  # units between neighbours' discs in a formation (squad spacing's)


def _formation_for(scenario: Scenario, companions: list[Companion | None]) -> Formation | None:
    """The squad's formation of its companions (`[scenario] formation`), None without
    one or with fewer than two companions: slots at the companions' preferred distance,
    neighbours' centres two of the largest radii plus FORMATION_GAP apart."""
    members = [c for c in companions if c is not None]
    if scenario.formation is None or len(members) < 2:
        return None
    depth = max(c.band.preferred for c in members)
    spacing = 2.0 * max(c.radius for c in members) + FORMATION_GAP
    return Formation(scenario.formation, len(members), depth, spacing)


def _companions_for(scenario: Scenario) -> list[Companion | None]:
    """Each follower's companion in follow mode (None for one with `companion` off or
    on a formation slot, and for every follower in reach mode)."""
    if scenario.mode != "follow":
        return [None] * len(scenario.followers)
    out: list[Companion | None] = []
    n = len(scenario.followers)
    for k, f in enumerate(scenario.followers):
        if not f.companion or f.offset is not None:
            out.append(None)
            continue
        near, far = f.band(scenario.player.radius)
        band = Band(near, far, min(max(f.keep_distance, near), far))
        out.append(Companion(band, f.radius, f.max_speed, phase=LOOK_EVERY_S * k / n))
    return out


class Episode:
    """The live objects of one episode and its measurements (module docstring).

    Make one with `Episode.start`; then `step()` until `finished`, and read `result()`.
    """

    def __init__(
        self,
        scenario: Scenario,
        world: World,
        flock: Flock,
        controllers: list[Controller],
        seed: int,
        *,
        redraws: int = 0,
        stop_on_reach: bool | None = None,
        record_trace: bool = False,
        latency: str = "ideal",
        trail_every: int | None = None,
        trail_limit: int | None = None,
        time_limit: bool = True,
        brains: Sequence[CrowdBrain] = (),
    ) -> None:
        if latency not in LATENCY_MODES:
            raise ValueError(f"latency must be one of {', '.join(LATENCY_MODES)}, got {latency!r}")
        self.scenario = scenario
        self.world = world
        self.flock = flock
        self.controllers = controllers  # one per follower, in squad order
        # The crowds' batched brains, and which followers they decide for.
        self.brains = list(brains)
        self._batched = np.zeros(len(controllers), dtype=bool)
        for brain in self.brains:
            self._batched[brain.members] = True
        self._all_batched = bool(self.brains) and bool(self._batched.all())
        self.seed = seed
        self.redraws = redraws  # illegal [vary] draws thrown away before this world
        self.obstacle_rows = obstacle_rows(scenario, world.obstacle_positions())
        self.level = scenario.level.at(0.0)  # the static walls the planners see now
        self.level_changes = 0  # how many times they changed
        self.stop_on_reach = scenario.mode == "reach" if stop_on_reach is None else stop_on_reach
        self.step_limit = max_steps(scenario) if time_limit else None
        self._charged = latency == "charged"
        self._owed = 0.0  # s of simulated time the controllers' thinking still owes
        self._wall_start = time.perf_counter()
        # Arrays made once per world step (`_per_step`): name -> (the step, the array).
        self._step_arrays: dict[str, tuple[int, np.ndarray]] = {}
        self._spot_cache: tuple[int, list[tuple[Vec, Vec]]] = (-1, [])
        n = len(controllers)
        self.commands: list[Vec] = [(0.0, 0.0)] * n  # the last step's
        self.recorder = Recorder(record_trace, n, doors=len(scenario.doors))
        self.recorder.scenario = scenario
        self.recorder.record(world, self.commands)
        # The companion layer (agents/companion.py): follow spots in follow mode; a
        # formation widens its members' bands to its deepest slot.
        self.companions = _companions_for(scenario)
        self._player_watch = PlayerWatch(scenario.player.radius)
        self.formation = _formation_for(scenario, self.companions)
        bands: list[tuple[float, float] | None] = [None] * n
        if self.formation is not None:
            for i, companion in enumerate(self.companions):
                if companion is not None:
                    companion.band = self.formation.widened(companion.band)
                    bands[i] = (companion.band.near, companion.band.far)
                    world.widen_arrival(i, companion.band.far)
        self.watch = FollowWatch(world, bands)
        self.teleports = [0] * n  # times each follower was moved (`teleport_distance`)
        self._teleporting = any(
            c is not None and f.teleport_distance is not None
            for c, f in zip(self.companions, scenario.followers, strict=True)
        )
        self.reached = self.recorder.all_within  # the squad has reached (it stays so)
        self.time_to_target: float | None = 0.0 if self.reached else None  # s
        # The lead follower's drawn trail: a point every `trail_every` steps (None: none).
        self._trail_every = trail_every
        self.trail: deque[Vec] = deque(maxlen=trail_limit)
        if trail_every is not None:
            self.trail.append(world.follower_pose(0)[0])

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
        *,
        stop_on_reach: bool | None = None,
        record_trace: bool = False,
        latency: str = "ideal",
        trail_every: int | None = None,
        trail_limit: int | None = None,
        time_limit: bool = True,
        world: World | None = None,
    ) -> Episode:
        """Build the world, the flock and the controllers, and reset each controller
        for its follower.

        `controller` is one choice for every follower (a name, or an instance for a
        squad of one) or a sequence with one per follower; None keeps each follower's
        own (`controller_names_for`). `mode` overrides the scenario's `[scenario] mode`
        ("reach" or "follow"); `stop_on_reach` defaults to the mode's: a reach episode
        is finished at the first reach, a follow episode runs on to the time limit.
        `time_limit=False` never finishes it (an interactive session).

        `record_trace` keeps a trace row per step (`Recorder.trace_csv`). `trail_every`
        keeps the lead follower's trail for drawing, a point every that many steps (at
        most `trail_limit` of the newest); None keeps none.

        `latency="charged"` spends each decision's measured wall time as simulated
        time (docs/cli.md, `bench --latency`): the wall time is owed, and for every
        whole `dt` owed one step runs on the previous commands without consulting the
        controllers. Charged runs depend on the machine's speed, so they are not
        bit-reproducible.

        `world` is a world already built for this scenario (a game's, whose physics
        the game runs: `pathfollow.game`); by default the episode builds its own.
        """
        wall_start = time.perf_counter()
        seed = scenario.seed if seed is None else seed
        if mode is not None and mode != scenario.mode:
            if mode not in ("reach", "follow"):
                raise ValueError(f"mode must be reach or follow, got {mode!r}")
            scenario = dataclasses.replace(scenario, mode=mode)
        drawn = draw(scenario, seed)  # the world of this seed, when the file has [vary]
        scenario = drawn.scenario
        flock_rng, *controller_rngs = episode_generators(seed, len(scenario.followers))
        choices = _choices_for(scenario, controller)
        brains = _crowd_brains(scenario, choices)
        for brain in brains:
            for slot, i in enumerate(brain.members.tolist()):
                choices[i] = CrowdMember(brain, slot)
        controllers = [make_controller(c) if isinstance(c, str) else c for c in choices]
        world = World(scenario) if world is None else world
        flock = Flock(scenario, flock_rng)
        for i, (ctrl, child) in enumerate(zip(controllers, controller_rngs, strict=True)):
            ctrl.reset(scenario, i, child)
        episode = cls(
            scenario,
            world,
            flock,
            controllers,
            seed,
            redraws=drawn.redraws,
            stop_on_reach=stop_on_reach,
            record_trace=record_trace,
            latency=latency,
            trail_every=trail_every,
            trail_limit=trail_limit,
            time_limit=time_limit,
            brains=brains,
        )
        episode._wall_start = wall_start
        return episode

    # ------------------------------------------------------------------ state

    @property
    def out_of_time(self) -> bool:
        """The time limit has been reached (never, for an episode without one)."""
        return self.step_limit is not None and self.world.steps >= self.step_limit

    @property
    def finished(self) -> bool:
        """Out of time, or reached in an episode that stops on reach."""
        return self.out_of_time or (self.reached and self.stop_on_reach)

    def within_reach(self) -> list[bool]:
        """Each follower within its reach distance of its target (player or slot) now."""
        return [self.world.within_reach(i) for i in range(len(self.controllers))]

    def observe(self, i: int) -> Observation:
        """Follower i's view: itself as `follower`, its target (the player or its slot)
        as `player`, the rest of the squad as `others`."""
        world = self.world
        (fx, fy), (fvx, fvy) = world.follower_pose(i)
        if self.companions[i] is not None:  # its target: its follow spot
            (px, py), (pvx, pvy) = self._spots()[i]
        else:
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

    def _spots(self) -> list[tuple[Vec, Vec]]:
        """Each companion's follow spot and its velocity this step, chosen once per
        step in squad order (a mate's spot is taken for the ones after it); the
        player's own position for a follower without a companion."""
        steps, spots = self._spot_cache
        if steps == self.world.steps:
            return spots
        world = self.world
        future = world.player_future(PREDICTION_TIMES)
        movers = self._movers()
        track = self._player_watch.track(
            world.player_position, world.player_velocity, future, movers
        )
        spots = []
        taken: list[Vec] = []
        slots = self._slots(track)
        positions = world.follower_positions()
        for i, companion in enumerate(self.companions):
            if companion is None:
                spots.append((world.target_of(i), world.player_velocity))
                continue
            here = positions[i]
            mates = positions[:i] + positions[i + 1 :]
            spot = companion.target(
                world.t, here, track, world.sensing(i), taken, slots.get(i), mates
            )
            taken.append(spot[0])
            spots.append(spot)
        self._spot_cache = (world.steps, spots)
        return spots

    def _slots(self, track: PlayerTrack) -> dict[int, Slot]:
        """Each companion's formation slot this step (agents/formation.py), by follower
        index; none without a formation, or before the player has a heading."""
        formation = self.formation
        if formation is None or track.heading is None:
            return {}
        members = [i for i, c in enumerate(self.companions) if c is not None]
        positions = [self.world.follower_pose(i)[0] for i in members]
        held = formation.slots(track.position, track.heading, positions)
        offsets = formation.offsets(track.heading)
        return {
            i: Slot(offsets[k], formation.column_depth(k))
            for i, k in zip(members, held, strict=True)
        }

    def _teleport_the_lost(self) -> None:
        """Move each companion farther than its `teleport_distance` from the player and
        out of the player's sight past the walls to a hidden spot of its band
        (`Companion.hidden_spot`), as games do; count it. The recorder's path ends
        there too, so the move adds nothing to the path walked."""
        world = self.world
        player = world.player_position
        for i, (companion, f) in enumerate(
            zip(self.companions, self.scenario.followers, strict=True)
        ):
            if companion is None or f.teleport_distance is None:
                continue
            here = world.follower_pose(i)[0]
            if math.dist(here, player) <= f.teleport_distance:
                continue
            if world.line_of_sight(player, here, 0.0, False):
                continue  # the player would see it vanish
            track = self._player_watch.track(player, world.player_velocity, None, self._movers())
            others = [p for j, p in enumerate(world.follower_positions()) if j != i]
            spot = companion.hidden_spot(track, world.sensing(i), others)
            if spot is None:
                continue  # nowhere to put it: it walks
            world.teleport(i, spot)
            self.recorder.moved(i, spot)
            self.teleports[i] += 1
            self._spot_cache = (-1, [])

    def _movers(self) -> np.ndarray:
        """The moving obstacles now moving: rows (x, y, vx, vy, bounding radius), made
        once per world step."""
        return self._per_step("movers", self._moving_rows)

    def _moving_rows(self) -> np.ndarray:
        """`_movers`, made afresh."""
        states = self._obstacle_view()
        if not len(states):
            return np.empty((0, 5))
        reach = np.array([ob.shape.bounding_radius for ob in self.scenario.obstacles])
        rows = np.column_stack([states, reach])
        moving: np.ndarray = rows[np.hypot(rows[:, 2], rows[:, 3]) > 1e-9]
        return moving

    def _squad_view(self) -> np.ndarray:
        """Every follower's position now, (N, 2)."""
        return self._per_step(
            "squad", lambda: np.array(self.world.follower_positions(), dtype=np.float64)
        )

    def _obstacle_view(self) -> np.ndarray:
        """The obstacles' (x, y, vx, vy) rows now, read-only."""
        return self._per_step("obstacles", self.world.obstacle_array)

    # ------------------------------------------------------------------ stepping

    def command_of(self, ctrl: Controller, obs: Observation) -> Vec:
        """`ctrl`'s command for follower `obs.index`, through arrival and
        station-keeping in follow mode (agents/arrival.py)."""
        command = ctrl.act(obs)
        companion = self.companions[obs.index]
        if companion is not None:  # to its follow spot, never into the player's space
            f = self.scenario.followers[obs.index]
            world = self.world
            here = world.follower_pose(obs.index)[0]
            if companion.resting(here):
                return (0.0, 0.0)
            limit = f.max_speed  # units/s
            if f.leash is not None and math.dist(here, world.player_position) > f.leash:
                # Beyond the leash it runs: the controller's way, at the catch-up speed.
                limit = f.top_speed
                k = limit / f.max_speed
                command = (command[0] * k, command[1] * k)
            step = world.dt if world.dt > 0.0 else None  # a game's first frame has none yet
            command = arrive(obs, command, limit, 0.0, zone=math.inf, dt=step)
            return keep_out(command, here, world.player_position, companion.band.near)
        if self.scenario.mode == "follow":
            f = self.scenario.followers[obs.index]
            # A follower whose target is the player makes way for it; one holding a
            # formation slot (an offset) keeps to the slot.
            player = self.scenario.player.radius
            clearance = f.radius + player if f.offset is None else None
            command = arrive(obs, command, f.max_speed, f.keep_distance, clearance)
        return command

    def decide(self, fixed: dict[int, Vec] | None = None) -> list[Vec]:
        """Every follower's command for the current state, squad mates kept apart
        (episode/spacing.py), without stepping. In follow mode each controller's
        command passes through arrival and station-keeping (agents/arrival.py).
        `fixed` gives some followers' commands directly (a learned policy's): their
        controllers are not asked, and only squad spacing applies to them. Each
        decision's wall time goes to the episode's decision-time sample."""
        clock = time.perf_counter
        decisions = self.recorder.decisions
        crowd = self._crowd_commands(fixed)
        decided: list[Vec] = []
        # The companions' choice of spots (made once for the squad) is part of deciding:
        # its time is shared out among the companions' decisions.
        choosing = 0.0  # s per companion
        companions = sum(c is not None for c in self.companions)
        if companions:
            t0 = clock()
            self._spots()
            choosing = (clock() - t0) / companions
        batched = self._batched
        for i, ctrl in enumerate(self.controllers):
            if fixed is not None and i in fixed:  # commanded from outside (a policy)
                decided.append(fixed[i])
                continue
            if batched[i]:  # its crowd's brain has decided
                decided.append(crowd[i])
                continue
            obs = self.observe(i)
            t0 = clock()
            decided.append(self.command_of(ctrl, obs))
            spent = clock() - t0 + (choosing if self.companions[i] is not None else 0.0)
            decisions.append(spent)
            if self._charged:
                self._owed += spent
        if len(decided) == 1:
            return decided
        spaced = keep_apart(decided, self.world, batched if self.brains else None)
        if companions:  # a mate's push never carries a companion into the player's space
            player = self.world.player_position
            for i, companion in enumerate(self.companions):
                if companion is not None and (fixed is None or i not in fixed):
                    here = self.world.follower_pose(i)[0]
                    spaced[i] = keep_out(spaced[i], here, player, companion.band.near)
        return spaced

    def _crowd_commands(self, fixed: dict[int, Vec] | None) -> list[Vec]:
        """`_crowd_array` as a list of pairs (none without a crowd brain)."""
        if not self.brains:
            return []
        return [(x, y) for x, y in self._crowd_array(fixed).tolist()]

    def _crowd_array(self, fixed: dict[int, Vec] | None) -> np.ndarray:
        """Each batched crowd member's command this step, (n, 2) by follower index (the
        other rows zero, or `fixed`'s): one call of its crowd's brain over the arrays the
        members observe (`CrowdView`). Each brain's wall time goes to the decision-time
        sample once, as the time per member it decided for."""
        world = self.world
        commands = np.zeros((len(self.controllers), 2))
        positions, velocities = world.positions_array(), world.velocities_array()
        boids = self.flock.positions()
        obstacles = self._obstacle_view()
        clock = time.perf_counter
        for brain in self.brains:
            t0 = clock()
            members = brain.members
            view = CrowdView(
                t=world.t,
                dt=world.dt,
                positions=positions[members],
                velocities=velocities[members],
                target=np.array(world.player_position),
                target_velocity=np.array(world.player_velocity),
                boids=boids,
                obstacles=obstacles,
            )
            brain.last = brain.decide(view)
            commands[members] = brain.last
            spent = clock() - t0
            self.recorder.decisions.append(spent / len(members))
            if self._charged:
                self._owed += spent
        if fixed:
            commands[list(fixed)] = [fixed[i] for i in fixed]
        return commands

    def step(
        self, fixed: dict[int, Vec] | None = None, commands: list[Vec] | None = None
    ) -> list[Vec]:
        """One step: the doors due now shut or open (`World.set_doors`, and the level
        changes with them); decide (`decide(fixed)`), or take `commands` as they are
        (one per follower, no controller asked, no spacing added); then the physics,
        the flock and the step's measurements. Returns the commands that ran."""
        world = self.world
        if self.scenario.doors and world.set_doors(self.scenario.level.shut_doors(world.t)):
            self.change_level(self.scenario.level.with_shut(world.doors_shut))  # a door moved
        if self._teleporting:
            self._teleport_the_lost()
        if commands is None:
            if self._charged and self._owed >= world.dt:
                self._owed -= world.dt  # still thinking: the previous commands run on
                commands = self.commands
            elif not fixed and self._all_batched:  # a crowd alone: its arrays go through
                decided = self._crowd_array(None)
                world.step_squad(decided)
                commands = [(x, y) for x, y in decided.tolist()]
                self.after_physics(commands)
                return commands
            else:
                commands = self.decide(fixed)
        world.step_squad(commands)
        self.after_physics(commands)
        return commands

    def after_physics(self, commands: list[Vec]) -> None:
        """What follows the physics of a step that ran `commands`: the flock, the
        step's measurements, reached and the trail. `step` calls it after the world's
        physics; a world that another program's physics moves (a game's space,
        `pathfollow.Squad`) calls it once that physics has run and the world has read
        the result."""
        world = self.world
        rows = self.obstacle_rows
        if len(rows):
            rows[:, 1:3] = self._obstacle_view()[:, 0:2]  # the next observation's, too
        self.flock.step(world.dt, world.follower_pose(0)[0], world.player_position, rows)
        self.commands = commands
        self.recorder.record(world, commands)
        self.watch.record(world)
        if not self.reached and self.recorder.all_within:
            self.reached = True
            self.time_to_target = world.t
        every = self._trail_every
        if every is not None and world.steps % every == 0:
            self.trail.append(world.follower_pose(0)[0])

    def change_level(self, level: Level) -> None:
        """The level's static walls are now `level`'s (a door shut or opened, a game's
        level changed): the flock and every controller are told once, with the change
        computed once (`nav.level_change`: the distance field patched where the change
        reaches). A controller without `level_changed` is reset for the new level
        (controllers/base.py). The world's own bodies are its owner's to change."""
        change = level_change(self.level, level)
        self.level = level
        self.level_changes += 1
        self.flock.level_changed(change)
        for brain in self.brains:
            brain.level_changed(change)
        changed = dataclasses.replace(self.scenario, walls=level.walls, doors=())
        for i, ctrl in enumerate(self.controllers):
            hook = getattr(ctrl, "level_changed", None)
            if hook is not None:
                hook(change)
            else:
                ctrl.reset(changed, i, np.random.default_rng([self.seed, self.level_changes, i]))

    # ------------------------------------------------------------------ reading

    def frame(self, finished: bool | None = None) -> Frame:
        """What the renderer needs of the episode now; `finished` (default: the
        episode's) makes the caption say reached or not reached."""
        world = self.world
        hints = self.controllers[0].debug()
        here = world.follower_pose(0)[0]
        trail = list(self.trail)
        if self._trail_every is None or world.steps % self._trail_every != 0:
            trail.append(here)  # the lead follower's trail always ends where it is
        return Frame(
            t=world.t,
            player=world.player_position,
            follower=here,
            obstacles=tuple(world.obstacle_positions()),
            trail=tuple(trail),
            reached=self.reached,
            controller=self.label,
            boids=self.flock.positions(),
            others=tuple(world.follower_positions()[1:]),
            waypoint=hints.get("waypoint"),
            force=hints.get("force"),
            finished=self.finished if finished is None else finished,
            following=self.scenario.mode == "follow",
            obstacle_contacts=world.obstacle_contacts,
            wall_contacts=world.wall_contacts,
            doors=world.doors_shut,
        )

    def result(self) -> EpisodeResult:
        """The `EpisodeResult` of the episode so far (its wall time counted from the
        start of `Episode.start`)."""
        return _result_of(self, time.perf_counter() - self._wall_start)


def _result_of(ep: Episode, wall_s: float) -> EpisodeResult:
    """The `EpisodeResult` of an episode stepped so far, `wall_s` its wall time."""
    scenario = ep.scenario
    world = ep.world
    rec = ep.recorder
    median_ms, p95_ms = rec.decision_ms()
    measures = rec.followers
    follow = ep.watch.results(world, [m.path_length for m in measures])
    members = follow.pop("members")
    return EpisodeResult(
        scenario=scenario.name,
        controller=ep.label,
        seed=ep.seed,
        boids=scenario.flock.count,
        reached=ep.reached,
        time_to_target=ep.time_to_target,
        steps=world.steps,
        path_length=sum(m.path_length for m in measures),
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
                "teleports": ep.teleports[i],
                **member,
            }
            for i, (ctrl, m, p, member) in enumerate(
                zip(ep.controllers, measures, world.follower_positions(), members, strict=True)
            )
        ],
        max_follower_overlap=rec.max_follower_overlap,
        vary_redraws=ep.redraws,
        mode=ep.scenario.mode,
        **follow,
        teleports=sum(ep.teleports),
        **crowd_figures(measures, scenario.dt),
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
    """Run an episode until it is finished (`Episode.start` explains the arguments);
    return its result and its recorder. `frames` gets the first frame, one every
    `frames.every` steps, and the last."""
    every = frames.every if frames is not None else None
    ep = Episode.start(
        scenario,
        controller,
        seed,
        mode,
        stop_on_reach=stop_on_reach,
        record_trace=record_trace,
        latency=latency,
        trail_every=every,
    )
    world = ep.world
    if frames is not None:
        frames.sink(ep.frame())
    while not ep.finished:
        interrupt.check()
        ep.step()
        if frames is not None and (world.steps % frames.every == 0 or ep.finished):
            frames.sink(ep.frame())
    return ep.result(), ep.recorder
