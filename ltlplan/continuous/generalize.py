"""Lemma generalization by time dilation: the neighbours of a core in time, each proven by one LP.

An irreducible core (:func:`~ltlplan.continuous.explain.core_lemma`) says
"``c_{t_1} = a_1, …, c_{t_m} = a_m`` is infeasible".  The search then tends
to propose the same cells at slightly different times — the robot one step
later here, one step earlier there — and each of those costs a full round:
a SAT call, the candidate's LP, and a deletion filter of ~|core| LPs.  Such
*time variants* of a core are often infeasible for the same reason, so we ask
directly.  For a time vector ``τ' = (t'_1 < … < t'_m)`` the literal set
``{(t'_i, a_i)}`` defines an LP on its own — the subsystem of
:mod:`ltlplan.continuous.explain` with exactly these cell groups: the dynamics,
input and state bounds on the window, the cell rows of the m literals, the
segment rows between literals at consecutive steps, and ``x_0 = x̄`` for a
core that used it.  It is solved on a *witness candidate*: any cell sequence
through the literals along the cell graph (its other steps carry no rows in
the subsystem, so which one does not matter).  If it is infeasible, the
variant is a sound lemma with the original's scope:

* a core that used ``x_0``: the variant holds at every bound ``>= t'_m``;
* a shift-invariant core (no ``x_0``): only the gaps ``t'_{i+1} - t'_i`` matter,
  and the variant holds at every shift.

Exploration is breadth first on the lattice of time vectors, one literal moved
by one step at a time, expanding only from infeasible variants, so it covers
the connected infeasible region around the core and stops at its feasible
boundary.  Variants that the cell graph cannot realise at all (two literals
further apart in hops than in steps, or the first literal out of reach from
the start) need no lemma: the SAT encoding already excludes them; they are
passed through without an LP.  Two limits keep the cost amortized: at most
``budget`` LPs (the planner passes what explaining the candidate itself cost,
so generalization at most doubles the LP work per candidate), and variants
must fit the current bound (wider ones are found when the bound gets there).
Lasso-closure lemmas are bound- and loop-specific and are not generalized.
"""

from __future__ import annotations

from collections import deque

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import shortest_path

from ltlplan.continuous.lemma import Lemma
from ltlplan.continuous.lp import CandidateSolver, System
from ltlplan.continuous.session import LpSession

#: Steps a new witness candidate extends past its last literal.
WITNESS_SLACK = 3


def _hops_from(session: LpSession, source: int) -> tuple[np.ndarray, np.ndarray]:
    """``(dist, pred)``: hop distances from ``source`` in the cell graph (inf if unreachable) and predecessors.

    Kept in the session's ``hop_tables`` (one search per source cell and run).
    """
    cache = session.hop_tables
    if source not in cache:
        problem = session.problem
        edges = np.array(list(problem.transitions), dtype=np.int64).reshape(-1, 2)
        N = problem.num_cells
        graph = sp.csr_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(N, N))
        cache[source] = shortest_path(graph, directed=False, unweighted=True, indices=source, return_predecessors=True)
    return cache[source]


def cell_path(session: LpSession, a: int, b: int) -> list[int] | None:
    """A shortest path of cells from ``a`` to ``b`` (both included) in the run's cell graph, or None if there is none."""
    dist, pred = _hops_from(session, b)
    if not np.isfinite(dist[a]):
        return None
    path = [a]
    while path[-1] != b:
        path.append(int(pred[path[-1]]))  # the search from b: each predecessor is one hop closer to b
    return path


def _leg(session: LpSession, a: int, b: int, steps: int) -> list[int] | None:
    """Cells for the ``steps`` steps after ``a`` ending in ``b``: a shortest path with the slack split around it.

    Half of the spare steps hold ``a``, half hold ``b``, so that the same
    witness serves the variants that move either literal a little.
    """
    path = cell_path(session, a, b)
    if path is None or len(path) - 1 > steps:
        return None
    if a == b:
        return [a] * steps
    slack = steps - (len(path) - 1)
    return [a] * (slack - slack // 2) + path[1:-1] + [b] * (slack // 2 + 1)


def witness_cells(session: LpSession, literals, start: int | None = None, *, length: int = 0) -> tuple[int, ...] | None:
    """A cell sequence through every literal ``(t, a)`` (``c_t = a``), or None if the cell graph cannot realise it.

    The sequence covers steps ``0..max(t_m, length - 1)`` (it holds the last
    literal's cell after it).  With ``start`` (a core that used ``x_0``: the
    candidate's start cell) it starts there, and a literal at step 0 must name
    that cell; without, the first literal must be at step 0.
    """
    lits = sorted(literals)
    if start is None:
        if lits[0][0] != 0:
            raise ValueError("witness_cells: without a start cell the first literal must be at step 0")
        seq, at, rest = [lits[0][1]], 0, lits[1:]
    elif lits[0][0] == 0:
        if lits[0][1] != start:
            return None
        seq, at, rest = [start], 0, lits[1:]
    else:
        seq, at, rest = [start], 0, lits
    for t, a in rest:
        leg = _leg(session, seq[-1], a, t - at)
        if leg is None:
            return None
        seq += leg
        at = t
    seq += [seq[-1]] * max(0, length - len(seq))
    return tuple(seq)


class _Witnesses:
    """Solvers of witness candidates, reused for every variant whose literals they carry (warm-started)."""

    def __init__(self, first: CandidateSolver, offset: int, *, shiftable: bool, start_cell: int, bound: int) -> None:
        self.session, self.shiftable, self.start_cell, self.bound = first.session, shiftable, start_cell, bound
        self.solvers: list[tuple[CandidateSolver, int]] = [(first, offset)]

    def system(self, lits) -> tuple[CandidateSolver, System] | None:
        """A solver and the subsystem of it that is exactly ``lits``'s LP; None if the cell graph cannot realise ``lits``."""
        for solver, offset in self.solvers:
            if lits[-1][0] + offset <= solver.K and all(solver.cells[t + offset] == a for t, a in lits):
                return solver, self._system(lits, offset)
        # A few steps past the last literal serve the variants that move it later; more would
        # only enlarge every LP solved on this witness (its columns stay in the model).
        length = min(self.bound, lits[-1][0] + WITNESS_SLACK) + 1
        cells = witness_cells(self.session, lits, None if self.shiftable else self.start_cell, length=length)
        if cells is None:
            return None
        solver = CandidateSolver(self.session, cells)
        self.solvers.append((solver, 0))
        return solver, self._system(lits, 0)

    def _system(self, lits, offset: int) -> System:
        steps = frozenset(t + offset for t, _ in lits)
        return System(steps, use_x0=not self.shiftable, tightened=not self.shiftable)


def _variants(times: tuple[int, ...], shiftable: bool) -> list[tuple[int, ...]]:
    """The time vectors one literal-step away from ``times``: strictly increasing, ``>= 0``, no repeats.

    Shift-invariant vectors are kept normalised (first time 0): moving their
    first literal by ``d`` is moving all the others by ``-d``.
    """
    m = len(times)
    out = []
    for i in range(1 if shiftable else 0, m):
        for d in (-1, 1):
            t = times[i] + d
            if t >= 0 and (i == 0 or t > times[i - 1]) and (i + 1 == m or t < times[i + 1]):
                out.append(times[:i] + (t,) + times[i + 1 :])
    if shiftable and m > 1:
        for d in (-1, 1):
            if times[1] - d >= 1:
                out.append((0,) + tuple(t - d for t in times[1:]))
    return list(dict.fromkeys(out))


def generalize(lemma: Lemma, solver: CandidateSolver, *, budget: int, purpose: str = "generalize") -> list[Lemma]:
    """Infeasible time variants of ``lemma`` (not ``lemma`` itself), found with at most ``budget`` LPs.

    ``lemma`` is a core of the candidate of ``solver`` (its bound K limits the
    variants' extent; its start cell and matrix serve the first variants).
    Every returned lemma is proven infeasible by its own LP.
    """
    if lemma.loop is not None or budget <= 0 or not lemma.literals:
        return []
    shiftable = lemma.shiftable
    offset = lemma.literals[0][0] if shiftable else 0
    cells = tuple(c for _, c in lemma.literals)
    times0 = tuple(t - offset for t, _ in lemma.literals)
    witnesses = _Witnesses(solver, offset, shiftable=shiftable, start_cell=solver.cells[0], bound=solver.K)
    seen = {times0}
    queue = deque([times0])
    found: list[Lemma] = []
    spent = 0
    while queue and spent < budget:
        times = queue.popleft()
        for v in _variants(times, shiftable):
            if v in seen or v[-1] > solver.K:
                continue
            seen.add(v)
            lits = tuple(zip(v, cells))
            hit = witnesses.system(lits)
            if hit is None:
                continue  # the cell graph cannot realise it: the SAT encoding already excludes it
            if spent >= budget:
                break
            spent += 1
            witness, system = hit
            if not witness.feasible(system, purpose=purpose):
                found.append(Lemma(lits, shiftable=shiftable, method=lemma.method + "+dilated"))
                queue.append(v)
    return found
