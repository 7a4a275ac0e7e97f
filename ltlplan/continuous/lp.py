"""Solving a candidate's LP (:mod:`ltlplan.continuous.candidate`) and its subsystems.

A :class:`System` is a subsystem, selected purely by row and column *bounds*
(a dropped row gets ``(-inf, inf)``, a dropped input is fixed at 0), so one
HiGHS session re-solves many subsystems warm-started.  A
:class:`CandidateSolver` holds a candidate's matrices and sessions and solves
any of its systems, counting every solve in the run's
:class:`~ltlplan.continuous.session.LpSession`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlplan.continuous.backends import FEASIBLE, UNDECIDED, HighsSession, Outcome, time_left
from ltlplan.continuous.candidate import ARC, BOUND, CELL, CLOSE, DYN, SEG, UCOL, XCOL, CandidateLp, validate_candidate
from ltlplan.continuous.formulations import assemble
from ltlplan.continuous.problem import ContinuousProblem
from ltlplan.continuous.session import LpSession
from ltlplan.errors import TimeLimitReached

#: Fallbacks after which an "infeasible" verdict on a free-start subsystem is still
#: believed: a second run of the same dual simplex, cold or reseeded.
TRUSTED_RETRIES = frozenset({"cold", "reseeded"})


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
        """``(start, horizon)`` of this system in a candidate of bound ``K`` with ``loop``."""
        marks = set(self.groups)
        if self.closure:
            marks |= {loop, K}
        if not marks:
            return 0, 0
        return (0 if self.use_x0 else min(marks)), max(marks)


def system_bounds(lp: CandidateLp, problem: ContinuousProblem, system: System):
    """Row and column bounds ``(row_lo, row_hi, col_lo, col_hi)`` that select ``system`` in ``lp``."""
    robot, arrays = problem.robot, problem.arrays
    L = lp.layout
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
    hi = lp.hi - problem.margin * L.tight - L.label_extra if system.tightened else lp.hi
    row_lo = np.where(active, lp.lo, -np.inf)
    row_hi = np.where(active, hi, np.inf)

    col_lo = np.full(lp.num_cols, -np.inf)
    col_hi = np.full(lp.num_cols, np.inf)
    inside = L.xs & (lp.col_step >= start) & (lp.col_step <= horizon)
    col_lo[inside], col_hi[inside] = arrays.lower[L.coord[inside]], arrays.upper[L.coord[inside]]
    if system.use_x0:
        first = L.xs & (lp.col_step == 0)
        col_lo[first] = col_hi[first] = robot.x0[L.coord[first]]
    col_lo[L.us] = 0.0  # outside the window an input is fixed at 0 (its rows are dropped)
    col_hi[L.us] = np.where((lp.col_step[L.us] >= start) & (lp.col_step[L.us] < horizon), robot.u_max, 0.0)
    return row_lo, row_hi, col_lo, col_hi


def effort_cost(lp: CandidateLp) -> np.ndarray:
    """The cost vector of ``Σ_t |u_t|_1`` (1 on every ``u^±`` column)."""
    return (lp.col_kind == UCOL).astype(float)


def search_cost(problem: ContinuousProblem):
    """The cost :func:`~ltlplan.continuous.check` solves a candidate with: :func:`effort_cost`, or None for feasibility."""
    return effort_cost if problem.objective == "effort" else None


class CandidateSolver:
    """A candidate's LP with warm HiGHS sessions: solves any :class:`System` of it, counting in the session's stats.

    Mutable by design: it keeps the candidate's matrices (one per window
    start in the condensed form), their HiGHS sessions and the verdicts found.
    """

    def __init__(self, session: LpSession, cells, loop=None) -> None:
        self.session = session
        self.problem = session.problem
        self.cells, self.loop = validate_candidate(self.problem, cells, loop)
        self._lps: dict[int | None, CandidateLp] = {}
        self._backends: dict[int | None, HighsSession] = {}
        self._memo: dict[System, bool] = {}
        self.lp = self.lp_for(0)

    @classmethod
    def of(cls, session: LpSession, cells, loop=None) -> "CandidateSolver":
        """The solver of this candidate, reusing the session's last one when it is the same candidate.

        ``explain`` usually follows ``check`` on the same candidate: it then
        starts from the same model, warm basis and known verdict.
        """
        key = (tuple(int(c) for c in cells), None if loop is None else int(loop))
        last = session.last_candidate
        if last is not None and (last.cells, last.loop) == key:
            return last
        solver = cls(session, cells, loop)
        session.last_candidate = solver
        return solver

    @property
    def K(self) -> int:
        """The candidate's bound."""
        return len(self.cells) - 1

    def lp_for(self, start: int) -> CandidateLp:
        """The matrix serving windows that start at ``start``."""
        if self.problem.formulation == "sparse":
            start = None
        if start not in self._lps:
            self._lps[start] = assemble(self.session, self.cells, self.loop, start=start)
        return self._lps[start]

    def backend(self, lp: CandidateLp) -> HighsSession:
        """The HiGHS session of the matrix ``lp`` (made on first use)."""
        if lp.start not in self._backends:
            self._backends[lp.start] = HighsSession(lp.matrix, presolve=lp.start is None)
        return self._backends[lp.start]

    def solve(self, system: System, *, purpose: str, cost=None, want_ray: bool = False) -> tuple[Outcome, CandidateLp]:
        """Solve ``system`` (with cost ``cost``) and record it under ``purpose``; also returns the matrix used.

        Raises :class:`~ltlplan.errors.TimeLimitReached` when the session's
        deadline passes first.
        """
        stats = self.session.stats
        deadline = self.session.deadline
        try:
            time_left(deadline)  # before assembling: a new matrix can cost more than the solve
            lp = self.lp_for(system.window(self.K, self.loop)[0])
            bounds = system_bounds(lp, self.problem, system)
            # Free-start verdicts from the fallbacks are not believed (below): do not pay for them.
            out = self.backend(lp).solve(bounds, None if cost is None else cost(lp), want_ray=want_ray,
                                         deadline=deadline, fallbacks=system.use_x0)
        except TimeLimitReached:
            stats.count("time_limit_reached")
            raise
        stats.solved(purpose, out)
        if out.status == UNDECIDED or (not out.feasible and not system.use_x0 and not set(out.retries) <= TRUSTED_RETRIES):
            # A free-start subsystem (no x0, no state bounds on hidden states) can be
            # ill-conditioned beyond repair (observability matrices with condition numbers
            # of 1e34+ at n = 50), and the fallbacks' "infeasible" there was measured wrong
            # against a reseeded dual simplex. No lemma may rest on it: count it feasible.
            stats.count("free_start_untrusted")
            out = Outcome(FEASIBLE, None, None, out.seconds, out.retries)
        self._memo[system] = out.feasible
        return out, lp

    def feasible(self, system: System, *, purpose: str, cost=None) -> bool:
        """Whether ``system`` is feasible (each distinct system is solved once).

        ``cost`` (a function of the matrix, as in :meth:`solve`) changes only the
        solver's path, never the verdict: a feasibility question solved with a
        cost (the effort's, say) breaks the ties of the dual simplex that a zero
        cost leaves everywhere.
        """
        if system not in self._memo:
            self.solve(system, purpose=purpose, cost=cost)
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
    cols = np.abs(lp.layout.transposed @ ray) > rel_tol * scale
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
