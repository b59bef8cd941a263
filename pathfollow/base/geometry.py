"""Pure 2D geometry helpers on plain float tuples (no physics, no numpy state).

Sources: the segment-segment and point-segment distances follow Ericson, *Real-Time
Collision Detection* (2005), sections 5.1.2 and 5.1.9; the convexity test is the usual
cross-product sign test over consecutive edges (O'Rourke, *Computational Geometry in C*,
1998, ch. 1); the law of cosines is the one the paper (Harsadi et al. 2021, eq. 3) uses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

Vec = tuple[float, float]

EPS = 1e-12  # units: tolerance for degenerate lengths and areas


def sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1])


def dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1]


def cross(a: Vec, b: Vec) -> float:
    return a[0] * b[1] - a[1] * b[0]


def dist(a: Vec, b: Vec) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def rotate(v: Vec, angle: float) -> Vec:
    """Rotate `v` counter-clockwise by `angle` radians."""
    c, s = math.cos(angle), math.sin(angle)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


def cosine_law_angle(a: float, b: float, c: float) -> float:
    """Angle (radians) opposite side `b` in a triangle with sides a, b, c.

    cos(beta) = (a^2 + c^2 - b^2) / (2 a c), the paper's equation (3). Degenerate
    triangles (a or c of zero length) return 0: the angle is undefined, and 0 ranks
    such a point as "straight ahead", never as a detour. The cosine is clamped to
    [-1, 1] so rounding never produces NaN for collinear points.
    """
    if a <= EPS or c <= EPS:
        return 0.0
    cos_beta = (a * a + c * c - b * b) / (2.0 * a * c)
    return math.acos(max(-1.0, min(1.0, cos_beta)))


def point_segment_distance(p: Vec, a: Vec, b: Vec) -> float:
    ab = sub(b, a)
    denom = dot(ab, ab)
    if denom <= EPS:
        return dist(p, a)
    t = max(0.0, min(1.0, dot(sub(p, a), ab) / denom))
    return dist(p, (a[0] + t * ab[0], a[1] + t * ab[1]))


def segments_intersect(a: Vec, b: Vec, c: Vec, d: Vec) -> bool:
    """True when closed segments ab and cd share at least one point."""
    d1 = cross(sub(b, a), sub(c, a))
    d2 = cross(sub(b, a), sub(d, a))
    d3 = cross(sub(d, c), sub(a, c))
    d4 = cross(sub(d, c), sub(b, c))
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    # Collinear or touching cases: an endpoint lies on the other segment.
    return (
        point_segment_distance(c, a, b) <= EPS
        or point_segment_distance(d, a, b) <= EPS
        or point_segment_distance(a, c, d) <= EPS
        or point_segment_distance(b, c, d) <= EPS
    )


def segment_segment_distance(a: Vec, b: Vec, c: Vec, d: Vec) -> float:
    if segments_intersect(a, b, c, d):
        return 0.0
    return min(
        point_segment_distance(a, c, d),
        point_segment_distance(b, c, d),
        point_segment_distance(c, a, b),
        point_segment_distance(d, a, b),
    )


def signed_area(points: Sequence[Vec]) -> float:
    """Shoelace area, positive for counter-clockwise winding."""
    n = len(points)
    return 0.5 * sum(cross(points[i], points[(i + 1) % n]) for i in range(n))


def is_convex(points: Sequence[Vec]) -> bool:
    """True for a simple convex polygon of non-zero area (collinear vertices allowed)."""
    n = len(points)
    if n < 3 or abs(signed_area(points)) <= EPS:
        return False
    sign = 0.0
    turning = 0.0
    for i in range(n):
        e1 = sub(points[(i + 1) % n], points[i])
        e2 = sub(points[(i + 2) % n], points[(i + 1) % n])
        if math.hypot(*e1) <= EPS:
            return False  # repeated vertex
        z = cross(e1, e2)
        if abs(z) > EPS:
            if sign == 0.0:
                sign = z
            elif (z > 0) != (sign > 0):
                return False
        turning += math.atan2(z, dot(e1, e2))
    # A star polygon turns the same way at every vertex but winds more than once.
    return abs(abs(turning) - 2.0 * math.pi) < 1e-6


def counter_clockwise(points: Sequence[Vec]) -> tuple[Vec, ...]:
    pts = tuple(points)
    return pts if signed_area(pts) > 0 else tuple(reversed(pts))


def point_in_convex(p: Vec, poly: Sequence[Vec]) -> bool:
    """Point inside or on a counter-clockwise convex polygon."""
    n = len(poly)
    return all(cross(sub(poly[(i + 1) % n], poly[i]), sub(p, poly[i])) >= -EPS for i in range(n))


def segment_convex_distance(a: Vec, b: Vec, poly: Sequence[Vec]) -> float:
    """Distance between segment ab and a counter-clockwise convex polygon (0 if they meet)."""
    if point_in_convex(a, poly) or point_in_convex(b, poly):
        return 0.0
    n = len(poly)
    return min(segment_segment_distance(a, b, poly[i], poly[(i + 1) % n]) for i in range(n))


def box_vertices(center: Vec, size: Vec, angle: float) -> tuple[Vec, ...]:
    """Corners of a box (counter-clockwise), `angle` in radians about its centre."""
    hw, hh = size[0] / 2.0, size[1] / 2.0
    corners = ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))
    return tuple((center[0] + r[0], center[1] + r[1]) for r in (rotate(c, angle) for c in corners))


@dataclass(frozen=True)
class Capsule:
    """A segment swept by a disc of `radius` (a pymunk Segment shape)."""

    a: Vec
    b: Vec
    radius: float

    def distance_to_segment(self, p: Vec, q: Vec) -> float:
        return segment_segment_distance(p, q, self.a, self.b) - self.radius

    def bounds(self) -> tuple[float, float, float, float]:
        r = self.radius
        return (
            min(self.a[0], self.b[0]) - r,
            min(self.a[1], self.b[1]) - r,
            max(self.a[0], self.b[0]) + r,
            max(self.a[1], self.b[1]) + r,
        )


@dataclass(frozen=True)
class ConvexPolygon:
    """A convex polygon, vertices counter-clockwise."""

    vertices: tuple[Vec, ...]

    def distance_to_segment(self, p: Vec, q: Vec) -> float:
        return segment_convex_distance(p, q, self.vertices)

    def bounds(self) -> tuple[float, float, float, float]:
        xs = [v[0] for v in self.vertices]
        ys = [v[1] for v in self.vertices]
        return (min(xs), min(ys), max(xs), max(ys))


Piece = Capsule | ConvexPolygon


def piece_distance(p: Piece, q: Piece) -> float:
    """Distance between two convex pieces (capsules or polygons); 0 when they overlap."""
    if isinstance(p, Capsule):
        return max(0.0, q.distance_to_segment(p.a, p.b) - p.radius)
    if isinstance(q, Capsule):
        return piece_distance(q, p)
    if any(point_in_convex(v, q.vertices) for v in p.vertices) or any(
        point_in_convex(v, p.vertices) for v in q.vertices
    ):
        return 0.0
    n = len(p.vertices)
    return min(q.distance_to_segment(p.vertices[i], p.vertices[(i + 1) % n]) for i in range(n))


def cosine_law_angles(a: np.ndarray | float, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Vectorised `cosine_law_angle`: angles (radians) opposite sides b; 0 where a or c is 0."""
    a_arr = np.broadcast_to(np.asarray(a, dtype=np.float64), np.shape(b))
    denom = 2.0 * a_arr * c
    with np.errstate(divide="ignore", invalid="ignore"):
        cos_beta = (a_arr * a_arr + c * c - b * b) / denom
    angles: np.ndarray = np.where(
        (a_arr > EPS) & (c > EPS), np.arccos(np.clip(cos_beta, -1.0, 1.0)), 0.0
    )
    return angles


DETOUR_ARC_POINTS = 8  # points per vertex circle of the inscribed clearance hull


def _convex_hull(points: Sequence[Vec]) -> list[Vec]:
    """Counter-clockwise convex hull (Andrew's monotone chain, 1979)."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return list(pts)

    def half(seq: Sequence[Vec]) -> list[Vec]:
        out: list[Vec] = []
        for p in seq:
            while len(out) >= 2 and cross(sub(out[-1], out[-2]), sub(p, out[-2])) <= 0.0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return lower[:-1] + upper[:-1]


def _clearance_hull(piece: Piece, clearance: float) -> list[Vec]:
    """A convex polygon inside the set of points within `clearance` of `piece`: the hull
    of points on circles around its vertices (inscribed, so paths around it are never
    longer than paths that keep the clearance)."""
    if isinstance(piece, Capsule):
        centres, grow = [piece.a, piece.b], piece.radius + clearance
    else:
        centres, grow = list(piece.vertices), clearance
    if grow <= 0.0:
        return _convex_hull(centres)
    step = 2.0 * math.pi / DETOUR_ARC_POINTS
    ring = [
        (math.cos(k * step) * grow, math.sin(k * step) * grow) for k in range(DETOUR_ARC_POINTS)
    ]
    return _convex_hull([(c[0] + dx, c[1] + dy) for c in centres for dx, dy in ring])


def detour_lower_bound(a: Vec, b: Vec, piece: Piece, clearance: float) -> float:
    """A lower bound on the length of any path from a to b whose points all stay at
    least `clearance` from `piece`: the shortest path around an inscribed hull of the
    grown piece (tangent, boundary arc, tangent; the visibility-graph shortest path
    around one convex obstacle, de Berg et al., *Computational Geometry*, ch. 15).

    Used to tell a follower that slid around a corner within one sampled step (its
    chord cuts the corner) from one that passed through the piece: only the second
    needs a path longer than it can travel. Returns 0 when a or b lies inside the hull.
    """
    hull = _clearance_hull(piece, clearance)
    n = len(hull)
    chord = dist(a, b)
    if n < 3:
        return chord

    def outside(p: Vec, i: int) -> bool:  # p strictly right of edge i (outside it)
        return cross(sub(hull[(i + 1) % n], hull[i]), sub(p, hull[i])) < 0.0

    out_a = [outside(a, i) for i in range(n)]
    out_b = [outside(b, i) for i in range(n)]
    if not any(out_a) or not any(out_b):
        return 0.0
    # The chord misses the hull's interior when one edge line separates them.
    if any(oa and ob for oa, ob in zip(out_a, out_b, strict=True)) or not _crosses(a, b, hull):
        return chord
    # Vertex i is visible from p when one of its two edges faces p.
    seen_a = [i for i in range(n) if out_a[i] or out_a[i - 1]]
    seen_b = [j for j in range(n) if out_b[j] or out_b[j - 1]]
    cum = [0.0]
    for i in range(n):
        cum.append(cum[-1] + dist(hull[i], hull[(i + 1) % n]))
    perimeter = cum[-1]
    best = math.inf
    for i in seen_a:
        lead = dist(a, hull[i])
        for j in seen_b:
            ccw = (cum[j] - cum[i]) % perimeter
            arc = min(ccw, perimeter - ccw)
            best = min(best, lead + arc + dist(hull[j], b))
    return best


def _crosses(a: Vec, b: Vec, hull: Sequence[Vec]) -> bool:
    """The segment ab meets the interior of the convex polygon `hull` (CCW)."""
    t0, t1 = 0.0, 1.0  # Cyrus-Beck clipping of the segment against the edge halfplanes
    d = sub(b, a)
    n = len(hull)
    for i in range(n):
        e = sub(hull[(i + 1) % n], hull[i])
        num = cross(e, sub(a, hull[i]))  # > 0 inside
        den = cross(e, d)
        if abs(den) < EPS:
            if num <= 0.0:
                return False
            continue
        t = -num / den
        if den > 0.0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 >= t1:
            return False
    return True
