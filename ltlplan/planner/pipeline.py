"""One planner run: the seed's Algorithm 1, extended from reach-avoid to LTL, as a pipeline of stages.

::

    G := ABSTRACT(world)                                # convex cells, adjacency (the context)
    w := a run of G that satisfies φ (product with an automaton), else:
        no run of the proof graph either: unsat         # planner/sources.py, planner/emptiness.py
        else: the relaxations decide                    # planner/relaxed.py
    T := the witness's visits timed by the LP, shortened, verified   # planner/timed.py
    first mode: T is the answer; none and a moving start: brake, then plan from rest   # planner/braking.py
    shortest mode: T bounds
    the exact search over K = 0, 1, 2, ...              # planner/exact.py: SAT proposes, the LP refutes
    an unsat of the abstraction's candidates: the relaxations decide (the real paths)

Each stage returns an outcome of :mod:`~ltlplan.planner.answers` —
:class:`~ltlplan.planner.answers.Found`, :class:`~ltlplan.planner.answers.Proven`
(of the real paths, or only of the abstraction) or
:class:`~ltlplan.planner.answers.GaveUp` — over one frozen
:class:`~ltlplan.planner.context.RunContext` and the run's
:class:`~ltlplan.planner.context.RunState`.  :func:`run` makes both and
returns the answer; :func:`solve` is the algorithm.
"""

from __future__ import annotations

import numpy as np

from ltlplan.continuous import ContinuousProblem, LpSession, TimeLimitReached, formulation_for
from ltlplan.continuous.objective import SEARCH_OBJECTIVE
from ltlplan.errors import SizeLimitReached
from ltlplan.planner.answers import UNSAT_GRAPH, Outcome, Proven, conclude, gave_up
from ltlplan.planner.braking import braked
from ltlplan.planner.budget import Budget
from ltlplan.planner.context import RunContext, RunState, make_context
from ltlplan.planner.exact import exact_search
from ltlplan.plans import Plan
from ltlplan.planner.relaxed import on_real_paths
from ltlplan.planner.sources import graph_proof, witness
from ltlplan.planner.start import drift
from ltlplan.planner.stats import Tally
from ltlplan.planner.timed import timed_stage
from ltlplan.spec import atoms

#: The emptiness check gave no decision (its product exceeded the size budget): the exact search decides alone.
NO_DECISION = object()


def run(world, truth, formula, options, *, graph=None, progress=None,
        label_margin=None) -> tuple[RunContext, RunState, Plan]:
    """One run in ``world`` (the reference point's), its plans verified in ``truth``: context, state and answer.

    ``options``: a :class:`~ltlplan.options.PlanOptions` (its semantics
    resolved); ``label_margin``: a robust plan's tube, what the samples and pieces
    keep from the faces where labels change
    (:class:`~ltlplan.continuous.problem.LabelMargin`).
    """
    tally = Tally()
    tally.mode = options.mode
    state = RunState(tally, Budget.of(options.timeout, started=tally.started), progress=progress)
    ctx = make_context(world, truth, formula, semantics=options.semantics, free_end=options.free_end,
                       samples_only=options.samples_only, objective=options.objective, graph=graph,
                       label_margin=label_margin, tally=tally)
    return ctx, state, conclude(ctx, state, solve(ctx, state, options))


def solve(ctx: RunContext, state: RunState, options) -> Outcome:
    """The algorithm of the module docstring over ``ctx``."""
    try:
        found = witness(ctx, state)
    except SizeLimitReached as exc:  # no decision from the automaton: the exact search decides alone
        state.tally.automaton_limit = str(exc)
        found = NO_DECISION
    except TimeLimitReached as exc:
        return gave_up(ctx, exc.stage, 0)
    try:
        if found is None and graph_proof(ctx, state):
            return Proven(UNSAT_GRAPH, 0)
    except TimeLimitReached as exc:
        return gave_up(ctx, exc.stage, 0)
    state.use(*lp(ctx, state.deadline))
    if found is None:  # the cell graph has no run, the proof graph has one: only the relaxation can describe a plan
        return _braked(ctx, state, options) or on_real_paths(ctx, state, options)
    upper = None
    if found is not NO_DECISION:
        try:
            upper = timed_stage(ctx, state, found, max_horizon=options.max_horizon)
        except TimeLimitReached as exc:
            return gave_up(ctx, exc.stage, 0)
        if upper is not None and options.mode == "first":
            return upper
        if upper is None and (fast := _braked(ctx, state, options)) is not None:
            return fast
    outcome = exact_search(ctx, state, upper, options)
    if isinstance(outcome, Proven) and not outcome.real:
        return on_real_paths(ctx, state, options)
    return outcome


def _braked(ctx: RunContext, state: RunState, options) -> Outcome | None:
    """The braking stage's plan (a moving start, first mode; :mod:`~ltlplan.planner.braking`), or None."""
    if options.mode != "first":
        return None
    try:
        return braked(ctx, state, options, run)
    except TimeLimitReached:
        return None


def lp(ctx: RunContext, deadline: float) -> tuple[ContinuousProblem, LpSession]:
    """CON-PLAN's problem and session: the transition rows of every adjacent pair, the margin on the formula's faces.

    For a moving start the segment-safe sets are widened along its drift
    (:func:`~ltlplan.planner.start.drift`): near a corner it passes at speed,
    the robot must cross a wedge cell's diagonal as its momentum carries it.
    An LP cut short by the deadline raises TimeLimitReached: no verdict, no lemma.
    """
    robot = ctx.robot
    problem = ContinuousProblem.build(robot, ctx.graph, samples_only=ctx.samples_only,
                                      formulation=formulation_for(np.asarray(robot.A).shape[0]), atoms=atoms(ctx.formula),
                                      objective=SEARCH_OBJECTIVE[ctx.objective], labels=ctx.label_margin,
                                      widen_along=drift(robot))
    return problem, LpSession(problem, deadline=deadline)
