"""The stages' outcomes and the :class:`~ltlplan.plans.result.Plan` each becomes.

Every stage of a run returns one of a closed set of outcomes:

* :class:`Found`: a verified plan (the first mode's answer, the shortest
  mode's upper bound);
* :class:`Proven`: no plan exists — of the real paths (``real``), or only
  of the abstraction's candidates, which the relaxations then check
  (:mod:`ltlplan.planner.relaxed`);
* :class:`GaveUp`: a limit ran out in a stage (``stopped_in``), at a bound.

The functions below make plans: of a feasible candidate (:func:`plan_of`),
verified (:func:`verified`), finished for the objective (:func:`finish`), and
the run's answer with its counts (:func:`answer`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ltlplan.options import StoppedIn
from ltlplan.planner import quality
from ltlplan.planner.budget import clock
from ltlplan.planner.context import RunContext, RunState
from ltlplan.plans import SAT, UNKNOWN, UNSAT, Dynamics, Plan, Status
from ltlplan.verify import geometry_tolerance, verify_plan

UNSAT_GRAPH = "no run of the cell graph satisfies the formula"
UNSAT_DYNAMICS = "the dynamics rule out every run"
#: The stage a relaxation's limit is reported in: the unsat of the abstraction was being checked.
UNSAT_CHECK = StoppedIn.UNSAT_CHECK


@dataclass(frozen=True)
class Found:
    """A verified plan."""

    plan: Plan


@dataclass(frozen=True)
class Proven:
    """No plan at any bound: ``reason`` in words; ``real``: of the robot's real paths, not only of the abstraction's."""

    reason: str
    horizon: int
    real: bool = True


@dataclass(frozen=True)
class GaveUp:
    """A limit ran out in ``stage`` at bound ``horizon`` (``stats.stopped_in``)."""

    stage: StoppedIn
    horizon: int


Outcome = Found | Proven | GaveUp


def answer(ctx: RunContext, state: RunState, status: Status, horizon: int, **kw) -> Plan:
    """A :class:`Plan` with the counts so far (the LP calls by purpose and numerical events included)."""
    lp = state.session.stats.counts() if state.session is not None else {}
    return Plan(status=status, spec=ctx.spec_text, horizon=horizon, dynamics=Dynamics.of(ctx.robot),
                stats=state.tally.freeze(lp), semantics=ctx.semantics, end=ctx.end,
                world_fingerprint=ctx.world_fingerprint, **kw)


def conclude(ctx: RunContext, state: RunState, outcome: Outcome) -> Plan:
    """The run's answer for ``outcome`` (a found plan is returned with the final counts)."""
    if isinstance(outcome, Found):
        return restamp(ctx, state, outcome.plan, outcome.plan.horizon)
    if isinstance(outcome, Proven):
        state.tally.unsat_reason = outcome.reason
        return answer(ctx, state, UNSAT, outcome.horizon)
    state.tally.stopped_in = outcome.stage
    return answer(ctx, state, UNKNOWN, outcome.horizon)


def gave_up(ctx: RunContext, stage, horizon: int) -> GaveUp:
    """A limit in ``stage`` (reported as the unsat check's in a relaxation)."""
    return GaveUp(UNSAT_CHECK if ctx.relaxed else StoppedIn(stage), horizon)


def restamp(ctx: RunContext, state: RunState, found: Plan, horizon: int) -> Plan:
    """``found`` with the counts so far (it was made earlier in the run)."""
    return dataclasses.replace(found, stats=answer(ctx, state, SAT, horizon).stats)


def plan_of(ctx: RunContext, state: RunState, cells, loop, result) -> Plan:
    """The plan of a feasible candidate; its labels are the closed regions at each sample (the semantics' letters)."""
    robot, world = ctx.robot, ctx.world
    extra = {}
    if getattr(robot, "model", None) == "unicycle":
        from ltlplan.world.models import unicycle_controls

        extra["unicycle"] = unicycle_controls(robot, result.states, result.inputs)
    P = result.states[:, list(robot.position)]
    eps = geometry_tolerance(world)  # the labels as the verifier reads them
    return answer(ctx, state, SAT, len(cells) - 1, loop=loop, cells=tuple(cells),
                  labels=tuple(world.labels_at(p, tol=eps) for p in P),
                  states=result.states, inputs=result.inputs, extra=extra)


def verified(ctx: RunContext, state: RunState, cells, loop, result) -> Plan | None:
    """The plan of a feasible candidate if it passes exact verification, else None (counted).

    A verification cut by the time limit raises: no verdict, the run answers
    ``unknown`` (stopped in ``verification``).
    """
    found = plan_of(ctx, state, cells, loop, result)
    with clock(state.tally, "time_verify_s"):
        verdict = verify_plan(found, ctx.truth, ctx.formula, **ctx.question, deadline=state.deadline)
    if verdict.ok:
        return found
    state.tally.failed_verification(verdict.violation)
    return None


def finish(ctx: RunContext, state: RunState, found: Plan) -> Plan:
    """``found`` (verified) re-solved for the objective if that verifies too, its quality in the stats."""
    if state.plan_problem is None:
        problem, session = state.problem, state.session
    else:
        problem, session = state.plan_problem, state.plan_session
    return quality.finish(
        found, problem=problem, session=session, world=ctx.truth, formula=ctx.formula, objective=ctx.objective,
        extra=state.tally.quality, rebuild=lambda result: plan_of(ctx, state, found.cells, found.loop, result),
        verify=lambda p: verify_plan(p, ctx.truth, ctx.formula, **ctx.question),
    )


def found(ctx: RunContext, state: RunState, plan: Plan, horizon: int) -> Found:
    """The verified ``plan`` finished for the objective and stamped at ``horizon``."""
    return Found(restamp(ctx, state, finish(ctx, state, plan), horizon))
