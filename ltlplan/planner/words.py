"""Which timed words satisfy the formula, and the first durations of the timing search for a formula with ``X``.

Without ``X`` a formula cannot tell a visit's durations apart (the stuttering
principle), so every timing of a witness's visits satisfies it; with ``X``,
under LTLf, or with a free end each timing's word is checked
(:func:`word_check`), and :func:`duration_guide` starts the search from the
witness's own block lengths where the search's own guess breaks the word.
"""

from __future__ import annotations

import itertools

from ltlplan.planner.timing import estimate, expand
from ltlplan.spec.formula import Formula
from ltlplan.spec.semantics import holds_finite, holds_lasso, holds_ltlf
from ltlplan.spec.transform import next_depth, stutter_invariant  # re-exported: the planner imports them here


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


def duration_guide(problem, formula: Formula, witness, visits, ending, admissible) -> dict:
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
    loop_visit, rest = ending.keywords(visits)["loop_visit"], ending.rest
    lv = ending.loop_visit(visits)

    def ok(d) -> bool:
        return admissible(*expand(visits, d, loop_visit, rest=rest))

    est = estimate(problem, visits, lv, rest=rest)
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
