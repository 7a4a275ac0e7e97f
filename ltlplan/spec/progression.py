"""Formula progression: what the rest of an infinite word must satisfy once its first letters are read.

For an infinite word ``w = σ_0 σ_1 σ_2 …`` and an LTL formula φ,
``w ⊨ φ  ⇔  σ_1 σ_2 … ⊨ prog(φ, σ_0)`` (Bacchus and Kabanza's progression),
with

::

    prog(p, σ)        = ⊤ if p ∈ σ else ⊥        prog(⊤/⊥, σ) = ⊤/⊥
    prog(¬a, σ)       = ¬prog(a, σ)               prog(a ∘ b, σ) = prog(a, σ) ∘ prog(b, σ)   (∘ ∈ & | xor -> <->)
    prog(X a, σ)      = a
    prog(F a, σ)      = prog(a, σ) ∨ F a          prog(G a, σ)   = prog(a, σ) ∧ G a
    prog(a U b, σ)    = prog(b, σ) ∨ (prog(a, σ) ∧ a U b)
    prog(a W b, σ)    = prog(b, σ) ∨ (prog(a, σ) ∧ a W b)
    prog(a R b, σ)    = prog(b, σ) ∧ (prog(a, σ) ∨ a R b)
    prog(a M b, σ)    = prog(b, σ) ∧ (prog(a, σ) ∨ a M b)

each the one-step unfolding of its operator.  The result is simplified
(:func:`~ltlplan.spec.simplify.simplify`, whose rules are equivalences on
infinite words), so a safety part already broken becomes ``0`` and an
eventuality already met disappears; then a conjunct that another implies is
dropped (``x`` beside ``G x``, ``F x`` beside ``G F x``) and a disjunct that
implies another (``x`` beside ``F x``, ``G x`` beside ``F G x``), so that a
recurrence progressed through many letters stays its own size.  Infinite words only: on finite words
(LTLf, a free end) ``X 1 = 1`` and other rules of the simplifier do not hold.
"""

from __future__ import annotations

from collections.abc import Iterable

from ltlplan.spec.formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Binary,
    Constant,
    Eventually,
    Formula,
    Next,
    Not,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
)
from ltlplan.spec.simplify import simplify
from ltlplan.spec.transform import conjunction, conjuncts


def progress(f: Formula, letter: frozenset[str]) -> Formula:
    """``prog(f, letter)`` of the module docstring, simplified."""
    return _absorb(simplify(_progress(f, frozenset(letter))))


def progress_word(f: Formula, letters: Iterable[frozenset[str]]) -> Formula:
    """``f`` progressed through ``letters`` in order: what the word after them must satisfy."""
    for letter in letters:
        f = progress(f, letter)
        if isinstance(f, Constant):
            break
    return f


def _absorb(f: Formula) -> Formula:
    """``f`` without the conjuncts another conjunct implies, each conjunct without the disjuncts implying another."""
    parts = [_absorb_or(c) for c in dict.fromkeys(conjuncts(f))]
    kept = [c for c in parts if not any(_stronger(d, c) for d in parts if d is not c)]
    return conjunction(kept)


def _absorb_or(f: Formula) -> Formula:
    if not isinstance(f, Or):
        return f
    parts = list(dict.fromkeys(_disjuncts(f)))
    kept = [c for c in parts if not any(_stronger(c, d) for d in parts if d is not c)]
    out = kept[0]
    for d in kept[1:]:
        out = Or(out, d)
    return out


def _disjuncts(f: Formula) -> list[Formula]:
    return _disjuncts(f.left) + _disjuncts(f.right) if isinstance(f, Or) else [f]


def _stronger(g: Formula, f: Formula) -> bool:
    """Whether ``g`` implies ``f`` by one of the two syntactic rules ``G f ⇒ f`` and ``f ⇒ F f``."""
    return (isinstance(g, Always) and g.arg == f) or (isinstance(f, Eventually) and f.arg == g)


def _progress(f: Formula, s: frozenset[str]) -> Formula:
    if isinstance(f, Constant):
        return f
    if isinstance(f, Atom):
        return TRUE if f.name in s else FALSE
    if isinstance(f, Not):
        return Not(_progress(f.arg, s))
    if isinstance(f, Next):
        return f.arg
    if isinstance(f, Eventually):
        return Or(_progress(f.arg, s), f)
    if isinstance(f, Always):
        return And(_progress(f.arg, s), f)
    if isinstance(f, (Until, WeakUntil)):
        return Or(_progress(f.right, s), And(_progress(f.left, s), f))
    if isinstance(f, (Release, StrongRelease)):
        return And(_progress(f.right, s), Or(_progress(f.left, s), f))
    if isinstance(f, Binary):  # the Boolean connectives: the same connective over the progressed operands
        return type(f)(_progress(f.left, s), _progress(f.right, s))
    raise TypeError(f"progression of {type(f).__name__} is not defined")
