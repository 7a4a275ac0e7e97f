"""The timing search as a stage: a witness's visits, durations chosen by the LP, then shortened and verified.

For a formula without ``X`` every timing of the visits of the product's
witness lasso has the witness's word up to stuttering, so it satisfies the
formula; the timing search (:func:`~ltlplan.planner.timing.retime`) finds one
the dynamics can fly for each ending in turn (:mod:`~ltlplan.planner.endings`),
:func:`~ltlplan.planner.timing.compress` shortens it within its share of the
time, and the verifier judges it.  The witnesses come from
:data:`~ltlplan.planner.sources.SOURCES`, in order, until one verifies.  The
first mode returns that plan; the shortest mode takes it as the exact
search's upper bound.
"""

from __future__ import annotations

import time

from ltlplan.continuous import TimeLimitReached
from ltlplan.errors import SolverError
from ltlplan.planner.answers import Found, found, verified
from ltlplan.planner.budget import clock
from ltlplan.planner.coasting import rests_in
from ltlplan.planner.context import RunContext, RunState
from ltlplan.planner.endings import endings
from ltlplan.planner.race import race
from ltlplan.planner.sources import SOURCES, Candidate
from ltlplan.planner.timing import collapse, compress, estimate
from ltlplan.planner.words import duration_guide


def timed_stage(ctx: RunContext, state: RunState, witness, *, max_horizon: int | None) -> Found | None:
    """The first verified timed plan of the witness sources, or None (the exact search takes over)."""
    for source in SOURCES:
        candidate = source.find(ctx, state, witness)
        if candidate is not None and (plan := timed_plan(ctx, state, candidate, max_horizon=max_horizon)) is not None:
            return plan
    return None


def timed_plan(ctx: RunContext, state: RunState, candidate: Candidate, *, max_horizon: int | None) -> Found | None:
    """The candidate's visits timed for each of its endings in turn; the first verified plan, shortened."""
    tally, witness = state.tally, candidate.witness
    admissible = ctx.word_check()
    visits, loop_visit = collapse(witness.cells, witness.loop)
    # an at-rest ending is tried only where the robot can rest (one small LP)
    ends_staying = loop_visit == len(visits) - 1 and not ctx.free_end
    last = ctx.cells[visits[-1]]
    rests = not ends_staying or rests_in(ctx.robot, state.problem.arrays, last, session=state.session)
    tried = endings(visits, loop_visit, free_end=ctx.free_end, rests=rests)
    calls0, verify0, t0 = state.session.stats.calls, tally.time_verify_s, tally.elapsed()
    _race(state, visits, tried[0][1])  # the session it keeps has the race's LPs in its count
    with clock(tally, "time_timing_s"):
        for timed, ending in tried:
            timing = _timed(ctx, state, candidate, timed, ending, admissible, max_horizon)
            if timing is None:
                continue
            tally.time_first_plan_s = found_in = tally.elapsed()
            tally.first_horizon = timing.K
            timing = compress(state.problem, timing, deadline=state.budget.shortening(found_in, timing.K),
                              admissible=admissible, session=state.session)
            if max_horizon is not None and timing.K > max_horizon:
                continue
            plan = verified(ctx, state, timing.cells, timing.loop, timing.result)
            if plan is not None:
                tally.lp_calls += state.session.stats.calls - calls0
                # the LPs' time: the timing search's time without the verifications counted in time_verify_s
                tally.time_lp_s += tally.elapsed() - t0 - (tally.time_verify_s - verify0)
                tally.timing_visits = len(timed)
                return found(ctx, state, plan, timing.K)
    tally.lp_calls += state.session.stats.calls - calls0
    return None


def _timed(ctx, state, candidate, timed, ending, admissible, max_horizon):
    """One ending's timing within its share of the time, or None (it gave up; counted when its share ran out)."""
    words = ending.words(ctx, admissible)
    guide = {} if words is None else duration_guide(state.problem, ctx.formula, candidate.witness, timed, ending, words)
    if candidate.momentum:  # the first visits' durations are the moving start's
        d = list(guide.get("durations") or estimate(state.problem, timed, ending.loop_visit(timed), rest=ending.rest))
        d[:len(candidate.momentum)] = candidate.momentum
        guide = {"durations": tuple(d), "fixed": {**guide.get("fixed", {}), **dict(enumerate(candidate.momentum))}}
    limit = {} if max_horizon is None else {"max_total": max_horizon + 1}
    try:
        return ending.time(ctx, state, timed, admissible=admissible, guide=guide, deadline=state.budget.ending(),
                           limit=limit)
    except TimeLimitReached:
        if time.perf_counter() >= state.deadline:
            raise
        state.tally.timing_shapes_timed_out += 1
    except SolverError:  # an LP HiGHS could not decide: this ending gives up, like any other
        pass
    return None


def _race(state: RunState, visits, ending) -> None:
    """Keep the sparse LP when it solves the first timing candidate faster (:func:`~ltlplan.planner.race.race`)."""
    won = race(state.problem, state.session, visits, ending, deadline=state.deadline)
    if won is not None:
        state.use(*won)
