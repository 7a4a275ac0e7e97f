"""HiGHS's retry chain: when a solve ends undecided, the cold/primal/IPM retries give the right verdict."""

from __future__ import annotations

import highspy
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.continuous.backends import FEASIBLE, INFEASIBLE, HighsSession
from ltlplan.errors import SolverError
from tests.support.lp_oracle import linprog_feasible, random_lp


class Undecided:
    """Make the first ``fails`` runs of a session report an undecided status (as HiGHS sometimes does)."""

    def __init__(self, session: HighsSession, fails: int) -> None:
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
    expected = FEASIBLE if linprog_feasible(matrix, bounds) else INFEASIBLE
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


@pytest.mark.parametrize("fails, reloaded", [(1, False), (2, True), (3, True), (4, True)])
def test_after_the_primal_or_ipm_fallbacks_the_session_solves_on_a_fresh_instance(fails, reloaded):
    # Robustness sweep 3: the warm run after a primal-simplex fallback crashed the process inside
    # Highs.run (SIGSEGV, highspy 1.16). The session now reloads its model after those fallbacks.
    matrix, bounds = random_lp(3, True)
    session = HighsSession(matrix)
    session._run = Undecided(session, fails)
    first = session.h
    out = session.solve(bounds)
    assert out.status == FEASIBLE and ("primal" in out.retries) == reloaded
    assert (session.h is not first) == reloaded
    assert session.h.getOptionValue("simplex_strategy")[1] == 1  # HiGHS's default, as the session was made
    rng = np.random.default_rng(fails)
    for _ in range(6):  # the same session under other row bounds, warm again, against an independent solver
        row_lo, row_hi, col_lo, col_hi = (np.array(b, float) for b in bounds)
        shift = rng.normal(scale=2.0, size=len(row_hi))
        other = (row_lo + np.where(np.isfinite(row_lo), shift, 0), row_hi + np.where(np.isfinite(row_hi), shift, 0),
                 col_lo, col_hi)
        expected = FEASIBLE if linprog_feasible(matrix, other) else INFEASIBLE
        assert session.solve(other).status == expected
    assert session.solve(bounds).status == FEASIBLE
