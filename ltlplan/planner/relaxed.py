"""The relaxation that confirms an ``unsat`` from the dynamics: the samples in free space, nothing more.

The exact search's candidate LP (:mod:`ltlplan.continuous.candidate`) is a
*restriction* of what a plan is: a move between cells i and j needs both
samples, and the arc's control points, in the segment-safe set
``Q_ij ⊆ cell_i ∪ cell_j`` (:mod:`ltlplan.continuous.transitions`), the next
sample must be in a neighbouring cell, and rows are tightened by the margin.
A robot crossing a wedge-shaped cell at an obstacle's corner faster than
one sample per cell flies a verified plan that no candidate describes: a
double integrator at (4, 5.6) moving at 2.3 m/s towards a 2 × 2 block whose
near face is 2 m ahead can pass above it (it rises 0.68 m before reaching
the face), but the decomposition's diagonal from the block's corner makes
``Q`` the corner's quadrant, which two consecutive samples cannot both be
in at that speed — and the search proved every run infeasible.

Every verified plan, read at its samples, is a candidate of the relaxation
built here: each sample ``p_t`` (t >= 1) lies in a cell whose labels are its
letter (a sample of a plan is on no boundary of a region of the formula),
consecutive samples in *any* two cells (the complete graph: a segment may
pass through others), with only the cell rows of the samples (no segment or
arc rows) and the margin only where a plan's sample is strict: τ = δ / 10
(the LP's resolution) inside the faces that lie on a boundary all along
(:func:`proof_problem`; a robust run's label margin is part of the problem
it poses and stays); the dynamics, the input and state bounds at the
samples, ``x_0 = x̄`` and the ending are the real ones.  So when the same
search over the relaxation proves every bound infeasible, no plan exists —
exactly, but for two limits of 1e-7 of the world's scale: a plan none of
whose samples keeps τ inside the line of a boundary face of its cell (a
sample that close to a boundary, or beyond the end of a face at a corner
almost straight), and a plan whose sample t >= 1 sits exactly on a start
lying on a boundary (the verifier exempts it; the relaxation keeps τ there
but at step 0, forced steps and a lasso's closing step).  Without any
margin the proof misses every mission whose plans would have to land exactly
on a boundary (a single integrator 1 m from a region at ū dt = 1 m, told to
leave it in one step): τ makes those proofs.  The plan itself keeps the
margin: a feasible candidate is solved again with the run's margin δ
(``default_margin``: without it the LP puts samples *on* boundaries, which
the verifier refuses), then with δ / 10 (:data:`PLAN_MARGIN_DIVISOR`), and
the trajectory is verified like any other; a candidate feasible without the
margin but with neither is set aside unproven (``stats.margin_candidates``),
so the run can no longer answer ``unsat``.  The margin is thus no limit of
the proof: a mission whose plans all pass within δ of a boundary is
``sat`` (within δ / 10) or ``unknown``, never ``unsat``.

Measured: the wrong ``unsat`` above (``G !a``, ``F b``) and a second one in
``python -m benchmarks.moving_starts 40`` (problem 10: a start at
(6.77, 1.08) beside a wedge cell, moving at (0.69, −0.57) m/s, ``!b U a``)
are planned on the relaxation now (sat, verified, in 1.2–1.6 s); the
proven collisions of ``tests/test_planner_relaxed.py`` stay ``unsat``
(1–1.5 s); a relaxation that runs out of time answers ``unknown``.

**The refined relaxation** (:func:`refined_robot`, tried first) proves another
problem that contains every plan, for formulas without ``X`` under LTL when the path
between samples counts (not ``samples_only``): the plan's path sampled r
times as often is a trajectory of the robot with step dt / r under the held
input, every point of the path is in a cell whose labels are the piece's
letter before or after its switch (so the refined word is the samples' up to
stuttering), with no margin (a path point may come arbitrarily close to a
boundary it crosses).  The state bounds are a statement about the samples
only: between samples only those that provably hold there are kept
(:func:`refined_robot`).  That every path point lies in a cell whose labels
are its letter needs regular labels and no fixed letter
(:func:`~ltlplan.planner.emptiness.cells_hold_path_letters`; else the
refined relaxation is not tried).  It only proves: a feasible candidate of
it ends it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ltlplan.continuous import ContinuousProblem, LpSession
from ltlplan.continuous.dynamics import LpArrays
from ltlplan.continuous.problem import LABEL_ROW, RELATIVE_MARGIN, boundary_rows, default_margin
from ltlplan.planner.answers import Outcome, Proven
from ltlplan.planner.context import Checker, RunContext, RunState
from ltlplan.planner.emptiness import cells_hold_path_letters
from ltlplan.planner.exact import exact_search
from ltlplan.spec.transform import stutter_invariant
from ltlplan.spec import atoms
from ltlplan.world.models import Robot, double_integrator, single_integrator

#: The finer time grid of the refined relaxation: dt / REFINE.
REFINE = 4
#: A feasible candidate of the plain relaxation is solved with the run's margin δ, then with δ / this (still
#: above HiGHS's feasibility tolerance of 1e-7: δ is 1e-6 of the world's scale, at least 1e-6), before it is
#: set aside: a plan whose samples must come within δ of a boundary the verifier still accepts.
PLAN_MARGIN_DIVISOR = 10.0

def complete_adjacency(n: int) -> list[tuple[int, ...]]:
    """Every cell a neighbour of every other (staying put is the encoder's own move)."""
    return [tuple(j for j in range(n) if j != i) for i in range(n)]


def relaxed_problem(problem: ContinuousProblem, robot: Robot | None = None, *,
                    margin: float | None = None, real=None) -> ContinuousProblem:
    """``problem`` with only the samples' cell rows (no segment or arc rows), for ``robot``, ``margin``, ``real`` if given.

    The cells, transitions and real rows do not depend on the robot; its LP
    arrays do.  ``real``: the rows that get the margin, per cell.
    """
    changes = {} if robot is None else {"robot": robot, "arrays": LpArrays.of(robot)}
    if margin is not None:
        changes["margin"] = margin
    if real is not None:
        changes["real"] = tuple(real)
    return dataclasses.replace(problem, samples_only=True, **changes)


def refined_robot(robot: Robot, r: int) -> Robot | None:
    """The robot sampled r times as often (a model with a time step), or None for a system without one.

    A plan's samples and the points of its path at the times ``t + k dt / r``
    are a trajectory of this robot: the held input is one admissible input
    sequence of it.  The state bounds bound the samples only (docs/design.md,
    "What a plan means"); the refined robot keeps those that hold between
    samples too: every bound of a single integrator (its state is the
    position, which moves along the chord, and a box is convex) and the
    velocity bounds of a double integrator (its velocity moves linearly:
    ``v(t + s dt) = (1 - s) v_t + s v_{t+1}``).  A double integrator's
    position bounds are dropped: its arc bulges up to ``ū dt² / 8`` past the
    chord, so a plan's path may leave a position bound between two samples
    within it (x ≤ 5 with samples at 4.9, the arc's peak at 5.15).
    """
    makers = {"double_integrator": double_integrator, "single_integrator": single_integrator}
    if robot.model not in makers or robot.dt is None:
        return None
    A, B = makers[robot.model](len(robot.position), robot.dt / r)
    bounds = robot.state_bounds
    if bounds is not None and robot.model == "double_integrator":
        bounds = np.array(bounds, dtype=float)
        bounds[list(robot.position)] = (-np.inf, np.inf)
    return dataclasses.replace(robot, A=A, B=B, dt=robot.dt / r, state_bounds=bounds)



def proof_problem(ctx: RunContext, problem: ContinuousProblem) -> ContinuousProblem:
    """The plain relaxation's LPs for the proof: the margin τ = δ / 10 on the boundary rows only.

    A plan's sample t >= 1 is on no boundary, so it lies strictly inside every
    face of its cell that is a boundary all along
    (:func:`~ltlplan.continuous.problem.boundary_rows`); τ is that strictness
    at the LP's resolution (HiGHS's feasibility tolerance is 1e-7; δ / 10 is
    1e-7 of the world's scale, at least 1e-7).  The faces only partly on a
    boundary get none (a sample may lie on their shared part).  A robust run
    keeps its tube's label margin on the faces where labels change
    (:data:`~ltlplan.continuous.problem.LABEL_ROW`): it is part of the
    problem that run poses.
    """
    graph = ctx.graph
    scale = max(1.0, default_margin(graph.cells) / RELATIVE_MARGIN)
    rows = boundary_rows(graph.cells, dict(zip(graph.edges, graph.measures)), atoms(ctx.formula), scale=scale)
    rows = tuple(np.where(np.asarray(own) == LABEL_ROW, LABEL_ROW, r).astype(np.int8) for r, own in zip(rows, problem.real))
    return relaxed_problem(problem, margin=problem.margin / PLAN_MARGIN_DIVISOR, real=rows)


def _session(state: RunState, problem: ContinuousProblem, deadline: float) -> LpSession:
    """A session for a relaxation's LPs that counts into the run's LP counts."""
    session = LpSession(problem, deadline=deadline)
    session.stats = state.session.stats
    return session


def plain(ctx: RunContext, state: RunState) -> tuple[RunContext, RunState]:
    """The plain relaxation of the run (module docstring): its context and state.

    Its LPs are :func:`proof_problem`'s; a feasible candidate is solved again
    with the run's margin on every real row, then a tenth of it (a robust
    run's label rows keeping its label margin), and verified as a plan
    (:attr:`~ltlplan.planner.context.Checker.RESOLVE`).
    """
    problem = state.problem
    margins = sorted({problem.margin, problem.margin / PLAN_MARGIN_DIVISOR}, reverse=True)
    plans = tuple((p, _session(state, p, state.deadline)) for p in (relaxed_problem(problem, margin=m) for m in margins))
    proof = proof_problem(ctx, problem)
    variant = dataclasses.replace(ctx, adjacency=tuple(complete_adjacency(len(ctx.cells))), checker=Checker.RESOLVE)
    return variant, state.variant(problem=proof, session=_session(state, proof, state.deadline), plans=plans)


def refined(ctx: RunContext, state: RunState) -> tuple[RunContext, RunState] | None:
    """The refined relaxation: the robot sampled :data:`REFINE` times as often, a proof device only; or None.

    For formulas without ``X`` under LTL whose path between samples counts
    (the path's labels between samples are the samples' letters up to
    stuttering, so a plan's refined word satisfies such a formula), with
    regular labels and no fixed letter.  Its steps are shorter than a thin
    wall, which the samples of the plain relaxation can jump: a double
    integrator at 2 m/s towards a 0.5 m wall at dt 0.5 is proven to collide
    in 0.5 s on dt / 4, while the plain relaxation's candidates jump the
    wall, fail verification one by one and leave it ``unknown``
    (tests/test_planner_relaxed.py).  A feasible candidate of it ends it
    (:attr:`~ltlplan.planner.context.Checker.PROOF_ONLY`).
    """
    robot = refined_robot(ctx.robot, REFINE)
    if (robot is None or ctx.ltlf or ctx.samples_only or not stutter_invariant(ctx.formula)
            or not cells_hold_path_letters(ctx.world, ctx.graph, atoms(ctx.formula), ctx.letters)):
        return None
    variant = dataclasses.replace(ctx.with_robot(robot), adjacency=tuple(complete_adjacency(len(ctx.cells))),
                                  checker=Checker.PROOF_ONLY)
    problem = relaxed_problem(state.problem, robot, margin=0.0)
    budget = state.budget.refined(state.tally.elapsed())
    return variant, state.variant(problem=problem, session=_session(state, problem, budget.deadline), budget=budget)


def on_real_paths(ctx: RunContext, state: RunState, options) -> Outcome:
    """The answer on the robot's real paths for an ``unsat`` of the abstraction: a proof, a plan, or a limit.

    The abstraction's ``unsat`` (its cell graph has no run, or its lemmas rule
    out every run) speaks of its candidates, a restriction of the plans; the
    outcome returned speaks of the plans: :class:`Proven` when the refined
    relaxation (tried first) or the plain one, which every plan satisfies,
    has no candidate (the module docstring); a verified plan of the plain
    relaxation (:class:`~ltlplan.planner.answers.Found`); or a limit.
    ``options`` as :func:`~ltlplan.planner.exact.exact_search`'s.
    """
    tally = state.tally
    fine = refined(ctx, state)
    if fine is not None:
        outcome = exact_search(*fine, None, options)
        if isinstance(outcome, Proven):
            tally.unsat_lemmas = [f"(steps of dt / {REFINE}: the path between samples)"] + list(tally.unsat_lemmas)
            tally.lower_bound = math.ceil(tally.lower_bound / REFINE)  # in the robot's own steps
            return Proven(outcome.reason, math.ceil(outcome.horizon / REFINE))
    return exact_search(*plain(ctx, state), None, options)
