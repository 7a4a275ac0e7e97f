"""What one run plans (:class:`RunContext`, frozen) and how far it has got (:class:`RunState`, the one mutable part).

A run of the planner is a sequence of stages over one context: the world the
reference point plans in and the world its plans are verified in, the
formula and its semantics, the cell graph with the start's cells and the
steps the dynamics force, and the *checker*: what a feasible candidate of
the exact search means (:class:`Checker`).  A relaxation is a variant of the
context (a complete graph, a finer robot, another checker), made with
:func:`dataclasses.replace`; nothing of a run is copied.

The run state holds what changes as the run goes: the counts
(:class:`~ltlplan.planner.stats.Tally`), the time :class:`~ltlplan.planner.budget.Budget`,
the LP problem and :class:`~ltlplan.continuous.LpSession` the run solves
(the formulation race may swap them for an equal LP in the other
formulation: the speed, never a verdict), the progress callback, and the
LP pair of the plan found (its objective is re-solved on it).
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Callable, Mapping

from ltlplan.abstraction import abstract
from ltlplan.continuous.problem import LabelMargin
from ltlplan.discrete.ltlf import warn_meaningless
from ltlplan.planner.budget import Budget
from ltlplan.plans import FREE, STAY
from ltlplan.planner.start import forced_cells, initial_cells
from ltlplan.planner.stats import Tally
from ltlplan.planner.words import word_check
from ltlplan.spec.formula import Formula
from ltlplan.world.fingerprint import fingerprint


class Checker(enum.Enum):
    """What a feasible candidate of the exact search is.

    * ``VERIFY``: a plan, once its trajectory passes exact verification (the
      abstraction's own search);
    * ``RESOLVE``: a candidate of the plain relaxation, whose proof LPs keep
      only the strictness τ: solved again with the run's margin, then a tenth
      of it, and verified (:mod:`ltlplan.planner.relaxed`);
    * ``PROOF_ONLY``: a run of the refined relaxation, which proves but has no
      plan to offer: a feasible candidate ends it without an answer.
    """

    VERIFY = "verify"
    RESOLVE = "resolve"
    PROOF_ONLY = "proof_only"


@dataclass(frozen=True)
class RunContext:
    """One run's question and abstraction, frozen.

    ``world``: where the reference point plans (a configuration space for a
    robot with a footprint); ``truth``: the world its plans are verified in.
    ``initial`` and ``start_letter``: step 0's cells and fixed letter;
    ``forced`` and ``letters``: the cells of the steps the dynamics force (a
    lagged system's first moves) and the fixed letters of the steps whose
    position no cell's labels match (step 0 on a corner, say).
    ``adjacency``: the graph the search moves on (the cell graph's, or the
    complete graph of a relaxation).  ``label_margin``: a robust plan's tube, what
    the samples and pieces keep from the faces where labels change
    (:class:`~ltlplan.continuous.problem.LabelMargin`; None without a tube).
    """

    world: Any
    truth: Any
    formula: Formula
    semantics: str
    free_end: bool
    samples_only: bool
    objective: str
    graph: Any
    adjacency: tuple
    initial: tuple[int, ...]
    start_letter: frozenset[str] | None
    forced: Mapping[int, tuple[int, ...]]
    letters: Mapping[int, frozenset[str]]
    world_fingerprint: str
    label_margin: LabelMargin | None = None
    checker: Checker = Checker.VERIFY

    @property
    def robot(self):
        return self.world.robot

    @property
    def ltlf(self) -> bool:
        return self.semantics == "ltlf"

    @property
    def end(self) -> str:
        return FREE if self.free_end else STAY

    @property
    def spec_text(self) -> str:
        return str(self.formula)

    @property
    def cells(self):
        return self.graph.cells

    @property
    def labels(self):
        return self.graph.labels

    @property
    def relaxed(self) -> bool:
        """Whether this is a relaxation's run (its limits are the unsat check's)."""
        return self.checker is not Checker.VERIFY

    @property
    def question(self) -> dict:
        """The verifier's question: every plan is verified under the run's own semantics and end."""
        return dict(semantics=self.semantics, free_end=self.free_end, samples_only=self.samples_only)

    def word_check(self, *, free_end: bool | None = None, always: bool = False):
        """The timing search's word check (:func:`~ltlplan.planner.words.word_check`), or None."""
        return word_check(self.formula, self.labels, self.letters, ltlf=self.ltlf,
                          free_end=self.free_end if free_end is None else free_end, always=always)

    def with_robot(self, robot) -> "RunContext":
        """The context of ``robot`` in this world: its forced steps and their letters recomputed."""
        world = dataclasses.replace(self.world, robot=robot)
        forced, letters = _forced(world, self.graph, robot, self.start_letter)
        return dataclasses.replace(self, world=world, forced=forced, letters=letters)


def _forced(world, graph, robot, start_letter):
    forced, letters = forced_cells(world, graph, robot)
    if start_letter is not None:
        letters[0] = start_letter
    return (MappingProxyType({t: tuple(c) for t, c in forced.items()}), MappingProxyType(dict(letters)))


def make_context(world, truth, formula: Formula, *, semantics: str, free_end: bool, samples_only: bool,
                 objective: str, graph, tally: Tally, label_margin: LabelMargin | None = None) -> RunContext:
    """The context of one run in ``world`` verified in ``truth`` (``graph``: its abstraction, or None to build it).

    An LTLf mission ends at K: nothing is said about what comes after, so
    its end is free.  The abstraction's time is counted in ``tally``.
    """
    if semantics == "ltlf":
        warn_meaningless(formula)
        free_end = True
    if graph is None:
        t = tally.elapsed()
        graph = abstract(world)
        tally.time_abstraction_s = tally.elapsed() - t
    initial, start_letter = initial_cells(world, graph, exact=semantics == "ltlf")
    forced, letters = _forced(world, graph, world.robot, start_letter)
    tally.cells, tally.edges = len(graph.cells), len(graph.edges)
    tally.end = FREE if free_end else STAY
    return RunContext(world=world, truth=truth, formula=formula, semantics=semantics, free_end=free_end,
                      samples_only=samples_only, objective=objective, graph=graph, adjacency=tuple(graph.adjacency),
                      initial=tuple(initial), start_letter=start_letter, forced=forced, letters=letters,
                      world_fingerprint=fingerprint(truth), label_margin=label_margin)


class RunState:
    """The mutable part of one run: counts, budget, the LP it solves, progress (module docstring).

    A relaxation runs in a :meth:`variant`: the same counts and progress, its
    own LP, budget and re-solve pairs.
    """

    def __init__(self, tally: Tally, budget: Budget, *, progress: Callable[[dict], None] | None = None) -> None:
        self.tally, self.budget, self.progress = tally, budget, progress
        self.problem = self.session = None
        # The plain relaxation's plans: each (problem, session) a candidate is solved again with (planner/relaxed.py).
        self.plans: tuple = ()
        # The LP pair of the plan found when it is not the run's own (its objective keeps that margin).
        self.plan_problem = self.plan_session = None

    @property
    def deadline(self) -> float:
        return self.budget.deadline

    def use(self, problem, session) -> None:
        """Solve ``problem`` with ``session`` from now on."""
        self.problem, self.session = problem, session
        self.tally.formulation = problem.formulation

    def variant(self, *, problem, session, budget: Budget | None = None, plans: tuple = ()) -> "RunState":
        """A state for a relaxation of this run: its own LP, budget and plans, the same counts and progress."""
        other = RunState(self.tally, self.budget if budget is None else budget, progress=self.progress)
        other.problem, other.session, other.plans = problem, session, plans
        return other

    def report(self, bound: int, relaxed: bool) -> None:
        """Call the progress callback at a new bound."""
        if self.progress is not None:
            self.progress({"bound": bound, "elapsed_s": self.tally.elapsed(), "unsat_check": relaxed,
                           **self.tally.freeze().as_dict()})
