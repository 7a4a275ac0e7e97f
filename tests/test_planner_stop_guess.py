"""The at-rest ending's first guess for its stop (ltlplan.planner.timing.stop_steps) and the controllability index."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.records import Instance
from benchmarks.systems import random_system
from ltlplan.abstraction import abstract
from ltlplan.continuous import ContinuousProblem, LpSession, check, formulation_for
from ltlplan.continuous.dynamics import controllability_index
from ltlplan.discrete import graph_satisfiable
from ltlplan.planner import timing as T
from ltlplan.planner.start import initial_cells
from ltlplan.spec import parse
from ltlplan.world import World


def kalman_index(A, B) -> int:
    """The oracle: the first T after which ``rank [B, AB, …, A^{T-1} B]`` stops growing (plain matrix ranks)."""
    n = A.shape[0]
    blocks, rank, T = [], 0, 0
    power = B
    for _ in range(n + 1):
        blocks.append(power)
        grown = np.linalg.matrix_rank(np.hstack(blocks))
        if grown == rank:
            return T
        rank, T = grown, T + 1
        power = A @ power
    return T


def integrator_chain(order: int, dims: int, dt: float = 0.5):
    """``order`` integrators in each of ``dims`` axes (order 2: the double integrator), one input per axis."""
    A = np.eye(order * dims)
    for k in range(order - 1):
        A[k * dims:(k + 1) * dims, (k + 1) * dims:(k + 2) * dims] = dt * np.eye(dims)
    B = np.zeros((order * dims, dims))
    B[(order - 1) * dims:] = dt * np.eye(dims)
    return A, B


@pytest.mark.parametrize("order, dims", [(1, 2), (2, 2), (2, 3), (3, 2), (4, 1)])
def test_the_index_of_an_integrator_chain_is_its_order(order, dims):
    A, B = integrator_chain(order, dims)
    assert controllability_index(A, B) == order == kalman_index(A, B)


@pytest.mark.parametrize("seed", range(40))
def test_the_index_agrees_with_the_kalman_ranks_on_random_systems(seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 8)), int(rng.integers(1, 4))
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    if seed % 3 == 0 and n > 2:  # an uncontrollable one: a block the inputs never reach, in random coordinates
        k = int(rng.integers(1, n))
        A[k:, :k] = 0.0
        B[k:] = 0.0
        Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
        A, B = Q @ A @ Q.T, Q @ B
    assert controllability_index(A, B) == kalman_index(A, B)


@pytest.mark.parametrize("n", [4, 10, 20, 50, 100])
def test_the_random_systems_need_n_over_m_steps(n):
    A, B = random_system(n, seed=0, dt=0.5)
    assert controllability_index(A, B) == n // 2  # 2 inputs reach 2 new directions a step (generic)


def closure_sequence(limit: int) -> list[int]:
    """1, 2, 3, 5, 8, …: the last visit's durations of a run of closure failures, up to ``limit``."""
    out = [1]
    while out[-1] < limit:
        out.append(T.grown(out[-1], T.CLOSURE_GROWTH))
    return out


def maze(passages: int, n: int, dt: float = 0.5):
    """``(problem, visits)`` of ``F goal`` for the random n-state system (seed 0) on the maze."""
    world = World.from_dict(Instance(passages, "random", n=n, system_seed=0, dt=dt).world_dict())
    graph = abstract(world)
    witness = graph_satisfiable(graph.adjacency, graph.labels, initial_cells(world, graph)[0], parse("F goal"))
    problem = ContinuousProblem.build(world.robot, graph, formulation=formulation_for(n))
    return problem, T.collapse(witness.cells, witness.loop)[0]


@pytest.mark.parametrize("n", [4, 10, 20, 100])
def test_the_stop_guess_is_the_last_member_of_the_closure_sequence_below_the_index(n):
    problem, visits = maze(2, n)
    mu = problem.arrays.index
    guess = T.stop_steps(problem)
    seq = closure_sequence(max(mu, 2))
    assert guess in seq and (guess == 1 or guess <= mu - 1)
    assert T.grown(guess, T.CLOSURE_GROWTH) > mu - 1
    assert (n, guess) in ((4, 1), (10, 3), (20, 8), (100, 41))
    est = T.estimate(problem, visits, len(visits) - 1, rest=True)
    assert est[-1] == guess and est[:-1] == T.estimate(problem, visits, len(visits) - 1)[:-1]
    assert T.estimate(problem, visits, None)[-1] == 1  # a free end has no stop


def test_a_double_integrator_keeps_a_one_sample_guess():
    world = World.from_dict(Instance(2, "double_integrator", dt=0.5).world_dict())
    problem = ContinuousProblem.build(world.robot, abstract(world), formulation=formulation_for(4))
    assert problem.arrays.index == 2 and T.stop_steps(problem) == 1


def test_starting_at_the_guess_gives_the_timing_of_starting_at_one_with_fewer_lps():
    problem, visits = maze(2, 10)
    m = len(visits) - 1
    est = T.estimate(problem, visits, m, rest=True)
    assert est[-1] > 1
    runs = {}
    for name, first in (("guess", None), ("one", est[:-1] + (1,))):
        session = LpSession(problem)
        runs[name] = (T.retime(problem, visits, rest=True, durations=first, session=session), session.stats.calls)
    (guess, guess_lps), (one, one_lps) = runs["guess"], runs["one"]
    assert guess is not None and guess.durations == one.durations
    assert guess_lps < one_lps
    again = check(problem, guess.cells, guess.loop)  # a fresh solve, not the search's verdict
    assert again.feasible and np.allclose(again.states[-1], again.states[-2], atol=1e-7)


@pytest.fixture(scope="module")
def maze10():
    return maze(2, 10)


@pytest.mark.parametrize("seed", range(6))
def test_a_prefix_verdict_with_the_effort_as_cost_is_the_one_without_and_the_oracles(maze10, seed):
    """The timing search's diagnosis solves prefixes with the effort as a tie-breaking cost: same verdicts."""
    from ltlplan.continuous.explain import prefix_system
    from ltlplan.continuous.lp import CandidateSolver, effort_cost
    from tests.support.lp_oracle import feasible as oracle_feasible

    problem, visits = maze10
    rng = np.random.default_rng(seed)
    m = len(visits) - 1
    est = T.estimate(problem, visits, m, rest=True)
    d = [max(1, int(round(x * rng.uniform(0.4, 1.3)))) for x in est]
    cells, loop = T.expand(visits, d, m, rest=True)
    K = len(cells) - 1
    warm = CandidateSolver(LpSession(problem), cells, loop)  # one model, the prefixes in bisection order
    ends = sorted({int(e) for e in rng.integers(1, K, size=4)}, reverse=True)
    for e in ends:
        with_cost = warm.feasible(prefix_system(e - 1), purpose="timing", cost=effort_cost)
        cold = CandidateSolver(LpSession(problem), cells, loop).feasible(prefix_system(e - 1), purpose="timing")
        oracle = oracle_feasible(problem.robot, problem.cells, cells[:e + 1], None, margin=problem.margin).feasible
        assert with_cost == cold == oracle, (d, e)


def test_the_next_ending_of_the_same_visits_starts_from_the_path_repairs():
    """The lasso after the at-rest ending: the same timing as in a fresh session, without the path repairs again."""
    problem, visits = maze(2, 20)
    m = len(visits) - 1
    session = LpSession(problem)
    at_rest = T.retime(problem, visits, rest=True, session=session)
    repaired = session.path_repairs[tuple(visits)]
    est = T.estimate(problem, visits, m)
    assert repaired[-1] == 1 and repaired[:-1] == at_rest.durations[:-1] != est[:-1]  # a path visit was grown
    before = session.stats.calls
    carried = T.retime(problem, visits, loop_visit=m, session=session)
    carried_lps = session.stats.calls - before
    fresh_session = LpSession(problem)
    fresh = T.retime(problem, visits, loop_visit=m, session=fresh_session)
    assert carried.durations == fresh.durations and carried_lps < fresh_session.stats.calls
    again = check(problem, carried.cells, carried.loop)
    assert again.feasible


def test_carried_durations_leave_the_last_visit_the_fixed_ones_and_the_limit_alone():
    from ltlplan.planner.timing.repair import _carried, _record_path_repair

    assert _carried(None, [3, 4, 5], {}, None, False, 100) == [3, 4, 5]
    assert _carried((6, 2, 1), [3, 4, 5], {}, None, False, 100) == [6, 4, 5]
    assert _carried((6, 9, 1), [3, 4, 5], {1: 4}, None, False, 100) == [6, 4, 5]
    assert _carried((60, 9, 1), [3, 4, 5], {}, None, False, 20) == [3, 4, 5]  # 74 samples > 20: not carried

    class Session:
        path_repairs: dict = {}

    s = Session()
    _record_path_repair(s, (7, 8, 9), [5, 2, 30])
    _record_path_repair(s, (7, 8, 9), [4, 6, 40])
    assert s.path_repairs[(7, 8, 9)] == (5, 6, 1)
