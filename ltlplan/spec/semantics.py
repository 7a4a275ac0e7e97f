"""The semantic oracle: truth of an LTL formula on lasso words and on finite words (bounded and LTLf).

These functions are the reference every encoder and every plan is judged
against.  They are deliberately small and follow the textbook definitions; speed
is a non-goal, but the verifier judges every plan with them, so the lasso
fixpoints are solved in one backward pass (a formula of n nodes over K
positions costs O(n K) under :func:`holds_lasso`, O(n K^2) under the finite ones).

Words
-----
A *word* is a sequence ``w_0 .. w_{K-1}`` of label sets (any collection of atom
names: ``frozenset[str]``, ``set``, ``tuple``...).  An atom ``p`` holds at
position i iff ``p in w_i``.

Lasso semantics (:func:`holds_lasso`)
-------------------------------------
``(word, loop)`` with ``0 <= loop < K`` denotes the infinite word

    σ = w_0 .. w_{K-1} (w_loop .. w_{K-1})^ω .

Every suffix of σ equals the suffix starting at one of the positions 0..K-1, so
the truth of a formula at every position of σ is determined by its truth at
0..K-1 where the successor of position i is ``succ(i) = i+1`` for i < K-1 and
``succ(K-1) = loop``.  On this single-successor graph the operators are the
usual fixpoints (μ least, ν greatest, sets of positions):

    X g      = { i : succ(i) ∈ [g] }
    F g      = μZ. [g] ∪ X Z
    G g      = νZ. [g] ∩ X Z
    g U h    = μZ. [h] ∪ ([g] ∩ X Z)
    g W h    = νZ. [h] ∪ ([g] ∩ X Z)
    g R h    = νZ. [h] ∩ ([g] ∪ X Z)
    g M h    = μZ. [h] ∩ ([g] ∪ X Z)

and the Boolean connectives are pointwise (``xor``, ``->``, ``<->`` included).
``holds_lasso`` returns whether position 0 is in the set.

Each fixpoint above is ``Z = {i : a_i ∨ (b_i ∧ succ(i) ∈ Z)}`` for two
position sets a, b (``F g``: a = [g], b = all; ``G g``: a = ∅, b = [g];
``U``/``W``: a = [h], b = [g]; ``R``/``M``: a = [g] ∩ [h], b = [h]).  Around
the loop, unrolling the equation once from position ``loop`` gives
``z_loop = c ∨ (d ∧ z_loop)``, whose least solution is c and greatest c ∨ d:
one backward pass over the loop seeded with false (μ) or true (ν) yields
``z_loop``, a second pass the rest of the loop, and one pass the stem.

Finite (bounded, no-loop) semantics (:func:`holds_finite`)
----------------------------------------------------------
The pessimistic semantics of Biere, Cimatti, Clarke and Zhu (TACAS'99) for a
path without a loop, evaluated on ``nnf(f)`` over positions 0..K-1 (Biere's
bound k is K-1).  With ``[[g]]_i`` the value at position i (0 <= i < K):

    [[p]]_i      = p ∈ w_i               [[!p]]_i = p ∉ w_i
    [[g & h]]_i  = [[g]]_i ∧ [[h]]_i      [[g | h]]_i = [[g]]_i ∨ [[h]]_i
    [[X g]]_i    = i < K-1 ∧ [[g]]_{i+1}
    [[G g]]_i    = false
    [[F g]]_i    = ∃j. i ≤ j < K ∧ [[g]]_j
    [[g U h]]_i  = ∃j. i ≤ j < K ∧ [[h]]_j ∧ ∀n. i ≤ n < j → [[g]]_n
    [[g R h]]_i  = ∃j. i ≤ j < K ∧ [[g]]_j ∧ ∀n. i ≤ n ≤ j → [[h]]_n
    [[g W h]]_i  = [[g U h]]_i
    [[g M h]]_i  = [[g R h]]_i       (g M h ≡ h U (g & h))

``holds_finite`` returns ``[[nnf(f)]]_0``.

Soundness theorem: if ``holds_finite(f, w)`` then ``holds_lasso(f, w + v, l)``
for every finite ``v`` and every ``0 <= l < len(w) + len(v)``: each clause above
only claims facts about positions inside w, each of which also holds on any
infinite extension of w.  (Negation is on atoms only, which is why the finite
semantics is defined on the NNF.)

LTLf: finite-trace semantics (:func:`holds_ltlf`)
-------------------------------------------------
De Giacomo and Vardi (IJCAI'13): the finite word ``w_0 .. w_{n-1}`` (n >= 1) *is*
the whole run; nothing comes after position n-1.  Evaluated directly on the
formula as written (negation is ordinary complement, no NNF), with
``[g]_i`` the value at position i (0 <= i < n):

    [X g]_i     = i < n-1 ∧ [g]_{i+1}                 (strong next: false at the end)
    [F g]_i     = ∃j ∈ [i, n). [g]_j
    [G g]_i     = ∀j ∈ [i, n). [g]_j                   (true at the end if g is)
    [g U h]_i   = ∃j ∈ [i, n). [h]_j ∧ ∀k ∈ [i, j). [g]_k
    [g R h]_i   = ∀j ∈ [i, n). [h]_j ∨ ∃k ∈ [i, j). [g]_k
    [g W h]_i   = [g U h]_i ∨ [G g]_i
    [g M h]_i   = ∃j ∈ [i, n). [g]_j ∧ [h]_j ∧ ∀k ∈ [i, j). [h]_k

Weak next ("g at the next position, if there is one") is ``!X !g``; the last
position is where ``!X 1`` holds.  ``holds_ltlf`` returns ``[f]_0``.  It differs
from :func:`holds_finite` (Biere's pessimistic semantics, which assumes the
word goes on): ``G a`` holds on ``{a}`` under LTLf but not under
``holds_finite``; ``!X a`` holds at the last position under LTLf.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence

from ltlplan.options import Semantics
from ltlplan.spec.formula import (
    Always,
    And,
    Atom,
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
    Until,
    WeakUntil,
    Xor,
)
from ltlplan.spec.transform import nnf

#: The two readings of a formula: over infinite runs (LTL: lassos) or finite runs (LTLf: the mission ends).
SEMANTICS = Semantics.values()

Word = Sequence[Collection[str]]


def _check_word(word: Word) -> int:
    k = len(word)
    if k < 1:
        raise ValueError("a word needs at least one position")
    return k


def holds_lasso(f: Formula, word: Word, loop: int) -> bool:
    """Whether ``f`` holds at position 0 of the lasso ``word[:loop] (word[loop:])^ω``."""
    k = _check_word(word)
    if not 0 <= loop < k:
        raise ValueError(f"loop must be in 0..{k - 1}, got {loop}")
    succ = tuple(range(1, k)) + (loop,)
    return _lasso(f, word, succ, {})[0]


def _lasso(f: Formula, word: Word, succ: tuple[int, ...], memo: dict) -> tuple[bool, ...]:
    """The truth value of ``f`` at each position 0..K-1 of the lasso (``memo``: shared subformulas)."""
    if f not in memo:
        memo[f] = _lasso_node(f, word, succ, memo)
    return memo[f]


def _lasso_node(f: Formula, word: Word, succ: tuple[int, ...], memo: dict) -> tuple[bool, ...]:
    k = len(succ)
    if isinstance(f, Constant):
        return (f.value,) * k
    if isinstance(f, Atom):
        return tuple(f.name in w for w in word)
    vals = [_lasso(c, word, succ, memo) for c in f.children()]
    if isinstance(f, Not):
        return tuple(not v for v in vals[0])
    if isinstance(f, Next):
        return tuple(vals[0][succ[i]] for i in range(k))
    loop = succ[-1]
    if isinstance(f, Eventually):
        return _fixpoint(vals[0], (True,) * k, loop, least=True)
    if isinstance(f, Always):
        return _fixpoint((False,) * k, vals[0], loop, least=False)
    g, h = vals
    if isinstance(f, And):
        return tuple(a and b for a, b in zip(g, h))
    if isinstance(f, Or):
        return tuple(a or b for a, b in zip(g, h))
    if isinstance(f, Xor):
        return tuple(a != b for a, b in zip(g, h))
    if isinstance(f, Implies):
        return tuple((not a) or b for a, b in zip(g, h))
    if isinstance(f, Equiv):
        return tuple(a == b for a, b in zip(g, h))
    if isinstance(f, (Until, WeakUntil)):
        return _fixpoint(h, g, loop, least=isinstance(f, Until))
    if isinstance(f, (Release, StrongRelease)):
        return _fixpoint(tuple(x and y for x, y in zip(g, h)), h, loop, least=isinstance(f, StrongRelease))
    raise TypeError(f"not a formula node: {f!r}")


def _fixpoint(a: Sequence[bool], b: Sequence[bool], loop: int, *, least: bool) -> tuple[bool, ...]:
    """The least (or greatest) Z with ``i ∈ Z ⇔ a_i ∨ (b_i ∧ succ(i) ∈ Z)`` on the lasso looping at ``loop``.

    Backward passes (see the module docstring): the first pass over the loop,
    seeded with the value of an undecided round (false for μ, true for ν),
    ends with the exact ``z_loop``; the second pass carries it round the
    loop once more, and the stem takes its successors' values.
    """
    k = len(a)
    z = [False] * k
    nxt = not least
    for _ in range(2):
        for i in range(k - 1, loop - 1, -1):
            nxt = z[i] = bool(a[i] or (b[i] and nxt))
    for i in range(loop - 1, -1, -1):
        nxt = z[i] = bool(a[i] or (b[i] and nxt))
    return tuple(z)


def holds_finite(f: Formula, word: Word) -> bool:
    """Whether ``f`` holds at position 0 of the finite ``word`` under Biere's no-loop semantics."""
    _check_word(word)
    return _finite(nnf(f), word, {})[0]


def _finite(f: Formula, word: Word, memo: dict) -> tuple[bool, ...]:
    """The bounded (no-loop) truth value of the NNF formula ``f`` at each position."""
    if f not in memo:
        memo[f] = _finite_node(f, word, memo)
    return memo[f]


def _finite_node(f: Formula, word: Word, memo: dict) -> tuple[bool, ...]:
    k = len(word)
    if isinstance(f, Constant):
        return (f.value,) * k
    if isinstance(f, Atom):
        return tuple(f.name in w for w in word)
    if isinstance(f, Not):  # in NNF the operand is an atom
        return tuple(not v for v in _finite(f.arg, word, memo))
    vals = [_finite(c, word, memo) for c in f.children()]
    if isinstance(f, Next):
        g = vals[0]
        return tuple(i < k - 1 and g[i + 1] for i in range(k))
    if isinstance(f, Always):
        return (False,) * k
    if isinstance(f, Eventually):
        g = vals[0]
        return tuple(any(g[i:]) for i in range(k))
    g, h = vals
    if isinstance(f, And):
        return tuple(a and b for a, b in zip(g, h))
    if isinstance(f, Or):
        return tuple(a or b for a, b in zip(g, h))
    if isinstance(f, (Until, WeakUntil)):
        return tuple(any(h[j] and all(g[i:j]) for j in range(i, k)) for i in range(k))
    if isinstance(f, (Release, StrongRelease)):
        return tuple(any(g[j] and all(h[i : j + 1]) for j in range(i, k)) for i in range(k))
    raise TypeError(f"not a formula node in negation normal form: {f!r}")


def holds_ltlf(f: Formula, labels: Word) -> bool:
    """Whether ``f`` holds at position 0 of the finite word ``labels`` under LTLf (De Giacomo & Vardi 2013)."""
    _check_word(labels)
    return _ltlf(f, labels, {})[0]


def _ltlf(f: Formula, word: Word, memo: dict) -> tuple[bool, ...]:
    """The LTLf truth value of ``f`` at each position 0..n-1 of the finite word."""
    if f not in memo:
        memo[f] = _ltlf_node(f, word, memo)
    return memo[f]


def _ltlf_node(f: Formula, word: Word, memo: dict) -> tuple[bool, ...]:
    # The quantifier definitions of the module docstring, spelled out one by one
    # (O(n^2) per node) so that this oracle shares no fixpoint code with the others.
    n = len(word)
    pos = range(n)
    if isinstance(f, Constant):
        return (f.value,) * n
    if isinstance(f, Atom):
        return tuple(f.name in w for w in word)
    vals = [_ltlf(c, word, memo) for c in f.children()]
    if isinstance(f, Not):
        return tuple(not v for v in vals[0])
    if isinstance(f, Next):
        g = vals[0]
        return tuple(i + 1 < n and g[i + 1] for i in pos)
    if isinstance(f, Eventually):
        g = vals[0]
        return tuple(any(g[j] for j in range(i, n)) for i in pos)
    if isinstance(f, Always):
        g = vals[0]
        return tuple(all(g[j] for j in range(i, n)) for i in pos)
    g, h = vals
    if isinstance(f, And):
        return tuple(a and b for a, b in zip(g, h))
    if isinstance(f, Or):
        return tuple(a or b for a, b in zip(g, h))
    if isinstance(f, Xor):
        return tuple(a != b for a, b in zip(g, h))
    if isinstance(f, Implies):
        return tuple((not a) or b for a, b in zip(g, h))
    if isinstance(f, Equiv):
        return tuple(a == b for a, b in zip(g, h))

    def until(i: int) -> bool:
        return any(h[j] and all(g[k] for k in range(i, j)) for j in range(i, n))

    if isinstance(f, Until):
        return tuple(until(i) for i in pos)
    if isinstance(f, WeakUntil):
        return tuple(until(i) or all(g[j] for j in range(i, n)) for i in pos)
    if isinstance(f, Release):
        return tuple(all(h[j] or any(g[k] for k in range(i, j)) for j in range(i, n)) for i in pos)
    if isinstance(f, StrongRelease):
        return tuple(any(g[j] and h[j] and all(h[k] for k in range(i, j)) for j in range(i, n)) for i in pos)
    raise TypeError(f"not a formula node: {f!r}")


__all__ = ["SEMANTICS", "holds_lasso", "holds_finite", "holds_ltlf"]
