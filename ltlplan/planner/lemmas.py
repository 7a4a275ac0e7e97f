"""The theory lemmas of a run and where each one holds: :class:`LemmaStore`.

CON-PLAN's counterexamples (:class:`~ltlplan.continuous.lemma.Lemma`) are
clauses over ``(step, cell)`` literals.  The store adds each to DIS-PLAN's
incremental encoder at every place it is sound — its own steps, every time
shift, or its bound and loop only — and, as the bound grows, the instances
that the new bound makes fit.
"""

from __future__ import annotations


class LemmaStore:
    """The theory lemmas of a run, and the arithmetic of where each one holds.

    A lemma (:class:`~ltlplan.continuous.lemma.Lemma`) is the clause "not all
    of these ``(step, cell)`` literals".  Where it holds:

    * anchored (uses ``x_0``), no closure: at every bound, at its own steps —
      one permanent clause;
    * shift-invariant (no ``x_0``), no closure: at every shift ``s`` with
      ``min step + s >= 0`` — the clause for each shift that fits the bound,
      and at every new bound the shift whose last step is the new last step;
    * closure (uses ``x_K = x_l``): at its bound and loop only, guarded by the
      bound's activation and the loop literal; when shift-invariant too, at
      every later bound ``K' = K + s`` with loop ``l + s``.
    """

    def __init__(self) -> None:
        self.shiftable: list[list] = []  # [literals, the largest last step instantiated]
        self.closures: list[list] = []  # [shift-invariant closure lemma, bounds it was added at]
        self.count = 0
        self.closure_shifted = 0
        self._anchored: list = []

    def learn(self, enc, lemma, K: int) -> int:
        """Add ``lemma`` (learned at bound ``K``) to the encoder; return the number of clauses added."""
        self.count += 1
        lits = tuple(lemma.literals)
        if lemma.loop is not None:
            enc.add_clause(_shift_clause(enc, lits, 0) + [-enc.loop_lit(K, lemma.loop)], bound=K)
            if lemma.shiftable:
                self.closures.append([lemma, {K}])
            return 1
        if not lemma.shiftable:
            self._anchored.append(lits)
            enc.add_clause(_shift_clause(enc, lits, 0))
            return 1
        entry = [lits, max(t for t, _ in lits) - 1]
        self.shiftable.append(entry)
        return self._instantiate(enc, entry, K)

    def _instantiate(self, enc, entry, K: int) -> int:
        """Add the shifts of a shift-invariant lemma whose last step is new and at most K."""
        lits, done = entry
        lo, hi = min(t for t, _ in lits), max(t for t, _ in lits)
        first = max(done + 1, hi - lo)  # the last step of the shift s = -lo
        for end in range(first, K + 1):
            enc.add_clause(_shift_clause(enc, lits, end - hi))
        entry[1] = max(done, K)
        return max(0, K + 1 - first)

    def extend_to(self, enc, K: int) -> int:
        """Add what bound ``K`` needs and has not got yet (bounds may come in any order); return the clauses added."""
        added = sum(self._instantiate(enc, entry, K) for entry in self.shiftable)
        for entry in self.closures:  # bound K' with loop l' holds at K with loop K - K' + l', cells shifted alike
            lemma, bounds = entry
            if K in bounds or not lemma.shifts(K):  # Lemma.shifts: the one shift at K, if its steps and loop fit
                continue
            s = K - lemma.bound
            enc.add_clause(_shift_clause(enc, lemma.literals, s) + [-enc.loop_lit(K, lemma.loop + s)], bound=K)
            bounds.add(K)
            added += 1
            self.closure_shifted += 1
        return added

    def describe(self, cells, limit: int = 5) -> list[str]:
        """A few lemmas in words, the anchored ones (about the first moves from x0) first."""
        out = []
        for lits in (self._anchored + [lits for lits, _ in self.shiftable])[:limit]:
            out.append(" & ".join(f"step {t} in cell {c}" + (f" {sorted(cells[c].labels)}" if cells[c].labels else "")
                                  for t, c in lits) + " is infeasible" + ("" if lits in self._anchored else " (at any time)"))
        more = self.count - len(out)
        if more > 0:
            out.append(f"... and {more} more")
        return out


def _shift_clause(enc, lits, s: int) -> list[int]:
    """The clause "not all of ``lits`` shifted by ``s``" (every step ``t + s`` is >= 0 at the callers)."""
    return [-enc.cell_lit(t + s, c) for t, c in lits]

