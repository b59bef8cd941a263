"""Arrival and station-keeping: how every follower walks with the player in follow mode.

A controller's command is built to get to the player fast; once there it keeps pushing
at full speed into the target, which (with the player a body since format v1.4) makes
the follower press against the player and jitter. Near the target and in clear sight of
it, the command is replaced by Reynolds' "arrival" ("Steering Behaviors For Autonomous
Characters", GDC 1999): the desired velocity is the target's own velocity plus a pull
toward it that fades to zero at the follow distance. So a follower arriving at a
standing player slows down and stops at the follow distance without overshoot, holds
still there (no command at all, so nothing to oscillate), trails a walking player at
the follow distance with the player's own velocity, and sets off again as soon as
the player walks away. Pushed closer than the follow distance by more than BACK_SLACK
(a blocker shoved it against the player, or the player walked into it), it steps
back, where the way back is clear (it never backs into walls to make room), and where
it is not (a wall behind it, the player walking at it), steps aside, across the line to
the player, to the side the player is not heading for; within BACK_SLACK it holds. Out
of sight of the target, or farther than the braking zone, the controller's command
stands: navigation is the controller's job; but within the follow
distance a command that closes on the target is replaced by holding still, so a
follower never charges a player it cannot see past (one a moving obstacle has shoved
against it, or one round a door's edge). A follower ahead of the walking target and
near its line (within WAY_AHEAD ahead, nearer the line than the radii added plus
WAY_MARGIN) also steps out across the line, to the side it is on, fast enough to be
clear before the target gets there (`_make_way`), so it does not stand in the way of a
player walking at it or past it (Ellie's rule in The Last of Us: a companion never
blocks the player's path).

The pull is the speed from which a constant deceleration a stops the follower exactly
at the follow distance, sqrt(2 a (d - follow)), with a = max_speed / BRAKE_S (it could
stop from full speed in BRAKE_S); so the braking zone is max_speed * BRAKE_S / 2 deep
(1.25 units at 5 units/s) and arriving costs about BRAKE_S / 2 more than running in at
full speed. Reynolds' linear ramp (speed proportional to the distance left) only tends
to the follow distance, and a long ramp costs seconds. The pull never drops below
CREEP_SPEED outside the follow distance, so the discrete steps get there, and the
follower then holds, at most CREEP_SPEED * dt inside it.
"""

from __future__ import annotations

import math

from pathfollow.agents.observation import Observation
from pathfollow.base.geometry import Vec

BRAKE_S = 0.5  # s: the braking distance is what max speed covers in this time
HOLD_SPEED = 1e-9  # units/s: a target slower than this counts as standing
CREEP_SPEED = 0.1  # units/s: the least closing speed, so the follow distance is reached
BACK_SLACK = 0.25  # units: closer than follow distance minus this, the follower steps back
BACK_PROBE = 0.5  # units: how much clear way behind it a step back needs


def arrive(
    obs: Observation,
    command: Vec,
    max_speed: float,
    follow_distance: float,
    clearance: float | None = None,
    zone: float | None = None,
    dt: float | None = None,
) -> Vec:
    """The command that walks with the target: `command` where navigation is needed,
    else the arrival law above (units/s, at most max_speed). With `clearance` (units:
    the follower's and the target's radii added), a follower in the walking target's
    way also steps out of it (`_make_way`). `zone` (units beyond the follow distance)
    widens the reach of the arrival law from the braking zone (a companion's follow
    spot takes it at any distance in clear sight: agents/companion.py). With `dt` (s, the
    step) the pull never closes more than the gap in one step, so a follower at its
    spot does not dither across it."""
    fx, fy = float(obs.follower[0]), float(obs.follower[1])
    tx, ty = float(obs.player[0]), float(obs.player[1])
    vx, vy = float(obs.player_velocity[0]), float(obs.player_velocity[1])
    dx, dy = tx - fx, ty - fy
    d = math.hypot(dx, dy)
    decel = max_speed / BRAKE_S  # units/s^2
    brake = 0.5 * max_speed * BRAKE_S  # units: where braking from full speed begins
    zone = brake if zone is None else max(zone, brake)
    if d > follow_distance + zone:
        return command
    if not obs.sensing.clear_path((fx, fy), (tx, ty)):
        if d < follow_distance and command[0] * dx + command[1] * dy > 0.0:
            return (0.0, 0.0)  # never close in on a target this near: hold
        return command
    gap = d - follow_distance  # units still to close (negative: too close)
    pull = 0.0  # units/s toward the target
    if gap > 0.0:
        pull = min(max_speed, max(CREEP_SPEED, math.sqrt(2.0 * decel * gap)))
        if dt is not None:
            pull = min(pull, gap / dt)
    elif gap < -BACK_SLACK and d > 1e-12:
        # Pushed up against the target (by an obstacle, or the player walked into it):
        # step back to the follow distance where the way back is clear.
        out = min(max_speed, max(CREEP_SPEED, math.sqrt(2.0 * decel * (-gap - BACK_SLACK))))
        if _first_with_room(obs, (fx, fy), [(-dx / d, -dy / d)]) is not None:
            pull = -out
        else:  # no way back (a wall behind it): out of the target's way, to a side
            return _aside(
                obs, (fx, fy), (dx / d, dy / d), (vx, vy), max(out, math.hypot(vx, vy)), max_speed
            )
    if d > 1e-12:
        vx, vy = vx + pull * dx / d, vy + pull * dy / d
    if clearance is not None:
        vx, vy = _make_way(obs, (fx, fy), (-dx, -dy), (vx, vy), clearance, max_speed)
    speed = math.hypot(vx, vy)
    if speed > max_speed:
        vx, vy = vx * max_speed / speed, vy * max_speed / speed
    elif speed < HOLD_SPEED:
        return (0.0, 0.0)
    return (vx, vy)


def _aside(
    obs: Observation, f: Vec, toward: Vec, target_velocity: Vec, speed: float, max_speed: float
) -> Vec:
    """Squeezed between the target and something behind it: step to the side, across
    the line to the target (first the side the target is not heading for), at `speed`,
    where the way is clear; else hold."""
    ux, uy = toward
    sides = [(-uy, ux), (uy, -ux)]
    tvx, tvy = target_velocity
    if tvx * sides[0][0] + tvy * sides[0][1] > 0.0:  # the target heads that way: the other
        sides.reverse()
    speed = min(speed, max_speed)
    side = _first_with_room(obs, f, sides)
    return (0.0, 0.0) if side is None else (side[0] * speed, side[1] * speed)


def _first_with_room(obs: Observation, f: Vec, directions: list[Vec]) -> Vec | None:
    """The first unit direction in which the follower at f has BACK_PROBE units of clear
    way (`Sensing.clear_path`), or None."""
    for dx, dy in directions:
        if obs.sensing.clear_path(f, (f[0] + dx * BACK_PROBE, f[1] + dy * BACK_PROBE)):
            return (dx, dy)
    return None


WAY_AHEAD = 3.0  # units ahead of the walking target within which a follower makes way
WAY_MARGIN = 0.4  # units beyond the radii added that it leaves to the target's line


def _make_way(
    obs: Observation, f: Vec, rel: Vec, velocity: Vec, clearance: float, max_speed: float
) -> Vec:
    """`velocity` plus a step out of the walking target's way: a follower within
    WAY_AHEAD ahead of the target (along its velocity) and nearer its line than
    `clearance` + WAY_MARGIN moves across the line, to the side it is on (the other
    when that side has no room), fast enough to be clear before the target arrives."""
    tvx, tvy = float(obs.player_velocity[0]), float(obs.player_velocity[1])
    pace = math.hypot(tvx, tvy)
    if pace <= CREEP_SPEED:
        return velocity
    hx, hy = tvx / pace, tvy / pace
    ahead = rel[0] * hx + rel[1] * hy
    side = rel[0] * -hy + rel[1] * hx  # signed: left of the target's heading is positive
    room = clearance + WAY_MARGIN
    if not 0.0 < ahead <= WAY_AHEAD or abs(side) >= room:
        return velocity
    left = (-hy, hx)
    first = left if side >= 0.0 else (hy, -hx)
    way = _first_with_room(obs, f, [first, (-first[0], -first[1])])
    if way is None:
        return velocity
    gap = room - abs(side) if way == first else room + abs(side)
    escape = min(max_speed, max(CREEP_SPEED, gap * pace / max(ahead, 1e-6)))
    return (velocity[0] + way[0] * escape, velocity[1] + way[1] * escape)


def keep_out(command: Vec, follower: Vec, player: Vec, near: float) -> Vec:
    """`command` without its part toward the player while the follower is nearer the
    player's centre than `near` (units): a companion never walks into the player's
    personal space (agents/companion.py)."""
    dx, dy = player[0] - follower[0], player[1] - follower[1]
    d = math.hypot(dx, dy)
    if d >= near or d < 1e-12:
        return command
    ux, uy = dx / d, dy / d
    closing = command[0] * ux + command[1] * uy
    if closing <= 0.0:
        return command
    return (command[0] - closing * ux, command[1] - closing * uy)
