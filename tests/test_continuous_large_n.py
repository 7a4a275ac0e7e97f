"""Large state dimensions: the retry chain's restarts, and verdicts that agree across formulations at n = 50."""

from __future__ import annotations

import highspy
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.continuous import check
from ltlplan.continuous.backends import FEASIBLE, INFEASIBLE, RETRY_SEED, HighsSession
from benchmarks.scenarios.box_instances import maze_instance, spread
from tests.support.lp_oracle import linprog_feasible
from tests.support.lp_oracle import random_lp as fallback_lp


def random_lp(seed: int, feasible: bool):
    """The fallback tests' random LP, one size up (14 rows, 7 columns)."""
    return fallback_lp(seed, feasible, rows=14, cols=7)


class Recorder:
    """Wrap a session's ``_run``: record the HiGHS random seed of every run; the first ``fails`` report Unknown."""

    def __init__(self, session: HighsSession, fails: int) -> None:
        self.session, self.left = session, fails
        self.real = session._run
        self.seeds = []
        self.unknown = highspy.HighsModelStatus.kUnknown

    def __call__(self):
        self.seeds.append(self.session.h.getOptionValue("random_seed")[1])
        status = self.real()
        if self.left > 0:
            self.left -= 1
            return self.unknown
        return status


@settings(max_examples=15)
@given(seed=st.integers(0, 10_000), feasible=st.booleans())
def test_a_cold_first_run_is_retried_with_another_seed_not_repeated(seed, feasible):
    matrix, bounds = random_lp(seed, feasible)
    expected = FEASIBLE if linprog_feasible(matrix, bounds) else INFEASIBLE
    session = HighsSession(matrix)  # fresh: its first run is cold
    session._run = Recorder(session, 1)
    out = session.solve(bounds)
    assert out.status == expected
    assert out.retries == ("reseeded",) and session._run.seeds == [0, RETRY_SEED]
    # warm now: an undecided run is retried cold with the default seed, and the seed was restored
    session._run = Recorder(session, 1)
    out = session.solve(bounds)
    assert out.status == expected
    assert out.retries == ("cold",) and session._run.seeds == [0, 0]


@pytest.mark.parametrize("seed", [0, 1])
def test_condensed_and_sparse_verdicts_agree_at_n50(seed):
    """Independent matrices for the same LP (states eliminated vs kept): the same verdict on every candidate."""
    condensed, path = maze_instance(50, seed=seed, formulation="condensed")
    sparse, _ = maze_instance(50, seed=seed, formulation="sparse")
    verdicts = []
    for K, per in ((6, 2), (6, 6), (12, 3), (12, 6)):
        cells = spread(path, K, per)
        a, b = check(condensed, cells), check(sparse, cells)
        assert a.feasible == b.feasible, (cells, a.feasible, b.feasible)
        if a.feasible:
            assert a.residual < 1e-6 and b.residual < 1e-6
            assert a.clearance >= condensed.margin * 0.9 and b.clearance >= sparse.margin * 0.9
        verdicts.append(a.feasible)
    assert True in verdicts and False in verdicts


def test_condensed_rows_are_the_cell_rows_times_the_powers_of_a():
    """Each condensed block is ``A_c P A^d`` on x_s and ``A_c P A^j B`` on the inputs, the shared powers notwithstanding."""
    import numpy as np

    from ltlplan.continuous.formulations import assemble_condensed
    from ltlplan.continuous.session import LpSession

    problem, path = maze_instance(20, seed=0, formulation="condensed")
    session = LpSession(problem)
    robot = problem.robot
    A, B, n, m = np.asarray(robot.A), np.asarray(robot.B), robot.n, robot.m
    for K in (8, 30):  # the second reuses the powers of the first and grows them
        cells = tuple(spread(path, K, max(1, K // len(path))))
        M = assemble_condensed(session, cells, None).matrix.toarray()
        r = 0
        for t, c in enumerate(cells):
            cell = problem.cells[c]
            L = np.zeros((len(cell.b), n))
            L[:, list(robot.position)] = cell.A
            rows = M[r : r + len(cell.b)]
            assert np.allclose(rows[:, :n], L @ np.linalg.matrix_power(A, t), rtol=1e-12, atol=1e-12)
            for k in range(t):
                assert np.allclose(rows[:, n + k * m : n + (k + 1) * m], L @ np.linalg.matrix_power(A, t - 1 - k) @ B,
                                   rtol=1e-12, atol=1e-12)
            r += len(cell.b)


@settings(max_examples=12, deadline=None)
@given(K=st.integers(2, 40), back=st.integers(1, 12), start=st.integers(0, 3))
def test_closure_rows_are_the_powers_of_a_for_any_loop_and_window(K, back, start):
    """The closure rows ``x_K - x_l`` are ``A^(K-s) - A^(l-s)`` on x_s and the gains' difference on the inputs."""
    import numpy as np

    from ltlplan.continuous.formulations import assemble_condensed
    from ltlplan.continuous.session import LpSession

    problem, path = maze_instance(20, seed=0, formulation="condensed")
    session = LpSession(problem)
    robot = problem.robot
    A, B, n, m = np.asarray(robot.A), np.asarray(robot.B), robot.n, robot.m
    power = np.linalg.matrix_power
    for k in (K, K + 7):  # the second reuses the powers of the first and grows them
        cells = tuple(spread(path, k, max(1, k // len(path))))
        loop, s = max(0, k - back), min(start, max(0, k - back))
        cells = cells[:loop] + (cells[loop],) * (len(cells) - loop)  # the lap stays in the loop's cell
        rows = assemble_condensed(session, cells, loop, start=s).matrix.toarray()[-n:]
        assert np.allclose(rows[:, :n], power(A, k - s) - power(A, loop - s), rtol=1e-10, atol=1e-10)
        for t in range(s, k):
            gain = power(A, k - 1 - t) @ B - (power(A, loop - 1 - t) @ B if t < loop else 0)
            assert np.allclose(rows[:, n + t * m : n + (t + 1) * m], gain, rtol=1e-10, atol=1e-10)
