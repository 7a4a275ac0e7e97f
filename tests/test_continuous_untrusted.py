"""No shift-invariant lemma rests on a free-start verdict that needed the solver's fallbacks."""

from __future__ import annotations

import dataclasses

from ltlplan.continuous import check, explain
from ltlplan.continuous import backends

from tests.support.lemma_worlds import make_problem


def test_fallback_infeasibility_of_a_free_start_is_not_believed(monkeypatch):
    # The speed-limited corridor has a shift-invariant core.  Make every "infeasible" come out
    # of the fallback chain (primal simplex, then IPM): free-start verdicts are then not
    # believed, so every lemma keeps x0 -- and is still a real core from x0.
    cells = (0, 0, 0, 0, 1, 2)
    problem, _ = make_problem("corridor", 2, 1.0, 2.0, (0.5, 0.5), (0, 0), 1.0, False, "sparse")
    (trusted,) = explain(problem, cells, method="core")
    assert trusted.shiftable

    real = backends.HighsSession.solve

    def solve(self, *args, **kw):
        out = real(self, *args, **kw)
        return out if out.feasible else dataclasses.replace(out, retries=("primal", "ipm"))

    monkeypatch.setattr(backends.HighsSession, "solve", solve)
    problem, _ = make_problem("corridor", 2, 1.0, 2.0, (0.5, 0.5), (0, 0), 1.0, False, "sparse")
    assert not check(problem, cells).feasible  # a candidate's own LP (with x0) is still believed
    lemmas = explain(problem, cells, method="dilate")
    assert lemmas and not any(lemma.shiftable for lemma in lemmas)
    assert problem.stats.events.get("free_start_untrusted", 0) >= 1


def test_a_capped_free_start_solve_is_undecided_and_believed_feasible(monkeypatch):
    import highspy

    cells = (0, 0, 0, 0, 1, 2)

    def capped(self, deadline):
        self.h.run()  # run it, but report that the iteration cap stopped it
        return highspy.HighsModelStatus.kIterationLimit

    monkeypatch.setattr(backends.HighsSession, "_capped_run", capped)
    problem, _ = make_problem("corridor", 2, 1.0, 2.0, (0.5, 0.5), (0, 0), 1.0, False, "sparse")
    lemmas = explain(problem, cells, method="dilate")
    assert lemmas and not any(lemma.shiftable for lemma in lemmas)
    assert problem.stats.events.get("free_start_untrusted", 0) >= 1
