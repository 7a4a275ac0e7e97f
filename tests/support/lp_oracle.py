"""An independent feasibility oracle for candidate cell sequences, written from the math.

It shares no code with :mod:`ltlplan.continuous`: the LP is assembled here, dense, and
solved with ``scipy.optimize.linprog(method="highs")``.  For a candidate ``c_0 .. c_K``
(loop ``l`` or none) of a robot ``x_{t+1} = A x_t + B u_t`` with position ``p = P x``:

* variables ``x_s .. x_e`` and ``u_s .. u_{e-1}`` over a *window* ``[s, e]``;
* ``x_s = x0`` when ``use_x0`` (then ``s = 0``);
* ``x_{t+1} = A x_t + B u_t``, ``|u_t|_inf <= u_max``, the state bounds on every ``x_t``;
* CELL (each present step t): ``A_c P x_t <= b_c - m_t``;
* SEG (each transition t with both endpoints present and ``c_t != c_{t+1}``): both
  ``P x_t`` and ``P x_{t+1}`` in ``Q_ij = (rows of i but the shared row) ∩ (rows of j but
  its negation)``, each row tightened by ``m_t`` / ``m_{t+1}``.  ``Q_ij`` lies in
  ``cell_i ∪ cell_j`` (a point violating the shared row of i satisfies its negation in j),
  and it is convex, so the chord between the two samples stays in the two cells;
* CLOSE (a lasso): ``x_K = x_l``;
* STAY (``end="stay"``): some ``u`` with ``x_K = A x_K + B u`` and ``|u|_inf <= u_max``
  (the plan semantics' end condition for a loop-free plan: an equilibrium that can be held).

``m_t`` is the ``margin`` at the *tightened* steps: every present step except step 0 when
x0 is used (x0 is given; it cannot move away from a boundary).  The window is
``[0 if use_x0 else min(marks), max(marks)]`` with marks the present steps, plus ``l`` and
``K`` with the closure, plus ``K`` with the stay end.

:func:`robustness` answers a finer question: the largest uniform margin ``r`` (negative:
the smallest relaxation) with which the candidate is feasible; ``-inf`` when even a
relaxation of every row by ``cap`` does not help (the dynamics, inputs, state bounds or the
closure alone are infeasible).  It tells a genuinely infeasible candidate (``r < 0``) from
one that is feasible only on a boundary (``r ≈ 0``).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Iterable, Iterator, Mapping, Sequence

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

#: Rows of two cells are one hyperplane when they are opposite up to this (unit rows; offsets relative).
ROW_MATCH = 1e-8


@dataclass(frozen=True)
class OracleResult:
    """``feasible`` and, when feasible, the states ``(e - s + 1, n)`` from ``start`` and inputs ``(e - s, m)``."""

    feasible: bool
    start: int
    states: np.ndarray | None = None
    inputs: np.ndarray | None = None
    value: float | None = None  # the robustness r of robustness()


def cells_of(cells_or_graph) -> list:
    """The cells indexed by id, from a list of cells or a :class:`~ltlplan.abstraction.CellGraph`."""
    return list(getattr(cells_or_graph, "cells", cells_or_graph))


def edges_of(cells_or_graph, edges=None) -> list[tuple[int, int]]:
    """The adjacency pairs: ``edges`` if given, else the graph's edges."""
    if edges is not None:
        return [(int(i), int(j)) for i, j in edges]
    return [(int(i), int(j)) for i, j in cells_or_graph.edges]


def shared_rows(ci, cj) -> list[tuple[int, int]]:
    """Every ``(h, h')`` with row h' of cell j the negation of row h of cell i (``a' = -a``, ``b' = -b``)."""
    out = []
    for h in range(len(ci.b)):
        for hp in range(len(cj.b)):
            if np.max(np.abs(ci.A[h] + cj.A[hp])) <= ROW_MATCH and abs(ci.b[h] + cj.b[hp]) <= ROW_MATCH * max(1.0, abs(ci.b[h])):
                out.append((h, hp))
    return out


def segment_sets(ci, cj) -> list[tuple[np.ndarray, np.ndarray]]:
    """The candidate sets ``Q_ij`` as ``(A, b)``: one per shared hyperplane, or ``cell_i ∩ cell_j`` if none.

    Several shared hyperplanes are possible only for cells touching in lower-dimensional
    pieces; every choice is sound, and the oracle accepts a move if any choice admits it.
    """
    pairs = shared_rows(ci, cj)
    if not pairs:
        return [(np.vstack([ci.A, cj.A]), np.concatenate([ci.b, cj.b]))]
    sets = []
    for h, hp in pairs:
        A = np.vstack([np.delete(ci.A, h, axis=0), np.delete(cj.A, hp, axis=0)])
        b = np.concatenate([np.delete(ci.b, h), np.delete(cj.b, hp)])
        sets.append((A, b))
    return sets


def _robot_arrays(robot):
    A = np.asarray(robot.A, float)
    B = np.asarray(robot.B, float)
    P = np.zeros((len(robot.position), A.shape[0]))
    for r, i in enumerate(robot.position):
        P[r, i] = 1.0
    bounds = None if getattr(robot, "state_bounds", None) is None else np.asarray(robot.state_bounds, float)
    return A, B, P, np.asarray(robot.x0, float), float(robot.u_max), bounds


def _solve(robot, cells, seq, loop, steps, use_x0, end, margin, robust, cap, seg_choice, segments, eq_tol=0.0):
    """Assemble and solve one LP; ``robust``: maximise the uniform margin variable r in [-cap, cap]."""
    A, B, P, x0, umax, sbounds = _robot_arrays(robot)
    n, m = B.shape
    K = len(seq) - 1
    steps = set(range(K + 1)) if steps is None else set(steps)
    marks = set(steps)
    if loop is not None:
        marks |= {loop, K}
    if end == "stay":
        marks.add(K)
    if not marks:
        marks = {0}
    s = 0 if use_x0 else min(marks)
    e = max(marks)
    T = e - s  # transitions in the window
    nx, nu = (T + 1) * n, T * m
    extra = 1 if end == "stay" else 0
    nr = 1 if robust else 0
    nv = nx + nu + extra * m + nr

    def xcol(t):
        return (t - s) * n

    def ucol(t):
        return nx + (t - s) * m

    ustay = nx + nu
    rcol = nv - 1
    Aeq, beq = [], []
    for t in range(s, e):  # dynamics
        row = np.zeros((n, nv))
        row[:, xcol(t + 1):xcol(t + 1) + n] = np.eye(n)
        row[:, xcol(t):xcol(t) + n] -= A
        row[:, ucol(t):ucol(t) + m] = -B
        Aeq.append(row)
        beq.append(np.zeros(n))
    if use_x0:
        row = np.zeros((n, nv))
        row[:, xcol(0):xcol(0) + n] = np.eye(n)
        Aeq.append(row)
        beq.append(x0)
    if loop is not None:
        row = np.zeros((n, nv))
        row[:, xcol(K):xcol(K) + n] = np.eye(n)
        row[:, xcol(loop):xcol(loop) + n] -= np.eye(n)
        Aeq.append(row)
        beq.append(np.zeros(n))
    if end == "stay":
        row = np.zeros((n, nv))
        row[:, xcol(K):xcol(K) + n] = np.eye(n) - A
        row[:, ustay:ustay + m] = -B
        Aeq.append(row)
        beq.append(np.zeros(n))

    Aub, bub = [], []

    def tightened(t):
        return not (use_x0 and t == 0)

    def add_rows(t, Ar, br):
        rows = np.zeros((len(br), nv))
        rows[:, xcol(t):xcol(t) + n] = Ar @ P
        rhs = np.array(br, float)
        if tightened(t):
            if robust:
                rows[:, rcol] = 1.0
            else:
                rhs = rhs - margin
        Aub.append(rows)
        bub.append(rhs)

    for t in sorted(steps):
        if s <= t <= e:
            c = cells[seq[t]]
            add_rows(t, c.A, c.b)
    k = 0
    for t in range(K if segments else 0):
        if t in steps and t + 1 in steps and seq[t] != seq[t + 1]:
            QA, Qb = seg_choice[k]
            k += 1
            add_rows(t, QA, Qb)
            add_rows(t + 1, QA, Qb)

    bounds = []
    for t in range(s, e + 1):
        for i in range(n):
            if sbounds is None:
                bounds.append((None, None))
            else:
                lo, hi = sbounds[i]
                bounds.append((None if not np.isfinite(lo) else lo, None if not np.isfinite(hi) else hi))
    bounds += [(-umax, umax)] * (nu + extra * m)
    if robust:
        bounds.append((-cap, cap))
    c = np.zeros(nv)
    if robust:
        c[rcol] = -1.0
    if eq_tol > 0 and Aeq:  # equalities within +-eq_tol: what a solver with that tolerance accepts
        E, e_ = np.vstack(Aeq), np.concatenate(beq)
        Aub += [E, -E]
        bub += [e_ + eq_tol, -e_ + eq_tol]
        Aeq, beq = [], []
    res = linprog(
        c,
        A_ub=np.vstack(Aub) if Aub else None,
        b_ub=np.concatenate(bub) if bub else None,
        A_eq=np.vstack(Aeq) if Aeq else None,
        b_eq=np.concatenate(beq) if beq else None,
        bounds=bounds,
        method="highs",
    )
    if res.status == 2:
        return OracleResult(False, s, value=-np.inf if robust else None)
    if res.status != 0:
        raise RuntimeError(f"lp_oracle: linprog failed ({res.status}: {res.message}) on {seq}, loop {loop}")
    X = res.x[:nx].reshape(T + 1, n)
    U = res.x[nx:nx + nu].reshape(T, m)
    value = float(res.x[rcol]) if robust else None
    ok = (value >= 0) if robust else True
    return OracleResult(ok, s, X, U, value)


def _seg_choices(cells, seq, steps, segments=True):
    K = len(seq) - 1
    steps = set(range(K + 1)) if steps is None else set(steps)
    options = [segment_sets(cells[seq[t]], cells[seq[t + 1]])
               for t in range(K if segments else 0) if t in steps and t + 1 in steps and seq[t] != seq[t + 1]]
    return product(*options)


def _normalise(seq, steps):
    """``seq`` as a tuple indexed by step; a mapping ``{step: cell}`` makes its keys the present steps.

    Absent steps get a placeholder cell that no constraint reads.
    """
    if isinstance(seq, Mapping):
        full = tuple(int(seq.get(t, -1)) for t in range(max(seq) + 1))
        return full, set(seq) if steps is None else set(steps)
    return tuple(int(c) for c in seq), steps


def feasible(robot, cells, seq, loop=None, *, steps=None, use_x0=True, end=None, margin=0.0, segments=True) -> OracleResult:
    """Is the candidate ``seq`` (cells ``c_0..c_K``, or a mapping ``{step: cell}`` of the present steps) feasible?

    ``cells``: the cells by id (or an abstraction graph); ``steps``: the steps whose cell
    (and segment) constraints are present (default all); ``use_x0``: fix ``x_0 = x0``;
    ``end``: None or ``"stay"``; ``margin``: tighten the rows of every step but a given x0;
    ``segments=False``: no SEG rows (the seed's samples-only semantics).
    """
    cells = cells_of(cells)
    seq, steps = _normalise(seq, steps)
    last = None
    for choice in _seg_choices(cells, seq, steps, segments):
        last = _solve(robot, cells, seq, loop, steps, use_x0, end, margin, False, 0.0, choice, segments)
        if last.feasible:
            return last
    return last


def robustness(robot, cells, seq, loop=None, *, steps=None, use_x0=True, end=None, cap=1.0, segments=True,
               eq_tol=0.0) -> float:
    """The largest uniform margin r in ``[-cap, cap]`` of every tightened row with which the candidate is feasible.

    ``r > 0``: feasible with clearance r; ``r < 0``: infeasible, and relaxing every row by
    ``|r|`` makes it feasible; ``-inf``: infeasible even relaxed by ``cap`` (the equalities —
    x0, dynamics, closure, stay — with inputs and state bounds are).  ``eq_tol > 0`` accepts
    every equality within that absolute residual, as a solver with that tolerance would.
    """
    cells = cells_of(cells)
    seq, steps = _normalise(seq, steps)
    best = -np.inf
    for choice in _seg_choices(cells, seq, steps, segments):
        best = max(best, _solve(robot, cells, seq, loop, steps, use_x0, end, 0.0, True, cap, choice, segments,
                                eq_tol).value)
    return best


def holdable(robot, x) -> bool:
    """Whether some admissible input keeps the state x where it is: ``x = A x + B u``, ``|u|_inf <= u_max``."""
    A, B, _, _, umax, _ = _robot_arrays(robot)
    n, m = B.shape
    res = linprog(np.zeros(m), A_eq=B, b_eq=np.asarray(x, float) - A @ np.asarray(x, float),
                  bounds=[(-umax, umax)] * m, method="highs")
    return res.status == 0


# -- brute-force enumeration ----------------------------------------------------------------------


def neighbours(num_cells: int, edges: Iterable[tuple[int, int]]) -> dict[int, list[int]]:
    """Each cell's successors: itself (a stay) and its adjacent cells."""
    nb = {i: {i} for i in range(num_cells)}
    for i, j in edges:
        nb[i].add(j)
        nb[j].add(i)
    return {i: sorted(v) for i, v in nb.items()}


def sequences(num_cells: int, edges, starts: Sequence[int], max_bound: int) -> Iterator[tuple[int, ...]]:
    """Every cell sequence ``c_0..c_K`` with ``K <= max_bound``, ``c_0`` in ``starts``, each step a stay or an edge."""
    nb = neighbours(num_cells, edges)
    stack = [(c,) for c in sorted(set(starts), reverse=True)]
    while stack:
        path = stack.pop()
        yield path
        if len(path) - 1 < max_bound:
            stack.extend(path + (j,) for j in reversed(nb[path[-1]]))


def lassos(num_cells: int, edges, starts: Sequence[int], max_bound: int) -> Iterator[tuple[tuple[int, ...], int]]:
    """Every ``(cells, l)`` with ``cells`` from :func:`sequences`, ``K >= 1`` and ``cells[l] == cells[K]``, ``l < K``."""
    for path in sequences(num_cells, edges, starts, max_bound):
        K = len(path) - 1
        for l in range(K):
            if path[l] == path[K]:
                yield path, l


def candidates(num_cells: int, edges, starts: Sequence[int], max_bound: int) -> Iterator[tuple[tuple[int, ...], int | None]]:
    """Every loop-free ``(cells, None)`` and every lasso ``(cells, l)`` up to ``max_bound``."""
    for path in sequences(num_cells, edges, starts, max_bound):
        yield path, None
        K = len(path) - 1
        for l in range(K):
            if path[l] == path[K]:
                yield path, l


def random_lp(seed: int, feasible: bool, *, rows: int = 12, cols: int = 6):
    """``(M, (row_lo, row_hi, col_lo, col_hi))``: ``M x <= hi`` with box columns; a point planted, or two rows contradict."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(rows, cols))
    x = rng.uniform(-1, 1, size=cols)
    hi = M @ x + rng.uniform(0.1, 1.0, size=rows)
    if not feasible:  # row 1 = -row 0, with right-hand sides that leave no room between them
        M[1] = -M[0]
        hi[1] = -hi[0] - 1.0
    lo = np.full(rows, -np.inf)
    return sp.csc_matrix(M), (lo, hi, np.full(cols, -2.0), np.full(cols, 2.0))


def linprog_feasible(matrix, bounds) -> bool:
    """Whether ``row_lo <= M x <= row_hi, col_lo <= x <= col_hi`` has a point, by ``linprog`` (finite row bounds only)."""
    row_lo, row_hi, col_lo, col_hi = bounds
    M = matrix.toarray()
    up, down = np.isfinite(row_hi), np.isfinite(row_lo)
    A_ub = np.vstack([M[up], -M[down]])
    b_ub = np.concatenate([row_hi[up], -row_lo[down]])
    res = linprog(np.zeros(M.shape[1]), A_ub=A_ub, b_ub=b_ub, bounds=np.column_stack([col_lo, col_hi]), method="highs")
    if res.status not in (0, 2):
        raise AssertionError(f"the oracle LP was not decided: {res.message}")
    return res.status == 0
