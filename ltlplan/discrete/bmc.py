"""DIS-PLAN: bounded model checking of an LTL formula over the cell graph, with SAT.

The encoder finds paths of the cell graph (:mod:`ltlplan.discrete.paths`) of an
exact bound whose trace satisfies the formula, as one of two witness shapes:

* a *lasso* with loop ``l`` (``0 <= l < K``): ``c_K = c_l``, judged on the infinite
  word ``w_0 .. w_{K-1} (w_l .. w_{K-1})^ω`` (``w_t`` = labels of ``c_t``);
* a *loop-free* path, judged on ``w_0 .. w_K`` under the pessimistic bounded
  semantics of Biere et al. (TACAS'99) on ``nnf(f)``.

These are exactly :func:`ltlplan.spec.holds_lasso` and
:func:`ltlplan.spec.holds_finite`.

Encoding
--------
The encoding is the linear one of Biere, Heljanko, Junttila, Latvala, Schuppan
("Linear Encodings of Bounded LTL Model Checking", LMCS 2006), made incremental
in the manner of Heljanko, Junttila, Latvala (CAV 2005) on top of the path
variables ``c_{t,i}``, the bound counter ``G_t`` and the activation literals
``act_K`` of :mod:`ltlplan.discrete.incremental`.  Atoms (permanent, per step t)::

    p_t ↔ ⋁_{i : p ∈ labels(i)} c_{t,i}            (one variable per atom and step)

Formula (f in NNF, one variable ``[ψ]_i`` per subformula ψ and position i).  Every
subformula occurs positively, so only the direction "variable → meaning" is
encoded (Plaisted–Greenbaum); a true variable is then a sound under-approximation
of truth and the semantic values are always a model.  ``N^ψ_i`` is "ψ at the
successor of position i", needed for ψ = the operand of X and ψ = each F G U R W M
node (their one-step unfoldings)::

    [p]_i = p_i     [!p]_i = ¬p_i     [true]_i = ⊤
    [g & h]_i → [g]_i ∧ [h]_i              [g | h]_i → [g]_i ∨ [h]_i
    [X g]_i   → N^g_i
    [F g]_i   → [g]_i ∨ N^{Fg}_i             [G g]_i → [g]_i ∧ N^{Gg}_i
    [g U h]_i, [g W h]_i → [h]_i ∨ ([g]_i ∧ N_i)
    [g R h]_i, [g M h]_i → [h]_i ∧ ([g]_i ∨ N_i)
    [f]_0                                   (unit: the formula holds at position 0)

Successors.  For positions inside the bound ``N^ψ_i`` is ``[ψ]_{i+1}``; at the last
position it is the value at the loop successor, or false without a loop::

    G_i   → (N^ψ_i → [ψ]_{i+1})                 (permanent: active at every bound > i)
    act_K → (N^ψ_K → LoopExists_K ∧ [ψ]^L)      (bound K)

Loop (LMCS's l_i / InLoop_i / LoopExists, with k-invariant selectors as in CAV'05).
``λ_l`` selects the loop back to l; ``A_i`` ("InLoop_i") is "some λ_l with l < i";
``LoopExists_K = A_K``; ``ℓ_j`` is the cell at the loop target; ``[ψ]^L`` is ψ at the
position after the loop target (``l+1``; position K repeats position l)::

    A_0 = ⊥,   A_{i+1} ↔ A_i ∨ λ_i,   A_i → ¬λ_i             (at most one loop)
    λ_l ∧ c_{l,j} → ℓ_j,   act_K ∧ ℓ_j → c_{K,j}            (c_K = c_l)
    λ_l → ([ψ]^L → [ψ]_{l+1})

Eventualities over the loop (LMCS's ⟨⟨F ψ⟩⟩ chains; without them the recursion of
U would also admit "g forever, h never" on the loop).  For a μ-operator with
target e (``F e``, ``g U e``, ``e M h`` — for M, e = the left operand: once M's
recursion is true on the whole loop, h holds there, so a loop position with
e is a point where ``e & h`` holds)::

    E^e_0 = ⊥,   E^e_i → E^e_{i-1} ∨ (A_i ∧ [e]_i)           (e somewhere in the loop, up to i)
    act_K → ([ψ]^L → E^e_K)

The ν-operators (G R W) need no chain: their recursion may only under-approximate.

Without a loop every ``N^ψ_K`` is false, which gives exactly the pessimistic
bounded semantics (X false at the end, G false, F/U/W bounded, R/M need
``g & h`` within the word).  Per bound this adds a constant number of
variables and clauses (O(N·deg + |f|) for a new position, O(N + |f|) for the
bound's own clauses): the encoding of bound K is linear in K.
"""

from __future__ import annotations


from __future__ import annotations

from ltlplan.discrete.incremental import PathEncoder
from ltlplan.spec.formula import (
    Always,
    And,
    Atom,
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
from ltlplan.spec.transform import nnf

WITNESSES = ("both", "lasso", "loopfree")


def _subformulas(f: Formula) -> list[Formula]:
    """Distinct subformulas of f, children before parents."""
    seen: dict[Formula, None] = {}

    def visit(g: Formula) -> None:
        if g in seen:
            return
        for c in g.children():
            visit(c)
        seen[g] = None

    visit(f)
    return list(seen)


_NNF_NODES = (Constant, Atom, Not, And, Or, Next, Eventually, Always, Until, WeakUntil, Release, StrongRelease)


class BmcEncoder(PathEncoder):
    """Incremental linear BMC encoding of ``formula`` over the cell graph (see the module docstring).

    The graph, ``formula`` and the ``options`` (``solver``, ``letters``) are
    those of :class:`~ltlplan.discrete.incremental.PathEncoder`.  ``witnesses``
    selects the shapes a model may take: ``"both"`` (any, the SAT solver picks;
    no preference), ``"lasso"`` or ``"loopfree"``.
    """

    #: Atoms no cell carries, whose literal a subclass defines in :meth:`_derived_atom`
    #: (LTLf's "last position": :class:`ltlplan.discrete.ltlf.LtlfEncoder`).
    derived_atoms: frozenset[str] = frozenset()

    def __init__(self, adjacency, labels, initial, formula: Formula, *, witnesses: str = "both", **options) -> None:
        if witnesses not in WITNESSES:
            raise ValueError(f"witnesses must be one of {', '.join(WITNESSES)}, got {witnesses!r}")
        super().__init__(adjacency, labels, initial, formula, **options)
        self.witnesses = witnesses
        self._loops = witnesses != "loopfree"
        self._f = nnf(formula)
        self._subs = _subformulas(self._f)
        for g in self._subs:
            if not isinstance(g, _NNF_NODES) or (isinstance(g, Not) and not isinstance(g.arg, Atom)):
                raise ValueError(f"nnf produced a node the encoder does not know: {g!r}")
        self._atoms = sorted({g.name for g in self._subs if isinstance(g, Atom)} - self.derived_atoms)
        # ψ whose value at the successor is needed: operands of X and the recursive operators.
        nexts: dict[Formula, None] = {}
        for g in self._subs:
            if isinstance(g, Next):
                nexts[g.arg] = None
            elif isinstance(g, (Eventually, Always, Until, WeakUntil, Release, StrongRelease)):
                nexts[g] = None
        self._nexts = list(nexts)
        # μ-operators and the formula that must occur in the loop for them.
        self._eventual: dict[Formula, Formula] = {}
        for g in self._subs:
            if isinstance(g, Eventually):
                self._eventual[g] = g.arg
            elif isinstance(g, Until):
                self._eventual[g] = g.right
            elif isinstance(g, StrongRelease):
                self._eventual[g] = g.left
        self._targets = list(dict.fromkeys(self._eventual.values()))
        self._positions = 0  # positions 0..self._positions-1 are built
        self._var: dict[tuple[Formula, int], int] = {}
        self._loop_cell = tuple(self._new("loopcell", j) for j in range(self.system.size)) if self._loops else ()
        self._loop_lits: dict[tuple[int, int], int] = {}
        self._extend_to(0)
        self._add([self._lit(self._f, 0)])

    # -- variables -------------------------------------------------------------------------

    def _lit(self, g: Formula, i: int) -> int:
        """The literal of ``[g]_i`` (atoms, negated atoms and constants need no variable of their own)."""
        if isinstance(g, Constant):
            return self.top if g.value else -self.top
        if isinstance(g, Atom):
            return self._derived_atom(g.name, i) if g.name in self.derived_atoms else self._new("p", g.name, i)
        if isinstance(g, Not):
            return -self._lit(g.arg, i)
        return self._new("f", g, i)

    def _derived_atom(self, name: str, i: int) -> int:
        """The literal of a :attr:`derived_atoms` member at position i (a hook for subclasses)."""
        raise NotImplementedError(name)

    def _next(self, g: Formula, i: int) -> int:
        return self._new("next", g, i)

    def _at_loop(self, g: Formula) -> int:
        return self._new("atloop", g)

    def _in_loop(self, i: int) -> int:
        """``A_i``: the loop target is before position i (false without loops and at 0)."""
        return self._new("inloop", i) if self._loops and i > 0 else -self.top

    def _selector(self, l: int) -> int:
        return self._new("loop", l)

    def _chain(self, e: Formula, i: int) -> int:
        return self._new("ev", e, i) if i > 0 else -self.top

    # -- positions -------------------------------------------------------------------------

    def _extend_to(self, bound: int) -> None:
        while self._positions <= bound:
            self._position(self._positions)
            self._positions += 1

    def _position(self, i: int) -> None:
        """The permanent clauses of position i (and its links to position i-1)."""
        self._ensure_step(i)
        cells = self._cells[i]
        for name in self._atoms:
            p = self._lit(Atom(name), i)
            if i in self.letters:
                self._add([p] if name in self.letters[i] else [-p])
                continue
            holders = [cells[j] for j, lab in enumerate(self.system.labels) if name in lab]
            self._add([-p] + holders)
            for c in holders:
                self._add([-c, p])
        for g in self._subs:
            self._define(g, i)
        if i == 0:
            return
        more = self._more[i - 1]
        for g in self._nexts:
            self._add([-more, -self._next(g, i - 1), self._lit(g, i)])
        if not self._loops:
            return
        lam, a_prev, a = self._selector(i - 1), self._in_loop(i - 1), self._in_loop(i)
        self._add([-a, a_prev, lam])
        self._add([-a_prev, a])
        self._add([-lam, a])
        self._add([-a_prev, -lam])
        for j, c in enumerate(self._cells[i - 1]):
            self._add([-lam, -c, self._loop_cell[j]])
        for g in self._nexts:
            self._add([-lam, -self._at_loop(g), self._lit(g, i)])
        for e in self._targets:
            ev, ev_prev = self._chain(e, i), self._chain(e, i - 1)
            self._add([-ev, ev_prev, a])
            self._add([-ev, ev_prev, self._lit(e, i)])

    def _define(self, g: Formula, i: int) -> None:
        """``[g]_i → its one-step unfolding``."""
        if isinstance(g, (Constant, Atom, Not)):
            return
        v = self._lit(g, i)
        if isinstance(g, And):
            self._add([-v, self._lit(g.left, i)])
            self._add([-v, self._lit(g.right, i)])
        elif isinstance(g, Or):
            self._add([-v, self._lit(g.left, i), self._lit(g.right, i)])
        elif isinstance(g, Next):
            self._add([-v, self._next(g.arg, i)])
        elif isinstance(g, Eventually):
            self._add([-v, self._lit(g.arg, i), self._next(g, i)])
        elif isinstance(g, Always):
            self._add([-v, self._lit(g.arg, i)])
            self._add([-v, self._next(g, i)])
        elif isinstance(g, (Until, WeakUntil)):
            h = self._lit(g.right, i)
            self._add([-v, h, self._lit(g.left, i)])
            self._add([-v, h, self._next(g, i)])
        elif isinstance(g, (Release, StrongRelease)):
            self._add([-v, self._lit(g.right, i)])
            self._add([-v, self._lit(g.left, i), self._next(g, i)])
        else:  # pragma: no cover - excluded in __init__
            raise AssertionError(g)

    # -- bound K ---------------------------------------------------------------------------

    def _bound_clauses(self, bound: int, act: int) -> None:
        loop_exists = self._in_loop(bound)
        for g in self._nexts:
            n = self._next(g, bound)
            self._add([-act, -n, loop_exists])
            if self._loops:
                self._add([-act, -n, self._at_loop(g)])
        if not self._loops:
            return
        for g, e in self._eventual.items():
            self._add([-act, -self._at_loop(g), self._chain(e, bound)])
        last = self._cells[bound]
        for j, c in enumerate(self._loop_cell):
            self._add([-act, -c, last[j]])
        if self.witnesses == "lasso":
            self._add([-act, loop_exists])

    def _loop_lit(self, bound: int, loop: int) -> int:
        if not self._loops:
            return -self.top
        lit = self._loop_lits.get((bound, loop))
        if lit is None:
            act = self._ensure_bound(bound)
            lam = self._selector(loop)
            lit = self._new("looplit", bound, loop)
            self._add([-lit, act])
            self._add([-lit, lam])
            self._add([-act, -lam, lit])
            self._loop_lits[(bound, loop)] = lit
        return lit

    def _loop_of(self, bound: int, model: list[int]) -> int | None:
        if not self._value(model, self._in_loop(bound)):
            return None
        for l in range(bound):
            if self._value(model, self._selector(l)):
                return l
        raise AssertionError("InLoop without a selector")  # A_K ↔ ⋁_{l<K} λ_l forbids this

    def _loop_block(self, bound: int, loop: int | None) -> list[int] | None:
        if loop is None:
            return [self._in_loop(bound)]
        if not self._loops:
            return None
        return [-self._selector(loop)]


__all__ = ["BmcEncoder", "WITNESSES"]

