"""The geometry the team encoder's separation clauses need: side normals, near, apart and clashing cell pairs.

For robots i and j and their convex cells a and b: the pair is *near* when the
cells' axis boxes are within d in the L∞ norm (a superset of the Euclidean near
pairs); side σ (unit normal ``n_σ``, :func:`normals`) is *keepable* when
``max_{p ∈ a} n_σᵀp − min_{q ∈ b} n_σᵀq ≥ d``; the pair is *apart* (cannot hold
both robots at one sample) when the farthest vertex pair is closer than d; and
two sides *clash* when no p ∈ a, q ∈ b keep both (an LP each).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ltlplan.errors import TimeLimitReached
from ltlplan.options import StoppedIn


def normals(dim: int) -> np.ndarray:
    """The side normals (M, dim): the octagon's 8 in the plane, ±e_k and the 8 diagonals' in 3D."""
    if dim == 2:
        angles = np.arange(8) * (math.pi / 4)
        return np.stack([np.cos(angles), np.sin(angles)], axis=1)
    axes = [np.eye(dim)[k] * s for k in range(dim) for s in (1.0, -1.0)]
    diagonals = [np.array(v, float) / math.sqrt(dim) for v in itertools.product((1.0, -1.0), repeat=dim)]
    return np.array(axes + diagonals)


@dataclass(frozen=True)
class Geometry:
    """What the separation clauses need of two robots' cells (indices local to each robot).

    ``near[(i, j)]``: the cell pairs (a, b) whose robots may come within d; ``sides[(i, j)][(a, b)]``: the sides a
    sample of i in a and of j in b can keep (every pair's when there are few, else the near pairs'); ``apart[(i, j)]``: the cell pairs that cannot hold both at one sample.
    """

    near: Mapping[tuple[str, str], frozenset[tuple[int, int]]]
    sides: Mapping[tuple[str, str], Mapping[tuple[int, int], frozenset[int]]]
    apart: Mapping[tuple[str, str], frozenset[tuple[int, int]]]
    num_sides: int
    clash: Mapping[tuple[str, str], Mapping[tuple[int, int], frozenset[tuple[int, int]]]] = None


def cell_geometry(names: Sequence[str], vertices: Mapping[str, Sequence[np.ndarray]], d: float, dim: int,
                  polytopes: Mapping[str, Sequence[tuple[np.ndarray, np.ndarray]]] | None = None, *,
                  deadline: float | None = None, stop: float | None = None) -> Geometry:
    """:class:`Geometry` of the robots' cells (``vertices[i][a]``: cell a's vertices, (V, dim)) for separation d.

    Near: the cells' axis boxes are within d in the L∞ norm (a superset of the Euclidean near pairs); sides: σ with
    ``max_a n_σᵀp − min_b n_σᵀq ≥ d``; apart: the farthest vertex pair is closer than d; with ``polytopes``
    (``(A, b)`` of each cell), clash: the side pairs no two points of the cells keep at once (an LP each), for
    the cell pairs reached before ``deadline`` (a ``time.perf_counter()`` instant; the others get no clash
    clauses, which only weakens the pruning).  ``stop``: past this instant no geometry is given
    (:class:`~ltlplan.errors.TimeLimitReached`): without all its near pairs the encoder would miss sides.
    """
    ns = normals(dim)
    near, sides, apart = {}, {}, {}
    if d <= 0:
        return Geometry({}, {}, {}, len(ns))
    lows = {i: np.array([np.asarray(v, float).min(axis=0) for v in vertices[i]]).reshape(-1, dim) for i in names}
    highs = {i: np.array([np.asarray(v, float).max(axis=0) for v in vertices[i]]).reshape(-1, dim) for i in names}
    proj = {i: np.array([(np.asarray(v, float) @ ns.T).max(axis=0) for v in vertices[i]]).reshape(-1, len(ns))
            for i in names}
    proj_lo = {i: np.array([(np.asarray(v, float) @ ns.T).min(axis=0) for v in vertices[i]]).reshape(-1, len(ns))
               for i in names}
    for i, j in itertools.combinations(names, 2):
        if stop is not None and time.perf_counter() > stop:
            raise TimeLimitReached("the time limit", stage=StoppedIn.SAT)
        # the L∞ gap of every cell pair's axis boxes, and every pair's keepable sides, at once
        gap = np.max(np.maximum(lows[i][:, None, :] - highs[j][None, :, :],
                                lows[j][None, :, :] - highs[i][:, None, :]), axis=2, initial=-np.inf)
        keep = proj[i][:, None, :] - proj_lo[j][None, :, :] >= d
        every = len(lows[i]) * len(lows[j]) <= MAX_SIDE_PAIRS
        s_pairs = {(int(a), int(b)): frozenset(int(k) for k in np.flatnonzero(keep[a, b]))
                   for a, b in (np.ndindex(gap.shape) if every else zip(*np.nonzero(gap <= d)))}
        n_pairs, a_pairs = set(), set()
        for a, b in zip(*np.nonzero(gap <= d)):
            a, b = int(a), int(b)
            n_pairs.add((a, b))
            va, vb = np.asarray(vertices[i][a], float), np.asarray(vertices[j][b], float)
            far = float(np.max(np.linalg.norm(va[:, None, :] - vb[None, :, :], axis=2)))
            if far < d:
                a_pairs.add((a, b))
        near[(i, j)], sides[(i, j)], apart[(i, j)] = frozenset(n_pairs), s_pairs, frozenset(a_pairs)
    clash = {}
    if polytopes is not None:
        for i, j in itertools.combinations(names, 2):
            if len(near[(i, j)]) * len(ns) ** 2 > MAX_CLASH_LPS:
                continue
            found = clash.setdefault((i, j), {})
            for ab in sorted(near[(i, j)]):
                if deadline is not None and time.perf_counter() > deadline:
                    break
                found[ab] = _clashing_sides(polytopes[i][ab[0]], polytopes[j][ab[1]], ns, sides[(i, j)][ab], d)
    return Geometry(near, sides, apart, len(ns), clash)


#: Up to this many cell pairs, every pair's possible sides are known (else only the near pairs').
MAX_SIDE_PAIRS = 2_500
#: The most side-pair LPs :func:`cell_geometry` solves for one pair of robots (more only weakens the pruning).
MAX_CLASH_LPS = 20_000


def _clashing_sides(pa, pb, ns: np.ndarray, possible: frozenset[int], d: float) -> frozenset[tuple[int, int]]:
    """The side pairs (k, k') that no p in cell a, q in cell b keep both: ``n_kᵀ(p − q) ≥ d`` and ``n_k'ᵀ(p − q) ≥ d``."""
    from scipy.optimize import linprog

    (Aa, ba), (Ab, bb) = pa, pb
    w = Aa.shape[1]
    A_cells = np.block([[Aa, np.zeros((len(ba), w))], [np.zeros((len(bb), w)), Ab]])
    b_cells = np.concatenate([ba, bb])
    out = set()
    for k, k2 in itertools.combinations(sorted(possible), 2):
        rows = np.array([np.concatenate([-ns[k], ns[k]]), np.concatenate([-ns[k2], ns[k2]])])
        res = linprog(np.zeros(2 * w), A_ub=np.vstack([A_cells, rows]), b_ub=np.concatenate([b_cells, [-d, -d]]),
                      bounds=[(None, None)] * (2 * w), method="highs")
        if res.status == 2:
            out |= {(k, k2), (k2, k)}
    return frozenset(out)


__all__ = ["Geometry", "MAX_CLASH_LPS", "MAX_SIDE_PAIRS", "cell_geometry", "normals"]
