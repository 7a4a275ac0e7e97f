"""What one robot's mission becomes before the pipeline runs: a point, a body in its configuration space, a tube.

Each variant is ``(world, formula, options, *, graph, progress) -> (run, answer)``,
``run`` being the :func:`~ltlplan.planner.pipeline.run` whose answer it is
(``(context, state)``: an ``unsat`` is explained in it), or None:

* :func:`point`: the robot is its reference point;
* :func:`footprint`: a robot with a body is planned in a configuration
  space (:mod:`ltlplan.world.cspace`) and verified on its body;
* :func:`robust`: a disturbed robot's nominal is planned on the world its
  tube tightens (:mod:`ltlplan.continuous.robust`).

:func:`variant_for` chooses.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ltlplan.continuous.problem import RELATIVE_MARGIN
from ltlplan.planner.budget import Budget
from ltlplan.planner.pipeline import run
from ltlplan.plans import FREE, STAY, UNKNOWN, UNSAT, Dynamics, Plan
from ltlplan.continuous.robust import UNSAT_PREFIX, tighten
from ltlplan.plans import PlanStats
from ltlplan.verify.verifier import tube_violation
from ltlplan.spec import atoms
from ltlplan.world.cspace import configuration_world, start_is_free
from ltlplan.world.footprint import polytope_name, round_sides

#: A footprint that reaches less than this fraction of the LP's margin δ from its centre is planned for its
#: reference point (the margin keeps it off the walls); larger ones in their configuration space.
SMALL_BODY = 0.5


def variant_for(world):
    """The variant that plans ``world``'s robot."""
    if world.robot.disturbance is not None:
        return robust
    return point if world.robot.footprint.is_point else footprint


def point(world, formula, options, *, graph=None, progress=None, label_margin=None):
    """The robot as its reference point: one run in ``world``."""
    ctx, state, answer = run(world, world, formula, options, graph=graph, progress=progress,
                             label_margin=label_margin)
    return (ctx, state), answer


def footprint(world, formula, options, *, graph=None, progress=None, label_margin=None):
    """A robot with a footprint: planned in its configuration space, verified on the body.

    A box's configuration space is exact: one run.  A disc's (ball's) is
    bracketed: the outer space's plans are the disc's, but its ``unsat`` is
    not a proof for the disc; then (or when x0 lies in the outer space's
    inflated obstacles, which reach past the disc) the inner space — a
    relaxation, whose ``unsat`` is a proof — is searched with the time left,
    its plans verified on the disc like any other.  A body smaller than
    :data:`SMALL_BODY` of the LP's margin is planned for its reference point:
    its sums' corners would be slivers finer than the LP can place samples
    in, and the point's plans keep the margin from every wall.
    ``stats.configuration`` and ``stats.configuration_note`` say which space
    answered, and why.
    """
    started = time.perf_counter()
    fp = world.robot.footprint
    body, noun = fp.describe(world.dim), "disc" if world.dim == 2 else "ball"
    margin = RELATIVE_MARGIN * max(1.0, float(np.max(np.abs(np.concatenate(world.workspace.bounds)))))

    def run_in(space, *, timeout=options.timeout, graph=graph):
        ctx, state, answer = run(space, world, formula,
                                 dataclasses.replace(options, timeout=timeout), graph=graph, progress=progress,
                                 label_margin=label_margin)
        return (ctx, state), answer

    def noted(found: Plan, space: str, note: str) -> Plan:
        stats = dataclasses.replace(found.stats, configuration=space, configuration_note=note,
                                    time_total_s=time.perf_counter() - started)
        return dataclasses.replace(found, stats=stats)

    if fp.extent < SMALL_BODY * margin:
        done, found = run_in(configuration_world(world, side="point"), graph=None)
        return done, noted(found, "point", f"{body}: smaller than {SMALL_BODY:g} of the planner's margin ({margin:.3g}), "
                           "planned for its reference point (a relaxation: its unsat is a proof; its plans keep the margin "
                           "from the walls and are verified on the body)")
    outer = configuration_world(world, side="outer")
    if fp.exact:
        done, found = run_in(outer)
        return done, noted(found, "exact", f"{body}: planned in its exact configuration space")
    polytope = polytope_name(world.dim, round_sides(fp, world.dim, world.scale))
    if start_is_free(outer):
        done, found = run_in(outer)
        if found.status != UNSAT:
            return done, noted(found, "outer", f"{body}: planned around it, in the configuration space of a "
                               f"circumscribed {polytope} (its plans are the {noun}'s)")
        why = f"the circumscribed {polytope}'s configuration space has no plan ({found.stats.unsat_reason})"
    else:
        why = f"x0 lies in the circumscribed {polytope}'s inflated obstacles, which reach past the {noun}"
    left = Budget.of(options.timeout, started=started).sub_timeout()
    done, found = run_in(configuration_world(world, side="inner"), timeout=left, graph=None)
    return done, noted(found, "inner", f"{body}: {why}; planned in the configuration space of an inscribed {polytope}, "
                       "a relaxation (its unsat is a proof; its plans are verified on the body)")


def robust(world, formula, options, *, graph=None, progress=None):
    """The nominal of a disturbed robot, planned on its tightened world (:mod:`ltlplan.continuous.robust`).

    The tube's body, input and state bounds tighten the world; the tube's
    label margin keeps every sample's tube on one side of each label face.
    The plan's ``extra["robust"]`` holds K and the tube's bounds.  An
    ``unsat`` says what it proves: no plan for this feedback law and tube;
    it is not explained (run None).
    """
    started = time.perf_counter()
    tight = tighten(world, atoms(formula), formula=formula)
    if tight.world is None:
        stats = PlanStats(unsat_reason=f"{UNSAT_PREFIX}: {tight.reason}", time_total_s=time.perf_counter() - started)
        return None, Plan(status=UNSAT, spec=str(formula), horizon=0, dynamics=Dynamics.of(world.robot), stats=stats,
                          semantics=options.semantics, end=FREE if options.free_end else STAY)
    nominal = point if tight.world.robot.footprint.is_point else footprint
    _, found = nominal(tight.world, formula, options, graph=graph, progress=progress, label_margin=tight.labels)
    stats = found.stats
    if found.status == UNSAT:
        stats = dataclasses.replace(stats, unsat_reason=f"{UNSAT_PREFIX}: {stats.unsat_reason}")
    if not found.found:
        return None, dataclasses.replace(found, stats=stats)
    P = np.eye(world.robot.n)[list(world.robot.position)]
    found = dataclasses.replace(found, stats=stats, extra={**found.extra, "robust": tight.tube.to_dict(P, len(found.states) - 1)})
    # the pipeline verified the nominal on the tightened world (verify_plan's first check of a disturbed world's
    # plan); what the tube adds is checked here, with this tube
    if tube_violation(found, world, tight, atoms(formula), samples_only=options.samples_only) is None:
        return None, found
    # the margin keeps every sample's and every piece's tube off the label faces it does not cross, so this is a
    # guard, not a path the planner expects
    stats = dataclasses.replace(stats, stopped_in="robust_verification", unsat_reason=None)
    return None, dataclasses.replace(found, status=UNKNOWN, stats=stats)
