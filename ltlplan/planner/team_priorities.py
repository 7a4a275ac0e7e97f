"""Priorities in time and in space: the robots' own plans on one horizon, started late or planned again.

:func:`prioritize` keeps a team's own plans apart robot by robot: the fewest start delays that keep robot k
clear of the robots before it (:func:`delays`, the rule of :func:`schedule`), else robot k is planned again
against their fixed runs (:func:`~ltlplan.planner.team_repair.repair`).  :func:`combine` puts the plans on one
horizon.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from ltlplan.errors import TimeLimitReached
from ltlplan.options import DEFAULT_EXPLAIN
from ltlplan.planner.team_joint import Tally
from ltlplan.planner.team_repair import repair
from ltlplan.planner.team_runs import continued, continued_index, delayed, hold_input, sample_labels, settled
from ltlplan.plans import SAT, STAY, Plan, TeamPlan
from ltlplan.spec.formula import Formula
from ltlplan.spec.transform import conjunction
from ltlplan.verify import verify_team_plan
from ltlplan.verify.team import apart_by_axis, closest_approach
from ltlplan.world import World
from ltlplan.world.paths import control_points

#: The longest team horizon the combination writes out (a lasso's period is the lcm of the robots' periods).
MAX_TEAM_HORIZON = 20_000
#: The most steps a robot is started late to keep clear of the robots before it (:func:`schedule`).
MAX_DELAY = 12
#: The share of the repair's time left that one robot's repair may take (a robot that cannot be repaired
#: leaves time for the retry in another order and for the joint search); in a team of more than
#: :data:`JOINT_ROBOTS`, with m robots still to plan, up to 2/m of it, at most half.
ROBOT_SHARE = 0.15
#: The largest team whose joint search is given time after the repair as a matter of course (a larger one's
#: rarely ends in time: its repair takes more).
JOINT_ROBOTS = 4
#: The share of a robot's repair time its repair alone may take before the tries with a conflict partner (which
#: share the rest): alone, it is planned at its own bound against every earlier run, the likelier answer.
ALONE_SHARE = 2 / 3
#: How many conflict partners a robot that cannot be repaired alone is repaired together with, one at a time.
PARTNERS = 2
#: A start delay whose robot comes closer than this fraction of the separation at a sample is not verified.
SAMPLE_SLACK = 0.99
#: How a violation list says that the deadline stopped the scheduling.
TIME_LIMIT = "the time limit ran out"


def prioritize(plans: dict[str, Plan], parts: dict[str, list[Formula]], world, *, spec: str, semantics: str,
               free_end: bool, samples_only: bool, max_delay: int, deadline: float, tally: Tally,
               explain_method: str = DEFAULT_EXPLAIN.value,
               graphs: dict | None = None) -> tuple[TeamPlan | None, list[str], tuple[str, ...]]:
    """The robots' plans kept apart by priorities: a verified team plan, the violations met, the robots repaired.

    Robot by robot in the world's order: the fewest start delays that keep it clear of the robots before it
    (:func:`schedule`'s rule); when none does, :func:`~ltlplan.planner.team_repair.repair` plans it again
    against their fixed runs (infinite runs only: semantics ltl without a free end, every plan a lasso).  When a
    robot cannot be repaired, the pass is run once more with that robot first (its own plan then stands and the
    others yield to it).  Every stage stops at ``deadline``; one robot's repair at a share of the
    time left (:data:`ROBOT_SHARE`, more for the last robots of a large team).  ``graphs``: the robots' cell
    graphs when the caller has them (a cache the repairs fill otherwise).
    """
    can_repair = semantics == "ltl" and not free_end and all(p.loop is not None for p in plans.values())
    failures: list[str] = []
    graphs = {} if graphs is None else dict(graphs)
    order = list(plans)
    for _ in range(2):
        team, repaired, stuck = _pass(order, plans, parts, world, failures, graphs, can_repair=can_repair,
                                      spec=spec, semantics=semantics, free_end=free_end, samples_only=samples_only,
                                      max_delay=max_delay, deadline=deadline, tally=tally,
                                      explain_method=explain_method)
        if team is not None:
            return replace(team, robots={n: team.robots[n] for n in world.robots}), failures, repaired
        if not can_repair or stuck is None or stuck == order[0]:
            break
        order = [stuck] + [n for n in order if n != stuck]
    return None, failures, ()


def _pass(order, plans, parts, world, failures: list[str], graphs: dict, *, can_repair: bool, spec: str,
          semantics: str, free_end: bool, samples_only: bool, max_delay: int, deadline: float, tally: Tally,
          explain_method: str) -> tuple[TeamPlan | None, tuple[str, ...], str | None]:
    """One prioritized pass in ``order``: the team plan, the robots repaired, and the robot that failed (if any).

    The failed robot is None when the deadline stopped the pass.
    """
    chosen: dict[str, Plan] = {}
    repaired: list[str] = []
    team = None
    for k, name in enumerate(order):
        sub = _sub_world(world, order[: k + 1])
        check = conjunction([c for n in order[: k + 1] for c in parts[n]])
        question = dict(spec=spec, semantics=semantics, free_end=free_end, samples_only=samples_only)
        team, trial = delays(chosen, name, plans[name], sub, check, max_delay=max_delay if k else 0,
                             deadline=deadline, failures=failures, **question)
        if team is not None:
            chosen[name] = trial
            continue
        if can_repair and k and time.perf_counter() < deadline:
            team = _repaired(sub, name, chosen, plans, parts, check=check, spec=spec, samples_only=samples_only,
                             explain_method=explain_method, deadline=deadline, tally=tally, graphs=graphs,
                             share=_share(len(order), k))
            if team is not None:
                repaired.append(name)
                chosen = dict(team.robots)
                continue
            failures.append(f"separation: robot {name!r} could not be planned again around "
                            f"{', '.join(map(repr, chosen))}")
        return None, tuple(repaired), name if time.perf_counter() < deadline else None
    return team, tuple(repaired), None


def _share(n: int, k: int) -> float:
    """The share of the repair's time left that robot k of n (in the pass's order) may take (:data:`ROBOT_SHARE`)."""
    return ROBOT_SHARE if n <= JOINT_ROBOTS else max(ROBOT_SHARE, min(0.5, 2 / (n - k)))


def _repaired(world, name: str, chosen: dict[str, Plan], plans: dict[str, Plan], parts: dict[str, list[Formula]], *,
              check: Formula, spec: str, samples_only: bool, explain_method: str, deadline: float, tally: Tally,
              graphs: dict, share: float = ROBOT_SHARE) -> TeamPlan | None:
    """Robot ``name`` planned again around the ``chosen`` robots' runs, else together with a robot it meets.

    First alone (:func:`~ltlplan.planner.team_repair.repair` with the chosen runs pinned); when that fails, the
    pair of ``name`` and each of its first :data:`PARTNERS` conflict partners (:func:`partners`) planned
    together, the other chosen runs pinned: a robot boxed in by an earlier one's run is freed when that robot
    may yield too.  All tries together take at most ``share`` of the time left before ``deadline``.
    """
    pinned = {n: settled(p) for n, p in chosen.items()}
    tries = [(name,)] + [(other, name) for other in partners(chosen, name, plans[name], world)[:PARTNERS]]
    deadline = time.perf_counter() + share * max(0.0, deadline - time.perf_counter())
    for k, free in enumerate(tries):
        now = time.perf_counter()
        if now > deadline:
            return None
        team = repair(world, {n: plans[n] for n in free}, conjunction([c for n in free for c in parts[n]]),
                      {n: p for n, p in pinned.items() if n not in free}, check=check, spec=spec,
                      samples_only=samples_only, explain_method=explain_method,
                      deadline=now + (deadline - now) * (ALONE_SHARE if k == 0 and len(tries) > 1 else 1 / (len(tries) - k)),
                      tally=tally, graphs=graphs)
        if team is not None:
            return team
    return None


def partners(chosen: dict[str, Plan], name: str, plan: Plan, world) -> list[str]:
    """The ``chosen`` robots that robot ``name``'s own ``plan`` comes closer than the separation to, first met first.

    Judged at the samples of the team of ``chosen`` and ``plan`` on one horizon (:func:`combine`); the robots
    never that close follow, nearest first (a conflict between samples is then the likeliest one).
    """
    team, _ = combine({**chosen, name: plan}, world, spec="", semantics="ltl", free_end=False)
    if team is None:
        return list(chosen)
    pos = {n: np.asarray(p.states, float)[:, list(world.robots[n].position)] for n, p in team.robots.items()}
    order = []
    for other in chosen:
        gap = np.linalg.norm(pos[name] - pos[other], axis=1)
        close = np.flatnonzero(gap < world.separation)
        order.append((int(close[0]) if len(close) else len(gap), float(gap.min()), other))
    return [other for *_, other in sorted(order)]


def delays(chosen: dict[str, Plan], name: str, plan: Plan, world, check: Formula, *, spec: str, semantics: str,
           free_end: bool, samples_only: bool, max_delay: int, deadline: float,
           failures: list[str]) -> tuple[TeamPlan | None, Plan | None]:
    """Robot ``name``'s ``plan`` started 0..``max_delay`` steps late beside the ``chosen`` plans: the first that passes.

    Each try is the team of ``chosen`` and the delayed plan on one horizon (:func:`combine`) judged by
    :func:`verify_team_plan` against ``check`` in ``world`` (only when the robot can hold x0 is it delayed).
    Returns the verified team plan and the delayed plan, or (None, None); the violations go to ``failures``.
    """
    robot = world.robots[name]
    tries = range(max_delay + 1) if max_delay and hold_input(robot, robot.x0) is not None else range(1)
    for delay in tries:
        if time.perf_counter() > deadline:
            failures.append(f"{TIME_LIMIT} scheduling robot {name!r}")
            return None, None
        trial = delayed(plan, robot, delay)
        team, why = combine({**chosen, name: trial}, world, spec=spec, semantics=semantics, free_end=free_end)
        if team is None:
            failures.append(why)
            continue
        close = too_close_at_samples(team, world, name) or too_close_on_paths(team, world, name, deadline=deadline)
        if close is not None:  # the verifier would reject it too: its samples and pieces are the paths
            failures.append(close)
            continue
        try:
            verdict = verify_team_plan(team, world, check, free_end=free_end, semantics=semantics,
                                       samples_only=samples_only, deadline=deadline)
        except TimeLimitReached:
            failures.append(f"{TIME_LIMIT} verifying robot {name!r} started {delay} steps late")
            return None, None
        if verdict.ok:
            return team, trial
        failures.append(verdict.violation)
    return None, None


def too_close_at_samples(team: TeamPlan, world, name: str) -> str | None:
    """Why robot ``name`` is clearly too close to another robot at a sample of ``team`` (None if it is not).

    Clearly: closer than :data:`SAMPLE_SLACK` times the separation, well inside the verifier's tolerance, so a
    plan this rejects the verifier rejects too; a cheap first test of a start delay.
    """
    d = world.separation
    if d <= 0:
        return None
    pos = {n: np.asarray(p.states, float)[:, list(world.robots[n].position)] for n, p in team.robots.items()}
    for other in pos:
        if other == name:
            continue
        gap = np.linalg.norm(pos[name] - pos[other], axis=1)
        t = int(np.argmin(gap))
        if gap[t] < SAMPLE_SLACK * d:
            return (f"separation: robots {other!r} and {name!r} are {gap[t]:.5g} m apart at sample {t}, closer than "
                    f"the separation {d:g} m")
    return None


def too_close_on_paths(team: TeamPlan, world, name: str, *, deadline: float = math.inf) -> str | None:
    """Why robot ``name`` is clearly too close to another robot between two samples of ``team`` (None if not).

    The exact closest approach of each of its pieces to the other robot's piece on the same step
    (:func:`~ltlplan.verify.team.closest_approach`), against :data:`SAMPLE_SLACK` times the separation: only
    robot ``name``'s pairs, so a start delay that the verifier would reject for them costs no full verification.
    Past ``deadline`` it stops and says so (the verifier then never runs on this delay).
    """
    d = world.separation
    if d <= 0:
        return None
    X = {n: np.asarray(p.states, float) for n, p in team.robots.items()}
    for other in X:
        if other == name:
            continue
        for t in range(team.horizon):
            if time.perf_counter() > deadline:
                return f"{TIME_LIMIT} checking robot {name!r}'s paths against robot {other!r}"
            a = np.asarray(control_points(world.robots[name], X[name], t), float)
            b = np.asarray(control_points(world.robots[other], X[other], t), float)
            if apart_by_axis(a, b, d):
                continue
            gap, s = closest_approach(a, b)
            if gap < SAMPLE_SLACK * d:
                return (f"separation: robots {other!r} and {name!r} are {gap:.5g} m apart on step {t} "
                        f"(s = {s:.3g}), closer than the separation {d:g} m")
    return None


def schedule(plans: dict[str, Plan], parts: dict[str, list[Formula]], world, *, spec: str, semantics: str = "ltl",
             free_end: bool = False, samples_only: bool = False, max_delay: int = MAX_DELAY,
             deadline: float = math.inf) -> tuple[TeamPlan | None, list[str]]:
    """The robots' plans on one horizon, each robot in turn started up to ``max_delay`` steps late, verified.

    Priorities by time shifts: robot k (in the world's order) waits at x0 for the fewest steps δ_k (only when it can
    hold x0) that make the team of robots 1..k pass :func:`verify_team_plan` on their conjuncts; the others keep their
    delays (:func:`delays`).  Returns the verified team plan (None if no delay worked, or at ``deadline``) and the
    violations met on the way.
    """
    names = list(plans)
    chosen: dict[str, Plan] = {}
    failures: list[str] = []
    team = None
    for k, name in enumerate(names):
        check = conjunction([c for n in names[: k + 1] for c in parts[n]])
        team, trial = delays(chosen, name, plans[name], _sub_world(world, names[: k + 1]), check, spec=spec,
                             semantics=semantics, free_end=free_end, samples_only=samples_only,
                             max_delay=max_delay if k else 0, deadline=deadline, failures=failures)
        if team is None:
            return None, failures
        chosen[name] = trial
    return replace(team, spec=spec), failures


def _sub_world(world, names):
    """``world`` with the robots ``names`` only (and no team atoms: the split missions read none)."""
    if len(names) == len(world.robots):
        return world
    return World(dim=world.dim, workspace=world.workspace, obstacles=world.obstacles, regions=world.regions,
                 source=world.source, description=world.description, robots={n: world.robots[n] for n in names},
                 separation=world.separation)


def combine(plans: dict[str, Plan], world, *, spec: str, semantics: str,
            free_end: bool) -> tuple[TeamPlan | None, str | None]:
    """The robots' sat plans on one horizon, or None and why not (a horizon beyond :data:`MAX_TEAM_HORIZON`).

    Each robot's run continues after its samples as its plan says: a lasso repeats steps ``l..K-1``; a run without
    a loop holds its last state (with :func:`hold_input`; a free end that cannot be held is not continued).  Without loops the team horizon is ``max K_i``; with one, the team's loop
    starts at ``L = max(l_i, and K_j of the robots without one)`` and its period is ``lcm(p_i)``.
    """
    loops = {n: p.loop for n, p in plans.items() if p.loop is not None}
    if not loops:
        K, L = max(p.horizon for p in plans.values()), None
    else:
        L = max([loops[n] if n in loops else p.horizon for n, p in plans.items()])
        period = math.lcm(*(p.horizon - p.loop for p in plans.values() if p.loop is not None))
        K = L + period
    if K > MAX_TEAM_HORIZON:
        return None, (f"the robots' plans combine into {K} steps, beyond the limit {MAX_TEAM_HORIZON} (the lcm of "
                      "their loops' periods)")
    end = "free" if free_end else STAY
    parts = {}
    for name, p in plans.items():
        robot = world.robots[name]
        X, U = continued(p, robot, K)
        if X is None:
            return None, f"robot {name!r}'s run ends at step {p.horizon} in a state it cannot hold, and the team's runs {K} steps"
        labels = sample_labels(world, robot, X)
        cells = tuple(continued_index(p, t) for t in range(K + 1))
        parts[name] = replace(p, spec=spec, horizon=K, loop=L, states=X, inputs=U,
                              cells=tuple(p.cells[c] for c in cells), labels=labels, end=end,
                              file_times=None, world_fingerprint=None,
                              extra={k: v for k, v in p.extra.items() if k != "unicycle"})
    return TeamPlan(status=SAT, spec=spec, horizon=K, robots=parts, loop=L, semantics=semantics, end=end), None


__all__ = ["prioritize", "delays", "schedule", "combine", "too_close_at_samples", "MAX_DELAY", "MAX_TEAM_HORIZON"]
