"""The rule for a disturbed run's path pieces: the tube around each nominal piece against the spec's regions.

A robust plan's disturbed pieces lie in the nominal's pieces widened by the
tube (:mod:`ltlplan.continuous.robust`); :func:`piece_label_violation` checks,
exactly as the verifier checks pieces (:mod:`ltlplan.verify.geometry`), that
each region keeps its label along a piece whose ends agree on it and changes
only in the crossing band otherwise (docs/design.md, "Between samples").
"""

from __future__ import annotations

import numpy as np

from ltlplan.continuous.problem import LabelMargin
from ltlplan.continuous.robust import Tube, far
from ltlplan.verify import geometry as geo
from ltlplan.world.footprint import Footprint
from ltlplan.world.minkowski import erode_shape
from ltlplan.world.paths import control_points


def piece_label_violation(plan, world, tube: Tube, atoms, *, tol: float, labels: LabelMargin | None = None,
                          words=None) -> str | None:
    """The first path piece whose tube lets a disturbed run's labels leave the rule for pieces, in words; or None.

    With ``T_t`` the box of :meth:`Tube.piece_steps` (it holds the error all
    along piece t), rounded up (:func:`_coarse`), and ``γ_t`` the nominal's piece, a disturbed piece lies in
    ``γ_t ⊕ T_t``.  For each region r of ``atoms`` with the nominal's labels
    ``w_t``, ``w_{t+1}`` at the ends (the samples' tubes lie on one side:
    :func:`label_violation`):

    * r in both: ``γ_t`` stays in ``R ⊖ T_t`` (every disturbed point is in r);
    * r in neither: ``γ_t`` meets no interior of ``R ⊕ T_t`` (none is);
    * r entered (left): ``{s : γ_t(s) ∈ R ⊕ T_t}`` and ``{s : γ_t(s) ∈ R ⊖ T_t}``
      are single intervals reaching s = 1 (from s = 0), the second possibly
      empty — so a disturbed run is outside r before the first, inside after
      the second, and its label changes only in between (the crossing band).

    An atom ``labels`` exempts on one side keeps only the other side's
    statements: one in ``no_outside`` that the disturbed run is in r, one in
    ``no_inside`` that it is outside r.  ``words``: the nominal's labels per
    sample (those of the tightened world; default: the world's).

    Decided like the verifier's pieces (exact for chords, de Casteljau
    subdivision for arcs, ``tol`` the verifier's rounding); a piece the
    subdivision cannot decide is a violation.
    """
    robot = world.robot
    P = np.eye(robot.n)[list(robot.position)]
    X = np.asarray(plan.states, float)
    steps = len(X) - 1
    if steps < 1:
        return None
    H = _coarse(tube.piece_steps(P, steps), np.asarray(tube.position, float))
    names = [r for r in sorted(atoms) if r in world.regions and not world.regions[r].empty]
    if words is None:
        words = [world.labels_at(p, tol=tol) for p in plan.positions]
    no_outside = frozenset() if labels is None else labels.no_outside
    no_inside = frozenset() if labels is None else labels.no_inside
    bands = _Bands(tol)
    for t in range(steps):
        h = H[t]
        if not np.any(h > tol):
            continue
        box = Footprint(half_widths=tuple(float(max(x, tol)) for x in h))
        ctrl = control_points(robot, X, t)
        lo, hi = np.min(ctrl, axis=0), np.max(ctrl, axis=0)  # the piece lies in its control points' hull
        for r in names:
            shape = world.regions[r]
            inside, outside = r not in no_inside, r not in no_outside
            # a tube that meets no point of the region: no interval to subdivide for
            grown, core = ([], []) if far(shape, lo, hi, h, tol) else bands(r, shape, box, ctrl, grown=outside,
                                                                              core=inside)

            def at(s: float, end: float, ctrl=ctrl) -> bool:
                return float(np.linalg.norm(geo.path_point(ctrl, s) - geo.path_point(ctrl, end))) <= tol

            why = _piece_problem(r in words[t], r in words[t + 1], grown, core, at, inside=inside, outside=outside)
            if why:
                return (f"between samples {t} and {t + 1}: the tube around the nominal (half-widths "
                        f"{np.round(h, 9).tolist()}) {why} region '{r}', so a disturbed run's label may differ")
    return None


#: The levels per position axis that the pieces' boxes are rounded up to (:func:`_coarse`).
BOX_LEVELS = 32


def _coarse(H: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """Each piece's box half-widths rounded up to one of :data:`BOX_LEVELS` levels of the all-time ``bound``.

    A box that holds the error holds it when it grows, so the rounded boxes keep the guarantee; never past the
    all-time bound (the one the planner tightened by), and never below the exact box.  The time-varying boxes
    of a tube that starts from a point then take a few values, and each region is grown and eroded once per value.
    """
    safe = np.where(bound > 0, bound, 1.0)
    up = np.ceil(H / safe * BOX_LEVELS) / BOX_LEVELS * safe
    return np.maximum(H, np.where(bound > 0, np.minimum(bound, up), H))


class _Bands:
    """The intervals of s where a piece meets ``shape ⊕ box`` and where it lies in ``shape ⊖ box``.

    The pieces of ``shape ⊕ box`` and the eroded ``shape ⊖ box`` depend only
    on the region and the box, which the tube repeats from step to step (its
    all-time bound), so each is found once per region and box.  Only the
    side asked for is computed (``grown``, ``core``); the other is ``[]``.
    """

    def __init__(self, tol: float) -> None:
        self.tol = tol
        self._grown: dict = {}
        self._core: dict = {}

    def __call__(self, name: str, shape, box: Footprint, ctrl, *, grown: bool = True,
                 core: bool = True) -> tuple[list, list]:
        tol, res = self.tol, self.tol / 8
        key = (name, box.half_widths)
        out_grown, out_core = [], []
        if grown:
            if key not in self._grown:
                self._grown[key] = geo.pieces_of(shape, box)
            out_grown = geo.merge([iv for pc in self._grown[key]
                                   for iv in geo.piece_intervals(pc, ctrl, -tol, resolution=res)], ctrl, 0.0)
        if core:
            if key not in self._core:
                inner = erode_shape(shape, box, "outer", tol)
                self._core[key] = () if inner.empty else tuple(geo.pieces_of(inner))
            out_core = [] if not self._core[key] else geo.merge(
                [iv for pc in self._core[key] for iv in geo.piece_intervals(pc, ctrl, tol, resolution=res)], ctrl, tol)
        return out_grown, out_core


def _piece_problem(first: bool, last: bool, grown: list, core: list, at, *, inside: bool = True,
                   outside: bool = True) -> str | None:
    """Why the intervals where a piece's tube meets a region (``grown``) and lies in it (``core``) break the rule, or None.

    ``first``/``last``: the region holds at s = 0 / s = 1; ``at(s, end)``: the
    piece's point at s is the one at ``end`` up to rounding.  ``inside`` /
    ``outside``: whether the rule's statements that the run is in the region
    (read off ``core``) / outside it (off ``grown``) are checked.
    """
    if any(iv.kind == "undecided" for iv in (grown if outside else []) + (core if inside else [])):
        return "cannot be decided (the subdivision budget ran out) against"
    if first and last:
        return None if not inside or len(core) == 1 and at(core[0].lo, 0.0) and at(core[0].hi, 1.0) else "leaves"
    if not first and not last:
        return "meets" if outside and grown else None

    def reaches(ivs: list) -> bool:
        return len(ivs) == 1 and (at(ivs[0].lo, 0.0) if first else at(ivs[0].hi, 1.0))

    if outside and not reaches(grown) or inside and core and not reaches(core):
        return "crosses more than once the boundary of"
    return None


__all__ = ["piece_label_violation"]
