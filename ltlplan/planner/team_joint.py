"""The joint team planner: one SAT instance for all robots' cell paths, LPs for their dynamics, every plan verified.

For a mission that couples robots (a conjunct mixing robots, a "some robot"
atom, a count), :func:`plan_joint` runs the project's lazy loop over the team:

1. **Proof first** (:func:`graph_proof`): the product of the robots' proof
   graphs (:func:`~ltlplan.planner.emptiness.proof_graph`, each robot's over
   the regions its atoms read) where any set of robots moves at a time, its
   nodes labelled with the team's letter
   (:func:`~ltlplan.world.team.team_letter`).  Every team plan's refined word
   (its letters between the robots' switch points, docs/design-teams.md) is a
   run of it: each robot's samples walk its own proof graph, and the robots'
   switches of a step, taken one at a time in their order, are moves of one
   robot each; the sample word (for formulas with ``X``) moves them all at
   once.  So when no run satisfies the formula, no team plan exists (the
   separation only removes plans): ``unsat``.  The product is built only up
   to :data:`MAX_PRODUCT` nodes; above that nothing is claimed.  When it has
   a run and the world has a separation, the robots' cells cut into small
   pieces, the states too close everywhere removed, are asked the same
   (:func:`~ltlplan.planner.team_proof.separation_proof`).
2. **Search** over bounds K = 1, 2, ...: :class:`~ltlplan.discrete.team.TeamEncoder`
   proposes every robot's cells and the shared loop (and the separation's
   sides).  Each robot's own LP (:func:`~ltlplan.continuous.check`) checks its
   cells; an infeasible one gives today's counterexamples
   (:func:`~ltlplan.continuous.explain`) lifted to that robot's literals (sound
   for the team: a team plan gives that robot a trajectory of its own LP).
   When all are feasible and some sides were chosen, one LP over all robots
   (:func:`coupled_lp`: the robots' LPs block-diagonal, plus the rows
   ``n_σᵀ (q_i,k − q_j,k) ≥ d`` for the control points k of every step with a
   side, sound along the pieces by the convex hull) couples them; an
   infeasible coupled LP blocks the candidate (its cells, sides and loop).
3. Every plan is judged by :func:`~ltlplan.verify.team.verify_team_plan`
   before it is returned; a rejected one is blocked too.

The search never proves ``unsat`` (its witnesses are lassos only and blocked
candidates carry no proof); it ends ``unknown`` at the time limit or
``max_horizon``.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ltlplan.abstraction.graph import abstract
from ltlplan.continuous import check, explain
from ltlplan.continuous.problem import ContinuousProblem
from ltlplan.continuous.session import LpSession
from ltlplan.discrete.product import graph_satisfiable
from ltlplan.discrete.team import Count, TeamCandidate, TeamEncoder, cell_geometry, robot_graph
from ltlplan.errors import SizeLimitReached, SolverError, TimeLimitReached
from ltlplan.options import DEFAULT_EXPLAIN, StoppedIn
from ltlplan.planner.emptiness import letters_of, proof_graph
from ltlplan.planner.lemmas import LemmaStore
from ltlplan.planner.team_lp import coupled_lp, steer
from ltlplan.planner.team_proof import UNSAT_SEPARATION, separation_proof
from ltlplan.plans import SAT, STAY, UNKNOWN, UNSAT, Dynamics, Plan, PlanStats, TeamPlan
from ltlplan.planner.start import drift, forced_cells, initial_cells
from ltlplan.planner.team_runs import sample_labels
from ltlplan.verify import verify_team_plan
from ltlplan.spec import atoms
from ltlplan.spec.formula import Formula
from ltlplan.world.fingerprint import fingerprint
from ltlplan.world.team import regions_of, team_letter

#: The largest product of the robots' proof graphs the unsat check builds (nodes).
MAX_PRODUCT = 20_000
#: The share of the time left that the separation geometry's side-pair LPs may take.
CLASH_SHARE = 0.25
#: The bound limit of the joint search when the caller gives none.
DEFAULT_MAX_HORIZON = 40
#: Why the joint search proves ``unsat``.
UNSAT_TEAM_GRAPH = "no run of the team's cell graphs (every robot moving on its own) satisfies the formula"


@dataclass(frozen=True, eq=False)
class RobotSetup:
    """One robot's part of a joint run: its world, cells, start, atoms' regions, LP problem and session."""

    name: str
    view: object
    graph: object
    initial: tuple[int, ...]
    start_letter: frozenset[str] | None
    forced: dict
    regions: frozenset[str]
    problem: ContinuousProblem
    session: LpSession
    store: LemmaStore = field(default_factory=LemmaStore)

    @property
    def robot(self):
        return self.view.robot


def setup(world, name: str, formula: Formula, *, samples_only: bool, deadline: float, graph=None) -> RobotSetup:
    """Robot ``name``'s :class:`RobotSetup` (its LP over the regions the formula's atoms read of it).

    ``graph``: robot ``name``'s cell graph when the caller has it (else it is built).
    """
    view = world.view(name)
    graph = abstract(view) if graph is None else graph
    initial, start_letter = initial_cells(view, graph)
    forced, _ = forced_cells(view, graph, view.robot)
    regions = regions_of(world, name, atoms(formula))
    problem = ContinuousProblem.build(view.robot, graph, samples_only=samples_only, formulation="sparse",
                                      atoms=regions, objective="effort", widen_along=drift(view.robot))
    return RobotSetup(name, view, graph, tuple(initial), start_letter, dict(forced), regions, problem,
                      LpSession(problem, deadline=deadline))


def graph_proof(world, robots: dict[str, RobotSetup], formula: Formula, *, samples_only: bool,
                deadline: float) -> bool | None:
    """True when the product of the robots' proof graphs has no run satisfying ``formula`` (module docstring).

    None: no decision (the product is larger than :data:`MAX_PRODUCT`, or the automaton's budget ran out).
    """
    graphs = {}
    for name, r in robots.items():
        fixed = {0: r.start_letter} if r.start_letter is not None else {}
        adjacency, labels, starts, _ = proof_graph(r.view, r.graph, r.regions, samples_only=samples_only,
                                                   initial=r.initial, fixed=fixed)
        graphs[name] = (adjacency, labels, starts)
    if math.prod(len(g[0]) for g in graphs.values()) > MAX_PRODUCT:
        return None
    names = list(graphs)
    nodes = list(itertools.product(*(range(len(graphs[n][0])) for n in names)))
    index = {node: k for k, node in enumerate(nodes)}
    adjacency, labels = [], []
    for node in nodes:
        moves = [(c,) + tuple(graphs[n][0][c]) for n, c in zip(names, node)]
        adjacency.append(tuple(index[m] for m in itertools.product(*moves) if m != node))
        labels.append(team_letter(world, {n: graphs[n][1][c] for n, c in zip(names, node)}))
    initial = [index[s] for s in itertools.product(*(graphs[n][2] for n in names))]
    try:
        return graph_satisfiable(adjacency, labels, initial, formula, deadline=deadline) is None
    except SizeLimitReached:
        return None


def encoder(world, robots: dict[str, RobotSetup], formula: Formula, *, deadline: float | None = None) -> TeamEncoder:
    """The team's :class:`~ltlplan.discrete.team.TeamEncoder`: cells, counts, separation geometry, forced steps.

    The geometry's side-pair LPs stop at :data:`CLASH_SHARE` of the time left before ``deadline``.
    """
    graphs = {n: robot_graph(r.graph.adjacency, letters_of(r.graph.labels, r.regions), r.initial)
              for n, r in robots.items()}
    counts = {a: Count(t.region, t.count == "at_least", t.k) for a, t in world.team_atoms.items()}
    geometry = None
    if world.separation > 0:
        vertices = {n: [np.asarray(c.vertices, float) for c in r.graph.cells] for n, r in robots.items()}
        polytopes = {n: [(np.asarray(c.A, float), np.asarray(c.b, float)) for c in r.graph.cells] for n, r in robots.items()}
        clash_deadline = None if deadline is None else (
            time.perf_counter() + CLASH_SHARE * max(0.0, deadline - time.perf_counter()))
        geometry = cell_geometry(list(robots), vertices, world.separation, world.dim, polytopes,
                                 deadline=clash_deadline, stop=deadline)
    return forced(TeamEncoder(graphs, formula, counts=counts, geometry=geometry, deadline=deadline), robots)


def forced(enc: TeamEncoder, robots: dict[str, RobotSetup]) -> TeamEncoder:
    """``enc`` with each robot's forced steps (the cells its dynamics allow there) as clauses."""
    for n, r in robots.items():
        for t, allowed in r.forced.items():
            for c in set(range(len(r.graph.cells))) - set(allowed):
                enc.add_clause([-enc.robot_cell_lit(n, t, c)])
    return enc


def separation_lemma(robots: dict[str, RobotSetup], enc: TeamEncoder, cand: TeamCandidate, world,
                     pinned: dict | None = None) -> int:
    """Exclude the shortest prefix of ``cand`` whose coupled LP is infeasible; return the LPs solved.

    The prefix's LP (samples 0..m, every robot's cells and the sides of the steps before m, no closure) is a
    relaxation of the candidate's, and infeasibility grows with m, so the least infeasible m is found by bisection.
    The clause "not (these cells up to m and these sides)" is sound for every bound: every team candidate that
    starts so has an infeasible prefix LP.  The sides of the first steps are left out of the clause as long as the
    prefix stays infeasible without their rows (bisection again: fewer rows, more feasible).  Without an
    infeasible prefix the candidate itself is blocked.  ``pinned``: :func:`coupled_lp`'s fixed runs.
    """
    lo, hi, calls = 0, cand.bound, 0  # the prefix up to lo is feasible (x0 alone), up to hi is not (the whole one)
    whole_prefix_infeasible = coupled_lp(robots, cand, world.separation, world.dim, upto=hi, pinned=pinned) is None
    calls += 1
    if not whole_prefix_infeasible:  # only the closure makes it infeasible: this candidate at this bound
        enc.block_team(cand)
        return calls
    while hi - lo > 1:
        mid = (lo + hi) // 2
        calls += 1
        if coupled_lp(robots, cand, world.separation, world.dim, upto=mid, pinned=pinned) is None:
            hi = mid
        else:
            lo = mid
    # the latest first side step that keeps the prefix infeasible: the sides before it play no part
    first, last = 0, hi
    while last - first > 1:
        mid = (first + last) // 2
        calls += 1
        kept = {key: k for key, k in cand.sides.items() if key[2] >= mid}
        if coupled_lp(robots, replace(cand, sides=kept), world.separation, world.dim, upto=hi, pinned=pinned) is None:
            first = mid
        else:
            last = mid
    lits = [-enc.robot_cell_lit(n, t, c) for n, cs in cand.cells.items() for t, c in enumerate(cs[: hi + 1])]
    lits += [-enc.side_lit(i, j, t, k) for (i, j, t), k in cand.sides.items() if first <= t < hi]
    enc.add_clause(lits)
    return calls


@dataclass
class Tally:
    """The joint run's counters (the team plan's stats)."""

    iterations: int = 0
    sat_calls: int = 0
    lp_calls: int = 0
    coupled_lps: int = 0
    lemmas: int = 0
    blocked: int = 0
    failures: list = field(default_factory=list)


def team_plan(world, robots: dict[str, RobotSetup], cand: TeamCandidate, trajectories, *, spec: str,
              semantics: str) -> TeamPlan:
    """The candidate's team plan from each robot's (X, U) (status sat, not yet verified)."""
    K, parts = cand.bound, {}
    for name, (X, U) in trajectories.items():
        robot = robots[name].robot if name in robots else world.robots[name]
        labels = sample_labels(world, robot, X)
        parts[name] = Plan(status=SAT, spec=spec, horizon=K, loop=cand.loop, cells=tuple(cand.cells[name]),
                           labels=labels, states=np.asarray(X), inputs=np.asarray(U), dynamics=Dynamics.of(robot),
                           semantics=semantics, end=STAY)
    return TeamPlan(status=SAT, spec=spec, horizon=K, robots=parts, loop=cand.loop, semantics=semantics, end=STAY)


def decide(world, robots, enc: TeamEncoder, formula: Formula, K: int, tally: Tally, *, spec: str, semantics: str,
           samples_only: bool, explain_method: str, deadline: float, pinned: dict | None = None,
           assumptions: tuple[int, ...] = (), steered: bool = False) -> TeamPlan | None:
    """The lazy loop at bound K: a verified team plan, or None when bound K has no candidate left.

    ``steered``: the sides are chosen by :func:`~ltlplan.planner.team_lp.steer` instead of SAT, and a candidate
    it cannot keep apart (or whose plan the verifier rejects) has its cells and loop blocked for every side
    choice — a fast incomplete mode (the blocks are no lemmas: the encoder must not decide anything else).

    ``assumptions``: literals every candidate of this call keeps (None then says: none left with them).

    ``pinned``: robots of ``enc`` whose run is fixed, ``{name: (X, U)}`` on K steps (their cells pinned in
    ``enc`` by the caller); they join the coupled LP as constants (:func:`coupled_lp`) and the plan as they are.
    """
    pinned = pinned or {}
    fixed = {n: (world.robots[n], X) for n, (X, _) in pinned.items()}
    while True:
        if time.perf_counter() > deadline:
            raise TimeLimitReached("the time limit", stage=StoppedIn.SAT)
        tally.iterations += 1
        tally.sat_calls += 1
        cand = enc.solve_team(K, deadline=deadline, assumptions=assumptions)
        if cand is None:
            return None
        own, refuted = {}, False
        for name, r in robots.items():
            calls = r.session.stats.calls
            result = check(r.problem, cand.cells[name], cand.loop, session=r.session)
            if not result.feasible:
                for lemma in explain(r.problem, cand.cells[name], cand.loop, method=explain_method, session=r.session):
                    r.store.learn(enc.robot(name), lemma, K)
                    tally.lemmas += 1
                refuted = True
            tally.lp_calls += r.session.stats.calls - calls
            if refuted:
                break
            own[name] = (result.states, result.inputs)
        if refuted:
            continue
        if cand.sides and steered:
            found = steer(robots, cand, own, world.separation, world.dim, pinned=fixed)
            tally.coupled_lps += found.lps
            tally.lp_calls += found.lps
            if found.trajectories is None:  # no lemma: the sides were a guess; the cells leave this search only
                enc.block_team(replace(cand, sides={}))
                tally.blocked += 1
                continue
            own, cand = found.trajectories, replace(cand, sides=found.sides)
        elif cand.sides:
            tally.coupled_lps += 1
            tally.lp_calls += 1
            own = coupled_lp(robots, cand, world.separation, world.dim, pinned=fixed)
            if own is None:
                tally.lp_calls += separation_lemma(robots, enc, cand, world, pinned=fixed)
                tally.blocked += 1
                continue
        plan = team_plan(world, robots, cand, {**pinned, **own}, spec=spec, semantics=semantics)
        verdict = verify_team_plan(plan, world, formula, semantics=semantics, samples_only=samples_only,
                                   deadline=deadline)
        if verdict.ok:
            return plan
        tally.failures.append(verdict.violation)
        enc.block_team(replace(cand, sides={}) if steered else cand)
        tally.blocked += 1


def plan_joint(world, formula: Formula, *, timeout: float = 60.0, semantics: str = "ltl", free_end: bool = False,
               samples_only: bool = False, max_horizon: int | None = None, explain_method: str = DEFAULT_EXPLAIN.value,
               graphs: dict | None = None, **_ignored) -> TeamPlan:
    """Plan a coupled team mission (module docstring): sat (verified), unsat (the team graph's proof) or unknown.

    ``graphs``: the robots' cell graphs when the caller has them (else each is built).
    """
    started = time.perf_counter()
    deadline = started + timeout
    spec = str(formula)
    tally = Tally()
    fp = fingerprint(world)

    def answer(status, horizon, *, stopped_in=None, reason=None, plan=None, messages=()):
        stats = PlanStats(mode="first", end=STAY, iterations=tally.iterations, sat_calls=tally.sat_calls,
                          lp_calls=tally.lp_calls, clauses_learned=tally.lemmas + tally.blocked,
                          verification_failures=len(tally.failures), stopped_in=stopped_in, unsat_reason=reason,
                          verification_messages=tuple(messages or tally.failures[-5:]),
                          lp={"coupled": tally.coupled_lps, "blocked": tally.blocked},
                          team_stage="joint" if status == SAT else None,
                          time_total_s=time.perf_counter() - started)
        if plan is not None:
            return TeamPlan(status=plan.status, spec=spec, horizon=plan.horizon, robots=plan.robots, loop=plan.loop,
                            stats=stats, semantics=semantics, end=STAY, world_fingerprint=fp)
        parts = {n: Plan(status=status, spec=spec, horizon=horizon, dynamics=Dynamics.of(r), semantics=semantics)
                 for n, r in world.robots.items()}
        return TeamPlan(status=status, spec=spec, horizon=horizon, robots=parts, stats=stats, semantics=semantics,
                        end=STAY, world_fingerprint=fp)

    if semantics != "ltl" or free_end:
        return answer(UNKNOWN, 0, stopped_in=StoppedIn.JOINT,
                      messages=("the joint team planner plans infinite runs (semantics ltl, no free end) only",))
    graphs = graphs or {}
    robots = {n: setup(world, n, formula, samples_only=samples_only, deadline=deadline, graph=graphs.get(n))
              for n in world.robots}
    try:
        if graph_proof(world, robots, formula, samples_only=samples_only, deadline=deadline):
            return answer(UNSAT, 0, reason=UNSAT_TEAM_GRAPH)
        if separation_proof(world, robots, formula, samples_only=samples_only, deadline=deadline):
            return answer(UNSAT, 0, reason=UNSAT_SEPARATION)
        limit = DEFAULT_MAX_HORIZON if max_horizon is None else int(max_horizon)
        if time.perf_counter() > deadline:  # the setup of a large team took the time: no encoder to build
            raise TimeLimitReached("the time limit", stage=StoppedIn.SAT)
        with encoder(world, robots, formula, deadline=deadline) as enc:
            for K in range(1, limit + 1):
                for n, r in robots.items():
                    tally.lemmas += r.store.extend_to(enc.robot(n), K)
                plan = decide(world, robots, enc, formula, K, tally, spec=spec, semantics=semantics,
                              samples_only=samples_only, explain_method=str(explain_method), deadline=deadline)
                if plan is not None:
                    return answer(SAT, K, plan=plan)
    except TimeLimitReached as exc:
        return answer(UNKNOWN, 0, stopped_in=exc.stage or StoppedIn.SAT)
    except SolverError as exc:
        return answer(UNKNOWN, 0, stopped_in=StoppedIn.LP, messages=(str(exc),))
    return answer(UNKNOWN, limit, stopped_in=StoppedIn.MAX_HORIZON)


__all__ = ["plan_joint", "graph_proof", "coupled_lp", "MAX_PRODUCT", "UNSAT_TEAM_GRAPH"]
