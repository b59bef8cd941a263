"""Lead pursuit: where a pursuer of a given speed meets a target moving at constant velocity.

The interception triangle of classical pursuit (e.g. Isaacs, "Differential Games",
1965; in games, Reynolds' "pursuit" steering behaviour, GDC 1999, which aims at the
target's predicted position): the pursuer at F with speed s meets the target, at P
with velocity v, after the smallest t >= 0 with |P + v t - F| = s t, that is
(v.v - s^2) t^2 + 2 (d.v) t + d.d = 0 with d = P - F. The prediction is capped at
`LEAD_S`, since a walking player turns: farther ahead, a straight-line guess is worse
than none.
"""

from __future__ import annotations

import math

from pathfollow.base.geometry import Vec

LEAD_S = 1.5  # s: the farthest ahead a target's straight walk is trusted


def intercept_point(f: Vec, p: Vec, v: Vec, speed: float) -> Vec:
    """Where a pursuer at f with `speed` meets a target at p moving at v (both in a
    straight line), at most LEAD_S ahead; p itself for a standing target, or when the
    target outruns the pursuer and no meeting exists."""
    vx, vy = v
    if vx == 0.0 and vy == 0.0:
        return p
    dx, dy = p[0] - f[0], p[1] - f[1]
    a = vx * vx + vy * vy - speed * speed
    b = 2.0 * (dx * vx + dy * vy)
    c = dx * dx + dy * dy
    if abs(a) < 1e-12:  # as fast as the target: the linear equation b t + c = 0
        t = -c / b if b < 0.0 else math.inf
    else:
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            return p
        root = math.sqrt(disc)
        roots = [r for r in ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a)) if r >= 0.0]
        t = min(roots) if roots else math.inf
    if not math.isfinite(t):
        return p
    t = min(t, LEAD_S)
    return (p[0] + vx * t, p[1] + vy * t)
