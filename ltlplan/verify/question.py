"""The question a verification answers, and its answer: :class:`Verdict`, the tolerances, the question in words."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlplan.plans import FREE, SAT, STAY, Plan
from ltlplan.world.shapes import ConvexPolytope

#: Relative tolerance for equalities (dynamics, x_0, loop closure) and bounds.
TOLERANCE = 1e-6
#: Geometric tolerance relative to the world's size: ``eps = GEOMETRY_TOLERANCE * world.scale``.
GEOMETRY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Verdict:
    """The outcome of a verification: ``ok`` and, if not, the first violation.

    ``checked`` says which question was checked (``"LTL, at rest at the end"``);
    ``notes`` where the plan's own claims (its semantics, its end) differ from it.
    """

    ok: bool
    violation: str | None = None
    labels: tuple[frozenset[str], ...] = ()
    checked: str = ""
    notes: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return self.ok


def geometry_tolerance(world) -> float:
    """``eps``: the verifier's geometric tolerance for ``world`` (GEOMETRY_TOLERANCE times its size)."""
    return GEOMETRY_TOLERANCE * float(world.scale)


def recompute_labels(world, positions) -> tuple[frozenset[str], ...]:
    """The regions (closed, within eps) containing each position: :meth:`~ltlplan.world.World.labels_at` of each.

    Only the (position, region) pairs that :func:`_may_hold` keeps are asked; the others hold no label.
    """
    eps = geometry_tolerance(world)
    shapes = world.label_shapes
    P = np.asarray(positions, dtype=float).reshape(len(positions), world.dim)
    names = list(shapes)
    held: list[set[str]] = [set() for _ in range(len(P))]
    if names:
        near = np.array([_may_hold(shapes[r], P, eps) for r in names])
        for k, t in zip(*np.nonzero(near)):
            if shapes[names[k]].contains(P[t], tol=eps):
                held[t].add(names[k])
    return tuple(frozenset(h) for h in held)


def _may_hold(shape, P: np.ndarray, tol: float) -> np.ndarray:
    """Which points may lie in ``shape`` grown by ``tol``: those within its bounds grown by tol (and a rounding δ).

    A box, a polygon or a planar set grown by tol (``contains``: the closed
    set, or within distance tol of it) lies within its bounds grown by tol;
    a convex polytope is grown row by row (``A x <= b + tol``), which may reach
    past its bounds at a sharp vertex, so every point is kept.
    """
    if isinstance(shape, ConvexPolytope):
        return np.ones(len(P), dtype=bool)
    lo, hi = (np.asarray(v, dtype=float) for v in shape.bounds)
    slack = tol + 1e-9 * (1.0 + float(np.max(np.abs(P), initial=0.0)))
    with np.errstate(invalid="ignore"):
        return np.all((P >= lo - slack - 1e-9 * np.abs(lo)) & (P <= hi + slack + 1e-9 * np.abs(hi)), axis=1)


#: How each end rule of a run without a loop reads (``free_end`` False / True), as the plan's claim and as the question.
END_RULES = {STAY: "at rest at the end", FREE: "free end"}


def describe_question(*, semantics: str = "ltl", free_end: bool = False, samples_only: bool = False) -> str:
    """The question a verification checks, in words: ``"LTL, at rest at the end"``, ``"LTL, free end"``, ``"LTLf"``.

    ``", samples only"`` is added when the paths between samples are not checked.
    """
    words = "LTLf" if semantics == "ltlf" else f"LTL, {END_RULES[FREE if free_end else STAY]}"
    return words + (", samples only" if samples_only else "")


def claim_notes(plan: Plan, *, semantics: str = "ltl", free_end: bool = False) -> tuple[str, ...]:
    """Where the plan's own claims (``plan.semantics``, ``plan.end``) differ from the question asked.

    Not violations: the verdict is the question's; an LTLf plan's end is always free, so only its semantics is noted.
    """
    if plan.status != SAT:
        return ()
    asked = describe_question(semantics=semantics, free_end=free_end)
    if plan.semantics != semantics:
        made = "LTLf" if plan.semantics == "ltlf" else "LTL"
        return (f"the plan says it was made for {made} (semantics {plan.semantics!r}); checked: {asked}",)
    if semantics == "ltl" and plan.end != (FREE if free_end else STAY):
        made = describe_question(semantics="ltl", free_end=plan.end == FREE)
        return (f"the plan says it was made for {made} (end {plan.end!r}); checked: {asked}",)
    return ()
