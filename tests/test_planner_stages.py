"""The planner's stages: endings, witness sources and checkers are closed sets registered in one place; the context is frozen."""

from __future__ import annotations

import ast
import dataclasses
import inspect
from dataclasses import dataclass
from pathlib import Path

import pytest

import ltlplan
from ltlplan.planner import checkers, endings, sources, timed
from ltlplan.planner.context import Checker, RunContext, make_context
from ltlplan.planner.stats import Tally
from ltlplan.spec import parse
from ltlplan.world import World

WORLD = {
    "workspace": {"box": [[0, 10], [0, 10]]},
    "obstacles": [{"name": "wall", "box": [[4, 6], [0, 6]]}],
    "regions": {"goal": {"box": [[8, 9], [1, 2]]}, "home": {"box": [[1, 2], [1, 2]]}},
    "robot": {"model": "double_integrator", "dt": 0.5, "x0": [1.5, 1.5, 0, 0], "u_max": 1.0},
}
PLANNER = Path(ltlplan.__file__).parent / "planner"


def _subclasses(cls):
    """The subclasses of ``cls`` defined in its own module (a test's own classes do not count)."""
    out = set()
    for sub in cls.__subclasses__():
        out |= {sub} | _subclasses(sub)
    return {c for c in out if c.__module__ == cls.__module__}


def test_every_ending_is_registered_once_in_order():
    assert set(endings.ENDINGS) == _subclasses(endings.Ending)
    assert len(set(endings.ENDINGS)) == len(endings.ENDINGS)


def test_the_endings_of_a_witness_follow_the_registry():
    # a witness that ends by staying in its last visit, under each end rule
    names = lambda pairs: [type(e).__name__ for _, e in pairs]  # noqa: E731
    assert names(endings.endings((0, 1, 2), 2, free_end=False, rests=True)) == ["AtRest", "Lasso"]
    assert names(endings.endings((0, 1, 2), 2, free_end=False, rests=False)) == ["Settle", "Lasso"]
    assert names(endings.endings((0, 1, 2), 2, free_end=True)) == ["FreeEnd", "Lasso"]
    lasso = endings.endings((0, 1, 2), 1, free_end=False)
    assert names(lasso) == ["Lasso", "UnrolledLasso"] and lasso[1][0] == (0, 1, 2, 1, 2)
    assert lasso[1][1].loop_visit(lasso[1][0]) == 3
    assert endings.AtRest().keywords((0, 1)) == {"loop_visit": None, "rest": True}
    assert endings.AtRest().loop_visit((0, 1)) == 1 and endings.FreeEnd().loop_visit((0, 1)) is None


def test_a_new_ending_is_one_class_in_the_registry(monkeypatch):
    @dataclass(frozen=True)
    class Twice(endings.Ending):  # the visits twice over, a finite run
        @classmethod
        def candidates(cls, visits, loop_visit, *, free_end, rests):
            return [(tuple(visits) * 2, cls())]

    monkeypatch.setattr(endings, "ENDINGS", endings.ENDINGS + (Twice,))
    got = endings.endings((0, 1), 1, free_end=False)
    assert got[-1] == ((0, 1, 0, 1), Twice())


def test_a_new_witness_source_is_one_class_in_the_registry(monkeypatch):
    seen = []

    class Recording(sources.WitnessSource):
        def find(self, ctx, state, witness):
            seen.append(witness)
            return None

    monkeypatch.setattr(timed, "SOURCES", (Recording(),))
    world = World.from_dict({**WORLD, "obstacles": [], "regions": {"goal": {"box": [[3, 4], [1, 2]]}}})
    p = ltlplan.plan(world, "F goal", timeout=30)  # the timing search has no witness: the exact search plans
    assert seen and p.status == "sat" and p.stats.first_horizon is None and p.stats.iterations > 0
    assert [type(s).__name__ for s in sources.SOURCES] == ["BoundedWitness", "ProductWitness", "CoastingWitness",
                                                         "TouchingWitness"]
    assert set(map(type, sources.SOURCES)) == _subclasses(sources.WitnessSource)


def test_every_checker_has_its_policy():
    src = inspect.getsource(checkers.accept)
    handled = {m for m in Checker if f"Checker.{m.name}" in src}
    assert handled | {Checker.VERIFY} == set(Checker)  # VERIFY is the fall-through


def test_the_context_is_frozen_and_a_relaxation_is_a_variant():
    world = World.from_dict(WORLD)
    ctx = make_context(world, world, parse("F goal"), semantics="ltl", free_end=False, samples_only=False,
                       objective="effort", graph=None, tally=Tally())
    with pytest.raises(dataclasses.FrozenInstanceError):
        ctx.formula = parse("G goal")
    with pytest.raises(TypeError):
        ctx.letters[0] = frozenset()
    other = dataclasses.replace(ctx, checker=Checker.RESOLVE)
    assert other.relaxed and not ctx.relaxed and other.graph is ctx.graph
    assert isinstance(ctx, RunContext) and ctx.question == dict(semantics="ltl", free_end=False, samples_only=False)


def test_no_run_is_copied():
    for path in PLANNER.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] + [getattr(node, "module", None) or ""]
                assert "copy" not in names, f"{path.name} imports copy"


def test_plan_reads_as_the_algorithm_in_a_screenful():
    from ltlplan.planner import search

    fn = next(n for n in ast.parse(inspect.getsource(search)).body
              if isinstance(n, ast.FunctionDef) and n.name == "plan")
    body = fn.body[1:]  # below the docstring
    assert isinstance(fn.body[0], ast.Expr) and body[-1].end_lineno - body[0].lineno + 1 <= 25
