"""HiGHS's retry chain: when a solve ends undecided, the cold/primal/IPM retries give the right verdict."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.continuous.backends import FEASIBLE, INFEASIBLE, HighsSession, ScipySession
from ltlplan.errors import SolverError

pytest.importorskip("highspy")


def random_lp(seed: int, feasible: bool, *, rows: int = 12, cols: int = 6):
    """``M x <= hi`` with box columns; a feasible point is planted, or two rows contradict."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(rows, cols))
    x = rng.uniform(-1, 1, size=cols)
    hi = M @ x + rng.uniform(0.1, 1.0, size=rows)
    if not feasible:  # row 1 = -row 0, with right-hand sides that leave no room between them
        M[1] = -M[0]
        hi[1] = -hi[0] - 1.0
    lo = np.full(rows, -np.inf)
    return sp.csc_matrix(M), (lo, hi, np.full(cols, -2.0), np.full(cols, 2.0))


class Undecided:
    """Make the first ``fails`` runs of a session report an undecided status (as HiGHS sometimes does)."""

    def __init__(self, session: HighsSession, fails: int) -> None:
        import highspy

        self.session, self.left, self.calls = session, fails, 0
        self.run = session._run
        self.unknown = highspy.HighsModelStatus.kUnknown

    def __call__(self):
        self.calls += 1
        status = self.run()
        if self.left > 0:
            self.left -= 1
            return self.unknown
        return status


@settings(max_examples=20)
@given(seed=st.integers(0, 10_000), feasible=st.booleans(), fails=st.integers(0, 4))
def test_retries_agree_with_an_independent_solver(seed, feasible, fails):
    matrix, bounds = random_lp(seed, feasible)
    expected = ScipySession(matrix).solve(bounds).status
    assert expected == (FEASIBLE if feasible else INFEASIBLE)
    session = HighsSession(matrix)
    session._run = Undecided(session, fails)
    assert session.solve(bounds).status == expected
    assert session._run.calls == fails + 1
    # the retries leave the session's options as they were: the next solve is a single run
    session._run = Undecided(session, 0)
    assert session.solve(bounds).status == expected and session._run.calls == 1


def test_an_lp_undecided_by_every_method_is_a_solver_error():
    matrix, bounds = random_lp(0, True)
    session = HighsSession(matrix)
    session._run = Undecided(session, 99)
    with pytest.raises(SolverError, match="could not decide"):
        session.solve(bounds)
