"""Shared faces that the free space's boundary or a label's boundary touches at a point: they get the margin too.

:func:`~ltlplan.continuous.problem.real_rows` calls a face *not real* (a
sample may lie on it) when cells with the same labels share all of it.  That
misses one case: the boundary can touch such a face at a single point ``q``
where the neighbours on the far side meet each other only there — an obstacle's
vertex (or a region's corner) wedged between them.  A sample or a segment may
then run along the face through ``q``: it touches the obstacle (or the region),
which the plan's semantics forbids, and the verifier rejects the LP's
trajectory (a triangle's vertex on the shared edge of a cell cost 66 rejected
trajectories in one run of ``F a``: tests/test_continuous_contact.py,
``test_a_vertex_on_a_shared_face_plans_without_rejected_trajectories``).

Such a ``q`` is a vertex of some cell.  It is a *contact point* when the closed
cells containing it do not surround it (some direction from ``q`` leaves
every one of them: the free space's boundary passes through ``q``) or do not
all carry the same labels (restricted to the formula's atoms).  Every cell
containing a contact point that has no real row through it gets its rows
through it made real: the margin then keeps every sample, and every segment
inside the cell, δ away from ``q``.  (A cell with a real row through ``q``
already keeps that distance.)  This only adds margins, so it is sound: it can
only exclude plans that come within δ of a boundary.

Whether the cells surround ``q`` is decided from their tangent cones at ``q``
(``{d : a_k d <= 0}`` over the rows ``k`` active at ``q``).  In 2D exactly:
coverage is constant between consecutive *critical* directions (the
perpendiculars of the active rows), so one direction inside each arc between
them decides it.  In 3D by probing a fixed set of directions (a Fibonacci
sphere): a gap narrower than the probes' spacing (about 3°) is missed, which
leaves such a face as it was before this check.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

#: Directions probed around a vertex in 3D.
PROBES_3D = 4000


def _sphere(n: int) -> np.ndarray:
    """``n`` nearly evenly spread unit vectors in 3D (a Fibonacci lattice)."""
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    r = np.sqrt(1 - z * z)
    phi = i * math.pi * (3 - math.sqrt(5))
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _directions_2d(normals: np.ndarray) -> np.ndarray:
    """One unit direction inside each arc between consecutive perpendiculars of ``normals`` (all arcs if none)."""
    if not len(normals):
        return np.array([[1.0, 0.0]])
    base = np.arctan2(normals[:, 1], normals[:, 0])
    critical = np.sort(np.mod(np.concatenate([base + math.pi / 2, base - math.pi / 2]), 2 * math.pi))
    critical = np.concatenate([critical, [critical[0] + 2 * math.pi]])
    mids = (critical[:-1] + critical[1:]) / 2
    mids = mids[np.diff(critical) > 1e-12]
    return np.column_stack([np.cos(mids), np.sin(mids)])


def contact_rows(cells, real, atoms=None, *, tol: float) -> tuple[np.ndarray, ...]:
    """``real`` (one boolean array per cell, over its rows) with the rows through contact points made real.

    ``cells`` are the convex cells of the free space (with their vertices),
    ``atoms`` the labels a formula can see (None: all), ``tol`` the distance
    within which a point counts as on a row.  The vertices are visited in the
    order they first appear; the cells holding each are found by
    :func:`_holding_pairs`.
    """
    cells = tuple(cells)
    out = [np.array(r, dtype=bool) for r in real]
    if not cells:
        return tuple(out)
    dim = cells[0].dim
    keep = None if atoms is None else frozenset(atoms)
    labels = [c.labels if keep is None else c.labels & keep for c in cells]
    vertices = np.vstack([c.vertices for c in cells])
    grid = max(tol, 1e-12)
    _, first = np.unique(np.round(vertices / grid).astype(np.int64), axis=0, return_index=True)
    points = vertices[np.sort(first)]
    probes = _sphere(PROBES_3D) if dim == 3 else None
    surround: dict = {}  # the cones' coverage depends on their normals only: many vertices share them
    C, Q, on = _holding_pairs(cells, points, tol)
    # Marks only add rows, so a point none of whose holders lacks a real row through it (judged before any
    # mark) never gets one: only the others are visited, in order.
    R = on.shape[1]
    real_now = np.zeros((len(cells), R), bool)
    for i, r in enumerate(out):
        real_now[i, : len(r)] = r
    lacking = on.any(axis=1) & ~np.any(on & real_now[C], axis=1)
    bounds = np.searchsorted(Q, np.arange(len(points) + 1))
    for q in np.unique(Q[lacking]).tolist():
        sl = slice(bounds[q], bounds[q + 1])
        _mark(cells, labels, C[sl], on[sl], probes, out, surround)
    return tuple(out)


def _holding_pairs(cells, points: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every pair of a point q and a cell holding it: ``(cells, points, rows through q)``, by point then cell.

    The rows through q are a (pairs, rows) mask over the cell's rows padded to a common count.
    Only pairs that can hold are tested: a cell whose rows include the axis
    rows ``±x_k <= β`` lies, grown by tol row by row, in the box those rows
    bound grown by tol, so the points farther away (found with a k-d tree on
    the box's enclosing ball) fail that row and do not hold; a cell without
    such rows in every direction is bounded by the box of its grown polytope's
    vertices instead (:func:`_grown_boxes`), and only when that fails tested
    against every point first (:func:`_near_loose`).
    """
    n, w = len(cells), points.shape[1]
    R = max(len(c.b) for c in cells)
    A, b = np.zeros((n, R, w)), np.full((n, R), np.inf)  # padding rows 0·q <= inf: never off, never through q
    for i, c in enumerate(cells):
        A[i, :len(c.b)], b[i, :len(c.b)] = c.A, c.b
    lo, hi = np.full((n, w), -np.inf), np.full((n, w), np.inf)
    for k in range(w):
        axis = np.zeros(w)
        axis[k] = 1.0
        up, down = np.all(A == axis, axis=2), np.all(A == -axis, axis=2)
        hi[:, k] = np.min(np.where(up, b, np.inf), axis=1)
        lo[:, k] = np.max(np.where(down, -b, -np.inf), axis=1)
    boxed = np.all(np.isfinite(lo) & np.isfinite(hi), axis=1)
    C, Q = [], []
    if boxed.any():
        centre = (lo[boxed] + hi[boxed]) / 2
        radius = np.linalg.norm((hi[boxed] - lo[boxed]) / 2 + tol, axis=1) * (1 + 1e-9) + tol
        for c, near in zip(np.flatnonzero(boxed), cKDTree(points).query_ball_point(centre, radius)):
            C.append(np.full(len(near), c))
            Q.append(np.asarray(near, dtype=int))
    unboxed = np.flatnonzero(~boxed).tolist()
    grown = {unboxed[k]: box for k, box in _grown_boxes([cells[c] for c in unboxed], tol).items()}
    if grown:
        ids = np.array(sorted(grown))
        glo = np.array([grown[c][0] for c in ids.tolist()])
        ghi = np.array([grown[c][1] for c in ids.tolist()])
        scale = 1.0 + float(np.max(np.abs(np.concatenate([glo, ghi]))))
        radius = np.linalg.norm((ghi - glo) / 2, axis=1) * (1 + 1e-9) + tol + 1e-9 * scale
        for c, near in zip(ids, cKDTree(points).query_ball_point((glo + ghi) / 2, radius)):
            C.append(np.full(len(near), c))
            Q.append(np.asarray(near, dtype=int))
    loose = np.array([c for c in np.flatnonzero(~boxed).tolist() if c not in grown], dtype=int)
    if len(loose):
        c, q = _near_loose(A[loose], b[loose], points, tol)
        C.append(loose[c])
        Q.append(q)
    C = np.concatenate(C).astype(int) if C else np.zeros(0, dtype=int)
    Q = np.concatenate(Q).astype(int) if Q else np.zeros(0, dtype=int)
    slack = np.einsum("prw,pw->pr", A[C], points[Q]) - b[C]
    held = ~np.any(slack > tol, axis=1)
    C, Q, on = C[held], Q[held], np.abs(slack[held]) <= tol
    order = np.lexsort((C, Q))
    return C[order], Q[order], on[order]


def _grown_boxes(cells, tol: float) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """``{k: (lo, hi)}``: the bounding box of ``{p : A p <= b + tol}`` (cell k grown by tol row by row), where found.

    A bounded polytope is the hull of its vertices, and each vertex solves w
    of its rows as equations: every choice of w rows (with an invertible
    system) is solved, and the solutions within every row (tol plus a
    rounding margin of 1e-9 of the coordinates, which can only widen the
    box) are its vertices.  The cell's own vertices, grown by tol, are
    inside the box too.  A cell with fewer than w + 1 such solutions (a
    degenerate one) gets no box.  Cells with the same number of rows are
    solved together.
    """
    import itertools

    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    by_rows: dict[int, list[int]] = {}
    for k, c in enumerate(cells):
        by_rows.setdefault(len(c.b), []).append(k)
    for rows, ks in by_rows.items():
        w = cells[ks[0]].dim
        combos = np.array(list(itertools.combinations(range(rows), w)), dtype=int).reshape(-1, w)
        if not len(combos):
            continue
        A = np.array([cells[k].A for k in ks], float)  # (cells, rows, w)
        b = np.array([cells[k].b for k in ks], float) + tol
        M, r = A[:, combos], b[:, combos]  # (cells, combos, w, w), (cells, combos, w)
        ok = np.abs(np.linalg.det(M)) > 1e-12
        X = np.zeros(r.shape)
        X[ok] = np.linalg.solve(M[ok], r[ok][..., None])[..., 0]
        margin = 1e-9 * (1.0 + np.max(np.abs(X), axis=2))
        inside = ok & np.all(np.einsum("ncw,nrw->ncr", X, A) - b[:, None, :] <= margin[..., None], axis=2)
        for row, k in enumerate(ks):
            Xk = X[row][inside[row]]
            if len(Xk) < w + 1:
                continue
            V = np.asarray(cells[k].vertices, float)
            lo, hi = Xk.min(axis=0), Xk.max(axis=0)
            if len(V):
                lo, hi = np.minimum(lo, V.min(axis=0) - tol), np.maximum(hi, V.max(axis=0) + tol)
            out[k] = (lo, hi)
    return out


def _near_loose(A: np.ndarray, b: np.ndarray, points: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """``(cell, point)`` index pairs with no padded row ``a·q - b`` above tol plus a rounding margin (a superset of
    the holding pairs, tested exactly afterwards), in blocks of about :data:`BLOCK` slacks."""
    n, R, w = A.shape
    margin = tol + 1e-9 * (1.0 + float(np.max(np.abs(points), initial=0.0)))
    flat_A, flat_b = A.reshape(n * R, w), b.reshape(n * R)
    C, Q = [], []
    step = max(1, BLOCK // max(1, n * R))
    for lo in range(0, len(points), step):
        slack = (flat_A @ points[lo:lo + step].T - flat_b[:, None]).reshape(n, R, -1)
        c, q = np.nonzero(~np.any(slack > margin, axis=1))
        C.append(c)
        Q.append(q + lo)
    return np.concatenate(C), np.concatenate(Q)


#: About how many (row, point) slacks one step of :func:`_near_loose` computes.
BLOCK = 1 << 21


def _mark(cells, labels, holders: np.ndarray, on: np.ndarray, probes, out: list, memo: dict) -> None:
    """Make real the rows through q of the cells holding q, unless they surround q and agree on its labels.

    ``on`` marks each holder's rows through q; ``memo`` holds the coverage of the cones already judged.
    """
    active = [np.flatnonzero(row) for row in on]
    if all(not len(k) or out[i][k].any() for i, k in zip(holders, active)):
        return  # every holder keeps the margin from q already: nothing to mark, whatever the cones say
    if len({labels[i] for i in holders}) == 1 and _surround(cells, holders, active, probes, memo):
        return  # not a contact point
    for i, k in zip(holders, active):
        if len(k) and not out[i][k].any():
            out[i][k] = True


def _surround(cells, holders, active, probes, memo: dict) -> bool:
    """Whether the tangent cones ``{d : a_k d <= 0}`` of the holders at q cover every direction (probed in 3D)."""
    if any(not len(k) for k in active):
        return True  # a holder with q inside it covers every direction
    rows = [cells[i].A[k] for i, k in zip(holders, active)]
    key = tuple(sorted(r.tobytes() for r in rows))  # the cones, in any order
    if key not in memo:
        memo[key] = _covered(np.vstack(rows), active, probes)
    return memo[key]


def _covered(normals: np.ndarray, active, probes) -> bool:
    """Whether the cones of :func:`_surround` (``normals``: their rows, cone by cone) cover every direction.

    In 3D a first look at every tenth probe, with a row "off" only when it
    is off by 1e-9 more (so that rounding of the smaller product cannot make
    a probe look uncovered), ends most contact points early: a probe found
    outside every cone there is outside them in the full test too.
    """
    owner = np.repeat(np.arange(len(active)), [len(k) for k in active])
    member = np.zeros((len(owner), len(active)), dtype=np.float32)
    member[np.arange(len(owner)), owner] = 1.0
    if probes is not None and not _all_in_cones(probes[::10] @ normals.T > 1e-12 + 1e-9, member):
        return False
    dirs = probes if probes is not None else _directions_2d(normals)
    return _all_in_cones(dirs @ normals.T > 1e-12, member)


def _all_in_cones(off: np.ndarray, member: np.ndarray) -> bool:
    """Whether every direction lies in some cone: ``off`` (directions, rows) marks the rows it is beyond."""
    # a direction lies in a holder's cone when none of its rows is off; covered when it lies in some holder's
    return bool(((off.astype(np.float32) @ member) == 0).any(axis=1).all())
