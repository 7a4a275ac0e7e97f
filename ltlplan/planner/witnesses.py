"""What the timing search is given: the witness's shapes, the words it may take, first durations, other witnesses.

The timing search (:mod:`~ltlplan.planner.timing`) chooses durations for the
visits of a witness of the product.  This module says which endings it tries
(:func:`shapes`), which timed words satisfy the formula (:func:`word_check`),
where it starts for a formula with ``X`` (:func:`duration_guide`), and, when
it fails, which other witnesses to try.

The product's witness is the shortest accepting lasso of the cell graph; it
knows nothing of the robot.  When the timing search cannot fly it, the planner
asks the same emptiness check (:func:`~ltlplan.discrete.graph_satisfiable`)
over a transformed graph whose runs, mapped back by ``cell_of``, are exactly
the runs of the cell graph of some kind:

* :func:`prefixed_graph`: runs that start with given visits (a moving start:
  :mod:`~ltlplan.planner.coasting`);
* :func:`avoiding_graph`: runs that never pass straight through a cell from
  one given neighbour to another (a visit a formula with ``X`` keeps to a
  sample or two, in a region the robot cannot cross that fast: it should touch
  the region and come back instead).

Each returns ``(adjacency, labels, starts, cell_of)``; staying put on a node
is a repeated letter, as on any node (the emptiness check adds the
self-loops).  :func:`short_passes` names the passes to avoid.
"""

from __future__ import annotations

import itertools

import numpy as np

from ltlplan.planner.timing import estimate, expand, shape_loop_visit
from ltlplan.spec.formula import Formula, Next
from ltlplan.spec.semantics import holds_finite, holds_lasso, holds_ltlf


def next_depth(formula: Formula) -> int:
    """How deep ``X`` is nested in ``formula`` (0: no ``X``)."""
    memo: dict[int, int] = {}

    def depth(f) -> int:
        if id(f) not in memo:
            memo[id(f)] = (1 if isinstance(f, Next) else 0) + max((depth(g) for g in f.children()), default=0)
        return memo[id(f)]

    return depth(formula)


def stutter_invariant(formula: Formula) -> bool:
    """Whether ``formula`` has no ``X``: then its truth depends only on the visits, not on their durations."""
    return next_depth(formula) == 0


def word_check(formula: Formula, labels, letters: dict[int, frozenset[str]], *, ltlf: bool, free_end: bool,
               always: bool = False):
    """None for an LTL formula without ``X`` and an end that stays; else the check that a timed candidate's word satisfies it.

    ``admissible(cells, loop)`` reads the word off ``labels`` (a cell's), with
    the fixed ``letters`` of step 0 and the forced steps, as the verifier does.
    Without ``X`` every timing of the witness's visits has the witness's word
    up to stuttering, so it satisfies the formula.  With ``X`` (many such
    formulas are stutter-invariant all the same, e.g. ``G(a & X !a -> X(!a U
    b))``, but not all: ``G(a -> X b)``) each timing's word is checked before
    its LP.  Under LTLf every timing is checked
    (:func:`~ltlplan.spec.semantics.holds_ltlf` on the finite word; a lasso is
    refused), ``X`` or not: the check costs far less than an LP, and it keeps
    the finite word's end out of the stuttering argument.  So it is with a
    free end: a finite run is read with the pessimistic semantics, which the
    witness's lasso need not satisfy (``G !d``: no finite run does; before
    this check the verifier refused such a timed plan, counted as a
    verification failure).  ``always``: the check even where stuttering
    makes it needless for the product's visits (visits from elsewhere: a
    stop appended to a witness).
    """
    if not ltlf and not free_end and not always and stutter_invariant(formula):
        return None

    def admissible(cells, loop) -> bool:
        word = [letters.get(t, labels[c]) for t, c in enumerate(cells)]
        K = len(cells) - 1
        if ltlf:
            return loop is None and holds_ltlf(formula, word)
        if loop is not None:
            return holds_lasso(formula, word[:K], loop)
        return holds_finite(formula, word) if free_end else holds_lasso(formula, word, K)

    return admissible


def shapes(visits, loop_visit, *, free_end: bool, rests: bool = True) -> list[tuple[tuple[int, ...], dict]]:
    """The (visits, ending) pairs the timing search tries in turn for a witness's visits.

    ``rests``: whether the robot has an equilibrium in the last visit
    (:func:`~ltlplan.planner.coasting.rests_in`).  Without one, the at-rest
    ending is replaced by ``dict(settle=True)``, no ending of ``retime``: the
    visits timed with a free end, then the robot's quickest stop from where
    that leaves it (:func:`~ltlplan.planner.coasting.settled_visits`).  Never
    both: the settle ending's time would come out of the lasso's and the
    exact search's.
    """
    out = []
    if loop_visit == len(visits) - 1:  # the witness ends by staying in its last cell
        ending = dict(loop_visit=None) if free_end else dict(rest=True) if rests else dict(settle=True)
        out.append((visits, ending))
    out.append((visits, dict(loop_visit=loop_visit)))
    if loop_visit is not None and loop_visit < len(visits) - 1:
        # The same infinite word with one lap unrolled: the closure x_K = x_l then lies in the second lap,
        # not in the first visits, where x0 pins the state (a lap back into a start cell entered at rest:
        # the sweep's wall gap at dt 0.1, unknown at 30 s, timed in 0.25 s this way).
        out.append((visits + visits[loop_visit:], dict(loop_visit=len(visits))))
    return out


def duration_guide(problem, formula: Formula, witness, visits, shape: dict, admissible) -> dict:
    """First durations and fixed visits for a formula with ``X`` whose word the timing search's own guess breaks.

    A formula whose ``X`` are nested at most N deep cannot tell a block of
    one letter repeated N + 1 times from a longer one (the stuttering
    principle; Kučera and Strejček, 2005), so a visit that lasts N + 1
    samples may be lengthened freely by the repairs.  The product's witness
    lasso satisfies the formula with its own block lengths; from them, each
    visit in turn is made long (``max(estimate, N + 1)``) unless that breaks
    the word, and the visits that must stay short are fixed at the
    witness's length (``G(door -> X !door)``: the door is crossed in one
    sample).  Every candidate is still word-checked.  ``{}`` (the search
    starts from :func:`~ltlplan.planner.timing.estimate`) when the
    estimate's word is admissible or the witness's blocks do not line up
    with the visits.
    """
    loop_visit, rest = shape.get("loop_visit"), bool(shape.get("rest"))
    lv = shape_loop_visit(visits, shape)

    def ok(d) -> bool:
        return admissible(*expand(visits, d, loop_visit, rest=rest))

    est = estimate(problem, visits, lv)
    if ok(est):
        return {}
    runs = [len(tuple(g)) for _, g in itertools.groupby(witness.cells[:-1])]
    if len(runs) == len(visits) + 1 and lv is not None:  # collapse merged the lap's re-entry into the loop visit
        runs[lv] += runs.pop()
    if len(runs) != len(visits) or not ok(runs):
        return {}
    long = next_depth(formula) + 1
    d = list(runs)
    for i in range(len(d)):
        trial = d[:i] + [max(est[i], long, d[i])] + d[i + 1:]
        if ok(trial):
            d = trial
    return {"durations": tuple(d), "fixed": {i: x for i, x in enumerate(d) if x < long}}


def short_passes(cells, timed, ending: dict, fixed, *, tol: float) -> set[tuple[int, int, int]]:
    """The passes ``(q, p, r)`` through the ``fixed`` visits of ``timed`` (its ``ending``), q and r apart.

    q and r touching (a shared face or corner, :func:`touching`) may be
    passed in a sample or two however wide p is: the robot cuts p's corner
    between them.
    """
    lv = shape_loop_visit(timed, ending)
    m = len(timed) - 1
    out = set()
    for i in fixed:
        nxt = timed[i + 1] if i < m else (timed[lv] if lv is not None else None)
        if i > 0 and nxt is not None and not touching(cells[timed[i - 1]], cells[nxt], tol):
            out.add((timed[i - 1], timed[i], nxt))
    return out


def prefixed_graph(adjacency, labels, visits):
    """The graph whose runs start with ``visits`` and then go on in the original graph.

    Nodes ``N .. N+m-1`` are copies of ``visits[:-1]`` (m = len(visits) - 1),
    each leading only to the next, the last to the real node ``visits[-1]``;
    the one start is node N (the real node of a single visit).
    """
    N, m = len(adjacency), len(visits) - 1
    if m == 0:  # one visit: the run starts in it
        return [tuple(a) for a in adjacency], list(labels), [int(visits[0])], np.arange(N)
    adj = [tuple(a) for a in adjacency] + [(N + i + 1,) for i in range(m - 1)] + [(int(visits[-1]),)]
    labs = list(labels) + [labels[v] for v in visits[:-1]]
    cell_of = np.concatenate([np.arange(N), np.asarray(visits[:-1], dtype=int)])
    return adj, labs, [N], cell_of


def avoiding_graph(adjacency, labels, initial, banned):
    """The graph whose runs from ``initial`` are the cell graph's runs without a move ``p → c → n`` for ``(p, c, n)`` in ``banned``.

    A move is between distinct cells; stays in between do not count (``p c c
    n`` is the same pass).  Nodes are pairs (the previous distinct cell, or
    -1 at the start; the current cell): the line graph of the cell graph plus
    the start nodes ``(-1, c)``.
    """
    index: dict[tuple[int, int], int] = {}
    cell_of: list[int] = []

    def node(p: int, c: int) -> int:
        if (p, c) not in index:
            index[(p, c)] = len(cell_of)
            cell_of.append(c)
        return index[(p, c)]

    starts = [node(-1, int(c)) for c in initial]
    for p, nbrs in enumerate(adjacency):  # every move p -> c: each node's successors (c, n) exist below
        for c in nbrs:
            node(p, int(c))
    pairs = list(index)
    adj = [tuple(node(c, int(n)) for n in adjacency[c] if (p, c, int(n)) not in banned) for p, c in pairs]
    return adj, [labels[c] for c in cell_of], starts, np.asarray(cell_of, dtype=int)


def touching(a, b, tol: float) -> bool:
    """Whether the closed convex cells a and b meet (a common face, edge or vertex), within ``tol``.

    Two convex polytopes of a decomposition meet in a face of one of them,
    whose vertices are vertices of that cell: so some vertex of one lies in
    the other (or they are the same cell).
    """
    return a is b or any(b.contains(v, tol) for v in a.vertices) or any(a.contains(v, tol) for v in b.vertices)
