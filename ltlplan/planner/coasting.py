"""Where a moving start carries the robot: the cells of its quickest stop, a prefix for the witness.

A robot that starts moving (x̄ is no equilibrium) cannot begin with every run
of the cell graph: its momentum carries it some way first.  The product's
witness does not know that, and when its first moves go against the momentum
the timing search, which changes durations and never visits, fails at once
(a fast start: x̄ = (5, 5, 2, 2) in an open 10 × 10 world, ``G F a & G F b`` with b to the north-west; the witness heads for b,
the robot must pass a's corner at (7, 7) first; ``unknown`` at 30 s).

The robot's quickest stop from x̄
(:func:`~ltlplan.continuous.stopping.quickest_stop`: the fewest steps to an
equilibrium within the inputs' and states' bounds, obstacles ignored, so it
is only a guide) is an LP question, answered in :mod:`ltlplan.continuous.stopping`
like every other LP of a run.  The cells its samples lie in give the visits the
robot makes anyway; the planner then asks the product for a witness that
starts with them (:func:`~ltlplan.planner.witnesses.prefixed_graph`), and
times and verifies it like any other.

The same LP with a *lead* — cells the first samples must lie in — says where
a robot can come to rest after a free-end timing of the witness
(:func:`settled_visits`): a finite mission for a robot that cannot rest in
its goal (a mass on a spring rests only where the spring can be held) is
planned through the goal and on to a place of rest.
"""

from __future__ import annotations

import math

import numpy as np

from ltlplan.continuous import ContinuousProblem, LpSession, stopping
from ltlplan.continuous.generalize import cell_path
from ltlplan.continuous.stopping import quickest_stop

#: The stop after a free-end timing may take max(SETTLE_MIN, 2 (K + 1)) steps ...
SETTLE_MIN = 32
#: ... after the timing's durations scaled by one of these (:func:`settled_visits`).
SETTLE_SCALES = (1.0, 1.25, 1.5, 2.0, 3.0)
#: How far ahead, as a fraction of the last step, a sample on a boundary is placed (see :func:`stopping_visits`).
LOOK_AHEAD = 1e-3


def rests_in(robot, arrays, cell, *, session: LpSession | None = None) -> bool:
    """Whether the robot has an equilibrium in ``cell`` (:func:`~ltlplan.continuous.stopping.rests_in`).

    A necessary condition for the at-rest ending in that cell.  ``session``:
    the run's, whose stats count the LP (``equilibrium``); without one the
    LP is solved in a session of its own (``robot`` and its ``arrays``).
    """
    if session is None:
        session = LpSession(ContinuousProblem(robot, arrays, (), {}))
    return stopping.rests_in(session, cell)


def stopping_visits(graph, session, initial, *, tol: float, start: np.ndarray | None = None,
                    deadline: float | None = None) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
    """The cells the quickest stop's samples pass, as ``(visits, samples per visit)``; or None.

    The stop is from ``start`` (default x̄) and its first visit is in
    ``initial``.  None when the start is an equilibrium, no
    stop exists within :data:`~ltlplan.continuous.stopping.STOP_LIMIT` or a sample lies in no cell (an
    obstacle).  A cell is kept while it holds the samples; a sample on a
    boundary goes to the cell its motion enters (x̄ on a vertex shared by
    several start cells: the one the robot moves into); a jump over cells (a
    fast robot) is bridged by a shortest path of the graph, whose cells hold
    no sample (0 in the counts).  ``session`` is the run's
    :class:`~ltlplan.continuous.session.LpSession` (its problem's robot and
    state bounds, and its cell paths; the stop's LPs are counted in its stats);
    ``deadline`` as in :func:`~ltlplan.continuous.stopping.quickest_stop`.
    """
    states = quickest_stop(session, free_box(graph), start=start, deadline=deadline)
    if states is None or len(states) == 1:
        return None
    return _visits_along(graph, session, states[:, list(session.problem.robot.position)], initial, tol)


def free_box(graph) -> tuple[np.ndarray, np.ndarray]:
    """The bounding box of the free space (the cells' vertices)."""
    pts = np.vstack([c.vertices for c in graph.cells])
    return pts.min(axis=0), pts.max(axis=0)


def _visits_along(graph, session, path: np.ndarray, initial, tol: float) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
    """``(visits, samples per visit)`` of the positions ``path`` (see :func:`stopping_visits`), or None if one is in no cell."""
    visits: list[int] = []
    counts: list[int] = []
    for t, p in enumerate(path):
        here = graph.locate(p, tol=tol)
        if t == 0:
            here = [c for c in here if c in set(initial)]
        if not here:
            return None
        if len(here) > 1:
            # a sample on a boundary (a start on a vertex; a quickest stop often ends exactly on a face)
            # counts in the cells the motion goes into: those holding a point just ahead along the next
            # step (the last step for the stop's last sample)
            step = path[t + 1] - p if t + 1 < len(path) else p - path[t - 1]
            ahead = [c for c in graph.locate(p + LOOK_AHEAD * step, tol=tol) if c in here]
            here = ahead or here
        if visits and visits[-1] in here:
            counts[-1] += 1
            continue
        near = [c for c in here if visits and c in graph.adjacency[visits[-1]]]
        if visits and not near:
            bridge = cell_path(session, visits[-1], here[0])
            if bridge is None:
                return None
            visits += bridge[1:-1]
            counts += [0] * (len(bridge) - 2)
        visits.append((near or here)[0])
        counts.append(1)
    return tuple(visits), tuple(counts)


def settled_visits(graph, session, timing, *, tol: float,
                   deadline: float | None = None) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
    """The visits of a free-end ``timing`` followed by a stop: ``(visits, durations)`` to time at rest; or None.

    A finite mission's plan ends at rest, and the product's witness ends by
    staying in its last cell; some robots cannot come to rest there (an
    unstable n = 12 system whose internal states must return to 0: it cannot
    rest inside its 2 m goal within 60 samples, but can pass it and rest
    elsewhere).  The robot's own stop says where it can rest: one LP
    (:func:`~ltlplan.continuous.stopping.quickest_stop` with a lead) asks for a trajectory
    through the timing's cells that then comes to rest within the free
    space's bounding box in at most max(:data:`SETTLE_MIN`, 2 (K + 1))
    steps; when there is none, the timing's durations are scaled by each of
    :data:`SETTLE_SCALES` in turn (arriving faster than the stop allows is
    the usual reason: that system must take 22 samples to its goal, not the
    20 the free end needs).  The visits are the timing's then the stop's
    cells, the durations the lead's and the stop's samples per visit (1
    across a bridge).  None when no scale gives a stop or a stop sample lies
    in no cell (an obstacle in the way).  ``timing`` is a
    :class:`~ltlplan.planner.timing.Timing` without a loop.
    """
    robot, cells = session.problem.robot, session.problem.cells
    limit, box = max(SETTLE_MIN, 2 * len(timing.cells)), free_box(graph)
    for scale in SETTLE_SCALES:
        durations = [max(d, math.ceil(scale * d)) for d in timing.durations]
        lead = [cells[v] for v, d in zip(timing.visits, durations) for _ in range(d)]
        states = quickest_stop(session, box, lead=lead, limit=limit, probe_limit=True, deadline=deadline)
        if states is not None:
            break
    else:
        return None
    visits, K = list(timing.visits), len(lead) - 1
    if len(states) > K + 1:  # not at rest at the lead's end
        tail = _visits_along(graph, session, states[K:, list(robot.position)], (timing.visits[-1],), tol)
        if tail is None:
            return None
        stop_visits, counts = tail
        durations[-1] += counts[0] - 1  # the stop's first sample is the lead's last
        visits += stop_visits[1:]
        durations += [max(1, c) for c in counts[1:]]
    return tuple(visits), tuple(durations)
