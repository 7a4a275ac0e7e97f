"""The worst case of a simulated disturbance along each constraint: directions, target steps, the sequences.

Run r pushes the error ``e_{t+1} = A_K e_t + E d_t`` as far as it can go
along a direction c at a target step T: ``cᵀ e_T = cᵀ A_K^T e_0 + Σ_{s<T}
cᵀ A_K^{T−1−s} E d_s`` is maximal for ``d_s`` the box's vertex furthest along
``Eᵀ (A_Kᵀ)^{T−1−s} c`` and e_0 the x0 box's along ``(A_Kᵀ)^T c``, which
attains the tube's bound ``h_T(c)`` exactly; after T it holds the constant
vertex that pushes the error's limit furthest along c, ``argmax_{d ∈ D}
cᵀ(I − A_K)⁻¹E d``.  The directions (:func:`worst_directions`) are the
± position axes, ± each input row of K (the input bound), ± each bounded
state coordinate and the ± normals of the world's faces (obstacles,
workspace, regions) in the position coordinates; the (direction, step)
pairs are taken with the steps in a spread order (every prefix covers the
steps evenly, for every direction), and runs beyond the pairs take random
directions and steps (:func:`worst_targets`).
"""

from __future__ import annotations

import numpy as np

from ltlplan.planner.closed_loop import ClosedLoop
from ltlplan.verify.geometry import convex_parts


def _vertex(lo, hi, y) -> np.ndarray:
    """The vertex of the box [lo, hi] furthest along y (row by row for an array of directions)."""
    return np.where(y >= 0, hi, lo)


def worst_draws(loop: ClosedLoop, runs: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """The ``worst`` runs' initial errors e_0 (runs, n) and disturbances d (steps, runs, m) (module docstring)."""
    dist, n, m = loop.dist, loop.A.shape[0], len(loop.dist.lo)
    lo, hi, x0_lo, x0_hi = (np.asarray(a, float) for a in (dist.lo, dist.hi, dist.x0_lo, dist.x0_hi))
    C, T = worst_targets(loop, runs, rng)
    A_K = loop.A + loop.B @ loop.K
    M = (np.eye(n) - A_K).T
    # one direction at a time: a batched solve may round a zero component of a ± axis's limit to either sign
    D = np.empty((loop.steps, runs, m))
    D[:] = np.array([_vertex(lo, hi, loop.E.T @ np.linalg.solve(M, ci)) for ci in C]).reshape(runs, m)[None]
    e0 = np.empty((runs, n))
    Y = C.T.copy()  # column r: (A_Kᵀ)^k c_r
    for k in range(loop.steps + 1):
        at = np.flatnonzero(T == k)  # e_0's vertex for the runs whose target is k steps away
        e0[at] = _vertex(x0_lo, x0_hi, Y[:, at].T)
        before = np.flatnonzero(T > k)  # d_s with s = T − 1 − k for the runs whose target lies beyond k
        D[T[before] - 1 - k, before] = _vertex(lo, hi, (loop.E.T @ Y[:, before]).T)
        Y = A_K.T @ Y
    return e0, D


def worst_directions(loop: ClosedLoop) -> np.ndarray:
    """The error directions c (rows, in the state's coordinates) the ``worst`` mode pushes along, without repeats.

    ± each position axis, ± each row of K (input i's error term ``K_i e``),
    ± each state coordinate with a bound, then ± the unit normal of every
    face of the world's obstacles, workspace and regions (as ``Pᵀ a``).
    """
    n, robot = loop.A.shape[0], loop.robot
    P = np.eye(n)[list(loop.position)]
    rows = [P, loop.K]
    if robot.state_bounds is not None:
        bounded = np.flatnonzero(np.any(np.isfinite(np.asarray(robot.state_bounds, float)), axis=1))
        rows.append(np.eye(n)[bounded])
    # the faces last: a world of many polygons has many, and the few directions above come first in every prefix
    shapes = [loop.world.workspace, *(ob.shape for ob in loop.world.obstacles), *loop.world.regions.values()]
    normals = [np.asarray(A, float) for shape in shapes for A, _, _ in convex_parts(shape)]
    if normals:
        N = np.vstack(normals)
        N = N / np.linalg.norm(N, axis=1, keepdims=True)
        rows.append(N @ P)
    out: list[np.ndarray] = []
    seen: set = set()
    for c in np.vstack(rows):
        scale = np.linalg.norm(c)
        if not scale > 0:
            continue
        for signed in (c, -c):
            key = tuple(np.round(signed / scale, 9))
            if key not in seen:
                seen.add(key)
                out.append(signed)
    return np.array(out).reshape(-1, n)


def _spread(steps: int) -> np.ndarray:
    """The steps 1..steps in an order whose every prefix is spread over them (bit-reversed order)."""
    if steps < 1:
        return np.zeros(0, int)
    bits = max(1, int(np.ceil(np.log2(steps + 1))))
    keys = [int(format(i, f"0{bits}b")[::-1], 2) for i in range(1, steps + 1)]
    return np.arange(1, steps + 1)[np.argsort(keys, kind="stable")]


def worst_targets(loop: ClosedLoop, runs: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Each ``worst`` run's direction c (runs, n) and target step T (runs,): the (direction, step) pairs, then random."""
    n = loop.A.shape[0]
    dirs = worst_directions(loop)
    order = _spread(loop.steps)
    pairs = len(dirs) * len(order)
    C, T = np.empty((runs, n)), np.empty(runs, int)
    k = min(runs, pairs)
    idx = np.arange(k)
    C[:k] = dirs[idx % len(dirs)] if len(dirs) else 0.0
    T[:k] = order[idx // max(1, len(dirs))] if len(order) else 0
    C[k:] = rng.normal(size=(runs - k, n))
    T[k:] = rng.integers(0, loop.steps + 1, size=runs - k)
    return C, T


__all__ = ["worst_directions", "worst_draws", "worst_targets"]
