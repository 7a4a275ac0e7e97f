"""Formula progression against the lasso semantics: w ⊨ φ iff the word after its first letter ⊨ prog(φ, σ_0)."""

from __future__ import annotations

from hypothesis import given, settings, strategies as st

from ltlplan.spec import parse
from ltlplan.spec.formula import (FALSE, TRUE, Always, And, Atom, Constant, Equiv, Eventually, Implies, Next, Not, Or,
                                  Release, StrongRelease, Until, WeakUntil, Xor)
from ltlplan.spec.progression import progress, progress_word
from ltlplan.spec.semantics import holds_lasso

LETTERS = st.sampled_from([frozenset(), frozenset({"a"}), frozenset({"b"}), frozenset({"a", "b"})])
BINARY = (And, Or, Xor, Implies, Equiv, Until, Release, WeakUntil, StrongRelease)


def formulas():
    """Formulas over a, b with every operator of the language."""
    leaf = st.one_of(st.sampled_from(["a", "b"]).map(Atom), st.sampled_from([TRUE, FALSE]))
    return st.recursive(leaf, lambda sub: st.one_of(
        sub.map(Not), sub.map(Next), sub.map(Eventually), sub.map(Always),
        st.tuples(st.sampled_from(BINARY), sub, sub).map(lambda p: p[0](p[1], p[2]))), max_leaves=8)


@st.composite
def lassos(draw, least: int = 2):
    """A lasso ``word[:loop] word[loop:]^ω`` with a prefix of at least one letter before the loop."""
    n = draw(st.integers(least, 6))
    word = tuple(draw(LETTERS) for _ in range(n))
    return word, draw(st.integers(1, n - 1))


@settings(max_examples=400, deadline=None)
@given(formulas(), lassos())
def test_progression_through_the_first_letter_is_the_rest_of_the_word(f, lasso):
    word, loop = lasso
    assert holds_lasso(f, word, loop) == holds_lasso(progress(f, word[0]), word[1:], loop - 1)


@settings(max_examples=200, deadline=None)
@given(formulas(), lassos(least=4), st.integers(1, 3))
def test_progression_through_a_prefix_is_the_rest_of_the_word(f, lasso, k):
    word, loop = lasso
    k = min(k, loop)
    assert holds_lasso(f, word, loop) == holds_lasso(progress_word(f, word[:k]), word[k:], loop - k)


def test_a_broken_safety_part_is_false_and_a_met_eventuality_is_gone():
    f = parse("G F a & G !bad & F b")
    assert progress(f, frozenset({"bad"})) == FALSE
    assert progress(f, frozenset({"b"})) == parse("G F a & G !bad")
    assert progress(f, frozenset()) == f
    assert progress_word(parse("X X a"), [frozenset(), frozenset()]) == parse("a")
    assert isinstance(progress_word(parse("a U b"), [frozenset({"a"}), frozenset({"b"}), frozenset()]), Constant)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from([frozenset(), frozenset({"a"}), frozenset({"b"}), frozenset({"c"})]), max_size=60))
def test_a_recurrence_progressed_through_many_letters_stays_its_own_size(letters):
    f = parse("G F a & F G b & G !c & G (a -> F b)")
    g = progress_word(f, letters)
    assert g == FALSE or len(str(g)) <= 3 * len(str(f)), str(g)


@st.composite
def finite_words(draw):
    """A finite word of at least two letters (the rest after the first is not empty)."""
    return tuple(draw(LETTERS) for _ in range(draw(st.integers(2, 6))))


@settings(max_examples=400, deadline=None)
@given(formulas(), finite_words())
def test_progression_on_finite_words_under_ltlf_and_the_no_loop_semantics(f, word):
    from ltlplan.spec.semantics import holds_finite, holds_ltlf

    assert holds_ltlf(f, word) == holds_ltlf(progress(f, word[0], semantics="ltlf"), word[1:])
    assert holds_finite(f, word) == holds_finite(progress(f, word[0], semantics="free"), word[1:])


def test_the_finite_progressions_keep_what_only_infinite_words_simplify():
    assert progress(parse("X 1"), frozenset(), semantics="ltl") == TRUE
    assert progress(parse("X X 1"), frozenset(), semantics="ltlf") == parse("X 1")  # X 1 is false at a last step
    assert progress(parse("G a"), frozenset({"a"}), semantics="free") == parse("G a")  # false on every finite word
