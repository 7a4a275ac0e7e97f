"""Adjacency of convex cells: a shared boundary piece of dimension w-1 and positive measure.

Two convex polytopes P, Q with disjoint interiors share a (w-1)-dimensional
piece only inside a common facet hyperplane with P and Q on opposite sides, so
one row of P is minus a row of Q (unit rows: ``a_P = -a_Q``, ``b_P = -b_Q``).
The shared piece is then the intersection of the two facets (two collinear
segments in 2D, two coplanar convex polygons in 3D), and the cells are
adjacent iff it is wider than ``tol`` (length in 2D; 2·area/perimeter in 3D).
Touching at a point, or along an edge in 3D, is not adjacency
(:func:`touching_pairs` lists those too: the graph that proves an ``unsat``
needs them, since a path may pass from one cell to the other there).

In 3D the facets are intersected in a coordinate plane: dropping the
coordinate k where the normal n is largest maps the plane bijectively and
affinely onto that coordinate plane and scales areas by 1/|n_k|.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog

from ltlplan.world.convex import Polytope, active

#: Normals whose entries differ by at most this are equal.
NORMAL_TOL = 1e-9


def opposite_rows(P: Polytope, Q: Polytope, tol: float) -> list[tuple[int, int]]:
    """The pairs (r, s) with row r of P equal to minus row s of Q (a common hyperplane, opposite sides)."""
    M = P.A @ Q.A.T
    rs = np.argwhere((M <= -1.0 + NORMAL_TOL) & (np.abs(P.b[:, None] + Q.b[None, :]) <= tol))
    return [(int(r), int(s)) for r, s in rs]


def shared_facet(P: Polytope, Q: Polytope, tol: float) -> tuple[np.ndarray, float] | None:
    """The shared boundary piece of P and Q as (its vertices, its length or area), or None."""
    facets = _Facets([P, Q], tol)
    for r, s in opposite_rows(P, Q, tol):
        got = facets.intersect(0, r, 1, s)
        if got is not None:
            return got
    return None


class _Facets:
    """The facets of a list of polytopes, prepared on demand for intersection."""

    def __init__(self, polys: list[Polytope], tol: float) -> None:
        self.polys = polys
        self.tol = tol
        self._prepared_facets: dict[tuple[int, int], object] = {}
        self._boxes: dict[tuple[int, int], object] = {}

    def prepare(self, faces: np.ndarray) -> None:
        """Prepare the 3D facets ``faces`` ((k, 2): cell, row) in one batch, as :meth:`_prepared` and :meth:`_box` would.

        Each facet's points (the cell's vertices within tol of the row's
        plane) are projected to the coordinate plane where the normal is
        largest and put in the order of their angle about their mean (numpy's
        arctan2, a stable sort): the counter-clockwise ring of :func:`_ccw`;
        its box is its coordinates' least and largest.
        """
        faces = np.unique(np.asarray(faces, dtype=np.int64).reshape(-1, 2), axis=0)
        if not len(faces):
            return
        cells, first_face = np.unique(faces[:, 0], return_index=True)
        last_face = np.append(first_face[1:], len(faces))
        fid, pts = [], []
        for c, lo, hi in zip(cells.tolist(), first_face.tolist(), last_face.tolist()):
            P = self.polys[c]
            rows = faces[lo:hi, 1]
            v, k = np.nonzero(np.abs(P.V @ P.A[rows].T - P.b[rows]) <= self.tol)
            fid.append(lo + k)
            pts.append(P.V[v])
        fid, pts = np.concatenate(fid), np.vstack(pts)
        normals = np.vstack([self.polys[c].A[r] for c, r in faces.tolist()])
        keep = _KEPT[np.argmax(np.abs(normals), axis=1)][fid]
        uv = np.take_along_axis(pts, keep, axis=1)
        count = np.bincount(fid, minlength=len(faces))
        first = np.concatenate([[0], np.cumsum(count)[:-1]])
        centre = np.zeros((len(faces), 2))
        np.add.at(centre, fid, uv)
        rel = uv - (centre / np.maximum(count, 1)[:, None])[fid]
        order = np.lexsort((np.arctan2(rel[:, 1], rel[:, 0]), fid))
        uv = uv[order]
        ring = list(map(tuple, uv.tolist()))
        has = count >= 3
        if has.any():  # the boxes of the rings, from the points of those facets only
            mine = uv[has[fid[order]]]
            starts = np.concatenate([[0], np.cumsum(count[has])[:-1]])
            lo_b = np.minimum.reduceat(mine, starts, axis=0).tolist()
            hi_b = np.maximum.reduceat(mine, starts, axis=0).tolist()
        else:
            lo_b = hi_b = []
        boxes = iter(zip(lo_b, hi_b))
        for (c, r), f0, n, ok in zip(faces.tolist(), first.tolist(), count.tolist(), has.tolist()):
            if ok:
                self._prepared_facets[(c, r)] = ring[f0 : f0 + n]
                lo, hi = next(boxes)
                self._boxes[(c, r)] = (tuple(lo), tuple(hi))
            else:
                self._prepared_facets[(c, r)] = []
                self._boxes[(c, r)] = None

    def _points(self, c: int, r: int) -> np.ndarray:
        P = self.polys[c]
        return P.V[active(P.A[r : r + 1], P.b[r : r + 1], P.V, self.tol)[:, 0]]

    def _prepared(self, c: int, r: int):
        key = (c, r)
        got = self._prepared_facets.get(key)
        if got is None:
            n = self.polys[c].A[r]
            F = self._points(c, r)
            if len(n) == 2:
                t = F @ _line_direction(n)
                got = (float(t.min()), float(t.max()))
            else:
                k = int(np.argmax(np.abs(n)))
                got = _ccw(F[:, [c2 for c2 in range(3) if c2 != k]].tolist()) if len(F) >= 3 else []
            self._prepared_facets[key] = got
        return got

    def _box(self, c: int, r: int) -> tuple[tuple[float, float], tuple[float, float]] | None:
        """The bounding box ``((u_lo, v_lo), (u_hi, v_hi))`` of a 3D facet's projected polygon (None: no polygon)."""
        key = (c, r)
        got = self._boxes.get(key, False)
        if got is False:
            ring = self._prepared(c, r)
            if ring:
                us, vs = zip(*ring)
                got = ((min(us), min(vs)), (max(us), max(vs)))
            else:
                got = None
            self._boxes[key] = got
        return got

    def intersect(self, p: int, r: int, q: int, s: int) -> tuple[np.ndarray, float] | None:
        """The intersection of facet r of polytope p with facet s of polytope q (same plane), if wide enough."""
        P = self.polys[p]
        n, beta, tol = P.A[r], float(P.b[r]), self.tol
        fp, fq = self._prepared(p, r), self._prepared(q, s)
        if len(n) == 2:
            lo, hi = max(fp[0], fq[0]), min(fp[1], fq[1])
            if hi - lo <= tol:
                return None
            d = _line_direction(n)
            origin = n * beta
            return np.array([origin + lo * d, origin + hi * d]), float(hi - lo)
        if _narrow(self._box(p, r), self._box(q, s), tol / 2):
            return None
        piece = clip_convex(fp, fq)
        if len(piece) < 3:
            return None
        area2 = abs(_area2(piece))
        perimeter = sum(math.dist(a, b) for a, b in zip(piece, piece[1:] + piece[:1]))
        # The width test 2·area/perimeter > tol, in the projection (which distorts by <= sqrt 3);
        # a polygon that wide has perimeter > 2π tol, which rules out rounding debris of tiny size.
        if perimeter <= 2 * math.pi * tol or area2 <= tol * perimeter:
            return None
        k = int(np.argmax(np.abs(n)))
        i, j = [c for c in range(3) if c != k]
        ni, nj, nk = float(n[i]), float(n[j]), float(n[k])
        pts = np.empty((len(piece), 3))
        for row, (u, v) in enumerate(piece):
            pts[row, i], pts[row, j], pts[row, k] = u, v, (beta - ni * u - nj * v) / nk
        return pts, 0.5 * area2 / abs(nk)


def _narrow(bp, bq, width: float) -> bool:
    """Whether two polygons' bounding boxes ``(lo, hi)`` overlap by at most ``width`` on an axis (neither None).

    Their intersection then lies in a strip that wide: its area is at most
    width × its extent along the strip and its perimeter at least twice that
    extent, so 2·area/perimeter <= width, and with width = tol/2 the width
    test of :meth:`_Facets.intersect` rejects it (by a factor 2 over rounding);
    the pairs of cells that meet along an edge end here without clipping.
    """
    if bp is None or bq is None:
        return False
    return any(min(bp[1][k], bq[1][k]) - max(bp[0][k], bq[0][k]) <= width for k in (0, 1))


def _line_direction(n: np.ndarray) -> np.ndarray:
    """A unit direction of the line with normal n, the same for n and -n."""
    d = np.array([-n[1], n[0]])
    return d if (d[0] > 0 or (d[0] == 0 and d[1] > 0)) else -d


def _ccw(pts: list) -> list[tuple[float, float]]:
    """The points of a convex polygon in counter-clockwise order."""
    cx = sum(p[0] for p in pts) / len(pts)
    cy = sum(p[1] for p in pts) / len(pts)
    return sorted(((x, y) for x, y in pts), key=lambda p: math.atan2(p[1] - cy, p[0] - cx))


def _area2(pts) -> float:
    """Twice the signed area of a polygon."""
    return sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]))


def clip_convex(subject: list, clip: list) -> list:
    """Sutherland–Hodgman: the convex polygon ``subject ∩ clip`` (both counter-clockwise)."""
    out = subject
    for (ax, ay), (bx, by) in zip(clip, clip[1:] + clip[:1]):
        if not out:
            break
        ex, ey = bx - ax, by - ay
        inp, out = out, []
        side = [ex * (py - ay) - ey * (px - ax) for px, py in inp]
        for i, (p, sp) in enumerate(zip(inp, side)):
            q, sq = inp[i - 1], side[i - 1]  # the previous point
            if sp >= 0:
                if sq < 0:
                    out.append(_cross_point(q, p, sq, sp))
                out.append(p)
            elif sq >= 0:
                out.append(_cross_point(q, p, sq, sp))
    return out


def _cross_point(q, p, sq: float, sp: float) -> tuple[float, float]:
    t = sq / (sq - sp)
    return (q[0] + t * (p[0] - q[0]), q[1] + t * (p[1] - q[1]))


def candidate_pairs(los: np.ndarray, his: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Index arrays (I, J), I < J, of the boxes that touch or overlap (within tol), sorted by I then J.

    A sweep along the first axis: in the order of ``lo_0``, a box meets on that
    axis exactly the later boxes whose ``lo_0`` is within ``hi_0 + tol`` (their
    ``hi_0`` is past its ``lo_0``); the other axes are tested on those only,
    with a looser tol, and the pairs found get the exact test.
    """
    n = len(los)
    if n < 2:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    test = tol
    tol = 2 * tol + 1e-12 * (1.0 + float(np.max(np.abs(his[np.isfinite(his)]), initial=0.0)))  # the sweep's: looser
    order = np.argsort(los[:, 0], kind="stable")
    lo, hi = los[order], his[order]
    ends = np.searchsorted(lo[:, 0], hi[:, 0] + tol, side="right")
    I, J = [], []
    for a in range(n - 1):
        b = np.arange(a + 1, max(a + 1, ends[a]))
        if not len(b):
            continue
        ok = np.all(hi[b, 1:] >= lo[a, 1:] - tol, axis=1) & np.all(lo[b, 1:] <= hi[a, 1:] + tol, axis=1)
        ok &= hi[b, 0] >= lo[a, 0] - tol
        I.append(np.full(int(ok.sum()), order[a]))
        J.append(order[b[ok]])
    if not I:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    I, J = np.concatenate(I).astype(int), np.concatenate(J).astype(int)
    I, J = np.minimum(I, J), np.maximum(I, J)
    key = np.lexsort((J, I))
    I, J = I[key], J[key]
    # the sweep's pairs, judged by the exact test (box I before box J)
    ok = np.all(his[J] >= los[I] - test, axis=1) & np.all(los[J] <= his[I] + test, axis=1)
    return I[ok], J[ok]


def adjacent_pairs(polys: list[Polytope], tol: float) -> list[tuple[int, int, np.ndarray, float]]:
    """All adjacent pairs ``(i, j, shared piece's vertices, its measure)``, i < j, of cells with disjoint interiors.

    Candidates are the pairs with touching bounding boxes; their opposite rows
    are found in one batched product (rows padded to a common count), and
    only pairs with a common hyperplane have their facets intersected.
    """
    if len(polys) < 2:
        return []
    los = np.array([p.V.min(axis=0) for p in polys])
    his = np.array([p.V.max(axis=0) for p in polys])
    I, J = candidate_pairs(los, his, tol)
    if not len(I):
        return []
    w = polys[0].A.shape[1]
    kmax = max(len(p.b) for p in polys)
    R = np.zeros((len(polys), kmax, w))
    Bv = np.full((len(polys), kmax), np.nan)
    for c, p in enumerate(polys):
        R[c, : len(p.b)] = p.A
        Bv[c, : len(p.b)] = p.b
    out = []
    facets = _Facets(polys, tol)
    boxes = _facet_boxes(polys, R, Bv, tol) if w == 3 else None
    chunk = max(1, 2_000_000 // (kmax * kmax))  # bound the batch's memory
    for start in range(0, len(I), chunk):
        Ic, Jc = I[start : start + chunk], J[start : start + chunk]
        M = np.einsum("pkd,pld->pkl", R[Ic], R[Jc])
        match = (M <= -1.0 + NORMAL_TOL) & (np.abs(Bv[Ic][:, :, None] + Bv[Jc][:, None, :]) <= tol)
        pk, rk, sk = np.nonzero(match)
        if w == 3:  # the facet pairs that surely do not meet widely enough are not intersected
            hopeful = _maybe_wide(boxes, R, Ic[pk], rk, Jc[pk], sk, tol)
            pk, rk, sk = pk[hopeful], rk[hopeful], sk[hopeful]
            facets.prepare(np.vstack([np.c_[Ic[pk], rk], np.c_[Jc[pk], sk]]))
        done = -1
        for p, r, s in zip(pk.tolist(), rk.tolist(), sk.tolist()):
            if p == done:
                continue
            i, j = int(Ic[p]), int(Jc[p])
            got = facets.intersect(i, r, j, s)
            if got is not None:
                out.append((i, j, got[0], got[1]))
                done = p
    return out


def _facet_boxes(polys: list[Polytope], R: np.ndarray, Bv: np.ndarray, tol: float):
    """Per cell and row (padded as ``R``, ``Bv``): how many vertices lie within 2 tol of the row's plane, and their box.

    ``(count, lo, hi)`` with shapes (n, rows), (n, rows, 3), (n, rows, 3).
    The vertices within tol of the plane (what :class:`_Facets` takes for
    the facet) are among these: the products are batched here, and their
    rounding is far below the extra tol.
    """
    n, kmax, w = R.shape
    count = np.zeros((n, kmax), dtype=int)
    lo, hi = np.full((n, kmax, w), np.inf), np.full((n, kmax, w), -np.inf)
    vmax = max(len(p.V) for p in polys)
    step = max(1, 4_000_000 // (vmax * kmax * w))
    for start in range(0, n, step):
        block = polys[start : start + step]
        V = np.full((len(block), vmax, w), np.nan)  # padding: on no plane
        for c, p in enumerate(block):
            V[c, : len(p.V)] = p.V
        near = np.abs(np.einsum("nvw,nkw->nvk", V, R[start : start + step]) - Bv[start : start + step, None, :]) <= 2 * tol
        count[start : start + step] = near.sum(axis=1)
        pts = np.where(near[..., None], V[:, :, None, :], np.nan)
        with np.errstate(invalid="ignore"):
            lo[start : start + step] = np.fmin.reduce(pts, axis=1, initial=np.inf)
            hi[start : start + step] = np.fmax.reduce(pts, axis=1, initial=-np.inf)
    return count, lo, hi


#: The two coordinates kept when the coordinate k (the row's largest normal entry) is dropped.
_KEPT = np.array([[1, 2], [0, 2], [0, 1]])


def _maybe_wide(boxes, R: np.ndarray, I: np.ndarray, r: np.ndarray, J: np.ndarray, s: np.ndarray, tol: float) -> np.ndarray:
    """Which 3D facet pairs (cell I's row r, cell J's row s) :meth:`_Facets.intersect` may find wide enough.

    It finds none when a facet has fewer than 3 vertices (no polygon) or the
    projected boxes are :func:`_narrow`; the boxes of :func:`_facet_boxes`
    hold the facets' boxes, so their overlap is at least the facets', and a
    pair narrow by these boxes is narrow by the facets'.
    """
    count, lo, hi = boxes
    ok = (count[I, r] >= 3) & (count[J, s] >= 3)

    def projected(bound, c, row, normals):  # the box in the coordinate plane its facet is clipped in
        kept = _KEPT[np.argmax(np.abs(normals), axis=1)]
        return np.take_along_axis(bound[c, row], kept, axis=1)

    ni, nj = R[I, r], R[J, s]
    lo_p, hi_p = projected(lo, I, r, ni), projected(hi, I, r, ni)
    lo_q, hi_q = projected(lo, J, s, nj), projected(hi, J, s, nj)
    with np.errstate(invalid="ignore"):
        narrow = np.any(np.minimum(hi_p, hi_q) - np.maximum(lo_p, lo_q) <= tol / 2, axis=1)
    return ok & ~narrow


def touching_pairs(polys: list[Polytope], tol: float) -> list[tuple[int, int]]:
    """All pairs ``(i, j)``, i < j, of cells with disjoint interiors whose closed polytopes meet (within tol).

    A superset of :func:`adjacent_pairs`: cells touching at a point (or, in
    3D, along an edge) are included.  In 2D two convex polygons with disjoint
    interiors meet in a point or a segment on a line separating them, whose
    end points are vertices of one of the two (an edge crossing an edge
    transversally would make the interiors overlap), so a vertex of one
    within tol of the other decides.  In 3D the meeting set's corners may be
    crossings of an edge with a face's edge; the pairs with touching
    bounding boxes and no vertex of one in the other get one LP each
    (HiGHS: is ``A_i p <= b_i + tol, A_j p <= b_j + tol`` feasible).
    """
    if len(polys) < 2:
        return []
    los = np.array([p.V.min(axis=0) for p in polys])
    his = np.array([p.V.max(axis=0) for p in polys])
    I, J = candidate_pairs(los, his, tol)
    out = []
    for i, j in zip(I.tolist(), J.tolist()):
        P, Q = polys[i], polys[j]
        if np.any(np.all(P.V @ Q.A.T <= Q.b + tol, axis=1)) or np.any(np.all(Q.V @ P.A.T <= P.b + tol, axis=1)):
            out.append((i, j))
        elif P.A.shape[1] > 2 and _meet(P, Q, tol):
            out.append((i, j))
    return out


def _meet(P: Polytope, Q: Polytope, tol: float) -> bool:
    """Whether ``A_P p <= b_P + tol`` and ``A_Q p <= b_Q + tol`` have a common point (an LP)."""
    A = np.vstack([P.A, Q.A])
    b = np.concatenate([P.b, Q.b]) + tol
    res = linprog(np.zeros(A.shape[1]), A_ub=A, b_ub=b, bounds=[(None, None)] * A.shape[1], method="highs")
    return res.status != 2  # anything but a proof of infeasibility counts as meeting (a superset is safe)
