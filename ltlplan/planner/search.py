"""The lazy SMT loop: the seed's Algorithm 1, extended from reach-avoid to LTL.

::

    G := ABSTRACT(world)                              # convex cells, adjacency
    if no run of G satisfies φ: return unsat          # exact: product with a Büchi automaton
    for K = 0, 1, 2, ... (up to max_horizon if given): # within the time limit
        while (ρ := DIS-PLAN(G, φ, K)) exists:         # a SAT model: cells c_0..c_K (+ loop)
            if CON-PLAN.check(ρ) is feasible:          # an LP over states and inputs
                plan := the trajectory; if verify(plan): return sat
            else:
                for each lemma of CON-PLAN.explain(ρ): # sound clauses over (step, cell) literals
                    add it (at every time shift when it does not use x0)
    return unknown

The SAT side is one incremental solver for the whole run, so learned clauses
and theory lemmas carry over from bound to bound.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ltlplan.abstraction import abstract, locate
from ltlplan.continuous import METHODS, ContinuousProblem, LpSession, TimeLimitReached, check, explain, formulation_for
from ltlplan.continuous.dynamics import forced_steps
from ltlplan.continuous.objective import DEFAULT_OBJECTIVE, OBJECTIVES, SEARCH_OBJECTIVE
from ltlplan.discrete import BmcEncoder, ReachEncoder, graph_satisfiable, reach_avoid_form
from ltlplan.discrete.ltlf import SEMANTICS, LtlfEncoder, graph_satisfiable_ltlf, warn_meaningless
from ltlplan.errors import SpecError, WorldError
from ltlplan.planner import quality
from ltlplan.planner.plan import SAT, UNKNOWN, UNSAT, Plan
from ltlplan.planner.timing import collapse, compress, retime
from ltlplan.planner.verify import geometry_tolerance, verify_plan
from ltlplan.spec import atoms, parse
from ltlplan.spec.formula import Formula, Next

#: The counterexample methods: those of :func:`ltlplan.continuous.explain`.
EXPLAIN_METHODS = METHODS
#: ``"shortest"``: the seed's Algorithm 1, the plan at the shortest bound that has one;
#: ``"first"``: the first verified plan found (see :func:`plan`).
MODES = ("first", "shortest")
#: The default: a verified plan at the cost of about one LP per visit, shortened within the time limit;
#: the shortest mode's cost grows with K (docs/benchmarks.md, "Sampling rate").
DEFAULT_MODE = "first"
#: The shortening of a timed plan may take max(SHORTEN_MIN_S, SHORTEN_FACTOR × the time to find it).
SHORTEN_MIN_S = 1.0
SHORTEN_FACTOR = 2.0
UNSAT_GRAPH = "no run of the cell graph satisfies the formula"
UNSAT_DYNAMICS = "the dynamics rule out every run"
#: Chosen by measurement: docs/benchmarks.md, "Counterexample strategies".
DEFAULT_EXPLAIN = "dilate"
ENCODINGS = ("auto", "bmc", "reach")


@dataclass
class _Stats:
    iterations: int = 0
    sat_calls: int = 0
    lp_calls: int = 0
    clauses_learned: int = 0
    verification_failures: int = 0
    time_abstraction_s: float = 0.0
    time_automaton_s: float = 0.0
    time_sat_s: float = 0.0
    time_lp_s: float = 0.0
    time_verify_s: float = 0.0
    time_total_s: float = 0.0
    extra: dict = field(default_factory=dict)
    started: float = 0.0

    def as_dict(self) -> dict:
        d = {k: v for k, v in self.__dict__.items() if k not in ("extra", "started")}
        d.update(self.extra)
        return d


def plan(
    world,
    spec: str | Formula,
    *,
    mode: str = DEFAULT_MODE,
    max_horizon: int | None = None,
    timeout: float = 60.0,
    free_end: bool = False,
    explain_method: str = DEFAULT_EXPLAIN,
    samples_only: bool = False,
    encoding: str = "auto",
    seed: int | None = None,
    graph=None,
    progress: Callable[[dict], None] | None = None,
    semantics: str = "ltl",
    objective: str = DEFAULT_OBJECTIVE,
) -> Plan:
    """Plan a trajectory of ``world.robot`` whose path satisfies ``spec``.

    Returns a :class:`Plan` whose status is ``"sat"`` (verified against the
    exact world), ``"unsat"`` (proven: no run of the cell graph satisfies the
    spec, or the dynamics rule out every run — ``stats["unsat_reason"]`` says
    which) or ``"unknown"`` (the horizon or time limit ran out:
    ``stats["stopped_in"]`` says where, ``horizon`` at which bound).  An
    impossible mission is an answer, not an exception; only bad input raises.

    ``mode``: ``"shortest"`` is the seed's Algorithm 1 (the bound grows; the
    plan found has the shortest bound that has one); ``"first"`` returns the
    first verified plan it finds (see :data:`MODES`).  ``free_end=False`` (the
    default) makes every plan end where the robot can stay: a loop-free plan
    is returned as a lasso whose last step holds still; ``free_end=True`` is
    the seed's semantics (the finite plan may end at any speed).

    ``max_horizon`` limits the bound K; by default only ``timeout`` (seconds,
    wall clock) ends the search.  With ``timeout=math.inf`` give a
    ``max_horizon``, or a mission the dynamics cannot fly may run forever.
    ``graph`` may pass a precomputed abstraction of ``world``; ``progress`` is
    called with a small status dict at each new bound.

    ``semantics="ltlf"`` reads the spec over finite runs (LTLf: the mission ends
    at K, ``X`` is strong; :mod:`ltlplan.discrete.ltlf`): plans are loop-free,
    ``unsat`` means no finite path of the cell graph satisfies it, and ``F G``
    / ``G F`` subformulas draw a warning (on a finite run they only constrain
    the last position).

    ``objective`` (:data:`~ltlplan.continuous.objective.OBJECTIVES`): what the
    returned trajectory optimizes over its cell sequence (same bound and loop):
    ``effort`` (default) Σ|u_t|_1, ``energy`` Σ|u_t|_2², ``clearance`` the margin
    to obstacles and label boundaries, ``none`` any feasible one
    (:func:`ltlplan.planner.quality.finish`); the stats report effort, energy,
    path length, duration and the minimum clearance whatever the objective.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
    if explain_method not in EXPLAIN_METHODS:
        raise ValueError(f"explain_method must be one of {EXPLAIN_METHODS}, not {explain_method!r}")
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, not {encoding!r}")
    if semantics not in SEMANTICS:
        raise ValueError(f"semantics must be one of {SEMANTICS}, not {semantics!r}")
    ltlf = semantics == "ltlf"
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, not {objective!r}")
    start = time.perf_counter()
    deadline = start + timeout
    stats = _Stats(started=start)
    formula = parse(spec) if isinstance(spec, str) else spec
    spec_text = str(formula)
    _check_atoms(formula, world)
    if ltlf:
        warn_meaningless(formula)
        free_end = True  # an LTLf mission ends at K: nothing is said about what comes after
    end = "free" if free_end else "stay"
    stats.extra["mode"] = mode
    stats.extra["end"] = end

    t = time.perf_counter()
    if graph is None:
        graph = abstract(world)
    stats.time_abstraction_s = time.perf_counter() - t
    cells = [graph.nodes[i]["cell"] for i in range(graph.number_of_nodes())]
    adjacency = [tuple(graph.neighbors(i)) for i in range(len(cells))]
    labels = [c.labels for c in cells]
    robot = world.robot
    initial, start_letter = _initial_cells(world, graph, exact=ltlf)
    stats.extra.update(cells=len(cells), edges=graph.number_of_edges())

    session = None

    def answer(status: str, horizon: int, **kw) -> Plan:
        stats.time_total_s = time.perf_counter() - start
        if session is not None:  # the LP calls by purpose (check, core, generalize, ...) and numerical events
            stats.extra.update({k: v for k, v in session.stats.as_dict().items() if k.startswith("lp_calls_") or not k.startswith("lp_")})
        return Plan(status=status, spec=spec_text, horizon=horizon, dynamics=_dynamics(robot), stats=stats.as_dict(),
                    semantics=semantics, end=end, **kw)

    t = time.perf_counter()
    try:
        satisfiable = graph_satisfiable_ltlf if ltlf else graph_satisfiable
        witness = satisfiable(adjacency, labels, initial, formula, deadline=deadline,
                         **({} if start_letter is None else {"start_letter": start_letter}))
    except TimeLimitReached as exc:
        stats.time_automaton_s = time.perf_counter() - t
        stats.extra["stopped_in"] = exc.stage
        return answer(UNKNOWN, 0)
    stats.time_automaton_s = time.perf_counter() - t
    if witness is None:
        stats.extra["unsat_reason"] = UNSAT_GRAPH
        return answer(UNSAT, 0)

    n = np.asarray(robot.A).shape[0]
    problem = ContinuousProblem.build(robot, graph, samples_only=samples_only, formulation=formulation_for(n),
                                      atoms=atoms(formula), objective=SEARCH_OBJECTIVE[objective])
    session = LpSession(problem, deadline=deadline)  # an LP cut short by it raises TimeLimitReached: no verdict, no lemma
    finish = functools.partial(_finish, problem=problem, session=session, world=world, formula=formula,
                               objective=objective, samples_only=samples_only, answer=answer, end=end, stats=stats)
    stats.extra["lower_bound"] = 0
    upper = None  # a verified plan of the timing search: the answer of the first mode, an upper bound for the shortest
    if not ltlf and stutter_invariant(formula):
        try:
            upper = _timed_plan(problem, world, formula, witness, session=session, free_end=free_end, samples_only=samples_only,
                                deadline=deadline, stats=stats, answer=answer, max_horizon=max_horizon, finish=finish)
        except TimeLimitReached:
            stats.extra["stopped_in"] = "lp"
            return answer(UNKNOWN, 0)
        if upper is not None and mode == "first":
            return upper
    reach = reach_avoid_form(formula) if encoding in ("auto", "reach") else None
    if encoding == "reach" and reach is None:
        raise SpecError(f"{spec_text} is not a reach-avoid formula (F goal or !avoid U goal)")
    stay = not free_end
    forced, letters = _forced_cells(world, graph, problem.robot)
    if start_letter is not None:
        letters[0] = start_letter
    # The reach-avoid shapes (F Q, P U Q, propositional P, Q) mean the same on finite runs.
    if reach is not None:
        encoder = ReachEncoder(adjacency, labels, initial, formula, stay=stay, letters=letters)
    elif ltlf:
        encoder = LtlfEncoder(adjacency, labels, initial, formula, letters=letters)
    else:
        encoder = BmcEncoder(adjacency, labels, initial, formula, witnesses="lasso" if stay else "both", letters=letters)
    restricted: set[int] = set()
    store = LemmaStore()

    K = 0
    try:
        with encoder as enc:
            if seed is not None:
                enc.randomize(seed)

            def decide(K: int) -> Plan | None:
                """The exact CEGAR at bound K: a verified plan, or None when bound K is proven to have none."""
                if progress is not None:
                    progress({"bound": K, "elapsed_s": time.perf_counter() - start, **stats.as_dict()})
                for t in sorted(forced):
                    if t <= K and t not in restricted:
                        enc.restrict_step(t, forced[t])
                        restricted.add(t)
                stats.clauses_learned += store.extend_to(enc, K)
                stats.extra["closure_lemmas_shifted"] = store.closure_shifted
                while True:
                    if time.perf_counter() > deadline:
                        raise TimeLimitReached("the time limit", stage="sat")
                    stats.iterations += 1
                    stats.sat_calls += 1
                    t = time.perf_counter()
                    cand = enc.solve(K, deadline=deadline)
                    stats.time_sat_s += time.perf_counter() - t
                    if cand is None:
                        return None
                    t = time.perf_counter()
                    result = check(problem, cand.cells, cand.loop, session=session)
                    stats.lp_calls += 1
                    stats.time_lp_s += time.perf_counter() - t
                    if result.feasible:
                        found = _make_plan(answer, cand.cells, cand.loop, result, world, end)
                        t = time.perf_counter()
                        verdict = verify_plan(found, world, formula, samples_only=samples_only, semantics=semantics)
                        stats.time_verify_s += time.perf_counter() - t
                        if verdict.ok:
                            return found
                        # A feasible LP whose trajectory fails exact verification is a numerical
                        # defect; never report it, exclude just this candidate and go on.
                        stats.verification_failures += 1
                        stats.extra.setdefault("verification_messages", []).append(verdict.violation)
                        enc.block(cand)
                        stats.clauses_learned += 1
                        continue
                    t = time.perf_counter()
                    lemmas = explain(problem, cand.cells, cand.loop, method=explain_method, session=session)
                    stats.lp_calls += lemmas.lp_calls
                    stats.time_lp_s += time.perf_counter() - t
                    for lemma in lemmas:
                        stats.clauses_learned += store.learn(enc, lemma, K)

            for K in range(0, max_horizon + 1) if max_horizon is not None else itertools.count():
                if upper is not None and K >= upper.horizon:  # every bound below the timed plan's is infeasible
                    stats.extra["lower_bound"] = upper.horizon
                    return dataclasses.replace(upper, stats=answer(SAT, upper.horizon).stats)
                found = decide(K)
                if found is not None:
                    stats.extra["lower_bound"] = K  # the bounds below K were proven infeasible
                    found = finish(found)
                    return dataclasses.replace(found, stats=answer(SAT, K).stats)
                # Bound K has no plan: every bound below K + 1 is proven infeasible.
                stats.extra["lower_bound"] = K + 1
                t = time.perf_counter()
                longer = enc.exists_longer(K + 1, deadline=deadline)
                stats.time_sat_s += time.perf_counter() - t
                stats.sat_calls += 1
                if not longer:
                    # No path of any bound > K satisfies the permanent clauses, and none of a bound <= K
                    # had a feasible model: with sound lemmas, no plan exists at all.
                    stats.extra["unsat_reason"] = UNSAT_DYNAMICS if store.count else UNSAT_GRAPH
                    stats.extra["unsat_lemmas"] = store.describe(cells)
                    return answer(UNSAT, K)
    except TimeLimitReached as exc:  # an LP or SAT call cut short has no answer: nothing learned from it
        stats.extra["stopped_in"] = exc.stage
        if upper is not None:  # the shortest mode still has the timed plan: not shortest-proven, but verified
            stats.extra["stopped_in"] = None
            return dataclasses.replace(upper, stats=answer(SAT, upper.horizon).stats)
        return answer(UNKNOWN, K)
    stats.extra["stopped_in"] = "max_horizon"
    return answer(UNKNOWN, max_horizon)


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


def _forced_cells(world, graph, dynamics) -> tuple[dict[int, list[int]], dict[int, frozenset[str]]]:
    """For each step ``1..`` whose position the dynamics force, the cells that may hold it (and fixed letters).

    Like step 0: the cells containing the forced position ``P A^t x̄`` that
    carry exactly its (closed) labels — or, when none does, every cell
    containing it, with the step's letter fixed to those labels.
    """
    cells, letters = {}, {}
    last = min(forced_steps(dynamics), dynamics.n)
    x = dynamics.x0
    for t in range(1, last + 1):
        x = dynamics.A @ x
        cells[t], letter = _holders(world, graph, x[list(dynamics.position)])
        if letter is not None:
            letters[t] = letter
    return cells, letters


def _holders(world, graph, p) -> tuple[list[int], frozenset[str] | None]:
    """The cells that may hold a sample fixed at position ``p``, and its letter when no cell carries it.

    The sample carries the closed labels of ``p`` (read with the verifier's
    eps).  Normally some cells containing ``p`` carry exactly these; on a
    corner where two regions touch none does (a point of both, a cell of one),
    and then every cell containing ``p`` may hold the sample and its letter is
    fixed to those labels instead of read off the cell.
    """
    eps = geometry_tolerance(world)
    here = world.labels_at(p, tol=eps)
    holders = locate(graph, p, tol=eps)
    exact = [c for c in holders if graph.nodes[c]["cell"].labels == here]
    return (exact, None) if exact else (list(holders), here)


def stutter_invariant(formula: Formula) -> bool:
    """Whether ``formula`` has no ``X``: then its truth depends only on the visits, not on their durations."""
    seen, todo = set(), [formula]
    while todo:
        f = todo.pop()
        if isinstance(f, Next):
            return False
        if id(f) not in seen:
            seen.add(id(f))
            todo.extend(f.children())
    return True


def _timed_plan(problem, world, formula, witness, *, session, free_end, samples_only, deadline, stats, answer,
                max_horizon=None, finish=lambda found: found) -> Plan | None:
    """The first mode: the witness's visits, durations chosen by the LP (:mod:`ltlplan.planner.timing`), then shortened.

    For a formula without ``X`` every timing of the visits of the product's
    witness lasso has the witness's word up to stuttering, so it satisfies the
    formula; the timing search finds one the dynamics can fly, and
    :func:`~ltlplan.planner.timing.compress` shortens it within the time
    limit.  None when no timing was found (the exact search takes over).
    """
    visits, loop_visit = collapse(witness.cells, witness.loop)
    last = len(visits) - 1
    shapes = []
    if loop_visit == last:  # the witness ends by staying in its last cell
        shapes.append(dict(loop_visit=None) if free_end else dict(rest=True))
    shapes.append(dict(loop_visit=loop_visit))
    t0 = time.perf_counter()
    calls0 = session.stats.calls
    try:
        for shape in shapes:
            timing = retime(problem, visits, deadline=deadline, session=session, **shape,
                            **({} if max_horizon is None else {"max_total": max_horizon + 1}))
            if timing is None:
                continue
            stats.extra["time_first_plan_s"] = time.perf_counter() - stats.started
            stats.extra["first_horizon"] = timing.K
            # Shortening is anytime; it gets a budget in proportion to what finding the plan took, so a
            # plan found in 0.4 s is not held back for seconds of shortening (maze4 at dt 0.5 under load:
            # first plan 0.42 s, compression to 5.5 s; docs/benchmarks.md "Sampling rate").
            found_in = time.perf_counter() - stats.started
            timing = compress(problem, timing, session=session, deadline=min(deadline, time.perf_counter() + max(
                SHORTEN_MIN_S, SHORTEN_FACTOR * found_in)))
            if max_horizon is not None and timing.K > max_horizon:
                continue
            found = _make_plan(answer, timing.cells, timing.loop, timing.result, world, "free" if free_end else "stay")
            t = time.perf_counter()
            verdict = verify_plan(found, world, formula, samples_only=samples_only)
            stats.time_verify_s += time.perf_counter() - t
            if verdict.ok:
                stats.lp_calls += session.stats.calls - calls0
                stats.time_lp_s += time.perf_counter() - t0
                stats.extra["timing_visits"] = len(visits)
                stats.extra["time_timing_s"] = time.perf_counter() - t0
                found = finish(found)
                return dataclasses.replace(found, stats=answer(SAT, timing.K).stats)
            stats.verification_failures += 1
            stats.extra.setdefault("verification_messages", []).append(verdict.violation)
    finally:
        stats.extra["time_timing_s"] = time.perf_counter() - t0
    stats.lp_calls += session.stats.calls - calls0
    return None


def _finish(found, *, problem, session, world, formula, objective, samples_only, answer, end, stats) -> Plan:
    """``found`` (verified) re-solved for ``objective`` if that verifies too, its quality in the stats."""
    return quality.finish(
        found, problem=problem, session=session, world=world, formula=formula, objective=objective, extra=stats.extra,
        rebuild=lambda result: _make_plan(answer, found.cells, found.loop, result, world, end),
        verify=lambda p: verify_plan(p, world, formula, samples_only=samples_only),
    )


def _make_plan(answer, cells_, loop, result, world, end: str) -> Plan:
    """The plan of a feasible candidate; its labels are the closed regions at each sample (the semantics' letters)."""
    robot = world.robot
    extra = {}
    if getattr(robot, "model", None) == "unicycle":
        from ltlplan.world.models import unicycle_controls

        extra["unicycle"] = unicycle_controls(robot, result.states, result.inputs)
    P = result.states[:, list(robot.position)]
    eps = geometry_tolerance(world)  # the labels as the verifier reads them
    return answer(
        SAT,
        len(cells_) - 1,
        loop=loop,
        cells=tuple(cells_),
        labels=tuple(world.labels_at(p, tol=eps) for p in P),
        states=result.states,
        inputs=result.inputs,
        extra=extra,
    )


def _dynamics(robot) -> dict:
    d = {"A": np.asarray(robot.A), "B": np.asarray(robot.B), "position": tuple(robot.position)}
    if getattr(robot, "dt", None) is not None:
        d["dt"] = float(robot.dt)  # the plan's time stamps t_k = k·dt
    return d


def _check_atoms(formula: Formula, world) -> None:
    unknown = sorted(atoms(formula) - set(world.regions))
    if unknown:
        names = ", ".join(sorted(world.regions)) or "none"
        raise SpecError(
            f"{', '.join(repr(a) for a in unknown)} {'is not a region' if len(unknown) == 1 else 'are not regions'}"
            f" of the world {world.source or ''} (its regions: {names})".replace("  ", " ")
        )


def _initial_cells(world, graph, *, exact: bool = False) -> tuple[list[int], frozenset[str] | None]:
    """The cells that may hold step 0, and the letter of step 0 when no cell carries x0's labels (:func:`_holders`).

    ``exact=True`` (LTLf, whose emptiness check reads letters off cells)
    refuses the case where the letter must be fixed.
    """
    robot = world.robot
    p0 = np.asarray(robot.x0, float)[list(robot.position)]
    cands, letter = _holders(world, graph, p0)
    if cands and (letter is None or not exact):
        return cands, letter
    here = world.labels_at(p0, tol=geometry_tolerance(world))
    raise WorldError(
        f"the start position {tuple(float(x) for x in p0)} lies on the boundary of regions "
        f"{sorted(here)} where no cell carries exactly these labels; move x0 into a region's interior or out of it",
        source=world.source,
        path="robot.x0",
    )
