"""A moving start's stage before the exact search: brake first, then plan from rest.

A robot that starts fast is carried across several cells between two
samples, which no candidate of the abstraction describes (a move needs both
samples in two neighbouring cells): a double integrator leaving a 0.45 m
wide start region at 1.5 m/s passes a corner shared by three cells in its
first step, the timing search and the exact search find nothing, and only the
relaxation (:mod:`~ltlplan.planner.relaxed`) plans it, in minutes.

Here the robot first follows its quickest stop (:func:`~ltlplan.continuous.stopping.quickest_stop`:
the fewest steps ``s`` to an equilibrium within the input and state bounds,
obstacles ignored), ``x_0 … x_s``, and the rest is a plan from the
equilibrium ``x_s`` of the formula progressed through the stop's letters
(:func:`~ltlplan.spec.progression.progress_word`)::

    σ_0 … σ_{s-1} w' ⊨ φ   ⇔   w' ⊨ prog(φ, σ_0 … σ_{s-1})

The plan is the stop's samples followed by the rest's, its loop shifted by
``s``, and it is verified against φ like any other plan (the stop's path
between samples included).  The stage is sound by that verification and
complete for nothing: a stop through an obstacle, a safety part the stop
breaks (the progression is ``0``) or a rest without a plan in its share of
the time leave the answer to the exact search.  Under each semantics (LTL
over infinite runs, LTLf, a free end) with its own progression; no
disturbance (a robust run's tube starts at x̄) and no unicycle (the flat
model's heading at rest).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ltlplan.continuous import TimeLimitReached
from ltlplan.continuous.stopping import quickest_stop
from ltlplan.errors import WorldError
from ltlplan.options import Mode
from ltlplan.planner.answers import Found, answer
from ltlplan.planner.budget import clock
from ltlplan.planner.coasting import free_box
from ltlplan.planner.context import RunContext, RunState
from ltlplan.plans import SAT
from ltlplan.spec import atoms
from ltlplan.spec.formula import FALSE, TRUE
from ltlplan.spec.progression import progress_word
from ltlplan.verify import geometry_tolerance, verify_plan
from ltlplan.world.paths import control_points

#: The share of the time left that the plan from rest may take.
SHARE = 0.3
#: The fractions of its control points' overshoot a refused stop's box is shrunk by, in turn.
SHRINKS = (0.25, 0.5, 1.0)
#: The rest's counters added to the run's.
_COUNTED = ("iterations", "sat_calls", "lp_calls", "clauses_learned", "time_automaton_s", "time_sat_s", "time_lp_s",
            "time_verify_s", "time_timing_s")


def braked(ctx: RunContext, state: RunState, options, run) -> Found | None:
    """A verified plan that brakes first and then follows a plan from rest (module docstring), or None.

    ``run`` is :func:`ltlplan.planner.pipeline.run` (the rest is one run of its own, in the same cell graph).
    """
    robot = ctx.robot
    if (ctx.label_margin is not None or robot.disturbance is not None
            or getattr(robot, "model", None) == "unicycle" or state.budget.expired()):
        return None
    with clock(state.tally, "time_timing_s"):
        stop = _stop_in_box(ctx, state)
    if stop is None:  # no stop, or one through an obstacle (its LP ignores them): no rest is worth planning
        return None
    X, U, cells, labels = stop
    s = len(U)
    words = "ltlf" if ctx.ltlf else "free" if ctx.free_end else "ltl"
    rest_formula = progress_word(ctx.formula, [letter & atoms(ctx.formula) for letter in labels[:-1]], semantics=words)
    if rest_formula == FALSE:
        return None
    limit = None if options.max_horizon is None else options.max_horizon - s
    if limit is not None and limit < 0:
        return None
    try:
        worlds = _starting_at(ctx.world, X[-1]), _starting_at(ctx.truth, X[-1])
    except WorldError:  # the stop ends outside the state bounds by the LP's tolerance: no start for the rest
        return None
    sub = dataclasses.replace(options, mode=Mode.FIRST, max_horizon=limit, timeout=SHARE * state.budget.left())
    _, _, rest = run(*worlds, rest_formula, sub, graph=ctx.graph)
    for name in _COUNTED:
        setattr(state.tally, name, (getattr(state.tally, name) or 0) + (getattr(rest.stats, name) or 0))  # None: not run
    if rest.status != SAT:
        return None
    plan = answer(ctx, state, SAT, s + rest.horizon, loop=None if rest.loop is None else s + rest.loop,
                  cells=cells[:-1] + tuple(rest.cells), labels=labels[:-1] + tuple(rest.labels),
                  states=np.vstack([X[:-1], rest.states]), inputs=np.vstack([U, rest.inputs]))
    if not _verified(ctx, state, plan, ctx.formula):
        return None
    state.tally.time_first_plan_s = state.tally.elapsed()
    state.tally.first_horizon = plan.horizon
    return Found(plan)


def _verified(ctx: RunContext, state: RunState, plan, formula) -> bool:
    """Whether ``plan`` passes the verifier against ``formula`` within the time limit.

    A failure is not the search's: it sets aside no candidate, so it is not counted among the run's
    verification failures (which forbid an ``unsat``).
    """
    with clock(state.tally, "time_verify_s"):
        try:
            return verify_plan(plan, ctx.truth, formula, **ctx.question, deadline=state.deadline).ok
        except TimeLimitReached:
            return False


def _exact(ctx: RunContext, states: np.ndarray):
    """The stop's states as exact dynamics ``(X, U, cells, labels)``, every sample in a cell; or None."""
    robot = ctx.robot
    A, B = np.asarray(robot.A, float), np.asarray(robot.B, float)
    X = np.array(states, float)
    X[0] = robot.x0
    U = np.empty((len(X) - 1, B.shape[1]))
    for t in range(len(U)):  # the LP's inputs, recovered and clipped, then the states they give exactly
        U[t] = np.clip(np.linalg.lstsq(B, X[t + 1] - A @ X[t], rcond=None)[0], -robot.u_max, robot.u_max)
        X[t + 1] = A @ X[t] + B @ U[t]
    eps = geometry_tolerance(ctx.world)
    cells, labels = [], []
    for p in X[:, list(robot.position)]:
        here = ctx.graph.locate(p, tol=eps)
        if not here:  # the stop passes an obstacle or leaves the workspace
            return None
        cells.append(here[0])
        labels.append(ctx.world.labels_at(p, tol=eps))
    return X, U, tuple(cells), tuple(labels)


def _stop_in_box(ctx: RunContext, state: RunState):
    """The quickest stop as exact dynamics ``(X, U, cells, labels)`` that the verifier accepts alone, or None.

    The stop's LP bounds the samples by the free space's box, shrunk by the planner's margin (a stop that ends
    on the box's face is no start for the rest).  Its path between samples lies in the hull of each piece's
    control points (:func:`~ltlplan.world.paths.control_points`): a stop the verifier refuses is solved again in
    the box shrunk further by :data:`SHRINKS` of the control points' overshoot (the whole overshoot keeps the
    hull, hence the path, in the box; less may do).  A refused stop whose control points are inside the box
    meets an obstacle: None.
    """
    robot = ctx.robot
    lo, hi = free_box(ctx.graph)
    margin = state.problem.margin
    shrinks, over = [margin], None
    while shrinks:
        shrink = shrinks.pop(0)
        try:
            states = quickest_stop(state.session, (lo + shrink, hi - shrink), deadline=state.deadline)
        except TimeLimitReached:
            return None
        stop = None if states is None or len(states) < 2 else _exact(ctx, states)
        if stop is None:  # no stop in this box, nor in a smaller one
            return None
        X, U, cells, labels = stop
        if _verified(ctx, state, answer(ctx, state, SAT, len(U), cells=cells, labels=labels, states=X, inputs=U), TRUE):
            return stop
        if over is None:
            points = np.vstack([control_points(robot, X, t)[1:-1] for t in range(1, len(U))] or
                               [np.zeros((0, len(lo)))])
            over = float(np.max(np.maximum(points - (hi - margin), (lo + margin) - points), initial=0.0))
            if over <= 0.0:
                return None
            shrinks = [margin + f * over for f in SHRINKS]
    return None


def _starting_at(world, x0: np.ndarray):
    """``world`` with its robot starting at ``x0``."""
    return dataclasses.replace(world, robot=dataclasses.replace(world.robot, x0=np.asarray(x0, float)))
