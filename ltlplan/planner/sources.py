"""Where the timing search's witnesses come from: the emptiness check over the cell graph and graphs made from it.

The emptiness check (:func:`~ltlplan.discrete.graph_satisfiable`, or
:func:`~ltlplan.discrete.ltlf.graph_satisfiable_ltlf` under LTLf) returns the
shortest accepting lasso of a graph, or None.  Over the cell graph it is the
run's first stage (:func:`witness`); over the proof graph of
:mod:`~ltlplan.planner.emptiness` its None proves that no plan exists
(:func:`graph_proof`).  The timing search flies witnesses from the
:data:`SOURCES`, in order, until one verifies:

* :class:`BoundedWitness`: when the product's witness passes cells wholly
  beyond a position bound, a witness without them;
* :class:`ProductWitness`: the cell graph's own witness;
* :class:`CoastingWitness`: a witness that starts with the cells the robot's
  quickest stop passes (a moving start), with the stop's durations;
* :class:`TouchingWitness`: a witness whose visits a formula with ``X``
  keeps short are touched, not crossed.

A new kind of witness is one more :class:`WitnessSource` in that tuple.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ltlplan.discrete import graph_satisfiable
from ltlplan.discrete.ltlf import graph_satisfiable_ltlf
from ltlplan.errors import SizeLimitReached, TimeLimitReached
from ltlplan.planner.budget import clock
from ltlplan.planner.coasting import stopping_visits
from ltlplan.planner.context import RunContext, RunState
from ltlplan.planner.emptiness import proof_graph
from ltlplan.planner.endings import endings
from ltlplan.planner.timing import collapse
from ltlplan.verify import geometry_tolerance
from ltlplan.planner.witnesses import avoiding_graph, beyond_bounds, prefixed_graph, short_passes
from ltlplan.planner.words import duration_guide
from ltlplan.spec import atoms
from ltlplan.spec.formula import Formula

#: How many times the product is searched again for a witness that touches, not crosses, its short visits.
TOUCH_ROUNDS = 8


def witness_in(ctx: RunContext, deadline: float, adjacency, labels, starts, cell_of=None):
    """The emptiness check's witness over this graph, or None: LTL or LTLf, with step 0's fixed letter.

    Over a transformed graph (:mod:`~ltlplan.planner.witnesses`) ``cell_of``
    maps its nodes back to cells.
    """
    if ctx.ltlf:
        found = graph_satisfiable_ltlf(adjacency, labels, starts, ctx.formula, deadline=deadline)
    else:
        found = graph_satisfiable(adjacency, labels, starts, ctx.formula, deadline=deadline,
                                  **({} if ctx.start_letter is None else {"start_letter": ctx.start_letter}))
    if found is None or cell_of is None:
        return found
    return dataclasses.replace(found, cells=tuple(int(cell_of[u]) for u in found.cells))


def witness(ctx: RunContext, state: RunState):
    """The exact emptiness check of the cell graph: a lasso whose word satisfies φ, or None (see :func:`graph_proof`)."""
    with clock(state.tally, "time_automaton_s"):
        return witness_in(ctx, state.deadline, ctx.adjacency, ctx.labels, ctx.initial)


def proof_witness(ctx: RunContext, deadline: float):
    """The emptiness check's witness over the proof graph of ``ctx``'s formula, or None."""
    adjacency, labels, starts, _ = proof_graph(ctx.world, ctx.graph, atoms(ctx.formula), samples_only=ctx.samples_only,
                                               initial=ctx.initial, fixed=ctx.letters)
    return witness_in(ctx, deadline, adjacency, labels, starts)


def graph_proof(ctx: RunContext, state: RunState) -> bool:
    """Whether no run of :func:`~ltlplan.planner.emptiness.proof_graph` satisfies φ: a proof that no plan exists.

    The cell graph's emptiness alone proves it for the cell graph's runs only
    (a fast robot, a corner crossing, ``samples_only``); every run of the
    cell graph is one of the proof graph, which has one for every plan too.
    A product too large to build (:class:`~ltlplan.errors.SizeLimitReached`)
    proves nothing.
    """
    with clock(state.tally, "time_automaton_s"):
        try:
            return proof_witness(ctx, state.deadline) is None
        except SizeLimitReached:
            return False


def admits(ctx: RunContext, formula: Formula, deadline: float) -> bool | None:
    """Whether some run of the proof graph satisfies ``formula`` (:func:`graph_proof`'s check); None if not decided in time."""
    try:
        return proof_witness(dataclasses.replace(ctx, formula=formula), deadline) is not None
    except (TimeLimitReached, SizeLimitReached):
        return None


@dataclass(frozen=True)
class Candidate:
    """A witness for the timing search; ``momentum``: the durations of its first visits, fixed by a moving start."""

    witness: object
    momentum: tuple[int, ...] = ()


class WitnessSource:
    """A kind of witness the timing search flies: :meth:`find` it from the product's witness, or None."""

    def find(self, ctx: RunContext, state: RunState, witness) -> Candidate | None:
        raise NotImplementedError


class ProductWitness(WitnessSource):
    """The product's witness itself."""

    def find(self, ctx, state, witness):
        return Candidate(witness)


class BoundedWitness(WitnessSource):
    """A witness over the cells that can hold a sample within the robot's position bounds, where the product's cannot.

    A position state bound holds at the samples (docs/world-format.md) and the
    cell graph does not know it, so the product's witness may pass a cell that
    lies wholly beyond a bound (a route around an obstacle on the bound's far
    side), whose timing then fails on the bound's rows.  This graph drops such
    cells (:func:`~ltlplan.planner.witnesses.beyond_bounds`); each of its runs is one of the cell graph's, so
    it only guides.  None without such a cell on the product's witness, or
    without a run that avoids them.
    """

    def find(self, ctx, state, witness):
        beyond = beyond_bounds(ctx.cells, ctx.robot, tol=geometry_tolerance(ctx.world))
        if not beyond.intersection(witness.cells):
            return None
        adjacency, starts = within_bounds(ctx, beyond)
        with clock(state.tally, "time_automaton_s"):
            try:
                found = witness_in(ctx, state.deadline, adjacency, ctx.labels, starts) if starts else None
            except SizeLimitReached:  # a witness of the other kind is an option, not a verdict
                return None
        return None if found is None else Candidate(found)


def within_bounds(ctx: RunContext, beyond=None) -> tuple[list[tuple[int, ...]], list[int]]:
    """The cell graph's adjacency and start cells without the cells ``beyond`` the position bounds (default: all such)."""
    if beyond is None:
        beyond = beyond_bounds(ctx.cells, ctx.robot, tol=geometry_tolerance(ctx.world))
    if not beyond:
        return list(ctx.adjacency), list(ctx.initial)
    adjacency = [() if c in beyond else tuple(n for n in nbrs if n not in beyond) for c, nbrs in enumerate(ctx.adjacency)]
    return adjacency, [c for c in ctx.initial if c not in beyond]


class CoastingWitness(WitnessSource):
    """A witness that starts with the cells the robot's quickest stop passes, and the stop's durations of them.

    None when the start is at rest, the stop is uninformative, no run with
    that start satisfies φ, or the witness found is the product's again
    without durations to fix (:mod:`~ltlplan.planner.coasting`).
    """

    def find(self, ctx, state, witness):
        with clock(state.tally, "time_automaton_s"):
            try:
                stop = stopping_visits(ctx.graph, state.session, ctx.initial, tol=geometry_tolerance(ctx.world),
                                       deadline=state.deadline)
                if stop is None:
                    return None
                visits, counts = stop
                adjacency, _ = within_bounds(ctx)  # the stop's samples keep the bounds; the rest should too
                found = witness_in(ctx, state.deadline, *prefixed_graph(adjacency, ctx.labels, visits))
            except SizeLimitReached:  # a witness of the other kind is an option, not a verdict
                return None
        if found is None:
            return None
        # The stop's durations of the visits before its last are the momentum's: the repairs, which only
        # add time, must not lengthen them (a moving robot cannot linger).  Unknown across a bridge.
        lead = collapse(found.cells)[0][:len(visits) - 1]
        momentum = counts[:-1] if min(counts[:-1], default=0) >= 1 and lead == visits[:-1] else ()
        if not momentum and collapse(found.cells, found.loop) == collapse(witness.cells, witness.loop):
            return None  # nothing new to time
        return Candidate(found, momentum)


class TouchingWitness(WitnessSource):
    """A witness whose visits kept short by a formula with ``X`` are touched, not crossed; or None.

    The duration guide fixes such a visit at the witness's own length (one
    sample for ``G(p -> X !p)``); crossing a region wider than the robot
    moves in that time is impossible, but touching it (``q p q``) is not.  So
    every pass ``q p r`` through a fixed visit whose neighbours q and r do
    not touch (:func:`~ltlplan.planner.witnesses.short_passes`) is banned and
    the product searched again (:func:`~ltlplan.planner.witnesses.avoiding_graph`),
    until a witness has no such pass (at most :data:`TOUCH_ROUNDS` searches,
    milliseconds each).  None for a formula the timing search does not
    word-check, a witness without such a pass, or when no run avoids the
    passes.
    """

    def find(self, ctx, state, witness):
        admissible = ctx.word_check()
        if admissible is None:
            return None
        banned: set[tuple[int, int, int]] = set()
        tol = geometry_tolerance(ctx.world)
        with clock(state.tally, "time_automaton_s"):
            try:
                for _ in range(TOUCH_ROUNDS):
                    timed, ending = endings(*collapse(witness.cells, witness.loop), free_end=ctx.free_end)[0]
                    guide = duration_guide(state.problem, ctx.formula, witness, timed, ending, admissible)
                    passes = short_passes(ctx.cells, timed, ending, guide.get("fixed", {}), tol=tol)
                    if not passes:
                        return Candidate(witness) if banned else None
                    banned |= passes
                    witness = witness_in(ctx, state.deadline,
                                         *avoiding_graph(ctx.adjacency, ctx.labels, ctx.initial, banned))
                    if witness is None:
                        return None
            except SizeLimitReached:  # a witness of the other kind is an option, not a verdict
                return None
        return None


#: The witness sources, in the order the timing search tries them.
SOURCES: tuple[WitnessSource, ...] = (BoundedWitness(), ProductWitness(), CoastingWitness(), TouchingWitness())
