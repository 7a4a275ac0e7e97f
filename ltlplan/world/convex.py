"""Convex polytopes in R^2 and R^3: conversions between H- and V-representations.

A polytope is ``P = {p : A p <= b} = conv(V)``.  The H-representation used
everywhere in ltlplan is *canonical*: unit-norm rows, no duplicates, no
redundant rows (each row's face ``P ∩ {a·p = b}`` has dimension w-1).  In 2D the
vertices are listed counter-clockwise.

Tolerances are absolute lengths ``tol`` (callers pass a multiple of the
workspace size): a point is on the hyperplane of row i when ``|a_i·p - b_i| <= tol``.
Shapes read from a file are kept exact (only rounding noise, EXACT = 1e-11 of
their size, is absorbed); ``tol`` there only decides what is degenerate.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import highspy
import numpy as np
import scipy.sparse as sp
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from ltlplan.errors import DegenerateError
from ltlplan.highs import new_highs


#: Relative rounding noise of a row evaluation a·x - b, absorbed by the segment test.
ROUNDING = 1e-12

#: Relative rounding noise allowed when a shape is read exactly (vertices on a facet, duplicate points).
EXACT = 1e-11


def row_products(M: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``M @ x`` for every row x of ``X`` (shape ``(..., k)``), bit for bit what ``M @ x`` gives one vector at a time.

    A plain ``X @ M.T`` sums each product in another order (a matrix-matrix
    kernel), so a point on a face may land on the other side of it than the
    one-point predicates put it; numpy's stacked product does each row as the
    matrix-vector product, in the same order (M is made C-contiguous, as the
    one-vector callers' matrices are).
    """
    M = np.ascontiguousarray(M, dtype=float)
    return (M @ np.asarray(X, dtype=float)[..., None])[..., 0]


def unit_rows(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scale each row of ``A p <= b`` to unit norm (rows must be non-zero)."""
    norms = np.linalg.norm(A, axis=1)
    return A / norms[:, None], b / norms


def active(A: np.ndarray, b: np.ndarray, V: np.ndarray, tol: float) -> np.ndarray:
    """Incidence matrix (vertices x rows): ``True`` where vertex v lies on row i's hyperplane."""
    return np.abs(V @ A.T - b[None, :]) <= tol


def affine_rank(points: np.ndarray, tol: float) -> int:
    """The dimension of the affine hull of ``points`` (singular values above ``tol``)."""
    if len(points) <= 1:
        return 0
    s = np.linalg.svd(points - points[0], compute_uv=False)
    return int(np.sum(s > tol))


def spans_facet(a: np.ndarray, F: np.ndarray, tol: float) -> bool:
    """Whether points F near the hyperplane with unit normal a span it: in-plane affine rank w-1.

    The normal component is removed first, so points that are only within tol
    of the plane (snapped vertices) cannot pass for a spread across it.
    """
    if len(F) < len(a):
        return False
    D = F - F[0]
    D = D - np.outer(D @ a, a)
    return int(np.sum(np.linalg.svd(D, compute_uv=False) > tol)) == len(a) - 1


def dedupe_points(V: np.ndarray, tol: float) -> np.ndarray:
    """``V`` without points within ``tol`` (max-norm) of an earlier kept one; order kept."""
    V = np.asarray(V)
    if len(V) > DEDUPE_BLOCK:
        keep: list[int] = []
        for i, v in enumerate(V):
            if not keep or np.min(np.max(np.abs(V[keep] - v), axis=1)) > tol:
                keep.append(i)
        return V[keep]
    # near[i, j], j < i: point i lies within tol of the earlier point j; only points with such a j can be dropped
    near = (np.max(np.abs(V[:, None, :] - V[None, :, :]), axis=2, initial=0.0) <= tol) & earlier(len(V))
    rows = np.flatnonzero(near.any(axis=1))
    if not len(rows):
        return V[np.ones(len(V), dtype=bool)]  # a copy, as when points are dropped
    keep_mask = np.ones(len(V), dtype=bool)
    for i in rows:
        keep_mask[i] = not np.any(near[i] & keep_mask)  # the points before i are decided already
    return V[keep_mask]


@functools.lru_cache(maxsize=128)
def earlier(n: int) -> np.ndarray:
    """The read-only (n, n) mask of the index pairs (i, j) with j < i (an earlier item)."""
    mask = np.tri(n, k=-1, dtype=bool)
    mask.setflags(write=False)
    return mask


#: Above this many points :func:`dedupe_points` compares each with the kept ones (no n × n table).
DEDUPE_BLOCK = 512


def canonical(A: np.ndarray, b: np.ndarray, V: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Canonical form of ``P = {A p <= b} = conv(V)`` given both representations.

    Keeps the rows whose face contains w affinely independent vertices (facets),
    one row per facet (rows holding the same vertices are one facet), and the
    points that are vertices (at least w active facets of full rank); in 2D
    orders the vertices counter-clockwise.
    """
    A, b = unit_rows(np.asarray(A, float), np.asarray(b, float))
    V = dedupe_points(np.asarray(V, float), tol)
    w = V.shape[1]
    inc = active(A, b, V, tol)
    facet = np.array([spans_facet(A[i], V[inc[:, i]], tol) for i in range(len(A))], dtype=bool)
    A, b, inc = A[facet], b[facet], inc[:, facet]
    # Two rows of one facet hold the same vertices (e.g. qhull's triangles of a
    # square face): keep the first of each.
    _, first = np.unique(inc.T, axis=0, return_index=True)
    keep = np.sort(first)
    A, b, inc = A[keep], b[keep], inc[:, keep]
    is_vertex = np.array([np.linalg.matrix_rank(A[inc[k]], tol=1e-9) == w if inc[k].any() else False for k in range(len(V))])
    V = V[is_vertex]
    if w == 2:
        V = ccw_order(V)
    return A, b, V


def ccw_order(V: np.ndarray) -> np.ndarray:
    """The vertices of a convex polygon in counter-clockwise order, starting from the lowest-leftmost."""
    c = V.mean(axis=0)
    order = np.argsort(np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0]), kind="stable")
    V = V[order]
    start = np.lexsort((V[:, 0], V[:, 1]))[0]
    return np.roll(V, -start, axis=0)


def from_vertices(points: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Canonical ``(A, b, V)`` of the convex hull of ``points``.

    Raises :class:`DegenerateError` when the hull has no interior (collinear
    points in 2D, coplanar in 3D, fewer than w+1 distinct points).
    """
    P = np.unique(np.asarray(points, float), axis=0)
    w = P.shape[1]
    if len(P) < w + 1:
        raise DegenerateError(f"fewer than {w + 1} distinct points")
    if affine_rank(P, tol) < w:
        raise DegenerateError("the points are " + ("collinear (zero area)" if w == 2 else "coplanar (zero volume)"))
    try:
        hull = ConvexHull(P)
    except QhullError:
        raise DegenerateError("the points are " + ("collinear (zero area)" if w == 2 else "coplanar (zero volume)")) from None
    A, b = hull.equations[:, :w], -hull.equations[:, w]
    return _full(canonical(A, b, P[hull.vertices], _exact(P)), tol)


def _full(H: tuple[np.ndarray, np.ndarray, np.ndarray], tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``H`` if its vertices still span a full-dimensional polytope wider than tol, else DegenerateError."""
    V = H[2]
    w = V.shape[1]
    if len(V) < w + 1 or affine_rank(V, tol) < w:
        raise DegenerateError("no interior (zero " + ("area" if w == 2 else "volume") + ")")
    return H


def _exact(V: np.ndarray) -> float:
    """The incidence tolerance of an exact shape: rounding noise only (EXACT x its size)."""
    return EXACT * max(1.0, float(np.max(V.max(axis=0) - V.min(axis=0))))


def is_bounded(A: np.ndarray) -> bool:
    """Whether ``{A p <= b}`` is bounded for every b: the unit normals' hull has 0 strictly inside.

    (The recession cone ``{d : A d <= 0}`` is trivial iff the normals
    positively span R^w iff 0 is an interior point of their convex hull.)
    """
    w = A.shape[1]
    if len(A) < w + 1:
        return False
    try:
        hull = ConvexHull(A)
    except QhullError:  # normals in a lower-dimensional subspace
        return False
    return bool(np.all(hull.equations[:, w] < -1e-9))


def chebyshev_center(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float] | None:
    """The centre and radius of the largest ball in ``{A p <= b}`` (unit rows), or None if empty.

    LP: maximise r subject to ``a_i·c + r <= b_i`` (``|a_i| = 1``).
    """
    w = A.shape[1]
    x = _small_lp(np.r_[np.zeros(w), -1.0], np.hstack([A, np.ones((len(A), 1))]), np.asarray(b, float))
    if x is None:
        return None
    c, r = x[:w], x[w]
    return (c, float(r)) if r >= 0 else None


def _small_lp(cost: np.ndarray, A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """``argmin cost·x`` subject to ``A x <= b``, x free, by HiGHS (None unless optimal).

    HiGHS's own core instance (silent, no presolve): the geometry asks many LPs of a few rows, where scipy's
    ``linprog`` wrapper costs several times the solve.
    """
    h = new_highs()
    h.setOptionValue("presolve", "off")
    h.setOptionValue("threads", 1)
    M = sp.csc_matrix(A)
    inf = highspy.kHighsInf
    nrow, ncol = A.shape
    h.passModel(ncol, nrow, int(M.nnz), int(highspy.MatrixFormat.kColwise), int(highspy.ObjSense.kMinimize), 0.0,
                np.asarray(cost, float), np.full(ncol, -inf), np.full(ncol, inf), np.full(nrow, -inf), b,
                M.indptr.astype(np.int32), M.indices.astype(np.int32), M.data.astype(float), np.zeros(ncol, np.int32))
    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        return None
    return np.array(h.getSolution().col_value, float)


def from_halfspaces(A: np.ndarray, b: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Canonical ``(A, b, V)`` of ``{A p <= b}``.

    Raises :class:`DegenerateError` if a row is zero, or the set is unbounded,
    empty or thinner than ``tol`` (no interior).
    """
    A = np.asarray(A, float)
    b = np.asarray(b, float)
    norms = np.linalg.norm(A, axis=1)
    if np.any(norms == 0):
        raise DegenerateError(f"row {int(np.argmin(norms))} of A is zero")
    A, b = unit_rows(A, b)
    if not is_bounded(A):
        raise DegenerateError("unbounded (the rows of A do not enclose a bounded set)")
    cc = chebyshev_center(A, b)
    if cc is None:
        raise DegenerateError("empty (the inequalities have no common solution)")
    centre, radius = cc
    if radius <= tol:
        raise DegenerateError("no interior (zero " + ("area" if A.shape[1] == 2 else "volume") + ")")
    hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), centre)
    V = hs.intersections
    V = V[np.all(V @ A.T <= b + tol, axis=1)]
    return _full(canonical(A, b, V, _exact(V)), tol)


def measure(V: np.ndarray) -> float:
    """Area (2D, ccw vertices) or volume (3D) of the convex hull of the vertices."""
    V = np.asarray(V, float)
    if V.shape[1] == 2:
        x, y = V[:, 0], V[:, 1]
        return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
    try:
        return float(ConvexHull(V).volume)
    except QhullError:
        return 0.0


def segment_meets_interior(A: np.ndarray, b: np.ndarray, p: np.ndarray, q: np.ndarray, shrink: float) -> bool:
    """Whether the closed segment pq meets the open set ``{x : A x < b - shrink}``.

    Along ``x(s) = p + s (q - p)``, ``s in [0, 1]``, row i reads ``α_i + s β_i < c_i``;
    each row keeps an open interval of s; the segment hits iff the intersection
    of these intervals with [0, 1] is non-empty (Liang–Barsky clipping).  Each
    row's bound also absorbs its rounding noise (1e-12 of the magnitudes
    involved), so a segment running along a facet is never judged inside.
    """
    alpha = A @ p
    beta = A @ (q - p)
    c = b - shrink - ROUNDING * (np.abs(b) + np.abs(alpha) + np.abs(beta))
    lo, hi = 0.0, 1.0
    for a_i, b_i, c_i in zip(alpha, beta, c):
        if b_i == 0.0:
            if a_i >= c_i:
                return False
            continue
        t = (c_i - a_i) / b_i
        if b_i > 0:  # s < t
            hi = min(hi, t)
        else:  # s > t
            lo = max(lo, t)
    # [0, 1] cut by open half-lines: an interval with ends lo < hi (each end open or
    # closed), non-empty iff lo < hi.
    return bool(lo < hi)


# ---------------------------------------------------------------------------
# Cutting polytopes (both representations kept, so no LP is ever needed)


class Polytope(NamedTuple):
    """A canonical convex polytope ``{A p <= b} = conv(V)`` (see the module docstring)."""

    A: np.ndarray
    b: np.ndarray
    V: np.ndarray


def split(P: Polytope, a: np.ndarray, beta: float, tol: float) -> tuple[Polytope | None, Polytope | None]:
    """``(P ∩ {a·p <= beta}, P ∩ {a·p >= beta})`` for a unit normal a; None for an empty side.

    A side that P reaches by no more than ``tol`` counts as empty: the cut is
    snapped to P's vertices there.  P's vertices within tol of the plane
    belong to both sides.  The new vertices are the crossings of P's edges
    with the plane.  When P's vertex–facet incidences are unambiguous (every
    distance is either rounding noise, below 1e-3 tol, or above tol), an edge
    is a pair of vertices sharing w-1 facets (two vertices on two common
    facets span a face of dimension <= 1, hence an edge).  Otherwise (after
    snapping, or with features of the size of tol) the pieces are the convex
    hulls of their vertices and of the crossings of every below–above pair
    (the non-edge crossings lie inside the cut face), which needs no
    incidences at all.
    """
    V = P.V
    s = V @ a - beta
    if s.max() <= tol:
        return P, None
    if s.min() >= -tol:
        return None, P
    below, above = s < -tol, s > tol
    on = ~(below | above)
    Vb, Va, sb, sa = V[below], V[above], s[below], s[above]
    dist = np.abs(V @ P.A.T - P.b)
    eps = 1e-3 * tol
    if np.any((dist > eps) & (dist <= tol)):
        t = sb[:, None] / (sb[:, None] - sa[None, :])
        X = (Vb[:, None, :] + t[..., None] * (Va[None, :, :] - Vb[:, None, :])).reshape(-1, V.shape[1])
        cap = np.vstack([V[on], X])
        return (_hull_piece(P.A, P.b, a, beta, np.vstack([Vb, cap]), tol),
                _hull_piece(P.A, P.b, -a, -beta, np.vstack([Va, cap]), tol))
    w = V.shape[1]
    inc = (dist <= eps).astype(np.int32)
    ib, ia = np.nonzero(inc[below] @ inc[above].T >= w - 1)
    X = Vb[ib] + (sb[ib] / (sb[ib] - sa[ia]))[:, None] * (Va[ia] - Vb[ib])
    cap = dedupe_points(np.concatenate([V[on], X]), eps)
    return (_with_row(P.A, P.b, a, beta, np.concatenate([Vb, cap]), tol),
            _with_row(P.A, P.b, -a, -beta, np.concatenate([Va, cap]), tol))


def _with_row(A: np.ndarray, b: np.ndarray, a: np.ndarray, beta: float, V: np.ndarray, tol: float) -> Polytope:
    """The canonical polytope with rows ``A, a`` and exact vertex set V: drop rows on fewer than w vertices.

    (V holds only true vertices and no three are collinear, so a row whose
    hyperplane holds w of them is a facet.)
    """
    A2, b2 = np.concatenate([A, a[None, :]]), np.append(b, beta)
    facet = active(A2, b2, V, tol).sum(axis=0) >= V.shape[1]
    if V.shape[1] == 2:
        V = ccw_order(V)
    return Polytope(A2[facet], b2[facet], V)


def _hull_piece(A: np.ndarray, b: np.ndarray, a: np.ndarray, beta: float, points: np.ndarray, tol: float) -> Polytope | None:
    """The polytope conv(points) with its facets among the rows ``A, a`` (None if it is flat)."""
    w = points.shape[1]
    try:
        hull = ConvexHull(points)
    except QhullError:
        return None
    V = points[hull.vertices]
    A2, b2 = np.vstack([A, a]), np.r_[b, beta]
    inc = active(A2, b2, V, tol)
    facet = np.array([spans_facet(A2[i], V[inc[:, i]], tol) for i in range(len(A2))], dtype=bool)
    A2, b2, inc = A2[facet], b2[facet], inc[:, facet]
    _, first = np.unique(inc.T, axis=0, return_index=True)  # one row per facet
    keep = np.sort(first)
    if w == 2:
        V = ccw_order(V)
    return Polytope(A2[keep], b2[keep], V)


def subtract(P: Polytope, Q: Polytope, tol: float) -> tuple[list[Polytope], Polytope | None]:
    """``(pieces of P outside Q, P ∩ Q)``: P \\ int Q as a union of convex pieces with disjoint interiors.

    With Q's facets a_i·p <= b_i in order, P \\ int Q is the disjoint union over i
    of P ∩ {a_i·p >= b_i} ∩ {a_j·p <= b_j, j < i}.  If P and Q overlap by no more
    than ``tol``, P is returned whole (no needless cuts).
    """
    lo, hi = P.V.min(axis=0), P.V.max(axis=0)
    qlo, qhi = Q.V.min(axis=0), Q.V.max(axis=0)
    if np.any(hi <= qlo + tol) or np.any(lo >= qhi - tol):
        return [P], None
    pieces: list[Polytope] = []
    rest: Polytope | None = P
    for a, beta in zip(Q.A, Q.b):
        rest, outside = split(rest, a, beta, tol)
        if outside is not None:
            pieces.append(outside)
        if rest is None:
            return [P], None
    return pieces, rest
