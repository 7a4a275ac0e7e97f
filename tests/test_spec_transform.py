"""atoms, size, depth, substitute, simplify: meaning kept on random lassos, size never grows."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlplan.errors import LtlplanWarning, SpecError
from ltlplan.spec import (
    TRUE,
    And,
    Atom,
    Eventually,
    Next,
    Or,
    atoms,
    holds_finite,
    holds_lasso,
    nnf,
    parse,
    simplify,
    size,
    substitute,
    to_string,
)
from ltlplan.spec.parser import CHAIN_AS_WRITTEN, MAX_DEPTH, MAX_SIZE
from tests.support.formulas import formulas, lassos
from ltlplan.spec.transform import conjunction, conjuncts, depth

a, b = Atom("a"), Atom("b")


def test_atoms_size_depth():
    f = parse("F(a & G !b) U (c | 1)")
    assert atoms(f) == {"a", "b", "c"}
    assert size(f) == 10
    assert depth(f) == 6  # U F & G ! b
    assert atoms(TRUE) == frozenset() and size(TRUE) == 1 and depth(TRUE) == 1


def _tree_size(f):
    return 1 + sum(_tree_size(c) for c in f.children())


def _tree_depth(f):
    return 1 + max((_tree_depth(c) for c in f.children()), default=0)


@given(formulas())
def test_size_and_depth_match_the_recursive_definitions(f):
    assert size(f) == _tree_size(f)
    assert depth(f) == _tree_depth(f)


def test_shared_subtrees_are_counted_per_occurrence_but_visited_once():
    g = a
    for _ in range(80):  # a tree of 2^81 - 1 nodes, 81 distinct objects
        g = And(g, g)
    assert size(g) == 2**81 - 1
    assert depth(g) == 81
    assert atoms(g) == {"a"}
    assert simplify(g) == a
    assert holds_lasso(g, [{"a"}], 0) and not holds_finite(g, [set()])


def test_substitute():
    f = parse("F x & G(x -> y)")
    assert substitute(f, {"x": Or(a, b)}) == parse("F(a | b) & G(a | b -> y)")
    assert substitute(f, {}) is f


# ---------------------------------------------------------------------------
# simplify
# ---------------------------------------------------------------------------


@given(formulas(max_leaves=14), lassos())
def test_simplify_keeps_the_meaning(f, lasso):
    word, loop = lasso
    assert holds_lasso(simplify(f), word, loop) == holds_lasso(f, word, loop)


@given(formulas(names=("a", "b"), max_leaves=14))
def test_simplify_never_grows_and_is_a_fixpoint(f):
    g = simplify(f)
    assert size(g) <= size(f)
    assert simplify(g) == g


RULES = {
    "!1": "0", "!!a": "a", "X 1": "1", "G 0": "0", "F 1": "1",
    "a & 1": "a", "0 & a": "0", "a & a": "a", "a & !a": "0", "!a | a": "1", "a | 0": "a",
    "a xor 1": "!a", "a xor a": "0", "!a xor !b": "a xor b", "a -> 0": "!a", "1 -> a": "a",
    "a <-> 0": "!a", "a <-> a": "1", "!a <-> a": "0",
    "F F a": "F a", "G G a": "G a", "F(a U b)": "F b", "G(a R b)": "G b",
    "F G F a": "G F a", "G F G a": "F G a",
    "a U 1": "1", "0 U a": "a", "1 U a": "F a", "a U a": "a", "a U (a U b)": "a U b",
    "(a U b) U b": "a U b", "a U F b": "F b", "X a U X b": "X(a U b)",
    "1 R a": "a", "0 R a": "G a", "a R G b": "G b", "(a R b) R b": "a R b",
    "a W 0": "G a", "0 W a": "a", "a W 1": "1", "a W (a W b)": "a W b",
    "a M 1": "F a", "0 M a": "0", "1 M a": "a", "(a M b) M b": "a M b",
    "G a & G b": "G(a & b)", "F a | F b": "F(a | b)", "X a & X b": "X(a & b)",
    "F G a & F G b": "F G(a & b)", "G F a | G F b": "G F(a | b)",
    # rules compose: X 1 = 1, then a U 1 = 1
    "a U X 1": "1", "(a | !a) U b": "F b",
    # no rule applies
    "a U b": "a U b", "G F a & G F b": "G(F a & F b)",
}


@pytest.mark.parametrize("text", sorted(RULES))
def test_simplification_rules(text):
    assert to_string(simplify(parse(text))) == RULES[text]


# ---------------------------------------------------------------------------
# The depth limit: deep formulas are refused with a located error, accepted ones work end to end.
# ---------------------------------------------------------------------------


def test_too_deep_is_a_spec_error():
    with pytest.raises(SpecError, match="nested"):
        parse("a U " * MAX_DEPTH + "b")


@pytest.mark.parametrize("op", ["&", "|"])
@pytest.mark.parametrize("n", [CHAIN_AS_WRITTEN + 1, 200, 1600])
def test_long_flat_chains_parse_balanced(op, n):
    text = f" {op} ".join(f"F w{i}" for i in range(n))
    f = parse(text)
    assert depth(f) == 1 + math.ceil(math.log2(n)) + 1  # the balanced tree, then F, then the atom
    if op == "&":
        assert [str(g) for g in conjuncts(f)] == [f"F w{i}" for i in range(n)]
    assert parse(to_string(f)) == f
    holds_lasso(f, [{"w0"}, {f"w{n - 1}"}], 1)


def test_a_chain_too_large_as_written_is_located():
    with pytest.raises(SpecError, match=f"the formula has 5999 nodes, more than the supported {MAX_SIZE}") as err:
        parse("\n  " + " & ".join(f"F w{i}" for i in range(2000)))
    assert (err.value.line, err.value.column) == (2, 3)


def test_chains_up_to_the_bound_are_nested_as_written():
    f = parse(" & ".join(f"a{i}" for i in range(CHAIN_AS_WRITTEN)))
    assert depth(f) == CHAIN_AS_WRITTEN
    assert f == conjunction([Atom(f"a{i}") for i in range(CHAIN_AS_WRITTEN)])


def test_a_long_chain_under_a_deep_operator_is_still_located():
    with pytest.raises(SpecError, match="nested 13[0-9] levels") as err:
        parse("X " * 120 + "(" + " & ".join(f"a{i}" for i in range(1000)) + ")")
    assert err.value.line == 1 and err.value.column == 1


@pytest.mark.parametrize("chain", ["a U ", "X ", "!", "F ", "a <-> ", "a xor "])
def test_deepest_accepted_formulas_go_through_every_stage(chain):
    f = parse(chain * (MAX_DEPTH - 1) + "b")
    assert depth(f) == MAX_DEPTH
    assert parse(to_string(f)) == f
    g = nnf(f)
    for h in (f, g, simplify(f)):
        holds_lasso(h, [{"a"}, {"b"}], 1)
        holds_finite(h, [{"a"}, {"b"}])


def test_deep_let_expansion_is_checked():
    defs = "let x1 = X a;" + "".join(f"let x{i} = X x{i - 1};" for i in range(2, MAX_DEPTH + 1))
    with pytest.raises(SpecError, match="nested"):
        parse(defs + f" x{MAX_DEPTH}")  # X^MAX a: depth MAX + 1
    with pytest.warns(LtlplanWarning, match="never used"):
        f = parse(defs + f" x{MAX_DEPTH - 1}")
    assert depth(f) == MAX_DEPTH


def test_let_expansion_shape():
    text = "let x1 = X a; let x2 = X x1; let x3 = X x2; x3 & F x1"
    assert parse(text) == And(Next(Next(Next(a))), Eventually(Next(a)))


@given(formulas(), lassos(), st.data())
def test_polarities_are_those_of_the_nnf_and_an_atom_of_one_polarity_is_monotone(f, lasso, data):
    from ltlplan.spec import holds_finite, holds_lasso, nnf
    from ltlplan.spec.formula import Atom as A, Not as N
    from ltlplan.spec.semantics import holds_ltlf
    from ltlplan.spec.transform import polarities

    def nnf_polarities(g, out):
        if isinstance(g, N):
            out.setdefault(g.arg.name, set()).add(False)
        elif isinstance(g, A):
            out.setdefault(g.name, set()).add(True)
        else:
            for c in g.children():
                nnf_polarities(c, out)
        return out

    pol = polarities(f)
    assert pol == {k: frozenset(v) for k, v in nnf_polarities(nnf(f), {}).items()}
    word, loop = lasso
    for name, signs in pol.items():
        if len(signs) != 1:
            continue
        (positive,) = signs
        where = data.draw(st.sets(st.integers(0, len(word) - 1)))
        # more of the atom where it is positive, less where it is negative
        moved = tuple(((w | {name}) if positive else (w - {name})) if t in where else w for t, w in enumerate(word))
        if holds_lasso(f, word, loop):
            assert holds_lasso(f, moved, loop)
        if holds_finite(f, word):
            assert holds_finite(f, moved)
        if holds_ltlf(f, word):
            assert holds_ltlf(f, moved)
