"""Benchmark peers: planners ltlplan is compared with, on the same instances and collision model.

* :func:`solve_milp` — a one-shot MILP over the convex cells (LTL OPT style), HiGHS;
* :func:`solve_ompl` — OMPL's kinodynamic RRT, SST, KPIECE1 and EST (optional ``ompl``).

Both return a :class:`PeerResult` whose trajectory, if any, has passed
:func:`check_reach` on the world's exact predicates.
"""

from benchmarks.peers.milp import solve_milp
from benchmarks.peers.ompl_planners import PLANNERS, available_planners, solve_ompl
from benchmarks.peers.problem import PeerResult, simulate
from benchmarks.peers.verify import check_reach

__all__ = ["PLANNERS", "PeerResult", "available_planners", "check_reach", "simulate", "solve_milp", "solve_ompl"]
