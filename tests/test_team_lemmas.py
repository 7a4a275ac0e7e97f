"""The joint search's separation lemmas against an LP written here from the math: each is an infeasible prefix.

When the coupled LP of a team candidate is infeasible, ``separation_lemma`` adds the clause "not these cells
up to sample m and these sides": sound for every bound exactly when the system those literals name — every
robot's dynamics, inputs and x0, its samples 0..m in the named cells (the margin δ at the samples after 0),
and for every named side σ of a pair (i, j) at step t the rows ``n_σᵀ (q_i − q_j) ≥ d`` at the step's control
points — is infeasible.  That system is assembled here with dense numpy and solved by
``scipy.optimize.linprog``, sharing no code with ``ltlplan.continuous``; the search runs with cells at the
samples only (``samples_only``), so the named system is the whole of what the clause claims.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

from ltlplan.discrete.team import normals
from ltlplan.planner import team_joint
from ltlplan.spec import parse
from ltlplan.world import load_world

TEAMS = Path(__file__).resolve().parent.parent / "specs" / "teams"
#: How many lemmas of the run are audited.
AUDITED = 12


class _Enough(Exception):
    """Raised once :data:`AUDITED` lemmas are recorded: the run need not go on."""


def _control_points(robot, t: int) -> list[tuple[int, np.ndarray]]:
    """Piece t's control points as (sample, coefficients on that sample's state): p_t, p_t + dt/2 v_t, p_{t+1}."""
    n, pos = np.asarray(robot.A).shape[0], list(robot.position)
    w = len(pos)
    P = np.zeros((w, n))
    P[np.arange(w), pos] = 1.0
    points = [(t, P)]
    if robot.model == "double_integrator":
        M = P.copy()
        M[np.arange(w), [w + q for q in pos]] = 0.5 * robot.dt
        points.append((t, M))
    points.append((t + 1, P))
    return points


def oracle_feasible(robots: dict, cells: dict, sides: dict, d: float, margin: float) -> bool:
    """Whether the system the clause names has a solution (module docstring); ``cells[name][t]`` the cell rows."""
    names = sorted(robots)
    layout, total = {}, 0
    for name in names:
        robot = robots[name]
        n, m = np.asarray(robot.B).shape
        last = max(cells[name])
        layout[name] = (total, n, m, last)
        total += (last + 1) * n + last * m

    def x(name, t):
        off, n, _, _ = layout[name]
        return off + t * n

    def u(name, t):
        off, n, m, last = layout[name]
        return off + (last + 1) * n + t * m

    A_eq, b_eq, A_ub, b_ub, bounds = [], [], [], [], [(None, None)] * total
    for name in names:
        robot = robots[name]
        A, B = np.asarray(robot.A, float), np.asarray(robot.B, float)
        _, n, m, last = layout[name]
        for i in range(n):
            row = np.zeros(total)
            row[x(name, 0) + i] = 1.0
            A_eq.append(row)
            b_eq.append(float(robot.x0[i]))
        for t in range(last):
            for i in range(n):
                row = np.zeros(total)
                row[x(name, t + 1) + i] = 1.0
                row[x(name, t): x(name, t) + n] -= A[i]
                row[u(name, t): u(name, t) + m] -= B[i]
                A_eq.append(row)
                b_eq.append(0.0)
            for j in range(m):
                bounds[u(name, t) + j] = (-robot.u_max, robot.u_max)
        pos = list(robot.position)
        for t, (Ac, bc) in cells[name].items():
            for a, b in zip(Ac, bc):
                row = np.zeros(total)
                row[[x(name, t) + q for q in pos]] = a
                A_ub.append(row)
                b_ub.append(b - (margin if t > 0 else 0.0))
    ns = normals(len(robots[names[0]].position))
    for (i, j, t), k in sides.items():
        for (si, Mi), (sj, Mj) in zip(_control_points(robots[i], t), _control_points(robots[j], t)):
            row = np.zeros(total)
            row[x(i, si): x(i, si) + Mi.shape[1]] -= ns[k] @ Mi
            row[x(j, sj): x(j, sj) + Mj.shape[1]] += ns[k] @ Mj
            A_ub.append(row)
            b_ub.append(-d)
    res = linprog(np.zeros(total), A_ub=np.array(A_ub), b_ub=np.array(b_ub), A_eq=np.array(A_eq),
                  b_eq=np.array(b_eq), bounds=bounds, method="highs")
    assert res.status in (0, 2), res.message
    return res.status == 0


def test_every_separation_lemma_names_an_infeasible_system(monkeypatch):
    world = load_world(TEAMS / "pocket.json")
    formula = parse((TEAMS / "swap_pocket.ltl").read_text())
    seen = []
    lemma = team_joint.separation_lemma

    def spy(robots, enc, cand, w, **options):
        added = []
        add = enc.add_clause
        monkeypatch.setattr(enc, "add_clause", lambda lits, **kw: (added.append(list(lits)), add(lits, **kw)))
        try:
            return lemma(robots, enc, cand, w, **options)
        finally:
            monkeypatch.setattr(enc, "add_clause", add)
            seen.append((robots, enc, cand, added))
            if len(seen) >= AUDITED:
                raise _Enough

    monkeypatch.setattr(team_joint, "separation_lemma", spy)
    with pytest.raises(_Enough):
        team_joint.plan_joint(world, formula, timeout=600, samples_only=True)
    prefixes = set()
    for robots, enc, cand, added in seen:
        if not added:  # the whole candidate blocked (only its closure is infeasible): no prefix claim
            continue
        (clause,) = added
        named = set(clause)
        cells = {n: {} for n in robots}
        for n, cs in cand.cells.items():
            for t, c in enumerate(cs):
                if -enc.robot_cell_lit(n, t, c) in named:
                    named.discard(-enc.robot_cell_lit(n, t, c))
                    cell = robots[n].graph.cells[c]
                    cells[n][t] = (np.asarray(cell.A, float), np.asarray(cell.b, float))
        sides = {}
        for key, k in cand.sides.items():
            if -enc.side_lit(*key, k) in named:
                named.discard(-enc.side_lit(*key, k))
                sides[key] = k
        assert not named, "the clause names only the candidate's cells and sides"
        steps = {len(c) for c in cells.values()}
        assert len(steps) == 1 and all(sorted(c) == list(range(len(c))) for c in cells.values())  # one prefix 0..m
        assert all(t < len(next(iter(cells.values()))) - 1 for _, _, t in sides)  # sides of the prefix's steps
        margin = next(iter(robots.values())).problem.margin
        bots = {n: r.robot for n, r in robots.items()}
        assert not oracle_feasible(bots, cells, sides, world.separation, margin), (cand, clause)
        # the clause is tight where it claims to be: without its sides the same cells are feasible
        assert sides and oracle_feasible(bots, cells, {}, world.separation, margin)
        prefixes.add(len(next(iter(cells.values()))))
    assert prefixes, "the run learned at least one prefix lemma"
