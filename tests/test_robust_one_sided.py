"""One-sided label margins: an X-free formula that reads an atom with one polarity only is monotone in it.

The argument (docs/design.md, "One-sided labels") checked against the oracle
semantics on random X-free formulas and lassos; a robust plan that the old
two-sided margin could not give, with no simulated violation; and a
negative-polarity atom that keeps its margin.
"""

from __future__ import annotations

from unittest import mock

import json

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan import plan
from ltlplan.abstraction import abstract
from ltlplan.continuous import robust
from ltlplan.cli.main import main
from ltlplan.continuous.problem import LABEL_ROW, ContinuousProblem
from ltlplan.planner.simulate import simulate
from ltlplan.plans import save_plan
from ltlplan.spec import holds_finite, holds_lasso, parse
from ltlplan.spec.semantics import holds_ltlf
from ltlplan.spec.transform import polarities
from ltlplan.verify import verify_plan
from ltlplan.world import World
from tests.support.formulas import UNARY, formulas, lassos

NAMES = ("a", "b", "c")
#: Per-state disturbance bounds of the double integrator (position, velocity): the tube's half-width is ~0.067 m.
DIST = {"box": [[-0.005, 0.005]] * 2 + [[-0.02, 0.02]] * 2}


def _dominating(letter: frozenset, signs: dict, draw) -> frozenset:
    """A letter at least as good as ``letter`` for a formula with these polarities: more of the atoms only wanted
    to hold, fewer of those only wanted not to, the others the same."""
    out = set(letter)
    for name in NAMES:
        if signs.get(name) == frozenset({True}) and draw(st.booleans()):
            out.add(name)
        elif signs.get(name) == frozenset({False}) and draw(st.booleans()):
            out.discard(name)
    return frozenset(out)


def _disturbed(word, loop: int | None, signs: dict, draw) -> tuple[tuple[frozenset, ...], int | None]:
    """A disturbed run's trace of the nominal ``word``: each sample's letter dominated, and between samples t and
    t+1 (the loop's step back included) letters inserted that dominate w_t up to a split point and w_{t+1} after it."""
    out: list[frozenset] = []
    start = None
    for t, letter in enumerate(word):
        if t == loop:
            start = len(out)
        out.append(_dominating(letter, signs, draw))
        nxt = t + 1 if t + 1 < len(word) else loop
        if nxt is None:
            break
        inserted = draw(st.integers(0, 3))
        split = draw(st.integers(0, inserted))
        out += [_dominating(letter if i < split else word[nxt], signs, draw) for i in range(inserted)]
    return tuple(out), start


@settings(max_examples=300, deadline=None)
@given(formulas(NAMES, unary=tuple(u for u in UNARY if u.__name__ != "Next")), lassos(NAMES), st.data())
def test_a_dominating_trace_with_inserted_letters_satisfies_an_x_free_formula(f, lasso, data):
    signs = polarities(f)
    word, loop = lasso
    moved, start = _disturbed(word, loop, signs, data.draw)
    if holds_lasso(f, word, loop):
        assert holds_lasso(f, moved, start)
    finite, _ = _disturbed(word, None, signs, data.draw)
    if holds_ltlf(f, word):
        assert holds_ltlf(f, finite)
    if holds_finite(f, word):  # the free end's pessimistic semantics
        assert holds_finite(f, finite)


def test_with_x_an_inserted_letter_breaks_the_alignment():
    f = parse("a & X b")  # both atoms only positive, yet a letter between the samples shifts what X reads
    word = (frozenset({"a"}), frozenset({"b"}))
    assert holds_lasso(f, word, 1)
    assert not holds_lasso(f, (word[0], frozenset({"a"}), word[1]), 2)
    assert robust.label_exemptions(f, _corridor({}).robot) == (frozenset(), frozenset())


def _corridor(regions: dict, y0: float = 1.5, low: float = 1.25, high: float = 1.75) -> World:
    """A corridor x in [3, 7], y in [low, high] between two rooms; the disturbed double integrator at (1, y0)."""
    robot = {"model": "double_integrator", "dt": 0.5, "x0": [1, y0, 0, 0], "u_max": 1.0, "disturbance": DIST}
    return World.from_dict({
        "workspace": {"box": [[0, 10], [0, 3]]},
        "obstacles": [{"name": "below", "box": [[3, 7], [0, low]]}, {"name": "above", "box": [[3, 7], [high, 3]]}],
        "regions": regions, "robot": robot}, source="corridor.json")


#: The goal: the right room's upper part and a strip along the corridor's middle, thinner than the tube.
STRIP_GOAL = {"goal": {"polygon": [[3, 1.5], [9.5, 1.5], [9.5, 2.9], [7, 2.9], [7, 1.6], [3, 1.6]]}}


def test_a_goal_only_wanted_needs_no_outside_margin_so_a_plan_along_its_thin_arm_is_robust(tmp_path, capsys):
    world = _corridor(STRIP_GOAL)
    with mock.patch.object(robust, "label_exemptions", return_value=(frozenset(), frozenset())):
        old = plan(world, "F goal", timeout=60)  # both sides guarded: the tube along the strip meets the goal
    assert old.status.value == "unknown" and old.stats.stopped_in == "robust_verification"
    found = plan(world, "F goal", timeout=60)
    assert found.found and verify_plan(found, world, "F goal").ok
    both = 0
    for mode in ("uniform", "vertex", "worst"):
        assert simulate(found, world, runs=200, mode=mode, seed=0, formula="F goal").count == 0
        assert simulate(found, world, runs=200, mode=mode, seed=0).count == 0  # the plan's own spec by default
        both += simulate(found, world, runs=200, mode=mode, seed=0, atoms={"goal"}).count
    assert both > 0  # disturbed runs do enter the strip where the nominal's word has no goal: harmless for F goal
    save_plan(found, str(tmp_path / "p.json"))
    (tmp_path / "w.json").write_text(json.dumps(world.to_dict()))
    args = ["simulate", str(tmp_path / "p.json"), "--world", str(tmp_path / "w.json"), "--runs", "200", "--seed", "0",
            "--disturbance", "vertex"]
    capsys.readouterr()
    assert main(args) == 0 and "labels compared: of the plan's spec, F goal" in capsys.readouterr().out
    assert main([*args, "--all-regions"]) == 1 and "every region's, on both sides" in capsys.readouterr().out


def _label_rows(world: World, spec: str) -> int:
    """How many rows of the tightened world's cells keep the tube's label margin for ``spec``."""
    f = parse(spec)
    tight = robust.tighten(world, None, formula=f)
    graph = abstract(tight.world)
    problem = ContinuousProblem.build(tight.world.robot, graph, atoms=set(polarities(f)), labels=tight.labels)
    return int(sum(np.count_nonzero(r == LABEL_ROW) for r in problem.real))


def test_an_atom_only_wanted_not_to_hold_keeps_its_margin_outside_its_region():
    world = _corridor({"home": {"box": [[8, 9.5], [1.45, 1.85]]}, "hazard": {"box": [[4, 6], [1.62, 2.0]]}},
                      y0=1.65, low=1.0, high=2.0)
    spec = "F home & G !hazard"
    labels = robust.tighten(world, None, formula=parse(spec)).labels
    assert labels.no_outside == {"home"} and labels.no_inside == {"hazard"}
    assert _label_rows(world, "F home") == 0  # home's faces keep nothing: the only region read, only wanted
    assert _label_rows(world, spec) > 0  # hazard's faces keep the margin on their outside
    found = plan(world, spec, timeout=60)
    assert found.found and verify_plan(found, world, spec).ok
    for mode in ("vertex", "worst"):  # both sides of the hazard compared: no disturbed run enters it
        assert simulate(found, world, runs=200, mode=mode, seed=0, atoms={"hazard"}).count == 0
