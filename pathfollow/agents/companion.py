"""Companion follow spots: where each follower in follow mode should stand, so that it
walks with the player as a game's companion does and never stands in the player's way.

A layer above the controllers: each step it picks each follower's follow spot, a point
near the player, and the follower's controller is asked to get there (the spot is the
target its observation shows), so it works the same with every controller. The choice
follows the game anchors of a companion's follow behaviour:

- **A band, not one distance** (Half-Life 2's follow behaviour, source-sdk-2013
  ai_behavior_follow.cpp, stops inside a range round the player and stays put until the
  player is beyond it). A follower keeps its centre between `near` and `far` of the
  player's (`Band`); while the player stands and the follower is in the band, in sight
  and out of the player's way, its spot is where it stands: it rests.
- **Candidate spots scored** (Ellie in The Last of Us: spots generated round the player,
  filtered by rays and scored, "not in front of the player" among the terms; M.
  Dyckhoff, "Ellie: Buddy AI in The Last of Us", GDC 2014, and Game AI Pro 2 ch. 35).
  Candidates lie on rings in the band at SPOT_ANGLES angles round the player, just
  beside the player's predicted path on either side (ASIDE_LATERALS beyond its margin,
  and just beyond the band's near edge), at the player's own trail at the preferred
  distance (the way it came: the natural spot, counted as behind), and, in a squad's
  formation, at the member's slot and its place in single file (agents/formation.py). A
  candidate is refused when its disc does not fit there (walls and obstacles,
  `Sensing.clearance`), when it lies in the player's predicted path (within the radii
  added plus PATH_MARGIN of where the player walks in the next PATH_HORIZON_S: its
  scripted walk where there is one, else its velocity), when the straight way to it,
  seen from the walking player, passes nearer the player than the radii added plus
  PASS_MARGIN (the follower would walk into it), when a moving obstacle's bounding disc
  sweeps over it in the next SWEEP_S, when a squad mate has already taken a spot that
  near, or where a mate stands now. The rest are scored: ahead of the player's heading
  costs most, beside it less, behind it nothing (W_AHEAD); no line of sight past the
  walls to the player costs W_SIGHT; a spot the follower cannot walk to in a straight
  line costs W_DETOUR; the time to get there costs W_TRAVEL a second; leaving the
  preferred distance costs W_DISTANCE over the band's width; less than WANT_ROOM of room
  round the follower's disc costs W_ROOM over WANT_ROOM; nearer the player's predicted
  walk than the band's near edge costs up to W_PASS (the farther aside, the less of the
  player's pass lies inside the band); a formation's slot is worth W_SLOT twice, its
  place in single file once.
- **Hysteresis**: the spot in use is kept unless it becomes refused or, at the next
  look (every LOOK_EVERY_S), another beats it by SWITCH_GAIN; so the follower neither
  creeps nor dithers between two spots.

A spot behind or beside the walking player moves with it (an offset from the player's
centre, with the player's velocity), so the follower trails it; a spot ahead of the
walking player, beside its path, stays where it is (the follower steps aside and lets
the player pass), as does a resting follower's. Where no candidate is left (a corridor
too narrow to let the player by), the spot is ahead on the player's heading, LEAD_AHEAD
on or just beyond where its predicted walk turns back, so the follower walks ahead out
of the way until there is room to step aside.

Units are the simulation's (a follower's radius is 0.5 by default), times seconds.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pathfollow.agents.observation import Sensing
from pathfollow.base.geometry import Vec, point_segment_distance

PATH_HORIZON_S = 2.0  # s of the player's walk ahead that spots keep out of
PATH_STEP_S = 0.2  # s between the predicted points of that walk
PATH_MARGIN = 0.15  # units beyond the radii added that spots keep from the predicted path
PASS_MARGIN = 0.1  # units beyond the radii added the way to a spot keeps from the player
WALL_GAP = 0.05  # units beyond its radius a spot keeps from walls and obstacles
WANT_ROOM = 0.5  # units of room round the follower's disc a spot is not scored down within
MATE_GAP = 0.3  # units beyond the radii added two squad mates' spots keep apart
LEAD_AHEAD = 3.5  # units ahead along the predicted path of the spot of last resort
LOOK_EVERY_S = 0.25  # s between looks for a better spot while the one in use holds
SWITCH_GAIN = 0.3  # score another spot must beat the one in use by
SWEEP_S = 1.0  # s of a moving obstacle's motion ahead that spots keep out of
NO_MOVERS = np.empty((0, 5))
HIDDEN_ANGLE = math.radians(120.0)  # off the player's heading beyond which it cannot see
REST_RADIUS = 0.1  # units from a spot that stays put within which the follower holds still
MOVING_SPEED = 0.2  # units/s: a player slower than this stands (its heading is kept)
RING_SHARES = (0.5, 0.2, 0.8)  # where the rings lie in the band (0 near, 1 far), preferred first
SPOT_ANGLES = 16  # candidates per ring, evenly round the player
TRAIL_STEP = 0.1  # units between the points kept of the player's trail
TRAIL_POINTS = 100  # points of it kept (10 units of walk)
TRAIL_JUMP = 1.0  # units: a step longer than this moved the player; its trail restarts
ASIDE_LATERALS = (0.03, 0.3)  # units beyond the path's margin of the candidates beside it
PASS_SLACK = 0.05  # units beyond the band's near edge of the farthest candidates aside

W_AHEAD = 3.0  # score of a spot straight ahead of the heading (beside: half, behind: 0)
W_SIGHT = 2.0  # score of a spot without a line of sight to the player
W_DETOUR = 1.0  # score of a spot the follower cannot walk to in a straight line
W_TRAVEL = 0.5  # score per second of the way to the spot at max speed
W_DISTANCE = 0.5  # score of leaving the preferred distance by the band's width
W_ROOM = 0.5  # score of a spot with no room round the disc (linear to WANT_ROOM)
W_PASS = 1.0  # score of a spot on the player's predicted walk (to 0 at the near edge)
W_SLOT = 2.0  # score taken off a formation slot (twice: off its place in single file once)


@dataclass(frozen=True)
class Band:
    """Centre distances from the player (units) a companion keeps: never nearer than
    `near` (the player's personal space), back within `far`, resting at `preferred`."""

    near: float
    far: float
    preferred: float

    def holds(self, d: float) -> bool:
        """Whether a centre distance d (units) lies in the band."""
        return self.near <= d <= self.far


@dataclass(frozen=True)
class PlayerTrack:
    """What the companions know of the player this step: where it is, how it moves, its
    heading (unit, or None before it has ever walked or been seen to be about to) and
    its predicted path (positions PATH_STEP_S apart from now to PATH_HORIZON_S)."""

    position: Vec
    velocity: Vec
    radius: float
    heading: Vec | None
    path: np.ndarray  # (K, 2) units
    trail: tuple[Vec, ...] = ()  # where it has walked, newest first, TRAIL_STEP apart
    # The moving obstacles that move: rows (x, y, vx, vy, bounding radius), units(/s).
    movers: np.ndarray = field(default_factory=lambda: NO_MOVERS)

    @functools.cached_property
    def path_points(self) -> list[Vec]:
        """`path` as plain floats, for the one-point tests."""
        return [(x, y) for x, y in self.path.tolist()]

    @property
    def walking(self) -> bool:
        """The player moves faster than MOVING_SPEED."""
        return math.hypot(*self.velocity) > MOVING_SPEED

    def behind(self, distance: float) -> Vec | None:
        """The point of its trail `distance` units (straight) from its centre, where it
        walked a moment ago; None while the trail is shorter."""
        px, py = self.position
        last = self.position
        for point in self.trail:
            d = math.hypot(point[0] - px, point[1] - py)
            if d >= distance:
                d0 = math.hypot(last[0] - px, last[1] - py)
                u = (distance - d0) / (d - d0) if d > d0 else 1.0
                return (last[0] + (point[0] - last[0]) * u, last[1] + (point[1] - last[1]) * u)
            last = point
        return None


PREDICTION_TIMES = tuple(k * PATH_STEP_S for k in range(round(PATH_HORIZON_S / PATH_STEP_S) + 1))


class PlayerWatch:
    """Keeps the player's heading from step to step and makes each step's `PlayerTrack`."""

    def __init__(self, radius: float) -> None:
        self.radius = radius
        self.heading: Vec | None = None  # the last walking heading
        self.trail: deque[Vec] = deque(maxlen=TRAIL_POINTS)  # newest first

    def track(
        self,
        position: Vec,
        velocity: Vec,
        future: Sequence[Vec] | None,
        movers: np.ndarray | None = None,
    ) -> PlayerTrack:
        """This step's track: `future`, the scripted positions at PREDICTION_TIMES from
        now where the player walks a script, else a straight walk at `velocity`; and
        `movers`, the moving obstacles (rows x, y, vx, vy, bounding radius)."""
        speed = math.hypot(*velocity)
        if speed > MOVING_SPEED:
            self.heading = (velocity[0] / speed, velocity[1] / speed)
        trail = self.trail
        if trail and math.dist(trail[0], position) > TRAIL_JUMP:
            trail.clear()  # it was moved, not walked: the old trail leads nowhere
        if not trail or math.dist(trail[0], position) >= TRAIL_STEP:
            trail.appendleft(position)
        if future is not None:
            path = np.array(future, dtype=np.float64)
        else:
            times = np.array(PREDICTION_TIMES)[:, None]
            path = np.array(position)[None, :] + times * np.array(velocity)[None, :]
        heading = self.heading
        ahead = path[-1] - np.array(position)
        reach = float(np.hypot(*ahead))
        if speed <= MOVING_SPEED and reach > 2.0 * self.radius:  # about to walk: that way
            heading = (float(ahead[0]) / reach, float(ahead[1]) / reach)
        movers = NO_MOVERS if movers is None else movers
        return PlayerTrack(position, velocity, self.radius, heading, path, tuple(trail), movers)


@dataclass(frozen=True)
class Slot:
    """A member's place in a formation this step: its offset from the player's centre
    (units, turned with the heading) and how far behind along the player's trail its
    place in single file is (units)."""

    offset: Vec
    depth: float


@dataclass
class Spot:
    """A chosen follow spot: an offset from the player's centre that moves with it, or a
    fixed point (`fixed`); a spot on the player's trail (`trail`, the distance behind
    it) is an offset renewed every step."""

    point: Vec  # units: the offset, or the fixed point
    fixed: bool
    chosen_at: float  # s
    trail: float | None = None  # units behind the player along its trail
    slot: bool = False  # its formation slot, turned with the player's heading

    def where(self, player: Vec) -> Vec:
        """The spot's position (units) with the player at `player`."""
        if self.fixed:
            return self.point
        return (player[0] + self.point[0], player[1] + self.point[1])


class Companion:
    """One follower's follow-spot chooser (module docstring)."""

    def __init__(self, band: Band, radius: float, max_speed: float, phase: float = 0.0) -> None:
        self.band = band
        self.radius = radius
        self.max_speed = max_speed
        # s: its first spot counts as chosen this long ago, so a squad's companions
        # look again in different steps rather than all in one.
        self.phase = phase
        self.spot: Spot | None = None
        self._slot: Slot | None = None  # this step's formation slot
        self._mates: Sequence[Vec] = ()  # where the squad mates stand this step
        self.fallback = False  # the last spot was the one of last resort

    def target(
        self,
        t: float,
        follower: Vec,
        player: PlayerTrack,
        sensing: Sensing,
        taken: Sequence[Vec] = (),
        slot: Slot | None = None,
        mates: Sequence[Vec] = (),
    ) -> tuple[Vec, Vec]:
        """The follow spot (units) and its velocity (units/s) at time t for the
        follower at `follower`, its mates' spots `taken` already; `slot`, its place in
        a formation this step (agents/formation.py), comes first where it is allowed;
        a new spot is never one where a mate (at `mates`) stands now."""
        spot = self.spot
        self._slot = slot
        self._mates = mates
        if spot is not None and spot.slot:
            if slot is None:
                spot = self.spot = None
            else:
                spot.point = slot.offset  # the slot turns with the player's heading
        if spot is not None and spot.trail is not None and player.walking:
            behind = player.behind(spot.trail)  # the trail spot walks on with the player
            if behind is None:
                spot = self.spot = None
            else:
                px, py = player.position
                spot.point = (behind[0] - px, behind[1] - py)
        if spot is not None and not spot.fixed:
            heading = player.heading
            ahead = heading is not None and (
                spot.point[0] * heading[0] + spot.point[1] * heading[1] > 0.0
            )
            if not player.walking or ahead:
                # The player stopped, or turned towards it: the spot stays where it is
                # (the follower rests there, or lets the player pass).
                spot = self.spot = Spot(spot.where(player.position), True, spot.chosen_at)
        due = spot is None or t - spot.chosen_at >= LOOK_EVERY_S - 1e-9 or self.fallback
        if spot is not None and not self._still_good(spot, follower, player, sensing, taken):
            spot, due = None, True
        if due:
            first = self.spot is None and spot is None
            spot = self._choose(
                t - (self.phase if first else 0.0), follower, player, sensing, taken, spot
            )
            self.spot = spot
        assert spot is not None
        here = spot.where(player.position)
        velocity = (0.0, 0.0) if spot.fixed else player.velocity
        return here, velocity

    def resting(self, follower: Vec) -> bool:
        """Whether the follower at `follower` is at its spot and the spot stays put
        (within REST_RADIUS of a fixed spot): it holds still, with no command."""
        spot = self.spot
        return spot is not None and spot.fixed and math.dist(spot.point, follower) <= REST_RADIUS

    def hidden_spot(
        self, player: PlayerTrack, sensing: Sensing, others: Sequence[Vec]
    ) -> Vec | None:
        """Where a companion moved by a teleport appears: the best ring candidate behind
        the player (more than HIDDEN_ANGLE off its heading, out of its view; any when it
        has none) that fits, lies out of the predicted path and of moving obstacles'
        sweeps, and is clear of the squad mates at `others`; None when none is."""
        px, py = player.position
        offsets = self._ring_rows(RING_UNITS)
        lengths = np.hypot(offsets[:, 0], offsets[:, 1])
        band = self.band
        score = W_DISTANCE * np.abs(lengths - band.preferred) / (band.far - band.near)
        ok = np.ones(len(offsets), dtype=bool)
        if player.heading is not None:
            hx, hy = player.heading
            cosine = (offsets[:, 0] * hx + offsets[:, 1] * hy) / lengths
            ok &= cosine < math.cos(HIDDEN_ANGLE)
            score += W_AHEAD * (1.0 + cosine) / 2.0
        # Out of the path and the sweeps; mates where they stand, not where they aim.
        ok &= self._allowed(offsets, (px, py), player, others, passing=False)
        self.spot = None
        for k in np.argsort(score, kind="stable").tolist():
            point = (px + float(offsets[k, 0]), py + float(offsets[k, 1]))
            if ok[k] and sensing.clearance(point) >= self.radius + WALL_GAP:
                return point
        return None

    # ------------------------------------------------------------------ judging

    def _still_good(
        self, spot: Spot, follower: Vec, player: PlayerTrack, sensing: Sensing, taken: Sequence[Vec]
    ) -> bool:
        """Whether the spot in use may stay: not refused now (a fixed one also still in
        the band, and a resting one only while the player stands)."""
        if self.fallback:
            return False
        here = spot.where(player.position)
        if spot.fixed:
            if math.dist(here, player.position) > self.band.far:
                return False
            there = math.dist(here, follower) <= self.radius
            if there and not self.band.holds(math.dist(follower, player.position)):
                return False  # it got there, and there it is out of the band
        # A mate's spot refuses the spot in use only once the two would touch (to
        # choose one it must be MATE_GAP clearer): mates do not chase each other off.
        ok = self._point_allowed(here, follower, player, taken, mate_gap=0.0)
        return ok and sensing.clearance(here) >= self.radius + WALL_GAP

    def _point_allowed(
        self, here: Vec, follower: Vec, player: PlayerTrack, taken: Sequence[Vec], mate_gap: float
    ) -> bool:
        """`_allowed` for one point (units), in plain floats: the test of the spot in
        use, made every step, where numpy's overhead on one row would dominate."""
        px, py = player.position
        hx, hy = here
        touching = self.radius + player.radius
        path = player.path_points
        if len(path) == 1:
            near_path = math.dist(here, path[0])
        else:
            near_path = min(point_segment_distance(here, a, b) for a, b in itertools.pairwise(path))
        if near_path < touching + PATH_MARGIN:
            return False
        start = (follower[0] - px, follower[1] - py)
        way = point_segment_distance((0.0, 0.0), start, (hx - px, hy - py))
        if way < min(touching + PASS_MARGIN, math.hypot(*start) - 1e-9):
            return False
        if any(math.dist(here, mate) < 2.0 * self.radius + mate_gap for mate in taken):
            return False
        for x, y, vx, vy, reach in player.movers.tolist():
            swept = point_segment_distance(here, (x, y), (x + vx * SWEEP_S, y + vy * SWEEP_S))
            if swept < reach + self.radius + WALL_GAP:
                return False
        return True

    def _allowed(
        self,
        offsets: np.ndarray,
        follower: Vec,
        player: PlayerTrack,
        taken: Sequence[Vec],
        passing: bool = True,
        mate_gap: float = MATE_GAP,
        standing: Sequence[Vec] = (),
        near_path: np.ndarray | None = None,
    ) -> np.ndarray:
        """Which offsets (M, 2) from the player pass the geometric tests: out of the
        predicted path (`near_path`, each one's distance to it, where already known), a
        way to them that keeps clear of the player (unless `passing` is False), clear
        of moving obstacles' sweeps, of the mates' spots `taken` and of where the mates
        at `standing` stand."""
        px, py = player.position
        points = offsets + np.array([px, py])
        touching = self.radius + player.radius
        if near_path is None:
            near_path = _distance_to_path(points, player.path)
        ok = near_path >= touching + PATH_MARGIN
        if passing:  # the way there, in the walking player's frame, from the follower
            start = np.array([follower[0] - px, follower[1] - py])
            now = float(np.hypot(*start))
            ok &= _segment_distance(start, offsets) >= min(touching + PASS_MARGIN, now - 1e-9)
        for mate in taken:
            gap = np.hypot(points[:, 0] - mate[0], points[:, 1] - mate[1])
            ok &= gap >= 2.0 * self.radius + mate_gap
        for mate in standing:  # no spot where a mate stands: it could not get there
            ok &= np.hypot(points[:, 0] - mate[0], points[:, 1] - mate[1]) >= 2.0 * self.radius
        for x, y, vx, vy, reach in player.movers.tolist():
            # Where the obstacle sweeps in the next SWEEP_S, by its bounding disc.
            swept = np.array([[x, y], [x + vx * SWEEP_S, y + vy * SWEEP_S]])
            ok &= _distance_to_path(points, swept) >= reach + self.radius + WALL_GAP
        return ok

    def _choose(
        self,
        t: float,
        follower: Vec,
        player: PlayerTrack,
        sensing: Sensing,
        taken: Sequence[Vec],
        current: Spot | None,
    ) -> Spot:
        """The best-scoring candidate (module docstring), the spot in use winning ties
        within SWITCH_GAIN; the spot of last resort when none is allowed."""
        band = self.band
        px, py = player.position
        walking = player.walking
        if not walking and self._can_rest(follower, player, sensing, taken):
            self.fallback = False
            return Spot(follower, True, t)
        offsets, fixed, trail, slots = self._candidates(follower, player, current)
        beside = _distance_to_path(offsets + np.array(player.position), player.path)
        ok = self._allowed(offsets, follower, player, taken, standing=self._mates, near_path=beside)
        lengths = np.hypot(offsets[:, 0], offsets[:, 1])
        score = W_DISTANCE * np.abs(lengths - band.preferred) / (band.far - band.near)
        if player.heading is not None:
            hx, hy = player.heading
            cosine = (offsets[:, 0] * hx + offsets[:, 1] * hy) / np.maximum(lengths, 1e-12)
            # The trail's point is behind by definition: the way the player came; a
            # formation's slot is where the formation puts it.
            score += np.where(trail | slots, 0.0, W_AHEAD * (1.0 + cosine) / 2.0)
        score -= np.where(slots, W_SLOT, 0.0)  # its slot, or its place in single file
        score -= np.where(slots & ~trail, W_SLOT, 0.0)
        start = np.array([follower[0] - px, follower[1] - py])
        way = np.hypot(offsets[:, 0] - start[0], offsets[:, 1] - start[1])
        score += W_TRAVEL * way / self.max_speed
        # Beside the player's predicted walk, the farther from it the less of the pass
        # lies inside the band's near edge.
        score += W_PASS * np.maximum(0.0, band.near - beside) / band.near
        if current is not None:
            score[0] -= SWITCH_GAIN  # the spot in use comes first (`_candidates`)
        best: tuple[float, int] | None = None
        order = np.argsort(score, kind="stable")
        for k in order.tolist():
            if not ok[k]:
                continue
            base = float(score[k])
            if best is not None and base >= best[0]:
                break  # the checks below only add: nothing later can win
            point = (px + float(offsets[k, 0]), py + float(offsets[k, 1]))
            room = sensing.clearance(point) - self.radius
            if room < WALL_GAP:
                continue
            total = base + W_ROOM * max(0.0, WANT_ROOM - room) / WANT_ROOM
            if not sensing.line_of_sight(point, player.position, 0.0, False):
                total += W_SIGHT
            if not sensing.clear_path(follower, point, False):
                total += W_DETOUR
            if best is None or total < best[0]:
                best = (total, k)
        if best is None:
            self.fallback = True
            return Spot(self._lead(player, sensing), True, t)
        self.fallback = False
        k = best[1]
        offset = (float(offsets[k, 0]), float(offsets[k, 1]))
        if current is not None and k == 0:
            return Spot(current.point, current.fixed, t, current.trail, current.slot)
        if fixed[k] or not walking:
            return Spot((px + offset[0], py + offset[1]), True, t)
        if trail[k]:
            depth = self._slot.depth if slots[k] and self._slot is not None else None
            return Spot(offset, False, t, depth or self.band.preferred)
        return Spot(offset, False, t, None, bool(slots[k]))

    def _can_rest(
        self, follower: Vec, player: PlayerTrack, sensing: Sensing, taken: Sequence[Vec]
    ) -> bool:
        """Whether the follower may rest where it stands (the player standing): in the
        band, not refused, and in sight of the player."""
        stand = (follower[0] - player.position[0], follower[1] - player.position[1])
        if not self.band.holds(math.hypot(*stand)):
            return False
        if not self._allowed(np.array([stand]), follower, player, taken)[0]:
            return False
        return sensing.line_of_sight(follower, player.position, 0.0, False)

    def _candidates(
        self, follower: Vec, player: PlayerTrack, current: Spot | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Candidate offsets from the player (M, 2), whether each stays put, whether it
        is on the player's trail and whether it is the formation's: the spot in use
        first (if any), then the formation slot and its place in single file along the
        trail (in a formation), then the point of the trail at the preferred distance
        (the way the player came), then the rings. While the player walks, a ring spot
        ahead of its heading stays put, the others move with the player."""
        band = self.band
        px, py = player.position
        rows: list[tuple[float, float]] = []
        fixed: list[bool] = []
        trail: list[bool] = []
        slots: list[bool] = []

        def add(offset: Vec, stays: bool, on_trail: bool, in_formation: bool) -> None:
            rows.append(offset)
            fixed.append(stays)
            trail.append(on_trail)
            slots.append(in_formation)

        def off(point: Vec) -> Vec:
            return (point[0] - px, point[1] - py)

        if current is not None:
            add(off(current.where(player.position)), current.fixed, False, False)
        slot = self._slot
        if slot is not None:
            add(slot.offset, False, False, True)
            single = player.behind(slot.depth) if player.walking else None
            if single is not None:
                add(off(single), False, True, True)
        behind = player.behind(band.preferred) if player.walking else None
        if behind is not None:
            add(off(behind), False, True, False)
        heading = player.heading
        units = RING_UNITS
        if heading is not None:  # just clear of the path, on either side, ahead and behind
            hx, hy = heading
            aside = []
            clear = self.radius + player.radius + PATH_MARGIN
            sides = [clear + lateral for lateral in ASIDE_LATERALS]
            if band.near + PASS_SLACK > sides[-1]:  # far enough aside to be passed in band
                sides.append(band.near + PASS_SLACK)
            for side in sides:
                for radius in self._rings():
                    if side < radius:
                        along = math.sqrt(radius * radius - side * side)
                        for a, b in (
                            (along, side),
                            (along, -side),
                            (-along, side),
                            (-along, -side),
                        ):
                            aside.append(((a * hx - b * hy) / radius, (a * hy + b * hx) / radius))
            if aside:
                units = np.vstack([RING_UNITS, np.array(aside)])
        ring_rows = self._ring_rows(units)
        if heading is not None and player.walking:
            ahead = units[:, 0] * heading[0] + units[:, 1] * heading[1] > 0.0
            ring_fixed = np.tile(ahead, len(RING_SHARES))
        else:
            ring_fixed = np.zeros(len(ring_rows), dtype=bool)
        head = np.array(rows, dtype=np.float64).reshape(-1, 2)
        none = np.zeros(len(ring_rows), dtype=bool)
        return (
            np.vstack([head, ring_rows]),
            np.concatenate([np.array(fixed, dtype=bool), ring_fixed]),
            np.concatenate([np.array(trail, dtype=bool), none]),
            np.concatenate([np.array(slots, dtype=bool), none]),
        )

    def _rings(self) -> list[float]:
        """The radii (units) of the candidate rings in the band."""
        band = self.band
        return [band.near + share * (band.far - band.near) for share in RING_SHARES]

    def _ring_rows(self, units: np.ndarray) -> np.ndarray:
        """The candidates of the rings (M, 2): every direction of `units` (K, 2) at each
        ring's radius, ring by ring."""
        rings = np.array(self._rings())
        rows: np.ndarray = (rings[:, None, None] * units[None, :, :]).reshape(-1, 2)
        return rows

    def _lead(self, player: PlayerTrack, sensing: Sensing) -> Vec:
        """The spot of last resort, on the player's heading: LEAD_AHEAD ahead, or nearer
        where the predicted walk turns back sooner (just beyond the farthest point it
        reaches along the heading), pulled back to the first point with room for the
        follower's disc; the player's own centre when it has no heading."""
        heading = player.heading
        px, py = player.position
        if heading is None:
            return (px, py)
        hx, hy = heading
        reach = float(np.max((player.path[:, 0] - px) * hx + (player.path[:, 1] - py) * hy))
        clear = self.radius + player.radius + PATH_MARGIN
        lead = min(LEAD_AHEAD, max(reach, 0.0) + clear)
        for share in (1.0, 0.75, 0.5):
            point = (px + hx * lead * share, py + hy * lead * share)
            if sensing.clearance(point) >= self.radius + WALL_GAP:
                return point
        return point


def _unit_circle(n: int) -> list[tuple[float, float]]:
    """n unit vectors evenly round the circle, the first along +x."""
    angles = np.arange(n) * (2.0 * math.pi / n)
    return [(float(x), float(y)) for x, y in zip(np.cos(angles), np.sin(angles), strict=True)]


RING_UNITS = np.array(_unit_circle(SPOT_ANGLES))  # (SPOT_ANGLES, 2): the rings' directions


def _distance_to_path(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Each point's (M, 2) distance (units) to the polyline `path` (K, 2)."""
    if len(path) == 1:
        return np.asarray(np.hypot(points[:, 0] - path[0, 0], points[:, 1] - path[0, 1]))
    a = path[:-1][None, :, :]
    ab = (path[1:] - path[:-1])[None, :, :]
    ap = points[:, None, :] - a
    length2 = np.maximum((ab**2).sum(axis=2), 1e-18)
    u = np.clip((ap * ab).sum(axis=2) / length2, 0.0, 1.0)
    nearest = a + u[:, :, None] * ab
    d = np.hypot(points[:, None, 0] - nearest[:, :, 0], points[:, None, 1] - nearest[:, :, 1])
    return np.asarray(d.min(axis=1))


def _segment_distance(start: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """The least distance (units) from the origin to each segment from `start` (2,) to
    a row of `ends` (M, 2)."""
    ab = ends - start[None, :]
    length2 = np.maximum((ab**2).sum(axis=1), 1e-18)
    u = np.clip(-(ab @ start) / length2, 0.0, 1.0)
    nearest = start[None, :] + u[:, None] * ab
    return np.asarray(np.hypot(nearest[:, 0], nearest[:, 1]))
