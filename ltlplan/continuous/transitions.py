"""Segment-safe transitions between adjacent cells: the convex sets ``Q_ij``.

A move between consecutive samples ``p_t -> p_{t+1}`` is safe when the straight
segment stays in free space.  Same-cell moves are safe because cells are convex.
For a move between different cells ``i -> j`` we require both samples in

.. math::

    Q_{ij} = \\{p : a_k p \\le b_k \\ \\forall k \\in \\mathrm{rows}(i) \\setminus \\{h\\}\\}
      \\cap \\{p : a_k p \\le b_k \\ \\forall k \\in \\mathrm{rows}(j) \\setminus \\{h'\\}\\}

where row ``h`` of cell i (``a p <= beta``) and row ``h'`` of cell j
(``-a p <= -beta``) are the common hyperplane.

**Claim.** ``Q_ij`` is convex and ``Q_ij ⊆ cell_i ∪ cell_j``; hence if
``p_t, p_{t+1} ∈ Q_ij`` the whole segment lies in ``cell_i ∪ cell_j``, which is
free space.

*Proof.* ``Q_ij`` is an intersection of half-spaces, so convex, and contains the
segment between any two of its points.  Take ``p ∈ Q_ij``.  If ``a p <= beta``
then p satisfies row h and every other row of i, so ``p ∈ cell_i``.  Otherwise
``a p > beta``, i.e. ``-a p < -beta``: p satisfies row h' and every other row
of j, so ``p ∈ cell_j``.  ∎

The argument only needs row h' to be exactly the negation of row h.  Rows are
matched up to a tolerance ``tol`` (both are computed from the same hyperplane by
the abstraction, so they agree to rounding); a mismatch ``η`` can only leave a
sliver of width ``O(η |p|)`` along the shared facet, which the LP's margin
(every sample row tightened by ``δ >> η |p|``) keeps inside the free space.

**Widened sets.**  The proof only needs, on each side of the shared
hyperplane, ``Q ∩ side_i ⊆ cell_i`` (and the same for j).  A row of Q may
therefore be dropped when Q without it still lies in cell i on i's side
(``a p <= beta``) and in cell j on j's: the set grows, the invariant holds,
so the claim does too.  Near an obstacle's corner the decomposition's diagonal
makes two wedge cells whose ``Q`` is the corner's quadrant: both samples of
a crossing must lie left of the block's face *and* below its other face.
One of the two faces implies the other on its own side, and which one may
go decides the crossings ``Q`` admits: a robot moving along one face of the
block past its corner needs the other face gone.  :func:`transition_rows`
widens ``Q`` along a direction d when given one (a moving start's: the
first moves a robot cannot slow down for): rows are tried in the order of
``|a_k · d|`` (those through a corner of the shared facet first), the faces
the motion runs into before the ones it runs along,
each dropped when ``Q`` without it still lies in ``cell_i`` on i's side and
in ``cell_j`` on j's (a row of one cell may be what bounds ``Q`` on the
other's side; decided exactly by the vertices of each side's polytope
inside a box around the cell, :func:`_within`).

If two cells share *no* opposite row pair (they are not adjacent in the
footnote-1 sense) the transition falls back to ``Q_ij = cell_i ∩ cell_j``, which
is trivially sound (both samples on the common boundary, usually empty once
tightened), and a warning is issued.  If several opposite row pairs match
(only possible when the cells touch in a set of dimension < w-1 on each of those
hyperplanes), every choice is sound by the proof; the one whose facets overlap
most (largest inscribed ball in the common hyperplane) is used, because it
gives the largest ``Q_ij``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from ltlplan.abstraction.cells import Cell
from ltlplan.world.convex import earlier


@dataclass(frozen=True, eq=False)
class Transition:
    """The rows ``A p <= b`` of ``Q_ij`` for an unordered pair of cells.

    ``shared`` is ``(h, h')``, the indices of the common hyperplane's row in
    cell i and in cell j (for ``i < j``), or None for the fallback
    ``cell_i ∩ cell_j``.  ``real[k]`` says whether row k comes from a face of
    i or j that bounds the free space or a change of labels (such rows get the
    margin; see :func:`ltlplan.continuous.problem.real_rows`); by default all.
    """

    cells: tuple[int, int]
    A: np.ndarray
    b: np.ndarray
    shared: tuple[int, int] | None
    real: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("A", "b"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        real = np.ones(len(self.b), dtype=np.int8) if self.real is None else np.array(self.real, dtype=np.int8)
        if real.shape != self.b.shape:
            raise ValueError(f"Transition: real has shape {real.shape}, rows {self.b.shape}")
        real.setflags(write=False)
        object.__setattr__(self, "real", real)


def opposite_rows(ci: Cell, cj: Cell, *, tol: float, scale: float) -> list[tuple[int, int]]:
    """Pairs ``(h, h')`` with row h' of cell j equal to minus row h of cell i (up to tolerance)."""
    # the bounds first (a table of scalars), the normals of the few pairs with opposite bounds after
    hs, hps = np.nonzero(np.abs(ci.b[:, None] + cj.b[None, :]) <= tol * scale)
    same = np.abs(ci.A[hs] + cj.A[hps]).max(axis=1, initial=0.0) <= tol
    return list(zip(hs[same].tolist(), hps[same].tolist()))


def _facet_overlap(ci: Cell, cj: Cell, h: int, hp: int) -> float:
    """The radius of the largest ball, inside the hyperplane of row h, in both facets (<= 0 if none)."""
    a, beta = ci.A[h], ci.b[h]
    others = np.vstack([np.delete(ci.A, h, axis=0), np.delete(cj.A, hp, axis=0)])
    rhs = np.concatenate([np.delete(ci.b, h), np.delete(cj.b, hp)])
    # Distance from p (in the hyperplane) to row k, measured within the hyperplane: |a_k - (a_k.a) a|.
    tangential = np.linalg.norm(others - np.outer(others @ a, a), axis=1)
    w = ci.dim
    # variables (p, r): maximise r  s.t.  a.p = beta,  a_k.p + r |a_k^T| <= b_k,  r <= 1e6 (bounded)
    res = linprog(
        c=np.concatenate([np.zeros(w), [-1.0]]),
        A_ub=np.hstack([others, tangential[:, None]]),
        b_ub=rhs,
        A_eq=np.concatenate([a, [0.0]])[None, :],
        b_eq=[beta],
        bounds=[(None, None)] * w + [(None, 1e6)],
        method="highs",
    )
    return float(-res.fun) if res.status == 0 else -np.inf


def _dedupe(A: np.ndarray, b: np.ndarray, real: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Drop rows that repeat an earlier row (collinear walls give the same row in both cells); a kept row is real if any copy was."""
    # (k, q), q < k: row k repeats the earlier row q (the bound's tolerance relative to the earlier row's);
    # the bounds first (a table of scalars), the normals of the pairs with close bounds after
    ks, qs = np.nonzero((np.abs(b[:, None] - b[None, :]) <= tol * (1 + np.abs(b)[None, :])) & earlier(len(b)))
    same = np.abs(A[ks] - A[qs]).max(axis=1, initial=0.0) <= tol
    if not same.any():
        return A, b, real
    repeats: dict[int, list[int]] = {}
    for k, q in zip(ks[same].tolist(), qs[same].tolist()):  # by k, then q
        repeats.setdefault(k, []).append(q)
    real = real.copy()
    keep = [True] * len(b)
    for k, earlier_rows in repeats.items():
        kept = [q for q in earlier_rows if keep[q]]  # the rows before k are decided already
        if kept:
            keep[k] = False
            real[kept[0]] = max(real[kept[0]], real[k])
    return A[keep], b[keep], real[keep]


def transition_rows(
    ci: Cell, cj: Cell, *, tol: float = 1e-8, scale: float = 1.0, real_i: np.ndarray | None = None,
    real_j: np.ndarray | None = None, widen_along: np.ndarray | None = None,
) -> Transition:
    """The segment-safe set ``Q_ij`` for cells ``ci`` and ``cj`` (see the module docstring).

    ``real_i``/``real_j`` mark the rows of each cell that get the margin (default: all);
    ``widen_along``: widen ``Q`` along this direction (module docstring, "Widened sets"; None: not).
    """
    ri = np.ones(len(ci.b), np.int8) if real_i is None else np.asarray(real_i, np.int8)
    rj = np.ones(len(cj.b), np.int8) if real_j is None else np.asarray(real_j, np.int8)
    pairs = opposite_rows(ci, cj, tol=tol, scale=scale)
    if not pairs:
        A = np.vstack([ci.A, cj.A])
        b = np.concatenate([ci.b, cj.b])
        A, b, real = _dedupe(A, b, np.concatenate([ri, rj]), tol)
        return Transition((ci.id, cj.id), A, b, None, real)
    if len(pairs) > 1:
        pairs.sort(key=lambda pr: -_facet_overlap(ci, cj, *pr))
    h, hp = pairs[0]
    rest = np.ones(len(ci.b) + len(cj.b), dtype=bool)  # every row of i and j but the common hyperplane's
    rest[h] = rest[len(ci.b) + hp] = False
    A = np.concatenate([ci.A, cj.A])[rest]
    b = np.concatenate([ci.b, cj.b])[rest]
    A, b, real = _dedupe(A, b, np.concatenate([ri, rj])[rest], tol)
    if widen_along is not None:
        keep = _widened(ci, cj, h, hp, A, b, np.asarray(widen_along, float), tol * scale)
        A, b, real = A[keep], b[keep], real[keep]
    return Transition((ci.id, cj.id), A, b, (h, hp), real)


def _padded(cells) -> tuple[np.ndarray, np.ndarray]:
    """Every cell's rows padded to a common count: ``(R, B)`` of shapes (n, rows, w) and (n, rows); padding is NaN."""
    rmax = max(len(c.b) for c in cells)
    R = np.full((len(cells), rmax, cells[0].dim), np.nan)
    B = np.full((len(cells), rmax), np.nan)
    for k, c in enumerate(cells):
        R[k, : len(c.b)], B[k, : len(c.b)] = c.A, c.b
    return R, B


#: About how many numbers one chunk of :func:`matched_rows` or :func:`transition_table` holds.
CHUNK = 1 << 21


def matched_rows(cells, pairs, *, tol: float, scale: float) -> list[list[tuple[int, int]]]:
    """:func:`opposite_rows` of every pair ``(i, j)`` of ``pairs``, in one batch of array operations per chunk.

    The same comparisons as :func:`opposite_rows` (``|b_h + b'_h'| <= tol·scale``,
    ``max |a_h + a'_h'| <= tol``) on the rows padded with NaN (which match
    nothing), so the same pairs in the same order.
    """
    cells = tuple(cells)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    out: list[list[tuple[int, int]]] = [[] for _ in range(len(pairs))]
    if not len(pairs):
        return out
    R, B = _padded(cells)
    rmax, w = R.shape[1], R.shape[2]
    step = max(1, CHUNK // (rmax * rmax * w))
    for lo in range(0, len(pairs), step):
        I, J = pairs[lo : lo + step, 0], pairs[lo : lo + step, 1]
        with np.errstate(invalid="ignore"):
            close = np.abs(B[I][:, :, None] + B[J][:, None, :]) <= tol * scale
            p, h, hp = np.nonzero(close)
            same = np.abs(R[I[p], h] + R[J[p], hp]).max(axis=1, initial=0.0) <= tol
        for q, a, c in zip((p[same] + lo).tolist(), h[same].tolist(), hp[same].tolist()):
            out[q].append((a, c))
    return out


def transition_table(cells, pairs, *, tol: float = 1e-8, scale: float = 1.0, real=None,
                     widen_along: np.ndarray | None = None) -> dict[tuple[int, int], Transition]:
    """``{(i, j): transition_rows(cells[i], cells[j], ...)}`` for every pair of ``pairs`` (i < j), in that order.

    ``real[i]`` marks cell i's rows that get the margin (None: all).  The pairs
    with exactly one common hyperplane and no widening (nearly all) are done
    in batches: their rows (i's but h, then j's but h', padded with NaN) and
    :func:`_dedupe`'s table of repeats for all of them at once, then its
    scan over the rows in order (a row is dropped when it repeats an earlier
    kept row, the first of which takes its code), one column at a time for
    every pair together.  The others go through :func:`transition_rows`.
    """
    cells = tuple(cells)
    pairs = [(int(i), int(j)) for i, j in pairs]
    if real is None:
        real = [np.ones(len(c.b), np.int8) for c in cells]
    real = [np.asarray(r, np.int8) for r in real]
    matches = matched_rows(cells, pairs, tol=tol, scale=scale)
    done: dict[tuple[int, int], Transition] = {}
    batch = [k for k, m in enumerate(matches) if len(m) == 1] if widen_along is None else []
    if batch:
        R, B = _padded(cells)
        rmax, w = R.shape[1], R.shape[2]
        C = np.full((len(cells), rmax), -1, np.int8)  # padding's code: never kept
        for c, r in enumerate(real):
            C[c, : len(r)] = r
        step = max(1, CHUNK // (4 * rmax * rmax * w))
        for lo in range(0, len(batch), step):
            ks = batch[lo : lo + step]
            I = np.array([pairs[k][0] for k in ks])
            J = np.array([pairs[k][1] for k in ks])
            H = np.array([matches[k][0][0] for k in ks])
            HP = np.array([matches[k][0][1] for k in ks])
            for k, (A, b, r) in zip(ks, _batched_rows(R, B, C, I, J, H, HP, tol)):
                i, j = pairs[k]
                done[(i, j)] = Transition((cells[i].id, cells[j].id), A, b, matches[k][0], r)
    table = {}
    for k, (i, j) in enumerate(pairs):
        got = done.get((i, j))
        if got is None:
            got = transition_rows(cells[i], cells[j], tol=tol, scale=scale, real_i=real[i], real_j=real[j],
                                  widen_along=widen_along)
        table[(i, j)] = got
    return table


def _batched_rows(R, B, C, I, J, H, HP, tol: float):
    """The rows ``(A, b, real)`` of ``Q`` for each pair (I, J) with common hyperplane rows (H, HP): see :func:`transition_table`."""
    n, rmax = len(I), R.shape[1]
    A = np.concatenate([R[I], R[J]], axis=1)  # (pairs, 2 rmax, w)
    b = np.concatenate([B[I], B[J]], axis=1)
    code = np.concatenate([C[I], C[J]], axis=1).astype(np.int8)
    rows = np.arange(n)
    valid = ~np.isnan(b)
    valid[rows, H] = False
    valid[rows, rmax + HP] = False
    with np.errstate(invalid="ignore"):
        close = np.abs(b[:, :, None] - b[:, None, :]) <= tol * (1 + np.abs(b)[:, None, :])
        repeat = close & valid[:, :, None] & valid[:, None, :] & earlier(2 * rmax)[None]
        p, k, q = np.nonzero(repeat)
        same = np.abs(A[p, k] - A[p, q]).max(axis=1, initial=0.0) <= tol
    near = np.zeros(repeat.shape, bool)
    near[p[same], k[same], q[same]] = True
    keep = valid.copy()
    for col in np.flatnonzero(near.any(axis=(0, 2))).tolist():  # the columns with repeats, in order
        cand = near[:, col, :] & keep
        has = cand.any(axis=1)
        if not has.any():
            continue
        first = np.argmax(cand, axis=1)[has]
        who = rows[has]
        keep[who, col] = False
        code[who, first] = np.maximum(code[who, first], code[who, col])
    for t in range(n):
        m = keep[t]
        yield A[t][m], b[t][m], code[t][m]


def _widened(ci: Cell, cj: Cell, h: int, hp: int, A: np.ndarray, b: np.ndarray, direction: np.ndarray,
             tol: float) -> np.ndarray:
    """The rows of ``Q`` to keep (a boolean mask): each row tried in the order below, dropped when it may be.

    A row may be dropped when, without it, ``Q`` still lies in ``cell_i`` on
    i's side of the shared hyperplane (row h of i) and in ``cell_j`` on j's
    (row h' of j): :func:`_within` on both sides, since a row of either cell
    may be what bounds ``Q`` on the other's side.  The rows through a corner
    of the shared facet come first (the faces of the wedge: which of them
    goes is the choice that matters; a far face dropped first can use up the
    one that would have let a corner face go), each group in the order of
    ``|a_k · d|``.
    """
    keep = np.ones(len(b), bool)
    sides = ((ci, cj.A[hp], cj.b[hp]), (cj, ci.A[h], ci.b[h]))  # side_i: where row h' of j fails, i.e. a p <= beta
    corners = np.vstack([ci.vertices[np.abs(ci.vertices @ ci.A[h] - ci.b[h]) <= tol],
                         cj.vertices[np.abs(cj.vertices @ cj.A[hp] - cj.b[hp]) <= tol]])
    at_corner = np.any(np.abs(corners @ A.T - b) <= tol, axis=0) if len(corners) else np.zeros(len(b), bool)
    for k in np.lexsort((-np.abs(A @ direction), ~at_corner)):
        others = keep.copy()
        others[k] = False
        if all(_within(np.vstack([A[others], -side_a]), np.append(b[others], -side_b), cell, tol)
               for cell, side_a, side_b in sides):
            keep[k] = False
    return keep


def _within(A: np.ndarray, b: np.ndarray, cell: Cell, tol: float) -> bool:
    """Whether ``{A p <= b}`` lies in ``cell`` (within ``tol``); it must meet the cell.

    Decided in a box B around the cell, larger than it: the polytope's part
    in B is the hull of its vertices, and if those lie in the cell the
    polytope has no point outside B either (a segment from the cell to such
    a point would cross B's boundary inside the polytope, outside the cell).
    The vertices: every choice of w rows is solved (w = 2 or 3, a few hundred
    small systems), the feasible points kept.
    """
    lo, hi = cell.vertices.min(axis=0), cell.vertices.max(axis=0)
    pad = 0.5 * max(1.0, float(np.max(hi - lo)))
    w = A.shape[1]
    eye = np.eye(w)
    rows = np.vstack([A, eye, -eye])
    rhs = np.concatenate([b, hi + pad, -(lo - pad)])
    combos = np.array(list(itertools.combinations(range(len(rhs)), w)))
    M, r = rows[combos], rhs[combos]
    ok = np.abs(np.linalg.det(M)) > 1e-12
    if not ok.any():
        return False
    V = np.linalg.solve(M[ok], r[ok][..., None])[..., 0]
    V = V[np.all(V @ rows.T <= rhs + tol, axis=1)]
    return bool(len(V)) and bool(np.all(V @ cell.A.T <= cell.b + tol))
