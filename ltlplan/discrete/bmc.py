"""DIS-PLAN: bounded model checking of an LTL formula over the cell graph, with SAT.

The transition system is plain data: nodes ``0..N-1`` (the cells), an undirected
adjacency, the label set of each node and the nodes allowed at step 0.  A path of
bound K is ``c_0 .. c_K`` with ``c_{t+1} ∈ adj(c_t) ∪ {c_t}`` (staying put is always
allowed).  The encoder finds paths of an exact bound whose trace satisfies the
formula, as one of two witness shapes:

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
in the manner of Heljanko, Junttila, Latvala (CAV 2005): every variable below
except the few *bound-K* ones is shared by all bounds, and the bound-K clauses
are guarded by an activation literal ``act_K`` assumed only while solving K.

Path (permanent, per step t)::

    exactly one of c_{t,0} .. c_{t,N-1}            (ALO clause + AMO, pairwise or ladder)
    c_{t,i} → ⋁_{j ∈ adj(i) ∪ {i}} c_{t+1,j}       (moves; and the mirror image backwards)
    ¬c_{0,i}                 for i ∉ initial
    p_t ↔ ⋁_{i : p ∈ labels(i)} c_{t,i}            (one variable per atom and step)

Bound counter: ``G_t`` reads "the bound is larger than t", ``G_t → G_{t-1}``;
``act_K → G_{K-1} ∧ ¬G_K``, so at most one ``act_K`` can be true.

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

import operator
import random
import threading
import time
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

from pysat.card import CardEnc, EncType
from pysat.formula import IDPool
from pysat.solvers import Solver, SolverNames

from ltlplan.errors import TimeLimitReached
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

#: The SAT back end used unless told otherwise (measured in docs/design-discrete.md).
DEFAULT_SOLVER = "glucose4"
WITNESSES = ("both", "lasso", "loopfree")
#: Up to this many cells, at-most-one is pairwise (no auxiliary variables); above, a ladder.
PAIRWISE_MAX = 6


@dataclass(frozen=True)
class Candidate:
    """A discrete plan: cells ``c_0 .. c_K`` and the loop index of a lasso (or None).

    For a lasso ``cells[K] == cells[loop]`` and the infinite run is
    ``cells[:K]`` followed by ``cells[loop:K]`` forever.
    """

    cells: tuple[int, ...]
    loop: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "cells", tuple(int(c) for c in self.cells))
        if not self.cells:
            raise ValueError("a candidate needs at least one cell")
        if self.loop is not None:
            k = len(self.cells) - 1
            if not 0 <= self.loop < k:
                raise ValueError(f"loop must be in 0..{k - 1} for a lasso of bound {k}, got {self.loop}")
            if self.cells[k] != self.cells[self.loop]:
                raise ValueError(f"a lasso must close: cells[{k}] = {self.cells[k]} != cells[{self.loop}]")

    @property
    def bound(self) -> int:
        """K, the index of the last cell."""
        return len(self.cells) - 1


@dataclass(frozen=True)
class TransitionSystem:
    """The validated cell graph: ``moves[i]`` = neighbours of i plus i itself, sorted."""

    moves: tuple[tuple[int, ...], ...]
    labels: tuple[frozenset[str], ...]
    initial: tuple[int, ...]

    @property
    def size(self) -> int:
        return len(self.moves)


def transition_system(
    adjacency: Sequence[Collection[int]], labels: Sequence[Collection[str]], initial: Collection[int]
) -> TransitionSystem:
    """Check and freeze the plain-data graph; raise ValueError on inconsistent data."""
    n = len(adjacency)
    if len(labels) != n:
        raise ValueError(f"{len(labels)} label sets for {n} nodes")
    if n == 0:
        raise ValueError("the graph has no nodes")
    neigh = []
    for i, adj in enumerate(adjacency):
        nodes = set()
        for j in adj:
            jj = _integer(j)
            if jj is None or not 0 <= jj < n:
                raise ValueError(f"node {i}: neighbour {j!r} is not a node id in 0..{n - 1}")
            nodes.add(jj)
        neigh.append(nodes)
    for i, nodes in enumerate(neigh):
        for j in nodes:
            if i not in neigh[j]:
                raise ValueError(f"adjacency is not symmetric: {j} is a neighbour of {i} but not the converse")
    init = set()
    for i in initial:
        ii = _integer(i)
        if ii is None or not 0 <= ii < n:
            raise ValueError(f"initial node {i!r} is not a node id in 0..{n - 1}")
        init.add(ii)
    return TransitionSystem(
        moves=tuple(tuple(sorted(nodes | {i})) for i, nodes in enumerate(neigh)),
        labels=tuple(frozenset(lab) for lab in labels),
        initial=tuple(sorted(init)),
    )


def _integer(x) -> int | None:
    """x as an int if it is an integer (Python or numpy, not bool), else None."""
    if isinstance(x, bool):
        return None
    try:
        return operator.index(x)
    except TypeError:
        return None


class PathEncoder:
    """The machinery every DIS-PLAN encoding shares: paths, bounds, lemmas, solving.

    Subclasses add the specification: ``_extend_to(K)`` for what positions 0..K
    need (permanent), ``_bound_clauses(K, act)`` for bound K's own clauses,
    ``_loop_of(K, model)`` to decode and ``_loop_block(K, loop)`` to block a loop.
    """

    def __init__(
        self,
        adjacency: Sequence[Collection[int]],
        labels: Sequence[Collection[str]],
        initial: Collection[int],
        *,
        solver: str = DEFAULT_SOLVER,
        letters: Mapping[int, Collection[str]] | None = None,
    ) -> None:
        if not hasattr(SolverNames, solver):
            raise ValueError(f"unknown SAT solver {solver!r}")
        self.system = transition_system(adjacency, labels, initial)
        #: Steps whose letter is fixed by the start (x0's closed labels, and those of the positions
        #: the dynamics force) instead of read off the cell: a start on the corner of two regions.
        self.letters = {int(t): frozenset(v) for t, v in (letters or {}).items()}
        self.solver_name = solver
        self._pool = IDPool()
        self._solver: Solver | None = Solver(name=solver)
        self._clauses = 0
        self._lemmas = 0
        self._cells: list[tuple[int, ...]] = []  # step -> variables c_{t,0..N-1}
        self._more: list[int] = []  # step t -> G_t, "the bound is larger than t"
        self._act: dict[int, int] = {}  # bound -> activation literal
        self._cell_step: dict[int, int] = {}  # cell variable -> its step
        self._bound_size: dict[int, dict[str, int]] = {}
        self._calls = 0
        self._time = 0.0
        self._rng: random.Random | None = None
        self.top = self._new("true")
        self._solver.add_clause([self.top])
        self._clauses += 1

    # -- context manager ---------------------------------------------------------------

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Delete the SAT solver (idempotent)."""
        if self._solver is not None:
            self._solver.delete()
            self._solver = None

    # -- low level ----------------------------------------------------------------------

    def _new(self, *key) -> int:
        return self._pool.id(key)

    def _add(self, clause: Sequence[int]) -> None:
        """Add a clause, dropping false constants; a clause with a true constant is skipped."""
        if self._solver is None:
            raise ValueError("the encoder is closed")
        top = self.top
        if top in clause:
            return
        clause = [lit for lit in clause if lit != -top] or [-top]
        self._solver.add_clause(list(clause))
        self._clauses += 1

    def _exactly_one(self, lits: list[int]) -> None:
        self._add(lits)
        if len(lits) <= PAIRWISE_MAX:
            for a in range(len(lits)):
                for b in range(a + 1, len(lits)):
                    self._add([-lits[a], -lits[b]])
        else:
            for clause in CardEnc.atmost(lits, 1, vpool=self._pool, encoding=EncType.ladder).clauses:
                self._add(clause)

    # -- path ------------------------------------------------------------------------------

    def _ensure_step(self, t: int) -> None:
        """Create the cell variables and path constraints of steps up to t."""
        sysm = self.system
        while len(self._cells) <= t:
            s = len(self._cells)
            row = tuple(self._new("c", s, i) for i in range(sysm.size))
            self._cells.append(row)
            for v in row:
                self._cell_step[v] = s
            self._exactly_one(list(row))
            if s == 0:
                allowed = set(sysm.initial)
                for i, v in enumerate(row):
                    if i not in allowed:
                        self._add([-v])
            else:
                prev = self._cells[s - 1]
                for i, moves in enumerate(sysm.moves):
                    self._add([-prev[i]] + [row[j] for j in moves])
                    self._add([-row[i]] + [prev[j] for j in moves])  # symmetric moves: redundant, propagates
            more = self._new("more", s)
            self._more.append(more)
            if s > 0:
                self._add([-more, self._more[s - 1]])
            if self._rng is not None:
                self._solver.set_phases([v if self._rng.random() < 0.5 else -v for v in row])

    def _ensure_bound(self, bound: int) -> int:
        """Build everything bound K needs; return its activation literal."""
        if _integer(bound) is None or bound < 0:
            raise ValueError(f"a bound is an integer >= 0, got {bound!r}")
        bound = _integer(bound)
        act = self._act.get(bound)
        if act is not None:
            return act
        self._ensure_step(bound)
        self._extend_to(bound)
        act = self._new("act", bound)
        self._act[bound] = act
        self._add([-act, -self._more[bound]])
        if bound > 0:
            self._add([-act, self._more[bound - 1]])
        self._bound_clauses(bound, act)
        self._bound_size[bound] = {"variables": self._pool.top, "clauses": self._clauses}
        return act

    def _check_lits(self, lits: Sequence[int]) -> list[int]:
        out = []
        for lit in lits:
            v = _integer(lit)
            if v is None or v == 0 or abs(v) > self._pool.top:
                raise ValueError(f"{lit!r} is not a literal of this encoder")
            out.append(v)
        return out

    # -- public API ------------------------------------------------------------------------

    def cell_lit(self, step: int, cell: int) -> int:
        """The literal "c_step == cell" (steps are created on demand)."""
        s, c = _integer(step), _integer(cell)
        if s is None or s < 0:
            raise ValueError(f"a step is an integer >= 0, got {step!r}")
        if c is None or not 0 <= c < self.system.size:
            raise ValueError(f"cell {cell!r} is not a node id in 0..{self.system.size - 1}")
        self._ensure_step(s)
        return self._cells[s][c]

    def add_clause(self, lits: Sequence[int], *, bound: int | None = None) -> None:
        """Add a theory lemma.

        ``bound=None``: permanent.  A clause whose cell literals reach step m
        speaks of paths that have a step m, so it constrains bounds >= m only
        (it is guarded by ``G_{m-1}``); shorter bounds never see it.
        ``bound=K``: active only while solving bound K.
        """
        clause = self._check_lits(lits)
        if bound is None:
            last = max((self._cell_step.get(abs(lit), 0) for lit in clause), default=0)
            if last > 0:
                clause.append(-self._more[last - 1])
        else:
            clause.append(-self._ensure_bound(bound))
        self._add(clause)
        self._lemmas += 1

    def restrict_step(self, step: int, allowed: Collection[int]) -> None:
        """Allow only the cells ``allowed`` at ``step`` (permanent): a step whose position the dynamics force."""
        keep = {int(c) for c in allowed}
        for c in range(self.system.size):
            if c not in keep:
                self._add([-self.cell_lit(step, c)])

    def exists_longer(self, bound: int, *, deadline: float | None = None) -> bool:
        """Whether some path with a bound >= ``bound`` can still satisfy the permanent clauses.

        Assumes only ``G_{bound-1}`` ("the bound is at least ``bound``"): every
        ``act_K`` with ``K >= bound`` implies it, and it leaves every position
        after ``bound`` and every end condition free, so False proves that no
        bound >= ``bound`` has a model — with the path, the formula's
        recursion up to ``bound`` and every permanent lemma added so far.
        """
        self._ensure_bound(bound)
        assumptions = [self._more[bound - 1]] if bound > 0 else []
        if deadline is None:
            return bool(self._solver.solve(assumptions=assumptions))
        return self._solve_until(deadline, assumptions)

    def block(self, candidate: Candidate) -> None:
        """Exclude exactly this candidate (its cells and its loop, or its loop-freeness) at its bound."""
        k = candidate.bound
        act = self._ensure_bound(k)
        clause = [-act] + [-self.cell_lit(t, c) for t, c in enumerate(candidate.cells)]
        loop = self._loop_block(k, candidate.loop)
        if loop is None:  # this encoder has no such models: nothing to exclude
            return
        self._add(clause + loop)
        self._lemmas += 1

    def solve(self, bound: int, *, assumptions: Sequence[int] = (), deadline: float | None = None) -> Candidate | None:
        """A path of exactly this bound whose trace satisfies the formula, or None.

        ``deadline`` (a ``time.perf_counter()`` instant): the SAT call is
        interrupted then and :class:`~ltlplan.errors.TimeLimitReached` raised — an interrupted
        call has no answer.
        """
        act = self._ensure_bound(bound)
        extra = self._check_lits(assumptions)
        t0 = time.perf_counter()
        if deadline is None:
            ok = self._solver.solve(assumptions=[act] + extra)
        else:
            ok = self._solve_until(deadline, [act] + extra)
        self._time += time.perf_counter() - t0
        self._calls += 1
        if not ok:
            return None
        model = self._solver.get_model()
        cells = tuple(self._decode_cell(model, t) for t in range(bound + 1))
        return Candidate(cells, self._loop_of(bound, model))

    def _solve_until(self, deadline: float, assumptions: list[int]) -> bool:
        left = deadline - time.perf_counter()
        if left <= 0:
            raise TimeLimitReached("the time limit was reached before the SAT call", stage="sat")
        timer = threading.Timer(left, self._interrupt)
        timer.start()
        try:
            ok = self._solver.solve_limited(assumptions=assumptions, expect_interrupt=True)
        except NotImplementedError:  # a back end without limited solving: the deadline is checked between calls
            ok = self._solver.solve(assumptions=assumptions)
        finally:
            timer.cancel()
        if ok is None:
            self._solver.clear_interrupt()
            raise TimeLimitReached("the SAT call was interrupted at the time limit", stage="sat")
        return ok

    def _interrupt(self) -> None:
        try:
            self._solver.interrupt()
        except NotImplementedError:  # e.g. CaDiCaL in pysat: the call runs to its end
            pass

    def randomize(self, seed: int) -> None:
        """Give every cell variable (present and future) a random preferred polarity."""
        self._rng = random.Random(seed)
        for row in self._cells:
            self._solver.set_phases([v if self._rng.random() < 0.5 else -v for v in row])

    @property
    def stats(self) -> dict:
        """Sizes and effort: variables, clauses, lemmas, per-bound cumulative sizes, solve calls and time."""
        return {
            "solver": self.solver_name,
            "variables": self._pool.top,
            "clauses": self._clauses,
            "lemmas": self._lemmas,
            "steps": len(self._cells),
            "per_bound": {k: dict(v) for k, v in sorted(self._bound_size.items())},
            "solve_calls": self._calls,
            "solve_time_s": self._time,
        }

    # -- helpers for subclasses ------------------------------------------------------------

    def _decode_cell(self, model: list[int], t: int) -> int:
        for i, v in enumerate(self._cells[t]):
            if model[v - 1] > 0:
                return i
        raise AssertionError(f"no cell at step {t} in the model")  # exactly-one forbids this

    def _value(self, model: list[int], lit: int) -> bool:
        v = model[abs(lit) - 1] > 0
        return v if lit > 0 else not v

    def _extend_to(self, bound: int) -> None:
        raise NotImplementedError

    def _bound_clauses(self, bound: int, act: int) -> None:
        raise NotImplementedError

    def _loop_of(self, bound: int, model: list[int]) -> int | None:
        raise NotImplementedError

    def _loop_block(self, bound: int, loop: int | None) -> list[int] | None:
        """Literals that are false exactly when the model has this loop (None: impossible loop)."""
        raise NotImplementedError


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

    ``witnesses`` selects the shapes a model may take: ``"both"`` (any, the SAT
    solver picks; no preference), ``"lasso"`` or ``"loopfree"``.  Use as a context
    manager, or call :meth:`close`.
    """

    #: Atoms no cell carries, whose literal a subclass defines in :meth:`_derived_atom`
    #: (LTLf's "last position": :class:`ltlplan.discrete.ltlf.LtlfEncoder`).
    derived_atoms: frozenset[str] = frozenset()

    def __init__(
        self,
        adjacency: Sequence[Collection[int]],
        labels: Sequence[Collection[str]],
        initial: Collection[int],
        formula: Formula,
        *,
        solver: str = DEFAULT_SOLVER,
        witnesses: str = "both",
        letters: Mapping[int, Collection[str]] | None = None,
    ) -> None:
        if witnesses not in WITNESSES:
            raise ValueError(f"witnesses must be one of {', '.join(WITNESSES)}, got {witnesses!r}")
        if not isinstance(formula, Formula):
            raise ValueError(f"not a formula: {formula!r}")
        super().__init__(adjacency, labels, initial, solver=solver, letters=letters)
        self.formula = formula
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

    def loop_lit(self, bound: int, loop: int) -> int:
        """The literal "at this bound, the loop goes back to ``loop``" (false at every other bound)."""
        k, l = _integer(bound), _integer(loop)
        if k is None or l is None or not 0 <= l < k:
            raise ValueError(f"a loop index at bound {bound!r} is an integer in 0..bound-1, got {loop!r}")
        bound, loop = k, l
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


__all__ = ["Candidate", "BmcEncoder", "PathEncoder", "TransitionSystem", "transition_system", "DEFAULT_SOLVER", "WITNESSES"]
