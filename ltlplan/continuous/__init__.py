"""CON-PLAN: LP feasibility of a cell sequence, and counterexamples (lemmas) when it is infeasible.

::

    problem = ContinuousProblem.build(robot, cells)          # once per run (or the CellGraph of abstract())
    result = check(problem, cells_0_to_K, loop)               # LpResult: feasible, states, inputs
    lemmas = explain(problem, cells_0_to_K, loop, method="core")   # sound clauses over (step, cell)
    problem.set_deadline(time.perf_counter() + 10)   # later solves raise TimeLimitReached past it

See ``docs/design-continuous.md`` for the mathematics and the measurements.
"""

from ltlplan.continuous.backends import TimeLimitReached
from ltlplan.continuous.check import LpResult, check
from ltlplan.continuous.dynamics import Dynamics, reachable_box
from ltlplan.continuous.explain import METHODS, Explanation, earliest_infeasible_prefix, explain
from ltlplan.continuous.lemma import Lemma
from ltlplan.continuous.problem import OBJECTIVES, SOLVERS, ContinuousProblem, LpStats, default_margin, formulation_for
from ltlplan.continuous.seed import Sbar, SeedPrefix, sbar, seed_prefix, zeroprefix
from ltlplan.continuous.transitions import Transition, transition_rows

__all__ = [
    "ContinuousProblem", "Dynamics", "LpStats", "LpResult", "Lemma", "Explanation",
    "check", "explain", "earliest_infeasible_prefix", "sbar", "seed_prefix", "zeroprefix",
    "Sbar", "SeedPrefix", "Transition", "transition_rows", "reachable_box", "default_margin", "formulation_for",
    "METHODS", "SOLVERS", "OBJECTIVES", "TimeLimitReached",
]
