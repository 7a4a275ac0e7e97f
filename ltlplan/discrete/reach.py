"""The direct reach-avoid encoding (the seed's Sec. IV), generalised to ``stay U goal``.

The seed encodes reach-avoid as ``ρ_0 = ρ̄ ∧ ρ_{L+1} ∈ Goal ∧ ⋀_t ρ_t ∈ N(ρ_{t-1})``.
This module does the same for the formulas :func:`reach_avoid_form` recognises,
with the bounded (loop-free) semantics of :func:`ltlplan.spec.holds_finite`, so
that its models at bound K are those loop-free models of
:class:`~ltlplan.discrete.bmc.BmcEncoder` that end in the goal:

    stay U goal  holds on  w_0 .. w_K   iff   ∃ j ≤ K: goal(w_j) ∧ ∀ t < j: stay(w_t).

Recognised formulas (exactly these shapes, with P and Q *propositional*: built from
atoms, ``true``/``false``, ``! & | xor -> <->`` only):

* ``F Q``      — stay = true, goal = Q;
* ``P U Q``    — stay = P, goal = Q (so ``!a U g`` and ``(!a & !b) U g`` as in the seed).

Encoding.  With S the cells whose labels satisfy P and T those satisfying Q, a
variable ``done_t`` ("the goal has been reached at some step <= t") is defined
forward, so it is the same at every bound::

    done_t ↔ done_{t-1} ∨ ⋁_{i ∈ T} c_{t,i}         (done_{-1} = ⊥)
    ¬done_t → ⋁_{i ∈ S} c_{t,i}                      (before the goal, stay in S)

on top of the path clauses of :class:`~ltlplan.discrete.bmc.PathEncoder`.  Bound K
then asks, as the seed's ``ρ_{L+1} ∈ Goal``, for a path that *ends* in the goal::

    act_K → ⋁_{i ∈ T} c_{K,i}                        (hence done_K)

This keeps exactly the satisfiable bounds of the BMC encoding (a model of
``P U Q`` that meets Q at j < K can stay put there), while dropping the models
that wander off after the goal.  With ``first_visit=True`` bound K asks for the
goal *first* reached at step K (``act_K → ¬done_{K-1}``): fewer candidates still,
and complete for a search that solves bounds in increasing order and whose
feasibility check is prefix-closed (a feasible plan that meets the goal at j < K
has a feasible prefix of bound j, found earlier) — but then every bound K > 0 is
unsatisfiable when all start cells are goals.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass

from ltlplan.discrete.incremental import PathEncoder
from ltlplan.spec.formula import (
    TRUE,
    And,
    Atom,
    Constant,
    Equiv,
    Eventually,
    Formula,
    Implies,
    Not,
    Or,
    Until,
    Xor,
)

_BOOLEAN = (Constant, Atom, Not, And, Or, Xor, Implies, Equiv)


@dataclass(frozen=True)
class ReachAvoid:
    """A reach-avoid mission ``stay U goal``: stay and goal are propositional formulas."""

    stay: Formula
    goal: Formula

    def stay_cells(self, labels: Sequence[Collection[str]]) -> frozenset[int]:
        """The cells whose labels satisfy ``stay``."""
        return frozenset(i for i, lab in enumerate(labels) if holds_now(self.stay, lab))

    def goal_cells(self, labels: Sequence[Collection[str]]) -> frozenset[int]:
        """The cells whose labels satisfy ``goal``."""
        return frozenset(i for i, lab in enumerate(labels) if holds_now(self.goal, lab))


def is_propositional(f: Formula) -> bool:
    """Whether f has no temporal operator."""
    return isinstance(f, _BOOLEAN) and all(is_propositional(c) for c in f.children())


def holds_now(f: Formula, label: Collection[str]) -> bool:
    """The truth of a propositional formula on one label set."""
    if isinstance(f, Constant):
        return f.value
    if isinstance(f, Atom):
        return f.name in label
    if isinstance(f, Not):
        return not holds_now(f.arg, label)
    if not isinstance(f, _BOOLEAN):
        raise ValueError(f"not a propositional formula: {f}")
    a, b = holds_now(f.left, label), holds_now(f.right, label)
    if isinstance(f, And):
        return a and b
    if isinstance(f, Or):
        return a or b
    if isinstance(f, Xor):
        return a != b
    if isinstance(f, Implies):
        return (not a) or b
    return a == b  # Equiv


def reach_avoid_form(formula: Formula) -> ReachAvoid | None:
    """``F Q`` → (true, Q); ``P U Q`` → (P, Q), for propositional P, Q; anything else → None."""
    if isinstance(formula, Eventually) and is_propositional(formula.arg):
        return ReachAvoid(stay=TRUE, goal=formula.arg)
    if isinstance(formula, Until) and is_propositional(formula.left) and is_propositional(formula.right):
        return ReachAvoid(stay=formula.left, goal=formula.right)
    return None


class ReachEncoder(PathEncoder):
    """Loop-free paths satisfying a reach-avoid formula and ending in the goal, with the API of :class:`BmcEncoder`.

    ``first_visit=True``: the goal is first reached at the last step (see the module docstring).
    Models are loop-free only, so :meth:`loop_lit` is the constant false literal
    and every decoded :class:`Candidate` has ``loop = None``; ``witnesses`` may be
    ``"both"`` or ``"loopfree"`` (the same thing here).  The graph,
    ``formula`` and the ``options`` (``solver``, ``letters``) are those of
    :class:`~ltlplan.discrete.incremental.PathEncoder`.

    ``stay=True``: the plan ends where the robot can stay.  Bound K (>= 1)
    then asks for ``c_{K-1} = c_K`` in the goal and decodes the lasso with loop
    ``K-1``: the robot holds still in its last cell (``x_K = x_{K-1}``, an
    equilibrium reached by an admissible input), and the run is infinite.  Its
    word ``w_0 .. w_{K-1} w_{K-1} …`` satisfies ``stay U goal`` iff the
    loop-free word does, so the models are those of the loop-free encoding
    with one more step that repeats the last cell.
    """

    def __init__(self, adjacency, labels, initial, formula: Formula, *, witnesses: str = "both",
                 first_visit: bool = False, stay: bool = False, **options) -> None:
        form = reach_avoid_form(formula) if isinstance(formula, Formula) else None
        if form is None:
            raise ValueError(f"not a reach-avoid formula (F goal or stay U goal, propositional parts): {formula}")
        if witnesses not in ("both", "loopfree"):
            raise ValueError(f"the reach-avoid encoding has loop-free witnesses only; witnesses={witnesses!r}")
        super().__init__(adjacency, labels, initial, formula, **options)
        self.form = form
        self.witnesses = witnesses
        self.first_visit = bool(first_visit)
        self.stay = bool(stay)
        self._stay = sorted(form.stay_cells(self.system.labels))
        self._goal = sorted(form.goal_cells(self.system.labels))
        self._done: list[int] = []

    def _extend_to(self, bound: int) -> None:
        while len(self._done) <= bound:
            t = len(self._done)
            self._ensure_step(t)
            row = self._cells[t]
            done = self._new("done", t)
            before = self._done[t - 1] if t > 0 else -self.top
            self._done.append(done)
            self._add([-before, done])
            if t in self.letters:  # the letter is fixed by the start, not read off the cell
                letter = self.letters[t]
                if holds_now(self.form.goal, letter):
                    self._add([done])
                else:
                    self._add([-done, before])
                if not holds_now(self.form.stay, letter):
                    self._add([done])
                continue
            self._add([-done, before] + [row[i] for i in self._goal])
            for i in self._goal:
                self._add([-row[i], done])
            self._add([done] + [row[i] for i in self._stay])

    def _bound_clauses(self, bound: int, act: int) -> None:
        self._add([-act] + [self._cells[bound][i] for i in self._goal])
        if self.first_visit and bound > 0:
            self._add([-act, -self._done[bound - 1]])
        if self.stay:
            if bound == 0:  # nothing to repeat: the stay needs a step
                self._add([-act])
                return
            for a, b in zip(self._cells[bound - 1], self._cells[bound]):
                self._add([-act, -a, b])

    def _loop_lit(self, bound: int, loop: int) -> int:
        # "bound K with loop l" is act_K for the stay l = K-1, and impossible otherwise
        return self._ensure_bound(bound) if self.stay and loop == bound - 1 else -self.top

    def _loop_of(self, bound: int, model: list[int]) -> int | None:
        return bound - 1 if self.stay else None

    def _loop_block(self, bound: int, loop: int | None) -> list[int] | None:
        if self.stay:
            return [] if loop == bound - 1 else None
        return [] if loop is None else None


__all__ = ["ReachAvoid", "ReachEncoder", "reach_avoid_form", "is_propositional", "holds_now"]
