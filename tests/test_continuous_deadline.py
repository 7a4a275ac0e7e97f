"""The LP layer's time limit: past the deadline every solve raises TimeLimitReached, never a verdict.

No durations are asserted (the machine is noisy): the clock that deadlines are
read on is moved by the tests, and HiGHS's own time-limit stop is injected.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.continuous import ContinuousProblem, TimeLimitReached, check, explain
from ltlplan.continuous import backends
from ltlplan.continuous.backends import INFEASIBLE, SESSIONS, HighsSession
from tests.support.box_instances import maze_instance, spread
from ltlplan.continuous.lp import Solver, System
from ltlplan.errors import LtlplanError

pytest.importorskip("highspy")

FAR = 1e9  # seconds: a deadline that never passes during a test


class Clock:
    """A clock for ``backends.clock``: real time plus the jumps made by :meth:`advance`."""

    def __init__(self) -> None:
        self.offset = 0.0

    def __call__(self) -> float:
        return time.perf_counter() + self.offset

    def advance(self, seconds: float) -> None:
        self.offset += seconds


@pytest.fixture
def clock(monkeypatch) -> Clock:
    c = Clock()
    monkeypatch.setattr(backends, "clock", c)
    return c


class Runs:
    """Wrap a HiGHS session's ``_run``: the first ``statuses`` replace the real status, ``hook`` runs before each."""

    def __init__(self, session: HighsSession, statuses=(), hook=None) -> None:
        self.session, self.statuses, self.hook = session, list(statuses), hook
        self.real = session._run
        self.calls = 0

    def __call__(self):
        self.calls += 1
        if self.hook is not None:
            self.hook(self.calls)
        status = self.real()
        return self.statuses.pop(0) if self.statuses else status


def candidates(n: int, seed: int = 0, formulation: str = "condensed", solver: str = "highs"):
    """A maze problem and a few candidates along its path, feasible and infeasible ones (3 vs 6 steps per cell)."""
    problem, path = maze_instance(n, seed=seed, formulation=formulation, solver=solver)
    cands = [spread(path, K, per) for K in (4, 8, 14) for per in (2, 3, 6)]
    return problem, cands


def verdicts(problem, cands):
    """``(feasible, states rounded)`` of check and the lemmas of explain for each candidate."""
    out = []
    for cells in cands:
        res = check(problem, cells)
        lemmas = explain(problem, cells, method="core")
        out.append((res.feasible, None if res.states is None else np.round(res.states, 6).tolist(),
                    tuple((lem.literals, lem.shiftable) for lem in lemmas)))
    return out


@pytest.mark.parametrize("solver", ["highs", "scipy", "clarabel"])
def test_a_deadline_in_the_past_raises_on_the_next_solve(solver):
    problem, cands = candidates(6, solver=solver)
    check(problem, cands[0])  # fine without a deadline
    problem.set_deadline(time.perf_counter() - 1.0)
    calls = problem.stats.calls
    with pytest.raises(TimeLimitReached):
        check(problem, cands[1])
    with pytest.raises(TimeLimitReached):  # also on the same candidate's cached solver
        check(problem, cands[0])
    with pytest.raises(TimeLimitReached):
        explain(problem, cands[2])
    assert problem.stats.calls == calls  # nothing was answered
    assert problem.stats.events["time_limit_reached"] == 3
    problem.set_deadline(None)
    assert check(problem, cands[1]).feasible in (True, False)


def test_time_limit_reached_is_not_an_input_error():
    # in the tree (so a caller can catch every ltlplan error at once) and a TimeoutError, but not bad input
    from ltlplan.errors import InputError

    assert issubclass(TimeLimitReached, LtlplanError) and issubclass(TimeLimitReached, TimeoutError)
    assert not issubclass(TimeLimitReached, InputError)
    assert TimeLimitReached("x").stage == "lp" and TimeLimitReached("x", stage="sat").stage == "sat"


@pytest.mark.parametrize("formulation", ["condensed", "sparse"])
@pytest.mark.parametrize("n", [4, 10])
def test_a_future_deadline_changes_no_result(n, formulation):
    problem, cands = candidates(n, formulation=formulation)
    without = verdicts(problem, cands)
    limited, _ = candidates(n, formulation=formulation)
    limited.set_deadline(time.perf_counter() + FAR)
    assert verdicts(limited, cands) == without
    assert {True, False} <= {v[0] for v in without}  # both verdicts were exercised
    assert "time_limit_reached" not in limited.stats.events


@pytest.mark.parametrize("solver", ["scipy", "clarabel"])
def test_other_back_ends_agree_under_a_future_deadline(solver):
    ref, cands = candidates(6)
    other, _ = candidates(6, solver=solver)
    other.set_deadline(time.perf_counter() + FAR)
    assert [check(other, c).feasible for c in cands] == [check(ref, c).feasible for c in cands]


def test_the_deadline_is_validated():
    problem, _ = candidates(4)
    for bad in ("soon", float("nan"), True):
        with pytest.raises(ValueError, match="deadline"):
            problem.set_deadline(bad)
    problem.set_deadline(5)
    assert problem.deadline == 5.0
    problem.set_deadline(None)
    assert problem.deadline is None


def _session_and_system(n: int = 6):
    problem, cands = candidates(n)
    solver = Solver(problem, cands[1])  # K = 4, 3 steps per cell: infeasible (too fast)
    system = System(frozenset(range(solver.K + 1)))
    session = solver._session(solver.lp)
    return problem, solver, system, session


@settings(max_examples=15)
@given(fails=st.integers(1, 4), cut=st.integers(1, 5))
def test_the_retry_chain_stops_at_the_deadline(fails, cut):
    """Each run of the chain is undecided until the deadline passes at run ``cut``: no verdict comes out."""
    import highspy

    c = Clock()
    old, backends.clock = backends.clock, c
    try:
        problem, solver, system, session = _session_and_system()
        problem.set_deadline(time.perf_counter() + 3600)

        def hook(call):
            if call == cut:
                c.advance(7200)  # the deadline passes while this run works

        unknown = highspy.HighsModelStatus.kUnknown
        real = session._run
        session._run = Runs(session, [unknown] * fails, hook)
        if cut <= fails:  # the deadline passes before a run decides: the chain must stop there
            with pytest.raises(TimeLimitReached):
                solver.solve(system, purpose="test")
            assert session._run.calls == cut
            # the options the chain changed are restored: once time is given back, one run decides
            c.offset = 0.0
            session._run = real
            session._run = Runs(session)
            assert solver.solve(system, purpose="test")[0].status == INFEASIBLE and session._run.calls == 1
        else:  # a run decided before the deadline
            assert solver.solve(system, purpose="test")[0].status == INFEASIBLE
            assert session._run.calls == fails + 1
    finally:
        backends.clock = old


def test_highs_stopping_on_its_time_limit_is_not_infeasible():
    import highspy

    problem, solver, system, session = _session_and_system()
    problem.set_deadline(time.perf_counter() + FAR)
    session._run = Runs(session, [highspy.HighsModelStatus.kTimeLimit])
    with pytest.raises(TimeLimitReached):
        solver.solve(system, purpose="test")
    assert session._run.calls == 1  # not retried into a verdict
    assert system not in solver._memo  # and not remembered as one


def test_highs_gets_the_time_left_measured_on_its_cumulative_run_clock(clock, monkeypatch):
    """HiGHS compares ``time_limit`` with a run clock that accumulates over runs: the limit is set relative to it."""
    problem, solver, system, session = _session_and_system()
    for _ in range(5):  # let the run clock accumulate
        session.h.clearSolver()
        solver.solve(system, purpose="test")
    now = clock()
    monkeypatch.setattr(backends, "clock", lambda: now)  # time stands still: the limit is exact
    problem.set_deadline(now + 100.0)
    seen = []
    session._run = Runs(session, hook=lambda _: seen.append((session.h.getOptionValue("time_limit")[1], session.h.getRunTime())))
    solver.solve(system, purpose="test")
    limit, run_clock = seen[0]  # the run clock only advances inside runs: as it was when the limit was set
    assert run_clock > 0
    assert limit == pytest.approx(run_clock + 100.0, rel=1e-12)
    problem.set_deadline(None)
    seen.clear()
    solver.solve(system, purpose="test")
    assert seen[0][0] == float("inf")  # no deadline: no limit


def test_scipy_stopping_on_its_time_limit_is_not_infeasible(monkeypatch):
    import scipy.optimize
    from scipy.optimize import OptimizeResult

    from ltlplan.continuous.lp import system_bounds

    problem, solver, system, _ = _session_and_system()
    seen = {}

    def stopped(*args, options=None, **kw):
        seen.update(options or {})
        return OptimizeResult(status=1, message="Time limit reached.", x=None)

    monkeypatch.setattr(scipy.optimize, "linprog", stopped)
    session = SESSIONS["scipy"](solver.lp.matrix)
    with pytest.raises(TimeLimitReached):
        session.solve(system_bounds(solver.lp, problem, system), deadline=time.perf_counter() + 50.0)
    assert 0 < seen["time_limit"] <= 50.0


def test_clarabel_stopping_on_its_time_limit_is_not_infeasible(monkeypatch):
    import clarabel

    from ltlplan.continuous.lp import system_bounds

    problem, solver, system, _ = _session_and_system()
    seen = {}

    class Stopped:
        def __init__(self, P, q, A, b, cones, settings):
            seen["time_limit"] = settings.time_limit

        def solve(self):
            return type("Solution", (), {"status": clarabel.SolverStatus.MaxTime, "x": None})()

    monkeypatch.setattr(clarabel, "DefaultSolver", Stopped)
    session = SESSIONS["clarabel"](solver.lp.matrix)
    with pytest.raises(TimeLimitReached):
        session.solve(system_bounds(solver.lp, problem, system), deadline=time.perf_counter() + 50.0)
    assert 0 < seen["time_limit"] <= 50.0


def test_the_seeds_slack_lp_honours_the_deadline():
    # prefix-seed solves Problem 5.4 with scipy's linprog: a passed deadline stops it too.
    import time as _time

    import pytest as _pytest

    from ltlplan.continuous import TimeLimitReached as _Limit
    from ltlplan.continuous.seed import seed_prefix
    from tests.support.lemma_worlds import make_problem

    problem, _ = make_problem("corridor", 2, 1.0, 1.0, (0.5, 0.5), (0, 0), None, False)
    cells = (0, 0, 1, 1, 2)
    assert seed_prefix(problem, cells).k is not None  # without a deadline it answers
    problem.set_deadline(_time.perf_counter() - 1.0)
    with _pytest.raises(_Limit):
        seed_prefix(problem, cells)
