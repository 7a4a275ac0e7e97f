"""The semantic oracle: hand-computed cases, an independent unrolling evaluator, identities, soundness."""

from __future__ import annotations

from functools import lru_cache

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.spec import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Equiv,
    Eventually,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
    holds_finite,
    holds_lasso,
    is_nnf,
    nnf,
)
from tests.support.formulas import formulas, lassos, words

a, b, c = Atom("a"), Atom("b"), Atom("c")
A, B, AB, N = frozenset("a"), frozenset("b"), frozenset("ab"), frozenset()


# ---------------------------------------------------------------------------
# An independent evaluator: quantifiers over the unrolled infinite word.
# ---------------------------------------------------------------------------


def direct_lasso(f, word, loop) -> bool:
    """LTL truth at 0 by the textbook quantifier definitions on the infinite word.

    Position j >= K of the infinite word has the suffix of canonical position
    ``loop + (j - loop) % (K - loop)``; from any position, every reachable
    canonical position appears within K steps, so "exists j >= i" can be
    searched in the window ``i <= j < i + K`` and "for all j >= i" checked there.
    """
    k = len(word)
    period = k - loop

    def canon(j: int) -> int:
        return j if j < k else loop + (j - loop) % period

    @lru_cache(maxsize=None)
    def at(g, i: int) -> bool:
        i = canon(i)
        win = range(i, i + k)
        if g == TRUE or g == FALSE:
            return g.value
        if isinstance(g, Atom):
            return g.name in word[i]
        if isinstance(g, Not):
            return not at(g.arg, i)
        if isinstance(g, Next):
            return at(g.arg, i + 1)
        if isinstance(g, Eventually):
            return any(at(g.arg, j) for j in win)
        if isinstance(g, Always):
            return all(at(g.arg, j) for j in win)
        x, y = g.left, g.right
        if isinstance(g, And):
            return at(x, i) and at(y, i)
        if isinstance(g, Or):
            return at(x, i) or at(y, i)
        if isinstance(g, Xor):
            return at(x, i) != at(y, i)
        if isinstance(g, Implies):
            return (not at(x, i)) or at(y, i)
        if isinstance(g, Equiv):
            return at(x, i) == at(y, i)
        until = any(at(y, j) and all(at(x, n) for n in range(i, j)) for j in win)
        if isinstance(g, Until):
            return until
        if isinstance(g, WeakUntil):
            return until or all(at(x, j) for j in win)
        released = any(at(x, j) and all(at(y, n) for n in range(i, j + 1)) for j in win)
        if isinstance(g, Release):
            return released or all(at(y, j) for j in win)
        if isinstance(g, StrongRelease):
            return released
        raise TypeError(g)

    return at(f, 0)


@given(formulas(), lassos())
def test_lasso_agrees_with_unrolled_quantifier_semantics(f, lasso):
    word, loop = lasso
    assert holds_lasso(f, word, loop) == direct_lasso(f, word, loop)


# ---------------------------------------------------------------------------
# Hand-computed cases for every operator.
# ---------------------------------------------------------------------------

LASSO_CASES = [
    # (formula, word, loop, expected)
    (TRUE, [N], 0, True),
    (FALSE, [A], 0, False),
    (a, [A, N], 0, True),
    (a, [N, A], 1, False),
    (Not(a), [N], 0, True),
    (Next(a), [N, A], 1, True),
    (Next(a), [A, N], 1, False),
    (Next(a), [A], 0, True),  # successor of the last position is the loop start
    (Next(Next(a)), [N, N, A], 1, True),
    (Next(Next(Next(a))), [N, A, N], 1, True),  # 0 1 2 1 2...: position 3 is a copy of 1
    (Eventually(b), [A, A, B], 0, True),
    (Eventually(b), [B, A, A], 1, True),  # now counts
    (Eventually(b), [A, B, A], 2, True),
    (Next(Eventually(b)), [B, A], 1, False),  # b only at 0, never again
    (Always(a), [A, A, AB], 0, True),
    (Always(a), [N, A], 1, False),
    (Next(Always(a)), [N, A], 1, True),
    (Always(Eventually(b)), [B, A], 1, False),  # b once, then never
    (Always(Eventually(b)), [A, A, B], 1, True),
    (Eventually(Always(a)), [N, N, A], 2, True),
    (Eventually(Always(a)), [A, N], 0, False),
    (Until(a, b), [A, A, B], 0, True),
    (Until(a, b), [A, N, B], 0, False),  # a fails before b
    (Until(a, b), [A, A], 0, False),  # b never comes
    (Until(a, b), [B], 0, True),
    (WeakUntil(a, b), [A, A], 0, True),  # a forever suffices
    (WeakUntil(a, b), [A, N, B], 0, False),
    (WeakUntil(a, b), [A, B, N], 2, True),
    (Release(a, b), [B, B], 0, True),  # b forever
    (Release(a, b), [B, AB, N], 2, True),  # released at 1
    (Release(a, b), [B, A, N], 2, False),  # b must hold where a releases it
    (Release(a, b), [N], 0, False),
    (StrongRelease(a, b), [B, B], 0, False),  # a must come
    (StrongRelease(a, b), [B, AB, N], 2, True),
    (StrongRelease(a, b), [B, N, AB], 2, False),
    (And(a, b), [AB], 0, True),
    (And(a, b), [A], 0, False),
    (Or(a, b), [B], 0, True),
    (Or(a, b), [N], 0, False),
    (Xor(a, b), [A], 0, True),
    (Xor(a, b), [AB], 0, False),
    (Implies(a, b), [N], 0, True),
    (Implies(a, b), [A], 0, False),
    (Equiv(a, b), [N], 0, True),
    (Equiv(a, b), [B], 0, False),
]


@pytest.mark.parametrize("f, word, loop, expected", LASSO_CASES)
def test_lasso_hand_cases(f, word, loop, expected):
    assert holds_lasso(f, word, loop) is expected
    assert direct_lasso(f, word, loop) is expected


FINITE_CASES = [
    (TRUE, [N], True),
    (FALSE, [N], False),
    (a, [A], True),
    (Not(a), [A], False),
    (Next(a), [N, A], True),
    (Next(a), [A], False),  # X at the last position is false
    (Not(Next(a)), [A], False),  # ... and so is X !a: negation is pushed inside
    (Always(a), [A, A, A], False),  # G never holds on a finite path without a loop
    (Always(TRUE), [N], False),
    (Not(Eventually(Not(a))), [A, A], False),  # = G a
    (Eventually(b), [A, B], True),
    (Eventually(b), [A, A], False),
    (Until(a, b), [A, A, B], True),
    (Until(a, b), [A, A], False),
    (Until(a, b), [A, N, B], False),
    (WeakUntil(a, b), [A, A], False),  # "a forever" cannot be witnessed
    (WeakUntil(a, b), [A, B], True),
    (Release(a, b), [B, B], False),  # b forever cannot be witnessed
    (Release(a, b), [B, AB], True),
    (Release(a, b), [B, A], False),
    (StrongRelease(a, b), [B, AB], True),
    (StrongRelease(a, b), [AB], True),
    (StrongRelease(a, b), [A], False),
    (Not(Until(a, b)), [N, B], True),  # = !a R !b, released at 0
    (Not(Release(a, b)), [A, A], True),  # = !a U !b, and !b already holds at 0
    (Implies(a, Next(b)), [A, B], True),
    (Implies(a, Next(b)), [A], False),
    (Implies(a, Next(b)), [N], True),
    (Xor(a, b), [B], True),
    (Equiv(a, Eventually(b)), [A, B], True),
    (Equiv(a, Eventually(b)), [A, A], False),
]


@pytest.mark.parametrize("f, word, expected", FINITE_CASES)
def test_finite_hand_cases(f, word, expected):
    assert holds_finite(f, word) is expected


def test_word_and_loop_are_validated():
    with pytest.raises(ValueError):
        holds_lasso(a, [], 0)
    with pytest.raises(ValueError):
        holds_lasso(a, [A], 1)
    with pytest.raises(ValueError):
        holds_finite(a, [])


def test_any_collection_of_names_is_a_label():
    assert holds_lasso(Until(a, b), [["a"], {"b"}], 1)
    assert holds_finite(Eventually(b), [("a",), ("b", "c")])


# ---------------------------------------------------------------------------
# Identities on random lassos.
# ---------------------------------------------------------------------------

small = formulas(max_leaves=5)

IDENTITIES = {
    "!(x U y) = !x R !y": lambda x, y: (Not(Until(x, y)), Release(Not(x), Not(y))),
    "!(x R y) = !x U !y": lambda x, y: (Not(Release(x, y)), Until(Not(x), Not(y))),
    "!(x W y) = !x M !y": lambda x, y: (Not(WeakUntil(x, y)), StrongRelease(Not(x), Not(y))),
    "!(x M y) = !x W !y": lambda x, y: (Not(StrongRelease(x, y)), WeakUntil(Not(x), Not(y))),
    "x W y = (x U y) | G x": lambda x, y: (WeakUntil(x, y), Or(Until(x, y), Always(x))),
    "x M y = y U (x & y)": lambda x, y: (StrongRelease(x, y), Until(y, And(x, y))),
    "x W y = y R (x | y)": lambda x, y: (WeakUntil(x, y), Release(y, Or(x, y))),
    "x R y = (x M y) | G y": lambda x, y: (Release(x, y), Or(StrongRelease(x, y), Always(y))),
    "G x = 0 R x": lambda x, y: (Always(x), Release(FALSE, x)),
    "F x = 1 U x": lambda x, y: (Eventually(x), Until(TRUE, x)),
    "!X x = X !x": lambda x, y: (Not(Next(x)), Next(Not(x))),
    "x U y = y | (x & X(x U y))": lambda x, y: (Until(x, y), Or(y, And(x, Next(Until(x, y))))),
    "x R y = y & (x | X(x R y))": lambda x, y: (Release(x, y), And(y, Or(x, Next(Release(x, y))))),
}


@pytest.mark.parametrize("name", sorted(IDENTITIES))
@given(x=small, y=small, lasso=lassos())
def test_identities(name, x, y, lasso):
    word, loop = lasso
    lhs, rhs = IDENTITIES[name](x, y)
    assert holds_lasso(lhs, word, loop) == holds_lasso(rhs, word, loop)


# ---------------------------------------------------------------------------
# NNF keeps the meaning.
# ---------------------------------------------------------------------------


@given(formulas(), lassos())
def test_nnf_keeps_lasso_truth(f, lasso):
    word, loop = lasso
    g = nnf(f)
    assert is_nnf(g)
    assert holds_lasso(g, word, loop) == holds_lasso(f, word, loop)
    assert holds_lasso(nnf(Not(f)), word, loop) != holds_lasso(f, word, loop)


@given(formulas())
def test_nnf_is_idempotent(f):
    assert nnf(nnf(f)) == nnf(f)


def test_nnf_dualities_exact_shape():
    assert nnf(Not(Until(a, b))) == Release(Not(a), Not(b))
    assert nnf(Not(Release(a, b))) == Until(Not(a), Not(b))
    assert nnf(Not(WeakUntil(a, b))) == StrongRelease(Not(a), Not(b))
    assert nnf(Not(StrongRelease(a, b))) == WeakUntil(Not(a), Not(b))
    assert nnf(Not(Eventually(a))) == Always(Not(a))
    assert nnf(Not(Always(a))) == Eventually(Not(a))
    assert nnf(Not(Next(Not(a)))) == Next(a)
    assert nnf(Not(And(a, b))) == Or(Not(a), Not(b))
    assert nnf(Implies(a, b)) == Or(Not(a), b)
    assert nnf(Not(Implies(a, b))) == And(a, Not(b))
    assert nnf(Not(TRUE)) == FALSE
    assert nnf(Not(Not(a))) == a


# ---------------------------------------------------------------------------
# The finite (no-loop) semantics is sound and monotone.
# ---------------------------------------------------------------------------


@given(formulas(), words(max_size=4), words(min_size=0, max_size=3), st.data())
def test_finite_semantics_is_sound(f, w, v, data):
    """Theorem: a formula that holds on a finite prefix holds on every lasso extending it."""
    if holds_finite(f, w):
        full = w + v
        loop = data.draw(st.integers(0, len(full) - 1))
        assert holds_lasso(f, full, loop)


@given(formulas(), words(max_size=4), words(min_size=0, max_size=3))
def test_finite_semantics_is_monotone_in_the_bound(f, w, v):
    if holds_finite(f, w):
        assert holds_finite(f, w + v)


@given(formulas(), lassos(max_size=4))
def test_finite_truth_on_prefix_implies_lasso_truth_exhaustively(f, lasso):
    """Stronger than the sampled soundness test: every loop point of the same word."""
    word, _ = lasso
    if holds_finite(f, word):
        assert all(holds_lasso(f, word, loop) for loop in range(len(word)))


@settings(max_examples=300, deadline=None)
@given(formulas(), lassos(max_size=12))
def test_lasso_fixpoints_agree_on_longer_loops(f, lasso):
    """The backward-pass fixpoints against the quantifiers on lassos with long stems and long loops."""
    word, loop = lasso
    assert holds_lasso(f, word, loop) == direct_lasso(f, word, loop)
