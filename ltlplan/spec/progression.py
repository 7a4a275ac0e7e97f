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

each the one-step unfolding of its operator.  Over infinite words
(``semantics="ltl"``) the result is simplified
(:func:`~ltlplan.spec.simplify.simplify`, whose rules are equivalences on
infinite words), so a safety part already broken becomes ``0`` and an
eventuality already met disappears; then a conjunct that another implies is
dropped (``x`` beside ``G x``, ``F x`` beside ``G F x``) and a disjunct that
implies another (``x`` beside ``F x``, ``G x`` beside ``F G x``), so that a
recurrence progressed through many letters stays its own size.

The same unfoldings hold on a finite word whose rest ``σ_1 …`` is not empty:
under LTLf (``semantics="ltlf"``, ``X`` the strong next; negation classical)
and under the pessimistic no-loop semantics of a free end
(``semantics="free"``, :func:`~ltlplan.spec.semantics.holds_finite`: ``G`` is
false on every finite word, negation read through the NNF — so there the
formula is put in NNF first and progressed with ``¬`` on atoms only).  On
finite words only the Boolean constants are folded (``X 1 = 1`` and ``G 1 = 1``
of the simplifier do not hold there) before the same absorption (``G x ⇒ x``
and ``x ⇒ F x`` hold on every non-empty finite word).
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
from ltlplan.spec.transform import conjunction, conjuncts, nnf


#: The word semantics progression knows (module docstring).
SEMANTICS = ("ltl", "ltlf", "free")


def progress(f: Formula, letter: frozenset[str], *, semantics: str = "ltl") -> Formula:
    """``prog(f, letter)`` of the module docstring under ``semantics``, simplified as that semantics allows."""
    if semantics not in SEMANTICS:
        raise ValueError(f"semantics must be one of {SEMANTICS}, got {semantics!r}")
    if semantics == "free":
        f = nnf(f)
    stepped = _progress(f, frozenset(letter))
    return _absorb(simplify(stepped) if semantics == "ltl" else _fold(stepped))


def progress_word(f: Formula, letters: Iterable[frozenset[str]], *, semantics: str = "ltl") -> Formula:
    """``f`` progressed through ``letters`` in order: what the (non-empty) word after them must satisfy."""
    for letter in letters:
        f = progress(f, letter, semantics=semantics)
        if isinstance(f, Constant):
            break
    return f


def _fold(f: Formula) -> Formula:
    """``f`` with the Boolean constants folded (``a & 1 = a``, ``a | 1 = 1``, ``!0 = 1``, …), bottom-up."""
    if isinstance(f, Not):
        arg = _fold(f.arg)
        return Constant(not arg.value) if isinstance(arg, Constant) else Not(arg)
    if isinstance(f, (And, Or)):
        left, right = _fold(f.left), _fold(f.right)
        unit, zero = (TRUE, FALSE) if isinstance(f, And) else (FALSE, TRUE)
        if left == zero or right == zero:
            return zero
        if left == unit:
            return right
        if right == unit:
            return left
        return type(f)(left, right)
    if isinstance(f, Binary):
        return type(f)(_fold(f.left), _fold(f.right))
    if isinstance(f, (Next, Eventually, Always)):
        return type(f)(_fold(f.arg))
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
