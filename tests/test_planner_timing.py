"""The timing search (ltlplan.planner.timing): feasible timings of visit sequences, compression, limits."""

from __future__ import annotations

import itertools
import json
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlplan import plan as ltlplan_plan
from ltlplan.abstraction import abstract
from ltlplan.continuous import ContinuousProblem, LpSession, TimeLimitReached, check, formulation_for
from ltlplan.discrete import graph_satisfiable
from ltlplan.planner import timing as T
from ltlplan.planner.timing import repair
from ltlplan.planner.start import initial_cells
from ltlplan.spec import parse
from ltlplan.world import World

WALL = {
    "workspace": {"box": [[0, 10], [0, 10]]},
    "obstacles": [{"name": "wall", "box": [[4, 6], [0, 8]]}],
    "regions": {"goal": {"box": [[8, 10], [0, 2]]}},
    "robot": {"model": "double_integrator", "dt": 0.5, "u_max": 1.0, "x0": [1, 1, 0, 0]},
}
ROOMS = Path(__file__).resolve().parents[1] / "specs" / "worlds" / "rooms.json"


def setup(world_dict, spec):
    """``(problem, visits, loop_visit)`` of the collapsed product witness of ``spec``."""
    world = World.from_dict(world_dict)
    graph = abstract(world)
    witness = graph_satisfiable(graph.adjacency, graph.labels, initial_cells(world, graph)[0], parse(spec))
    n = np.asarray(world.robot.A).shape[0]
    problem = ContinuousProblem.build(world.robot, graph, formulation=formulation_for(n))
    visits, loop_visit = T.collapse(witness.cells, witness.loop)
    return problem, visits, loop_visit


@pytest.fixture(scope="module")
def wall():
    problem, visits, _ = setup(WALL, "F goal")
    return problem, visits


def assert_feasible_timing(problem, timing, visits, loop_visit):
    assert min(timing.durations) >= 1 and len(timing.durations) == len(visits)
    assert (timing.cells, timing.loop) == T.expand(visits, timing.durations, loop_visit, rest=timing.rest)
    assert T.collapse(timing.cells, timing.loop) == (tuple(visits), loop_visit)
    assert timing.result.feasible and timing.result.states.shape[0] == timing.K + 1
    again = check(problem, timing.cells, timing.loop)  # a fresh solve, not the search's own verdict
    assert again.feasible


@pytest.mark.parametrize("locate", ["visit", "step"])
def test_a_finite_timing_is_feasible_and_keeps_the_visits(wall, locate):
    problem, visits = wall
    timing = T.retime(problem, visits, locate=locate)
    assert timing is not None
    assert_feasible_timing(problem, timing, visits, None)
    goal = problem.cells[visits[-1]]
    assert np.all(goal.A @ timing.result.states[-1][:2] <= goal.b + 1e-9)


def test_a_timing_ending_at_rest_holds_still(wall):
    problem, visits = wall
    m = len(visits) - 1
    timing = T.retime(problem, visits, rest=True)
    assert timing is not None and timing.rest
    assert_feasible_timing(problem, timing, visits, m)
    assert timing.loop == timing.K - 1 and timing.K == sum(timing.durations)
    X = timing.result.states
    assert np.allclose(X[-1], X[-2], atol=1e-7) and np.allclose(X[-1][2:], 0, atol=1e-7)  # at rest: no velocity


def test_a_single_visit(wall):
    problem, visits = wall
    start = visits[:1]
    assert T.retime(problem, start).K == 0
    for kw in ({"rest": True}, {"loop_visit": 0}):  # x0 is at rest: it may stay put from step 0 on
        timing = T.retime(problem, start, **kw)
        assert timing.K == 1 and timing.loop == 0
        assert_feasible_timing(problem, timing, start, 0)


def test_a_patrol_lasso_on_the_rooms_world():
    problem, visits, loop_visit = setup(json.loads(ROOMS.read_text()), "G F r1 & G F r2")
    assert loop_visit is not None
    timing = T.retime(problem, visits, loop_visit=loop_visit)
    assert timing is not None
    assert_feasible_timing(problem, timing, visits, loop_visit)
    shorter = T.compress(problem, timing, max_lps=6)
    assert shorter.K <= timing.K
    assert_feasible_timing(problem, shorter, visits, loop_visit)


def test_compress_never_returns_an_infeasible_or_longer_timing(wall):
    problem, visits = wall
    m = len(visits) - 1
    for loop_visit, rest, fixed in ((None, False, None), (m, True, {0: 15})):
        timing = T.retime(problem, visits, rest=rest, fixed=fixed)
        assert timing.rest == rest and (not fixed or timing.durations[0] == 15)
        for kw in ({"max_lps": 3}, {"passes": 1}):
            shorter = T.compress(problem, timing, fixed=fixed, **kw)
            assert shorter.K <= timing.K and shorter.rest == rest
            assert all(a <= b for a, b in zip(shorter.durations, timing.durations))
            assert_feasible_timing(problem, shorter, visits, loop_visit)
            if fixed:
                assert shorter.durations[0] == 15
        assert T.compress(problem, timing, passes=1).K < timing.K  # the rest-to-rest estimate has slack here


def test_the_failing_visit_is_the_one_of_the_earliest_infeasible_prefix(wall):
    from ltlplan.continuous.explain import earliest_infeasible_prefix
    from ltlplan.continuous.lp import CandidateSolver

    problem, visits = wall
    session = LpSession(problem)
    kinds = set()
    for rest in (False, True):
        for d in ((1, 1, 1, 1), (3, 2, 5, 1), (12, 1, 1, 1), (12, 10, 2, 1), (9, 10, 12, 1), (12, 10, 7, 1), (16, 3, 12, 1)):
            cells, loop = T.expand(visits, d, rest=rest)
            solver = CandidateSolver(session, cells, loop)
            k = earliest_infeasible_prefix(solver)  # the exact step, by the project's bisection
            feasible = check(problem, cells, loop, session=session).feasible
            got = "feasible" if feasible else repair._failing_step(solver, d, loop, rest)
            if k is None:
                assert got == ("feasible" if feasible else "closure")
                kinds.add(got)
                continue
            steps = repair._visit_of_steps(d, len(visits) - 1 if rest else None, rest)
            assert steps[got] == steps[k + 1], (d, got, k + 1)
            kind = "entry" if steps[k + 1] != steps[k] else "overshoot"
            if kind == "entry":  # located exactly
                assert got == k + 1
            kinds.add(kind)
    assert kinds == {"feasible", "closure", "entry", "overshoot"}


def test_a_closure_hint_against_the_ray_is_a_proof_that_the_path_fails(wall):
    """``_closure_hint`` False means the ray certifies the path itself: never on a candidate whose path is feasible."""
    from ltlplan.continuous.lp import CandidateSolver

    problem, visits = wall
    session = LpSession(problem)
    hints = set()
    for d in ((1, 1, 1, 1), (3, 2, 5, 1), (12, 1, 1, 1), (12, 10, 2, 1), (9, 10, 12, 1), (12, 10, 7, 1), (16, 3, 12, 1)):
        cells, loop = T.expand(visits, d, rest=True)
        solver = CandidateSolver(session, cells, loop)
        if check(problem, cells, loop, session=session).feasible:
            continue
        hint = repair._closure_hint(solver)
        hints.add(hint)
        if not hint:
            assert repair._failing_step(solver, d, len(visits) - 1, True) != "closure", d
    assert hints  # some candidates were infeasible


@pytest.mark.parametrize("every", [1, 2, T.CONFIRM_EVERY])
def test_retime_with_closure_hints_returns_a_feasible_stop(wall, monkeypatch, every):
    """However often the hint is confirmed, the at-rest timing found is feasible (each is an LP's verdict)."""
    problem, visits = wall
    monkeypatch.setattr(repair, "CONFIRM_EVERY", every)
    hints = []
    real = repair._closure_hint
    monkeypatch.setattr(repair, "_closure_hint", lambda solver: hints.append(real(solver)) or hints[-1])
    # too short a stop after a fast arrival: closure failures in a row, and (3, 2, 5, 1) a path failure after them
    for d in ((3, 2, 5, 1), (12, 1, 1, 1), (12, 10, 2, 1), (6, 5, 3, 1)):
        timing = T.retime(problem, visits, rest=True, durations=d)
        assert timing is not None and timing.rest
        assert_feasible_timing(problem, timing, visits, len(visits) - 1)
    # every round diagnosed: no hint is asked for; else hints stand in for diagnoses
    assert (hints == []) if every == 1 else (True in hints)
    if every > 2:  # unconfirmed hints: after closure repairs, (3, 2, 5, 1)'s ray points at the path again
        assert False in hints


def test_deadline_raises_and_restores_the_sessions_own(wall):
    problem, visits = wall
    session = LpSession(problem)
    with pytest.raises(TimeLimitReached):
        T.retime(problem, visits, deadline=time.perf_counter() - 1, session=session)
    assert session.deadline is None
    later = time.perf_counter() + 3600
    session.deadline = later
    timing = T.retime(problem, visits, deadline=time.perf_counter() + 3000, session=session)
    assert timing is not None and session.deadline == later
    same = T.compress(problem, timing, deadline=time.perf_counter() - 1, session=session)  # anytime: the input back
    assert same.durations == timing.durations and same.result.feasible
    session.deadline = time.perf_counter() - 1  # the planner's own limit counts too
    with pytest.raises(TimeLimitReached):
        T.retime(problem, visits, session=session)


def test_a_robot_that_cannot_stop_gets_no_timing():
    drift = dict(WALL, robot={"A": [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]],
                              "B": [[0.5, 0], [0, 0.5], [0, 0], [0, 0]], "position": [0, 1],
                              "x0": [1, 1, 1, 0], "u_max": 1.0})
    # x moves by 1 +- 0.5 every step: the robot can neither stop nor climb the 7 m to pass the wall before it
    problem, visits, _ = setup(drift, "F goal")
    session = LpSession(problem)
    assert T.retime(problem, visits, rest=True, max_total=80, session=session) is None
    assert T.retime(problem, visits, max_total=80, session=session) is None
    assert session.stats.calls < 300


def test_bad_visit_sequences_are_errors(wall):
    problem, visits = wall
    with pytest.raises(ValueError, match="not adjacent"):
        T.retime(problem, (visits[0], visits[-1]))
    with pytest.raises(ValueError, match="same cell"):
        T.retime(problem, (visits[0], visits[0]))
    with pytest.raises(ValueError, match="must be adjacent"):
        T.retime(problem, visits, loop_visit=0)  # the goal is not next to the start
    with pytest.raises(ValueError, match="rest=True"):
        T.retime(problem, visits, loop_visit=0, rest=True)
    with pytest.raises(ValueError, match="durations"):
        T.retime(problem, visits, durations=[1])


# ---------------------------------------------------------------------------------------------- the convention


@st.composite
def visit_runs(draw):
    """Visits (consecutive distinct), durations and a loop visit in canonical form (v_m != v_j for j < m)."""
    m = draw(st.integers(0, 5))
    visits = [draw(st.integers(0, 3))]
    for _ in range(m):
        visits.append(draw(st.integers(0, 3).filter(lambda c: c != visits[-1])))
    durations = draw(st.lists(st.integers(1, 5), min_size=m + 1, max_size=m + 1))
    choices = [None, m] + [j for j in range(m) if visits[j] != visits[m]]
    return visits, durations, draw(st.sampled_from(choices))


def _stutter_free(word):
    out = []
    for c in word:
        if not out or out[-1] != c:
            out.append(c)
    return out


@given(visit_runs())
def test_expand_realises_the_visit_word_and_collapse_inverts_it(run):
    visits, durations, j = run
    cells, loop = T.expand(visits, durations, j)
    assert T.collapse(cells, loop) == (tuple(visits), j)
    if j is None:
        assert loop is None and _stutter_free(cells) == visits and len(cells) == sum(durations)
        return
    K = len(cells) - 1
    assert 0 <= loop < K and cells[K] == cells[loop]
    # the infinite sample word c_0 .. c_{l-1} (c_l .. c_{K-1})^ω against the visit word v_0 .. v_m (v_j .. v_m)^ω
    samples = [cells[t] if t < K else cells[loop + (t - loop) % (K - loop)] for t in range(K + 4 * (K - loop))]
    word = visits + visits[j:] * (len(samples) + 1)
    got, want = _stutter_free(samples), _stutter_free(word)
    assert got == want[: len(got)] and len(got) >= len(visits)
    lap = cells[loop:K]  # every lap spends d_i samples in visit i
    assert len(lap) == sum(durations[j:])


# -- formulas with X: the timing search with the word check (ltlplan.planner.words.word_check)


def _context(world, spec, *, free_end=False):
    """The run context of ``spec`` in ``world`` (LTL, the path between samples counts)."""
    from ltlplan.planner.context import make_context
    from ltlplan.planner.stats import Tally

    return make_context(world, world, parse(spec), semantics="ltl", free_end=free_end, samples_only=False,
                        objective="effort", graph=None, tally=Tally())


def _witness(ctx):
    """The emptiness check's witness of ``ctx``."""
    from ltlplan.planner.budget import Budget
    from ltlplan.planner.context import RunState
    from ltlplan.planner.sources import witness
    from ltlplan.planner.stats import Tally

    return witness(ctx, RunState(Tally(), Budget.of(30.0)))


def test_the_word_check_follows_the_semantics_of_a_formula_with_x():
    from ltlplan.spec import holds_finite, holds_lasso

    world = World.from_dict(WALL)
    run = _context(world, "F goal & G(goal -> X !goal)")
    assert _context(world, "F goal").word_check() is None  # no X: no check
    goal = next(i for i, c in enumerate(run.cells) if "goal" in c.labels)
    other = next(i for i, c in enumerate(run.cells) if "goal" not in c.labels)
    admissible = run.word_check()
    f = run.formula
    for cells, loop in [((other, goal, other, other), 2), ((other, goal, goal, other, other), 3),
                        ((other, goal, other), None), ((other, other, goal), None)]:
        word = [run.cells[c].labels for c in cells]
        K = len(cells) - 1
        expected = holds_lasso(f, word[:K], loop) if loop is not None else holds_lasso(f, word, K)
        assert admissible(cells, loop) == expected
    assert admissible((other, goal, other, other), 2) and not admissible((other, goal, goal, other, other), 3)
    assert not admissible((other, other, goal), None)  # staying in goal forever repeats goal
    free = _context(world, "F goal & G(goal -> X !goal)", free_end=True).word_check()
    assert free((other, other, goal), None) == holds_finite(f, [run.cells[c].labels for c in (other, other, goal)])
    # A fixed letter (step 0 on a boundary) replaces the cell's labels.
    from ltlplan.planner.words import word_check

    fixed = word_check(run.formula, run.labels, {1: frozenset({"goal"})}, ltlf=False, free_end=False)
    assert not fixed((other, other, goal, other, other), 3)


@pytest.mark.parametrize("spec", ["fair_visit", "prompt_reaction", "ordered_patrolling"])
def test_formulas_with_x_get_a_timed_plan_when_its_word_satisfies_them(spec):
    import ltlplan
    from ltlplan.planner import verify_plan
    from ltlplan.spec import parse_file
    from ltlplan.world import load_world

    world = load_world(ROOMS)
    formula = parse_file(ROOMS.parents[1] / f"{spec}.ltl")
    p = ltlplan.plan(world, formula, timeout=60)
    assert p.status == "sat" and verify_plan(p, world, formula).ok
    assert p.stats.first_horizon is not None and p.stats.iterations == 0  # the timing search's plan, no SAT search


def test_a_timing_whose_word_breaks_the_formula_is_never_returned():
    # goal visited for one sample at a time and never stayed in: a timing that lingers in goal is refused,
    # and whatever the planner returns satisfies the formula (verified).
    import ltlplan
    from ltlplan.planner import verify_plan

    world = World.from_dict(WALL)
    formula = parse("G F goal & G(goal -> X !goal)")
    p = ltlplan.plan(world, formula, timeout=60)
    assert p.status == "sat" and verify_plan(p, world, formula).ok
    runs = [sum(1 for _ in g) for k, g in itertools.groupby(p.labels) if "goal" in k]
    assert max(runs) == 1


def test_next_depth_counts_nested_x():
    from ltlplan.spec.transform import next_depth, stutter_invariant

    for text, depth in [("F goal", 0), ("X a", 1), ("G(a -> X !a)", 1), ("X X a | X b", 2), ("F(a & X(b U X X c))", 3),
                        ("G F a & G(b -> X X X b)", 3)]:
        assert next_depth(parse(text)) == depth
        assert stutter_invariant(parse(text)) == (depth == 0)


@pytest.mark.parametrize("dt", [1.0, 0.5])
def test_a_visit_the_word_keeps_short_is_fixed_and_the_timing_search_still_answers(dt):
    # G(door -> X !door): the door is crossed in one sample.  The timing search's first guess lingers there,
    # which the word check refuses; the guide fixes the door's visit at the witness's one sample and lets
    # the others grow (the stuttering principle), so the first mode answers from the timing search.
    import ltlplan
    from benchmarks.sampling import world_with_dt
    from ltlplan.planner import verify_plan

    world = world_with_dt(ROOMS, dt)
    formula = parse("G F r1 & G F r2 & G (door -> X !door)")
    p = ltlplan.plan(world, formula, timeout=60)
    assert p.status == "sat" and verify_plan(p, world, formula).ok
    assert p.stats.first_horizon is not None and p.stats.iterations == 0  # the timing search's plan, no SAT search
    door_runs = [sum(1 for _ in g) for k, g in itertools.groupby(p.labels) if "door" in k]
    assert door_runs and max(door_runs) == 1


def test_the_guide_only_steps_in_when_the_estimate_breaks_the_word():
    from ltlplan.planner.endings import Lasso
    from ltlplan.planner.pipeline import lp
    from ltlplan.planner.words import duration_guide, next_depth
    from ltlplan.world import load_world

    world = load_world(ROOMS)
    for spec, guided in [("G F r1 & G F r2 & G (door -> X !door)", True), ("G F r1 & G F r2 & G (r1 -> X F r2)", False)]:
        run = _context(world, spec)
        problem, _ = lp(run, deadline=time.perf_counter() + 30)
        witness = _witness(run)
        visits, loop_visit = T.collapse(witness.cells, witness.loop)
        admissible = run.word_check()
        guide = duration_guide(problem, run.formula, witness, visits, Lasso(loop_visit), admissible)
        assert bool(guide) == guided
        if guided:
            d, fixed = guide["durations"], guide["fixed"]
            assert admissible(*T.expand(visits, d, loop_visit))  # the first guess's word satisfies the formula
            assert fixed and all(d[i] == x and x <= next_depth(run.formula) for i, x in fixed.items())
            door = {c for c in range(len(run.cells)) if "door" in run.labels[c]}
            assert {i for i, v in enumerate(visits) if v in door} <= set(fixed)
            # lengthening any free visit keeps the word (blocks of N + 1 samples or more are all alike)
            for i in set(range(len(d))) - set(fixed):
                assert admissible(*T.expand(visits, d[:i] + (d[i] + 3,) + d[i + 1:], loop_visit))


def test_an_ending_that_runs_out_of_its_share_of_time_does_not_end_the_run(monkeypatch):
    # A robot that can never come to rest would keep the at-rest timing growing until the time limit
    # (a random system of the robustness sweep: unknown after 30 s in the timing search, the exact search
    # never run).  Each ending gets half of the time left: here the at-rest one is made to burn its share,
    # and the lasso ending still answers.
    import ltlplan
    import ltlplan.planner.endings as endings
    from ltlplan.planner import verify_plan
    from ltlplan.world import load_world

    real = endings.retime

    def hopeless_at_rest(problem, visits, *, deadline=None, rest=False, **kw):
        if rest:
            while time.perf_counter() < deadline:
                time.sleep(0.01)
            raise TimeLimitReached("the at-rest ending's share", stage="timing")
        return real(problem, visits, deadline=deadline, rest=rest, **kw)

    monkeypatch.setattr(endings, "retime", hopeless_at_rest)
    world = load_world(ROOMS)
    formula = parse("F goal")
    p = ltlplan.plan(world, formula, timeout=4)
    assert p.status == "sat" and verify_plan(p, world, formula).ok
    assert p.stats.timing_shapes_timed_out == 1 and p.stats.first_horizon is not None  # the lasso ending's plan


def test_a_lasso_is_also_timed_with_one_lap_unrolled(monkeypatch):
    # When the lasso ending fails (its closure falls in the first visits, where x0 pins the state), the same
    # infinite word with one lap unrolled is timed: visits v_0..v_m v_j..v_m with the loop at the second v_j.
    import ltlplan
    import ltlplan.planner.endings as endings
    from ltlplan.planner import verify_plan
    from ltlplan.world import load_world

    real, calls = endings.retime, []

    def only_unrolled(problem, visits, *, loop_visit=None, rest=False, **kw):
        calls.append((tuple(visits), loop_visit, rest))
        if len(calls) == 1 or rest:
            return None  # the witness's own lasso (and an at-rest ending) "fail"
        return real(problem, visits, loop_visit=loop_visit, rest=rest, **kw)

    monkeypatch.setattr(endings, "retime", only_unrolled)
    world = load_world(ROOMS)
    formula = parse("G F r1 & G F r2")
    p = ltlplan.plan(world, formula, timeout=60)
    assert p.status == "sat" and verify_plan(p, world, formula).ok and p.stats.first_horizon is not None
    (v, j, _), (v2, j2, _) = calls[0], calls[1]
    assert j is not None and v2 == v + v[j:] and j2 == len(v)
    assert p.loop is not None and len(T.collapse(p.cells, p.loop)[0]) >= len(v)  # the prefix holds a whole lap


@pytest.mark.parametrize("spec", ["G !d", "F a & G !d", "F G a"])
def test_a_free_end_timing_is_word_checked_under_the_finite_semantics(spec):
    """No finite run satisfies these under the pessimistic semantics: the timing search must not offer one.

    Before, the at-rest witness was timed as a finite run, which the verifier
    refused (a verification failure on every such run, sweep 2); now the lasso
    ending is timed directly.
    """
    world = World.from_dict({
        "workspace": {"box": [[0, 10], [0, 10]]}, "obstacles": [],
        "regions": {"a": {"box": [[7, 9], [7, 9]]}, "d": {"box": [[1, 3], [7, 9]]}},
        "robot": {"model": "double_integrator", "dt": 0.5, "x0": [5, 5, 0, 0], "u_max": 1.0},
    })
    plan = ltlplan_plan(world, spec, timeout=60, free_end=True)
    assert plan.status == "sat" and plan.loop is not None
    assert plan.stats.verification_failures == 0
    assert plan.stats.first_horizon is not None
