"""A robot's plan as a run on the team's horizon: held at rest, started late, its loop repeated, settled.

The team planners put the robots' plans on one horizon: a lasso repeats steps
``l..K-1``, a run that ends at rest holds its last state (with :func:`hold_input`),
a robot started late holds x0 first (:func:`delayed`).  :func:`settled` cuts a
lasso whose loop only holds one state down to its shortest form, so that its
continuation is "stay there" (period 1) for every later horizon.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ltlplan.plans import Plan
from ltlplan.verify import TOLERANCE
from ltlplan.verify.motion import hold_gap


def hold_input(robot, x) -> np.ndarray | None:
    """An input that holds the state x (``x = A x + B u``, ``|u|_∞ <= u_max``), exact when one is; None if none.

    The least-squares input first (0 for a robot at rest), else the verifier's LP (:func:`~ltlplan.verify.motion.hold_gap`).
    """
    A, B, x = np.asarray(robot.A, float), np.asarray(robot.B, float), np.asarray(x, float)
    u = np.linalg.lstsq(B, x - A @ x, rcond=None)[0] if B.shape[1] else np.zeros(0)
    if np.all(np.abs(A @ x + B @ u - x) <= 1e-12 * (1 + np.abs(x))) and np.all(np.abs(u) <= robot.u_max):
        return u
    gap, u = hold_gap(A, B, x, robot.u_max, TOLERANCE)
    return u if gap <= 0 else None


def delayed(p: Plan, robot, delay: int) -> Plan:
    """``p`` started ``delay`` steps late: the robot holds x0 (with :func:`hold_input`) for ``delay`` steps."""
    u = hold_input(robot, robot.x0) if delay else None
    if u is None:
        return p
    X, U = np.asarray(p.states, float), np.asarray(p.inputs, float).reshape(p.horizon, -1)
    return replace(p, horizon=p.horizon + delay, loop=None if p.loop is None else p.loop + delay,
                   states=np.vstack([np.tile(X[0], (delay, 1)), X]), inputs=np.vstack([np.tile(u, (delay, 1)), U]),
                   cells=(p.cells[0],) * delay + tuple(p.cells), labels=(p.labels[0],) * delay + tuple(p.labels),
                   file_times=None)


def continued_index(p: Plan, t: int) -> int:
    """The sample of ``p`` that its run is at on step t (the loop repeats; a run without one stays at K)."""
    if t <= p.horizon:
        return t
    if p.loop is None:
        return p.horizon
    return p.loop + (t - p.loop) % (p.horizon - p.loop)


def continued(p: Plan, robot, K: int) -> tuple[np.ndarray | None, np.ndarray | None]:
    """States (K+1, n) and inputs (K, m) of ``p``'s run continued to step K (None when its end cannot be held)."""
    X, U = np.asarray(p.states, float), np.asarray(p.inputs, float).reshape(p.horizon, -1)
    if K == p.horizon:
        return X, U
    if p.loop is not None:
        idx = [continued_index(p, t) for t in range(K + 1)]
        return X[idx], U[[i if i < p.horizon else p.loop for i in idx[:-1]]]
    u = hold_input(robot, X[-1])
    if u is None:
        return None, None
    extra = K - p.horizon
    return np.vstack([X, np.tile(X[-1], (extra, 1))]), np.vstack([U, np.tile(u, (extra, 1))])


def team_graphs(world) -> dict:
    """Each robot's cell graph (:func:`~ltlplan.abstraction.graph.abstract` of its :meth:`~ltlplan.world.World.view`).

    Robots whose footprint is a point share one abstraction: a point robot's cells are the free space of the
    workspace, obstacles and regions, which every view shares (only ``graph.world``, the view it was made from,
    differs, and it is set per robot).  A robot with a footprint gets its configuration space's own.
    """
    from ltlplan.abstraction.graph import abstract

    out, shared = {}, None
    for name, robot in world.robots.items():
        view = world.view(name)
        if not robot.footprint.is_point:
            out[name] = abstract(view)
            continue
        shared = abstract(view) if shared is None else shared
        out[name] = replace(shared, world=view)
    return out


def sample_labels(world, robot, X) -> tuple[frozenset[str], ...]:
    """The regions that hold at each sample of the states X: :meth:`~ltlplan.world.World.labels_at` of each row's position.

    One vectorised membership test per region (:meth:`~ltlplan.world.World.labels_of_points`) instead of one call
    per sample: a team's runs are long and their samples many.
    """
    names = list(world.label_shapes)
    table = world.labels_of_points(np.asarray(X, float)[:, list(robot.position)], names)
    return tuple(frozenset(n for n, held in zip(names, row) if held) for row in table)


def settled(p: Plan) -> Plan:
    """``p`` with a loop that only holds one state cut to its shortest form: loop ``s``, horizon ``s + 1``.

    ``s`` is the first sample from which the states and cells stay those of sample K; the cut plan's run is the
    same run (every later sample is that state).  A plan without a loop, or whose loop moves, is returned as it is.
    """
    if p.loop is None:
        return p
    X = np.asarray(p.states, float)
    s = p.horizon
    while s > 0 and np.array_equal(X[s - 1], X[p.horizon]) and p.cells[s - 1] == p.cells[p.horizon]:
        s -= 1
    if s > p.loop or s + 1 >= p.horizon:  # the loop moves, or the plan is as short as it gets
        return p
    U = np.asarray(p.inputs, float).reshape(p.horizon, -1)
    return replace(p, horizon=s + 1, loop=s, states=X[: s + 2], inputs=U[: s + 1], cells=tuple(p.cells[: s + 2]),
                   labels=tuple(p.labels[: s + 2]), file_times=None)


__all__ = ["hold_input", "delayed", "continued", "continued_index", "settled", "sample_labels", "team_graphs"]
