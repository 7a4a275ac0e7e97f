"""Independent verification of a plan against the world itself (not the cells).

Every ``sat`` plan the planner reports has passed :func:`verify_plan` under
the question it was asked (:class:`~ltlplan.verify.question.Verdict`), and ``ltlplan verify`` runs the same checks on any
plan file under the question its caller asks — the semantics (``"ltl"`` or
``"ltlf"``), the end rule (``free_end``) and ``samples_only``, with the
defaults of :func:`ltlplan.plan` — never the one the plan
claims for itself.  The semantics checked is the one of
``docs/spec-language.md``: with ``p_t = P x_t``, AP the atoms of
the spec, ``L(p) = {r ∈ AP : p ∈ closure(r)}``, ``eps = GEOMETRY_TOLERANCE ·
world.scale`` and ``p̄_0`` the position of the robot's x0:

* the path between samples ``γ_t(s), s ∈ [0, 1]``: for the named double
  integrator and the unicycle's flat model the exact zero-order-hold arc
  ``γ_t(s) = p_t + s·dt·v_t + (s·dt)²/2·u_t``, i.e. the quadratic Bézier curve
  with control points ``p_t, p_t + dt/2·v_t, p_{t+1}``; for every other model
  the chord ``(1-s) p_t + s p_{t+1}`` (for a custom (A, B) a statement about the
  chord only).

The checks, in order (the first failure is reported):

1. input: x0 within ``state_bounds`` and in free space (else
   :class:`~ltlplan.errors.WorldError` at ``robot.x0``, as when reading a file);
   every atom of the spec is a region of the world;
2. the robot: what the plan states about its robot (``dynamics``: A, B, the
   position indices, dt, x0, u_max, state_bounds, a named model) equals the world's robot, and
   its stated time stamps (a plan file's ``times``) are ``t_k = k·dt`` of the
   world's dt — a plan made for another robot is a violation naming the field;
   shapes: ``states`` (K+1, n), ``inputs`` (K, m);
3. ``x_0 = x̄``, ``x_{t+1} = A x_t + B u_t``, ``x_K = x_l`` (lasso), each per
   coordinate i within ``tol·(1 + |terms of coordinate i|)`` — never relative to
   other coordinates; ``|u_t|_∞ <= ū``; state bounds;
4. samples: every ``p_t`` in free space; for t >= 1 unless ``p_t = p̄_0``, at
   distance > eps from the free space's boundary and from the boundary of every
   region in AP; the plan's labels equal L(p_t) (closed regions);
5. path pieces (skipped with ``samples_only``): every point of every γ_t in the
   workspace and outside every obstacle, touching the free space's boundary
   (within eps) only at ``p̄_0``; along γ_t the AP-labels are ``w_t`` and then,
   after at most one switch point, ``w_{t+1}`` (each atom's set
   ``S_r = {s : γ_t(s) ∈ closure(r)}`` is [0,1] (in both), empty (in neither,
   but for points at ``p̄_0``), [0, s*] (leaving) or [s*, 1] (entering), one s*
   for all atoms);
6. the run: under LTLf (``semantics="ltlf"``) the finite run
   ``w_0..w_K`` must satisfy :func:`~ltlplan.spec.semantics.holds_ltlf` (no loop,
   no end condition).  Under LTL a lasso needs ``w_K = w_l`` and :func:`~ltlplan.spec.semantics.holds_lasso`
   on ``w_0..w_{K-1}`` with loop l.  Without a loop, the default end rule (at
   rest, ``free_end=False``) needs an input ``|u|_∞ <= ū`` with ``x_K = A x_K + B u`` (an exact LP) and
   holds_lasso on ``w_0..w_K`` looping at K; ``free_end=True`` needs
   :func:`~ltlplan.spec.semantics.holds_finite` on ``w_0..w_K``;
7. a unicycle plan's block ``extra["unicycle"]`` (θ, v, a, ω, singular) agrees
   with the flat trajectory.

A robot with a footprint F (``robot.footprint``: a disc/ball or a box around
p_t) is judged by its body: "in the workspace and outside every obstacle"
above means ``p + F`` lies in the workspace and meets no obstacle's interior
(the path of p avoids ``O ⊕ F`` and the outside ⊕ F, exactly: polytopes for a
box, the Euclidean distance for a disc), and L(p) reads the regions'
label sets (``world.label_shapes``: the regions, or in ``region_mode``
``"footprint"`` the positions where F fits in them).

The checks of items 2–5 are :mod:`ltlplan.verify.robot`'s (the stated robot:
:mod:`ltlplan.verify.claims`; the numbers: :mod:`ltlplan.verify.motion`), item 7
:mod:`ltlplan.verify.unicycle`'s; the path pieces and the checks of items 4–5 are
:mod:`ltlplan.verify.pathcheck`; its geometry (:mod:`ltlplan.verify.geometry`) is exact for chords (interval of a
segment in a convex piece); arcs are decided by de Casteljau subdivision, and an
arc the subdivision cannot decide is rejected with a message saying so.
Nothing here looks at the abstraction.  Where the plan's own claims
(``plan.semantics``, ``plan.end``) differ from the question, the verdict says
so in its notes (:func:`~ltlplan.verify.question.claim_notes`); the verdict itself is the question's.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Mapping

import numpy as np

from ltlplan.continuous.robust import UNSAT_PREFIX, label_violation, tighten
from ltlplan.plans import SAT, Plan
from ltlplan.plans.inputs import as_mission, as_world
from ltlplan.verify.tube import piece_label_violation
from ltlplan.spec import atoms, holds_finite, holds_lasso
from ltlplan.spec.formula import Formula
from ltlplan.spec.headers import resolve_semantics
from ltlplan.spec.semantics import holds_ltlf
from ltlplan.verify.claims import CLAIM_TOLERANCE, fmt_array
from ltlplan.verify.motion import end_at_rest
from ltlplan.verify.question import TOLERANCE, Verdict, claim_notes, describe_question, geometry_tolerance
from ltlplan.verify.robot import check_robot, check_start
from ltlplan.verify.unicycle import unicycle_block


def _as_plan(plan) -> Plan:
    """A :class:`Plan`, or a plan file's path read as one."""
    if isinstance(plan, (str, os.PathLike)):
        from ltlplan.plans import load_plan

        return load_plan(plan, warn_times=False)  # the times are judged against the world's robot below
    return plan


def verify_plan(
    plan: Plan | str | os.PathLike,
    world,
    formula,
    *,
    free_end: bool = False,
    semantics: str | None = None,
    samples_only: bool = False,
    tol: float = TOLERANCE,
    deadline: float | None = None,
) -> Verdict:
    """Check ``plan`` against ``world`` and ``formula`` under the caller's question; see the module docstring.

    The question has :func:`ltlplan.plan`'s keywords and
    defaults: ``semantics`` ``"ltl"`` (infinite runs) or ``"ltlf"`` (the
    finite run ``labels[0..K]`` judged by :func:`~ltlplan.spec.semantics.holds_ltlf`:
    no loop, and the mission ends at K, so ``free_end`` plays no part) — by
    default the spec header's ``# semantics:`` line, else ``"ltl"``, and a
    value that disagrees with the header wins with a warning
    (:func:`~ltlplan.spec.headers.resolve_semantics`);
    under LTL ``free_end=False`` makes a run without a loop end where the
    robot can stay, ``free_end=True`` lets it end at any speed and judges its
    finite word by the pessimistic bounded semantics; ``samples_only`` leaves
    the paths between samples unchecked.  ``deadline`` (a
    :func:`time.perf_counter` time; the planner passes its own) ends a check
    that runs past it with :class:`~ltlplan.errors.TimeLimitReached`
    (stage ``"verification"``): no verdict, never an acceptance.  Nothing the plan claims about
    itself is trusted: its ``semantics`` and ``end`` are compared with the
    question (a difference is a note in ``Verdict.notes``, the verdict is the
    question's), and its stated robot (``dynamics``: A, B, position, dt, x0,
    u_max, state_bounds, model) and time stamps with the world's robot (a difference
    is a violation).

    ``plan`` may be a plan file's path (read by
    :func:`~ltlplan.plans.files.load_plan`); ``world`` and ``formula`` are
    taken as :func:`ltlplan.plan` takes them (:mod:`ltlplan.plans.inputs`: a
    World, its file's path or data; a Formula, its text or a ``pathlib.Path``
    naming a spec file).

    Raises :class:`~ltlplan.errors.WorldError` (``robot.x0``) when the world's
    x0 is outside ``state_bounds`` or outside the free space: no plan can start
    there; ValueError for an unknown ``semantics``.
    """
    if semantics not in (None, "ltl", "ltlf"):
        raise ValueError(f"semantics must be 'ltl' or 'ltlf', not {semantics!r}")
    plan, world, mission = _as_plan(plan), as_world(world), as_mission(formula)
    semantics, formula = resolve_semantics(semantics, mission.declared), mission.formula
    if world.robot.disturbance is not None:
        return _verify_robust(plan, world, formula, free_end=free_end, semantics=semantics, samples_only=samples_only,
                              tol=tol, deadline=deadline)
    free_end = bool(free_end) or semantics == "ltlf"  # an LTLf mission ends at K: nothing is said after it
    check_start(world)
    violation, labels = _first_violation(plan, world, formula, free_end=free_end, semantics=semantics,
                                         samples_only=samples_only, tol=tol, deadline=deadline)
    return Verdict(violation is None, violation, labels,
                   checked=describe_question(semantics=semantics, free_end=free_end, samples_only=samples_only),
                   notes=claim_notes(plan, semantics=semantics, free_end=free_end))


def _verify_robust(plan: Plan, world, formula: Formula, *, free_end: bool, semantics: str, samples_only: bool,
                   tol: float, deadline: float | None = None) -> Verdict:
    """A disturbed world's plan: its nominal keeps the tightened world (:mod:`ltlplan.continuous.robust`), its K is the
    world's, every sample's tube lies on one side of each region of the spec, and (unless ``samples_only``) every
    path piece's tube keeps the rule for disturbed pieces (:func:`~ltlplan.verify.tube.piece_label_violation`):
    then every disturbed run keeps the real constraints, the nominal's labels at the samples, and between them
    changes a label only where the nominal's piece crosses that region's boundary — for the atoms an X-free
    formula reads with one polarity (:func:`~ltlplan.continuous.robust.label_exemptions`), on one side only."""
    question = describe_question(semantics=semantics, free_end=bool(free_end) or semantics == "ltlf",
                                 samples_only=samples_only)
    ap = atoms(formula)
    tight = tighten(world, ap, formula=formula)
    if tight.world is None:
        return Verdict(False, f"{UNSAT_PREFIX}: {tight.reason}", (), checked=question, notes=())
    verdict = verify_plan(plan, tight.world, formula, free_end=free_end, semantics=semantics,
                          samples_only=samples_only, tol=tol, deadline=deadline)
    if not verdict.ok:
        return dataclasses.replace(verdict, violation=f"the nominal breaks the constraints tightened by the tube: "
                                   f"{verdict.violation}")
    bad = tube_violation(plan, world, tight, ap, samples_only=samples_only)
    if bad:
        return dataclasses.replace(verdict, ok=False, violation=bad)
    return verdict


def tube_violation(plan: Plan, world, tight, ap, *, samples_only: bool) -> str | None:
    """What :func:`verify_plan` checks of a disturbed world's plan beyond its nominal on ``tight.world``, or None.

    ``tight``: the world's :class:`~ltlplan.continuous.robust.Tightened`
    (with a world); ``ap``: the formula's atoms.  The plan's K must be the
    world's, every sample's tube lie on its side of each region of ``ap``
    and (unless ``samples_only``) every piece's tube keep the rule for
    disturbed pieces — one-sided for the atoms ``tight.labels`` exempts.
    """
    stated = plan.extra.get("robust") if isinstance(plan.extra.get("robust"), Mapping) else None
    K = np.asarray(tight.tube.K, float)
    try:
        given = None if stated is None else np.asarray(stated.get("K"), float)
    except (TypeError, ValueError):
        given = None
    if given is None or given.shape != K.shape or not np.allclose(given, K, rtol=CLAIM_TOLERANCE, atol=CLAIM_TOLERANCE):
        return (f"robust.K: the plan's feedback gain is not the world's {fmt_array(K)} (the plan was made for another "
                "feedback law, or none)")
    near = geometry_tolerance(world)
    # the word the formula holds on is the tightened world's: one-sided atoms are checked against it
    words = [tight.world.labels_at(p, tol=near) for p in plan.positions]
    bad = label_violation(plan, world, tight.tube, ap, tol=near, labels=tight.labels, words=words)
    if bad is None and not samples_only:
        bad = piece_label_violation(plan, world, tight.tube, ap, tol=near, labels=tight.labels, words=words)
    return bad


def _first_violation(plan: Plan, world, formula: Formula, *, free_end: bool, semantics: str, samples_only: bool,
                     tol: float, deadline: float | None = None) -> tuple[str | None, tuple[frozenset[str], ...]]:
    """The first violation of the checks (None if there is none) and the recomputed labels, once known."""
    robot = world.robot
    if plan.status != SAT:
        return f"the plan's status is {plan.status.value}, not sat: there is no trajectory to check", ()
    ap = frozenset(atoms(formula))
    unknown = sorted(ap - set(world.regions))
    if unknown:
        names = ", ".join(sorted(world.regions)) or "none"
        what = "is not a region" if len(unknown) == 1 else "are not regions"
        return f"spec: {', '.join(repr(a) for a in unknown)} {what} of the world (its regions: {names})", ()
    rc = check_robot(plan, world, ap, samples_only=samples_only, tol=tol, deadline=deadline)
    if rc.violation is not None:
        return rc.violation, rc.labels
    labels, word, K = rc.labels, rc.word, plan.horizon
    if semantics == "ltlf":
        if plan.loop is not None:
            return f"spec: an LTLf plan is a finite run, but this one loops back to step {plan.loop}", labels
        holds = holds_ltlf(formula, labels)
        shape = "the finite run (LTLf semantics)"
    elif plan.loop is not None:
        l = plan.loop
        if word[K] != word[l]:
            return (
                f"loop: the labels at step {K} {sorted(word[K])} differ from those at step {l} {sorted(word[l])}", labels
            )
        holds = holds_lasso(formula, labels[:K], l)
        shape = f"the lasso (loop back to step {l})"
    elif not free_end:
        holds = holds_lasso(formula, labels, K)
        shape = f"the run that stays at step {K} forever"
        if holds:  # a run that misses the spec is reported as such first
            bad = end_at_rest(plan, robot, tol)
            if bad:
                return bad, labels
    else:
        holds = holds_finite(formula, labels)
        shape = "the finite run (pessimistic semantics, free end)"

    bad = unicycle_block(plan, robot, plan.states, plan.inputs, tol)
    if bad:
        return bad, labels
    if not holds:
        return f"spec: {shape} does not satisfy {formula}", labels
    return None, labels
