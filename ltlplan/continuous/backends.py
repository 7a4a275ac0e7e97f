"""The LP back end: one HiGHS session per assembled matrix, solved under changing bounds and costs.

A session solves ``min c'x  s.t.  row_lo <= M x <= row_hi,  col_lo <= x <= col_hi``
and answers :data:`FEASIBLE` (with the column values) or :data:`INFEASIBLE`
(with a Farkas ray of row multipliers when the back end gives one); anything
else is a :class:`~ltlplan.errors.SolverError`.

Every ``solve`` takes an optional ``deadline`` (a :func:`time.perf_counter`
instant).  The time left is handed to the solver as its time limit, and a solve
started after the deadline, or stopped by the solver's time limit, raises
:class:`TimeLimitReached`: such an LP has *no* verdict, and reporting it
infeasible would let an unsound lemma be learned from it.

HiGHS (highspy, a hard dependency) gets the model once and re-solves it
warm-started (the simplex keeps its basis across bound changes); it gives dual
rays for infeasible LPs.  (scipy's ``linprog`` and Clarabel were measured as LP
back ends and removed: see ``docs/design-continuous.md``, "Back ends".)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import highspy
import numpy as np
import scipy.sparse as sp

from ltlplan.errors import SolverError, TimeLimitReached
from ltlplan.highs import new_highs

FEASIBLE, INFEASIBLE = "feasible", "infeasible"
#: Simplex iterations allowed (per row and column) in a solve without fallbacks.
ITERATION_CAP = 8
#: Only with ``fallbacks=False``: the solver gave no verdict.
UNDECIDED = "undecided"
#: The clock deadlines are read on (a module attribute so that tests can move time).
clock = time.perf_counter
#: HiGHS ``simplex_strategy`` values: its default (the serial dual simplex) and the primal simplex.
DUAL_SIMPLEX, PRIMAL_SIMPLEX = 1, 4
#: HiGHS ``random_seed`` of a cold retry after a cold first run (the default seed is 0).
RETRY_SEED = 1


def time_left(deadline: float | None) -> float:
    """Seconds until ``deadline`` (``inf`` for None); raises :class:`TimeLimitReached` if none are left."""
    if deadline is None:
        return float("inf")
    left = deadline - clock()
    if left <= 0:
        raise TimeLimitReached("the time limit was reached before the LP was solved")
    return left


@dataclass(frozen=True, eq=False)
class Outcome:
    """One solve: ``status``, the column values if feasible, a Farkas ray (row multipliers) if available.

    ``retries`` names the fallbacks the solve needed (``cold`` or ``reseeded``, ``primal``,
    ``primal_presolve``, ``ipm``), in order; empty when the first run decided.
    """

    status: str
    values: np.ndarray | None
    ray: np.ndarray | None
    seconds: float
    retries: tuple[str, ...] = ()

    @property
    def feasible(self) -> bool:
        return self.status == FEASIBLE


class HighsSession:
    """A HiGHS model of one matrix, re-solved warm-started under changing bounds and costs."""

    def __init__(self, matrix: sp.csc_matrix, *, presolve: bool = False) -> None:
        self._hs = highspy
        self._matrix = matrix
        self._presolve = "on" if presolve else "off"
        self._rows = np.arange(matrix.shape[0], dtype=np.int32)
        self._cols = np.arange(matrix.shape[1], dtype=np.int32)
        self._load()

    def _load(self) -> None:
        """A fresh HiGHS instance holding the matrix (bounds and cost are set by each solve)."""
        matrix = self._matrix
        h = new_highs()
        # Small LPs re-solved many times: warm-started simplex without presolve, which also keeps dual rays.
        h.setOptionValue("presolve", self._presolve)
        h.setOptionValue("threads", 1)
        nrow, ncol = matrix.shape
        inf = highspy.kHighsInf
        # The array overload of passModel copies numpy buffers directly; filling a HighsLp
        # attribute by attribute converts element by element (measured: 2 ms per model).
        h.passModel(
            ncol, nrow, int(matrix.nnz), int(highspy.MatrixFormat.kColwise), int(highspy.ObjSense.kMinimize), 0.0,
            np.zeros(ncol), np.full(ncol, -inf), np.full(ncol, inf), np.full(nrow, -inf), np.full(nrow, inf),
            matrix.indptr.astype(np.int32), matrix.indices.astype(np.int32), matrix.data.astype(float),
            np.zeros(ncol, np.int32),  # integrality: all continuous
        )
        self.h = h
        self._cost = np.zeros(ncol)
        self._limit = float("inf")  # the time_limit option as last set
        self._has_basis = False  # whether the next run starts from the basis of an earlier one

    def solve(self, bounds, cost=None, *, want_ray: bool = False, deadline: float | None = None,
              fallbacks: bool = True) -> Outcome:
        """Solve under ``bounds`` (and ``cost``); ``fallbacks=False``: one capped run, nothing after it.

        Without fallbacks one run, capped at :data:`ITERATION_CAP` (rows +
        columns) iterations, decides or the answer is :data:`UNDECIDED` — no
        restart, primal simplex or interior point (for callers that would not
        believe their verdicts anyway).
        """
        time_left(deadline)  # nothing is sent to HiGHS once the time is up
        t0 = time.perf_counter()
        self._send(bounds, cost)
        decided = self._decided()
        retries: list[str] = []
        warm = self._has_basis
        if fallbacks:
            status = self._limited_run(deadline)
        else:
            status = self._capped_run(deadline)
            if status not in decided:
                self.h.clearSolver()  # the basis it stopped on is no start for the next solve
                self._has_basis = False  # so the next solve, cold, is not "restarted" cold again
                return Outcome(UNDECIDED, None, None, time.perf_counter() - t0, ("capped",))
        if status not in decided:
            status = self._restart(deadline, warm, retries)
        if status not in decided and not fallbacks:
            return Outcome(UNDECIDED, None, None, time.perf_counter() - t0, tuple(retries))
        if status not in decided:
            status = self._primal_runs(deadline, retries)
        if status not in decided:
            status = self._interior_point_run(deadline, retries)
        return self._outcome(status, want_ray, time.perf_counter() - t0, retries)

    def _send(self, bounds, cost) -> None:
        """Pass the row and column bounds (clipped to HiGHS's infinity) and the cost, when it changed."""
        h = self.h
        inf = self._hs.kHighsInf
        row_lo, row_hi, col_lo, col_hi = (np.clip(b, -inf, inf) for b in bounds)
        cost = np.zeros(len(self._cols)) if cost is None else np.asarray(cost, float)
        if len(self._rows):
            h.changeRowsBounds(len(self._rows), self._rows, row_lo, row_hi)
        h.changeColsBounds(len(self._cols), self._cols, col_lo, col_hi)
        if not np.array_equal(cost, self._cost):
            h.changeColsCost(len(self._cols), self._cols, cost)
            self._cost = cost.copy()

    def _decided(self) -> tuple:
        """The model statuses that decide an LP here."""
        S = self._hs.HighsModelStatus
        # Our costs are >= 0 on columns bounded below by 0, so no LP here is unbounded:
        # "unbounded or infeasible" can only mean infeasible.
        return (S.kOptimal, S.kInfeasible, S.kUnboundedOrInfeasible)

    def _restart(self, deadline: float | None, warm: bool, retries: list[str]):
        """A cold run after an undecided one (a reseeded one when that was cold already); its status."""
        h = self.h
        h.clearSolver()  # a cold restart settles most numerical troubles
        if warm:
            retries.append("cold")
            return self._limited_run(deadline)
        # The first run was already cold: repeating it repeats the same pivots (measured on
        # random n = 50 mazes: same iteration count, same failure, 0.2-1.1 s each), so the
        # restart changes the simplex's random tie-breaking instead.
        retries.append("reseeded")
        try:
            h.setOptionValue("random_seed", RETRY_SEED)
            return self._limited_run(deadline)
        finally:
            h.setOptionValue("random_seed", 0)

    def _primal_runs(self, deadline: float | None, retries: list[str]):
        """Primal simplex runs, without and with presolve, until one decides; the last status."""
        h = self.h
        decided = self._decided()
        # Measured on LPs where the dual simplex ends "Unknown" even cold, with or without
        # presolve (random systems, n = 10 and 20): the primal simplex decides them.
        try:
            h.setOptionValue("simplex_strategy", PRIMAL_SIMPLEX)
            for name, presolve in (("primal", self._presolve), ("primal_presolve", "on")):
                h.setOptionValue("presolve", presolve)
                h.clearSolver()
                retries.append(name)
                status = self._limited_run(deadline)
                if status in decided:
                    break
        finally:  # also when the time limit cuts the chain: the session stays usable
            h.setOptionValue("simplex_strategy", DUAL_SIMPLEX)  # as the instance was made
            h.setOptionValue("presolve", self._presolve)
        return status

    def _interior_point_run(self, deadline: float | None, retries: list[str]):
        """The last resort, one interior-point run (no warm start, rarely a ray); its status."""
        h = self.h
        try:
            h.setOptionValue("solver", "ipm")
            h.clearSolver()
            retries.append("ipm")
            return self._limited_run(deadline)
        finally:
            h.setOptionValue("solver", "choose")

    def _outcome(self, status, want_ray: bool, seconds: float, retries: list[str]) -> Outcome:
        """The :class:`Outcome` of the final status (the dual ray when asked); a fresh instance after a fallback."""
        hs, h = self._hs, self.h
        S = hs.HighsModelStatus
        try:
            if status == S.kOptimal:
                return Outcome(FEASIBLE, np.array(h.getSolution().col_value), None, seconds, tuple(retries))
            if status in (S.kInfeasible, S.kUnboundedOrInfeasible):
                ray = None
                if want_ray:
                    _, has, values = h.getDualRay()
                    ray = np.asarray(values, float) if has else None
                return Outcome(INFEASIBLE, None, ray, seconds, tuple(retries))
            raise SolverError(f"HiGHS could not decide the LP: {h.modelStatusToString(status)}")
        finally:
            if set(retries) - {"cold", "reseeded"}:
                # After the primal or interior-point fallbacks the instance is not re-solved: its next
                # warm run can crash the process (SIGSEGV inside Highs.run, highspy 1.16, on a random
                # n = 3 robot in a door puzzle; docs/design-continuous.md#back-ends-and-measurements,
                # test_after_the_primal_or_ipm_fallbacks_the_session_solves_on_a_fresh_instance). A new
                # one holds the same model, warm-started from the old one's basis when HiGHS takes it.
                basis = h.getBasis() if status in self._decided() else None
                self._load()
                if basis is not None and basis.valid:
                    self._has_basis = self.h.setBasis(basis) == hs.HighsStatus.kOk

    def _capped_run(self, deadline: float | None):
        """One run stopped after :data:`ITERATION_CAP` times (rows + columns) simplex iterations.

        For solves whose fallback verdicts would not be believed: measured on
        random n = 50 mazes, decided free-start solves took a median of 6 and
        at most ~2000 iterations (about 4 (rows + columns)), while the ones the
        dual simplex could not decide ran 0.1–4 s each and were most of the
        planner's time.
        """
        h = self.h
        h.setOptionValue("simplex_iteration_limit", int(ITERATION_CAP * (len(self._rows) + len(self._cols))))
        try:
            return self._limited_run(deadline)
        finally:
            h.setOptionValue("simplex_iteration_limit", 2**31 - 1)

    def _limited_run(self, deadline: float | None):
        """One run with the time left until ``deadline``; :class:`TimeLimitReached` if HiGHS stops on it.

        HiGHS compares ``time_limit`` with its run clock, which accumulates over
        every ``run`` of the instance (measured: a limit below the clock's
        reading stops the next run at once), so the limit is set relative to it.
        """
        left = time_left(deadline)
        limit = self.h.getRunTime() + left if deadline is not None else float("inf")
        if limit != self._limit:
            self.h.setOptionValue("time_limit", limit)
            self._limit = limit
        status = self._run()
        self._has_basis = True
        if status == self._hs.HighsModelStatus.kTimeLimit:
            raise TimeLimitReached("HiGHS stopped on the time limit")
        return status

    def _run(self):
        self.h.run()
        return self.h.getModelStatus()
