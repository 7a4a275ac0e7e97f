"""The formulation race: above SPARSE_MAX_N states the first timing candidate decides between the condensed and the sparse LP.

Which form wins depends on the machine's speed, so the tests fix the default's
time (by wrapping the timed solve) and let the rival's real solve meet or miss
the time limit the race gives it: a default that "took" an hour always loses,
one that "took" nothing always wins.  What must hold either way: the plan is
the same kind of answer, verified, its stats name the formulation it used, and
every LP of the run — the race's included — is counted once.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import ltlplan
from ltlplan.continuous.session import GUIDES, LpStats
from ltlplan.planner import pipeline, race
from ltlplan.verify import verify_plan
from ltlplan.spec import parse
from ltlplan.world import load_world

WORLDS = Path(__file__).resolve().parent.parent / "specs" / "worlds"


def _with_default_time(monkeypatch, seconds: float) -> list[str]:
    """Make the race believe the default form took ``seconds``; returns the forms raced, in order."""
    real = race._timed_solve
    raced: list[str] = []

    def timed(problem, session, cells, loop):
        raced.append(problem.formulation)
        took, nonzeros = real(problem, session, cells, loop)  # the rival's may be cut short: TimeLimitReached
        return (seconds if len(raced) == 1 else took), nonzeros

    monkeypatch.setattr(race, "_timed_solve", timed)
    return raced


@pytest.mark.parametrize("spec", ["F goal", "G F home & G F goal"])
@pytest.mark.parametrize("default_s, switch", [(3600.0, True), (0.0, False)])
def test_the_sparse_rival_is_kept_only_when_it_beats_the_condensed_default_by_the_factor(monkeypatch, spec, default_s, switch):
    world = load_world(WORLDS / "room3d.json")  # n = 6: condensed by default
    assert ltlplan.continuous.formulation_for(world.robot.n) == "condensed"
    raced = _with_default_time(monkeypatch, default_s)
    p = ltlplan.plan(world, spec, timeout=60)
    assert p.status == "sat" and verify_plan(p, world, parse(spec)).ok
    assert raced == ["condensed", "sparse"]
    assert p.stats.formulation == ("sparse" if switch else "condensed")
    # the race's LPs are counted once, in the session the run went on with (a rival cut short has no count)
    lp = p.stats.lp
    assert lp["lp_calls_formulation"] == (2 if switch else 1)
    # lp_calls counts the candidates' LPs; the guides (the equilibrium check of the ending) only by purpose
    assert p.stats.lp_calls == sum(v for k, v in lp.items() if k.startswith("lp_calls_") and k[9:] not in GUIDES)


def test_no_race_where_sparse_is_the_default(monkeypatch):
    world = load_world(WORLDS / "rooms.json")  # n = 4
    raced = _with_default_time(monkeypatch, 3600.0)
    p = ltlplan.plan(world, "G F r1 & G F r2", timeout=60)
    assert p.status == "sat" and p.stats.formulation == "sparse"
    assert raced == [] and "lp_calls_formulation" not in p.stats.lp


def test_no_sparse_rival_when_its_dynamics_alone_outgrow_the_condensed_matrix(monkeypatch):
    world = load_world(WORLDS / "room3d.json")
    raced = _with_default_time(monkeypatch, 3600.0)  # the rival would win, were it run
    monkeypatch.setattr(race, "dynamics_nonzeros", lambda problem, K: 10**12)
    p = ltlplan.plan(world, "F goal", timeout=60)
    assert p.status == "sat" and verify_plan(p, world, parse("F goal")).ok
    assert raced == ["condensed"] and p.stats.formulation == "condensed"
    assert p.stats.lp["lp_calls_formulation"] == 1


def test_either_form_answers_the_same_mission(monkeypatch):
    world = load_world(WORLDS / "room3d.json")
    spec = "F goal"
    got = {}
    monkeypatch.setattr(race, "RACE_SPEEDUP", float("inf"))  # the rival gets no time: the forced form stays
    for form in ("sparse", "condensed"):
        monkeypatch.setattr(pipeline, "formulation_for", lambda n, form=form: form)
        p = ltlplan.plan(world, spec, timeout=60, mode="shortest")
        assert p.stats.formulation == form
        got[form] = p
        assert p.status == "sat" and verify_plan(p, world, parse(spec)).ok
    # the shortest mode's bound is the formulation's business only through speed
    assert got["sparse"].horizon == got["condensed"].horizon


def test_no_race_without_the_timing_search(monkeypatch):
    world = load_world(WORLDS / "room3d.json")
    raced = _with_default_time(monkeypatch, 3600.0)
    monkeypatch.setattr(pipeline, "timed_stage", lambda *args, **kw: None)  # the exact search alone
    p = ltlplan.plan(world, "F goal", timeout=60)
    assert p.status == "sat" and p.stats.formulation == "condensed"
    assert raced == [] and "lp_calls_formulation" not in p.stats.lp


def test_stats_absorb_adds_solves_times_and_events():
    a, b = LpStats(), LpStats()
    a.record("check", 0.5)
    a.count("retry_cold")
    b.record("check", 0.25)
    b.record("core", 1.0)
    b.count("retry_cold")
    b.count("time_limit_reached")
    a.absorb(b)
    assert (a.calls, a.time_s) == (3, 1.75)
    assert a.by_purpose == {"check": [2, 0.75], "core": [1, 1.0]}
    assert a.events == {"retry_cold": 2, "time_limit_reached": 1}
