"""Operations on formulas: atoms, size, negation normal form, simplification.

All functions are pure: they build new formulas and never mutate their input.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

from ltlplan.spec.formula import (
    Always,
    And,
    Atom,
    Binary,
    Constant,
    Equiv,
    Eventually,
    Formula,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Unary,
    Until,
    WeakUntil,
    Xor,
)
from ltlplan.spec.printer import bounded_form
from ltlplan.spec.tree import depth, distinct_nodes, size


def atoms(f: Formula) -> frozenset[str]:
    """The names of the atomic propositions occurring in ``f``."""
    return frozenset(g.name for g in distinct_nodes(f) if isinstance(g, Atom))


def substitute(f: Formula, mapping: Mapping[str, Formula]) -> Formula:
    """``f`` with every atom named in ``mapping`` replaced by its formula."""
    if not mapping:
        return f
    if isinstance(f, Atom):
        return mapping.get(f.name, f)
    if isinstance(f, Unary):
        arg = substitute(f.arg, mapping)
        return f if arg is f.arg else type(f)(arg)
    if isinstance(f, Binary):
        left, right = substitute(f.left, mapping), substitute(f.right, mapping)
        return f if (left is f.left and right is f.right) else type(f)(left, right)
    return f


def conjuncts(f: Formula) -> tuple[Formula, ...]:
    """The top-level conjuncts of ``f``, left to right: its ``&`` nodes as printed, flattened.

    ``(a & b) & (c & d)`` has four; a formula that is no conjunction is its
    own one conjunct.  An ``&`` the printer writes as a bounded operator is
    not split: ``G[0:3] a`` (= ``a & X(a & ...)``) is one conjunct, as written.
    """
    out: list[Formula] = []
    stack = [f]
    while stack:
        g = stack.pop()
        if isinstance(g, And) and bounded_form(g) is None:
            stack.extend((g.right, g.left))
        else:
            out.append(g)
    return tuple(out)


def conjunction(parts) -> Formula:
    """``p1 & p2 & ... & pn``, left-associated (as the parser reads a chain of up to 64 parts); ``1`` for no part."""
    parts = tuple(parts)
    if not parts:
        return Constant(True)
    out = parts[0]
    for p in parts[1:]:
        out = And(out, p)
    return out


# ---------------------------------------------------------------------------
# Negation normal form
# ---------------------------------------------------------------------------

# Dual of each temporal/Boolean binary primitive kept in NNF:
#   !(a & b) = !a | !b        !(a | b) = !a & !b
#   !(a U b) = !a R !b        !(a R b) = !a U !b
#   !(a W b) = !a M !b        !(a M b) = !a W !b
# The last two follow from a W b ≡ b R (a | b) and a M b ≡ b U (a & b):
#   !(a W b) = !b U (!a & !b) = (!a) M (!b).
_DUAL: dict[type, type] = {
    And: Or,
    Or: And,
    Until: Release,
    Release: Until,
    WeakUntil: StrongRelease,
    StrongRelease: WeakUntil,
}
_UNARY_DUAL: dict[type, type] = {Next: Next, Eventually: Always, Always: Eventually}


def nnf(f: Formula) -> Formula:
    """Negation normal form: negations only directly on atoms.

    ``xor``, ``->`` and ``<->`` are eliminated
    (``a -> b = !a | b``, ``a <-> b = (a & b) | (!a & !b)``,
    ``a xor b = (a & !b) | (!a & b)``); ``X F G U R W M & |`` are kept, negated
    constants are folded (``!1 = 0``).  Each ``<->``/``xor`` copies its operands,
    so nested equivalences grow exponentially, as NNF must.
    """
    return _nnf(f, False)


# Bounded memo keyed on (formula, bool): both immutable, and equal formulas have equal NNFs.
# It keeps <-> and xor chains linear in their distinct subformulas across calls.
@lru_cache(maxsize=65536)
def _nnf(f: Formula, negate: bool) -> Formula:
    """NNF of ``f`` if not ``negate``, else NNF of ``!f``."""
    if isinstance(f, Constant):
        return Constant(f.value != negate)
    if isinstance(f, Atom):
        return Not(f) if negate else f
    if isinstance(f, Not):
        return _nnf(f.arg, not negate)
    t = type(f)
    if t in _UNARY_DUAL:
        return (_UNARY_DUAL[t] if negate else t)(_nnf(f.arg, negate))
    if t in _DUAL:
        return (_DUAL[t] if negate else t)(_nnf(f.left, negate), _nnf(f.right, negate))
    a, b = f.left, f.right
    if t is Implies:
        # a -> b = !a | b;   !(a -> b) = a & !b
        return And(_nnf(a, False), _nnf(b, True)) if negate else Or(_nnf(a, True), _nnf(b, False))
    if t is Equiv or t is Xor:
        # a <-> b = (a & b) | (!a & !b);   a xor b = !(a <-> b) = (a & !b) | (!a & b)
        if (t is Xor) != negate:
            return Or(And(_nnf(a, False), _nnf(b, True)), And(_nnf(a, True), _nnf(b, False)))
        return Or(And(_nnf(a, False), _nnf(b, False)), And(_nnf(a, True), _nnf(b, True)))
    raise TypeError(f"not a formula node: {f!r}")


def is_nnf(f: Formula) -> bool:
    """Whether ``f`` is in negation normal form (as produced by :func:`nnf`)."""
    if isinstance(f, Not):
        return isinstance(f.arg, Atom)
    if isinstance(f, (Xor, Implies, Equiv)):
        return False
    return all(is_nnf(c) for c in f.children())


def polarities(f: Formula) -> dict[str, frozenset[bool]]:
    """Each atom's polarities in ``f``'s negation normal form: True where it occurs unnegated, False negated.

    Read off ``f`` itself (``!`` flips, the left of ``->`` flips, both sides of
    ``<->`` and ``xor`` get both), one pass over its DAG rather than its NNF.
    An atom of one polarity only makes ``f`` monotone in it, since every NNF
    operator is: with ``{True}``, a word that has the atom at more positions
    satisfies ``f`` whenever the word does (for lassos, finite words and LTLf
    alike); with ``{False}``, one that has it at fewer positions does.
    """
    out: dict[str, set[bool]] = {}
    seen: set[tuple[int, bool]] = set()
    stack = [(f, True)]
    while stack:
        g, pos = stack.pop()
        if (id(g), pos) in seen:
            continue
        seen.add((id(g), pos))
        if isinstance(g, Atom):
            out.setdefault(g.name, set()).add(pos)
        elif isinstance(g, Not):
            stack.append((g.arg, not pos))
        elif isinstance(g, Implies):
            stack += [(g.left, not pos), (g.right, pos)]
        elif isinstance(g, (Equiv, Xor)):
            stack += [(g.left, True), (g.left, False), (g.right, True), (g.right, False)]
        else:
            stack += [(c, pos) for c in g.children()]
    return {name: frozenset(p) for name, p in out.items()}


def next_depth(formula: Formula) -> int:
    """How deep ``X`` is nested in ``formula`` (0: no ``X``)."""
    memo: dict[int, int] = {}

    def nesting(f) -> int:
        if id(f) not in memo:
            memo[id(f)] = (1 if isinstance(f, Next) else 0) + max((nesting(g) for g in f.children()), default=0)
        return memo[id(f)]

    return nesting(formula)


def stutter_invariant(formula: Formula) -> bool:
    """Whether ``formula`` has no ``X``: then its truth depends only on the visits, not on their durations."""
    return next_depth(formula) == 0


__all__ = ["atoms", "size", "depth", "substitute", "conjuncts", "conjunction", "nnf", "is_nnf", "polarities",
           "next_depth", "stutter_invariant"]
