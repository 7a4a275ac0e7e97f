"""Basic, meaning-preserving simplification of formulas (a subset of Spot's basic rules).

``simplify(f)`` rewrites bottom-up with the rules below until none applies.
Every rule is an LTL equivalence (valid on all infinite words) and strictly
decreases the number of nodes, so simplification terminates, never changes
the meaning and never grows the formula.  (``a``, ``b`` are any formulas.)

Constants and idempotence::

    !1 = 0   !0 = 1   !!a = a      X 1 = 1  X 0 = 0  F 1 = 1  F 0 = 0  G 1 = 1  G 0 = 0
    a & 1 = a   a & 0 = 0   a & a = a   a & !a = 0
    a | 1 = 1   a | 0 = a   a | a = a   a | !a = 1
    a xor 0 = a   a xor 1 = !a   a xor a = 0   a xor !a = 1   !a xor !b = a xor b
    1 -> a = a   0 -> a = 1   a -> 1 = 1   a -> 0 = !a   a -> a = 1
    a <-> 1 = a   a <-> 0 = !a   a <-> a = 1   a <-> !a = 0   !a <-> !b = a <-> b

Temporal::

    F F a = F a      F(a U b) = F b      F G F a = G F a
    G G a = G a      G(a R b) = G b      G F G a = F G a
    a U 1 = 1   a U 0 = 0   0 U a = a   1 U a = F a     a U a = a
    a R 1 = 1   a R 0 = 0   1 R a = a   0 R a = G a     a R a = a
    a W 1 = 1   a W 0 = G a 0 W a = a   1 W a = 1       a W a = a
    a M 1 = F a a M 0 = 0   0 M a = 0   1 M a = a       a M a = a
    a U (a U b) = a U b    (a U b) U b = a U b    a U F b = F b
    a R (a R b) = a R b    (a R b) R b = a R b    a R G b = G b
    a W (a W b) = a W b    (a W b) W b = a W b
    a M (a M b) = a M b    (a M b) M b = a M b
    X a & X b = X(a & b)   X a | X b = X(a | b)   X a U X b = X(a U b)   X a R X b = X(a R b)
    G a & G b = G(a & b)   F a | F b = F(a | b)
    F G a & F G b = F G(a & b)    G F a | G F b = G F(a | b)

(On rules with two operands, the mirror images of ``&``, ``|``, ``xor`` and
``<->`` rules apply too.)
"""

from __future__ import annotations

from functools import lru_cache

from ltlplan.spec.formula import (
    FALSE,
    TRUE,
    Always,
    And,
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


def simplify(f: Formula) -> Formula:
    """An equivalent formula with no more nodes than ``f`` (see the module docstring for the rules)."""
    return _simplify(f)


# Bounded memo keyed on immutable formulas (equal formulas simplify alike): shared
# subtrees (let-definitions, NNF) are simplified once.
@lru_cache(maxsize=65536)
def _simplify(f: Formula) -> Formula:
    if isinstance(f, Unary):
        arg = _simplify(f.arg)
        return _node(f if arg is f.arg else type(f)(arg))
    if isinstance(f, Binary):
        left, right = _simplify(f.left), _simplify(f.right)
        return _node(f if (left is f.left and right is f.right) else type(f)(left, right))
    return f


def _node(f: Formula) -> Formula:
    """Simplify a node whose children are already simplified."""
    g = _RULES[type(f)](f) if type(f) in _RULES else None
    return f if g is None else g


def _mk(cls: type, *args: Formula) -> Formula:
    """Build a node from simplified children, simplifying the node itself."""
    return _node(cls(*args))


def _is(f: Formula, value: bool) -> bool:
    return isinstance(f, Constant) and f.value is value


def _negates(a: Formula, b: Formula) -> bool:
    return (isinstance(a, Not) and a.arg == b) or (isinstance(b, Not) and b.arg == a)


def _not(f: Not) -> Formula | None:
    if isinstance(f.arg, Constant):
        return Constant(not f.arg.value)
    if isinstance(f.arg, Not):
        return f.arg.arg
    return None


def _next(f: Next) -> Formula | None:
    return f.arg if isinstance(f.arg, Constant) else None


def _eventually(f: Eventually) -> Formula | None:
    a = f.arg
    if isinstance(a, (Constant, Eventually)):
        return a
    if isinstance(a, Until):
        return _mk(Eventually, a.right)
    if isinstance(a, Always) and isinstance(a.arg, Eventually):
        return a
    return None


def _always(f: Always) -> Formula | None:
    a = f.arg
    if isinstance(a, (Constant, Always)):
        return a
    if isinstance(a, Release):
        return _mk(Always, a.right)
    if isinstance(a, Eventually) and isinstance(a.arg, Always):
        return a
    return None


def _same_unary(cls: type, a: Formula, b: Formula) -> bool:
    return isinstance(a, cls) and isinstance(b, cls)


def _and(f: And) -> Formula | None:
    a, b = f.left, f.right
    if a == b or _is(b, True):
        return a
    if _is(a, True):
        return b
    if _is(a, False) or _is(b, False) or _negates(a, b):
        return FALSE
    if _same_unary(Always, a, b):
        return _mk(Always, _mk(And, a.arg, b.arg))
    if _same_unary(Next, a, b):
        return _mk(Next, _mk(And, a.arg, b.arg))
    if _same_unary(Eventually, a, b) and _same_unary(Always, a.arg, b.arg):
        return _mk(Eventually, _mk(Always, _mk(And, a.arg.arg, b.arg.arg)))
    return None


def _or(f: Or) -> Formula | None:
    a, b = f.left, f.right
    if a == b or _is(b, False):
        return a
    if _is(a, False):
        return b
    if _is(a, True) or _is(b, True) or _negates(a, b):
        return TRUE
    if _same_unary(Eventually, a, b):
        return _mk(Eventually, _mk(Or, a.arg, b.arg))
    if _same_unary(Next, a, b):
        return _mk(Next, _mk(Or, a.arg, b.arg))
    if _same_unary(Always, a, b) and _same_unary(Eventually, a.arg, b.arg):
        return _mk(Always, _mk(Eventually, _mk(Or, a.arg.arg, b.arg.arg)))
    return None


def _xor(f: Xor) -> Formula | None:
    a, b = f.left, f.right
    if a == b:
        return FALSE
    if _negates(a, b):
        return TRUE
    for x, y in ((a, b), (b, a)):
        if _is(x, False):
            return y
        if _is(x, True):
            return _mk(Not, y)
    if _same_unary(Not, a, b):
        return _mk(Xor, a.arg, b.arg)
    return None


def _implies(f: Implies) -> Formula | None:
    a, b = f.left, f.right
    if a == b or _is(a, False) or _is(b, True):
        return TRUE
    if _is(a, True):
        return b
    if _is(b, False):
        return _mk(Not, a)
    return None


def _equiv(f: Equiv) -> Formula | None:
    a, b = f.left, f.right
    if a == b:
        return TRUE
    if _negates(a, b):
        return FALSE
    for x, y in ((a, b), (b, a)):
        if _is(x, True):
            return y
        if _is(x, False):
            return _mk(Not, y)
    if _same_unary(Not, a, b):
        return _mk(Equiv, a.arg, b.arg)
    return None


def _absorb(f: Binary) -> Formula | None:
    """``a op (a op b) = a op b`` and ``(a op b) op b = a op b`` for op in U R W M."""
    a, b, cls = f.left, f.right, type(f)
    if isinstance(b, cls) and b.left == a:
        return b
    if isinstance(a, cls) and a.right == b:
        return a
    return None


def _until(f: Until) -> Formula | None:
    a, b = f.left, f.right
    if a == b or isinstance(b, Constant):
        return b
    if _is(a, False):
        return b
    if _is(a, True):
        return _mk(Eventually, b)
    if isinstance(b, Eventually):
        return b
    if _same_unary(Next, a, b):
        return _mk(Next, _mk(Until, a.arg, b.arg))
    return _absorb(f)


def _release(f: Release) -> Formula | None:
    a, b = f.left, f.right
    if a == b or isinstance(b, Constant):
        return b
    if _is(a, True):
        return b
    if _is(a, False):
        return _mk(Always, b)
    if isinstance(b, Always):
        return b
    if _same_unary(Next, a, b):
        return _mk(Next, _mk(Release, a.arg, b.arg))
    return _absorb(f)


def _weak_until(f: WeakUntil) -> Formula | None:
    a, b = f.left, f.right
    if a == b or _is(b, True) or _is(a, False):
        return b
    if _is(b, False):
        return _mk(Always, a)
    if _is(a, True):
        return TRUE
    return _absorb(f)


def _strong_release(f: StrongRelease) -> Formula | None:
    a, b = f.left, f.right
    if a == b or _is(b, False) or _is(a, True):
        return b
    if _is(b, True):
        return _mk(Eventually, a)
    if _is(a, False):
        return FALSE
    return _absorb(f)


_RULES = {
    Not: _not,
    Next: _next,
    Eventually: _eventually,
    Always: _always,
    And: _and,
    Or: _or,
    Xor: _xor,
    Implies: _implies,
    Equiv: _equiv,
    Until: _until,
    Release: _release,
    WeakUntil: _weak_until,
    StrongRelease: _strong_release,
}

__all__ = ["simplify"]
