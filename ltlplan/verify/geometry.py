"""Exact geometry for the plan verifier: path pieces (chords and quadratic arcs) against shapes.

Every closed set the verifier asks about (an obstacle, a region, the closure of
the workspace's complement) is written as a finite union of closed convex
*pieces* ``C = {x : A x <= b}`` with unit rows: convex shapes are one piece,
non-convex polygons (holes, notches) are cut into the triangles of their
constrained Delaunay triangulation, and the outside of the workspace is the
outer half-planes of its convex hull plus the triangles of ``hull \\ workspace``.
A point lies in the union iff it lies in some piece, so nothing is lost by
cutting (the cuts are inside the closed set).

A path piece ``γ(s), s ∈ [0, 1]`` is either the chord ``γ(s) = (1-s) p + s q``
or the quadratic Bézier arc ``γ(s) = (1-s)² b0 + 2 s(1-s) b1 + s² b2``; both are
given by their control points (2 or 3 rows).  For a piece C grown by per-row
margins m, ``S = {s : A γ(s) <= b + m}`` is

* for a chord: one interval, computed exactly row by row;
* for an arc: found by de Casteljau subdivision — a sub-arc whose control
  points all satisfy ``A x <= b + m`` lies in the grown piece (convex hull
  property), one whose control points all violate a common row lies outside,
  and the rest are split in two until their control polygon is shorter than
  ``resolution``; what is left is reported as an ``"edge"`` interval (the arc
  runs within ``resolution`` of the grown piece's boundary there) or, when the
  subdivision budget runs out first, as ``"undecided"``.

Growing a piece by ``m`` on every row moves each facet out by m; clipped by the
piece's bounding box grown by m, the grown set lies within ``√w · m`` of C
even at sharp vertices.

A robot with a footprint F meets a closed set S where its reference point is
in ``S ⊕ F`` (``pieces_of(shape, footprint)``, ``outside_pieces(workspace,
footprint)``): for a box F each convex piece's sum is again a convex piece,
exactly (the hull of the vertices moved by F's corners); a half-plane's sum
is the half-plane moved by the support ``h_F``, for every F; for a disc or
ball of radius r a bounded piece C becomes the round piece
``{x : dist(x, C) <= r}``, decided on the exact Euclidean distance by
:func:`round_intervals` (subdivision on Lipschitz and row bounds of the
distance: conservative, never accepting a path that comes within the radius,
rejecting only paths within ``resolution`` of it, with a message).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.geometry import Polygon as ShapelyPolygon

from ltlplan.world import convex
from ltlplan.world.distance import Body, body_of
from ltlplan.world.footprint import POINT, Footprint
from ltlplan.world.minkowski import inflate_points
from ltlplan.world.shapes import Box, ConvexPolytope, PlanarSet, Polygon, Shape

#: Subdivision nodes per (arc, piece) before the answer is "undecided".
ARC_BUDGET = 20_000


@dataclass(frozen=True, eq=False)
class Piece:
    """A closed convex set ``{x : A x <= b}`` (unit rows; may be unbounded) that is part of a named shape.

    With ``radius`` r > 0 the piece is the *round* set ``{x : dist(x, body) <= r}``
    (a bounded convex ``body`` inflated by a disc or ball: where a round
    footprint meets the body); ``A, b`` are then the body's rows (with its
    bounding box), which the round set lies outside of by at most r.
    """

    A: np.ndarray
    b: np.ndarray
    radius: float = 0.0
    body: Body | None = None

    def __post_init__(self) -> None:
        for name in ("A", "b"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "radius", float(self.radius))
        if self.radius > 0 and self.body is None:
            raise ValueError("a round piece needs its body")

    @property
    def round(self) -> bool:
        return self.radius > 0

    def slack(self, X) -> np.ndarray:
        """``b - A x`` for each row of X (points, (k, w)) as a (rows, k) array; >= 0 everywhere means inside."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        return self.b[:, None] - self.A @ X.T

    def depth(self, x) -> float:
        """How far x lies inside (> 0) or outside (< 0) the piece: row-wise ``min_i (b_i - a_i x)``; round: ``r - d_body(x)``."""
        if self.round:
            return self.radius - self.body.signed_distance(x)
        return float(np.min(self.slack(x)))


@dataclass(frozen=True)
class Interval:
    """A closed parameter interval ``[lo, hi]`` of a path piece; ``kind`` is "in", "edge" or "undecided"."""

    lo: float
    hi: float
    kind: str = "in"


# ---------------------------------------------------------------------------- pieces of shapes


def _halfplanes_of_ring(ring: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit outward rows ``n·x <= n·v`` of a counter-clockwise convex ring."""
    V = np.asarray(ring, dtype=float)
    E = np.roll(V, -1, axis=0) - V
    N = np.column_stack([E[:, 1], -E[:, 0]])  # outward for a ccw ring
    keep = np.linalg.norm(N, axis=1) > 0
    N, V = N[keep], V[keep]
    A, b = convex.unit_rows(N, np.einsum("ij,ij->i", N, V))
    return A, b


def _with_box(A: np.ndarray, b: np.ndarray, V: np.ndarray) -> Piece:
    """The piece ``A x <= b`` with its bounding-box rows added (they keep a grown piece near the shape)."""
    lo, hi = V.min(axis=0), V.max(axis=0)
    w = V.shape[1]
    return Piece(np.vstack([A, np.eye(w), -np.eye(w)]), np.r_[b, hi, -lo])


def _triangle_parts(geom) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``(A, b, V)`` of the triangles of a polygon's constrained Delaunay triangulation (counter-clockwise)."""
    out = []
    for tri in shapely.get_parts(shapely.constrained_delaunay_triangles(geom)):
        if tri.area <= 0:
            continue  # collinear vertices: the segment is covered by its neighbours
        ring = np.asarray(tri.exterior.coords)[:-1]
        if not tri.exterior.is_ccw:
            ring = ring[::-1]
        A, b = _halfplanes_of_ring(ring)
        out.append((A, b, ring))
    return out


def convex_parts(shape: Shape) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``(A, b, V)`` of closed convex parts whose union is the closed ``shape`` (none for an empty set)."""
    if shape.empty:
        return []
    if isinstance(shape, (Box, ConvexPolytope)):
        return [(np.asarray(shape.A), np.asarray(shape.b), np.asarray(shape.vertices))]
    if isinstance(shape, Polygon) and shape.convex:
        A, b = _halfplanes_of_ring(shape.shell)
        return [(A, b, np.asarray(shape.shell))]
    if isinstance(shape, (Polygon, PlanarSet)):
        return _triangle_parts(shape.geometry)
    raise TypeError(f"unknown shape {type(shape).__name__}")


def _piece(A: np.ndarray, b: np.ndarray, V: np.ndarray, footprint: Footprint) -> Piece:
    """The piece of ``conv(V) ⊕ F``: exact for a point or a box, round (the body and r) for a disc or ball."""
    if footprint.kind == "box":
        A, b, V = convex.from_vertices(inflate_points(V, footprint), 0.0)
    piece = _with_box(A, b, V)
    if footprint.kind == "round":
        return Piece(piece.A, piece.b, footprint.radius, body_of(A, b, V))
    return piece


def pieces_of(shape: Shape, footprint: Footprint = POINT) -> tuple[Piece, ...]:
    """Closed convex pieces whose union is the closed ``shape`` ⊕ ``footprint`` (the shape itself for a point)."""
    return tuple(_piece(A, b, V, footprint) for A, b, V in convex_parts(shape))


def _outside_halfplanes(A: np.ndarray, b: np.ndarray, footprint: Footprint) -> list[Piece]:
    """The outsides ``{a·x >= β}`` of a convex set's rows, grown by the footprint: ``-a·x <= -β + h_F(a)`` (exact)."""
    h = footprint.support(A)
    return [Piece(-a[None, :], -np.array([beta - hk])) for a, beta, hk in zip(A, b, h)]


def outside_pieces(workspace: Shape, footprint: Footprint = POINT) -> tuple[Piece, ...]:
    """Closed convex pieces whose union is the closure of the workspace's complement, ⊕ ``footprint``."""
    if isinstance(workspace, Polygon):
        hull_ring = np.asarray(workspace.geometry.convex_hull.exterior.coords)[:-1]
        if not ShapelyPolygon(hull_ring).exterior.is_ccw:
            hull_ring = hull_ring[::-1]
        out = _outside_halfplanes(*_halfplanes_of_ring(hull_ring), footprint)
        if not workspace.convex:
            rest = ShapelyPolygon(hull_ring).difference(workspace.geometry)
            for g in getattr(rest, "geoms", [rest]):
                if isinstance(g, ShapelyPolygon) and g.area > 0:
                    out.extend(_piece(A, b, V, footprint) for A, b, V in _triangle_parts(g))
        return tuple(out)
    return tuple(_outside_halfplanes(np.asarray(workspace.A), np.asarray(workspace.b), footprint))


# ---------------------------------------------------------------------------- distances


def boundary_distance(shape: Shape, p) -> float:
    """The Euclidean distance from p to the boundary of the closed ``shape``.

    2D: shapely's exact distance to the polygon's boundary.  3D (convex
    polytopes): inside, ``min_i (b_i - a_i p)`` (the nearest facet plane is
    reached inside the polytope); outside, the distance to the nearest vertex,
    edge or facet.
    """
    p = np.asarray(p, dtype=float)
    if shape.empty:
        return float("inf")
    if len(p) == 2:
        return float(shape.geometry.boundary.distance(Point(p)))
    A, b, V = np.asarray(shape.A), np.asarray(shape.b), np.asarray(shape.vertices)
    slack = b - A @ p
    if np.all(slack >= 0):
        return float(np.min(slack))
    return _distance_outside_3d(A, b, V, p)


def boundary_distances(shape: Shape, P) -> np.ndarray:
    """:func:`boundary_distance` of each row of P (points, (k, w)): in 2D one vectorized shapely call, the same distances."""
    P = np.atleast_2d(np.asarray(P, dtype=float))
    if shape.empty or P.shape[1] != 2:
        return np.array([boundary_distance(shape, p) for p in P], dtype=float).reshape(len(P))
    return np.asarray(shapely.distance(shape.geometry.boundary, shapely.points(P)), dtype=float).reshape(len(P))


def _distance_outside_3d(A: np.ndarray, b: np.ndarray, V: np.ndarray, p: np.ndarray) -> float:
    scale = float(np.max(np.abs(V))) + 1.0
    inc = convex.active(A, b, V, convex.EXACT * scale)
    best = float(np.min(np.linalg.norm(V - p, axis=1)))
    nv = len(V)
    for i in range(nv):
        for j in range(i + 1, nv):
            if np.count_nonzero(inc[i] & inc[j]) >= 2:  # an edge: two vertices on two common facets
                best = min(best, point_segment_distance(p, V[i], V[j]))
    for k in range(len(A)):
        d = float(A[k] @ p - b[k])
        if d <= 0:
            continue
        foot = p - d * A[k]
        if np.all(A @ foot <= b + convex.EXACT * scale):  # the foot lies on facet k
            best = min(best, d)
    return best


def point_segment_distance(p, a, c) -> float:
    """The Euclidean distance from point p to the closed segment ac."""
    p, a, c = (np.asarray(x, dtype=float) for x in (p, a, c))
    d = c - a
    dd = float(d @ d)
    s = 0.0 if dd == 0 else min(1.0, max(0.0, float((p - a) @ d) / dd))
    return float(np.linalg.norm(p - (a + s * d)))


# ---------------------------------------------------------------------------- Bézier pieces


def path_point(ctrl, s: float) -> np.ndarray:
    """γ(s) for control points ``ctrl`` (2 rows: chord; 3 rows: quadratic Bézier)."""
    c = np.asarray(ctrl, dtype=float)
    if len(c) == 2:
        return (1 - s) * c[0] + s * c[1]
    return (1 - s) ** 2 * c[0] + 2 * s * (1 - s) * c[1] + s * s * c[2]


def restrict(ctrl, lo: float, hi: float) -> np.ndarray:
    """Control points of the sub-piece on ``[lo, hi]`` (the blossom of the curve)."""
    c = np.asarray(ctrl, dtype=float)
    if len(c) == 2:
        return np.array([path_point(c, lo), path_point(c, hi)])
    mid = (1 - lo) * (1 - hi) * c[0] + ((1 - lo) * hi + lo * (1 - hi)) * c[1] + lo * hi * c[2]
    return np.array([path_point(c, lo), mid, path_point(c, hi)])


def _diameter(ctrl: np.ndarray) -> float:
    return max(float(np.linalg.norm(ctrl[i] - ctrl[j])) for i in range(len(ctrl)) for j in range(i + 1, len(ctrl)))


def segment_interval(piece: Piece, p, q, margin) -> Interval | None:
    """The exact interval ``{s ∈ [0,1] : A((1-s)p + s q) <= b + margin}``, or None when empty."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    num = piece.b + margin - piece.A @ p  # need s·(A d) <= num row by row
    ad = piece.A @ (q - p)
    lo, hi = 0.0, 1.0
    for n, a in zip(num, ad):
        if a > 0:
            hi = min(hi, float(n / a))
        elif a < 0:
            lo = max(lo, float(n / a))
        elif n < 0:
            return None
        if lo > hi:
            return None
    return Interval(lo, hi)


def arc_intervals(piece: Piece, ctrl, margin, *, resolution: float, budget: int | None = None) -> list[Interval]:
    """``{s : A γ(s) <= b + margin}`` for a quadratic Bézier arc, by de Casteljau subdivision (sorted intervals).

    "in": the sub-arc's control points all satisfy the rows (the sub-arc is
    inside by the convex hull property) or it is shorter than ``resolution``
    with an end point inside; "edge": shorter than ``resolution``, neither end
    inside, hull not separated (the arc passes within ``resolution`` of the
    grown piece); "undecided": the node budget (default :data:`ARC_BUDGET`) ran out on this sub-arc.
    """
    rows = (piece.b + np.broadcast_to(np.asarray(margin, dtype=float), piece.b.shape))[:, None]

    def classify(c: np.ndarray) -> str:
        S = rows - piece.A @ c.T  # (rows, 3)
        if np.all(S >= 0):
            return "in"
        if np.any(np.all(S < 0, axis=1)):
            return "out"  # one row separates the whole control polygon
        return "touch" if np.all(S[:, 0] >= 0) or np.all(S[:, 2] >= 0) else "open"

    return subdivide(ctrl, classify, resolution=resolution, budget=budget)


def _halves(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau at s = 1/2: the control points of the two halves of a chord (2 points) or a quadratic arc (3)."""
    if len(c) == 2:
        mid = (c[0] + c[1]) / 2
        return np.array([c[0], mid]), np.array([mid, c[1]])
    m01, m12 = (c[0] + c[1]) / 2, (c[1] + c[2]) / 2
    mid = (m01 + m12) / 2
    return np.array([c[0], m01, mid]), np.array([mid, m12, c[2]])


def subdivide(ctrl, classify: Callable[[np.ndarray], str], *, resolution: float, budget: int | None = None,
              stop: Callable[[Interval], bool] | None = None) -> list[Interval]:
    """De Casteljau subdivision of a chord or an arc over s ∈ [0, 1]: the intervals of the sub-pieces, in the order of s.

    ``classify(c)`` judges a sub-piece by its control points ``c``: ``"out"``
    (clear of the set: dropped), ``"in"`` (inside it), or undecided —
    ``"touch"`` (an end point is inside) or ``"open"`` (neither is).  An
    undecided sub-piece whose control polygon is shorter than ``resolution``
    is an ``"in"`` (touch) or ``"edge"`` (open) interval; at the node budget
    (default :data:`ARC_BUDGET`) an ``"in"`` or ``"undecided"`` one; any
    other is split in two.  ``stop(interval)``, if given, ends the search at
    the first interval classified ``"in"`` it accepts.
    """
    budget = ARC_BUDGET if budget is None else budget
    out: list[Interval] = []
    stack = [(0.0, 1.0, np.asarray(ctrl, dtype=float))]
    nodes = 0
    while stack:
        lo, hi, c = stack.pop()
        nodes += 1
        verdict = classify(c)
        if verdict == "out":
            continue
        if verdict == "in":
            out.append(Interval(lo, hi, "in"))
            if stop is not None and stop(out[-1]):
                break
            continue
        small = _diameter(c) <= resolution
        if small or nodes >= budget:
            out.append(Interval(lo, hi, "in" if verdict == "touch" else ("edge" if small else "undecided")))
            continue
        left, right = _halves(c)
        mid = (lo + hi) / 2
        stack.append((mid, hi, right))
        stack.append((lo, mid, left))
    return out


def round_intervals(piece: Piece, ctrl, reach: float, *, resolution: float, budget: int | None = None,
                    stop=None) -> list[Interval]:
    """``{s : dist(γ(s), body) <= reach}`` for a chord or an arc, by subdivision on bounds of the distance (sorted).

    A sub-piece lies in the hull H of its control points c_k, inside the ball
    of radius ρ = max_k |c_k - m| around their mean m.  The distance d to the
    convex body is convex (so its maximum over H is at a c_k), 1-Lipschitz and
    at least each row's ``a_i·x - b_i``, so on H

        max(d(m) - ρ,  max_i min_k (a_i·c_k - b_i))  <=  d  <=  max_k d(c_k)

    (in 2D the lower bound is the exact distance between H and the body,
    shapely's, which closes in on a corner quadratically in the sub-piece's
    length):

    a sub-piece whose lower bound exceeds ``reach`` is clear; one whose upper
    bound is within ``reach`` is "in"; the rest is split in two until its
    control polygon is shorter than ``resolution`` ("in" when an end point is
    within reach, else "edge") or the node budget (default :data:`ARC_BUDGET`)
    runs out ("undecided").  Both bounds are exact along a flat face (a path
    beside a wall is decided in one node); the Lipschitz bound closes in on
    the body's corners, where the distance is round.  Adjacent intervals are
    merged.  ``stop(interval)``, if given, ends the search at the first "in"
    interval it accepts (a caller that only needs one violation).
    """
    body = piece.body
    planar = body.V.shape[1] == 2

    def classify(c: np.ndarray) -> str:
        if float(np.max(np.min(c @ body.A.T - body.b[None, :], axis=0))) > reach:
            return "out"
        if planar:
            if body.hull_distance(c) > reach:
                return "out"
        else:
            m = c.mean(axis=0)
            if body.distance(m) - float(np.max(np.linalg.norm(c - m, axis=1))) > reach:
                return "out"
        ends = [body.distance(x) for x in c]
        if max(ends) <= reach:
            return "in"
        return "touch" if ends[0] <= reach or ends[-1] <= reach else "open"

    return merge(subdivide(ctrl, classify, resolution=resolution, budget=budget, stop=stop))


def piece_intervals(piece: Piece, ctrl, margin, *, resolution: float, stop=None) -> list[Interval]:
    """``{s : γ(s) in the piece grown by margin}`` for a chord (2 control points) or an arc (3).

    A round piece is grown by its radius plus ``margin`` (a number) and
    decided by :func:`round_intervals` (``stop`` as there: the intervals
    found until then).
    """
    c = np.asarray(ctrl, dtype=float)
    if piece.round:
        return round_intervals(piece, c, piece.radius + float(np.max(margin)), resolution=resolution, stop=stop)
    if len(c) == 2:
        iv = segment_interval(piece, c[0], c[1], margin)
        return [] if iv is None else [iv]
    return arc_intervals(piece, c, margin, resolution=resolution)


def merge(intervals, ctrl=None, gap: float | None = None) -> list[Interval]:
    """Sorted union of intervals that meet in the parameter, and (given ``ctrl`` and ``gap``) of neighbours whose end
    points lie within ``gap`` of each other in space.

    The merged interval's kind is "in" if any part is "in", else the worst of the parts.
    """
    order = {"in": 0, "edge": 1, "undecided": 2}
    out: list[Interval] = []
    for iv in sorted(intervals, key=lambda i: (i.lo, i.hi)):
        if out:
            last = out[-1]
            close = iv.lo <= last.hi or (
                gap is not None and float(np.linalg.norm(path_point(ctrl, iv.lo) - path_point(ctrl, last.hi))) <= gap)
            if close:
                kinds = [last.kind, iv.kind]
                kind = "in" if "in" in kinds else max(kinds, key=order.__getitem__)
                out[-1] = Interval(last.lo, max(last.hi, iv.hi), kind)
                continue
        out.append(iv)
    return out
