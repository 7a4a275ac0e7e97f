"""The seed's slack LP (Problem 5.4 with (A.6)), s̄ (Definition 5.3) and ZEROPREFIX."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from ltlplan.continuous import ContinuousProblem, check, earliest_infeasible_prefix, explain, sbar, seed_prefix, zeroprefix
from ltlplan.world import Robot
from tests.support.box_instances import box_cells, integrator_chain, maze_instance, random_dynamics, serpentine, spread
from ltlplan.continuous.lp import Solver
from ltlplan.continuous.seed import ordered_pairs
from tests.support.lemma_audit import BOUNDARY
from tests.support.lp_oracle import robustness

ELL = [[[0, 2], [0, 2]], [[2, 6], [0, 2]], [[0, 2], [2, 6]]]


def ell_problem(x0, u_max=0.5, bounds=None):
    cells, edges = box_cells(ELL)
    A, B = integrator_chain(2, 2, 0.5)
    return ContinuousProblem.build(Robot(A, B, (0, 1), np.asarray(x0, float), u_max, bounds), cells, adjacency=edges)


def test_zeroprefix():
    assert zeroprefix([0, 0, 0.5, 3], 1.0) == 3
    assert zeroprefix([0, 2, 0, 0], 1.0) == 1
    assert zeroprefix([0.4, 0.4, 0.4], 1.0) == 2
    assert zeroprefix([0, 0, 0], 1.0) is None


def one_step_slack(problem, i, j, xp, x) -> float:
    """min s^u + s^v + s^q for one step x' -> x (an independent LP: variables u, v, su, sv; s^q computed)."""
    dyn = problem.dynamics
    n, m = dyn.n, dyn.m
    # variables: u (m), v (n), su, sv ; equality B u + v = x - A x'
    c = np.concatenate([np.zeros(m + n), [1.0, 1.0]])
    A_eq = np.hstack([dyn.B, np.eye(n), np.zeros((n, 2))])
    b_eq = x - dyn.A @ xp
    A_ub = np.vstack([
        np.hstack([np.eye(m), np.zeros((m, n)), -np.ones((m, 1)), np.zeros((m, 1))]),
        np.hstack([-np.eye(m), np.zeros((m, n)), -np.ones((m, 1)), np.zeros((m, 1))]),
        np.hstack([np.zeros((n, m)), np.eye(n), np.zeros((n, 1)), -np.ones((n, 1))]),
        np.hstack([np.zeros((n, m)), -np.eye(n), np.zeros((n, 1)), -np.ones((n, 1))]),
    ])
    b_ub = np.concatenate([np.full(2 * m, dyn.u_max), np.zeros(2 * n)])
    bounds = [(None, None)] * (m + n) + [(0, None), (0, None)]
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    sq = 0.0
    if i != j:
        tr = problem.transition(i, j)
        pos = list(dyn.position)
        sq = max(0.0, float(np.max(tr.A @ xp[pos] - tr.b + problem.margin)), float(np.max(tr.A @ x[pos] - tr.b + problem.margin)))
    return float(res.fun) + sq


def test_sbar_is_the_least_upper_bound_of_one_step_slack():
    bounds = np.array([[-np.inf, np.inf]] * 2 + [[-1.0, 1.0]] * 2)
    problem = ell_problem([1, 1, 0, 0], u_max=0.5, bounds=bounds)
    result = sbar(problem)
    assert result.exact
    rng = np.random.default_rng(3)
    for i, j in ordered_pairs(problem):
        for _ in range(25):  # random states of C_i x C_j never need more than s̄
            xp = np.concatenate([problem.cells[i].vertices.min(0) + rng.random(2) * np.ptp(problem.cells[i].vertices, 0), rng.uniform(-1, 1, 2)])
            x = np.concatenate([problem.cells[j].vertices.min(0) + rng.random(2) * np.ptp(problem.cells[j].vertices, 0), rng.uniform(-1, 1, 2)])
            assert one_step_slack(problem, i, j, xp, x) <= result.value + 1e-7
    # ... and a pair of vertices (cell corner x velocity corner) of the reported pair attains it
    i, j = result.pair
    corners = ([-1, -1], [-1, 1], [1, -1], [1, 1])
    best = max(
        one_step_slack(problem, i, j, np.concatenate([vi, a]), np.concatenate([vj, b]))
        for vi in problem.cells[i].vertices for vj in problem.cells[j].vertices for a in corners for b in corners
    )
    assert best == pytest.approx(result.value, rel=1e-7, abs=1e-7)
    # the cheap bound is an upper bound
    assert sbar(problem, max_points=0).value >= result.value - 1e-9


def test_sbar_without_velocity_bounds_needs_a_horizon():
    problem = ell_problem([1, 1, 0, 0])
    assert not np.isfinite(sbar(problem).value)
    assert np.isfinite(sbar(problem, horizon=8).value)


def test_seed_prefix_agrees_with_bisection_where_the_slack_lp_is_solved():
    rng = np.random.default_rng(0)
    compared = 0
    for _ in range(15):
        x0 = np.array([rng.uniform(0, 2), rng.uniform(0, 2), rng.uniform(-1, 1), rng.uniform(-1, 1)])
        problem = ell_problem(x0)
        bound = sbar(problem, horizon=6).value  # an upper bound of s̄ for every K <= 6: all the proof needs
        for cand in [(0, 1, 1, 1), (0, 0, 1, 1, 1, 1), (0, 2, 2, 0, 1), (0, 0, 2, 2, 2, 0, 0)]:
            if check(problem, cand).feasible:
                continue
            k = earliest_infeasible_prefix(Solver(problem, cand))
            seed = seed_prefix(problem, cand, growth=1e4, sbar_value=bound)
            if seed.status == "optimal":
                assert seed.k == k, (x0, cand, seed.slacks)
                compared += 1
    assert compared >= 30


def test_prefix_seed_lemmas_are_sound_even_where_the_slack_lp_breaks():
    # Long horizons: (A.6) makes slacks grow like (1 + growth)^t, the slack LP fails or errs;
    # the confirmed lemma is still an infeasible prefix, and failures are counted.
    # Judged by the independent oracle (tests/support/lp_oracle.py) on the same maze and robot.
    problem, path = maze_instance(4)
    cells, _, _ = serpentine(3, 4)
    A, B = random_dynamics(4, 2, np.random.default_rng(0))  # maze_instance(4)'s robot, rebuilt
    x0 = np.concatenate([cells[path[0]].center, [0.0, 0.0]])
    robot = Robot(A, B, (0, 1), x0, 1.0)
    for K in (6, 20, 40):
        cand = spread(path, K, 2)
        assert robustness(robot, cells, cand) < -BOUNDARY
        (lemma,) = explain(problem, cand, method="prefix-seed")
        k = len(lemma.literals) - 2
        assert lemma.literals == tuple((t, cand[t]) for t in range(k + 2))
        # the prefix is infeasible for the oracle, hence so is every candidate that starts with it
        assert robustness(robot, cells, cand[: k + 2]) <= problem.margin + BOUNDARY
        assert k >= earliest_infeasible_prefix(Solver(problem, cand))
