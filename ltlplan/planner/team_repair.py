"""Prioritized repair: one robot planned again against the fixed runs of the robots before it.

When no start delay keeps robot k clear of the robots planned before it
(:func:`ltlplan.planner.team.schedule`), :func:`repair` plans robot k's part
again with the earlier robots' runs as moving obstacles: robot k's cells are
free, the earlier robots' samples and control points are constants, and on
every step where robot k may come near robot j the rows
``n_σᵀ (q_k − p_j) ≥ d`` at the three control points keep it on a side σ that
SAT chooses.

Why the joint machinery and not a new encoder: the earlier robots *are* robots
of a :class:`~ltlplan.discrete.team.TeamEncoder`, each with a graph of its own
samples (:func:`run_graph`: one node per sample of its run, the node's
"vertices" the control points of the pieces at it, so its position at the
sample lies in their hull), fixed to the node of each step (the encoder's
``fixed``: unit clauses, and no separation clauses for the other nodes),
and their LP columns are replaced by their states
(:func:`~ltlplan.planner.team_joint.coupled_lp`'s ``pinned``).  The geometry
is then exact in time: robot k's cell a is near robot j at step t only when a
comes within d of where j is then, and the sides a cell can keep are judged
against those points, so a robot far away needs no side at all.  Side
variables exist only for the pairs (j, k).  So the candidate search, the
robot's own LP lemmas (:func:`~ltlplan.continuous.explain`), the coupled LP's
prefix lemmas (:func:`~ltlplan.planner.team_joint.separation_lemma`) and the
verification are the joint search's own code (:func:`~ltlplan.planner.team_joint.decide`),
with its soundness arguments: every clause learned is a consequence of the
pinned runs, robot k's dynamics and the separation, and every answer is
judged by :func:`~ltlplan.verify.team.verify_team_plan`.

Horizons: the earlier robots' runs continue after their samples
(:func:`~ltlplan.planner.team_runs.continued`), so at bound K the team's loop
may only go back to an l at or after each earlier robot's loop start l_j with
``K − l`` a multiple of its period p_j (a robot at rest has p_j = 1 after
:func:`~ltlplan.planner.team_runs.settled`); the other loop literals are
false.  Robots without a loop (free ends, LTLf) are not repaired.  The bounds
tried start at the larger of robot k's own first plan's bound and the earliest
bound with an allowed loop, and go :data:`REPAIR_EXTRA` beyond it: a repair is
a fast first mode, not a complete search (the joint search is that).  At each
bound K robot k first keeps its own plan's cells, started K − K_own samples
late in its start cell (SAT assumptions: only the sides and the timing within
the cells change, the LP moves it aside or holds it back), and only when no
bound allows that, any cells: a
conflict is usually passing someone in a shared cell, and a search over all
cell paths pays an LP refutation for each path its dynamics cannot follow.
"""

from __future__ import annotations

import functools
import time

import numpy as np

from ltlplan.abstraction.graph import abstract
from ltlplan.discrete.team import Geometry, TeamEncoder, cell_geometry, robot_graph
from ltlplan.errors import SolverError, TimeLimitReached
from ltlplan.planner.emptiness import letters_of
from ltlplan.planner.team_joint import Tally, decide, setup
from ltlplan.planner.team_runs import continued, continued_index
from ltlplan.plans import Plan, TeamPlan
from ltlplan.spec.formula import Formula
from ltlplan.world.paths import control_points

#: How many bounds beyond its first bound a repair tries.
REPAIR_EXTRA = 20
#: How far (metres) a sample may lie outside the cell its plan names and still count as in it.
CELL_TOLERANCE = 1e-6


def loop_allowed(pinned: dict[str, Plan], K: int, l: int) -> bool:
    """Whether the team's loop at bound K may go back to l: every pinned run repeats from l to K."""
    return all(l >= p.loop and (K - l) % (p.horizon - p.loop) == 0 for p in pinned.values())


def first_bound(pinned: dict[str, Plan], start: int) -> int:
    """The least bound >= ``start`` with an allowed loop (:func:`loop_allowed`)."""
    K = max(1, start)
    while not any(loop_allowed(pinned, K, l) for l in range(K)):
        K += 1
    return K


def node_of(p: Plan, t: int) -> int:
    """The node of :func:`run_graph` that ``p``'s continued run is at on step t (sample K is the loop's node)."""
    i = continued_index(p, t)
    return p.loop if p.loop is not None and i == p.horizon else i


def run_graph(p: Plan, robot) -> tuple[tuple, list[np.ndarray]]:
    """A pinned run as a cell graph: (adjacency, vertices) with one node per sample 0..K-1 (a lasso's K is its l).

    Node n's vertices are the control points of the pieces that start or end at a sample of node n, so the run's
    position there is in their hull, and its pieces lie in the hull of two consecutive nodes' vertices.
    """
    span = p.horizon + (p.horizon - p.loop) + 1
    X, _ = continued(p, robot, span)
    points: dict[int, list] = {}
    moves: dict[int, set] = {}
    for t in range(span):
        a, b = node_of(p, t), node_of(p, t + 1)
        ctrl = control_points(robot, X, t)
        points.setdefault(a, []).extend(ctrl)
        points.setdefault(b, []).extend(ctrl)
        if a != b:
            moves.setdefault(a, set()).add(b)
            moves.setdefault(b, set()).add(a)
    nodes = range(max(points) + 1)
    return (tuple(tuple(sorted(moves.get(n, ()))) for n in nodes),
            [np.unique(np.asarray(points[n], float), axis=0) for n in nodes])


def pair_geometry(runs: dict[str, list[np.ndarray]], cells: list[np.ndarray], name: str, d: float,
                  dim: int) -> Geometry:
    """The separation :class:`~ltlplan.discrete.team.Geometry` of the pairs (j, ``name``), j the pinned robots.

    ``runs[j]``: the vertices of robot j's :func:`run_graph` nodes; ``cells``: robot ``name``'s cells' vertices.
    No other pair gets side variables.
    """
    near, sides, apart, num = {}, {}, {}, 0
    for j, nodes in runs.items():
        g = cell_geometry([j, name], {j: nodes, name: cells}, d, dim)
        num = g.num_sides
        near[(j, name)], sides[(j, name)], apart[(j, name)] = g.near[(j, name)], g.sides[(j, name)], g.apart[(j, name)]
    return Geometry(near, sides, apart, num, {})


def in_cells(plan: Plan, graph, robot) -> bool:
    """Whether ``plan``'s cells are cells of ``graph`` that hold its samples (then they can be assumed)."""
    if len(plan.cells) != plan.horizon + 1:
        return False
    X = np.asarray(plan.states, float)[:, list(robot.position)]
    for x, c in zip(X, plan.cells):
        if not 0 <= c < len(graph.cells):
            return False
        cell = graph.cells[c]
        if np.any(np.asarray(cell.A, float) @ x > np.asarray(cell.b, float) + CELL_TOLERANCE):
            return False
    return True


def own_cells(enc: TeamEncoder, name: str, own: Plan, K: int) -> tuple[int, ...]:
    """The literals "robot ``name`` is in its own plan's cell" for the samples 0..K, the plan started K − K_own late.

    Started late: the robot stays in its start cell for the first ``K − own.horizon`` samples (at a bound below
    its own plan's, the plan continued), then follows its own plan's cells (continued to K).
    """
    late = max(0, K - own.horizon)
    cells = [own.cells[0] if t < late else own.cells[continued_index(own, t - late)] for t in range(K + 1)]
    return tuple(enc.robot_cell_lit(name, t, c) for t, c in enumerate(cells))


def repair(world, name: str, part: Formula, pinned: dict[str, Plan], own: Plan, *, check: Formula, spec: str,
           samples_only: bool, explain_method: str, deadline: float, tally: Tally,
           graphs: dict | None = None) -> TeamPlan | None:
    """Robot ``name``'s part planned against the ``pinned`` robots' runs (module docstring): a verified team plan.

    ``world``: the team of the pinned robots and ``name``; ``part``: robot ``name``'s conjuncts (``name.r``
    atoms); ``own``: robot ``name``'s own plan (its bound is the first tried); ``deadline``: when to give up (a
    ``time.perf_counter()`` instant); ``check``: the formula the team plan must pass (every robot's conjuncts);
    ``graphs``: a cache of the robots' cell graphs (filled here).  The ``pinned`` plans must be lassos.  None
    when no plan was found by the last bound, the deadline or an LP failure (the counts are in ``tally``).
    """
    graphs = {} if graphs is None else graphs
    if name not in graphs:
        graphs[name] = abstract(world.view(name))
    me = setup(world, name, part, samples_only=samples_only, deadline=deadline, graph=graphs[name])
    runs = {n: run_graph(p, world.robots[n]) for n, p in pinned.items()}
    lists = {n: robot_graph(adjacency, [()] * len(vertices), (0,)) for n, (adjacency, vertices) in runs.items()}
    lists[name] = robot_graph(me.graph.adjacency, letters_of(me.graph.labels, me.regions), me.initial)
    geometry = pair_geometry({n: vertices for n, (_, vertices) in runs.items()},
                             [np.asarray(c.vertices, float) for c in me.graph.cells], name, world.separation,
                             world.dim) if world.separation > 0 else None
    fits = in_cells(own, me.graph, world.robots[name])
    lo = first_bound(pinned, own.horizon)
    try:
        fixed = {n: functools.partial(node_of, p) for n, p in pinned.items()}
        with TeamEncoder(lists, part, geometry=geometry, fixed=fixed) as enc:
            for t, allowed in me.forced.items():
                for c in set(range(len(me.graph.cells))) - set(allowed):
                    enc.add_clause([-enc.robot_cell_lit(name, t, c)])
            closed: set[int] = set()
            # robot name's own cells (started late) at every bound first: only the sides and the timing in
            # them change; then any cells, each bound again
            for own_first in ((True, False) if fits else (False,)):
                for K in range(lo, lo + REPAIR_EXTRA + 1):
                    if time.perf_counter() > deadline:
                        return None
                    allowed = [l for l in range(K) if loop_allowed(pinned, K, l)]
                    if not allowed:
                        continue
                    if K not in closed:
                        for l in sorted(set(range(K)) - set(allowed)):
                            enc.add_clause([-enc.loop_lit(K, l)])
                        closed.add(K)
                    tally.lemmas += me.store.extend_to(enc.robot(name), K)
                    runs = {n: continued(p, world.robots[n], K) for n, p in pinned.items()}
                    plan = decide(world, {name: me}, enc, check, K, tally, spec=spec, semantics="ltl",
                                  samples_only=samples_only, explain_method=explain_method, deadline=deadline,
                                  pinned=runs, assumptions=own_cells(enc, name, own, K) if own_first else ())
                    if plan is not None:
                        return plan
    except (TimeLimitReached, SolverError):
        return None
    return None


__all__ = ["repair", "loop_allowed", "first_bound", "run_graph", "node_of", "pair_geometry", "REPAIR_EXTRA"]
