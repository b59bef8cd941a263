"""`Squad`: pathfollow's followers in a game that owns its pymunk space.

The way DetourCrowd, Godot's NavigationAgent2D and Unity's NavMeshAgent hand agents to
a game: the game keeps its bodies and its physics; once a frame, before its own
`space.step` calls, it calls `squad.update(dt)`, which reads the space, lets each
follower's controller decide, and sets each follower body's velocity (or, with
`drive=False`, only reports the velocity each wants, for the game to apply).

Underneath it is the same `Episode` and the same controllers as a headless run: the
level is read off the space (space_level.py), a `MirrorWorld` (sim/mirror.py) holds
pathfollow's copy of it for the controllers' queries, and each frame the mirror is
synced from the game's bodies, the episode measures the frame that just ran
(`Episode.after_physics`) and decides the next (`Episode.decide`). pathfollow never
steps the game's space and never adds to or removes from it; a driven follower's
body gets a velocity function (pymunk's `Body.velocity_func`), given back when the
follower is removed or the squad closed.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import pymunk

from pathfollow.agents.controllers import controller_names
from pathfollow.base.geometry import Vec
from pathfollow.episode.runner import Episode
from pathfollow.game.follower import Follower, FollowerSettings
from pathfollow.game.space_level import ShapeTest, SpaceLevel, body_radius, read_space
from pathfollow.model.controller_names import DEFAULT_CONTROLLER
from pathfollow.model.level import Level
from pathfollow.model.scenario import MAX_WORLD_SIZE, FlockParams, Player, Scenario
from pathfollow.model.types import FORMATIONS
from pathfollow.model.types import Follower as FollowerSpec
from pathfollow.sim.mirror import MirrorWorld, ObstacleState, Pose
from pathfollow.sim.world import World

Target = pymunk.Body | Vec | Callable[[], Vec]
PerFollower = float | Sequence[float] | None
Band = tuple[float, float]  # (near, far), game units
RADIUS_UNITS = 0.5  # pathfollow units a follower's radius is read at by default (`scale`)
MAX_FRAME = 0.1  # s: a longer frame (a hitch, a paused game) counts as this long
SPEED_RADII = 10.0  # follower radii a second: the default max_speed
FOLLOW_RADII = 4.0  # follower radii: the default follow distance (at least the radii added)
POINT_RADIUS = 0.05  # follower radii: the size a point target is given
REMOVED = ("warn", "raise")
LOOK_AGAIN_S = 0.5  # s: bodies or shapes that come and go are read at most this often
DEFAULT_FRAME = 1.0 / 60.0  # s: the frame assumed before the first update
REBUILD_SEEDS = 2**32  # seeds apart: the episodes of one squad after each set-up


class Squad:
    """Followers for a game's own pymunk space (module docstring).

    `space` is the game's `pymunk.Space`; `bodies` its dynamic bodies that are the
    followers, already in the space (each one's radius comes from its shapes);
    `target` a `pymunk.Body` (the player), a point `(x, y)` or a callable returning
    one, read every update (`squad.target = ...` changes it).

    Per-follower parameters, game units, each one value for all or a sequence with
    one per body: `controller` (a name from `pathfollow list`, default `pf`),
    `max_speed` (units/s, default 10 follower radii a second), `follow_distance`
    (default 4 radii, at least the follower's and the target's radii added; the middle
    of `follow_band` when only that is given), `follow_band` (a `(near, far)` pair, or
    one pair per body: the centre distances a companion keeps between; default the
    follow distance plus or minus one pathfollow unit) and `reach_distance` (default
    the two radii added plus one follower radius).

    `mode` is `"follow"` (walk with the target, the default) or `"reach"` (go to the
    target). In follow mode the companion layer chooses where each follower stands
    (out of the target's way, in its band, in sight: docs/format.md, "Companions");
    `companion=False` keeps each at its follow distance behind the target's centre;
    `formation` (`"column"`, `"line"`, `"wedge"` or `"ring"`) keeps the companions in
    a formation turned with the target's heading, folding into single file where it
    does not fit.
    `seed` seeds the squad's one generator: the same seed and the same
    frames give the same velocities. `drive=False` only computes: read each
    follower's `desired_velocity` and move the body yourself.

    The level: static shapes are walls, other kinematic and dynamic bodies moving
    obstacles (space_level.py); `shape_filter` (a `pymunk.ShapeFilter`: shapes it
    would not collide with are left out) and `include` (a predicate on shapes) leave
    shapes out. `scale` is pathfollow units per game unit (default: a follower's
    radius reads as 0.5 units, the size pathfollow's grids are made for); `bounds`
    (x0, y0, x1, y1, game units) the region the followers plan in (default: the
    extent of everything read, with a margin). `flock` the boids' parameters.

    A follower body the game removes from its space is dropped at the next update,
    with a `RuntimeWarning` (`on_removed="warn"`) or a `RuntimeError` ("raise").
    """

    def __init__(
        self,
        space: pymunk.Space,
        bodies: Iterable[pymunk.Body],
        target: Target,
        *,
        controller: str | Sequence[str] = DEFAULT_CONTROLLER,
        max_speed: PerFollower = None,
        follow_distance: PerFollower = None,
        follow_band: Band | Sequence[Band] | None = None,
        reach_distance: PerFollower = None,
        mode: str = "follow",
        companion: bool = True,
        formation: str | None = None,
        seed: int = 0,
        drive: bool = True,
        scale: float | None = None,
        bounds: tuple[float, float, float, float] | None = None,
        shape_filter: pymunk.ShapeFilter | None = None,
        include: ShapeTest | None = None,
        flock: FlockParams | None = None,
        on_removed: str = "warn",
    ) -> None:
        if not isinstance(space, pymunk.Space):
            raise TypeError(f"space: expected a pymunk.Space, got {type(space).__name__}")
        self.space = space
        body_list = _checked_bodies(space, bodies)
        self._target: Target = _checked_target(space, target, body_list)
        if mode not in ("follow", "reach"):
            raise ValueError(f"mode: must be 'follow' or 'reach', got {mode!r}")
        if on_removed not in REMOVED:
            raise ValueError(f"on_removed: must be 'warn' or 'raise', got {on_removed!r}")
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed: must be a whole number >= 0, got {seed!r}")
        if shape_filter is not None and not isinstance(shape_filter, pymunk.ShapeFilter):
            raise TypeError(
                f"shape_filter: expected a pymunk.ShapeFilter, got {type(shape_filter).__name__}"
            )
        if include is not None and not callable(include):
            raise TypeError(f"include: expected a callable on shapes, got {include!r}")
        radii = [body_radius(b) for b in body_list]
        if scale is None:
            scale = RADIUS_UNITS / radii[0]
        elif not _positive(scale):
            raise ValueError(f"scale: must be a positive number, got {scale!r}")
        if bounds is not None:
            bounds = _checked_bounds(bounds)
        self.mode = mode
        self.seed = seed
        self.drive = drive
        self.scale = float(scale)
        self.flock = flock if flock is not None else FlockParams()
        self.on_removed = on_removed
        self._filter, self._include, self._bounds = shape_filter, include, bounds
        self._given_bounds = bounds is not None
        target_radius = self._target_radius(radii[0])
        per = _PerFollower(len(body_list))
        controllers = per.names("controller", controller)
        speeds = per.distances("max_speed", max_speed, [SPEED_RADII * r for r in radii])
        bands = _checked_bands(follow_band, radii, target_radius)
        follows = per.distances(
            "follow_distance",
            follow_distance,
            [
                max(FOLLOW_RADII * r, r + target_radius) if b is None else 0.5 * (b[0] + b[1])
                for r, b in zip(radii, bands, strict=True)
            ],
        )
        for i, (d, b) in enumerate(zip(follows, bands, strict=True)):
            if b is not None and not b[0] <= d <= b[1]:
                raise ValueError(
                    f"follow_distance: {d:g} for bodies[{i}] lies outside its follow_band "
                    f"({b[0]:g}, {b[1]:g})"
                )
        reaches = per.distances(
            "reach_distance", reach_distance, [2 * r + target_radius for r in radii]
        )
        for i, (r, d) in enumerate(zip(radii, follows, strict=True)):
            if mode == "follow" and d < r + target_radius:
                raise ValueError(
                    f"follow_distance: {d:g} for bodies[{i}] is less than its radius and the "
                    f"target's added ({r + target_radius:g}): it would push into the target"
                )
        if not isinstance(companion, bool):
            raise TypeError(f"companion: expected True or False, got {companion!r}")
        if formation is not None and formation not in FORMATIONS:
            raise ValueError(
                f"formation: must be one of {', '.join(FORMATIONS)} or None, got {formation!r}"
            )
        self.companion = companion
        self.formation = formation
        self.followers: list[Follower] = [
            Follower(b, r, FollowerSettings(c, s, f, d, band))
            for b, r, c, s, f, d, band in zip(
                body_list, radii, controllers, speeds, follows, reaches, bands, strict=True
            )
        ]
        self._commands: list[Vec] = []
        self._last_point: Vec | None = None
        self._rebuilds = 0
        self._next_look = 0.0  # s: the earliest time bodies coming or going are read again
        self._read: SpaceLevel = self._read_space()
        self.episode: Episode = self._episode(None)
        for follower in self.followers:
            self._take(follower)

    # ------------------------------------------------------------------ the game's calls

    @property
    def target(self) -> Target:
        """What the followers follow: a body, a point or a callable returning a point."""
        return self._target

    @target.setter
    def target(self, target: Target) -> None:
        old = self._target
        self._target = _checked_target(self.space, target, [f.body for f in self.followers])
        self._last_point = None
        old_body = old if isinstance(old, pymunk.Body) else None
        new_body = target if isinstance(target, pymunk.Body) else None
        if new_body is not old_body:  # a body stops or starts being a moving obstacle
            self.level_changed()

    @property
    def level(self) -> Level:
        """The level as pathfollow reads it now (pathfollow units: `to_game` maps back)."""
        return self.episode.level

    def to_game(self, p: Vec) -> Vec:
        """A point of `level` in game coordinates."""
        return self._read.frame.to_game(p)

    def update(self, dt: float) -> None:
        """One frame, before the game's own `space.step` calls: read the space (what
        its physics did since the last update), decide, and set each follower body's
        velocity (with `drive=False`, only each follower's `desired_velocity`).

        `dt` is the frame's length in seconds, > 0; a frame longer than `MAX_FRAME`
        counts as `MAX_FRAME` (a hitch never makes a follower leap)."""
        if isinstance(dt, bool) or not isinstance(dt, int | float) or not math.isfinite(dt):
            raise ValueError(f"dt: must be a finite number of seconds, got {dt!r}")
        if dt <= 0:
            raise ValueError(f"dt: must be > 0 seconds, got {dt!r}")
        dt = min(float(dt), MAX_FRAME)
        self._drop_removed()
        counts = (len(self.space.bodies), len(self.space.shapes))
        if counts != self._read.counts and self.episode.world.t >= self._next_look:
            # Bodies or shapes came or went: read the space again, at most once every
            # LOOK_AGAIN_S (a game that makes bodies every frame, such as bullets, would
            # otherwise set the squad up every frame; leave those out with `include`).
            self._next_look = self.episode.world.t + LOOK_AGAIN_S
            self.level_changed()
        if not self._inside(self._read):
            if self._given_bounds:
                warnings.warn(
                    "bounds: a follower or the target left them: planning over larger ones",
                    RuntimeWarning,
                    stacklevel=2,
                )
                self._given_bounds = False
            self._bounds = self._grown_bounds()
            self._rebuilds += 1
            self._start()
        self._sync(dt)
        self.episode.after_physics(self._commands)
        self._decide(self.episode)

    def level_changed(self) -> None:
        """The game's static geometry changed (a door shut or opened, a wall built or
        broken): read the space again. When only walls changed, the navigation data
        are patched where the change reaches and every follower re-plans
        (`Episode.change_level`); when moving bodies came or went, or something lies
        outside the level's bounds, the squad is set up again for the new level."""
        old = self._read
        new = self._read_space(bounds=old.bounds)
        same_moving = [m.body for m in new.moving] == [m.body for m in old.moving]
        if same_moving and new.level == old.level:
            self._read = new  # nothing pathfollow reads changed
            return
        if not same_moving or not self._inside(new):
            self._rebuilds += 1
            self._start()
            return
        self._read = new
        ep = self.episode
        world = self._mirror(new, ep.world)
        ep.world = world
        ep.scenario = world.scenario
        ep.change_level(new.level)

    def add(
        self,
        body: pymunk.Body,
        *,
        controller: str | None = None,
        max_speed: float | None = None,
        follow_distance: float | None = None,
        reach_distance: float | None = None,
    ) -> Follower:
        """Add a follower (a dynamic body already in the space); unset parameters are
        the first follower's (its speed scaled by radius; its follow band as it is).
        The squad is set up again: every
        follower re-plans."""
        [checked] = _checked_bodies(self.space, [body], taken=[f.body for f in self.followers])
        r = body_radius(checked)
        first = self.followers[0]
        k = r / first.radius
        per = _PerFollower(1)
        settings = FollowerSettings(
            per.names("controller", controller or first.settings.controller)[0],
            per.distances("max_speed", max_speed, [first.settings.max_speed * k])[0],
            per.distances("follow_distance", follow_distance, [first.settings.follow_distance])[0],
            per.distances("reach_distance", reach_distance, [first.settings.reach_distance])[0],
            first.settings.follow_band,
        )
        follower = Follower(checked, r, settings)
        self.followers.append(follower)
        self._rebuilds += 1
        self._start()
        self._take(follower)
        return follower

    def remove(self, follower: Follower) -> None:
        """Stop driving `follower` (its body's own velocity update is given back) and
        set the squad up again without it."""
        if follower not in self.followers:
            raise ValueError("follower: not a follower of this squad")
        if len(self.followers) == 1:
            raise ValueError("follower: a squad keeps at least one follower (close() it)")
        self._release(follower)
        self.followers.remove(follower)
        self._rebuilds += 1
        self._start()

    def close(self) -> None:
        """Give every driven body its own velocity update back; the squad is done."""
        for follower in self.followers:
            self._release(follower)

    def __enter__(self) -> Squad:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ inside

    def _take(self, follower: Follower) -> None:
        if self.drive:
            follower.body.velocity_func = follower.drive_velocity

    def _release(self, follower: Follower) -> None:
        if follower.body.velocity_func == follower.drive_velocity:
            follower.body.velocity_func = pymunk.Body.update_velocity

    def _target_radius(self, first_radius: float) -> float:
        """Game units: the target body's radius from its shapes, or a small disc (a
        share of the first follower's radius) for a point."""
        target = self._target
        if isinstance(target, pymunk.Body):
            return body_radius(target)
        return POINT_RADIUS * first_radius

    def _read_space(self, bounds: tuple[float, float, float, float] | None = None) -> SpaceLevel:
        target = self._target if isinstance(self._target, pymunk.Body) else None
        points = [] if target is not None else [self._target_point()]
        read = read_space(
            self.space,
            [f.body for f in self.followers],
            target,
            self.scale,
            self._filter,
            self._include,
            points,
            bounds if bounds is not None else self._bounds,
        )
        w, h = read.level.size
        if not (0 < w <= MAX_WORLD_SIZE and 0 < h <= MAX_WORLD_SIZE):
            raise ValueError(
                f"scale: the level read from the space is {w:g} x {h:g} pathfollow units at "
                f"scale {self.scale:g}, outside (0, {MAX_WORLD_SIZE:g}]; give a smaller "
                "scale or bounds"
            )
        return read

    def _grown_bounds(self) -> tuple[float, float, float, float]:
        """Bounds holding the last ones, every follower and the target, widened by half
        their extent on each side (so a squad that keeps walking out of its level is
        set up again only a logarithmic number of times)."""
        x0, y0, x1, y1 = self._read.bounds
        points = [tuple(f.body.position) for f in self.followers] + [self._target_point()]
        reach = max(f.radius for f in self.followers)
        x0 = min(x0, *(p[0] - reach for p in points))
        y0 = min(y0, *(p[1] - reach for p in points))
        x1 = max(x1, *(p[0] + reach for p in points))
        y1 = max(y1, *(p[1] + reach for p in points))
        pad_x, pad_y = (x1 - x0) / 2.0, (y1 - y0) / 2.0
        return (x0 - pad_x, y0 - pad_y, x1 + pad_x, y1 + pad_y)

    def _inside(self, read: SpaceLevel) -> bool:
        """True when every follower and the target lie inside the level's bounds."""
        w, h = read.level.size
        points = [read.frame.to_level(f.body.position) for f in self.followers]
        points.append(read.frame.to_level(self._target_point()))
        return all(0.0 < x < w and 0.0 < y < h for x, y in points)

    def _scenario(self, read: SpaceLevel) -> Scenario:
        k, frame = self.scale, read.frame
        radius = self._target_radius(self.followers[0].radius)
        player = Player(frame.to_level(self._target_point()), radius=radius * k, speed=0.0)
        specs = tuple(
            FollowerSpec(
                frame.to_level(f.body.position),
                radius=f.radius * k,
                max_speed=f.settings.max_speed * k,
                reach_distance=f.settings.reach_distance * k,
                controller=f.settings.controller,
                follow_distance=f.settings.follow_distance * k,
                follow_band=_scaled(f.settings.follow_band, k),
                companion=self.companion,
            )
            for f in self.followers
        )
        return Scenario(
            name="game",
            size=read.level.size,
            player=player,
            followers=specs,
            walls=read.level.walls,
            obstacles=read.level.obstacles,
            flock=self.flock,
            mode=self.mode,
            formation=self.formation,
            seed=self.seed,
            source="<game space>",
        )

    def _mirror(self, read: SpaceLevel, after: World | None = None) -> MirrorWorld:
        """A mirror world of `read`, synced to the game's bodies now (no time passes),
        its clock going on from `after`'s (from 0 without one)."""
        world = MirrorWorld(self._scenario(read))
        followers, player, obstacles = self._state(read, 0.0)
        world.sync(0.0, followers, player, obstacles)
        world._stepper.steps = after.steps if after is not None else 0
        world._time = after.t if after is not None else 0.0
        return world

    def _start(self) -> None:
        """Read the space and set up the episode again (when the squad or the moving
        bodies change)."""
        self._read = self._read_space()
        self.episode = self._episode(self.episode)

    def _episode(self, old: Episode | None) -> Episode:
        """An episode over a mirror of the space as last read, its time going on from
        `old`'s; its first decision made."""
        world = self._mirror(self._read, old.world if old is not None else None)
        seed = self.seed + self._rebuilds * REBUILD_SEEDS  # the same frames, the same seeds
        episode = Episode.start(
            world.scenario,
            [f.settings.controller for f in self.followers],
            seed,
            time_limit=False,
            world=world,
        )
        self._decide(episode)
        return episode

    def _target_point(self) -> Vec:
        """The target's position now, game units (a callable is called)."""
        target = self._target
        if isinstance(target, pymunk.Body):
            return (float(target.position[0]), float(target.position[1]))
        if callable(target):
            return _checked_point("target()", target())
        return target

    def _state(self, read: SpaceLevel, dt: float) -> tuple[list[Pose], Pose, list[ObstacleState]]:
        """Every follower's, the target's and each obstacle's state now, level units."""
        k, frame = self.scale, read.frame
        followers = [
            (
                frame.to_level(f.body.position),
                (f.body.velocity[0] * k, f.body.velocity[1] * k),
            )
            for f in self.followers
        ]
        target = self._target
        point = self._target_point()
        if isinstance(target, pymunk.Body):
            velocity = (target.velocity[0] * k, target.velocity[1] * k)
        elif self._last_point is not None and dt > 0:
            last = self._last_point
            velocity = ((point[0] - last[0]) * k / dt, (point[1] - last[1]) * k / dt)
        else:
            velocity = (0.0, 0.0)
        self._last_point = point
        obstacles = []
        for moving in read.moving:
            body = moving.body
            x, y = frame.to_level(body.local_to_world(moving.centre))
            vx, vy = body.velocity_at_local_point(moving.centre)
            obstacles.append((x, y, float(body.angle), vx * k, vy * k))
        return followers, (frame.to_level(point), velocity), obstacles

    def _sync(self, dt: float) -> None:
        followers, player, obstacles = self._state(self._read, dt)
        self.episode.world.sync(dt, followers, player, obstacles)  # type: ignore[attr-defined]

    def _decide(self, ep: Episode) -> None:
        """Each follower's command now, and its state for the game."""
        world = ep.world
        assert isinstance(world, MirrorWorld)
        dt = world.dt if world.dt > 0 else DEFAULT_FRAME  # the next frame's, as the last
        commands = [
            world.slide(i, world.checked_command(i, c), dt) for i, c in enumerate(ep.decide())
        ]
        self._commands = commands
        k, to_game = self.scale, self._read.frame.to_game
        for i, (follower, ctrl, (vx, vy)) in enumerate(
            zip(self.followers, ep.controllers, commands, strict=True)
        ):
            follower.desired_velocity = (vx / k, vy / k)
            here, _ = world.follower_pose(i)
            distance = math.dist(here, world.target_of(i)) / k
            follower._observe(world.t, world.within_reach(i), distance)
            waypoint = ctrl.debug().get("waypoint")
            follower.waypoint = None if waypoint is None else to_game(waypoint)
            planned = getattr(ctrl, "planned_path", None)
            follower._planned(None if planned is None else _plan_of(planned, here, to_game))

    def _drop_removed(self) -> None:
        """Followers whose body the game took out of its space: dropped (or raised)."""
        gone = [f for f in self.followers if f.body.space is not self.space]
        if not gone:
            return
        if self.on_removed == "raise" or len(gone) == len(self.followers):
            raise RuntimeError(
                f"{len(gone)} follower bod{'y' if len(gone) == 1 else 'ies'} removed from the "
                "space: remove() a follower before removing its body"
            )
        warnings.warn(
            f"{len(gone)} follower body removed from the space: dropped from the squad",
            RuntimeWarning,
            stacklevel=3,
        )
        for follower in gone:
            self._release(follower)
            self.followers.remove(follower)
        self._rebuilds += 1
        self._start()


def _plan_of(
    planned: Callable[[Vec], list[Vec]], here: Vec, to_game: Callable[[Vec], Vec]
) -> Callable[[], list[Vec]]:
    """The controller's plan from `here`, in game coordinates, when called."""
    return lambda: [to_game(p) for p in planned(here)]


# ---------------------------------------------------------------------- argument checks


def _positive(value: Any) -> bool:
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and value > 0
    )


def _checked_point(name: str, value: Any) -> Vec:
    try:
        x, y = value
        point = (float(x), float(y))
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a point (x, y), got {value!r}") from None
    if not (math.isfinite(point[0]) and math.isfinite(point[1])):
        raise ValueError(f"{name}: the point {point} is not finite")
    return point


def _checked_bounds(bounds: Any) -> tuple[float, float, float, float]:
    try:
        x0, y0, x1, y1 = (float(v) for v in bounds)
    except (TypeError, ValueError):
        raise TypeError(f"bounds: expected (x0, y0, x1, y1), got {bounds!r}") from None
    if not all(math.isfinite(v) for v in (x0, y0, x1, y1)) or x1 <= x0 or y1 <= y0:
        raise ValueError(f"bounds: need finite x0 < x1 and y0 < y1, got {bounds!r}")
    return (x0, y0, x1, y1)


def _checked_bodies(
    space: pymunk.Space, bodies: Any, taken: Sequence[pymunk.Body] = ()
) -> list[pymunk.Body]:
    if isinstance(bodies, pymunk.Body):
        bodies = [bodies]
    try:
        body_list = list(bodies)
    except TypeError:
        raise TypeError(f"bodies: expected pymunk bodies, got {bodies!r}") from None
    if not body_list:
        raise ValueError("bodies: give at least one follower body")
    seen = list(taken)
    for i, body in enumerate(body_list):
        name = f"bodies[{i}]"
        if not isinstance(body, pymunk.Body):
            raise TypeError(f"{name}: expected a pymunk.Body, got {type(body).__name__}")
        if body.body_type != pymunk.Body.DYNAMIC:
            kind = "static" if body.body_type == pymunk.Body.STATIC else "kinematic"
            raise ValueError(f"{name}: a {kind} body cannot be a follower (it must be dynamic)")
        if body.space is not space:
            raise ValueError(f"{name}: the body is not in the space (add it and its shapes first)")
        if not any(not s.sensor for s in body.shapes):
            raise ValueError(f"{name}: the body has no solid shape to take its radius from")
        if body in seen:
            raise ValueError(f"{name}: the body is already a follower")
        seen.append(body)
    return body_list


def _checked_target(space: pymunk.Space, target: Any, followers: Sequence[pymunk.Body]) -> Target:
    if isinstance(target, pymunk.Body):
        if target.space is not space:
            raise ValueError("target: the body is not in the space")
        if target in followers:
            raise ValueError("target: the body is one of the followers")
        return target
    if callable(target):
        _checked_point("target()", target())
        return target  # type: ignore[no-any-return]
    if isinstance(target, str | bytes) or not hasattr(target, "__len__"):
        raise TypeError(
            "target: expected a pymunk.Body, a point (x, y) or a callable returning one, "
            f"got {type(target).__name__}"
        )
    return _checked_point("target", target)


def _checked_bands(
    value: Band | Sequence[Band] | None, radii: list[float], target_radius: float
) -> list[tuple[float, float] | None]:
    """`follow_band` as one (near, far) per follower, or None each: near < far, near at
    least the follower's and the target's radii added."""
    n = len(radii)
    if value is None:
        return [None] * n
    items = list(value)
    if len(items) == 2 and all(isinstance(v, int | float) for v in items):
        items = [tuple(items)] * n
    elif len(items) != n:
        raise ValueError(f"follow_band: {len(items)} bands for {n} followers")
    out: list[tuple[float, float] | None] = []
    for i, (item, r) in enumerate(zip(items, radii, strict=True)):
        where = "follow_band" if n == 1 else f"follow_band[{i}]"
        pair = list(item) if isinstance(item, Sequence) else []
        if len(pair) != 2 or not all(_positive(v) for v in pair):
            raise ValueError(f"{where}: expected (near, far), two positive numbers, got {item!r}")
        near, far = float(pair[0]), float(pair[1])
        if near >= far:
            raise ValueError(f"{where}: near {near:g} must be less than far {far:g}")
        if near < r + target_radius:
            raise ValueError(
                f"{where}: near {near:g} is less than the follower's radius and the "
                f"target's added ({r + target_radius:g})"
            )
        out.append((near, far))
    return out


def _scaled(band: tuple[float, float] | None, k: float) -> tuple[float, float] | None:
    """A band in game units as pathfollow units (`k` units a game unit)."""
    return None if band is None else (band[0] * k, band[1] * k)


class _PerFollower:
    """One value for every follower, or one each: checked and expanded."""

    def __init__(self, n: int) -> None:
        self.n = n

    def _values(self, name: str, value: Any) -> list[Any]:
        if isinstance(value, str | int | float) or value is None:
            return [value] * self.n
        values = list(value)
        if len(values) != self.n:
            raise ValueError(f"{name}: {len(values)} values for {self.n} followers")
        return values

    def names(self, name: str, value: Any) -> list[str]:
        known = controller_names()
        out = []
        for i, v in enumerate(self._values(name, value)):
            if not isinstance(v, str):
                raise TypeError(f"{name}: expected a controller name, got {v!r}")
            if v not in known:
                where = name if self.n == 1 else f"{name}[{i}]"
                raise ValueError(f"{where}: unknown controller {v!r} (known: {', '.join(known)})")
            out.append(v)
        return out

    def distances(self, name: str, value: Any, defaults: list[float]) -> list[float]:
        out = []
        for v, default in zip(self._values(name, value), defaults, strict=True):
            if v is None:
                v = default
            if not _positive(v):
                raise ValueError(f"{name}: must be a positive number of game units, got {v!r}")
            out.append(float(v))
        return out
