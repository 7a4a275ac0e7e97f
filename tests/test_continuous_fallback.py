"""HiGHS's retry chain: when a solve ends undecided, the cold/primal/IPM retries give the right verdict."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.continuous.backends import FEASIBLE, INFEASIBLE, HighsSession, ScipySession
from ltlplan.errors import SolverError
from tests.support.random_lps import random_lp

pytest.importorskip("highspy")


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
