"""`pf` and `pf-paper`: the paper's attractive potential field with boid waypoints.

Harsadi, Asmiatun and Putri (2021), sections 2.6, 2.7 and 3.1. The follower is pulled
toward its target by the attractive force of Khatib's potential field, F_att = k1 * rho
(eq. 2). The player carries a field of radius 30 split into areas (rings) 5 wide; boids
and the follower are classified by ring. When an obstacle lies on the way (a swept
line-of-sight test of the follower's disc against walls and moving obstacles,
`Sensing.clear_path`), the follower considers the boids in its ring or closer; for boid A,
follower B and player C the angle beta at B comes from the law of cosines (eq. 3),
cos(beta) = (a^2 + c^2 - b^2) / (2 a c) with a = |BC|, b = |CA|, c = |AB|; the boids are
sorted by beta and one becomes the tentative target. Attraction toward the player
resumes when the player is in sight again.

`pf-paper` is that text as literally as it allows: candidates are the boids in the
follower's ring or closer that the follower can see (a boid it cannot reach is no
"leap"), the largest beta wins ("if angle beta is bigger, boid position gets further
with the obstacles"), the follower chases that boid itself with F_att = k1 * rho toward
it, and keeps it until it reaches it, sees the player, or loses sight of it. Nothing
else: no stall recovery, no avoidance of moving obstacles beyond what the boids do.

`pf` is the improved default. Its departures, each switchable (`PfOptions`) for the
ablation in docs/pf.md:
1. `cost_to_go`: waypoints are fixed points, ranked by |B - A| + D(A), where D is the
   geodesic cost-to-go to the player over the static walls (a navigation function,
   navfield.py; Barraquand and Latombe 1991), with beta as the tie-break, instead of
   the moving boid with the largest beta. The ring filter is dropped: it forbids the
   detours away from the player that U-traps and long walls need. The candidates are
   the visible boids and the visible part of the navigation field's downhill path, so
   a waypoint exists even where no boid is visible. A held waypoint is reviewed every
   `REVIEW_S` for a better one. This removes APF's local minima.
2. `boids`: boids are candidates at all (off: the navigation path only). Kept
   switchable because the ablation shows what the boids add on each map.
3. `full_speed`: the follower runs at max_speed toward its target (Reynolds' "seek")
   instead of at k1 * rho: the paper's law slows it at every intermediate waypoint and
   over the last 5 units to the player (k1 = 1), which costs about half a second per
   episode and lets a walking player keep ahead of it.
4. `avoid_moving`: a velocity-obstacle check over sampled velocities (Fiorini and
   Shiller, IJRR 17(7), 1998) steers around moving obstacles predicted to come within
   reach in the next `HORIZON_S`, so the follower is not struck or pinched
   (avoidance.py; a box is judged by the discs that cover it, not by its bounding
   circle, so a long blocker does not keep the follower a half-length away).
5. `stall_recovery`: if the distance to the player has not shrunk by 0.5 units in
   1.5 s (recovery.py), the follower drops its waypoint and follows the navigation
   field's path alone for 1 s.
6. `live_field`: where obstacles move, the cost-to-go is recomputed every
   `LIVE_REFRESH_S` over the static walls plus the current footprints of the
   obstacles slower than `LINGER_SPEED` of the follower's speed (inflated by the
   follower radius, as `astar` plans), so a door a slow or stopped gate keeps shut is
   no longer the way and a longer open route wins. Faster obstacles will have moved on
   by the time the follower gets there and are left to (4): blocking them too sent
   the follower after a box moving its way on moving.toml (7.3 s -> 9.6 s, seed 0).
   Where the footprints cut the follower off from the player altogether (a blocker
   across the only corridor), the static field is used and the follower waits.
8. `intercept`: with a walking player in sight, the follower heads for the point where
   it meets the player if both keep their velocities (intercept.py; lead pursuit,
   capped at `LEAD_S` ahead) rather than for where the player is now, which draws a
   pursuit curve behind a player walking across its way.
9. `gate_timing`: moving obstacles that shuttle back and forth on a line are learnt
   from what the follower observes, their positions and velocities over time
   (shuttle.py; never the scenario's scripts). Where a slow shuttle's footprint forces
   the live field (6) onto a detour, the detour is weighed against waiting: the wait
   is the first time at which, with the shuttles where their observed motion puts
   them then, the route is no longer than the open one, and waiting wins when it plus
   that route is quicker than the detour. A shuttle whose end of travel touches the
   walls is a gate (it shuts a door): inside its sweep with the gate coming at it, and
   not outrunning it, the follower steps out of the sweep sideways and goes on once the
   gate has passed. A progress watchdog counts the stalls (5) beside each sweep; after
   `WATCH_STALLS` of them that sweep is blocked in the live field for `COSTLY_S`, so
   another door is tried, and not given up again before then (no back and forth
   between two doors). Which moving obstacles the live field plans round is judged
   by their motion relative to the follower (`_in_the_way`): one the follower has
   drawn level with and gains on, heading for the player, no longer blocks (it is
   overtaken, even a slow one); one ahead of the follower moving away
   from it, slower than it and not across its way, does (it will not clear the way,
   so the follower goes round it rather than trailing it). Waypoints are then chosen
   by what those obstacles and the walls hide, not the others (sight.py).
7. `home_step`: when no point of the downhill path is in sight (the follower
pressed against a wall end closer than its clearance, where every swept test hits),
the home step (`recovery.home_step`) back to its own cell's centre stands in for it, so
it is neither lured back by a boid behind it nor sent straight at the player into the
same wall (that held it for the whole episode in 7 of 75 suite mazes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pathfollow.agents.controllers.avoidance import (
    HORIZON_S,
    contact_time,
    covering_discs,
    ranked_velocities,
)
from pathfollow.agents.controllers.base import agent_points, agent_velocity, seek
from pathfollow.agents.controllers.intercept import intercept_point
from pathfollow.agents.controllers.recovery import StallWatch, home_step, visible_path_point
from pathfollow.agents.controllers.shuttle import (
    STILL_SPEED,
    ShuttleTracker,
    step_aside,
    threatening_shuttle,
)
from pathfollow.agents.controllers.sight import PlanningSight
from pathfollow.agents.observation import Observation, Sensing
from pathfollow.base.geometry import Piece, Vec, cosine_law_angles
from pathfollow.model.level import Level
from pathfollow.model.scenario import Scenario
from pathfollow.nav.level_change import LevelChange, free_after
from pathfollow.nav.navfield import NavigationField
from pathfollow.nav.navgrid import WorldGrid

REVIEW_S = 0.25  # s between reviews of a held waypoint (pf)
MAX_VISIBILITY_CHECKS = 48  # boid line-of-sight tests per waypoint choice
AVOID_MARGIN = 0.15  # units of extra clearance kept from moving obstacles
SENSE_RANGE = 6.0  # units beyond an obstacle's extent at which it is considered
HEADINGS = 48  # sampled directions for the velocity-obstacle check
LIVE_REFRESH_S = 0.25  # s between recomputations of the live cost-to-go (pf)
LINGER_SPEED = 0.25  # of max_speed: slower obstacles are blocked in the live field
CROSSING_HORIZON_S = 2.0  # s of the follower's way checked against a gate's motion
CROSSING_MARGIN = 0.05  # units kept from a gate's bounding circle
GATE_TOUCH = 0.3  # units: a shuttle whose end comes this near the walls shuts a door
STEP_ASIDE = 0.6  # units of a step out of a sweep that must be clear of walls
WAIT_STEP_S = 0.5  # s between the waits tried against a detour
MAX_WAIT_S = 10.0  # s: the longest wait weighed against a detour
DETOUR_SLACK = 4.0  # units: a route at most this much longer goes round the shuttle
WATCH_RANGE = 1.5  # units beyond a sweep within which a stall counts against it
WATCH_STALLS = 4  # stalls beside one sweep before its way is made costly
COSTLY_S = 20.0  # s a costly sweep stays blocked in the live field
SIGHT_SLACK = 0.05  # units: an obstacle hides the way within its reach minus this, as
# the world's swept tests are (a follower in ordinary contact is outside)


@dataclass(frozen=True)
class PfOptions:
    """Which departures from the paper are on (all on: `pf`; all off: `pf-paper`)."""

    cost_to_go: bool = True  # rank fixed waypoints by cost-to-go (else: chase largest beta)
    boids: bool = True  # boids are waypoint candidates (off: navigation path only)
    full_speed: bool = True
    avoid_moving: bool = True
    stall_recovery: bool = True
    live_field: bool = True  # the cost-to-go sees slow obstacles' current footprints
    home_step: bool = True  # nothing in sight: step back to the cell centre
    intercept: bool = True  # a walking player in sight: head for where it will be
    gate_timing: bool = True  # learn shuttling gates (wait or detour, step aside, watchdog)
    # and judge moving obstacles by their motion relative to the follower


PAPER = PfOptions(
    cost_to_go=False,
    boids=True,
    full_speed=False,
    avoid_moving=False,
    stall_recovery=False,
    live_field=False,
    home_step=False,
    intercept=False,
    gate_timing=False,
)


PATH_EVERY = 4  # cells between the points of `planned_path`
MAX_PATH_CELLS = 2000  # cells: the longest `planned_path` walked


class PotentialFieldController:
    def __init__(self, options: PfOptions = PfOptions(), name: str = "pf") -> None:
        self.options = options
        self.name = name
        self.waypoint: Vec | None = None
        self.command: Vec = (0.0, 0.0)

    # ------------------------------------------------------------------ episode

    def reset(self, scenario: Scenario, follower: int, rng: np.random.Generator) -> None:
        me = scenario.followers[follower]
        pot = scenario.potential
        self.k1 = pot.k_attract  # 1/s
        self.field_radius = pot.radius  # units
        self.ring_width = pot.range  # units
        self.radius = me.radius
        self.max_speed = me.max_speed
        self.reach_waypoint = me.radius  # units
        self.waypoint = None
        self.waypoint_boid = -1  # index of the chased boid (pf-paper)
        self.next_review = 0.0
        self.stall = StallWatch(near=2.0 * self.reach_waypoint)
        self.command = (0.0, 0.0)
        self.nav: NavigationField | None = None
        self.live: NavigationField | None = None  # the static field minus moving footprints
        self.next_refresh = 0.0  # s: when the live field is next recomputed
        if self.options.cost_to_go or self.options.stall_recovery:
            self.nav = NavigationField(scenario.level.at(0.0), clearance=me.radius)
            if self.options.live_field and scenario.level.obstacles:
                self.live = self.nav.copy()
                self.footprints = WorldGrid(
                    scenario.level.at(0.0), self.nav.cell, me.radius, static_free=self.nav.free
                )
        reach = []  # units: centre distance at which an obstacle touches our margin
        owner, offsets, disc_reach = [], [], []  # the discs covering each obstacle
        for k, ob in enumerate(scenario.level.obstacles):
            reach.append(ob.shape.bounding_radius + self.radius + AVOID_MARGIN)
            for dx, dy, r in covering_discs(ob.shape):
                owner.append(k)
                offsets.append((dx, dy))
                disc_reach.append(r + self.radius + AVOID_MARGIN)
        self.obstacle_reach = reach
        self.sight_reach = [r - AVOID_MARGIN - SIGHT_SLACK for r in reach]  # units
        # Which obstacles the live field blocks, as of its last refresh (`_in_the_way`).
        self.in_the_way = [True] * len(reach)
        self.shuttles: ShuttleTracker | None = None
        self.sight: PlanningSight | None = None
        if self.options.gate_timing and scenario.level.obstacles:
            self.shuttles = ShuttleTracker(len(scenario.level.obstacles))
            if self.live is not None:
                self.sight = PlanningSight()
        self.shuttle_reach = [r - AVOID_MARGIN + CROSSING_MARGIN for r in reach]  # units
        self.gate_flags = [False] * len(scenario.level.obstacles)  # `_gates`, once known
        self.gate_settled = [False] * len(scenario.level.obstacles)  # both its ends judged
        self._take_walls(scenario.level.at(0.0))
        self.stalls_at: dict[int, int] = {}  # shuttle -> stalls beside its sweep
        self.costly_until: dict[int, float] = {}  # shuttle -> s: its sweep is avoided
        self.disc_owner = np.array(owner, dtype=np.intp)
        self.disc_offset = np.array(offsets, dtype=np.float64).reshape(-1, 2)
        self.disc_reach = np.array(disc_reach, dtype=np.float64)
        speeds = self.max_speed * np.array([1.0, 0.8, 0.6, 0.4, 0.2])
        angles = np.arange(HEADINGS) * (2.0 * math.pi / HEADINGS)
        self.velocity_samples = np.concatenate(
            [np.column_stack((s * np.cos(angles), s * np.sin(angles))) for s in speeds]
            + [np.zeros((1, 2))]
        )

    def debug(self) -> dict[str, Vec | None]:
        return {"waypoint": self.waypoint, "force": self.command}

    def planned_path(self, start: Vec) -> list[Vec]:
        """For drawing: the way down the cost-to-go field it last planned on from
        `start` (every PATH_EVERY-th cell centre to the goal's), empty before any."""
        field = self.live if self.live is not None and self.live.planned else self.nav
        if field is None or not field.planned:
            return []
        cells = field.descend(start, MAX_PATH_CELLS)
        if len(cells) < 2:  # at the goal, or no way down from here
            return []
        return [field.centre(c) for c in [*cells[::PATH_EVERY], cells[-1]]]

    def level_changed(self, change: LevelChange) -> None:
        """The static walls changed (a door shut or opened): the navigation field is
        repaired where its free cells flipped (`nav.level_change`), the live field is
        refreshed at the next decision, and the waypoint is chosen again."""
        if self.nav is not None:
            free = free_after(change, self.nav.free, self.nav.cell, self.radius)
            self.nav.restrict(free)
            if self.live is not None:
                self.footprints.static_free = free.reshape(self.footprints.cx.shape)
                self.next_refresh = 0.0
        self._take_walls(change.after)
        self.waypoint, self.waypoint_boid = None, -1
        self.next_review = 0.0

    # ------------------------------------------------------------------ rings

    def ring(self, distance: np.ndarray | float) -> np.ndarray:
        """Area index around the player: 0 for [0, range), ...; outside the field -> last+1."""
        outside = math.ceil(self.field_radius / self.ring_width)
        d = np.asarray(distance, dtype=np.float64)
        rings: np.ndarray = np.where(
            d < self.field_radius, np.floor(d / self.ring_width), outside
        ).astype(np.int64)
        return rings

    # ------------------------------------------------------------------ decisions

    def act(self, obs: Observation) -> Vec:
        f, p = agent_points(obs)
        t = obs.t
        world = obs.sensing
        if self.sight is not None:  # read at every query: a refresh below updates it
            world = self.sight.look(obs.sensing, obs.obstacles, self.sight_reach, self.in_the_way)
        if world.clear_path(f, p):
            self.waypoint, self.waypoint_boid = None, -1
            target = p
            if self.options.intercept:
                ahead = intercept_point(f, p, agent_velocity(obs), self.max_speed)
                if ahead != p and world.clear_path(f, ahead):
                    target = ahead
        else:
            recovering = self.stall.recovering(t)
            if self.options.cost_to_go or recovering:
                nav = self._field(obs, f, p, t)
                self._update_fixed_waypoint(obs, world, nav, f, p, t, recovering)
            else:
                self._update_boid_waypoint(obs, world, f, p)
            target = self.waypoint if self.waypoint is not None else p
        velocity = self._attraction(f, target)
        if self.shuttles is not None:
            self.shuttles.observe(obs.obstacles, obs.obstacle_velocities)
            velocity = self._time_crossing(world, f, target, velocity)
        if self.options.avoid_moving and obs.obstacles.shape[0]:
            velocity = self._avoid_moving(obs, obs.sensing, f, velocity)
        if self.options.stall_recovery and self.stall.update(t, math.dist(f, p)):
            self.waypoint = None
            self.next_review = t
            self._watch_gates(f, t)
        self.command = velocity
        return velocity

    def _attraction(self, f: Vec, target: Vec) -> Vec:
        if self.options.full_speed:
            return seek(f, target, self.max_speed)  # full speed until the player is reached
        rho = math.dist(f, target)  # the paper's F_att = k1 * rho, capped at max speed
        return seek(f, target, min(self.k1 * rho, self.max_speed))

    # pf-paper: chase the boid with the largest beta -----------------------------

    def _update_boid_waypoint(self, obs: Observation, world: Sensing, f: Vec, p: Vec) -> None:
        boids = obs.boids
        i = self.waypoint_boid
        if 0 <= i < boids.shape[0]:
            wp = (float(boids[i, 0]), float(boids[i, 1]))
            if math.dist(f, wp) > self.reach_waypoint and world.clear_path(f, wp):
                self.waypoint = wp
                return
        self.waypoint_boid = self._largest_beta_boid(boids, world, f, p)
        if self.waypoint_boid >= 0:
            b = boids[self.waypoint_boid]
            self.waypoint = (float(b[0]), float(b[1]))
        else:
            self.waypoint = None

    def _largest_beta_boid(self, boids: np.ndarray, world: Sensing, f: Vec, p: Vec) -> int:
        if boids.shape[0] == 0:
            return -1
        to_player = np.hypot(boids[:, 0] - p[0], boids[:, 1] - p[1])  # b = |CA|
        to_follower = np.hypot(boids[:, 0] - f[0], boids[:, 1] - f[1])  # c = |AB|
        a = math.dist(f, p)  # a = |BC|
        eligible = (self.ring(to_player) <= self.ring(a)) & (to_follower > self.reach_waypoint)
        beta = cosine_law_angles(a, to_player, to_follower)
        order = np.flatnonzero(eligible)[np.argsort(-beta[eligible], kind="stable")]
        for i in order[:MAX_VISIBILITY_CHECKS]:
            if world.clear_path(f, (float(boids[i, 0]), float(boids[i, 1]))):
                return int(i)
        return -1

    # pf: fixed waypoints ranked by cost-to-go -----------------------------------

    def _field(self, obs: Observation, f: Vec, p: Vec, t: float) -> NavigationField | None:
        """The cost-to-go to rank by: the live field (moving obstacles' footprints as at
        its last refresh blocked) where it reaches the follower, else the static one."""
        live = self.live
        if live is None:
            return self.nav
        if t >= self.next_refresh:
            self.next_refresh = t + LIVE_REFRESH_S
            positions = [(float(x), float(y)) for x, y in obs.obstacles.tolist()]
            lingering = self._in_the_way(obs, f, p)
            self.in_the_way[:] = lingering
            costly = self._costly_sweeps(t)
            live.restrict(self.footprints.grid(positions, lingering, costly).free)
            if self.shuttles is not None:
                live.to(p)  # the detour to weigh against waiting
                self._wait_or_detour(obs, f, p, positions, lingering, costly)
        live.to(p)
        return live if live.reachable_from(f) else self.nav

    def _wait_or_detour(
        self,
        obs: Observation,
        f: Vec,
        p: Vec,
        positions: list[Vec],
        lingering: list[bool],
        costly: list[tuple[int, Vec, Vec]],
    ) -> None:
        """Where a slow shuttle's footprint forces the live field onto a detour, weigh
        the detour against waiting for the shuttle to move on: the wait is the first
        time (every WAIT_STEP_S up to MAX_WAIT_S) at which, with the shuttles where
        their observed motion puts them then, the route is no longer than the static
        one. Waiting is chosen when it plus that route is quicker than the detour:
        the live field then plans with the shuttles at that time (the follower goes
        to the near door; the velocity-obstacle check keeps it off the shuttle)."""
        live, nav, tracker = self.live, self.nav, self.shuttles
        assert live is not None and nav is not None and tracker is not None
        movers = [i for i, slow in enumerate(lingering) if slow and tracker.is_shuttle(i)]
        if not movers or not live.reachable_from(f):
            return
        nav.to(p)
        direct = _route_cost(nav, f)  # units: the route with no moving obstacle in the way
        detour = _route_cost(live, f)
        if not math.isfinite(direct) or detour <= direct + DETOUR_SLACK:
            return
        trial = nav.copy()
        for k in range(1, int(MAX_WAIT_S / WAIT_STEP_S) + 1):
            wait = k * WAIT_STEP_S
            if wait * self.max_speed + direct >= detour - DETOUR_SLACK:
                return  # waiting can no longer beat the detour
            later = list(positions)
            for i in movers:
                x, y = tracker.position_at(i, np.array([wait]))[0].tolist()
                later[i] = (x, y)
            trial.restrict(self.footprints.grid(later, lingering, costly).free)
            trial.to(p)
            if trial.reachable_from(f) and _route_cost(trial, f) <= direct + DETOUR_SLACK:
                live.restrict(trial.free)
                return

    def _in_the_way(self, obs: Observation, f: Vec, p: Vec) -> list[bool]:
        """Which obstacles to plan around as if they stood still: those slower than
        `LINGER_SPEED` of the follower's speed, a shut gate (at rest) above all. A
        faster one will have moved on by the time the follower gets there; planning
        around where it is now only sends the follower after it (it shadows a blocker
        that moves its way), so it is left to the local avoidance.

        With `gate_timing`, by the obstacle's motion relative to the follower too: an
        obstacle the follower has drawn level with (along the obstacle's motion),
        which the follower gains on along that line when it heads straight for the
        player at full speed, is overtaken and blocks nothing, however slow; one
        ahead within `SENSE_RANGE`, moving away from the follower slower than it and
        across the line to it slower than the linger speed, stays in its way however
        fast, so the field leads round it instead of the follower trailing it."""
        limit = LINGER_SPEED * self.max_speed
        speeds = np.hypot(obs.obstacle_velocities[:, 0], obs.obstacle_velocities[:, 1])
        blocks = [speed < limit for speed in speeds.tolist()]
        if self.shuttles is None:
            return blocks
        to_player = math.dist(f, p)
        for i, ((ox, oy), (vx, vy)) in enumerate(
            zip(obs.obstacles.tolist(), obs.obstacle_velocities.tolist(), strict=True)
        ):
            speed = math.hypot(vx, vy)
            if speed <= STILL_SPEED or speed >= self.max_speed:
                continue
            ux, uy = vx / speed, vy / speed
            level = (f[0] - ox) * ux + (f[1] - oy) * uy  # units the follower is ahead
            onward = (p[0] - f[0]) * ux + (p[1] - f[1]) * uy  # units the player is on
            if level >= 0.0 and to_player > 0.0 and self.max_speed * onward > speed * to_player:
                blocks[i] = False  # heading for the player, it keeps ahead
                continue
            dx, dy = ox - f[0], oy - f[1]
            d = math.hypot(dx, dy)
            if blocks[i] or d <= 0.0 or d > self.obstacle_reach[i] + SENSE_RANGE:
                continue
            away = (vx * dx + vy * dy) / d  # units/s, from the follower
            across = abs(vx * dy - vy * dx) / d  # units/s, across the line to it
            blocks[i] = away > 0.0 and across < limit
        return blocks

    def _update_fixed_waypoint(
        self,
        obs: Observation,
        world: Sensing,
        nav: NavigationField | None,
        f: Vec,
        p: Vec,
        t: float,
        recovering: bool,
    ) -> None:
        wp = self.waypoint
        keep = (
            wp is not None
            and t < self.next_review
            and math.dist(f, wp) > self.reach_waypoint
            and world.clear_path(f, wp)
        )
        if keep:
            return
        self.next_review = t + REVIEW_S
        use_boids = self.options.boids and not recovering
        self.waypoint = self._best_point(obs, world, nav, f, p, boids=use_boids)

    def _best_point(
        self,
        obs: Observation,
        world: Sensing,
        nav: NavigationField | None,
        f: Vec,
        p: Vec,
        boids: bool,
    ) -> Vec | None:
        """The visible point with the lowest estimated cost |F - A| + cost(A).

        First the navigation field's downhill path is scanned from the follower until
        it goes out of sight (a farther visible point on it is never worse, by the
        triangle inequality); with none in sight, the home step (`home_step`) stands
        in for it, so a follower pressed against a wall is not lured back by a boid
        behind it. Then only boids that could beat that are checked for visibility,
        best first.
        """
        best: Vec | None = None
        best_score = math.inf
        if nav is not None:
            best = visible_path_point(nav, world, f, p)
            if best is None and self.options.home_step:
                best = home_step(nav, world, f, p, self.radius)
            if best is not None:
                best_score = self._scores(np.array([best]), nav, f, p)[0]
        if boids and obs.boids.shape[0]:
            points = obs.boids
            score = self._scores(points, nav, f, p)
            to_follower = np.hypot(points[:, 0] - f[0], points[:, 1] - f[1])
            better = (score < best_score) & (to_follower > self.reach_waypoint)
            order = np.flatnonzero(better)[np.argsort(score[better], kind="stable")]
            for i in order[:MAX_VISIBILITY_CHECKS]:
                q = (float(points[i, 0]), float(points[i, 1]))
                if world.clear_path(f, q):
                    return q
        return best

    def _scores(
        self, points: np.ndarray, nav: NavigationField | None, f: Vec, p: Vec
    ) -> np.ndarray:
        to_follower = np.hypot(points[:, 0] - f[0], points[:, 1] - f[1])
        to_player = np.hypot(points[:, 0] - p[0], points[:, 1] - p[1])
        beta = cosine_law_angles(math.dist(f, p), to_player, to_follower)
        to_go = nav.cost(points) if nav is not None else to_player
        score = to_follower + to_go
        result: np.ndarray = score + 1e-3 * beta  # the paper's angle breaks ties
        return result

    # shuttling gates ------------------------------------------------------------

    def _time_crossing(self, world: Sensing, f: Vec, target: Vec, velocity: Vec) -> Vec:
        """Wait clear of a gate's sweep while the gate comes (shuttle.py): inside the
        sweep with a gate coming at it that it does not outrun, the follower steps out
        of the sweep sideways, where it can (clear of walls); once the gate has passed
        the threat is gone and its velocity stands again, so it crosses as the way
        opens. Elsewhere the velocity stands (the velocity-obstacle check steers)."""
        tracker = self.shuttles
        assert tracker is not None
        duration = min(CROSSING_HORIZON_S, math.dist(f, target) / self.max_speed)
        gates = self._gates(tracker)
        i = threatening_shuttle(tracker, f, velocity, duration, self.shuttle_reach, gates)
        if i is None:
            return velocity
        for side in step_aside(tracker, i, f):
            out = (f[0] + side[0] * STEP_ASIDE, f[1] + side[1] * STEP_ASIDE)
            if world.clear_path(f, out):
                return (side[0] * self.max_speed, side[1] * self.max_speed)
        return velocity

    def _gates(self, tracker: ShuttleTracker) -> list[bool]:
        """Which shuttles are gates: at an end of its travel it has been seen to turn
        at, the obstacle touches the static walls (within GATE_TOUCH), as a gate that
        rolls into its door does; a shuttle whose ends lie in the open sweeps a lane."""
        gates, settled = self.gate_flags, self.gate_settled
        for i, known in enumerate(gates):
            if known or settled[i] or not tracker.is_shuttle(i) or not tracker.known_ends(i):
                continue
            touch = self.obstacle_reach[i] - self.radius - AVOID_MARGIN + GATE_TOUCH
            for end in tracker.ends(i):
                if any(
                    piece.distance_to_segment(end, end) <= touch
                    for piece in self._pieces_near(end, touch)
                ):
                    gates[i] = True
            settled[i] = tracker.known_ends(i) == 2  # both ends judged: final
        return gates

    def _take_walls(self, level: Level) -> None:
        """The static wall pieces it judges gates against, and their bounding boxes."""
        self.pieces = [piece for _, piece in level.wall_pieces()]
        self.piece_bounds = [piece.bounds() for piece in self.pieces]

    def _pieces_near(self, p: Vec, reach: float) -> list[Piece]:
        """The static wall pieces whose bounding box comes within `reach` of p: every
        piece within `reach` of p is among them (a cheap test before the exact one)."""
        x, y = p
        return [
            piece
            for piece, (x0, y0, x1, y1) in zip(self.pieces, self.piece_bounds, strict=True)
            if x0 - reach <= x <= x1 + reach and y0 - reach <= y <= y1 + reach
        ]

    def _watch_gates(self, f: Vec, t: float) -> None:
        """A stall beside a shuttle's sweep, again and again: make that way costly for
        a while (the live field then blocks the whole sweep) so another way is tried."""
        tracker = self.shuttles
        if tracker is None:
            return
        near = [
            i
            for i in range(len(tracker.tracks))
            if tracker.sweep(i) is not None
            and tracker.sweep_distance(i, f) < self.shuttle_reach[i] + WATCH_RANGE
        ]
        for i in near:
            self.stalls_at[i] = self.stalls_at.get(i, 0) + 1
            if self.stalls_at[i] >= WATCH_STALLS and self.costly_until.get(i, -1.0) < t:
                self.costly_until[i] = t + COSTLY_S
                self.stalls_at[i] = 0
                self.next_refresh = t  # re-plan now

    def _costly_sweeps(self, t: float) -> list[tuple[int, Vec, Vec]]:
        """The sweeps the watchdog has made costly, as (obstacle, one end, other end)."""
        tracker = self.shuttles
        found = []
        if tracker is not None:
            for i, until in self.costly_until.items():
                ends = tracker.sweep(i)
                if until > t and ends is not None:
                    found.append((i, *ends))
        return found

    # moving obstacles -----------------------------------------------------------

    def _avoid_moving(self, obs: Observation, world: Sensing, f: Vec, desired: Vec) -> Vec:
        # Cheap scalar check of the desired velocity first: most ticks end here.
        reach_all = self.obstacle_reach
        near: list[int] = []
        threatened = False
        for i, ((ox, oy), (ovx, ovy)) in enumerate(
            zip(obs.obstacles.tolist(), obs.obstacle_velocities.tolist(), strict=True)
        ):
            dx, dy = ox - f[0], oy - f[1]
            reach = reach_all[i]
            if dx * dx + dy * dy >= (reach + SENSE_RANGE) ** 2:
                continue
            near.append(i)
            if not threatened:
                threatened = (
                    contact_time(desired[0] - ovx, desired[1] - ovy, dx, dy, reach) < HORIZON_S
                )
        if not threatened:  # judged on bounding circles: safe then is safe for sure
            return desired
        mask = np.zeros(len(reach_all), dtype=np.bool_)
        mask[near] = True
        cand = self.velocity_samples
        # Prefer safe velocities close to the desired one; unsafe ones by later contact.
        order = ranked_velocities(
            cand, desired[0], desired[1], f[0], f[1], obs.obstacles,
            obs.obstacle_velocities, mask, self.disc_owner, self.disc_offset,
            self.disc_reach, 3.0 * self.max_speed, 8,
        )  # fmt: skip
        for i in order.tolist():
            v = (float(cand[i, 0]), float(cand[i, 1]))
            ahead = (f[0] + v[0] * 0.2, f[1] + v[1] * 0.2)
            if (v[0] == 0.0 and v[1] == 0.0) or world.clear_path(f, ahead):
                return v
        return desired


def _route_cost(field: NavigationField, f: Vec) -> float:
    """Units from f to the field's goal: to its nearest free cell, then the field's
    cost-to-go from there (f may stand inside a blocked footprint's margin)."""
    cell = field.nearest_free(f)
    return float(field.dist[cell]) + math.dist(f, field.centre(cell))
