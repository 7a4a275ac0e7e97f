"""Robust plans: the nominal problem tightened by a tracking controller's tube.

A robot with a ``disturbance`` (:mod:`ltlplan.world.disturbance`) is tracked
by ``u = v + K (x − z)`` around a nominal plan (z, v); the error e = x − z
stays in the tube of :mod:`ltlplan.continuous.tube`.  Writing ``h^p_i`` for
the all-time bound of ``|e|`` along position axis i — at the samples *and*
at the arc's middle control point ``C e`` (the disturbed run's piece is the
model's piece through its own samples, so its error is the Bézier curve of
the errors ``P e_t, C e_t, P e_{t+1}``, inside their hull) — the nominal is
planned, with the existing planner, on the **tightened world**
(:func:`tighten`):

* the footprint is the robot's own footprint summed with the box of
  half-widths h^p (a point robot: that box; a box: the sum of the boxes, exact;
  a disc of radius r: the box of half-widths r + h^p, which contains the
  disc ⊕ box) — the configuration space machinery of
  :mod:`ltlplan.world.cspace` keeps that body clear, on samples and pieces;
* ``u_max − max_i sup |K_i e|`` is the nominal's input bound (none left: the
  tube eats the input);
* each state bound ``lo_j <= x_j <= hi_j`` becomes
  ``lo_j + sup(−e_j) <= z_j <= hi_j − sup(e_j)``;
* labels: every sample t >= 1 keeps the label margin from the faces of its
  cell where the formula's labels change
  (:func:`~ltlplan.continuous.problem.label_rows`; walls need none: the body
  keeps the tube off them), so the whole tube box lies on one side of every
  such face: every disturbed sample has the nominal's labels
  (:func:`label_violation` checks it exactly).  For a robot with a footprint
  the regions stay as they are and the margin along a face's unit normal a
  is the tube box's support ``h_T(a) = Σ_i |a_i| h^p_i`` on both sides.  For a
  point robot the tube box *is* the body, and the regions become the
  positions where the tube fits in them, ``R ⊖ T`` (``region_mode``
  ``"footprint"``: a region thinner than the tube is empty, which the
  abstraction sees at once); a position outside ``R ⊖ T`` by the margin
  ``2 h_T(a)`` along a convex region's face normal a has its tube outside R
  (``a·z >= b − h_T(a) + 2 h_T(a) = b + h_T(a)``), and a position inside needs
  none (``LabelMargin.outside``).
* one-sided labels: for an X-free formula and a point robot, an atom that
  occurs only positively keeps no margin on the outside of its region, one
  that occurs only negatively none on the inside (:func:`label_exemptions`):
  the formula is monotone in them, so a disturbed run that holds such an atom
  where the nominal does not (does not where the nominal does) only helps
  (docs/design.md, "One-sided labels").

The tightening is conservative (the all-time bound at every step), so an
``unsat`` proves only that no nominal plan keeps *these* tightened
constraints: "no plan for this feedback law and tube", never "no robust plan
at all" (:data:`UNSAT_PREFIX`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ltlplan.continuous.problem import LabelMargin
from ltlplan.continuous.tube import ErrorSystem, symmetric_half_widths
from ltlplan.spec.transform import polarities, stutter_invariant
from ltlplan.world.footprint import Footprint
from ltlplan.world.minkowski import erode_shape, overlap, protrusion
from ltlplan.world.paths import path_of
from ltlplan.world.world import RELATIVE_TOLERANCE, Obstacle

#: How an ``unsat`` of a robust problem begins: what it proves.
UNSAT_PREFIX = "no plan for this feedback law and tube"
#: The tightened world's name for a region the tube fits in nowhere, made an obstacle (:func:`thin_regions`).
THIN_PREFIX = "region thinner than the tube: "


@dataclass(frozen=True, eq=False)
class Tube:
    """A robot's tube: its gain K, the error system, and the all-time bounds the planner tightens by.

    ``position`` (w,): half-widths of the position error box (samples and arc
    control points); ``input`` (m,): ``sup_t |K_i e_t|``; ``state_up`` /
    ``state_down`` (n,): ``sup_t e_j`` and ``sup_t (−e_j)``; ``middle``: the
    path model's middle control-point rows (none for a chord).
    """

    K: np.ndarray
    system: ErrorSystem
    position: np.ndarray
    input: np.ndarray
    state_up: np.ndarray
    state_down: np.ndarray
    middle: tuple[np.ndarray, ...] = ()
    #: The position rows P (x ↦ position); None: the first w state coordinates.
    rows: np.ndarray | None = None
    _memo: dict = field(default_factory=dict, repr=False)

    def _steps(self, P: np.ndarray, steps: int) -> tuple[np.ndarray, ...]:
        """The exact half-widths (steps + 1, rows) of ``P e_t``, each middle row block's ``C e_t`` and ``K e_t``.

        One support computation for all of them, kept per (P, steps) (read-only:
        the plan file, the verifier and the plot ask for the same steps and
        share the arrays).  The cache is the tube's only state; it never
        changes an answer.
        """
        key = (np.asarray(P, float).tobytes(), int(steps))
        if key not in self._memo:
            blocks = [np.asarray(P, float), *self.middle, self.K]
            H = _half_widths(self.system.support, np.vstack(blocks), steps).T
            parts = tuple(np.array(h) for h in np.split(H, np.cumsum([len(b) for b in blocks])[:-1], axis=1))
            for h in parts:
                h.setflags(write=False)
            self._memo[key] = parts
        return self._memo[key]

    def position_steps(self, P: np.ndarray, steps: int) -> np.ndarray:
        """The exact half-widths (steps + 1, w) of the position error box at the samples t = 0..steps."""
        return self._steps(P, steps)[0]

    def piece_steps(self, P: np.ndarray, steps: int) -> np.ndarray:
        """The exact half-widths (steps, w) of a box holding the error along each path piece t -> t+1.

        A disturbed piece is the model's piece through the run's own samples,
        so its error is the Bézier curve of ``P e_t, C e_t, P e_{t+1}``: inside
        the box of the largest of their half-widths.
        """
        H, *middle, _ = self._steps(P, steps)
        out = np.maximum(H[:-1], H[1:])
        for HC in middle:
            out = np.maximum(out, HC[:-1])
        return out

    def input_steps(self, steps: int) -> np.ndarray:
        """The exact ``sup |K_i e_t|`` (steps + 1, m) at t = 0..steps."""
        P = np.eye(self.system.n)[: len(self.position)] if self.rows is None else self.rows
        return self._steps(P, steps)[-1]  # the gain's block does not depend on P

    def to_dict(self, P: np.ndarray, steps: int) -> dict:
        """The plan file's ``robust`` key: K, the all-time bounds and the exact bounds per sample."""
        return {"K": self.K.tolist(), "position_half_widths": self.position.tolist(),
                "input_bound": self.input.tolist(), "state_up": self.state_up.tolist(),
                "state_down": self.state_down.tolist(),
                "position_half_widths_per_step": self.position_steps(P, steps).tolist(),
                "piece_half_widths_per_step": self.piece_steps(P, steps).tolist(),
                "input_bound_per_step": self.input_steps(steps).tolist()}


def tube_of(robot) -> Tube:
    """The tube of ``robot`` (which has a ``disturbance``); ValueError when A + B K converges too slowly."""
    d = robot.disturbance
    system = ErrorSystem.of(robot.A, robot.B, d)
    n = robot.n
    P = np.eye(n)[list(robot.position)]
    middle = tuple(path_of(robot).middle)
    K = np.asarray(d.K)
    I = np.eye(n)
    w, m = len(robot.position), len(K)
    # one all-time bound for every row and its negation: the tail's constants are found once
    rows = np.vstack([P, *middle, K, I])
    bound = system.support_bound(np.vstack([rows, -rows]))
    up, down = bound[: len(rows)], bound[len(rows):]
    half = symmetric_half_widths(up, down)
    pos = np.max(half[: -(m + n)].reshape(-1, w), axis=0)
    return Tube(K=K, system=system, position=pos, input=half[-(m + n):-n], state_up=np.maximum(up[-n:], 0.0),
                state_down=np.maximum(down[-n:], 0.0), middle=middle, rows=P)


def _half_widths(support, C: np.ndarray, steps: int) -> np.ndarray:
    """``max(h_t(c), h_t(−c), 0)`` for each row c of C and t = 0..steps, from one call of ``support`` (rows, steps + 1)."""
    both = support(np.vstack([C, -C]), steps)
    return symmetric_half_widths(both[: len(C)], both[len(C):])


@dataclass(frozen=True, eq=False)
class Tightened:
    """The tightened world of a disturbed one (``world``), or why there is none (``reason``), and the tube.

    ``labels``: what the samples and pieces keep from the faces where labels
    change (:class:`~ltlplan.continuous.problem.LabelMargin`).
    """

    tube: Tube | None
    world: object | None = None
    reason: str | None = None
    labels: LabelMargin | None = None


def _body(footprint: Footprint, h: np.ndarray, tiny: float) -> Footprint:
    """The robot's footprint summed with the box of half-widths h (a disc: the box around disc ⊕ box)."""
    if not np.any(h > 0):
        return footprint
    h = np.maximum(h, tiny)  # a box footprint needs widths > 0: a zero one grows by a negligible, safe amount
    if footprint.kind == "box":
        return Footprint(half_widths=tuple(float(a + b) for a, b in zip(footprint.half_widths, h)))
    if footprint.kind == "round":
        return Footprint(half_widths=tuple(float(footprint.radius + b) for b in h))
    return Footprint(half_widths=tuple(float(b) for b in h))


def thin_regions(world, body: Footprint, atoms) -> tuple[str, ...]:
    """The regions of ``atoms`` (None: all) in which the point robot's tube ``body`` fits nowhere, sorted.

    Such a region never holds robustly, and the abstraction of ``R ⊖ T``
    does not see it at all: the tightened world makes it an obstacle, so the
    tube around every sample and every path piece stays out of it.
    """
    names = sorted(world.regions if atoms is None else set(atoms) & set(world.regions))
    tol = RELATIVE_TOLERANCE * world.scale
    return tuple(r for r in names
                 if not world.regions[r].empty and erode_shape(world.regions[r], body, "outer", tol).empty)


def label_exemptions(formula, robot) -> tuple[frozenset[str], frozenset[str]]:
    """The atoms whose labels a point robot's tube guards on one side only: (no outside side, no inside side).

    For an X-free ``formula`` (None: no formula, no exemption) and a point
    robot: the atoms that occur only positively need no margin outside their
    region, those that occur only negatively none inside it.  With ``X`` or a
    footprint nothing is exempt (docs/design.md, "One-sided labels").
    """
    if formula is None or not robot.footprint.is_point or not stutter_invariant(formula):
        return frozenset(), frozenset()
    signs = polarities(formula)
    return (frozenset(a for a, p in signs.items() if p == {True}),
            frozenset(a for a, p in signs.items() if p == {False}))


def tighten(world, atoms=None, *, formula=None) -> Tightened:
    """The nominal problem of a disturbed world (see the module docstring), or the reason it has none.

    ``atoms``: the regions the formula reads (None: every region); those a
    point robot's tube fits in nowhere become obstacles (:func:`thin_regions`),
    but for the atoms the formula only wants to hold.  ``formula``: the
    formula planned for, whose polarities exempt one side of some atoms'
    margins (:func:`label_exemptions`; None: none).
    """
    robot = world.robot
    try:
        tube = tube_of(robot)
    except ValueError as exc:
        return Tightened(None, reason=str(exc))
    u_left = robot.u_max - float(np.max(tube.input))
    if u_left <= 0:
        return Tightened(tube, reason=f"the tube eats the input: the feedback's correction |K e| reaches "
                         f"{float(np.max(tube.input)):.6g} >= u_max = {robot.u_max:g} (robot.u_max, robot.disturbance)")
    bounds = None
    if robot.state_bounds is not None:
        sb = np.asarray(robot.state_bounds, float)
        bounds = np.column_stack([sb[:, 0] + tube.state_down, sb[:, 1] - tube.state_up])
        for j, (lo, hi) in enumerate(bounds):
            if lo > hi:
                return Tightened(tube, reason=f"the tube eats state_bounds[{j}]: [{sb[j, 0]:g}, {sb[j, 1]:g}] less the "
                                 f"error's extent [{-tube.state_down[j]:.6g}, {tube.state_up[j]:.6g}] is empty")
            if not lo <= robot.x0[j] <= hi:
                return Tightened(tube, reason=f"x0[{j}] = {robot.x0[j]:g} lies outside state_bounds[{j}] tightened by "
                                 f"the tube, [{lo:.6g}, {hi:.6g}]")
    tiny = RELATIVE_TOLERANCE * world.scale
    body = _body(robot.footprint, tube.position, tiny)
    # a point robot's tube is its whole body: regions hold where the tube fits in them (R ⊖ tube), which the
    # abstraction sees (a region thinner than the tube is empty); the margin then keeps the tube out of R
    mode = "footprint" if robot.footprint.is_point and not body.is_point else "point"
    nominal = dataclasses.replace(robot, footprint=body, u_max=u_left, state_bounds=bounds, disturbance=None,
                                  region_mode=mode)
    no_outside, no_inside = label_exemptions(formula, robot)
    # an atom only wanted to hold needs no obstacle where the tube fits nowhere: never holding there, it never helps
    guarded = set(world.regions if atoms is None else atoms) - no_outside
    thin = thin_regions(world, body, guarded) if mode == "footprint" else ()
    p0 = np.asarray(robot.x0, float)[list(robot.position)]
    for r in thin:
        if overlap(world.regions[r], body, p0, tiny) > tiny:
            return Tightened(tube, reason=f"region '{r}' is thinner than the tube (no tube fits in it) and the tube "
                             "around x0 meets it: the disturbed robot may start inside it or outside it")
    obstacles = world.obstacles + tuple(Obstacle(f"{THIN_PREFIX}{r}", world.regions[r]) for r in thin)
    try:
        tight = dataclasses.replace(world, robot=nominal, obstacles=obstacles)
    except Exception as exc:  # the world's own checks of the bigger body (no room left, say)
        return Tightened(tube, reason=f"the tube leaves no room: {exc}")
    outside = mode == "footprint"
    labels = LabelMargin(tuple((2.0 if outside else 1.0) * tube.position), outside=outside, no_outside=no_outside,
                         no_inside=no_inside)
    return Tightened(tube, world=tight, labels=labels)


def far(shape, lo, hi, h, tol: float) -> bool:
    """Whether the box ``[lo − h, hi + h]`` grown by ``2 tol`` misses the bounding box of ``shape``.

    Then the box meets no point of ``shape`` grown by ``tol``: the cheap
    answer of the exact overlap tests for the many tubes far from a region.
    """
    rlo, rhi = shape.bounds
    lo, hi, h = (np.asarray(a, float) for a in (lo, hi, h))
    return bool(np.any(hi + h + 2 * tol < rlo) or np.any(lo - h - 2 * tol > rhi))


def label_violation(plan, world, tube: Tube, atoms, *, tol: float, labels: LabelMargin | None = None,
                    words=None) -> str | None:
    """The first sample whose tube box lets a disturbed run's label of a region in ``atoms`` differ, in words; or None.

    Exact: the box of the step's half-widths around the nominal sample must
    lie in the region (no protrusion) or meet no interior of it (no overlap).
    An atom ``labels`` exempts on one side is checked on the other only: one
    in ``no_outside`` where the nominal's word (``words[t]``, the labels of
    the tightened world) holds it, that the box lies in the region; one in
    ``no_inside`` where the word lacks it, that the box meets no interior.
    Step 0 with an exact x0 (a point tube) carries its closed labels, as without a disturbance.
    """
    P = np.eye(world.robot.n)[list(world.robot.position)]
    steps = len(plan.states) - 1
    H = tube.position_steps(P, steps)
    no_outside = frozenset() if labels is None else labels.no_outside
    no_inside = frozenset() if labels is None else labels.no_inside
    for t, (p, h) in enumerate(zip(plan.positions, H)):
        if not np.any(h > tol):
            continue
        box = Footprint(half_widths=tuple(float(max(x, tol)) for x in h))
        for name in sorted(atoms):
            shape = world.regions.get(name)
            if shape is None or shape.empty:
                continue
            if far(shape, p, p, h, tol) and not (name in no_outside and name in words[t]):
                continue  # the box meets no interior of the region (overlap 0), so no check can fail
            if name in no_outside:
                bad = name in words[t] and protrusion(shape, box, p, tol) > tol
            elif name in no_inside:
                bad = name not in words[t] and overlap(shape, box, p, tol) > tol
            else:
                bad = protrusion(shape, box, p, tol) > tol and overlap(shape, box, p, tol) > tol
            if bad:
                return (f"step {t}: the tube around the nominal (half-widths {np.round(h, 9).tolist()}) meets both "
                        f"region '{name}' and its outside, so a disturbed run's label may differ")
    return None


__all__ = ["THIN_PREFIX", "Tightened", "Tube", "UNSAT_PREFIX", "far", "label_exemptions", "label_violation", "thin_regions",
           "tighten", "tube_of"]
