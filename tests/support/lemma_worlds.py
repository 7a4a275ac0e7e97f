"""Small hand-built worlds of box cells for the counterexample tests, and their oracle audits.

A corridor and an L-shaped corner, single and double integrators with tight
input bounds, with and without state bounds, with and without segment
constraints: :data:`instances` draws them, :func:`make_problem` builds the
planner's problem and :func:`oracle_instance` adds the independent oracle's
:class:`~tests.support.lemma_audit.Audit` of every candidate up to a bound.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from ltlplan.continuous import ContinuousProblem
from ltlplan.world import Robot
from tests.support.box_instances import box_cells, integrator_chain
from tests.support.lemma_audit import Audit


WORLDS = {
    # three cells in a row
    "corridor": [[[0, 3], [0, 2]], [[3, 6], [0, 2]], [[6, 9], [0, 2]]],
    # an L: corner, east arm, north arm (the arms are not adjacent)
    "ell": [[[0, 2], [0, 2]], [[2, 6], [0, 2]], [[0, 2], [2, 6]]],
}


def make_robot(world, order, dt, u_max, frac, vel, vbound):
    """The robot of an instance: an integrator chain starting in the first cell."""
    A, B = integrator_chain(order, 2, dt)
    box = np.asarray(WORLDS[world][0], float)
    p0 = box[:, 0] + np.asarray(frac) * (box[:, 1] - box[:, 0])
    x0 = np.concatenate([p0, vel]) if order == 2 else p0
    bounds = None
    if vbound is not None and order == 2:
        bounds = np.array([[-np.inf, np.inf]] * 2 + [[-vbound, vbound]] * 2)
        x0[2:] = np.clip(x0[2:], -vbound, vbound)
    return Robot(A, B, (0, 1), x0, u_max, bounds)


def make_problem(world, order, dt, u_max, frac, vel, vbound, samples_only, formulation="condensed"):
    cells, edges = box_cells(WORLDS[world])
    robot = make_robot(world, order, dt, u_max, frac, vel, vbound)
    problem = ContinuousProblem.build(robot, cells, adjacency=edges, samples_only=samples_only, formulation=formulation)
    return problem, edges


def oracle_instance(inst, max_bound):
    """The planner's problem of ``inst`` and an oracle :class:`Audit` of its candidates up to ``max_bound``.

    The oracle gets the robot and the cells, never the problem: only the margin δ (for the
    tolerance) and whether segments are constrained (``samples_only``) are read off it.
    """
    problem, edges = make_problem(*inst)
    robot = make_robot(*inst[:7])
    cells = list(box_cells(WORLDS[inst[0]])[0])
    audit = Audit(robot, cells, edges, (0,), max_bound, problem.margin, segments=not inst[7])
    return problem, edges, audit


instances = st.tuples(
    st.sampled_from(sorted(WORLDS)),
    st.sampled_from([1, 2]),
    st.sampled_from([0.5, 1.0]),
    st.floats(0.2, 2.0),
    st.tuples(st.floats(0.05, 0.95), st.floats(0.05, 0.95)),
    st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5)),
    st.one_of(st.none(), st.floats(0.3, 1.5)),
    st.booleans(),
    st.sampled_from(["condensed", "sparse"]),
)
