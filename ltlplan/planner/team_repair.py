"""Prioritized repair: robots planned again, alone or in pairs, against the fixed runs of the others.

When no start delay keeps robot k clear of the robots planned before it
(:func:`ltlplan.planner.team_priorities.delays`), :func:`repair` plans the
*free* robots (robot k, or robot k and a robot it meets) again with the other
robots' runs as moving obstacles: the free robots' cells are free, the pinned
robots' samples and control points are constants, and on every step where a
free robot may come near another robot the rows ``n_σᵀ (q_k − p_j) ≥ d`` at
the three control points keep the pair on a side σ.

Why the joint machinery and not a new encoder: the pinned robots *are* robots
of a :class:`~ltlplan.discrete.team.TeamEncoder`, each with a graph of its own
samples (:func:`run_graph`: one node per sample of its run, the node's
"vertices" the control points of the pieces at it, so its position at the
sample lies in their hull), fixed to the node of each step (the encoder's
``fixed``: unit clauses, and no separation clauses for the other nodes),
and their LP columns are replaced by their states
(:func:`~ltlplan.planner.team_lp.coupled_lp`'s ``pinned``).  The geometry
is then exact in time: a free robot's cell a is near robot j at step t only
when a comes within d of where j is then, and the sides a cell can keep are
judged against those points, so a robot far away needs no side at all.  Side
variables exist only for the pairs with a free robot.  The candidate search,
the robots' own LP lemmas (:func:`~ltlplan.continuous.explain`) and the
verification are the joint search's own code (:func:`~ltlplan.planner.team_joint.decide`);
the sides are steered (:func:`~ltlplan.planner.team_lp.steer`: chosen from
trajectories by an LP whose side rows may break at a cost, a few rounds)
instead of enumerated by SAT, and a candidate the steering cannot keep apart
has its cells blocked in this repair's encoder only.  Every clause learned
from an LP is a consequence of the pinned runs, the free robots' dynamics and
the separation, and every answer is judged by :func:`~ltlplan.verify.team.verify_team_plan`.

Horizons: the pinned robots' runs continue after their samples
(:func:`~ltlplan.planner.team_runs.continued`), so at bound K the team's loop
may only go back to an l at or after each pinned robot's loop start l_j with
``K − l`` a multiple of its period p_j (a robot at rest has p_j = 1 after
:func:`~ltlplan.planner.team_runs.settled`); the other loop literals are
false.  Robots without a loop (free ends, LTLf) are not repaired.  The bounds
tried start at the larger of the free robots' own plans' bounds and the
earliest bound with an allowed loop, and go :data:`REPAIR_EXTRA` beyond it:
a repair is a fast first mode, not a complete search (the joint search is
that).  The rounds (:func:`_assumed`): the free robots keep their own plans'
cells started late in the start cell (SAT assumptions: the LP moves them
aside or holds them back), then their own routes' cells with any timing
(:meth:`~ltlplan.discrete.team.TeamEncoder.within`: waiting anywhere along the
route), then, one robot at a time from the last, any cells: a conflict is
usually passing or crossing someone, and a search over all cell paths pays an
LP refutation for each path its dynamics cannot follow.
"""

from __future__ import annotations

import functools
import time

import numpy as np

from ltlplan.abstraction.graph import abstract
from ltlplan.discrete.team import Geometry, TeamEncoder, cell_geometry, normals, robot_graph
from ltlplan.errors import SolverError, TimeLimitReached
from ltlplan.planner.emptiness import letters_of
from ltlplan.planner.team_joint import CLASH_SHARE, Tally, decide, forced, setup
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


def pair_geometry(runs: dict[str, list[np.ndarray]], cells: dict[str, list[np.ndarray]], d: float, dim: int,
                  polytopes: dict | None = None, *, deadline: float | None = None,
                  stop: float | None = None) -> Geometry:
    """The separation :class:`~ltlplan.discrete.team.Geometry` of the pairs with a free robot.

    ``runs[j]``: the vertices of pinned robot j's :func:`run_graph` nodes; ``cells[i]``: free robot i's cells'
    vertices.  Every pair (j, i) of a pinned and a free robot, and every pair of free robots (the latter with
    the clash clauses of ``polytopes``, reached before ``deadline``); two pinned robots get no side variables.
    ``stop``: :func:`~ltlplan.discrete.team.cell_geometry`'s.
    """
    near, sides, apart, clash, num = {}, {}, {}, {}, len(normals(dim))
    for i, vertices in cells.items():
        for j, nodes in runs.items():
            g = cell_geometry([j, i], {j: nodes, i: vertices}, d, dim, stop=stop)
            near[(j, i)], sides[(j, i)], apart[(j, i)] = g.near[(j, i)], g.sides[(j, i)], g.apart[(j, i)]
    if len(cells) > 1:
        g = cell_geometry(list(cells), cells, d, dim, polytopes, deadline=deadline, stop=stop)
        near.update(g.near)
        sides.update(g.sides)
        apart.update(g.apart)
        clash.update(g.clash)
    return Geometry(near, sides, apart, num, clash)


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


def repair(world, free: dict[str, Plan], part: Formula, pinned: dict[str, Plan], *, check: Formula, spec: str,
           samples_only: bool, explain_method: str, deadline: float, tally: Tally,
           graphs: dict | None = None) -> TeamPlan | None:
    """The ``free`` robots' parts planned together against the ``pinned`` robots' runs (module docstring).

    ``world``: the team of the pinned and the free robots; ``free``: each free robot's own plan (their bound is
    the first tried, their cells the first assumed); ``part``: the free robots' conjuncts (``name.r`` atoms);
    ``deadline``: when to give up (a ``time.perf_counter()`` instant); ``check``: the formula the team plan
    must pass (every robot's conjuncts); ``graphs``: a cache of the robots' cell graphs (filled here).  The
    ``pinned`` plans must be lassos.  Returns a verified team plan, or None when no plan was found by the last
    bound, the deadline or an LP failure (the counts are in ``tally``).
    """
    graphs = {} if graphs is None else graphs
    for n in free:
        if n not in graphs:
            graphs[n] = abstract(world.view(n))
    me = {n: setup(world, n, part, samples_only=samples_only, deadline=deadline, graph=graphs[n]) for n in free}
    lo = first_bound(pinned, max(p.horizon for p in free.values()))
    try:
        with _encoder(world, me, part, pinned, deadline=deadline) as enc:
            closed: set[int] = set()
            for keep in _assumed(world, me, free):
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
                    for n, r in me.items():
                        tally.lemmas += r.store.extend_to(enc.robot(n), K)
                    runs = {n: continued(p, world.robots[n], K) for n, p in pinned.items()}
                    assumptions = _assumptions(enc, keep, free, K)
                    plan = decide(world, me, enc, check, K, tally, spec=spec, semantics="ltl",
                                  samples_only=samples_only, explain_method=explain_method, deadline=deadline,
                                  pinned=runs, assumptions=assumptions, steered=True)
                    if plan is not None:
                        return plan
    except (TimeLimitReached, SolverError):
        return None
    return None


#: How a repair round keeps a free robot near its own plan: its own cells, started late, sample by sample
#: (only the sides and the timing within the cells change), or its own cells in any order and timing (it may
#: wait or slow down anywhere along its route).
LATE, ROUTE = "late", "route"


def _assumed(world, me: dict, free: dict[str, Plan]) -> list[dict[str, str]]:
    """The rounds of a repair: for each, the free robots kept near their own plans, and how (:data:`LATE`, :data:`ROUTE`).

    A conflict is usually passing or crossing someone, and a search over all cell paths pays an LP refutation
    for each path its dynamics cannot follow; so the robots first keep their own cells started late, then their
    own route with any timing (waiting inside the run, not only at the start), and only then, one robot at a
    time from the last, any cells.  A robot whose own plan's cells do not hold its samples (:func:`in_cells`)
    is never kept.
    """
    fits = [n for n in free if in_cells(free[n], me[n].graph, world.robots[n])]
    rounds = [{n: LATE for n in fits}] if fits else []
    return rounds + [{n: ROUTE for n in fits[:k]} for k in range(len(fits), -1, -1)]


def _assumptions(enc: TeamEncoder, keep: dict[str, str], free: dict[str, Plan], K: int) -> tuple[int, ...]:
    """The SAT assumptions of one repair round at bound K (:func:`_assumed`)."""
    out: list[int] = []
    for n, how in keep.items():
        if how == LATE:
            out += own_cells(enc, n, free[n], K)
        else:
            out.append(enc.within(n, set(free[n].cells), K))
    return tuple(out)


def _encoder(world, me: dict, part: Formula, pinned: dict[str, Plan], *, deadline: float) -> TeamEncoder:
    """The repair's encoder: the pinned robots' run graphs fixed to their nodes, the free robots' cell graphs."""
    runs = {n: run_graph(p, world.robots[n]) for n, p in pinned.items()}
    lists = {n: robot_graph(adjacency, [()] * len(vertices), (0,)) for n, (adjacency, vertices) in runs.items()}
    for n, r in me.items():
        lists[n] = robot_graph(r.graph.adjacency, letters_of(r.graph.labels, r.regions), r.initial)
    geometry = None
    if world.separation > 0:
        cells = {n: [np.asarray(c.vertices, float) for c in r.graph.cells] for n, r in me.items()}
        polytopes = {n: [(np.asarray(c.A, float), np.asarray(c.b, float)) for c in r.graph.cells]
                     for n, r in me.items()}
        clash_deadline = time.perf_counter() + CLASH_SHARE * max(0.0, deadline - time.perf_counter())
        geometry = pair_geometry({n: vertices for n, (_, vertices) in runs.items()}, cells, world.separation,
                                 world.dim, polytopes, deadline=clash_deadline, stop=deadline)
    fixed = {n: functools.partial(node_of, p) for n, p in pinned.items()}
    return forced(TeamEncoder(lists, part, geometry=geometry, fixed=fixed, deadline=deadline), me)


__all__ = ["repair", "loop_allowed", "first_bound", "run_graph", "node_of", "pair_geometry", "REPAIR_EXTRA",
           "LATE", "ROUTE"]
