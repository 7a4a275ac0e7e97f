"""CON-PLAN.CHECK: is a candidate cell sequence dynamically feasible? (the seed's Problem 5.1, extended)

.. math::

    \\min_{x, u}\\ \\sum_{t<K} \\|u_t\\|_1 \\ (\\text{or } 0) \\quad\\text{s.t.}\\quad
    x_0 = \\bar x,\\ \\ x_{t+1} = A x_t + B u_t,\\ \\ \\|u_t\\|_\\infty \\le \\bar u,\\ \\
    \\ell \\le x_t \\le h,\\ \\ A_{c_t} P x_t \\le b_{c_t} - \\delta\\ (t \\ge 1),

plus, unless ``samples_only``, ``P x_t, P x_{t+1} ∈ Q_{c_t c_{t+1}}`` (tightened
by δ at steps >= 1) for every change of cell, so each segment between samples
is collision-free (:mod:`ltlplan.continuous.transitions`), and for a lasso the
closure ``x_K = x_l`` (the full state, so the run really repeats forever with
the inputs ``u_l .. u_{K-1}``).  Step 0 is ``x̄`` itself: its cell is checked,
never tightened.

The objective ``Σ |u_t|_1`` (the default ``objective="effort"``) picks, among
all feasible trajectories, one that does not waste control; it costs little
over pure feasibility (measured in ``docs/design-continuous.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlplan.continuous.candidate import XCOL
from ltlplan.continuous.lp import CandidateSolver, System, search_cost
from ltlplan.continuous.problem import ContinuousProblem
from ltlplan.continuous.session import LpSession, session_for


@dataclass(frozen=True, eq=False)
class LpResult:
    """The outcome of :func:`check`.

    ``states`` (K+1, n) and ``inputs`` (K, m) are read-only and set iff
    ``feasible``.  ``residual`` is the largest dynamics/closure residual of the
    returned trajectory and ``clearance`` the smallest distance of a sample
    (steps >= 1) inside its cell and segment rows (>= margin up to the LP
    tolerance).  ``time_s`` is the solve time.
    """

    feasible: bool
    cells: tuple[int, ...]
    loop: int | None
    states: np.ndarray | None
    inputs: np.ndarray | None
    time_s: float
    objective: float | None = None
    residual: float | None = None
    clearance: float | None = None


def check(problem: ContinuousProblem, cells, loop: int | None = None, *, session: LpSession | None = None) -> LpResult:
    """Solve the feasibility LP of the candidate ``cells`` (c_0..c_K) with lasso ``loop`` (or None).

    The start cell ``c_0`` must contain ``P x0`` for the LP to be feasible (the
    planner chooses it among the cells containing x0).  ``session`` is the
    run's :class:`~ltlplan.continuous.session.LpSession` (deadline, counts,
    caches; None: a new one for this call).
    """
    solver = CandidateSolver.of(session_for(problem, session), cells, loop)
    system = System(frozenset(range(solver.K + 1)), use_x0=True, closure=solver.loop is not None)
    out, lp = solver.solve(system, purpose="check", cost=search_cost(problem))
    if not out.feasible:
        return LpResult(False, lp.cells, lp.loop, None, None, out.seconds)
    values = out.values.copy()
    X0 = (lp.col_kind == XCOL) & (lp.col_step == 0)
    values[X0] = problem.robot.x0  # exact, not the solver's copy of the fixed bound
    X, U = lp.recover(values)
    X[0] = problem.robot.x0
    residual, clearance = quality(problem, lp, X, U)
    for arr in (X, U):
        arr.setflags(write=False)
    objective = float(np.abs(U).sum()) if problem.objective == "effort" else None
    return LpResult(True, lp.cells, lp.loop, X, U, out.seconds, objective, residual, clearance)


def quality(problem: ContinuousProblem, lp, X: np.ndarray, U: np.ndarray) -> tuple[float, float]:
    """Largest equality residual and smallest row clearance (steps >= 1) of a trajectory."""
    dyn = problem.robot
    res = 0.0
    if lp.K:
        res = float(np.max(np.abs(X[1:] - X[:-1] @ dyn.A.T - U @ dyn.B.T)))
    if lp.loop is not None:
        res = max(res, float(np.max(np.abs(X[lp.K] - X[lp.loop]))))
    P = X[:, list(dyn.position)]
    clearance = float("inf")
    for t, c in enumerate(lp.cells[1:], start=1):
        cell = problem.cells[c]
        clearance = min(clearance, float(np.min(cell.b - cell.A @ P[t])))
    if not problem.samples_only:
        for t in range(lp.K):
            i, j = lp.cells[t], lp.cells[t + 1]
            if i != j:
                tr = problem.transition(i, j)
                for s in (t, t + 1):
                    if s >= 1:
                        clearance = min(clearance, float(np.min(tr.b - tr.A @ P[s])))
    return res, clearance
