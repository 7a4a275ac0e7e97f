"""The robots' lassos on one period, so that the team's loop is the longest period, not the lcm of all.

Robots planned alone close their loops on their own periods ``p_i``; side by side the team's run repeats only
after ``lcm(p_i)`` steps (three patrols of 21, 29 and 31 steps: 18,879), which the scheduling, the verifier and
the plan file must all go through.  :func:`aligned` re-times each shorter loop to the longest period P: the
loop's cell sequence ``c_l .. c_{K-1}`` keeps its cells and their order, each stay in a cell lengthened so that
the loop has P steps (the extra steps spread over the stays in proportion to their lengths, then, if the LP of
that is infeasible, all given to the longest stay), and the robot's LP over the stretched sequence (same prefix,
same x0, loop closed at l) gives the new run.  Same cells in the same order: the same labels in the same order,
each held longer, so a stutter-invariant part still holds (the team verifier judges every team plan anyway).
A loop that cannot be re-timed keeps its period; nothing is ever claimed from this stage.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from ltlplan.continuous import check
from ltlplan.continuous.session import LpSession
from ltlplan.errors import SolverError, TimeLimitReached
from ltlplan.planner.team_joint import setup
from ltlplan.planner.team_runs import sample_labels
from ltlplan.plans import Plan
from ltlplan.spec.formula import Formula

#: Periods whose lcm is at most this many times the longest are left as they are (the team loop is short enough).
SMALL_LCM = 2


def stretched(cells, loop: int, period: int, *, longest: bool = False) -> tuple[int, ...]:
    """``cells`` (c_0..c_K, ``c_K = c_l``) with the loop ``c_l .. c_{K-1}`` lengthened to ``period`` steps.

    The loop's stays (maximal runs of one cell) keep their order; the extra steps go to the stays in proportion to
    their lengths (largest remainders first), or all to the longest stay with ``longest``.
    """
    cells = tuple(int(c) for c in cells)
    K = len(cells) - 1
    body = cells[loop:K]
    if period < len(body):
        raise ValueError(f"stretched: period {period} is shorter than the loop's {len(body)} steps")
    stays: list[list[int]] = []
    for c in body:
        if stays and stays[-1][0] == c:
            stays[-1][1] += 1
        else:
            stays.append([c, 1])
    extra = period - len(body)
    if longest:
        add = [0] * len(stays)
        add[max(range(len(stays)), key=lambda i: stays[i][1])] = extra
    else:
        share = [extra * n / len(body) for _, n in stays]
        add = [int(math.floor(s)) for s in share]
        for i in sorted(range(len(stays)), key=lambda i: share[i] - add[i], reverse=True)[: extra - sum(add)]:
            add[i] += 1
    new_body = tuple(c for (c, n), a in zip(stays, add) for _ in range(n + a))
    return cells[:loop] + new_body + (cells[loop],)


def _cells_hold(plan: Plan, graph, tol: float) -> bool:
    """Whether the plan's cells are the graph's: each sample's position in its cell (the graph the LP is built on)."""
    if max(plan.cells, default=-1) >= len(graph.cells):
        return False
    P = np.asarray(plan.states, float)
    for t, c in enumerate(plan.cells):
        cell = graph.cells[c]
        if np.max(cell.A @ P[t, :cell.dim] - cell.b) > tol:
            return False
    return True


def retimed(plan: Plan, world, name: str, formula: Formula, period: int, *, samples_only: bool,
            deadline: float, graph=None) -> Plan | None:
    """Robot ``name``'s lasso ``plan`` re-timed to ``period`` steps in its loop (module docstring), or None.

    ``graph``: the cell graph the plan's cells index (the one it was planned on; else it is built).
    """
    robot = world.robots[name]
    if plan.loop is None or plan.horizon - plan.loop >= period or list(robot.position) != list(range(len(robot.position))):
        return None
    r = setup(world, name, formula, samples_only=samples_only, deadline=deadline, graph=graph)
    if not _cells_hold(plan, r.graph, 1e-7 * max(1.0, float(np.max(np.abs(plan.states[:, :len(robot.position)]))))):
        return None
    session = LpSession(r.problem, deadline=deadline)
    for longest in (False, True):
        if time.perf_counter() > deadline:
            return None
        cells = stretched(plan.cells, plan.loop, period, longest=longest)
        try:
            result = check(r.problem, cells, plan.loop, session=session)
        except (TimeLimitReached, SolverError):
            return None
        if result.feasible:
            X, U = np.asarray(result.states), np.asarray(result.inputs)
            labels = sample_labels(world, robot, X)
            return replace(plan, horizon=len(cells) - 1, cells=cells, labels=labels, states=X, inputs=U,
                           file_times=None)
    return None


def aligned(plans: dict[str, Plan], world, formula: Formula, *, samples_only: bool, deadline: float,
            graphs: dict | None = None) -> dict[str, Plan]:
    """``plans`` with every lasso re-timed to the longest period when their lcm is long (module docstring).

    ``graphs``: the robots' cell graphs the plans were made on, when the caller has them.
    """
    periods = {n: p.horizon - p.loop for n, p in plans.items() if p.loop is not None}
    if len(set(periods.values())) < 2:
        return plans
    longest = max(periods.values())
    if math.lcm(*periods.values()) <= SMALL_LCM * longest:
        return plans
    out = dict(plans)
    for name, p in periods.items():
        if p < longest:
            new = retimed(plans[name], world, name, formula, longest, samples_only=samples_only, deadline=deadline,
                          graph=(graphs or {}).get(name))
            if new is not None:
                out[name] = new
    return out


__all__ = ["aligned", "retimed", "stretched", "SMALL_LCM"]
