"""Objectives on a feasible candidate: the same constraints, the same K and loop, a better trajectory.

Once a candidate ``c_0 .. c_K`` (loop ``l``) is feasible, :func:`optimize`
re-solves its program (the rows and bounds of
:func:`~ltlplan.continuous.lp.system_bounds` for the full system: ``x_0 = x̄``,
every cell, segment and arc row, the closure) for one of

* ``none``: no cost, any feasible point (the LP back end's vertex);
* ``effort``: :math:`\\min \\sum_t \\|u_t\\|_1` — an LP over the split inputs
  ``u = u^+ - u^-`` (HiGHS; what :func:`~ltlplan.continuous.check.check`
  already minimises when ``problem.objective == "effort"``);
* ``energy``: :math:`\\min \\sum_t \\|u_t\\|_2^2` — a QP with Clarabel,

  .. math::

      \\min_z \\tfrac12 z^\\top P z \\quad\\text{s.t.}\\quad A z + s = b,\\ s \\in \\{0\\}^p \\times \\mathbb{R}_+^q,

  over ``z = (state columns, u)`` with the split columns merged back
  (``M_{u^-} = -M_{u^+}`` in both formulations), ``P = 2 I`` on the inputs;
* ``clearance``: :math:`\\max r` subject to ``row ≤ hi − r`` on every *real*
  row of a tightened step (the rows that get the margin δ in ``check``:
  obstacle, workspace and label-change faces, for samples and the middle
  control points of arcs), ``δ ≤ r ≤ r_max`` — an LP with one more column.
  Rows are unit-norm, so ``r`` is a Euclidean distance from every sample and
  every control point (hence from every chord and arc, which lie in their
  control points' hull) to every real face of the convex set that holds it.
  ``r_max`` is the cells' coordinate scale (the LP is bounded even when no
  row is tightened).

Every program contains ``check``'s feasible set (clearance: at ``r = δ``), so
it is feasible; a numerical failure is not an answer about the candidate, and
:func:`optimize` then returns the caller's feasible ``fallback`` and counts
``objective_<name>_failed`` in the session's stats.
"""

from __future__ import annotations

import time

import clarabel
import numpy as np
import scipy.sparse as sp

from ltlplan.continuous.backends import HighsSession, time_left
from ltlplan.continuous.candidate import UCOL, XCOL
from ltlplan.continuous.check import LpResult, quality
from ltlplan.continuous.lp import CandidateSolver, System, effort_cost, system_bounds
from ltlplan.continuous.problem import RELATIVE_MARGIN, ContinuousProblem, default_margin
from ltlplan.continuous.session import LpSession, session_for
from ltlplan.errors import SolverError, TimeLimitReached
from ltlplan.options import Objective

#: The plan objectives (the planner's default is :data:`ltlplan.options.DEFAULT_OBJECTIVE`).
OBJECTIVES = Objective.values()
#: The ContinuousProblem objective the candidate search uses for each plan objective.
SEARCH_OBJECTIVE = {"none": "feasibility", "effort": "effort", "energy": "effort", "clearance": "effort"}
#: Relative slack allowed on the exact (untightened) rows by the sanity check of a solution.
ROW_TOLERANCE = 1e-9


def optimize(problem: ContinuousProblem, cells, loop: int | None, objective: str, *,
             fallback: LpResult | None = None, deadline: float | None = None,
             session: LpSession | None = None) -> LpResult:
    """The candidate's trajectory optimal for ``objective`` (see the module docstring).

    ``deadline`` (a ``time.perf_counter()`` instant, default the session's)
    limits the solve.  On a numerical failure, the time limit, or a solution
    that leaves the exact cells, returns ``fallback`` (or an infeasible
    :class:`LpResult` when there is none) and counts the event in the
    session's stats.
    """
    session = session_for(problem, session)
    result, reason = attempt(problem, cells, loop, objective, deadline=deadline, session=session)
    if result is not None:
        return result
    session.stats.count(f"objective_{objective}_failed")
    if fallback is not None:
        return fallback
    return LpResult(False, tuple(int(c) for c in cells), loop, None, None, 0.0)


def attempt(problem: ContinuousProblem, cells, loop: int | None, objective: str, *,
            deadline: float | None = None, session: LpSession | None = None) -> tuple[LpResult | None, str | None]:
    """``(result, None)`` for an optimal feasible trajectory, or ``(None, why not)``.

    The solve is recorded in the stats of ``session`` (None: a new one).
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, not {objective!r}")
    session = session_for(problem, session)
    solver = CandidateSolver.of(session, cells, loop)
    lp = solver.lp
    system = System(frozenset(range(solver.K + 1)), use_x0=True, closure=solver.loop is not None)
    deadline = session.deadline if deadline is None else deadline
    t0 = time.perf_counter()
    try:
        time_left(deadline)
        margin = None
        if objective in ("none", "effort"):
            values = _solve_lp(problem, lp, system, effort_cost(lp) if objective == "effort" else None, deadline)
        elif objective == "energy":
            values = _solve_energy(problem, lp, system, deadline)
        else:
            values, margin = _solve_clearance(problem, lp, system, deadline)
    except TimeLimitReached:
        return None, "the time limit was reached before the objective was solved"
    except SolverError as exc:
        return None, f"the solver failed: {exc}"
    seconds = time.perf_counter() - t0
    session.stats.record(f"objective_{objective}", seconds)
    if values is None:
        return None, "the solver found the candidate's program infeasible (a numerical failure: check found it feasible)"
    if not np.all(np.isfinite(values)):
        return None, "the solver returned non-finite values"
    X0 = (lp.col_kind == XCOL) & (lp.col_step == 0)
    values = values.copy()
    values[X0] = problem.robot.x0
    X, U = lp.recover(values)
    X[0] = problem.robot.x0
    residual, clearance = quality(problem, lp, X, U)
    scale = max(1.0, float(np.max(np.abs(X))))
    if not (clearance >= -ROW_TOLERANCE * scale and residual <= 1e-7 * scale):
        return None, f"the solution leaves the exact constraints (clearance {clearance:.3g}, residual {residual:.3g})"
    for arr in (X, U):
        arr.setflags(write=False)
    value = {"none": None, "effort": float(np.abs(U).sum()), "energy": float(np.sum(U * U)),
             "clearance": margin}[objective]
    return LpResult(True, lp.cells, lp.loop, X, U, seconds, value, residual, clearance), None


def _solve_lp(problem, lp, system, cost, deadline) -> np.ndarray | None:
    """The candidate's LP with ``cost`` in a fresh HiGHS session (the search's sessions keep their state)."""
    bounds = system_bounds(lp, problem, system)
    out = HighsSession(lp.matrix, presolve=True).solve(bounds, cost, deadline=deadline)
    return out.values if out.feasible else None


def _input_pairs(lp) -> tuple[np.ndarray, np.ndarray]:
    """The column indices of ``u^+`` and of the matching ``u^-`` (same step and coordinate)."""
    plus = np.flatnonzero((lp.col_kind == UCOL) & (lp.col_sign > 0))
    minus = np.flatnonzero((lp.col_kind == UCOL) & (lp.col_sign < 0))
    if len(plus) != len(minus) or not np.array_equal(lp.col_step[plus], lp.col_step[minus]):
        raise SolverError("the candidate's matrix does not pair its u+ and u- columns")
    return plus, minus


def energy_program(problem: ContinuousProblem, lp, system: System):
    """The energy QP in merged inputs: ``(P, q, M, row_lo, row_hi, col_lo, col_hi, xcols, plus, minus)``.

    Columns: the matrix's state columns ``xcols`` then one ``u`` per ``u^±``
    pair; ``M = [M_x, M_{u^+}]`` (exact because ``M_{u^-} = -M_{u^+}``);
    ``u ∈ [-hi(u^-), hi(u^+)]``.  ``P = 2 I`` on the inputs, ``q = 0``, so
    ``½ z'Pz = Σ_t |u_t|_2^2``.
    """
    row_lo, row_hi, col_lo, col_hi = system_bounds(lp, problem, system)
    plus, minus = _input_pairs(lp)
    xcols = np.flatnonzero(lp.col_kind == XCOL)
    M = lp.matrix.tocsc()
    Mp, Mm = M[:, plus], M[:, minus]
    if (Mp + Mm).count_nonzero() and abs(Mp + Mm).max() > 0:
        raise SolverError("the candidate's matrix has u- columns that are not the negated u+ columns")
    Mr = sp.hstack([M[:, xcols], Mp]).tocsc()
    lo = np.concatenate([col_lo[xcols], -col_hi[minus]])
    hi = np.concatenate([col_hi[xcols], col_hi[plus]])
    nx, nu = len(xcols), len(plus)
    P = sp.diags(np.concatenate([np.zeros(nx), np.full(nu, 2.0)])).tocsc()
    q = np.zeros(nx + nu)
    return P, q, Mr, row_lo, row_hi, lo, hi, xcols, plus, minus


def _split_rows(row_lo: np.ndarray, row_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Masks of the equality rows, the rows with a finite upper bound only, and those with a finite lower bound only."""
    eq = np.isfinite(row_lo) & (row_lo == row_hi)
    ub = np.isfinite(row_hi) & ~eq
    lb = np.isfinite(row_lo) & ~eq
    return eq, ub, lb


def _solve_energy(problem, lp, system, deadline) -> np.ndarray | None:
    """Clarabel on :func:`energy_program`; the merged solution written back as ``u^± = max(±u, 0)``."""
    P, q, M, row_lo, row_hi, col_lo, col_hi, xcols, plus, minus = energy_program(problem, lp, system)
    csr = M.tocsr()
    ncol = csr.shape[1]
    eq, ub, lb = _split_rows(row_lo, row_hi)
    eye = sp.identity(ncol, format="csr")
    fixed = np.isfinite(col_lo) & (col_lo == col_hi)
    cub = np.isfinite(col_hi) & ~fixed
    clb = np.isfinite(col_lo) & ~fixed
    A_zero = sp.vstack([csr[eq], eye[fixed]])
    b_zero = np.concatenate([row_lo[eq], col_lo[fixed]])
    A_pos = sp.vstack([csr[ub], -csr[lb], eye[cub], -eye[clb]])
    b_pos = np.concatenate([row_hi[ub], -row_lo[lb], col_hi[cub], -col_lo[clb]])
    cones = []
    if A_zero.shape[0]:
        cones.append(clarabel.ZeroConeT(A_zero.shape[0]))
    if A_pos.shape[0]:
        cones.append(clarabel.NonnegativeConeT(A_pos.shape[0]))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.time_limit = time_left(deadline)
    # Tighter than the defaults (1e-8): the margin δ (1e-6 of the scale) absorbs the rest.
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-10
    A = sp.vstack([A_zero, A_pos]).tocsc()
    b = np.concatenate([b_zero, b_pos])
    sol = clarabel.DefaultSolver(sp.triu(P).tocsc(), q, A, b, cones, settings).solve()
    S = clarabel.SolverStatus
    if sol.status == S.MaxTime:
        raise TimeLimitReached("Clarabel stopped on the time limit")
    if sol.status in (S.PrimalInfeasible, S.AlmostPrimalInfeasible):
        return None
    if sol.status not in (S.Solved, S.AlmostSolved):
        raise SolverError(f"Clarabel could not solve the energy QP: {sol.status}")
    z = np.asarray(sol.x, float)
    values = np.zeros(lp.num_cols)
    values[xcols] = z[: len(xcols)]
    u = np.clip(z[len(xcols):], col_lo[len(xcols):], col_hi[len(xcols):])  # interior-point overshoot of |u| <= ū
    values[plus] = np.maximum(u, 0.0)
    values[minus] = np.maximum(-u, 0.0)
    return values


def clearance_program(problem: ContinuousProblem, lp, system: System):
    """The clearance LP: ``(M', row_lo, row_hi, col_lo, col_hi, cost)`` with the margin column ``r`` last.

    ``M' = [M, t]`` with ``t`` = 1 on the real rows of tightened steps, the
    rows' exact bounds (``tightened=False``) less what the label rows keep
    beyond the margin, ``δ ≤ r ≤ r_max``, cost ``-r``.
    """
    row_lo, row_hi, col_lo, col_hi = system_bounds(lp, problem, System(system.groups, system.use_x0, system.closure,
                                                                        tightened=False))
    row_hi = row_hi - lp.layout.label_extra
    tight = lp.layout.tight.astype(float)
    M = sp.hstack([lp.matrix, sp.csc_matrix(tight[:, None])]).tocsc()
    cap = max(problem.margin, default_margin(problem.cells) / RELATIVE_MARGIN)
    col_lo = np.append(col_lo, problem.margin)
    col_hi = np.append(col_hi, cap)
    cost = np.zeros(M.shape[1])
    cost[-1] = -1.0
    return M, row_lo, row_hi, col_lo, col_hi, cost


def _solve_clearance(problem, lp, system, deadline) -> tuple[np.ndarray | None, float | None]:
    """The clearance LP's column values (without ``r``) and the optimal ``r``."""
    M, row_lo, row_hi, col_lo, col_hi, cost = clearance_program(problem, lp, system)
    out = HighsSession(M, presolve=True).solve((row_lo, row_hi, col_lo, col_hi), cost, deadline=deadline)
    if not out.feasible:
        return None, None
    return out.values[:-1], float(out.values[-1])
