"""Where a moving start carries the robot: the cells of its quickest stop, a prefix for the witness.

A robot that starts moving (x̄ is no equilibrium) cannot begin with every run
of the cell graph: its momentum carries it some way first.  The product's
witness does not know that, and when its first moves go against the momentum
the timing search, which changes durations and never visits, fails at once
(the robustness sweep's fast start: x̄ = (5, 5, 2, 2) in an open 10 × 10
world, ``G F a & G F b`` with b to the north-west; the witness heads for b,
the robot must pass a's corner at (7, 7) first; ``unknown`` at 30 s).

The quickest stop from x̄ is the smallest T for which

    x_0 = x̄,  x_{t+1} = A x_t + B u_t,  |u_t|_∞ <= ū,  lower <= x_t <= upper,
    P x_t ∈ [the free space's bounding box],  x_T = A x_T + B w,  |w|_∞ <= ū

is feasible (one LP per T: doubling, then bisection; obstacles are ignored,
so it is only a guide).  The cells its samples lie in give the visits the
robot makes anyway; the planner then asks the product for a witness that
starts with them (:func:`~ltlplan.planner.witnesses.prefixed_graph`), and
times and verifies it like any other.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from ltlplan.continuous.generalize import cell_path
from ltlplan.errors import TimeLimitReached

#: The longest stop looked for, in samples.
STOP_LIMIT = 512
#: How far ahead, as a fraction of the last step, a sample on a boundary is placed (see :func:`stopping_visits`).
LOOK_AHEAD = 1e-3


def _stop(robot, arrays, box, T: int, time_limit: float = np.inf) -> np.ndarray | None:
    """The states ``x_0 .. x_T`` of a stop in T steps (the LP above), or None if there is none.

    None also when HiGHS gives no verdict within ``time_limit`` seconds: the stop is only a guide.
    """
    options = {"time_limit": float(time_limit)} if np.isfinite(time_limit) else {}
    A, B = np.asarray(robot.A, float), np.asarray(robot.B, float)
    n, m = B.shape
    if T == 0:  # is x̄ an equilibrium: x̄ = A x̄ + B w?
        res = linprog(np.zeros(m), A_eq=B, b_eq=robot.x0 - A @ robot.x0, bounds=(-robot.u_max, robot.u_max),
                      method="highs", options=options)
        return robot.x0[None, :] if res.status == 0 else None
    nx, nu = (T + 1) * n, T * m
    eye = sp.identity(n, format="csr")
    # x_{t+1} - A x_t - B u_t = 0 for t < T, then x_T - A x_T - B w = 0
    rows_x = sp.bmat([[sp.csr_matrix((T * n, n)), sp.identity(T * n)]]) - sp.bmat(
        [[sp.kron(sp.identity(T), A), sp.csr_matrix((T * n, n))]])
    rows_u = -sp.kron(sp.identity(T), B)
    dyn = sp.bmat([[rows_x, rows_u, sp.csr_matrix((T * n, m))]])
    rest = sp.bmat([[sp.csr_matrix((n, T * n)), eye - A, sp.csr_matrix((n, nu)), -B]])
    start = sp.bmat([[eye, sp.csr_matrix((n, nx - n + nu + m))]])
    A_eq = sp.vstack([dyn, rest, start]).tocsc()
    b_eq = np.concatenate([np.zeros(T * n + n), robot.x0])
    lo, hi = np.array(arrays.lower, float), np.array(arrays.upper, float)
    pos = list(robot.position)
    lo[pos], hi[pos] = np.maximum(lo[pos], box[0]), np.minimum(hi[pos], box[1])
    x_lo, x_hi = np.tile(lo, T + 1), np.tile(hi, T + 1)
    x_lo[:n], x_hi[:n] = robot.x0, robot.x0  # x̄ may lie outside the box's rounding: it is given
    u = np.full(nu + m, float(robot.u_max))
    bounds = np.column_stack([np.concatenate([x_lo, -u]), np.concatenate([x_hi, u])])
    bounds = [(None if not np.isfinite(a) else a, None if not np.isfinite(b) else b) for a, b in bounds]
    res = linprog(np.zeros(nx + nu + m), A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs", options=options)
    return res.x[:nx].reshape(T + 1, n) if res.status == 0 else None


def quickest_stop(robot, arrays, box, *, limit: int = STOP_LIMIT, deadline: float | None = None) -> np.ndarray | None:
    """The states of a quickest stop from x̄ (shape ``(T* + 1, n)``), or None within ``limit`` steps.

    T* = 0 (x̄ an equilibrium) gives one row.  Feasibility is monotone in T
    (a stop in T steps can hold its rest with ``u = w``), so doubling then
    bisection finds T*.  Raises :class:`~ltlplan.errors.TimeLimitReached`
    (stage ``timing``) once ``deadline`` (a ``time.perf_counter()`` instant) has passed.
    """
    def stop(T: int) -> np.ndarray | None:
        left = np.inf if deadline is None else deadline - time.perf_counter()
        states = None if left <= 0 else _stop(robot, arrays, box, T, left)
        if states is None and deadline is not None and time.perf_counter() >= deadline:  # no verdict: out of time
            raise TimeLimitReached(stage="timing", message="the time limit was reached while looking for a stop")
        return states

    found = stop(0)
    if found is not None:
        return found
    hi = 1
    while (found := stop(hi)) is None:
        if hi >= limit:
            return None
        hi = min(2 * hi, limit)
    lo = hi // 2  # infeasible (0 was tested above)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        states = stop(mid)
        if states is None:
            lo = mid
        else:
            hi, found = mid, states
    return found


def stopping_visits(graph, session, initial, *, tol: float,
                    deadline: float | None = None) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
    """The cells the quickest stop's samples pass, as ``(visits, samples per visit)``; or None.

    The first visit is in ``initial``.  None when x̄ is an equilibrium, no
    stop exists within :data:`STOP_LIMIT` or a sample lies in no cell (an
    obstacle).  A cell is kept while it holds the samples; a sample on a
    boundary goes to the cell its motion enters (x̄ on a vertex shared by
    several start cells: the one the robot moves into); a jump over cells (a
    fast robot) is bridged by a shortest path of the graph, whose cells hold
    no sample (0 in the counts).  ``session`` is the run's
    :class:`~ltlplan.continuous.session.LpSession` (its problem's robot and
    state bounds, and its cell paths); ``deadline`` as in :func:`quickest_stop`.
    """
    robot, arrays = session.problem.robot, session.problem.arrays
    pts = np.vstack([c.vertices for c in graph.cells])
    states = quickest_stop(robot, arrays, (pts.min(axis=0), pts.max(axis=0)), deadline=deadline)
    if states is None or len(states) == 1:
        return None
    path = states[:, list(robot.position)]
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
