"""The team's coupled LP: every free robot's candidate LP block-diagonal, joined by the separation's side rows.

:func:`coupled_lp` is the exact check of a team candidate (its cells, loop and the sides SAT chose).
:func:`steer` chooses the sides itself, from trajectories: the side of each near pair and step is the octagon
normal along which the two robots' control points are farthest apart, and an LP whose side rows may be broken
at a cost (a slack per row) moves the robots; the sides are chosen again from its answer, a few rounds, until no
row is broken.  That is a heuristic (a sequential convex programme over the side choice): its answer is a
feasible point of the exact coupled LP with the sides it chose, so every plan it gives is a plan of the
candidate, and its failure proves nothing (the caller does not learn from it).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from ltlplan.continuous.candidate import XCOL
from ltlplan.continuous.lp import CandidateSolver, System, effort_cost, system_bounds
from ltlplan.discrete.team import TeamCandidate, normals
from ltlplan.errors import SolverError
from ltlplan.world.paths import ARC_MODELS, control_points

#: How many times :func:`steer` chooses the sides again from the last LP's trajectories.
STEER_ROUNDS = 4
#: The cost of a unit of broken side row in :func:`steer`'s LP (against the effort, of order one a step).
SLACK_COST = 1e3
#: The broken rows' total (metres) below which :func:`steer` takes its answer as unbroken.
SLACK_TOLERANCE = 1e-7


def _state_columns(lp) -> dict[tuple[int, int], int]:
    """(step, state coordinate) -> column of a sparse-form candidate LP."""
    cols = np.flatnonzero(lp.col_kind == XCOL)
    return {(int(lp.col_step[c]), int(lp.layout.coord[c])): int(c) for c in cols}


def control_rows(robot, columns: dict, t: int) -> list[dict[int, np.ndarray]]:
    """Each control point of robot's piece t as {column: coefficient vector over position axes} (linear in x)."""
    pos = list(robot.position)
    w = len(pos)
    start = {columns[(t, q)]: np.eye(w)[a] for a, q in enumerate(pos)}
    end = {columns[(t + 1, q)]: np.eye(w)[a] for a, q in enumerate(pos)}
    if robot.model not in ARC_MODELS:
        return [start, end]
    middle = dict(start)
    for a, q in enumerate(pos):
        middle[columns[(t, w + q)]] = 0.5 * float(robot.dt) * np.eye(w)[a]
    return [start, middle, end]


def coupled_lp(robots: dict, cand: TeamCandidate, d: float, dim: int, upto: int | None = None,
               pinned: dict | None = None, slack: float | None = None):
    """One LP over all robots with the separation rows of ``cand``'s sides: each robot's (X, U), or None if infeasible.

    Each robot's block is its own candidate LP (sparse form) with its bounds; the rows ``n_σᵀ (q_i − q_j) ≥ d``
    join robots i and j at every control point of each step with a side.  ``upto``: only samples 0..upto, the
    steps before it and their sides (no closure): the prefix's LP.  ``pinned``: robots whose run is fixed,
    ``{name: (robot, X)}`` with X its states (at least ``cand.bound + 1`` rows): they have no columns, their
    control points are constants on the rows' right-hand side.  ``slack``: each side row may be broken by
    ``s ≥ 0`` at the cost ``slack · s``; the answer is then ``(trajectories, Σ s)`` (never None when every
    robot's own LP is feasible).
    """
    pinned = pinned or {}
    blocks, lps, bounds, costs, offsets, columns = [], {}, {}, [], {}, {}
    total = 0
    for name, r in robots.items():
        solver = CandidateSolver.of(r.session, cand.cells[name], cand.loop)
        lp = solver.lp_for(0)
        closure = upto is None and solver.loop is not None
        system = System(frozenset(range((solver.K if upto is None else upto) + 1)), use_x0=True, closure=closure)
        lps[name], bounds[name] = lp, system_bounds(lp, r.problem, system)
        blocks.append(lp.matrix)
        costs.append(effort_cost(lp))
        offsets[name], columns[name] = total, _state_columns(lp)
        total += lp.num_cols
    rows, lo = _side_rows(robots, cand, d, dim, upto, pinned, offsets, columns, total)
    n_slack = len(lo) if slack is not None else 0
    A = sp.block_diag(blocks, format="csr")
    if rows and n_slack:
        A = sp.vstack([sp.hstack([A, sp.csr_matrix((A.shape[0], n_slack))]),
                       sp.hstack([sp.csr_matrix(np.array(rows)), sp.identity(n_slack, format="csr")])])
    elif rows:
        A = sp.vstack([A, sp.csr_matrix(np.array(rows))])
    row_lo = np.concatenate([bounds[n][0] for n in robots] + [np.array(lo)])
    row_hi = np.concatenate([bounds[n][1] for n in robots] + [np.full(len(lo), np.inf)])
    col_lo = np.concatenate([bounds[n][2] for n in robots] + [np.zeros(n_slack)])
    col_hi = np.concatenate([bounds[n][3] for n in robots] + [np.full(n_slack, np.inf)])
    cost = np.concatenate(costs + [np.full(n_slack, slack or 0.0)])
    res = _solve(A.tocsr(), row_lo, row_hi, col_lo, col_hi, cost)
    if res is None:
        return None
    out = {}
    for name, r in robots.items():
        lp = lps[name]
        values = res.x[offsets[name]: offsets[name] + lp.num_cols].copy()
        X0 = (lp.col_kind == XCOL) & (lp.col_step == 0)
        values[X0] = r.robot.x0[lp.layout.coord[X0]]
        X, U = lp.recover(values)
        X[0] = r.robot.x0
        out[name] = (X, U)
    return out if slack is None else (out, float(np.sum(res.x[total:])))


def _side_rows(robots, cand, d: float, dim: int, upto, pinned, offsets, columns, total: int):
    """The rows ``n_σᵀ (q_i − q_j) ≥ d`` of ``cand``'s sides (over the free robots' columns) and their bounds."""
    ns = normals(dim)
    rows, lo = [], []
    for (i, j, t), k in sorted(cand.sides.items()):
        if upto is not None and t >= upto:
            continue
        if i in pinned and j in pinned:  # two fixed runs: nothing to choose (the verifier judges them)
            continue
        for pi, pj in zip(_control(robots, pinned, columns, i, t), _control(robots, pinned, columns, j, t)):
            row, rhs = np.zeros(total), d
            for sign, name, point in ((1.0, i, pi), (-1.0, j, pj)):
                if name in pinned:
                    rhs -= sign * float(ns[k] @ point)
                    continue
                for c, v in point.items():
                    row[offsets[name] + c] += sign * (ns[k] @ v)
            rows.append(row)
            lo.append(rhs)
    return rows, lo


def _solve(A, row_lo, row_hi, col_lo, col_hi, cost):
    """HiGHS on ``row_lo ≤ A x ≤ row_hi``, ``col_lo ≤ x ≤ col_hi``, min ``costᵀx``: the result, None if infeasible."""
    eq = row_lo == row_hi
    up, down = ~eq & np.isfinite(row_hi), ~eq & np.isfinite(row_lo)
    A_ub = sp.vstack([A[np.flatnonzero(up)], -A[np.flatnonzero(down)]])
    b_ub = np.concatenate([row_hi[up], -row_lo[down]])
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A[np.flatnonzero(eq)], b_eq=row_lo[eq],
                  bounds=list(zip(np.where(np.isfinite(col_lo), col_lo, None), np.where(np.isfinite(col_hi), col_hi, None))),
                  method="highs")
    if res.status == 2:
        return None
    if res.status != 0:
        raise SolverError(f"the coupled LP ended with status {res.status}: {res.message}")
    return res


def _control(robots, pinned, columns, name: str, t: int) -> list:
    """Robot ``name``'s control points of piece t: {column: coefficients} for a robot of the LP, points if pinned."""
    if name not in pinned:
        return control_rows(robots[name].robot, columns[name], t)
    robot, X = pinned[name]
    return list(control_points(robot, X, t))


def widest_sides(cand: TeamCandidate, states: dict, robots: dict, dim: int) -> dict:
    """For each pair and step of ``cand.sides``, the normal along which the two robots' control points are farthest.

    ``states[n]``: robot n's states (each robot's, pinned or not); ``robots[n]``: its robot (model, dt, position).
    Farthest: the largest least ``n_σᵀ Δ_m`` over the step's control points ``Δ_m`` of the relative path.
    """
    ns = normals(dim)
    out = {}
    for (i, j, t) in cand.sides:
        pi = np.asarray(control_points(robots[i], states[i], t), float)
        pj = np.asarray(control_points(robots[j], states[j], t), float)
        out[(i, j, t)] = int(np.argmax((ns @ (pi - pj).T).min(axis=1)))
    return out


@dataclass(frozen=True)
class Steered:
    """What :func:`steer` found: trajectories and the sides they keep (None when it gave up), and its LPs."""

    trajectories: dict | None
    sides: dict
    lps: int


def steer(robots: dict, cand: TeamCandidate, own: dict, d: float, dim: int, pinned: dict | None = None) -> Steered:
    """Trajectories of ``cand``'s cells that keep every near pair apart with sides chosen here (module docstring).

    ``robots``: the free robots' setups; ``own``: their (X, U) from their own LPs (the first sides' source);
    ``pinned``: :func:`coupled_lp`'s fixed runs ``{name: (robot, X)}``.  The trajectories found are a feasible
    point of ``coupled_lp(robots, replace(cand, sides=sides), ...)``.
    """
    pinned = pinned or {}
    models = {n: r.robot for n, r in robots.items()} | {n: robot for n, (robot, _) in pinned.items()}
    fixed = {n: X for n, (_, X) in pinned.items()}
    current = own
    for k in range(STEER_ROUNDS):
        sides = widest_sides(cand, {**fixed, **{n: X for n, (X, _) in current.items()}}, models, dim)
        found = coupled_lp(robots, replace(cand, sides=sides), d, dim, pinned=pinned, slack=SLACK_COST)
        if found is None:
            return Steered(None, sides, k + 1)
        current, broken = found
        if broken <= SLACK_TOLERANCE:
            return Steered(current, sides, k + 1)
    return Steered(None, {}, STEER_ROUNDS)


__all__ = ["coupled_lp", "control_rows", "steer", "Steered", "widest_sides", "STEER_ROUNDS"]
