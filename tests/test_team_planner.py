"""The first team planner: per-robot parts planned alone, combined on one horizon, scheduled by delays, verified."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ltlplan
from ltlplan.plans import TeamPlan
from ltlplan.planner.team import conjuncts, own_part, split
from ltlplan.planner.team_priorities import combine, schedule
from ltlplan.verify import verify_team_plan
from ltlplan.spec import parse
from tests.test_verify_team import part, single, team_world

WORLD = team_world({"alice": single([1, 2]), "bob": single([8, 8])},
                   team_atoms={"both_in_b": {"region": "b", "at_least": 2}})


def test_a_conjunction_of_per_robot_conjuncts_splits():
    f = parse("G F alice.a & (G F alice.b & F bob.a) & true")
    parts, why = split(f, WORLD)
    assert why is None
    assert [str(c) for c in parts["alice"]] == ["G F alice.a", "G F alice.b", "1"]
    assert [str(c) for c in parts["bob"]] == ["F bob.a"]
    assert str(own_part(parts["alice"], "alice", WORLD)) == str(parse("G F a & G F b & true"))
    assert len(conjuncts(f)) == 4


@pytest.mark.parametrize("text, status", [
    ("F alice.a & F (alice.b & bob.b)", "sat"),  # a conjunct reads two robots
    ("F alice.a & G !b", "unsat"),  # a "some robot" atom: bob starts in b
    ("F alice.a & G !both_in_b", "sat"),  # a count
    ("F alice.a | F bob.b", "sat"),  # no conjunction at all
])
def test_a_coupled_mission_is_decided_by_the_joint_search(text, status):
    result = ltlplan.plan(WORLD, text, timeout=30)
    assert isinstance(result, TeamPlan) and result.status == status, result.stats
    assert result.stats.stopped_in is None
    if status == "sat":
        assert verify_team_plan(result, WORLD, text).ok
    else:
        assert "team's cell graphs" in result.stats.unsat_reason


def test_a_robots_own_unsat_part_makes_the_team_unsat():
    w = team_world({"alice": single([1, 2]), "bob": single([8, 8])},
                   regions={"a": {"box": [[0, 3], [0, 10]]}, "wall": {"box": [[4, 6], [0, 10]]}})
    result = ltlplan.plan(w, "F alice.wall & F bob.a & G !bob.wall", timeout=20)
    assert result.status == "unsat" and "robot 'bob' alone" in result.stats.unsat_reason


def test_per_robot_parts_are_planned_and_verified_as_a_team():
    result = ltlplan.plan(WORLD, "G F alice.a & G F alice.b & F G bob.b", timeout=30)
    assert result.status == "sat", result.stats
    assert verify_team_plan(result, WORLD, "G F alice.a & G F alice.b & F G bob.b").ok
    K = result.horizon
    assert all(p.states.shape[0] == K + 1 for p in result.robots.values())


def crossing():
    w = team_world({"alice": single([2, 5]), "bob": single([5, 2])}, separation=1.0, regions={"b": {"box": [[7, 10], [0, 10]]}})
    plans = {"alice": part(w, "alice", [[2, 5], [8, 5], [8, 5]]), "bob": part(w, "bob", [[5, 2], [5, 8], [5, 8]])}
    parts = {"alice": [parse("F alice.b")], "bob": [parse("true")]}
    return w, plans, parts


def test_a_robot_started_late_keeps_clear_and_without_delays_the_crossing_is_refused():
    w, plans, parts = crossing()
    team, failures = schedule(plans, parts, w, spec="F alice.b", max_delay=0)
    assert team is None and failures[0].startswith("separation: robots 'alice'")
    team, failures = schedule(plans, parts, w, spec="F alice.b")
    assert team is not None and len(failures) == 1
    assert team.robots["bob"].horizon == 3 and np.array_equal(team.robots["bob"].positions[1], [5, 2])
    assert verify_team_plan(team, w, "F alice.b").ok


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 4), st.integers(1, 4), st.integers(0, 4), st.integers(1, 4))
def test_lassos_combine_into_one_lasso_of_the_lcm_period(la, pa, lb, pb):
    """Each robot's combined run is its own infinite run: x_t = its x at the same t, loop L = max l, period lcm."""
    w = team_world({"alice": single([1, 1]), "bob": single([8, 4])}, regions={})
    def lasso(name, l, p, start):
        pts = [start] * (l + 1) + [[start[0], start[1] + 0.5 * (k + 1)] for k in range(p - 1)] + [start]
        return part(w, name, pts, loop=l)
    plans = {"alice": lasso("alice", la, pa, [1, 1]), "bob": lasso("bob", lb, pb, [8, 4])}
    team, why = combine(plans, w, spec="true", semantics="ltl", free_end=False)
    assert why is None
    L, P = max(la, lb), np.lcm(pa, pb)
    assert team.loop == L and team.horizon == L + P
    for name, (l, p) in (("alice", (la, pa)), ("bob", (lb, pb))):
        mine, own = team.robots[name].states, plans[name].states
        for t in range(team.horizon + 1):
            k = t if t <= l + p else l + (t - l) % p
            assert np.array_equal(mine[t], own[k])
    assert verify_team_plan(team, w, "true").ok


def test_the_public_entry_points_take_teams_and_the_one_robot_search_refuses_them(tmp_path):
    from ltlplan.planner import save_plan, search

    w, plans, parts = crossing()
    team, _ = schedule(plans, parts, w, spec="F alice.b")
    save_plan(team, str(tmp_path / "p.json"))
    assert ltlplan.verify_plan(team, w, "F alice.b").ok and ltlplan.verify_plan(str(tmp_path / "p.json"), w, "F alice.b").ok
    assert not ltlplan.verify_plan(team, w, "F bob.b").ok
    with pytest.raises(ValueError, match="team world"):
        search.plan(w, "F alice.b")


def test_the_total_time_of_a_joint_answer_counts_the_stages_before_it(monkeypatch):
    """A "some robot" mission tries the named-robot stage first; the joint search's answer keeps that time."""
    import time
    from dataclasses import replace
    from ltlplan.planner import team

    real, called = team.plan_joint, []

    def joint_reporting_no_time(*args, **kwargs):
        called.append(time.perf_counter())
        found = real(*args, **kwargs)
        return replace(found, stats=replace(found.stats, time_total_s=0.0))

    monkeypatch.setattr(team, "plan_joint", joint_reporting_no_time)
    before = time.perf_counter()
    result = ltlplan.plan(WORLD, "F alice.a & G !b", timeout=30)
    wall = time.perf_counter() - before
    assert result.status == "unsat" and len(called) == 1
    assert called[0] - before - 0.005 <= result.stats.time_total_s <= wall + 1e-9  # 5 ms: parsing before the clock
