"""The team planner: a mission that splits into one part per robot, planned robot by robot, then jointly.

When the formula is a conjunction ``φ = ⋀_k φ_k`` whose every conjunct reads the
atoms of one robot only (``i.r``), robot i's part ``φ_i`` (its conjuncts, ``i.r``
read as ``r``) is a one-robot mission in its own world (``world.view(i)``), and
:func:`~ltlplan.planner.search.plan` plans it.  Then:

* some robot's part is ``unsat`` → the team is ``unsat``: a team plan would give
  that robot a run satisfying its part in its own world (the team word read on
  robot i's atoms is robot i's own word, with stutters where the letters
  between samples are inserted, which its ``X``-free part cannot tell; with
  ``X`` the team letter switches once a step, so no letter is inserted; and
  the team only adds constraints: separation), so the proof for one robot is a
  proof for the team;
* every part is ``sat`` → the parts are put on one horizon (:func:`~ltlplan.planner.team_priorities.combine`:
  a lasso repeats its loop, an end at rest holds still; with loops the team's
  loop starts at ``L = max l_i`` and has the period ``lcm(p_i)``), and the team
  plan is judged by the team verifier (:func:`~ltlplan.verify.team.verify_team_plan`),
  the separation included.  Robot by robot (:func:`~ltlplan.planner.team_priorities.prioritize`): the fewest
  start delays that keep it clear of the robots before it (:func:`~ltlplan.planner.team_priorities.delays`),
  else it is planned again against their fixed runs, alone and then together
  with a robot it meets (:func:`~ltlplan.planner.team_repair.repair`); a robot
  that cannot be repaired goes first in one more pass.  When that fails too, the joint search
  (:func:`~ltlplan.planner.team_joint.plan_joint`) is tried: its plan, or its
  proof that none exists (``unsat``), is the answer; otherwise the answer is
  ``unknown`` (``stopped_in "separation"``, with the pair and step in
  ``stats.verification_messages``): the robots planned apart might be kept
  apart by a longer joint search;
* a mission with "some robot" atoms ``r`` → a robot is named for each
  (:func:`~ltlplan.planner.team_assign.strengthen`, a stronger mission that
  splits), planned as above and verified against the mission posed; failing
  that (never ``unsat``: the stronger mission's proofs are not the mission's),
  the joint search decides;
* otherwise (a conjunct mixing robots, a count) → the joint search decides:
  :mod:`ltlplan.planner.team_joint`.

``stats.team_stage`` says which stage produced a plan (``delays``,
``repair``, ``joint``; ``assignment+`` first when robots were named).

``ltlplan.plan`` (:func:`plan`) sends team worlds here and one-robot worlds to
:func:`~ltlplan.planner.search.plan`.
"""

from __future__ import annotations

import functools
import os
import time
from dataclasses import replace

from ltlplan import verify
from ltlplan.errors import SizeLimitReached, TimeLimitReached
from ltlplan.options import DEFAULT_EXPLAIN, StoppedIn
from ltlplan.planner import search
from ltlplan.planner.budget import Budget
from ltlplan.plans import SAT, STAY, UNKNOWN, UNSAT, Plan, TeamPlan
from ltlplan.plans.inputs import as_mission, as_world
from ltlplan.plans.inputs import check_formula_atoms as check_atoms
from ltlplan.plans import PlanStats
from ltlplan.planner.team_joint import Tally, plan_joint, setup
from ltlplan.planner.team_proof import MAX_STATES, UNSAT_SEPARATION, separation_proof
from ltlplan.planner.team_assign import strengthen
from ltlplan.planner.team_periods import aligned
from ltlplan.planner.team_priorities import JOINT_ROBOTS, MAX_DELAY, TIME_LIMIT, prioritize
from ltlplan.planner.team_runs import team_graphs
from ltlplan.verify import verify_team_plan
from ltlplan.spec import atoms, parse
from ltlplan.spec.formula import And, Atom, Constant, Formula
from ltlplan.spec.headers import resolve_semantics
from ltlplan.spec.transform import substitute
from ltlplan.world.fingerprint import fingerprint

#: The most violations kept in a team run's stats.
MAX_MESSAGES = 5
#: The share of the time left that the delays and the repair may take before the joint search.
REPAIR_SHARE = 0.6
#: The same for a team of more than :data:`~ltlplan.planner.team_priorities.JOINT_ROBOTS` robots, whose joint
#: search rarely ends in time.
REPAIR_SHARE_LARGE = 0.85
#: The share of the time left the separation proof may take before the repair (:func:`_plan_parts`).
PROOF_SHARE = 0.2
#: The share of the time left that re-timing the robots' loops to one period may take (:mod:`team_periods`).
ALIGN_SHARE = 0.2
#: The share of the time left that a strengthened "some robot" mission may take before the joint search.
ASSIGNMENT_SHARE = 0.6
#: The stats counters a team run sums over its robots' runs.
_SUMMED = ("iterations", "sat_calls", "lp_calls", "clauses_learned", "time_abstraction_s", "time_automaton_s",
           "time_sat_s", "time_lp_s")


def conjuncts(f: Formula) -> list[Formula]:
    """The conjuncts of ``f``'s top-level ``&`` chain, left to right (``f`` itself when it is no conjunction)."""
    out, todo = [], [f]
    while todo:
        g = todo.pop()
        if isinstance(g, And):
            todo += [g.right, g.left]
        else:
            out.append(g)
    return out


def split(formula: Formula, world) -> tuple[dict[str, list[Formula]] | None, str | None]:
    """Each robot's conjuncts of ``formula`` (those reading its atoms ``i.r`` only), or None and why it does not split.

    A conjunct without atoms (``true``, ``false``) goes to the first robot.
    """
    robots = list(world.robots)
    parts: dict[str, list[Formula]] = {name: [] for name in robots}
    for k, c in enumerate(conjuncts(formula)):
        owners = set()
        for a in sorted(atoms(c)):
            robot, dot, region = a.partition(".")
            if not dot or robot not in world.robots:
                what = "a team atom (a count)" if a in world.team_atoms else "a 'some robot' atom"
                return None, f"conjunct {k + 1} ({c}) reads {what} '{a}'"
            owners.add(robot)
        if len(owners) > 1:
            return None, f"conjunct {k + 1} ({c}) reads robots {', '.join(sorted(owners))} together"
        parts[owners.pop() if owners else robots[0]].append(c)
    return parts, None


def conjunction(fs) -> Formula:
    """``f_1 & ... & f_n`` (``true`` for none)."""
    out = None
    for f in fs:
        out = f if out is None else And(out, f)
    return Constant(True) if out is None else out


def own_part(conjs, name: str, world) -> Formula:
    """Robot ``name``'s conjuncts as a one-robot mission: ``name.r`` read as ``r``."""
    return substitute(conjunction(conjs), {f"{name}.{r}": Atom(r) for r in world.regions})


def plan_team(world, spec: str | Formula, *, timeout: float = 60.0, max_delay: int = MAX_DELAY, **options) -> TeamPlan:
    """Plan a team mission (module docstring); ``options`` are ``plan``'s.

    ``max_delay``: the most steps a robot may start late to keep clear of the robots before it
    (:func:`~ltlplan.planner.team_priorities.delays`).
    """
    started = time.perf_counter()
    formula = parse(spec) if isinstance(spec, str) else spec
    check_atoms(formula, world)
    budget = Budget.of(timeout, started=started)
    parts, _ = split(formula, world)
    if parts is not None:
        return _plan_parts(world, formula, parts, budget=budget, started=started, max_delay=max_delay,
                           options=options, strengthened=False)
    strong = strengthen(formula, world)
    strong_parts = split(strong, world)[0] if strong is not None else None
    if strong_parts is not None:  # a "some robot" mission: a robot named for each station, verified on the original
        found = _plan_parts(world, formula, strong_parts, budget=Budget(budget.share(ASSIGNMENT_SHARE)),
                            started=started, max_delay=max_delay, options=options, strengthened=True)
        if found.status == SAT:
            return replace(found, stats=replace(found.stats, team_stage=f"assignment+{found.stats.team_stage}"))
    # the mission couples the robots: only the joint search decides it
    return _joint(world, formula, budget, options, started=started)


def _joint(world, formula: Formula, budget: Budget, options: dict, *, started: float,
           graphs: dict | None = None) -> TeamPlan:
    """The joint search with the time left and ``plan``'s ``options`` (an LTLf mission's end is free).

    Its total time counts from ``started``: the stages before it are part of the answer's cost.  ``graphs``: the
    robots' cell graphs when the caller has them (:func:`~ltlplan.planner.team_runs.team_graphs`).
    """
    semantics = options.get("semantics", "ltl")
    free_end = bool(options.get("free_end", False)) or semantics == "ltlf"
    rest = {k: v for k, v in options.items() if k not in ("semantics", "free_end")}
    found = plan_joint(world, formula, timeout=budget.sub_timeout(), semantics=semantics, free_end=free_end,
                       graphs=graphs, **rest)
    return replace(found, stats=replace(found.stats, time_total_s=time.perf_counter() - started))


def _plan_parts(world, formula: Formula, parts: dict[str, list[Formula]], *, budget: Budget, started: float,
                max_delay: int, options: dict, strengthened: bool) -> TeamPlan:
    """Each robot's part planned alone, then delays and repair (``team_priorities.prioritize``), then the joint search.

    ``strengthened``: ``parts`` split a mission stronger than ``formula`` (:func:`~ltlplan.planner.team_assign.strengthen`):
    no ``unsat`` from it (an ``unknown`` instead), no joint search here (the caller runs it on ``formula``), and
    the team plan is verified against ``formula`` itself.
    """
    fp = fingerprint(world)
    semantics = options.get("semantics", "ltl")
    free_end = bool(options.get("free_end", False)) or semantics == "ltlf"
    samples_only = bool(options.get("samples_only", False))
    text = str(formula)
    graphs = team_graphs(world)
    plans: dict[str, Plan] = {}
    for name, conjs in parts.items():
        part = own_part(conjs, name, world)
        result = search.plan(world.view(name), part, timeout=budget.sub_timeout(), graph=graphs[name], **options)
        plans[name] = result
        if result.status == UNSAT and not strengthened:
            reason = f"the part of robot {name!r} alone ({part}) is unsat: {result.stats.unsat_reason or 'proven'}"
            return _answer(UNSAT, text, result.horizon, plans, started, semantics=semantics, free_end=free_end,
                           world_fp=fp,
                           unsat_reason=reason, lemmas=result.stats.unsat_lemmas)
        if result.status != SAT:
            message = (f"the part of robot {name!r} alone ({part}): {result.status} "
                       f"(stopped in {result.stats.stopped_in or 'a proof of the stronger mission'})")
            return _answer(UNKNOWN, text, result.horizon, plans, started, semantics=semantics, free_end=free_end,
                           world_fp=fp, stopped_in=result.stats.stopped_in or StoppedIn.UNPROVEN, messages=(message,))
    if semantics == "ltl" and not free_end:  # lassos of different periods: one period, not their lcm
        plans = aligned(plans, world, formula, samples_only=samples_only, deadline=budget.share(ALIGN_SHARE),
                        graphs=graphs)
    joint_after = not strengthened
    if joint_after and semantics == "ltl" and not free_end:
        # the separation proof costs a fraction of a second and declines large worlds and teams at once; the
        # repair it may spare (robot by robot, bound by bound) is the run's longest stage when no plan exists
        reason = separation_refutes(world, formula, samples_only=samples_only, deadline=budget.share(PROOF_SHARE),
                                    graphs=graphs)
        if reason is not None:
            return _answer(UNSAT, text, 0, plans, started, semantics=semantics, free_end=free_end, world_fp=fp,
                           unsat_reason=reason)
    checked = time.perf_counter()
    tally = Tally()
    team, failures, repaired = prioritize(
        plans, parts, world, spec=text, semantics=semantics, free_end=free_end, samples_only=samples_only,
        max_delay=max_delay, deadline=budget.share(REPAIR_SHARE if len(world.robots) <= JOINT_ROBOTS else
                                                   REPAIR_SHARE_LARGE) if joint_after else budget.deadline, tally=tally,
        explain_method=str(options.get("explain_method", DEFAULT_EXPLAIN.value)), graphs=graphs)
    if team is not None and strengthened:
        why = _fails_posed(team, world, formula, free_end=free_end, semantics=semantics, samples_only=samples_only,
                           deadline=budget.deadline)
        if why is not None:
            failures.append(why)
            team = None
    verify_s = time.perf_counter() - checked
    if team is None and joint_after and any(f.startswith("separation") for f in failures):
        joint = _joint(world, formula, budget, options, started=started, graphs=graphs)
        if joint.status in (SAT, UNSAT):  # a plan, or the joint proof that none exists
            return joint
    if team is None:
        return _answer(UNKNOWN, text, max(p.horizon for p in plans.values()), plans, started, semantics=semantics,
                       free_end=free_end, world_fp=fp, stopped_in=_stopped_in(failures),
                       messages=failures[-MAX_MESSAGES:], verify_s=verify_s, tally=tally)
    stats = _stats(plans, started, free_end=free_end, verify_s=verify_s, tally=tally,
                   verification_failures=len(failures), verification_messages=tuple(failures[-MAX_MESSAGES:]),
                   team_stage="repair" if repaired else "delays")
    return replace(team, spec=text, stats=stats, world_fingerprint=fp)


def _stopped_in(failures: list[str]) -> str:
    """Where an ``unknown`` of the decomposed planner stopped, read off the violations its stages met."""
    if any(f.startswith("separation") for f in failures):
        return StoppedIn.SEPARATION
    if any("beyond the limit" in f for f in failures):
        return StoppedIn.TEAM_HORIZON
    return StoppedIn.VERIFICATION if any(f.startswith(TIME_LIMIT) for f in failures) else StoppedIn.UNPROVEN


def _fails_posed(team: TeamPlan, world, formula: Formula, *, free_end: bool, semantics: str, samples_only: bool,
                 deadline: float) -> str | None:
    """Why the plan of a stronger mission is no plan of the mission posed (``formula``), or None when it is one."""
    try:
        verdict = verify_team_plan(team, world, formula, free_end=free_end, semantics=semantics,
                                   samples_only=samples_only, deadline=deadline)
    except TimeLimitReached:
        return f"{TIME_LIMIT} verifying the plan of the stronger mission against the mission posed"
    return None if verdict.ok else f"the plan of the stronger mission fails the mission posed: {verdict.violation}"


def separation_refutes(world, formula: Formula, *, samples_only: bool, deadline: float,
                       graphs: dict | None = None) -> str | None:
    """Why a split mission has no team plan when each robot's part alone has one — the separation — or None.

    Only the separation-aware product can refute it: each part's own run, all of them side by side, is a run of
    the product of the proof graphs.  Cheap before a long search: the proof declines at once a team too large
    for it (:data:`~ltlplan.planner.team_proof.MAX_STATES`) and gives no claim at ``deadline``.  ``graphs``: the
    robots' cell graphs when the caller has them.
    """
    if world.separation <= 0 or samples_only or 3 ** len(world.robots) > MAX_STATES:
        return None
    try:
        graphs = graphs or {}
        robots = {n: setup(world, n, formula, samples_only=samples_only, deadline=deadline, graph=graphs.get(n))
                  for n in world.robots}
        return UNSAT_SEPARATION if separation_proof(world, robots, formula, samples_only=samples_only,
                                                    deadline=deadline) else None
    except (TimeLimitReached, SizeLimitReached):
        return None


def _stats(plans: dict[str, Plan], started: float, *, free_end: bool, verify_s: float = 0.0,
           tally: Tally | None = None, **fields) -> PlanStats:
    """The team run's stats: its robots' own runs' counters summed, the repair's added (``tally``), and ``fields``."""
    summed = {k: sum(getattr(p.stats, k) for p in plans.values()) for k in _SUMMED}
    if tally is not None:
        summed["iterations"] += tally.iterations
        summed["sat_calls"] += tally.sat_calls
        summed["lp_calls"] += tally.lp_calls
        summed["clauses_learned"] += tally.lemmas + tally.blocked
    mode = next((p.stats.mode for p in plans.values()), None)
    return PlanStats(mode=mode, end="free" if free_end else STAY, time_verify_s=verify_s,
                     time_total_s=time.perf_counter() - started, **summed, **fields)


def _answer(status, text: str, horizon: int, plans: dict[str, Plan], started: float, *, semantics: str, free_end: bool,
            stopped_in: str | None = None, unsat_reason: str | None = None, lemmas=(), messages=(),
            verify_s: float = 0.0, world_fp: str | None = None, tally: Tally | None = None) -> TeamPlan:
    """An unsat or unknown team plan: the status, the reason, each robot's own run so far (stats and dynamics)."""
    stats = _stats(plans, started, free_end=free_end, verify_s=verify_s, stopped_in=stopped_in, tally=tally,
                   unsat_reason=unsat_reason, unsat_lemmas=tuple(lemmas), verification_messages=tuple(messages))
    parts = {name: Plan(status=p.status, spec=p.spec, horizon=p.horizon, dynamics=p.dynamics, stats=p.stats,
                        semantics=p.semantics, end=p.end) for name, p in plans.items()}
    return TeamPlan(status=status, spec=text, horizon=horizon, robots=parts, stats=stats, semantics=semantics,
                    end="free" if free_end else STAY, world_fingerprint=world_fp)


@functools.wraps(search.plan)
def plan(world, spec, **options):
    world = as_world(world)
    if not world.is_team:
        return search.plan(world, spec, **options)
    mission = as_mission(spec)
    mission.check_atoms(world)
    semantics = resolve_semantics(options.pop("semantics", None), mission.declared)
    return plan_team(world, mission.formula, semantics=semantics, **options)


plan.__doc__ = (search.plan.__doc__ or "") + """
    A team world (``world.is_team``) is planned by :func:`ltlplan.planner.team.plan_team` and the answer is a
    :class:`~ltlplan.plans.team.TeamPlan` (``result.robots["alice"].states``).
    """


@functools.wraps(verify.verify_plan)
def verify_plan(plan, world, formula, **question):
    team_plan = isinstance(plan, TeamPlan) or (isinstance(plan, (str, os.PathLike)) and _is_team_file(plan))
    world = as_world(world)
    if not (team_plan or world.is_team):
        return verify.verify_plan(plan, world, formula, **question)
    mission = as_mission(formula)
    question["semantics"] = resolve_semantics(question.get("semantics"), mission.declared)
    return verify_team_plan(plan, world, mission.formula, **question)


verify_plan.__doc__ = (verify.verify_plan.__doc__ or "") + """
    A team plan or a team world is judged by :func:`ltlplan.verify.team.verify_team_plan`.
    """


def _is_team_file(path) -> bool:
    from ltlplan.plans import load_plan

    return isinstance(load_plan(path, warn_times=False), TeamPlan)
