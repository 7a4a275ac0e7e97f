"""The condensed model of a candidate starts from the previous candidate's basis: taken when consistent, never a verdict."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from benchmarks.scenarios.box_instances import maze_instance, spread
from ltlplan.continuous import LpSession, check
from ltlplan.continuous.backends import AT_LOWER, BASIC, HighsSession
from ltlplan.continuous.explain import full_system
from ltlplan.continuous.lp import CandidateSolver
from ltlplan.continuous.warm import carried_basis, shared_samples


def _grown(cells: tuple[int, ...], extra: int) -> tuple[int, ...]:
    """The candidate with ``extra`` more samples of its last cell (a repair of an at-rest timing's last visit)."""
    return cells + (cells[-1],) * extra


def test_shared_samples():
    assert shared_samples((1, 2, 3), (1, 2, 4, 5)) == 2
    assert shared_samples((1, 2), (1, 2, 2)) == 2
    assert shared_samples((0,), (1,)) == 0


def test_a_grown_candidate_gets_a_consistent_basis_and_a_different_one_none():
    problem, path = maze_instance(10, seed=0, formulation="condensed")
    session = LpSession(problem)
    old = CandidateSolver(session, spread(path, 30, 4), 29)
    old.solve(full_system(old), purpose="check")
    basis = old.backend(old.lp).basis()
    assert basis is not None
    new = CandidateSolver(session, _grown(spread(path, 30, 4), 3), 32)
    rows, cols = carried_basis(old.lp, basis, new.lp, BASIC, AT_LOWER)
    assert len(rows) == new.lp.matrix.shape[0] and len(cols) == new.lp.matrix.shape[1]
    assert sum(s == BASIC for s in rows) + sum(s == BASIC for s in cols) == len(rows)
    assert new.backend(new.lp).start_from(rows, cols)
    other = CandidateSolver(session, spread(path, 30, 1), 29)  # another timing from the first visit on
    assert carried_basis(old.lp, basis, other.lp, BASIC, AT_LOWER) is None


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 5), st.integers(12, 40), st.lists(st.integers(1, 6), min_size=2, max_size=5))
def test_a_chain_of_warm_candidates_has_the_cold_verdicts_and_trajectories_within_their_cells(seed, K, growth):
    problem, path = maze_instance(6, seed=seed, formulation="condensed")
    warm, cold = LpSession(problem), LpSession(problem)
    cells = spread(path, K, max(1, K // len(path)))
    taken = []
    start_from = HighsSession.start_from

    def counted(self, rows, cols):
        taken.append(start_from(self, rows, cols))
        return taken[-1]

    HighsSession.start_from = counted
    try:
        for extra in [1, *growth]:  # at rest: the last two samples in one cell
            cells = _grown(cells, extra)
            loop = len(cells) - 2
            got = check(problem, cells, loop, session=warm)
            cold.last_candidate = None  # every candidate of this chain starts from the slack basis
            want = check(problem, cells, loop, session=cold)
            assert got.feasible == want.feasible
            if got.feasible:
                assert got.residual < 1e-6 and got.clearance > -1e-6
    finally:
        HighsSession.start_from = start_from
    assert any(taken)  # the chain was started warm
