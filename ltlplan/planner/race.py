"""The formulation race: which of two equal LPs the run solves (above ``SPARSE_MAX_N`` states).

Both formulations (:mod:`ltlplan.continuous.formulations`) hold the same LP;
the race decides the speed, never a verdict.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ltlplan.continuous import ContinuousProblem, LpSession, TimeLimitReached
from ltlplan.continuous.explain import full_system
from ltlplan.continuous.lp import CandidateSolver, search_cost
from ltlplan.errors import SolverError
from ltlplan.planner.timing import MAX_TOTAL, estimate, expand

#: The sparse LP is kept when it solves the first timing candidate this many times faster than the
#: condensed default (docs/design-continuous.md, "Formulations").
RACE_SPEEDUP = 2.0


def race(problem: ContinuousProblem, session: LpSession, visits, ending, *,
         deadline: float) -> tuple[ContinuousProblem, LpSession] | None:
    """Above :data:`~ltlplan.continuous.problem.SPARSE_MAX_N` states, keep the sparse LP if it solves the first candidate faster.

    The condensed form is the default there, and the faster one for random
    systems with free internal states (7-20x at every horizon), but for
    chains of integrators the sparse form wins at long horizons (its size
    grows as nK, the condensed one's as K²): the 3D double integrator at
    dt 0.1, 3.3x (docs/design-continuous.md, "Formulations").  So the
    first candidate's LP (the visits at the timing search's first guess)
    is solved condensed, then sparse with a time limit of 1 /
    :data:`RACE_SPEEDUP` of that; the sparse form replaces the condensed
    one when it finishes within it.  Both hold the same LP: the race
    decides the speed, never a verdict.  Up to SPARSE_MAX_N the sparse form
    is the default and was measured as fast or faster at every horizon;
    there is no race (the condensed rival's assembly, K² dense entries,
    would be paid before its solve could be cut short).

    ``(problem, session)`` of the sparse form when it wins (its session
    counts the race's LPs and the run's so far, with the run's
    ``deadline``), None when the condensed form stays.
    """
    if problem.formulation != "condensed":
        return None
    loop_visit, rest = ending.keywords(visits)["loop_visit"], ending.rest
    durations = estimate(problem, visits, ending.loop_visit(visits), rest=rest)
    if sum(durations) + 1 > MAX_TOTAL:  # retime shrinks such a guess first; no race on it
        return None
    cells, loop = expand(visits, durations, loop_visit, rest=rest)
    try:
        base, nonzeros = _timed_solve(problem, session, cells, loop)
    except SolverError:  # the retime that follows meets the same LP and gives up: no race to run
        return None
    if dynamics_nonzeros(problem, len(cells) - 1) > nonzeros:
        return None
    rival = dataclasses.replace(problem, formulation="sparse")
    rival_session = LpSession(rival, deadline=min(deadline, time.perf_counter() + base / RACE_SPEEDUP))
    try:
        _timed_solve(rival, rival_session, cells, loop)
    except (TimeLimitReached, SolverError):  # slower than the default by more than the factor, or undecided
        return None
    rival_session.stats.absorb(session.stats)
    rival_session.deadline = deadline
    return rival, rival_session


def dynamics_nonzeros(problem: ContinuousProblem, K: int) -> int:
    """The nonzeros of the sparse LP's dynamics rows ``x_{t+1} - A x_t - B (u^+_t - u^-_t) = 0`` over K steps.

    A lower bound on the sparse matrix's size: when it exceeds the whole
    condensed matrix's nonzeros the sparse LP is the larger one, with n K
    more rows and columns besides, and it does not win the race (random
    systems at n = 50 and 100, dense A: its assembly and presolve alone cost
    0.4-2 s, measured in docs/benchmarks.md "Scale").
    """
    robot = problem.robot
    return K * (robot.n + int(np.count_nonzero(robot.A)) + 2 * int(np.count_nonzero(robot.B)))


def _timed_solve(problem: ContinuousProblem, session: LpSession, cells, loop) -> tuple[float, int]:
    """Seconds to assemble and solve the candidate's whole LP with the search's cost (recorded as ``formulation``),
    and the nonzeros of its matrix."""
    t = time.perf_counter()
    solver = CandidateSolver.of(session, cells, loop)
    solver.solve(full_system(solver), purpose="formulation", cost=search_cost(problem))
    return time.perf_counter() - t, int(solver.lp.matrix.nnz)
