"""The LP of a candidate cell sequence and its subsystems.

For a candidate ``c_0 .. c_K`` (loop ``l`` or none) the constraints are

* ``CELL`` (step t): ``A_{c_t} P x_t <= b_{c_t} - δ_t``;
* ``SEG``  (transition t, one block per endpoint s = t, t+1, when
  ``c_t != c_{t+1}``): ``A_Q P x_s <= b_Q - δ_s`` — the segment-safe set of
  :mod:`ltlplan.continuous.transitions` (absent with ``samples_only``);
* the dynamics ``x_{t+1} = A x_t + B u_t`` and ``|u_t|_inf <= ū``;
* ``ARC`` (transition t, unless ``samples_only``, for robots whose path between
  samples is an arc, :mod:`ltlplan.world.paths`): each middle Bézier control
  point ``C x_t`` in the same convex set as the move's end points (the cell,
  or ``Q`` for a change of cell), so the whole arc stays there;
* the state bounds on ``x_1 .. x_K`` (``BOUND`` rows in the condensed form);
* ``CLOSE``: ``x_K = x_l`` for a lasso;
* ``x_0 = x̄``;

with ``δ_t = δ`` (the margin) on the *real* rows (faces on an obstacle, the
workspace's boundary or a change of labels: :func:`~ltlplan.continuous.problem.real_rows`)
of the steps :func:`tight_steps` marks, and 0 elsewhere: x_0 is given, a step
whose position the dynamics force is fixed by x_0 too, and for a lasso step K
is tightened exactly when its loop step is (``x_K = x_l``).
Inputs are split ``u = u^+ - u^-`` with ``0 <= u^± <= ū`` so that the effort
``Σ |u_t|_1`` is linear.  Two formulations hold these rows
(:mod:`ltlplan.continuous.formulations`): *condensed* (states eliminated) and
*sparse* (states as variables, ``DYN`` rows).

A :class:`System` is a subsystem, selected purely by row and column *bounds*
(a dropped row gets ``(-inf, inf)``, a dropped input is fixed at 0), so one
solver session re-solves many subsystems warm-started.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ltlplan.continuous.backends import FEASIBLE, SESSIONS, UNDECIDED, Outcome, TimeLimitReached, time_left
from ltlplan.continuous.problem import ContinuousProblem

DYN, CELL, SEG, CLOSE, BOUND, ARC = 0, 1, 2, 3, 4, 5
#: Fallbacks after which an "infeasible" verdict on a free-start subsystem is still
#: believed: a second run of the same dual simplex, cold or reseeded.
TRUSTED_RETRIES = frozenset({"cold", "reseeded"})
#: column kinds
XCOL, UCOL = 0, 1


@dataclass(frozen=True, eq=False)
class CandidateLp:
    """One assembled matrix for a candidate, with what each row and column means.

    Rows: ``kind`` (DYN/CELL/SEG/CLOSE/BOUND), ``step`` (the constrained
    sample; the transition for DYN; K for CLOSE), ``other`` (the other endpoint
    of a SEG row, the loop for CLOSE, else -1) and the untightened bounds
    ``lo <= row <= hi``.  Columns: ``col_kind`` (XCOL: a state ``x_t``;
    UCOL: an input ``u^±_t``), ``col_step`` (t), ``col_sign`` (±1 for inputs).
    ``start`` is the first step of the window the matrix was built for (the
    condensed form eliminates states from ``x_start`` on; the sparse form has
    every ``x_t`` and serves any window, ``start = None``).
    """

    cells: tuple[int, ...]
    loop: int | None
    n: int
    m: int
    start: int | None
    matrix: sp.csc_matrix
    kind: np.ndarray
    step: np.ndarray
    other: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    col_kind: np.ndarray
    col_step: np.ndarray
    col_sign: np.ndarray
    recover: object = field(repr=False)  # values -> (states (K+1, n) from x_start on, inputs (K, m))
    real: np.ndarray = field(default=None, repr=False)  # per row: a real boundary (gets the margin)
    tight: np.ndarray = field(default=None, repr=False)  # per step 0..K: its rows get the margin

    @property
    def K(self) -> int:
        """The bound (number of transitions)."""
        return len(self.cells) - 1

    @property
    def num_cols(self) -> int:
        return self.matrix.shape[1]


def tight_steps(problem: ContinuousProblem, K: int, loop: int | None) -> np.ndarray:
    """Which steps ``0..K`` get the margin: not 0, not a step whose position the dynamics force; K as its loop step."""
    steps = np.arange(K + 1) > problem.dynamics.forced_steps
    if loop is not None:
        steps[K] = steps[loop]
    return steps


def validate_candidate(problem: ContinuousProblem, cells, loop) -> tuple[tuple[int, ...], int | None]:
    """The candidate as ``(cells, loop)``, or an error naming what is wrong with it."""
    try:
        cells = tuple(int(c) for c in cells)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"candidate: cells must be integers, got {cells!r}") from exc
    if not cells:
        raise ValueError("candidate: at least one cell (step 0) is needed")
    N = problem.num_cells
    for t, c in enumerate(cells):
        if not 0 <= c < N:
            raise ValueError(f"candidate: step {t} names cell {c}, but the cells are 0..{N - 1}")
    for t in range(len(cells) - 1):
        i, j = cells[t], cells[t + 1]
        if i != j and (min(i, j), max(i, j)) not in problem.transitions:
            raise ValueError(f"candidate: step {t} -> {t + 1} moves between cells {i} and {j}, which are not adjacent")
    K = len(cells) - 1
    if loop is not None:
        loop = int(loop)
        if not 0 <= loop < K:
            raise ValueError(f"candidate: loop {loop} must be in 0..{K - 1} (bound {K})")
        if cells[K] != cells[loop]:
            raise ValueError(f"candidate: a lasso needs cells[{K}] == cells[{loop}], got {cells[K]} and {cells[loop]}")
    return cells, loop


@dataclass(frozen=True)
class System:
    """A subsystem of a candidate's LP.

    ``groups``: the steps whose cell constraints are present (the SEG rows of a
    transition are present iff both endpoints are); ``use_x0``: ``x_0 = x̄``
    (else the window starts free at the first group, within the state bounds);
    ``closure``: the lasso's ``x_K = x_l``; ``tightened``: rows of steps
    ``>= 1`` tightened by the margin (the shift-invariant systems use the exact
    rows everywhere, so that step 0, which is never tightened, is no exception).

    The *window* ``[start, horizon]`` holds the dynamics and state bounds:
    ``horizon = K`` with the closure, else the last group; ``start = 0`` with
    ``x0``, else the first group (or the loop).
    """

    groups: frozenset[int]
    use_x0: bool = True
    closure: bool = False
    tightened: bool = True

    def window(self, K: int, loop: int | None) -> tuple[int, int]:
        marks = set(self.groups)
        if self.closure:
            marks |= {loop, K}
        if not marks:
            return 0, 0
        return (0 if self.use_x0 else min(marks)), max(marks)


class _Layout:
    """Per-matrix masks that :func:`system_bounds` reuses on every solve."""

    def __init__(self, lp: CandidateLp) -> None:
        kind, step = lp.kind, lp.step
        self.dyn, self.cell, self.seg, self.arc = kind == DYN, kind == CELL, kind == SEG, kind == ARC
        self.close, self.bound = kind == CLOSE, kind == BOUND
        self.seg_other = np.maximum(lp.other, 0)
        self.tight = (self.cell | self.seg | self.arc) & lp.real & lp.tight[step]
        self.xs = lp.col_kind == XCOL
        self.us = lp.col_kind == UCOL
        coord = np.zeros(lp.num_cols, dtype=int)
        coord[self.xs] = np.arange(self.xs.sum()) % lp.n  # state columns come in blocks of n, in order
        self.coord = coord
        self.transposed = lp.matrix.T.tocsr()


def layout(lp: CandidateLp) -> _Layout:
    """The cached :class:`_Layout` of ``lp``."""
    cached = lp.__dict__.get("_layout")
    if cached is None:
        cached = _Layout(lp)
        object.__setattr__(lp, "_layout", cached)
    return cached


def system_bounds(lp: CandidateLp, problem: ContinuousProblem, system: System):
    """Row and column bounds ``(row_lo, row_hi, col_lo, col_hi)`` that select ``system`` in ``lp``."""
    dyn = problem.dynamics
    L = layout(lp)
    start, horizon = system.window(lp.K, lp.loop)
    if lp.start is not None and lp.start != start:
        raise ValueError(f"this matrix is built for windows starting at {lp.start}, not {start}")
    present = np.zeros(lp.K + 1, dtype=bool)
    present[list(system.groups)] = True
    step = lp.step
    active = present[step] & (L.cell | ((L.seg | L.arc) & present[L.seg_other]))
    active |= L.dyn & (step >= start) & (step < horizon)
    active |= L.bound & (step > start) & (step <= horizon)
    if system.closure:
        active |= L.close
    hi = lp.hi - problem.margin * L.tight if system.tightened else lp.hi
    row_lo = np.where(active, lp.lo, -np.inf)
    row_hi = np.where(active, hi, np.inf)

    col_lo = np.full(lp.num_cols, -np.inf)
    col_hi = np.full(lp.num_cols, np.inf)
    inside = L.xs & (lp.col_step >= start) & (lp.col_step <= horizon)
    col_lo[inside], col_hi[inside] = dyn.lower[L.coord[inside]], dyn.upper[L.coord[inside]]
    if system.use_x0:
        first = L.xs & (lp.col_step == 0)
        col_lo[first] = col_hi[first] = dyn.x0[L.coord[first]]
    col_lo[L.us] = 0.0  # outside the window an input is fixed at 0 (its rows are dropped)
    col_hi[L.us] = np.where((lp.col_step[L.us] >= start) & (lp.col_step[L.us] < horizon), dyn.u_max, 0.0)
    return row_lo, row_hi, col_lo, col_hi


def effort_cost(lp: CandidateLp) -> np.ndarray:
    """The cost vector of ``Σ_t |u_t|_1`` (1 on every ``u^±`` column)."""
    return (lp.col_kind == UCOL).astype(float)


class Solver:
    """A candidate's LP with back-end sessions: solves any :class:`System` of it, counting in the problem's stats."""

    def __init__(self, problem: ContinuousProblem, cells, loop=None) -> None:
        from ltlplan.continuous.formulations import assemble

        self.problem = problem
        self.cells, self.loop = validate_candidate(problem, cells, loop)
        self._assemble = assemble
        self._lps: dict[int | None, CandidateLp] = {}
        self._sessions: dict[int | None, object] = {}
        self._memo: dict[System, bool] = {}
        self.lp = self.lp_for(0)

    @classmethod
    def of(cls, problem: ContinuousProblem, cells, loop=None) -> "Solver":
        """The solver of this candidate, reusing the problem's last one when it is the same candidate.

        ``explain`` usually follows ``check`` on the same candidate: it then
        starts from the same model, warm basis and known verdict.
        """
        key = (tuple(int(c) for c in cells), None if loop is None else int(loop))
        last = problem._cache.get("solver")
        if last is not None and (last.cells, last.loop) == key:
            return last
        solver = cls(problem, cells, loop)
        problem._cache["solver"] = solver
        return solver

    @property
    def K(self) -> int:
        return len(self.cells) - 1

    def lp_for(self, start: int) -> CandidateLp:
        """The matrix serving windows that start at ``start``."""
        if self.problem.formulation == "sparse":
            start = None
        if start not in self._lps:
            self._lps[start] = self._assemble(self.problem, self.cells, self.loop, start=start)
        return self._lps[start]

    def _session(self, lp: CandidateLp):
        if lp.start not in self._sessions:
            self._sessions[lp.start] = SESSIONS[self.problem.solver](lp.matrix, presolve=lp.start is None)
        return self._sessions[lp.start]

    def solve(self, system: System, *, purpose: str, cost=None, want_ray: bool = False) -> tuple[Outcome, CandidateLp]:
        """Solve ``system`` (with cost ``cost``) and record it under ``purpose``; also returns the matrix used.

        Raises :class:`~ltlplan.continuous.backends.TimeLimitReached` when the
        problem's deadline (:meth:`ContinuousProblem.set_deadline`) passes first.
        """
        deadline = self.problem.deadline
        try:
            time_left(deadline)  # before assembling: a new matrix can cost more than the solve
            lp = self.lp_for(system.window(self.K, self.loop)[0])
            bounds = system_bounds(lp, self.problem, system)
            # Free-start verdicts from the fallbacks are not believed (below): do not pay for them.
            out = self._session(lp).solve(bounds, None if cost is None else cost(lp), want_ray=want_ray,
                                          deadline=deadline, fallbacks=system.use_x0)
        except TimeLimitReached:
            self.problem.stats.count("time_limit_reached")
            raise
        self.problem.stats.record(purpose, out.seconds)
        for retry in out.retries:
            self.problem.stats.count(f"retry_{retry}")
        if out.status == UNDECIDED or (not out.feasible and not system.use_x0 and not set(out.retries) <= TRUSTED_RETRIES):
            # A free-start subsystem (no x0, no state bounds on hidden states) can be
            # ill-conditioned beyond repair (observability matrices with condition numbers
            # of 1e34+ at n = 50), and the fallbacks' "infeasible" there was measured wrong
            # against a reseeded dual simplex. No lemma may rest on it: count it feasible.
            self.problem.stats.count("free_start_untrusted")
            out = Outcome(FEASIBLE, None, None, out.seconds, out.retries)
        self._memo[system] = out.feasible
        return out, lp

    def feasible(self, system: System, *, purpose: str) -> bool:
        """Whether ``system`` is feasible (each distinct system is solved once)."""
        if system not in self._memo:
            self.solve(system, purpose=purpose)
        return self._memo[system]


@dataclass(frozen=True)
class Support:
    """What a Farkas ray of a subsystem touches: cell groups, the last step, the closure, ``x0``."""

    groups: frozenset[int]
    last_step: int
    closure: bool
    x0: bool


def ray_support(lp: CandidateLp, ray: np.ndarray | None, *, rel_tol: float = 1e-9) -> Support | None:
    """The rows and column bounds a dual ray (Farkas certificate) uses, or None for a useless ray.

    A ray ``y`` certifies infeasibility through the rows with ``y_r != 0`` and
    the column bounds with ``(M^T y)_j != 0``; the subsystem made of exactly
    those is infeasible, so it bounds where the infeasibility can lie.  It is
    only a *hint*: callers confirm every claim with an LP.
    """
    if ray is None or len(ray) != lp.matrix.shape[0] or not np.all(np.isfinite(ray)):
        return None
    scale = float(np.max(np.abs(ray))) if len(ray) else 0.0
    if scale == 0.0:
        return None
    used = np.abs(ray) > rel_tol * scale
    cols = np.abs(layout(lp).transposed @ ray) > rel_tol * scale
    kind, step, other = lp.kind[used], lp.step[used], lp.other[used]
    seg = (kind == SEG) | (kind == ARC)
    groups = set(step[(kind == CELL) | seg].tolist()) | set(other[seg].tolist())
    last = [0]
    last += (step[kind == DYN] + 1).tolist() + step[(kind == CELL) | (kind == BOUND)].tolist()
    last += np.maximum(step[seg], other[seg]).tolist()
    if np.any(kind == CLOSE):
        last.append(lp.K)
    ucols = cols & (lp.col_kind == UCOL)
    last += (lp.col_step[ucols] + 1).tolist() + lp.col_step[cols & (lp.col_kind == XCOL)].tolist()
    x0 = bool(np.any(cols & (lp.col_kind == XCOL) & (lp.col_step == 0)))
    return Support(frozenset(int(g) for g in groups), int(max(last)), bool(np.any(kind == CLOSE)), x0)
