"""Independent verification of a team plan: every robot as one robot, then what only a team has.

The semantics is the one of ``docs/design-teams.md``.  With robots i, their
one-robot worlds ``world.view(i)`` and AP the spec's atoms:

1. every robot's part by the one-robot checks (:func:`~ltlplan.verify.robot.check_robot`:
   its stated robot, dynamics, inputs, bounds, samples and path pieces in free
   space), its labels faithful for the regions the spec reads of it
   (:func:`~ltlplan.world.team.regions_of`);
2. the separation d, exactly: on step t both robots follow quadratic Bézier
   pieces over the same s ∈ [0, 1] (a chord is the degenerate one), so the
   relative position ``Δ(s) = p_i(s) − p_j(s)`` is the quadratic Bézier of the
   differences of the control points and ``f(s) = ‖Δ(s)‖² − d²`` a quartic,
   whose minimum over [0, 1] is at s ∈ {0, 1} or at a real root of the cubic
   ``f'`` in (0, 1) (:func:`closest_approach`).  The pair is separated on the
   step iff that minimum is ``>= −eps·d``.  No sampling;
3. the team's letters between samples.  Each robot's letter switches at most
   once on its piece (the one-robot rule, item 1), at its own s_i; the team's
   letter on step t is therefore ``W_t`` before the first s_i, ``W_{t+1}`` after
   the last, and between them the letters of the robots switched so far
   (:func:`between_letters`, the robots ordered and grouped by
   :func:`~ltlplan.verify.pathcheck.switch_order`).
   For a formula without ``X`` (:func:`~ltlplan.spec.transform.stutter_invariant`)
   the run is judged on the **refined word** (:func:`refined_run`): the sample
   word with those letters inserted on every step in order, a lasso's loop
   index moved with them.  The refined word is the letter sequence of the
   continuous trace with each constant stretch read once more or less often,
   i.e. stutter-equivalent to any dense sampling that sees every stretch, and
   an ``X``-free formula cannot tell stutter-equivalent words apart (Peled &
   Wilke 1997 for LTL; the same induction for the finite LTLf and no-loop
   semantics, which an ``X``-free formula reads only through U/R witnesses).
   So the verdict is the continuous trace's.  A formula with ``X`` reads the
   sample word, whose meaning it is defined on; there the team's letter may
   switch at most once a step (the switch points of all robots merged,
   :func:`~ltlplan.verify.pathcheck.switch_problem`), so that the sample
   word is the trace's word;
4. the run: the team word ``W_t`` (:func:`~ltlplan.world.team.team_letter` of the
   robots' labels, restricted to AP; refined by item 3 without ``X``) under the
   question's semantics and end rule, as for one robot; an end at rest needs
   every robot to hold its last state.

Switch points closer than the verifier's rounding (both pieces move less than
it between them) are one point, as for one robot's regions: their order is
not told apart and no letter is inserted between them.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from itertools import combinations

import numpy as np

from ltlplan.errors import TimeLimitReached
from ltlplan.options import StoppedIn
from ltlplan.plans import SAT, Plan, TeamPlan
from ltlplan.plans.inputs import as_world
from ltlplan.spec import atoms, holds_finite, holds_lasso, parse
from ltlplan.spec.formula import Formula
from ltlplan.spec.parser import known_atoms, unknown_atom_message
from ltlplan.spec.semantics import holds_ltlf
from ltlplan.spec.transform import stutter_invariant
from ltlplan.verify.motion import end_at_rest
from ltlplan.verify.pathcheck import fmt_point, switch_order, switch_problem
from ltlplan.verify.question import TOLERANCE, Verdict, claim_notes, describe_question, geometry_tolerance
from ltlplan.verify.robot import check_robot, check_start
from ltlplan.verify.unicycle import unicycle_block
from ltlplan.world.team import regions_of, team_letter


def as_quadratic(ctrl: np.ndarray) -> np.ndarray:
    """The control points of a path piece as a quadratic Bézier (3, w): a chord's middle point is its midpoint."""
    ctrl = np.asarray(ctrl, float)
    if len(ctrl) == 3:
        return ctrl
    return np.array([ctrl[0], 0.5 * (ctrl[0] + ctrl[-1]), ctrl[-1]])


def apart_by_axis(a: np.ndarray, b: np.ndarray, d: float) -> bool:
    """Whether two path pieces on the same step are at least ``d`` apart at every s, by their control points' box.

    ``Δ(s)`` lies in the convex hull of the control points' differences ``Δ_k``; when for some coordinate c every
    ``Δ_k,c ≥ d`` (or every ``Δ_k,c ≤ −d``) the hull lies in that half-space, so ``‖Δ(s)‖₂ ≥ |Δ_c(s)| ≥ d`` for
    all s.  A cheap exact sufficient test before :func:`closest_approach` (False says nothing).
    """
    diff = as_quadratic(a) - as_quadratic(b)
    return bool(np.any(diff.min(axis=0) >= d) or np.any(diff.max(axis=0) <= -d))


def closest_approach(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """``(min_s ‖γ_a(s) − γ_b(s)‖₂, argmin)`` over s ∈ [0, 1] for two path pieces on the same step, exactly.

    With ``Δ_k`` the differences of the quadratic control points, ``Δ(s) = c + b s + a s²`` with ``c = Δ₀``,
    ``b = 2(Δ₁ − Δ₀)``, ``a = Δ₀ − 2Δ₁ + Δ₂``; ``‖Δ(s)‖²`` is a quartic whose derivative
    ``4|a|² s³ + 6 a·b s² + 2(|b|² + 2 a·c) s + 2 b·c`` has at most three real roots; the minimum is at one
    of them inside [0, 1] or at an end.  Each root is polished by a Newton step.
    """
    d = as_quadratic(a) - as_quadratic(b)
    c0, c1, c2 = d[0], 2 * (d[1] - d[0]), d[0] - 2 * d[1] + d[2]
    quartic = np.array([c2 @ c2, 2 * (c2 @ c1), c1 @ c1 + 2 * (c2 @ c0), 2 * (c1 @ c0), c0 @ c0])
    cubic = np.polyder(quartic)
    candidates = [0.0, 1.0]
    if np.any(cubic != 0):
        for r in np.roots(cubic):
            if abs(r.imag) > 1e-9 * (1 + abs(r.real)):
                continue
            s = float(r.real)
            slope = np.polyval(np.polyder(cubic), s)
            if slope != 0:
                s -= float(np.polyval(cubic, s) / slope)
            if -1e-12 <= s <= 1 + 1e-12:
                candidates.append(min(1.0, max(0.0, s)))
    values = [(float(np.linalg.norm(c0 + c1 * s + c2 * s * s)), s) for s in candidates]
    return min(values)


def verify_team_plan(
    plan: TeamPlan | str | os.PathLike,
    world,
    formula: Formula | str,
    *,
    free_end: bool = False,
    semantics: str = "ltl",
    samples_only: bool = False,
    tol: float = TOLERANCE,
    deadline: float | None = None,
) -> Verdict:
    """Check a team ``plan`` against a team ``world`` and ``formula`` under the caller's question (module docstring).

    The question's keywords and defaults are :func:`~ltlplan.verify.verifier.verify_plan`'s; ``samples_only`` also
    checks the separation at the samples only.  A one-robot world is a team of one named ``"robot"``.  Past
    ``deadline`` (:func:`time.perf_counter`) the check stops with :class:`~ltlplan.errors.TimeLimitReached`
    (stage ``"verification"``): no verdict, never an acceptance.
    Raises :class:`~ltlplan.errors.WorldError` (``robots.NAME.x0``) for a robot that cannot start where the world
    puts it; ValueError for an unknown ``semantics``.
    """
    if semantics not in ("ltl", "ltlf"):
        raise ValueError(f"semantics must be 'ltl' or 'ltlf', not {semantics!r}")
    if isinstance(plan, (str, os.PathLike)):
        from ltlplan.plans import load_plan

        plan = load_plan(plan, warn_times=False)
    world = as_world(world)
    formula = parse(formula) if isinstance(formula, str) else formula
    free_end = bool(free_end) or semantics == "ltlf"
    for name in world.robots:
        check_start(world.view(name), path=f"robots.{name}.x0" if world.is_team else "robot.x0")
    violation, word = _first_violation(plan, world, formula, free_end=free_end, semantics=semantics,
                                       samples_only=samples_only, tol=tol, deadline=deadline)
    return Verdict(violation is None, violation, word,
                   checked=describe_question(semantics=semantics, free_end=free_end, samples_only=samples_only),
                   notes=claim_notes(plan, semantics=semantics, free_end=free_end) if isinstance(plan, TeamPlan) else ())


def _letters_between(checks: Mapping, K: int, eps: float, letter: Callable, between: list, *,
                     refine: bool, deadline: float | None = None) -> str | None:
    """Item 3: with ``refine`` the team's letters inside each step into ``between``; else the merged switch points'
    problem (at most one switch a step), in words, or None."""
    names = list(checks)
    for t in range(K):
        _check_time(deadline)
        if refine:
            switches = [(min(e[0] for e in checks[name].events[t]), name, checks[name].ctrl[t])
                        for name in names if checks[name].events[t]]
            between.append(between_letters({name: checks[name].word[t] for name in names},
                                           {name: checks[name].word[t + 1] for name in names},
                                           switch_order(switches, eps), letter))
            continue
        merged = [(s, f"{name}.{r}", kind, checks[name].ctrl[t]) for name in names for s, r, kind in checks[name].events[t]]
        bad = switch_problem(merged, eps)
        if bad:
            return f"step {t}: the team's labels: {bad}"
    return None


def _check_time(deadline: float | None) -> None:
    """TimeLimitReached (stage verification) once ``deadline`` has passed."""
    if deadline is not None and time.perf_counter() > deadline:
        raise TimeLimitReached("the time limit", stage=StoppedIn.VERIFICATION)


def _first_violation(plan, world, formula: Formula, *, free_end: bool, semantics: str, samples_only: bool,
                     tol: float, deadline: float | None = None) -> tuple[str | None, tuple[frozenset[str], ...]]:
    """The first violation of the team checks (None if there is none) and the team's word, once known."""
    if isinstance(plan, Plan):
        return "the plan is a one-robot plan, the world a team: a team plan has one part per robot", ()
    if plan.status != SAT:
        return f"the plan's status is {plan.status.value}, not sat: there is no trajectory to check", ()
    names = list(world.robots)
    if set(plan.robots) != set(names):
        return (f"robots: the plan has {sorted(plan.robots)}, the world's robots are {sorted(names)}"
                " (the plan was made for another team)"), ()
    ap = frozenset(atoms(formula))
    robots, counts = (tuple(names), tuple(world.team_atoms)) if world.is_team else ((), ())
    unknown = sorted(ap - known_atoms(world.regions, robots=robots, team_atoms=counts))
    if unknown:
        return "spec: " + unknown_atom_message(unknown[0], world.regions, robots=robots, team_atoms=counts), ()

    checks = {}
    for name in names:
        _check_time(deadline)
        view = world.view(name)
        rc = check_robot(plan.robots[name], view, regions_of(world, name, ap), samples_only=samples_only, tol=tol,
                         where=f"robot {name!r}: ", deadline=deadline)
        if rc.violation is not None:
            return rc.violation, ()
        checks[name] = rc
    K = plan.horizon

    bad = separation_violation(plan, world, checks, samples_only=samples_only, deadline=deadline)
    if bad:
        return bad, ()
    letter = lambda labels: team_letter(world, labels) & ap
    between: list[tuple[frozenset[str], ...]] = []
    if not samples_only:
        bad = _letters_between(checks, K, geometry_tolerance(world), letter, between,
                               refine=stutter_invariant(formula), deadline=deadline)
        if bad:
            return bad, ()

    word = tuple(letter({name: checks[name].word[t] for name in names}) for t in range(K + 1))
    return _run_problem(plan, world, formula, word, between, free_end=free_end, semantics=semantics, tol=tol), word


def _run_problem(plan: TeamPlan, world, formula: Formula, word: tuple, between: list, *, free_end: bool,
                 semantics: str, tol: float) -> str | None:
    """Item 4: the team's run (its word refined by ``between``) under the question, an end at rest, the unicycle blocks."""
    K, names = plan.horizon, list(world.robots)
    run, at = refined_run(word, between)
    refined = len(run) > len(word)
    if semantics == "ltlf":
        if plan.loop is not None:
            return f"spec: an LTLf plan is a finite run, but this one loops back to step {plan.loop}"
        holds, shape = holds_ltlf(formula, run), "the finite run (LTLf semantics)"
    elif plan.loop is not None:
        l = plan.loop
        if word[K] != word[l]:
            return f"loop: the team's labels at step {K} {sorted(word[K])} differ from those at step {l} {sorted(word[l])}"
        holds, shape = holds_lasso(formula, run[:at[K]], at[l]), f"the lasso (loop back to step {l})"
    elif not free_end:
        holds, shape = holds_lasso(formula, run, at[K]), f"the run that stays at step {K} forever"
        if holds:
            for name in names:
                bad = end_at_rest(plan.robots[name], world.robots[name], tol, where=f"robot {name!r}: ")
                if bad:
                    return bad
    else:
        holds, shape = holds_finite(formula, run), "the finite run (pessimistic semantics, free end)"
    for name in names:
        part = plan.robots[name]
        bad = unicycle_block(part, world.robots[name], part.states, part.inputs, tol)
        if bad:
            return f"robot {name!r}: {bad}"
    if not holds:
        how = (f" (its word refined by the letters between samples: {len(run) - len(word)} inserted)"
               if refined else "")
        return f"spec: {shape} of the team{how} does not satisfy {formula}"
    return None


def between_letters(before: Mapping[str, frozenset[str]], after: Mapping[str, frozenset[str]],
                    order: Sequence[Sequence[str]], letter: Callable[[dict], frozenset[str]]) -> tuple[frozenset[str], ...]:
    """The team's letters strictly between two samples: after each group of ``order`` but the last has switched.

    ``before``/``after``: each robot's labels at the step's samples; ``order``: the robots that switch on the step,
    grouped by switch point in the order of s (:func:`~ltlplan.verify.pathcheck.switch_order`).  After groups
    1..g have switched the robots in them have their ``after`` labels, the others their ``before`` labels; the
    letter after the last group is ``letter(after)`` itself, the next sample's.
    """
    switched: set[str] = set()
    out = []
    for group in order[:-1]:
        switched.update(group)
        out.append(letter({name: (after if name in switched else before)[name] for name in before}))
    return tuple(out)


def refined_run(word: Sequence[frozenset[str]], between: Sequence[Sequence[frozenset[str]]]) -> tuple[tuple, tuple[int, ...]]:
    """The sample ``word`` with ``between[t]`` inserted after letter t, and where each sample's letter now is.

    ``(run, at)``: ``run[at[t]] == word[t]``; a lasso looping from step l to K is ``run[:at[K]]`` looping to
    ``at[l]``.  No ``between`` (samples only, or a formula with ``X``): the word itself.
    """
    run: list[frozenset[str]] = []
    at = []
    for t, w in enumerate(word):
        at.append(len(run))
        run.append(w)
        if t < len(between):
            run.extend(between[t])
    return tuple(run), tuple(at)


def separation_violation(plan: TeamPlan, world, checks, *, samples_only: bool = False,
                         deadline: float | None = None) -> str | None:
    """The first step and pair closer than ``world.separation`` along their paths (at the samples with ``samples_only``)."""
    d = world.separation
    if d <= 0:
        return None
    eps = geometry_tolerance(world)
    names = list(world.robots)
    K = plan.horizon
    for t in range(max(K, 1)):
        _check_time(deadline)
        for i, j in combinations(names, 2):
            if K == 0 or samples_only:
                ends = [0, 1] if K else [0]
                pts = [(plan.robots[i].positions[min(t + e, K)], plan.robots[j].positions[min(t + e, K)], float(e)) for e in ends]
                dist, s, pi, pj = min((float(np.linalg.norm(p - q)), s, p, q) for p, q, s in pts)
            else:
                ci, cj = checks[i].ctrl[t], checks[j].ctrl[t]
                if apart_by_axis(ci, cj, d):  # then the distance is >= d along the whole step
                    continue
                dist, s = closest_approach(ci, cj)
                pi, pj = _point(ci, s), _point(cj, s)
            if dist * dist - d * d < -eps * d:
                return (f"separation: robots {i!r} at {fmt_point(pi)} and {j!r} at {fmt_point(pj)} are {dist:.6g} m apart"
                        f" on step {t} (s = {s:.6g}), closer than the separation {d:g} m")
    return None


def _point(ctrl: np.ndarray, s: float) -> np.ndarray:
    q = as_quadratic(ctrl)
    return (1 - s) ** 2 * q[0] + 2 * s * (1 - s) * q[1] + s * s * q[2]
