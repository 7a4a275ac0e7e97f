"""3D free space → coarse convex cells: cutting the workspace box, then greedy merging.

All 3D shapes are convex polytopes (boxes, halfspaces, hulls).

1. **Cut.**  Start from the workspace box.  For each obstacle O with facets
   a_i·p <= b_i, every cell C that O's interior meets is replaced by the
   pieces of C \\ int O (:func:`ltlplan.world.convex.subtract`): the disjoint
   union over i of C ∩ {a_i·p >= b_i} ∩ {a_j·p <= b_j, j < i}.  For each region R
   every cell C is split into C ∩ R (gaining R's label) and the pieces of
   C \\ int R.  Cells stay exact (H- and V-representation, no LP) and
   label-pure.
2. **Merge.**  Cutting fragments the space (each cut runs across a whole
   cell), so neighbour pairs with equal labels are merged greedily, largest
   shared face first, whenever their union is convex.  For convex P, Q on the
   two sides of a common facet hyperplane h, P ∪ Q is convex iff every vertex
   of Q satisfies P's rows other than h and every vertex of P satisfies Q's
   rows other than h (then P ∪ Q = P' ∩ Q' for those rows; conversely a row
   of P supports P ∪ Q near the relative interior of its facet, so a convex
   union lies on its side).  The union's rows are those rows (duplicates
   dropped), its vertices the vertices of P and Q on at least 3 of them.

Cuts closer than ``tol`` to a cell's vertices snap to them (no piece is
thinner than ``tol``).
"""

from __future__ import annotations

import heapq

import numpy as np

from ltlplan.abstraction.adjacency import adjacent_pairs, opposite_rows
from ltlplan.world.convex import Polytope, active, dedupe_points, subtract


def _poly(shape) -> Polytope:
    return Polytope(np.asarray(shape.A, float), np.asarray(shape.b, float), np.asarray(shape.vertices, float))


def _overlapping(boxes_lo: np.ndarray, boxes_hi: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the boxes whose interiors overlap the box [lo, hi] by more than tol."""
    return np.flatnonzero(np.all(boxes_hi > lo + tol, axis=1) & np.all(boxes_lo < hi - tol, axis=1))


def _bounds(cells, w: int) -> tuple[np.ndarray, np.ndarray]:
    """The bounding boxes ``(lo, hi)`` ((n, w) each) of the cells' vertices."""
    lo = np.array([c.V.min(axis=0) for c, _ in cells], dtype=float).reshape(-1, w)
    hi = np.array([c.V.max(axis=0) for c, _ in cells], dtype=float).reshape(-1, w)
    return lo, hi


def cut(world, tol: float) -> list[tuple[Polytope, frozenset[str]]]:
    """Label-pure convex pieces of the free space (step 1 of the module docstring)."""
    cells: list[tuple[Polytope, frozenset[str]]] = [(_poly(world.workspace), frozenset())]
    shapes = [(_poly(o.shape), None) for o in world.obstacles if not o.shape.empty]
    shapes += [(_poly(s), name) for name, s in world.regions.items() if not s.empty]
    lo, hi = _bounds(cells, 3)
    for Q, name in shapes:
        touched = _overlapping(lo, hi, Q.V.min(axis=0), Q.V.max(axis=0), tol)
        if not len(touched):
            continue
        # each touched cell's pieces take its place, in order; the others keep theirs and their bounds
        out: list[tuple[Polytope, frozenset[str]]] = []
        los, his, start = [], [], 0
        for k in touched.tolist():
            out.extend(cells[start:k])
            los.append(lo[start:k])
            his.append(hi[start:k])
            C, labels = cells[k]
            pieces, inside = subtract(C, Q, tol)
            new = [(p, labels) for p in pieces]
            if inside is not None and name is not None:
                new.append((inside, labels | {name}))
            out.extend(new)
            new_lo, new_hi = _bounds(new, 3)
            los.append(new_lo)
            his.append(new_hi)
            start = k + 1
        out.extend(cells[start:])
        cells, lo, hi = out, np.vstack(los + [lo[start:]]), np.vstack(his + [hi[start:]])
    return cells


def merge_pair(P: Polytope, Q: Polytope, tol: float) -> Polytope | None:
    """``P ∪ Q`` if it is convex (and P, Q lie on two sides of a common facet hyperplane), else None."""
    for r, s in opposite_rows(P, Q, tol):
        M = _union_if_convex(P, Q, r, s, tol)
        if M is not None:
            return M
    return None


def _union_if_convex(P: Polytope, Q: Polytope, r: int, s: int, tol: float) -> Polytope | None:
    """The convexity test and union of the module docstring, across P's row r / Q's row s."""
    keep_p = np.arange(len(P.A)) != r
    keep_q = np.arange(len(Q.A)) != s
    Ap, bp, Aq, bq = P.A[keep_p], P.b[keep_p], Q.A[keep_q], Q.b[keep_q]
    if np.any(Q.V @ Ap.T > bp + tol) or np.any(P.V @ Aq.T > bq + tol):
        return None
    # Q's rows that repeat one of P's (the same normal within 1e-9, the same bound within tol) are dropped
    dup = np.any((np.max(np.abs(Ap[None, :, :] - Aq[:, None, :]), axis=2) <= 1e-9)
                 & (np.abs(bp[None, :] - bq[:, None]) <= tol), axis=1)
    A, b = np.vstack([Ap, Aq[~dup]]), np.r_[bp, bq[~dup]]
    V = dedupe_points(np.vstack([P.V, Q.V]), tol)
    inc = active(A, b, V, tol)
    V = V[inc.sum(axis=1) >= V.shape[1]]
    facet = active(A, b, V, tol).sum(axis=0) >= V.shape[1]
    return Polytope(A[facet], b[facet], V)


def hopeless_pairs(polys: list[Polytope], I: np.ndarray, J: np.ndarray, tol: float) -> np.ndarray:
    """For each pair ``(polys[I[k]], polys[J[k]])``: True where :func:`merge_pair` surely finds no convex union.

    Its test across P's row r and Q's row s needs every vertex of Q within
    tol of every row of P but r, and every vertex of P within tol of every
    row of Q but s: so at most one row of P has a vertex of Q beyond it, and
    at most one row of Q a vertex of P.  A pair where two rows have a vertex
    beyond them by more than 2 tol (a margin far above the rounding of the
    products, which are batched here) is hopeless.  The padding repeats a
    vertex and adds rows ``0·p <= inf``, which change no count.
    """
    if not len(I):
        return np.zeros(0, dtype=bool)
    n, w = len(polys), polys[0].V.shape[1]
    vmax, rmax = max(len(P.V) for P in polys), max(len(P.b) for P in polys)
    V = np.empty((n, vmax, w))
    A, b = np.zeros((n, rmax, w)), np.full((n, rmax), np.inf)
    for k, P in enumerate(polys):
        V[k, : len(P.V)], V[k, len(P.V):] = P.V, P.V[0]
        A[k, : len(P.b)], b[k, : len(P.b)] = P.A, P.b

    def two_rows_beyond(X, Y):  # more than one row of polys[Y] with a vertex of polys[X] beyond it
        beyond = np.any(np.einsum("nvw,nrw->nvr", V[X], A[Y]) - b[Y][:, None, :] > 2 * tol, axis=1)
        return beyond.sum(axis=1) > 1

    return two_rows_beyond(I, J) | two_rows_beyond(J, I)


def hopeless_with(M: Polytope, others: list[Polytope], tol: float) -> np.ndarray:
    """:func:`hopeless_pairs` for the pairs ``(others[k], M)``, with the others' vertices and rows stacked."""
    if not others:
        return np.zeros(0, dtype=bool)
    nv = np.cumsum([0] + [len(P.V) for P in others[:-1]])
    nr = np.cumsum([0] + [len(P.b) for P in others[:-1]])
    V = np.vstack([P.V for P in others])
    A = np.vstack([P.A for P in others])
    b = np.concatenate([P.b for P in others])
    of_m = np.logical_or.reduceat(V @ M.A.T - M.b > 2 * tol, nv, axis=0).sum(axis=1)  # rows of M, per other
    of_them = np.add.reduceat(np.any(M.V @ A.T - b > 2 * tol, axis=0).astype(int), nr)  # their rows
    return (of_m > 1) | (of_them > 1)


def merge(cells: list[tuple[Polytope, frozenset[str]]], tol: float):
    """Greedy merging of label-equal neighbours with a convex union (step 2), largest shared face first.

    Returns the merged cells and their adjacency ``(i, j, facet vertices, area)``.
    The shared face of a merged cell k = i ∪ j with a neighbour n is
    k ∩ n = (i ∩ n) ∪ (j ∩ n): its area is the sum and its vertices those of
    the convex hull of both pieces, so no adjacency is recomputed.
    """
    polys = [c for c, _ in cells]
    labels = [lab for _, lab in cells]
    alive = [True] * len(polys)
    shared: list[dict[int, tuple[float, list]]] = [dict() for _ in polys]  # neighbour -> (area, face pieces)
    heap: list[tuple[float, int, int]] = []
    for i, j, face, area in adjacent_pairs(polys, tol):
        shared[i][j] = shared[j][i] = (area, [face])
        if labels[i] == labels[j]:
            heap.append((-area, i, j))
    # a pair whose union cannot be convex would only be popped and dropped: it is left out
    hopeless = hopeless_pairs(polys, np.array([i for _, i, _ in heap], dtype=int),
                              np.array([j for _, _, j in heap], dtype=int), tol)
    heap = [entry for entry, no in zip(heap, hopeless.tolist()) if not no]
    heapq.heapify(heap)
    while heap:
        _, i, j = heapq.heappop(heap)
        if not (alive[i] and alive[j]):
            continue
        M = merge_pair(polys[i], polys[j], tol)
        if M is None:
            continue
        k = len(polys)
        polys.append(M)
        labels.append(labels[i])
        alive[i] = alive[j] = False
        alive.append(True)
        mine: dict[int, tuple[float, list]] = {}
        for part in (i, j):
            for n, (area, face) in shared[part].items():
                if n not in (i, j):
                    if n in mine:
                        mine[n] = (mine[n][0] + area, mine[n][1] + face)
                    else:
                        mine[n] = (area, face)
                    del shared[n][part]
        shared.append(mine)
        for n, (area, face) in mine.items():
            shared[n][k] = (area, face)
        friends = [n for n in mine if labels[n] == labels[k]]
        for n, no in zip(friends, hopeless_with(M, [polys[n] for n in friends], tol).tolist()):
            if not no:
                heapq.heappush(heap, (-mine[n][0], n, k))
    index = {old: new for new, old in enumerate(k for k in range(len(polys)) if alive[k])}
    edges = []
    for old, new in index.items():
        for n, (area, faces) in shared[old].items():
            if n in index and index[n] > new:
                face = faces[0] if len(faces) == 1 else _planar_hull(np.vstack(faces), polys[old], tol)
                edges.append((new, index[n], face, area))
    return [(polys[k], labels[k]) for k in index], edges


def _planar_hull(points: np.ndarray, P: Polytope, tol: float) -> np.ndarray:
    """The vertices, in order, of the convex hull of coplanar points of a facet of P (Andrew's monotone chain).

    The points are projected to the coordinate plane where the facet's normal
    is largest (the facet is the row of P on which they all lie).
    """
    row = int(np.argmin(np.max(np.abs(points @ P.A.T - P.b), axis=0)))
    k = int(np.argmax(np.abs(P.A[row])))
    uv = np.delete(points, k, axis=1)
    keys = np.round(uv / tol).astype(np.int64)
    lookup = {tuple(key): i for i, key in enumerate(keys.tolist())}
    pts = sorted(lookup)

    def chain(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and (out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0]) <= 0:
                out.pop()
            out.append(p)
        return out

    ring = chain(pts)[:-1] + chain(pts[::-1])[:-1] if len(pts) >= 3 else pts
    return points[[lookup[p] for p in ring]]


def decompose(world, tol: float):
    """Coarse convex cells of a 3D world's free space and their adjacency (see the module docstring)."""
    return merge(cut(world, tol), tol)
