"""The planner loop (lazy SMT), plan verification and plan files."""

from ltlplan.planner.plan import SAT, STATUSES, UNKNOWN, UNSAT, Dynamics, Plan, Status, load_plan, save_plan
from ltlplan.planner.search import DEFAULT_EXPLAIN, EXPLAIN_METHODS, plan
from ltlplan.planner.stats import PlanStats
from ltlplan.planner.verify import Verdict, verify_plan

__all__ = [
    "Plan", "Dynamics", "PlanStats", "Status", "plan", "verify_plan", "Verdict", "load_plan", "save_plan",
    "SAT", "UNSAT", "UNKNOWN", "STATUSES", "EXPLAIN_METHODS", "DEFAULT_EXPLAIN",
]
