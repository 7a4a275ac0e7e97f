"""Prioritized repair: one robot planned again against the fixed runs of the robots before it.

When no start delay keeps robot k clear of the robots planned before it
(:func:`ltlplan.planner.team.schedule`), :func:`repair` plans robot k's part
again with the earlier robots' runs as moving obstacles: robot k's cells are
free, the earlier robots' samples and control points are constants, and on
every step where robot k may come near robot j the rows
``n_σᵀ (q_k − p_j) ≥ d`` at the three control points keep it on a side σ that
SAT chooses.

Why the joint machinery and not a new encoder: the earlier robots *are* robots
of a :class:`~ltlplan.discrete.team.TeamEncoder` whose cells are pinned by unit
clauses to their runs' cells (the cells their plans were planned in, so every
step is a move of their graph), and whose LP columns are replaced by their
states (:func:`~ltlplan.planner.team_joint.coupled_lp`'s ``pinned``).  Side
variables exist only for the pairs (j, k): the encoder's geometry is built for
those pairs alone, over the cells robot j visits.  So the candidate search, the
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
a fast first mode, not a complete search (the joint search is that).
"""

from __future__ import annotations

import itertools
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

#: How many bounds beyond its first bound a repair tries.
REPAIR_EXTRA = 20
#: How far (metres) a pinned robot's sample may lie outside the cell its plan names and still be pinned there.
PIN_TOLERANCE = 1e-6


def loop_allowed(pinned: dict[str, Plan], K: int, l: int) -> bool:
    """Whether the team's loop at bound K may go back to l: every pinned run repeats from l to K."""
    return all(l >= p.loop and (K - l) % (p.horizon - p.loop) == 0 for p in pinned.values())


def first_bound(pinned: dict[str, Plan], start: int) -> int:
    """The least bound >= ``start`` with an allowed loop (:func:`loop_allowed`)."""
    K = max(1, start)
    while not any(loop_allowed(pinned, K, l) for l in range(K)):
        K += 1
    return K


def pinnable(plan: Plan, graph, robot) -> bool:
    """Whether ``plan``'s cells are cells of ``graph`` holding its samples (then its cells can be pinned)."""
    if plan.loop is None or len(plan.cells) != plan.horizon + 1:
        return False
    X = np.asarray(plan.states, float)[:, list(robot.position)]
    for x, c in zip(X, plan.cells):
        if not 0 <= c < len(graph.cells):
            return False
        cell = graph.cells[c]
        if np.any(np.asarray(cell.A, float) @ x > np.asarray(cell.b, float) + PIN_TOLERANCE):
            return False
    return True


def pair_geometry(graphs: dict, visited: dict[str, list[int]], name: str, d: float, dim: int) -> Geometry:
    """The separation :class:`~ltlplan.discrete.team.Geometry` of the pairs (j, ``name``), j the pinned robots.

    Robot j's part is computed over the cells it visits only (its cells are pinned), then mapped back to its cell
    ids; no other pair gets side variables.
    """
    near, sides, apart = {}, {}, {}
    num = None
    mine = [np.asarray(c.vertices, float) for c in graphs[name].cells]
    for j, cells in visited.items():
        theirs = [np.asarray(graphs[j].cells[c].vertices, float) for c in cells]
        g = cell_geometry([j, name], {j: theirs, name: mine}, d, dim)
        num = g.num_sides
        if d <= 0:
            continue
        near[(j, name)] = frozenset((cells[a], b) for a, b in g.near[(j, name)])
        sides[(j, name)] = {(cells[a], b): s for (a, b), s in g.sides[(j, name)].items()}
        apart[(j, name)] = frozenset((cells[a], b) for a, b in g.apart[(j, name)])
    return Geometry(near, sides, apart, num if num is not None else 0, {})


def repair(world, name: str, part: Formula, pinned: dict[str, Plan], own: Plan, *, check: Formula, spec: str,
           samples_only: bool, explain_method: str, deadline: float, tally: Tally,
           graphs: dict | None = None) -> TeamPlan | None:
    """Robot ``name``'s part planned against the ``pinned`` robots' runs (module docstring): a verified team plan.

    ``world``: the team of the pinned robots and ``name``; ``part``: robot ``name``'s conjuncts (``name.r``
    atoms); ``own``: robot ``name``'s own plan (its bound is the first tried); ``check``: the formula the team
    plan must pass (every robot's conjuncts); ``graphs``: a cache of the robots' cell graphs (filled here).  None when
    no plan was found by the last bound, the deadline or an LP failure (the counts are in ``tally``).
    """
    graphs = {} if graphs is None else graphs
    for n in [*pinned, name]:
        if n not in graphs:
            graphs[n] = abstract(world.view(n))
    if not all(pinnable(p, graphs[n], world.robots[n]) for n, p in pinned.items()):
        return None
    me = setup(world, name, part, samples_only=samples_only, deadline=deadline)
    visited = {n: sorted(set(p.cells)) for n, p in pinned.items()}
    lists = {n: robot_graph(graphs[n].adjacency, [()] * len(graphs[n].cells), (p.cells[0],))
             for n, p in pinned.items()}
    lists[name] = robot_graph(me.graph.adjacency, letters_of(me.graph.labels, me.regions), me.initial)
    geometry = pair_geometry({**graphs, name: me.graph}, visited, name, world.separation, world.dim) \
        if world.separation > 0 else None
    lo = first_bound(pinned, own.horizon)
    pins = 0
    try:
        with TeamEncoder(lists, part, geometry=geometry) as enc:
            for t, allowed in me.forced.items():
                for c in set(range(len(me.graph.cells))) - set(allowed):
                    enc.add_clause([-enc.robot_cell_lit(name, t, c)])
            for K in range(lo, lo + REPAIR_EXTRA + 1):
                if time.perf_counter() > deadline:
                    return None
                allowed = [l for l in range(K) if loop_allowed(pinned, K, l)]
                if not allowed:
                    continue
                for t, (n, p) in itertools.product(range(pins, K + 1), pinned.items()):
                    enc.add_clause([enc.robot_cell_lit(n, t, p.cells[continued_index(p, t)])])
                pins = max(pins, K + 1)
                for l in sorted(set(range(K)) - set(allowed)):
                    enc.add_clause([-enc.loop_lit(K, l)])
                tally.lemmas += me.store.extend_to(enc.robot(name), K)
                runs = {n: continued(p, world.robots[n], K) for n, p in pinned.items()}
                plan = decide(world, {name: me}, enc, check, K, tally, spec=spec, semantics="ltl",
                              samples_only=samples_only, explain_method=explain_method, deadline=deadline,
                              pinned=runs)
                if plan is not None:
                    return plan
    except (TimeLimitReached, SolverError):
        return None
    return None


__all__ = ["repair", "loop_allowed", "first_bound", "pinnable", "pair_geometry", "REPAIR_EXTRA"]
