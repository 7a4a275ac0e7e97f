"""The incremental SAT machinery every DIS-PLAN encoding shares: paths, bounds, lemmas, solving.

:class:`PathEncoder` keeps one SAT solver for a whole search over bounds
(Heljanko, Junttila, Latvala, CAV 2005): every variable except the few
*bound-K* ones is shared by all bounds, and the bound-K clauses are guarded by
an activation literal ``act_K`` assumed only while solving K.

Path (permanent, per step t)::

    exactly one of c_{t,0} .. c_{t,N-1}            (ALO clause + AMO, pairwise or ladder)
    c_{t,i} → ⋁_{j ∈ adj(i) ∪ {i}} c_{t+1,j}       (moves; and the mirror image backwards)
    ¬c_{0,i}                 for i ∉ initial

Bound counter: ``G_t`` reads "the bound is larger than t", ``G_t → G_{t-1}``;
``act_K → G_{K-1} ∧ ¬G_K``, so at most one ``act_K`` can be true.  A theory
lemma whose cell literals reach step m is guarded by ``G_{m-1}``: it speaks
only of paths that have a step m.

The specification is the subclass's: :class:`~ltlplan.discrete.bmc.BmcEncoder`
(any LTL formula), :class:`~ltlplan.discrete.reach.ReachEncoder` (reach-avoid),
:class:`~ltlplan.discrete.ltlf.LtlfEncoder` (LTLf).
"""

from __future__ import annotations

import math
import random
import threading
import time
from collections.abc import Collection, Mapping, Sequence

from pysat.card import CardEnc, EncType
from pysat.formula import IDPool
from pysat.solvers import Solver, SolverNames

from ltlplan.discrete.paths import Candidate, as_integer, check_loop, transition_system
from ltlplan.errors import TimeLimitReached
from ltlplan.options import StoppedIn
from ltlplan.spec.formula import Formula

#: The SAT back end used unless told otherwise (measured in docs/design-discrete.md).
DEFAULT_SOLVER = "glucose4"
#: Up to this many cells, at-most-one is pairwise (no auxiliary variables); above, a ladder.
PAIRWISE_MAX = 6


class PathEncoder:
    """Paths of the cell graph in one incremental SAT solver, for a formula a subclass encodes.

    ``adjacency``, ``labels``, ``initial``: the graph (:func:`~ltlplan.discrete.paths.transition_system`);
    ``formula``: the specification; ``solver``: a pysat solver name;
    ``letters``: steps whose letter is fixed instead of read off the cell.
    Subclasses add the specification: ``_extend_to(K)`` for what positions 0..K
    need (permanent), ``_bound_clauses(K, act)`` for bound K's own clauses,
    ``_loop_of(K, model)`` to decode, ``_loop_block(K, loop)`` to block a loop
    and ``_loop_lit(K, l)`` for :meth:`loop_lit`.  Use as a context manager, or
    call :meth:`close`.
    """

    def __init__(
        self,
        adjacency: Sequence[Collection[int]],
        labels: Sequence[Collection[str]],
        initial: Collection[int],
        formula: Formula,
        *,
        solver: str = DEFAULT_SOLVER,
        letters: Mapping[int, Collection[str]] | None = None,
    ) -> None:
        if not hasattr(SolverNames, solver):
            raise ValueError(f"unknown SAT solver {solver!r}")
        if not isinstance(formula, Formula):
            raise ValueError(f"not a formula: {formula!r}")
        self.system = transition_system(adjacency, labels, initial)
        self.formula = formula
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
            row = self._row(s)
            self._cells.append(row)
            for v in row:
                if abs(v) != self.top:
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
                self._solver.set_phases([v if self._rng.random() < 0.5 else -v for v in row if abs(v) != self.top])

    def _row(self, s: int) -> tuple[int, ...]:
        """The cell literals of step s: a new variable per cell (a subclass may put constants ``±top``)."""
        return tuple(self._new("c", s, i) for i in range(self.system.size))

    def _ensure_bound(self, bound: int) -> int:
        """Build everything bound K needs; return its activation literal."""
        if as_integer(bound) is None or bound < 0:
            raise ValueError(f"a bound is an integer >= 0, got {bound!r}")
        bound = as_integer(bound)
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
            v = as_integer(lit)
            if v is None or v == 0 or abs(v) > self._pool.top:
                raise ValueError(f"{lit!r} is not a literal of this encoder")
            out.append(v)
        return out

    # -- public API ------------------------------------------------------------------------

    def cell_lit(self, step: int, cell: int) -> int:
        """The literal "c_step == cell" (steps are created on demand)."""
        s, c = as_integer(step), as_integer(cell)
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

    def loop_lit(self, bound: int, loop: int) -> int:
        """The literal "at this bound, the loop goes back to ``loop``" (false at every other bound)."""
        return self._loop_lit(*check_loop(bound, loop))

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
            raise TimeLimitReached("the time limit was reached before the SAT call", stage=StoppedIn.SAT)
        if not math.isfinite(left):  # timeout=inf: no timer (threading.Timer(inf) dies in its thread)
            return bool(self._solver.solve(assumptions=assumptions))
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
            raise TimeLimitReached("the SAT call was interrupted at the time limit", stage=StoppedIn.SAT)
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
            self._solver.set_phases([v if self._rng.random() < 0.5 else -v for v in row if abs(v) != self.top])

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
            if self._value(model, v):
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

    def _loop_lit(self, bound: int, loop: int) -> int:
        """:meth:`loop_lit` for a checked loop index ``0 <= loop < bound``."""
        raise NotImplementedError


__all__ = ["PathEncoder", "DEFAULT_SOLVER", "PAIRWISE_MAX"]
