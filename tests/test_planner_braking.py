"""The braking stage: a fast start brakes first, then the formula progressed through the stop is planned from rest."""

from __future__ import annotations

import numpy as np

import ltlplan
from ltlplan.options import PlanOptions
from ltlplan.planner import pipeline
from ltlplan.planner.braking import braked
from ltlplan.planner.budget import Budget
from ltlplan.planner.context import RunState, make_context
from ltlplan.planner.stats import Tally
from ltlplan.spec import parse
from ltlplan.spec.progression import progress_word
from ltlplan.verify import verify_plan
from ltlplan.world import World

#: A start in the 0.45 m wide region b at 1.5 m/s up and to the right: its first step passes the corner b shares
#: with two other cells, which no move of the abstraction describes (from the refutation sweep: `unknown` at 60 s).
FAST = {"workspace": {"box": [[0.0, 9.0], [0.0, 7.5]]},
        "obstacles": [{"name": "o0", "box": [[1.008, 1.885], [0.747, 2.083]]},
                      {"name": "o1", "box": [[1.269, 3.742], [1.612, 3.266]]},
                      {"name": "o2", "box": [[5.615, 5.813], [0.0, 2.92]]}],
        "regions": {"goal": {"box": [[4.007, 6.177], [0.631, 2.641]]}, "a": {"box": [[5.552, 7.65], [2.037, 2.846]]},
                    "b": {"box": [[2.048, 2.503], [3.445, 4.576]]}, "bad": {"box": [[1.126, 4.838], [1.438, 1.494]]}},
        "robot": {"model": "double_integrator", "dt": 0.5, "x0": [2.472, 3.816, 0.567, 1.436], "u_max": 0.5}}


def context(world, text, *, semantics="ltl", free_end=False):
    tally = Tally()
    state = RunState(tally, Budget.of(30.0, started=tally.started))
    ctx = make_context(world, world, parse(text), semantics=semantics, free_end=free_end, samples_only=False,
                       objective="effort", graph=None, label_margin=None, tally=tally)
    state.use(*pipeline.lp(ctx, state.deadline))
    return ctx, state


def brake(world, text, **question):
    """The braking stage on ``world`` and ``text`` with a spying run: ``(found, calls, state)``."""
    ctx, state = context(world, text, **question)
    run, calls = spying()
    found = braked(ctx, state, PlanOptions(timeout=30, semantics=question.get("semantics", "ltl"),
                                           free_end=question.get("free_end", False)), run)
    return found, calls, state


def spying():
    calls = []

    def run(world, truth, formula, options, **kw):
        calls.append((world, formula, options))
        return pipeline.run(world, truth, formula, options, **kw)
    return run, calls


def test_a_fast_start_across_a_corner_is_planned_braking_first():
    world = World.from_dict(FAST)
    result = ltlplan.plan(world, "G F a & G !bad", timeout=30)
    assert result.status == "sat", result.stats
    assert verify_plan(result, world, "G F a & G !bad").ok
    speed = np.linalg.norm(result.states[:, 2:], axis=1)
    s = int(np.argmax(speed < 1e-7))
    assert s > 0 and np.allclose(result.states[s, 2:], 0.0, atol=1e-7)  # at rest after the stop's s steps
    assert np.all(np.abs(result.inputs[:s]) <= 0.5 + 1e-9)


def test_the_rest_is_the_formula_progressed_through_the_stops_letters_from_its_rest():
    world = World.from_dict(FAST)
    found, calls, _ = brake(world, "F b & G F a")
    assert found is not None and len(calls) == 1
    rest_world, formula, options = calls[0]
    s = int(np.argmax(np.all(np.isclose(found.plan.states, rest_world.robot.x0), axis=1)))
    assert s > 0 and np.allclose(rest_world.robot.x0[2:], 0.0, atol=1e-9)
    assert formula == progress_word(parse("F b & G F a"), [frozenset(found.plan.labels[t]) for t in range(s)])
    assert formula == parse("G F a")  # b, the start's region, was met during the stop
    assert options.timeout < 30 and str(options.mode) == "first"
    assert verify_plan(found.plan, world, "F b & G F a").ok


def test_a_stop_that_breaks_a_safety_part_plans_nothing():
    world = World.from_dict(FAST)
    ctx, state = context(world, "G !b & G F a")  # the start is in b: every continuation is false
    run, calls = spying()
    assert braked(ctx, state, PlanOptions(timeout=30, semantics="ltl"), run) is None and not calls
    at_rest = World.from_dict({**FAST, "robot": {**FAST["robot"], "x0": [2.3, 4.0, 0.0, 0.0]}})
    ctx, state = context(at_rest, "G F a")
    assert braked(ctx, state, PlanOptions(timeout=30, semantics="ltl"), run) is None and not calls  # nothing to brake


#: A start on the left face of o0 moving into it at 0.14 m/s (from the refutation sweep): every path enters o0.
WALL = {"workspace": {"box": [[0.0, 4.2], [0.0, 6.2]]},
        "obstacles": [{"name": "o0", "box": [[0.304, 3.046], [3.263, 3.373]]},
                      {"name": "o1", "box": [[0.0, 2.947], [4.764, 4.965]]},
                      {"name": "o2", "box": [[1.342, 1.816], [4.25, 6.15]]},
                      {"name": "o3", "box": [[0.454, 2.663], [3.872, 5.041]]}],
        "regions": {"goal": {"box": [[1.956, 2.663], [0.495, 2.696]]}, "a": {"box": [[0.268, 2.392], [3.594, 5.982]]},
                    "b": {"box": [[1.03, 2.847], [3.739, 4.712]]}, "bad": {"box": [[0.0, 4.2], [2.934, 3.161]]}},
        "robot": {"model": "double_integrator", "dt": 1.0, "x0": [0.304, 3.277, 0.139, -1.39], "u_max": 2.0,
                  "state_bounds": [[None, None], [None, None], [-0.792, 0.792], [-2.223, 2.223]]}}


def test_a_stop_through_an_obstacle_plans_nothing_and_sets_no_candidate_aside():
    found, calls, state = brake(World.from_dict(WALL), "G F a & G F b")
    assert found is None and not calls
    assert state.tally.verification_failures == 0  # an unsat of the search stays possible


def test_a_rest_run_without_a_timing_stage_adds_its_counters():
    """A rest whose run never timed a witness (its ``time_timing_s`` is None) is counted as 0 seconds of timing."""
    import dataclasses

    world = World.from_dict(FAST)
    ctx, state = context(world, "F b & G F a")

    def untimed(*args, **kw):
        c, s, plan = pipeline.run(*args, **kw)
        return c, s, dataclasses.replace(plan, stats=dataclasses.replace(plan.stats, time_timing_s=None))

    timing = state.tally.time_timing_s or 0.0
    found = braked(ctx, state, PlanOptions(timeout=30, semantics="ltl"), untimed)
    assert found is not None and state.tally.time_timing_s >= timing


def test_a_stop_ending_past_a_state_bound_by_a_rounding_plans_nothing(monkeypatch):
    from ltlplan.planner import braking

    bounded = {**FAST, "robot": {**FAST["robot"], "state_bounds": [[None, None], [None, 6.0], [None, None], [None, None]]}}
    world = World.from_dict(bounded)
    ctx, state = context(world, "G F a")
    X = np.array([world.robot.x0, [2.5, 6.0 + 1e-12, 0.0, 0.0]])  # the verifier's tolerance accepts it, a start not
    monkeypatch.setattr(braking, "_stop_in_box", lambda ctx, state: (X, np.zeros((1, 2)), (25, 29), (frozenset({"b"}), frozenset())))
    monkeypatch.setattr(braking, "_verified", lambda *args: True)
    run, calls = spying()
    assert braked(ctx, state, PlanOptions(timeout=30, semantics="ltl"), run) is None and not calls


#: A start 0.6 m below the workspace's top face moving up at 1.09 m/s, ū = 1: its quickest stop ends 3 mm from
#: the face and the arc of its last braking step passes it unless the stop keeps a little more room (sweep case).
EDGE = {"workspace": {"box": [[0.0, 5.7], [0.0, 8.3]]},
        "obstacles": [{"name": "o0", "box": [[4.069, 4.147], [2.229, 7.85]]},
                      {"name": "o1", "box": [[0.0, 3.36], [6.03, 6.187]]}],
        "regions": {"goal": {"box": [[1.556, 2.374], [3.048, 5.132]]}, "a": {"box": [[3.204, 4.87], [5.386, 7.37]]},
                    "b": {"box": [[1.257, 2.54], [3.294, 5.648]]}, "bad": {"box": [[1.126, 3.63], [0.479, 0.753]]}},
        "robot": {"model": "double_integrator", "dt": 0.25, "x0": [2.957, 7.704, 0.255, 1.089], "u_max": 1.0}}


def test_a_stop_whose_path_would_leave_the_box_between_samples_is_solved_again_with_more_room():
    world = World.from_dict(EDGE)
    found, calls, _ = brake(world, "F goal")
    assert found is not None and len(calls) == 1
    assert verify_plan(found.plan, world, "F goal").ok
    assert calls[0][0].robot.x0[1] < 8.3 - 1e-3  # the stop keeps more than the margin from the top face


def test_finite_runs_brake_with_their_own_progression():
    world = World.from_dict(FAST)
    for semantics, free_end, words in (("ltl", True, "free"), ("ltlf", False, "ltlf")):
        found, calls, _ = brake(world, "F a & G !bad", semantics=semantics, free_end=free_end)
        assert found is not None and len(calls) == 1
        s = int(np.argmax(np.all(np.isclose(found.plan.states, calls[0][0].robot.x0), axis=1)))
        letters = [frozenset(found.plan.labels[t]) & {"a", "bad"} for t in range(s)]
        assert calls[0][1] == progress_word(parse("F a & G !bad"), letters, semantics=words)
        assert verify_plan(found.plan, world, "F a & G !bad", semantics=semantics, free_end=free_end).ok
