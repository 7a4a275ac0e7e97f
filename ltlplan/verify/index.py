"""The verifier's index of world pieces: which pieces a point set may come near, for many point sets at once.

:class:`BoxIndex` holds the axis boxes and rows of a sequence of pieces
(:class:`ltlplan.verify.geometry.Piece`) and drops, for each point set (a
sample, or a path piece's control points), the pieces that a box row or one
of their own rows separates from every point by more than the margin: no
exact check of :mod:`ltlplan.verify.pathcheck` could report them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlplan.verify import geometry as geo


def piece_box(piece: geo.Piece, w: int) -> tuple[np.ndarray, np.ndarray]:
    """The axis box ``[lo, hi]`` that the piece's own rows bound it by (±inf where it has no such rows).

    A bounded piece carries its bounding-box rows ``x <= hi, -x <= -lo`` as
    its last 2w rows (:func:`ltlplan.verify.geometry.pieces_of`); a round
    piece lies within its radius of that box.  An unbounded piece (the
    workspace's outside) has no box.
    """
    A, b = piece.A, piece.b
    if len(b) >= 2 * w and np.array_equal(A[-2 * w:], np.vstack([np.eye(w), -np.eye(w)])):
        lo, hi = -b[-w:], b[-2 * w:-w]
    else:
        lo, hi = np.full(w, -np.inf), np.full(w, np.inf)
    return lo - piece.radius, hi + piece.radius


@dataclass(frozen=True, eq=False)
class BoxIndex:
    """Axis boxes and rows of a sequence of pieces, to find the candidates near a point set in vectorized tests.

    A piece is *not* a candidate for control points C and margin m when on some
    axis k all of C lie beyond its box grown by m + δ:  ``min_j C_jk > hi_k + m + δ``
    or ``max_j C_jk < lo_k − m − δ``; nor (given the pieces' rows ``A``, ``b``)
    when one of its rows ``a·x <= β`` (β the row's bound plus a round piece's
    radius) has every control point beyond it by more than m + δ:
    ``min_j (a·C_j − β) > m + δ``.  Either way that row (or, for a round piece,
    the distance to its body, which is at least the row's gap) separates every
    control point from the piece grown by m, so every exact check (segment
    clipping, subdivision's first node — for a round piece the same row test —,
    a sample's depth) finds nothing there: dropping it changes no answer.
    δ (relative 1e-9) keeps rounding on the safe side.
    """

    lo: np.ndarray  # (n, w)
    hi: np.ndarray  # (n, w)
    A: np.ndarray | None = None  # (n, rows, w): each piece's rows, padded with 0 · x <= inf
    b: np.ndarray | None = None  # (n, rows): their bounds, plus the piece's radius

    @staticmethod
    def of(pieces, w: int) -> "BoxIndex":
        boxes = [piece_box(pc, w) for pc in pieces]
        lo = np.array([bx[0] for bx in boxes], dtype=float).reshape(len(boxes), w)
        hi = np.array([bx[1] for bx in boxes], dtype=float).reshape(len(boxes), w)
        rows = max((len(pc.b) for pc in pieces), default=0)
        A, b = np.zeros((len(pieces), rows, w)), np.full((len(pieces), rows), np.inf)
        for k, pc in enumerate(pieces):
            A[k, :len(pc.b)], b[k, :len(pc.b)] = pc.A, pc.b + pc.radius
        return BoxIndex(lo, hi, A, b)

    def candidates(self, pts: np.ndarray, margin: float) -> np.ndarray:
        """Boolean mask of the pieces the points' hull may come within ``margin`` of."""
        return self.candidates_each(np.atleast_2d(np.asarray(pts, dtype=float))[None], margin)[0]

    def candidates_each(self, sets: np.ndarray, margin: float) -> np.ndarray:
        """``(T, n)`` mask: row t is :meth:`candidates` of the point set ``sets[t]`` (``sets``: (T, k, w)).

        Both tests run on every set and piece at once (in chunks of about
        :data:`CHUNK` pairs), the row test on the box test's survivors only.
        """
        S = np.asarray(sets, dtype=float)
        n = len(self.lo)
        keep = np.zeros((len(S), n), dtype=bool)
        step = max(1, CHUNK // max(1, n * S.shape[-1]))
        for a in range(0, len(S) if n else 0, step):
            keep[a:a + step] = self._chunk(S[a:a + step], margin)
        return keep

    def _chunk(self, S: np.ndarray, margin: float) -> np.ndarray:
        cmin, cmax = S.min(axis=1)[:, None, :], S.max(axis=1)[:, None, :]  # (T, 1, w)
        scale = 1.0 + np.max(np.abs(S), axis=(1, 2))  # (T,)
        with np.errstate(invalid="ignore"):
            hi = self.hi[None] + margin + 1e-9 * (scale[:, None, None] + np.abs(self.hi)[None])
            lo = self.lo[None] - margin - 1e-9 * (scale[:, None, None] + np.abs(self.lo)[None])
        keep = ~(np.any(cmin > hi, axis=2) | np.any(cmax < lo, axis=2))
        if self.A is None or not keep.any():
            return keep
        T, J = np.nonzero(keep)
        b = self.b[J]
        with np.errstate(invalid="ignore"):
            gap = np.min(self.A[J] @ np.swapaxes(S[T], 1, 2), axis=2) - b  # (pairs, rows): the nearest point's gap
            far = np.any(gap > margin + 1e-9 * (scale[T][:, None] + np.abs(b)), axis=1)
        keep[T[far], J[far]] = False
        return keep


#: About how many (point set, piece, axis) triples one vectorized step of the index tests.
CHUNK = 1 << 20


def owned_pieces(mask: np.ndarray, owner: np.ndarray, pieces_of) -> list[tuple[int, tuple[geo.Piece, ...]]]:
    """``(owner, its pieces kept by mask)`` for each owner with a kept piece, in owner order (``owner`` sorted;
    ``pieces_of(k)``: owner k's pieces)."""
    out = []
    for k in np.unique(owner[mask]):
        k = int(k)
        pieces = pieces_of(k)
        start = int(np.searchsorted(owner, k))
        sub = mask[start:start + len(pieces)]
        out.append((k, tuple(pc for pc, keep in zip(pieces, sub) if keep)))
    return out


def index_of(groups: list, w: int) -> tuple[BoxIndex, np.ndarray]:
    """One box index over the pieces of every group, and the group of each piece."""
    flat = [pc for pieces in groups for pc in pieces]
    owner = np.array([k for k, pieces in enumerate(groups) for _ in pieces], dtype=int)
    return BoxIndex.of(flat, w), owner


__all__ = ["BoxIndex", "CHUNK", "piece_box", "owned_pieces", "index_of"]
