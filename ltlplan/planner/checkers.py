"""What a feasible candidate of the exact search becomes, by the context's :class:`~ltlplan.planner.context.Checker`.

* ``VERIFY``: its trajectory, if it passes exact verification; a feasible LP
  whose trajectory fails is a numerical defect, never reported: the
  candidate is set aside (counted).
* ``RESOLVE``: a candidate of the plain relaxation, whose proof LPs keep no
  margin to speak of: solved again with the run's margin δ, then δ / 10, and
  verified (:func:`resolved`).
* ``PROOF_ONLY``: the refined relaxation has no plan to offer: :data:`Admitted`.
"""

from __future__ import annotations

from ltlplan.continuous import check
from ltlplan.errors import SolverError
from ltlplan.planner.answers import plan_of, verified
from ltlplan.planner.budget import clock, lp_clock
from ltlplan.planner.context import Checker, RunContext, RunState
from ltlplan.plans import Plan
from ltlplan.verify import verify_plan

#: A proof-only relaxation's feasible candidate: it proves nothing, and it has no plan to offer.
Admitted = object()


def accept(ctx: RunContext, state: RunState, cand, result):
    """The plan of the feasible candidate ``cand`` (LP ``result``), None when it is set aside, or :data:`Admitted`."""
    if ctx.checker is Checker.PROOF_ONLY:
        return Admitted
    if ctx.checker is Checker.RESOLVE:
        return resolved(ctx, state, cand)
    return verified(ctx, state, cand.cells, cand.loop, result)


def resolved(ctx: RunContext, state: RunState, cand) -> Plan | None:
    """A verified plan of a feasible candidate of the relaxation: solved with the run's margin δ, then δ / 10.

    None when neither verifies: the candidate is set aside without a proof,
    counted as a verification failure when the δ solve failed verification
    (a numerical defect, as in the exact search), else as a
    ``margin_candidate`` (no solution keeps δ / 10 from the boundaries its
    samples must avoid), or as undecided when HiGHS decided nothing.
    """
    tally = state.tally
    undecided = defect = None
    for k, (problem, session) in enumerate(state.plans):
        with lp_clock(tally, session):
            try:
                result = check(problem, cand.cells, cand.loop, session=session)
            except SolverError:
                undecided = True
                continue
        if not result.feasible:
            continue
        found = plan_of(ctx, state, cand.cells, cand.loop, result)
        with clock(tally, "time_verify_s"):
            verdict = verify_plan(found, ctx.truth, ctx.formula, **ctx.question)
        if verdict.ok:
            state.plan_problem, state.plan_session = problem, session  # the objective's re-solve keeps this margin
            return found
        if k == 0:
            defect = verdict.violation
    if defect is not None:
        tally.failed_verification(defect)
    elif undecided:
        tally.undecided_candidates += 1
    else:
        tally.margin_candidates += 1
    return None
