"""The seed's single-LP succinct prefix: Definition 5.3 (s̄), Problem 5.4 with (A.6), ZEROPREFIX.

**Problem 5.4** (slack LP).  With ``B' = I`` (so ``[B B']`` is surjective):

.. math::

    \\min \\sum_{t<K} s_t,\\quad s_t = s^u_t + s^v_t + s^q_t \\quad\\text{s.t.}\\quad
    x_0 = \\bar x,\\ x_{t+1} = A x_t + B u_t + v_t,\\
    \\|u_t\\|_\\infty \\le \\bar u + s^u_t,\\ \\|v_t\\|_\\infty \\le s^v_t,\\
    A_{c_t} P x_t \\le b_{c_t} - \\delta_t,\\
    A_Q P x_s \\le b_Q - \\delta_s + s^q_t\\ (s = t, t+1),\\
    \\tfrac{\\bar s}{\\epsilon} \\sum_{k<i} s_k \\le s_i\\ (i = 1..K-1)\\ \\text{(A.6)},\\ s \\ge 0.

``s^q_t`` is our addition: it relaxes the segment rows of transition t
together with its dynamics, so that "transitions 0..k-1 need no slack" means
exactly "the prefix over steps 0..k is feasible" (without it the segment rows
of transition k+1, which depend on ``c_{k+2}``, would leak into the prefix of
length k+1 and make the clause over ``ρ_0..ρ_{k+1}`` unsound).

``k* = ZEROPREFIX_ε(s) = min {k : Σ_{i<=k} s_i > ε}``: the first transition
that needs slack; the clause is ``¬ρ_0 ∨ … ∨ ¬ρ_{k*+1}``.

**s̄ (Definition 5.3)** is the least upper bound, over ordered pairs of adjacent
(or equal) cells ``i -> j`` and states ``x' ∈ C_i``, ``x ∈ C_j``, of the
smallest one-step slack

.. math::

    σ(x', x) = σ_{dyn}(x - A x') + s^q(Px', Px),\\qquad
    σ_{dyn}(d) = \\min_{u} \\max(0, \\|u\\|_\\infty - \\bar u) + \\|d - B u\\|_\\infty,

(``v = d - B u``; ``s^q`` the largest violation of the ``Q_ij`` rows at the two
endpoints, 0 for ``i = j``).  ``C_i`` is the set of *states* whose position is in
cell i: the non-position coordinates range over the state bounds intersected
with the box reachable from ``x̄`` within the horizon
(:func:`~ltlplan.continuous.dynamics.reachable_box`; without a bound s̄ is
infinite as soon as a velocity is unbounded).  The same box is imposed on
Problem 5.4's states: every exact prefix stays inside it, so it changes no k*.

*Computing s̄.*  ``σ_dyn`` is the optimal value of an LP whose right-hand side is
affine in ``d`` — the perturbation function of a convex program — hence convex
in ``d``; ``d = x - A x'`` is linear in ``(x', x)``, and ``s^q`` is a maximum of
affine functions; so σ is convex on the polytope ``C_i × C_j`` and its maximum
is attained at a vertex.  The vertices of ``C_i × C_j`` are pairs of vertices,
and a vertex of ``C_i`` is a cell vertex with a corner of the box.  So s̄ is a
finite maximum of LP values, computed exactly (all ``σ_dyn`` of a batch in one
separable LP).  That enumeration has ``(V_i 2^r)(V_j 2^r)`` points for r
non-position coordinates; beyond ``max_points`` we return the upper bound
``max ‖d‖_∞ + max s^q`` (from ``u = 0``), which the proof of Theorem 5.5 accepts
equally (it only uses "one step needs at most s̄ slack" and ``s̄ >= ε``).

Here ``ε = s̄ / growth``, so (A.6) reads ``s_i >= growth · Σ_{k<i} s_k``: feasible
slacks grow like ``(1 + growth)^t`` and the LP's dynamic range explodes with
the horizon; ``docs/design-continuous.md`` reports where it breaks.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from ltlplan.continuous.backends import TimeLimitReached, time_left
from ltlplan.continuous.dynamics import reachable_box
from ltlplan.continuous.lemma import Lemma
from ltlplan.continuous.lp import Solver
from ltlplan.continuous.problem import ContinuousProblem

#: (A.6)'s growth factor s̄/ε used by ``explain(method="prefix-seed")``.
DEFAULT_GROWTH = 100.0
#: Seconds allowed to one slack LP before it counts as failed.
TIME_LIMIT = 5.0
#: Beyond this many vertex pairs, s̄ is bounded instead of enumerated.
MAX_POINTS = 200_000


@dataclass(frozen=True)
class Sbar:
    """s̄ with how it was obtained: ``exact`` (vertex enumeration) or an upper bound; ``pair`` attains it."""

    value: float
    exact: bool
    pair: tuple[int, int] | None


def _state_box(problem: ContinuousProblem, horizon: int | None) -> tuple[np.ndarray, np.ndarray]:
    dyn = problem.dynamics
    if horizon is None:
        return dyn.lower.copy(), dyn.upper.copy()
    return reachable_box(dyn, horizon)


def _cell_states(problem: ContinuousProblem, c: int, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The vertices of ``C_c``: cell vertices (positions) times the box corners of the other coordinates."""
    dyn = problem.dynamics
    pos = list(dyn.position)
    rest = [k for k in range(dyn.n) if k not in pos]
    corners = list(itertools.product(*[sorted({lo[k], hi[k]}) for k in rest])) or [()]
    verts = problem.cells[c].vertices
    out = np.zeros((len(verts) * len(corners), dyn.n))
    for a, (v, corner) in enumerate(itertools.product(verts, corners)):
        out[a, pos] = v
        out[a, rest] = corner
    return out


def sigma_dyn(problem: ContinuousProblem, D: np.ndarray) -> np.ndarray:
    """``σ_dyn(d)`` for each row d of ``D``, all at once in one separable LP.

    Per d: variables ``(u, s^u, s^v)``; rows ``±(B u) - s^v <= ±d`` (that is
    ``‖d - B u‖ <= s^v``) and ``±u - s^u <= ū``; minimise ``Σ (s^u + s^v)``.
    """
    dyn = problem.dynamics
    n, m = dyn.n, dyn.m
    N = len(D)
    if N == 0:
        return np.zeros(0)
    nv = m + 2
    blk = sp.lil_matrix((2 * n + 2 * m, nv))
    blk[:n, :m], blk[n : 2 * n, :m] = dyn.B, -dyn.B
    blk[: 2 * n, m + 1] = -1.0
    blk[2 * n : 2 * n + m, :m], blk[2 * n + m :, :m] = np.eye(m), -np.eye(m)
    blk[2 * n :, m] = -1.0
    A_ub = sp.kron(sp.identity(N, format="csr"), blk.tocsr(), format="csr")
    b_ub = np.concatenate([np.concatenate([D[k], -D[k], np.full(2 * m, dyn.u_max)]) for k in range(N)])
    c = np.tile(np.concatenate([np.zeros(m), [1.0, 1.0]]), N)
    bounds = np.tile(np.array([[-np.inf, np.inf]] * m + [[0, np.inf], [0, np.inf]]), (N, 1))
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
    if res.status != 0:
        raise RuntimeError(f"σ_dyn LP failed: {res.message}")  # bounded and feasible by construction
    x = res.x.reshape(N, nv)
    return x[:, m] + x[:, m + 1]


def _segment_violation(problem: ContinuousProblem, i: int, j: int, P: np.ndarray) -> np.ndarray:
    """The largest violation of ``Q_ij``'s tightened rows at each position in ``P`` (>= 0)."""
    if i == j or problem.samples_only:
        return np.zeros(len(P))
    tr = problem.transition(i, j)
    return np.maximum(0.0, (P @ tr.A.T - (tr.b - problem.margin)).max(axis=1))


def ordered_pairs(problem: ContinuousProblem) -> list[tuple[int, int]]:
    """Adjacent ordered pairs ``i -> j`` (both directions) and the stays ``i -> i``."""
    pairs = [(i, i) for i in range(problem.num_cells)]
    for i, j in problem.transitions:
        pairs += [(i, j), (j, i)]
    return pairs


def sbar(problem: ContinuousProblem, *, horizon: int | None = None, max_points: int = MAX_POINTS) -> Sbar:
    """s̄ of Definition 5.3 over ``problem``'s cells (states in the reachable box of ``horizon`` steps, if given)."""
    key = ("sbar", horizon, max_points)
    if key in problem._cache:
        return problem._cache[key]
    lo, hi = _state_box(problem, horizon)
    dyn = problem.dynamics
    rest = [k for k in range(dyn.n) if k not in dyn.position]
    pairs = ordered_pairs(problem)
    if np.any(~np.isfinite(lo[rest])) or np.any(~np.isfinite(hi[rest])):
        result = _sbar_bound(problem, pairs, lo, hi)
    else:
        corners = 2.0 ** int(np.sum(lo[rest] < hi[rest]))
        total = sum(len(problem.cells[i].vertices) * len(problem.cells[j].vertices) * corners**2 for i, j in pairs)
        if total <= max_points:
            states = {c: _cell_states(problem, c, lo, hi) for c in range(problem.num_cells)}
            result = _sbar_exact(problem, pairs, states)
        else:
            result = _sbar_bound(problem, pairs, lo, hi)
    problem._cache[key] = result
    return result


def _sbar_exact(problem, pairs, states) -> Sbar:
    dyn = problem.dynamics
    pos = list(dyn.position)
    best, arg = 0.0, None
    for i, j in pairs:
        Xp, X = states[i], states[j]  # predecessor x' ∈ C_i, successor x ∈ C_j
        D = (X[None, :, :] - (Xp @ dyn.A.T)[:, None, :]).reshape(-1, dyn.n)
        sq = np.maximum(
            _segment_violation(problem, i, j, Xp[:, pos])[:, None], _segment_violation(problem, i, j, X[:, pos])[None, :]
        ).ravel()
        vals = np.empty(len(D))
        for start in range(0, len(D), 20000):  # batches keep each separable LP moderate
            vals[start : start + 20000] = sigma_dyn(problem, D[start : start + 20000])
        vals += sq
        k = int(np.argmax(vals))
        if vals[k] > best:
            best, arg = float(vals[k]), (i, j)
    return Sbar(best, True, arg)


def _support(problem, c: int, y: np.ndarray, lo, hi) -> float:
    """``max {y·x : x ∈ C_c}`` (inf if unbounded)."""
    dyn = problem.dynamics
    pos = list(dyn.position)
    rest = [k for k in range(dyn.n) if k not in pos]
    val = float(np.max(problem.cells[c].vertices @ y[pos]))
    for k in rest:
        if y[k] > 0:
            val += y[k] * hi[k]
        elif y[k] < 0:
            val += y[k] * lo[k]
    return val


def _sbar_bound(problem, pairs, lo, hi) -> Sbar:
    """``max_{i->j} [max ‖x - A x'‖_∞ + max s^q]``: an upper bound of s̄ (σ_dyn(d) <= ‖d‖_∞ with u = 0)."""
    dyn = problem.dynamics
    best, arg = 0.0, None
    for i, j in pairs:
        dmax = 0.0
        for k in range(dyn.n):
            for sgn in (1.0, -1.0):
                e = np.zeros(dyn.n)
                e[k] = sgn
                dmax = max(dmax, _support(problem, j, e, lo, hi) + _support(problem, i, -(dyn.A.T @ e), lo, hi))
        vi, vj = problem.cells[i].vertices, problem.cells[j].vertices
        sq = max(float(_segment_violation(problem, i, j, vi).max()), float(_segment_violation(problem, i, j, vj).max()))
        if dmax + sq > best:
            best, arg = dmax + sq, (i, j)
    return Sbar(best, False, arg)


def zeroprefix(slacks, epsilon: float) -> int | None:
    """``ZEROPREFIX_ε(s) = min {k : Σ_{i<=k} s_i > ε}``, or None if the total never exceeds ε."""
    total = 0.0
    for k, s in enumerate(slacks):
        total += s
        if total > epsilon:
            return k
    return None


@dataclass(frozen=True, eq=False)
class SeedPrefix:
    """The outcome of Problem 5.4: ``k`` = ZEROPREFIX_ε of the optimal slacks (None: LP failed), with diagnostics."""

    k: int | None
    slacks: np.ndarray | None
    status: str
    sbar: float
    epsilon: float


class _Rows:
    """Sparse rows collected one by one."""

    def __init__(self) -> None:
        self.r, self.c, self.v, self.b = [], [], [], []

    def add(self, entries, rhs: float) -> None:
        k = len(self.b)
        for col, val in entries:
            self.r.append(k)
            self.c.append(col)
            self.v.append(val)
        self.b.append(rhs)

    def matrix(self, ncol: int) -> sp.csr_matrix:
        return sp.csr_matrix((self.v, (self.r, self.c)), shape=(len(self.b), ncol))

    def rhs(self) -> np.ndarray:
        return np.asarray(self.b, float)


def seed_prefix(
    problem: ContinuousProblem,
    cells,
    *,
    growth: float = DEFAULT_GROWTH,
    sbar_value: float | None = None,
    time_limit: float = TIME_LIMIT,
) -> SeedPrefix:
    """Solve Problem 5.4 for the path ``cells`` (no closure) and return ZEROPREFIX_ε of its slacks.

    ``k`` is -1 when ``x0`` is not in ``c_0``, ``K - 1`` when no prefix of
    slacks exceeds ε, and None when HiGHS gives no optimum (numerical failure,
    or ``time_limit`` seconds exceeded: past its horizon of validity the LP can
    stall for minutes).  ``sbar_value`` defaults to :func:`sbar` over the
    reachable box of the candidate's horizon.
    """
    cells = tuple(int(c) for c in cells)
    dyn = problem.dynamics
    K = len(cells) - 1
    n, m = dyn.n, dyn.m
    if not problem.cells[cells[0]].contains(dyn.x0_position, tol=1e-9 * max(1.0, float(np.max(np.abs(dyn.x0_position))))):
        return SeedPrefix(-1, None, "x0 outside c_0", np.nan, np.nan)
    if K == 0:
        return SeedPrefix(None, np.zeros(0), "no transition", 0.0, 0.0)
    s_bar = sbar(problem, horizon=K).value if sbar_value is None else float(sbar_value)
    s_bar = max(s_bar, 1e-12)
    epsilon = s_bar / growth
    lo_box, hi_box = reachable_box(dyn, K)
    pos = list(dyn.position)
    lo_box[pos], hi_box[pos] = dyn.lower[pos], dyn.upper[pos]  # positions are bounded by their cells

    # Columns: x_0..x_K | u_t | v_t | su_t | sv_t | sq_t
    nx, nu, nv = n * (K + 1), m * K, n * K
    cx = lambda t: n * t  # noqa: E731
    cu = lambda t: nx + m * t  # noqa: E731
    cv = lambda t: nx + nu + n * t  # noqa: E731
    csu = lambda t: nx + nu + nv + t  # noqa: E731
    csv = lambda t: nx + nu + nv + K + t  # noqa: E731
    csq = lambda t: nx + nu + nv + 2 * K + t  # noqa: E731
    ncol = nx + nu + nv + 3 * K
    eq, ub = _Rows(), _Rows()

    for t in range(K):
        for a in range(n):
            ent = [(cx(t + 1) + a, 1.0), (cv(t) + a, -1.0)]
            ent += [(cx(t) + k, -dyn.A[a, k]) for k in range(n) if dyn.A[a, k]]
            ent += [(cu(t) + k, -dyn.B[a, k]) for k in range(m) if dyn.B[a, k]]
            eq.add(ent, 0.0)
        for k in range(m):
            for sgn in (1.0, -1.0):
                ub.add([(cu(t) + k, sgn), (csu(t), -1.0)], dyn.u_max)
        for k in range(n):
            for sgn in (1.0, -1.0):
                ub.add([(cv(t) + k, sgn), (csv(t), -1.0)], 0.0)
    for t, c in enumerate(cells):
        cell = problem.cells[c]
        delta = problem.margin if t >= 1 else 0.0
        for a_row, b_val in zip(cell.A, cell.b):
            ub.add([(cx(t) + p, a_row[q]) for q, p in enumerate(pos)], b_val - delta)
    if not problem.samples_only:
        for t in range(K):
            i, j = cells[t], cells[t + 1]
            if i == j:
                continue
            tr = problem.transition(i, j)
            for s in (t, t + 1):
                delta = problem.margin if s >= 1 else 0.0
                for a_row, b_val in zip(tr.A, tr.b):
                    ub.add([(cx(s) + p, a_row[q]) for q, p in enumerate(pos)] + [(csq(t), -1.0)], b_val - delta)
    for i in range(1, K):  # (A.6)
        ent = [(csu(i), -1.0), (csv(i), -1.0), (csq(i), -1.0)]
        for k in range(i):
            ent += [(csu(k), growth), (csv(k), growth), (csq(k), growth)]
        ub.add(ent, 0.0)

    bounds = np.zeros((ncol, 2))
    bounds[:, 0], bounds[:, 1] = -np.inf, np.inf
    for t in range(K + 1):
        if t == 0:
            bounds[cx(0) : cx(0) + n, 0] = bounds[cx(0) : cx(0) + n, 1] = dyn.x0
        else:
            bounds[cx(t) : cx(t) + n, 0], bounds[cx(t) : cx(t) + n, 1] = lo_box, hi_box
    bounds[nx + nu + nv :, 0] = 0.0
    cost = np.zeros(ncol)
    cost[nx + nu + nv :] = 1.0
    t0 = time.perf_counter()
    # The planner's deadline (ContinuousProblem.set_deadline) bounds this LP too.
    limit = min(time_limit, time_left(problem.deadline))
    res = linprog(
        cost, A_ub=ub.matrix(ncol), b_ub=ub.rhs(), A_eq=eq.matrix(ncol), b_eq=eq.rhs(), bounds=bounds,
        method="highs", options={"time_limit": limit},
    )
    problem.stats.record("prefix-seed", time.perf_counter() - t0)
    if res.status == 1 and limit < time_limit:  # stopped by the planner's deadline: no verdict
        raise TimeLimitReached("the seed's slack LP was stopped at the time limit")
    if res.status != 0:
        return SeedPrefix(None, None, res.message, s_bar, epsilon)
    x = res.x
    slacks = x[csu(0) : csu(0) + K] + x[csv(0) : csv(0) + K] + x[csq(0) : csq(0) + K]
    k = zeroprefix(slacks, epsilon)
    return SeedPrefix(K - 1 if k is None else k, slacks, "optimal", s_bar, epsilon)


def seed_prefix_lemma(solver: Solver, *, growth: float = DEFAULT_GROWTH) -> Lemma:
    """The prefix clause with k* from Problem 5.4, confirmed by an LP (else the bisection's k*)."""
    from ltlplan.continuous.explain import prefix_lemma, prefix_system, trivial_lemma

    problem = solver.problem
    method = "prefix-seed"
    if solver.feasible(prefix_system(solver.K - 1), purpose=method):
        return trivial_lemma(solver, method)  # the path is feasible: the closure is to blame
    seed = seed_prefix(problem, solver.cells, growth=growth)
    if seed.k is None or solver.feasible(prefix_system(seed.k), purpose=method):
        problem.stats.count("seed_prefix_rejected")  # failed or unsound (numerics): use the sound k*
        return prefix_lemma(solver, method)
    if seed.k >= 0 and not solver.feasible(prefix_system(seed.k - 1), purpose=method):
        problem.stats.count("seed_prefix_not_earliest")  # sound but longer than needed
    return Lemma(tuple((t, solver.cells[t]) for t in range(seed.k + 2)), method=method)
