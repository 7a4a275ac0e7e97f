"""The brute-force reference for DIS-PLAN's encoders: random transition systems, every path, the semantic oracle.

:func:`systems` draws small labelled graphs; :func:`accepted` enumerates every
candidate of a bound (paths, and lassos over them) that the semantics
(:func:`ltlplan.spec.holds_finite`, :func:`ltlplan.spec.holds_lasso`) accepts;
:func:`check_model` checks that an encoder's model is such a candidate.
"""

from __future__ import annotations

import itertools

from hypothesis import settings
from hypothesis import strategies as st

from ltlplan.discrete import Candidate
from ltlplan.spec import holds_finite, holds_lasso


MAX_BOUND = 5


def examples(scale: float):
    """Hypothesis settings with ``scale`` times the active profile's example count (so "thorough" scales too)."""
    return settings(max_examples=max(5, int(settings.default.max_examples * scale)))


@st.composite
def systems(draw, min_nodes: int = 3, max_nodes: int = 6):
    """(adjacency, labels, initial): a random undirected graph with random labels over a, b, c."""
    n = draw(st.integers(min_nodes, max_nodes))
    pairs = list(itertools.combinations(range(n), 2))
    keep = draw(st.lists(st.booleans(), min_size=len(pairs), max_size=len(pairs)))
    adjacency = [set() for _ in range(n)]
    for (i, j), k in zip(pairs, keep):
        if k:
            adjacency[i].add(j)
            adjacency[j].add(i)
    labels = draw(st.lists(st.frozensets(st.sampled_from("abc")), min_size=n, max_size=n))
    initial = draw(st.sets(st.integers(0, n - 1), min_size=1, max_size=2))
    return [tuple(sorted(s)) for s in adjacency], labels, initial


def paths(adjacency, initial, bound):
    """Every path c_0..c_bound: starts in initial, moves along an edge or stays put."""
    frontier = [(i,) for i in sorted(initial)]
    for _ in range(bound):
        frontier = [p + (j,) for p in frontier for j in sorted(set(adjacency[p[-1]]) | {p[-1]})]
    return frontier


def accepted(formula, adjacency, labels, initial, bound, witnesses="both"):
    """All candidates of this bound accepted by the oracle, as a set of (cells, loop)."""
    out = set()
    for p in paths(adjacency, initial, bound):
        word = [labels[i] for i in p]
        if witnesses != "lasso" and holds_finite(formula, word):
            out.add((p, None))
        if witnesses != "loopfree":
            for loop in range(bound):
                if p[bound] == p[loop] and holds_lasso(formula, word[:bound], loop):
                    out.add((p, loop))
    return out


def is_path(cand: Candidate, adjacency, initial) -> bool:
    cells = cand.cells
    ok = cells[0] in initial and all(
        y == x or y in adjacency[x] for x, y in zip(cells, cells[1:])
    )
    if cand.loop is not None:
        ok = ok and 0 <= cand.loop < cand.bound and cells[cand.bound] == cells[cand.loop]
    return ok


def judged(formula, cand: Candidate, labels) -> bool:
    word = [labels[i] for i in cand.cells]
    if cand.loop is None:
        return holds_finite(formula, word)
    return holds_lasso(formula, word[: cand.bound], cand.loop)


def check_model(formula, system, cand, bound, witnesses):
    adjacency, labels, initial = system
    assert cand.bound == bound
    assert is_path(cand, adjacency, initial)
    if witnesses == "lasso":
        assert cand.loop is not None
    if witnesses == "loopfree":
        assert cand.loop is None
    assert judged(formula, cand, labels)
