"""The team planner's fast first mode: assignment for "some robot" missions, prioritized repair with the LP."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ltlplan
from benchmarks.scenarios.teams import scenario
from ltlplan.discrete.team import normals
from ltlplan.planner.team_assign import assign, positive_plain, strengthen
from ltlplan.planner.team_repair import first_bound, loop_allowed
from ltlplan.planner.team_runs import continued, settled
from ltlplan.spec import holds_lasso, parse
from ltlplan.spec.transform import nnf
from ltlplan.spec.formula import Always, And, Atom, Eventually, Next, Not, Or, Until
from ltlplan.verify import verify_team_plan
from ltlplan.verify.team import closest_approach
from ltlplan.world import World, load_world
from ltlplan.world.team import team_letter
from tests.test_verify_team import part, single, team_world

WORLD = team_world({"r0": single([1, 2]), "r1": single([8, 8])})
ATOMS = ["a", "b", "r0.a", "r1.b", "r1.a"]
TEAMS = Path(__file__).resolve().parent.parent / "specs" / "teams"


def formulas(depth: int = 3):
    """Small formulas over plain and robot atoms with every operator the NNF keeps or removes."""
    leaf = st.sampled_from(ATOMS).map(Atom)
    return st.recursive(leaf, lambda sub: st.one_of(
        sub.map(Not), sub.map(Next), sub.map(Eventually), sub.map(Always),
        st.tuples(sub, sub).map(lambda p: And(*p)), st.tuples(sub, sub).map(lambda p: Or(*p)),
        st.tuples(sub, sub).map(lambda p: Until(*p))), max_leaves=2 ** depth)


#: Each robot's letter at a sample: the regions it is in.
LETTERS = st.sampled_from([frozenset(), frozenset({"a"}), frozenset({"b"}), frozenset({"a", "b"})])


@st.composite
def team_words(draw):
    """A lasso of team letters: each robot's regions per sample, read as the team's letter."""
    n = draw(st.integers(1, 5))
    word = tuple(team_letter(WORLD, {"r0": draw(LETTERS), "r1": draw(LETTERS)}) for _ in range(n))
    return word, draw(st.integers(0, n - 1))


@settings(max_examples=300, deadline=None)
@given(formulas(), team_words())
def test_the_strengthened_mission_implies_the_original_on_every_team_word(f, lasso):
    strong = strengthen(f, WORLD)
    if strong is None:
        return
    word, loop = lasso
    if holds_lasso(strong, word, loop):
        assert holds_lasso(f, word, loop), (str(f), str(strong))


@settings(max_examples=300, deadline=None)
@given(formulas(), team_words())
def test_negated_plain_atoms_only_is_an_equivalence(f, lasso):
    """Without a positive plain atom nothing is chosen: ``!r`` is ``⋀_i !i.r`` and ``G`` spreads over ``&``."""
    word, loop = lasso
    for g in (f, Not(f), Always(Not(f))):
        strong = strengthen(g, WORLD)
        if strong is not None and not positive_plain(nnf(g), WORLD.regions):
            assert holds_lasso(strong, word, loop) == holds_lasso(g, word, loop), (str(g), str(strong))


def test_strengthen_names_one_robot_per_conjunct_and_spreads_negations():
    f = strengthen(parse("G F a & G F b & G !b & F G r1.a"), WORLD)
    assert str(f) == str(parse("G F r0.a & G F r1.b & G !r0.b & G !r1.b & F G r1.a"))
    assert strengthen(parse("F r0.a & G r1.b"), WORLD) is None  # nothing to strengthen
    counted = team_world({"r0": single([1, 2]), "r1": single([8, 8])},
                         team_atoms={"both": {"region": "b", "at_least": 2}})
    assert strengthen(parse("G F a & F both"), counted) is None  # a count has no robot


def test_the_assignment_is_balanced_and_nearest_first():
    world = team_world({"r0": single([1, 1]), "r1": single([9, 9])},
                       regions={f"s{k}": {"box": [[k, k + 0.5], [k, k + 0.5]]} for k in range(4)})
    chosen = assign({k: frozenset({f"s{k}"}) for k in range(4)}, world)
    assert sorted(chosen.values()) == ["r0", "r0", "r1", "r1"]  # ⌈4/2⌉ each
    assert chosen[0] == "r0" and chosen[3] == "r1"


def test_settled_cuts_a_rest_loop_and_keeps_the_run():
    w = team_world({"r0": single([1, 2])})
    p = part(w, "r0", [[1, 2], [2, 2], [3, 2], [3, 2], [3, 2], [3, 2]], loop=4)
    s = settled(p)
    assert (s.horizon, s.loop) == (3, 2)
    X, _ = continued(s, w.robots["r0"], 7)
    Y, _ = continued(p, w.robots["r0"], 7)
    assert np.array_equal(X, Y)
    moving = part(w, "r0", [[1, 2], [2, 2], [3, 2], [2, 2]], loop=1)
    assert settled(moving) is moving


def test_loops_allowed_by_pinned_runs():
    w = team_world({"r0": single([1, 2])})
    rest = part(w, "r0", [[1, 2], [2, 2], [2, 2]], loop=1)  # at rest from sample 1: period 1
    lasso = part(w, "r0", [[1, 2], [2, 2], [3, 2], [2, 2]], loop=1)  # period 2 from sample 1
    assert [l for l in range(6) if loop_allowed({"a": rest}, 6, l)] == [1, 2, 3, 4, 5]
    assert [l for l in range(6) if loop_allowed({"a": rest, "b": lasso}, 6, l)] == [2, 4]
    assert first_bound({"b": lasso}, 1) == 3


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=6, max_size=6), st.lists(st.floats(-3, 3), min_size=6, max_size=6),
       st.integers(0, 7), st.floats(0.1, 2.0))
def test_the_rows_of_a_side_keep_the_exact_closest_approach(p, q, k, d):
    """``n_σᵀ (q_m − p_m) ≥ d`` at the three control points keeps the real pieces d apart (convex hull)."""
    n = normals(2)[k]
    P, Q = np.reshape(p, (3, 2)), np.reshape(q, (3, 2))
    short = max(0.0, float(np.max(d - (Q - P) @ n)))
    Q = Q + (short + 1e-9) * n  # the least shift along n that meets the rows
    assert np.all((Q - P) @ n >= d)
    assert closest_approach(Q, P)[0] >= d - 1e-9


# -- scenarios through ltlplan.plan ------------------------------------------------------------------


@pytest.mark.parametrize("n", [2, 4])
def test_robots_swap_rooms_through_one_door_by_the_repair(n):
    """Four robots in one door: the repair steers the sides (SAT enumerating them found none in 30 s)."""
    sc = scenario("swap", n, 0.5)
    world = World.from_dict(sc.world)
    result = ltlplan.plan(world, sc.formula, timeout=60)
    assert result.status == "sat", result.stats
    assert result.stats.team_stage == "repair"
    assert verify_team_plan(result, world, sc.formula).ok


def test_coverage_is_planned_by_an_assignment():
    sc = scenario("coverage", 4, 0.5)
    world = World.from_dict(sc.world)
    result = ltlplan.plan(world, sc.formula, timeout=60)
    assert result.status == "sat", result.stats
    assert result.stats.team_stage.startswith("assignment+")
    assert verify_team_plan(result, world, sc.formula).ok


def test_a_wrong_assignment_gives_no_unsat():
    """The nearest robot may not visit a (``G !r0.a``): the stronger mission is unsat, the mission is not."""
    world = team_world({"r0": single([1, 2]), "r1": single([8, 8])},
                       regions={"a": {"box": [[3, 4], [0, 10]]}, "b": {"box": [[7, 10], [0, 10]]}})
    assert str(strengthen(parse("G F a & G !r0.a"), world)) == str(parse("G F r0.a & G !r0.a"))
    result = ltlplan.plan(world, "G F a & G !r0.a", timeout=60)
    assert result.status == "sat", result.stats
    assert verify_team_plan(result, world, "G F a & G !r0.a").ok
    assert result.stats.team_stage == "joint"


def test_a_robot_that_must_yield_in_the_pocket_is_still_planned():
    world = load_world(TEAMS / "pocket.json")
    spec = (TEAMS / "swap_pocket.ltl").read_text()
    result = ltlplan.plan(world, spec, timeout=60)
    assert result.status == "sat", result.stats
    assert verify_team_plan(result, world, spec).ok
