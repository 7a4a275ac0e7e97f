"""Closed-loop simulation of a plan under a world's disturbance: the evidence a tube's guarantee is checked by.

Each run starts at ``x_0 = x̄ + e_0`` (e_0 drawn from the ``x0_box``) and
applies ``u_t = v_t + K (x_t − z_t)`` with the plan's nominal (z, v), then
``x_{t+1} = A x_t + B u_t + E d_t``.  After the plan's K steps the run goes
on for another K steps: a lasso repeats its loop, a plan that ends at rest
holds its last state (its last input keeps it there), a free-end plan stops.
The disturbance ``d_t`` is drawn (:data:`MODES`):

* ``uniform``: uniformly in the box;
* ``vertex``: a uniformly drawn vertex of the box each step;
* ``worst``: the worst case along each constraint — per run a direction and
  a target step, the sequence that attains the tube's bound there exactly
  (:mod:`ltlplan.planner.worst_case`).

Every run is checked at its samples and at :data:`PIECE_POINTS` points of
each path piece (the model's chord or arc through the run's own samples):
the body in the workspace and clear of obstacles (``World.body_clash``), the
input bound ``|u_t|_∞ <= ū``, the state bounds, each region's label equal
to the nominal's at the same sample, and between samples each region's label
equal to the nominal's where the nominal's is the same at both ends of the
piece (a region the nominal enters or leaves may switch anywhere on it).  Given the formula, an atom that an
X-free formula reads with one polarity is checked on one side only
(:func:`~ltlplan.continuous.robust.label_exemptions`): one that occurs only
positively must hold wherever the nominal's word has it and may hold
anywhere else, one that occurs only negatively must not hold wherever the
word lacks it — the formula is monotone in them; the word of a robust plan
is its tightened world's (the one the formula holds on).  A robust plan has
no violation; a plan made without the disturbance, simulated the same way,
shows what the tube buys.

All runs advance together, one step at a time (R x n state arrays), and
every check is asked of all runs' points at once (``World.point_clashes``,
``World.labels_of_points``: the same answers as the one-point questions);
a robot with a footprint keeps the exact one-point ``World.body_clash`` for
its body, whose overlap depth is not a row test.  The random draws are made
up front, mode by mode (:func:`draw`: every run's e_0, then the steps'
disturbances of all runs, step by step), so the same seed gives the same
runs on every call — runs of :func:`simulate` with a seed are reproducible,
and :func:`replay` runs given draws through the same checks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ltlplan.planner.closed_loop import MODES, ClosedLoop, closed_loop, nominal_sequence
from ltlplan.planner.worst_case import worst_draws
from ltlplan.plans import Plan
from ltlplan.world.convex import row_products
from ltlplan.world.world import OUTSIDE
#: Interior points checked on each path piece of a simulated run.
PIECE_POINTS = 8
#: Relative slack on the input and state bounds (rounding of the simulated sums).
BOUND_TOLERANCE = 1e-9
#: What a violation is about, in the order a run's step reports them: the sample's clash, its state bounds and its
#: labels, the step's input, then the piece's clash and its labels (one violation per step and constraint: the first).
_PHASES = ("sample clash", "state", "sample label", "input", "piece clash", "piece label")
#: The constraint names a violation may carry.
_CONSTRAINTS = ("obstacle", "workspace", "input", "state", "label")
#: The phases of a clash, whose constraint is the workspace or an obstacle by the clash's code.
_CLASH_PHASES = frozenset(i for i, name in enumerate(_PHASES) if name.endswith("clash"))
#: Each phase's constraint (a clash's is "obstacle" unless its code says the workspace).
_PHASE_CONSTRAINT = tuple("obstacle" if i in _CLASH_PHASES else name.split()[-1] for i, name in enumerate(_PHASES))


@dataclass(frozen=True)
class Violation:
    """One violated constraint of one run: ``constraint`` is obstacle/workspace, input, state or label."""

    run: int
    step: int
    constraint: str
    detail: str


@dataclass(frozen=True)
class _Found:
    """The violations of all runs as arrays (one row each, in report order); :class:`Violation` s are made on demand.

    ``phase`` indexes :data:`_PHASES`; ``point`` is the position checked (a
    sample's or a piece point's), ``code`` the clash code (or the state
    index), ``value`` the |u|_∞ or the state's value, ``labels`` the point's
    labels (over ``ClosedLoop.names``), ``text`` a body's clash in words
    (None for a point robot).
    """

    run: np.ndarray
    step: np.ndarray
    phase: np.ndarray
    point: np.ndarray
    code: np.ndarray
    value: np.ndarray
    labels: np.ndarray
    text: np.ndarray | None


@dataclass(frozen=True)
class Simulation:
    """The runs' positions (runs, steps + 1, w) and every violation found."""

    runs: int
    steps: int
    mode: str
    found: _Found = field(repr=False)
    loop: ClosedLoop = field(repr=False)
    positions: np.ndarray = field(repr=False)

    @cached_property
    def violations(self) -> tuple[Violation, ...]:
        """Every violation, by run, then step, then the order a step's checks come in (:data:`_PHASES`)."""
        return self.first(self.count)

    @property
    def count(self) -> int:
        """The number of violations (without making them)."""
        return len(self.found.run)

    def first(self, k: int) -> tuple[Violation, ...]:
        """The first ``k`` of :attr:`violations` (only those are put in words)."""
        f = self.found
        k = min(int(k), self.count)
        columns = zip(range(k), f.run[:k].tolist(), f.step[:k].tolist(), f.phase[:k].tolist(), f.code[:k].tolist(),
                      f.value[:k].tolist(), np.round(f.point[:k], 6).tolist())
        words: dict = {}
        return tuple(Violation(r, t, _constraint(phase, code), _detail(self.loop, f, i, t, phase, code, value, point, words))
                     for i, r, t, phase, code, value, point in columns)

    @property
    def where(self) -> tuple[np.ndarray, np.ndarray]:
        """The run and the step of every violation, as two arrays (in the order of :attr:`violations`)."""
        return self.found.run, self.found.step

    @property
    def failed_runs(self) -> int:
        return int(np.unique(self.found.run).size)


def simulate(plan: Plan, world, *, runs: int = 100, mode: str = "uniform", seed: int | None = None,
             K=None, atoms=None, formula=None) -> Simulation:
    """Simulate ``runs`` closed-loop runs of ``plan`` in ``world`` (which has a disturbance); see the module docstring.

    ``K`` is the feedback gain: by default the plan's (``extra["robust"]["K"]``)
    or, for a plan made without the disturbance, the world's.  ``formula`` (a
    formula or its text; by default the plan's own spec, ``plan.spec``): its
    regions' labels are compared, those it reads with one polarity on one
    side only.  ``atoms`` alone (no ``formula``) compares exactly those
    regions, on both sides.
    """
    loop = closed_loop(plan, world, mode=mode, K=K, atoms=atoms, formula=formula)
    e0, D = draw(loop, runs, np.random.default_rng(seed))
    return replay(loop, e0, D)


def draw(loop: ClosedLoop, runs: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """The runs' initial errors e_0 (runs, n) and disturbances d (steps, runs, m) of the loop's mode.

    ``uniform`` and ``vertex`` draw every e_0, then each step's disturbances
    of all runs; ``worst`` plays each run's worst case along its direction
    and target step (:mod:`ltlplan.planner.worst_case`).
    """
    dist, n, m = loop.dist, loop.A.shape[0], len(loop.dist.lo)
    lo, hi, x0_lo, x0_hi = (np.asarray(a, float) for a in (dist.lo, dist.hi, dist.x0_lo, dist.x0_hi))
    if loop.mode == "uniform":
        e0 = rng.uniform(x0_lo, x0_hi, size=(runs, n))
        return e0, rng.uniform(lo, hi, size=(loop.steps, runs, m))
    if loop.mode == "vertex":
        e0 = np.where(rng.random((runs, n)) < 0.5, x0_lo, x0_hi)
        return e0, np.where(rng.random((loop.steps, runs, m)) < 0.5, lo, hi)
    return worst_draws(loop, runs, rng)


class _Report:
    """The violations found so far, phase by phase, as arrays to be put in report order by :meth:`found`."""

    def __init__(self, loop: ClosedLoop):
        self.loop = loop
        self.parts: list[dict] = []

    def add(self, phase: str, t: int, runs: np.ndarray, *, point=None, code=None, value=None, labels=None,
            text=None) -> None:
        """Record violations of ``phase`` at step t for ``runs`` (indices), with what their details need."""
        if not runs.size:
            return
        k, w, r = runs.size, len(self.loop.position), len(self.loop.names)
        self.parts.append({
            "run": runs, "step": np.full(k, t), "phase": np.full(k, _PHASES.index(phase)),
            "point": np.full((k, w), np.nan) if point is None else point,
            "code": np.full(k, -1) if code is None else code,
            "value": np.full(k, np.nan) if value is None else value,
            "labels": np.zeros((k, r), bool) if labels is None else labels,
            "text": np.full(k, None, dtype=object) if text is None else text})

    def found(self, body: bool) -> _Found:
        """All violations in report order, one per run, step and constraint (the first in that order)."""
        if not self.parts:
            w, r = len(self.loop.position), len(self.loop.names)
            empty = np.zeros(0, int)
            return _Found(empty, empty, empty, np.zeros((0, w)), empty, np.zeros(0), np.zeros((0, r), bool),
                          np.zeros(0, dtype=object) if body else None)
        cols = {key: np.concatenate([p[key] for p in self.parts]) for key in self.parts[0]}
        order = np.lexsort((cols["phase"], cols["step"], cols["run"]))
        cols = {key: v[order] for key, v in cols.items()}
        kind = np.array([_CONSTRAINTS.index(c) for c in _PHASE_CONSTRAINT])[cols["phase"]]
        kind[np.isin(cols["phase"], sorted(_CLASH_PHASES)) & (cols["code"] == OUTSIDE)] = _CONSTRAINTS.index("workspace")
        key = (cols["run"] * (self.loop.steps + 1) + cols["step"]) * len(_CONSTRAINTS) + kind
        keep = np.sort(np.unique(key, return_index=True)[1])  # the first of each (run, step, constraint)
        cols = {key_: v[keep] for key_, v in cols.items()}
        return _Found(cols["run"], cols["step"], cols["phase"], cols["point"], cols["code"], cols["value"],
                      cols["labels"], cols["text"] if body else None)


def _constraint(phase: int, code: int) -> str:
    """The constraint a violation of ``phase`` (an index of :data:`_PHASES`) with ``code`` is about."""
    return "workspace" if phase in _CLASH_PHASES and code == OUTSIDE else _PHASE_CONSTRAINT[phase]


def replay(loop: ClosedLoop, e0: np.ndarray, D: np.ndarray) -> Simulation:
    """Run the runs with initial errors ``e0`` (runs, n) and disturbances ``D`` (steps, runs, m) and check them all."""
    robot, steps = loop.robot, loop.steps
    runs = len(e0)
    u_slack = BOUND_TOLERANCE * max(1.0, robot.u_max)
    body = not robot.footprint.is_point
    report = _Report(loop)
    pos = list(loop.position)
    X = np.asarray(robot.x0, float) + np.asarray(e0, float)
    positions = np.empty((runs, steps + 1, len(pos)))
    s_values = np.arange(1, PIECE_POINTS + 1) / (PIECE_POINTS + 1)
    for t in range(steps + 1):
        positions[:, t] = X[:, pos]
        _check_samples(loop, t, X, report, body)
        if t == steps:
            break
        U = loop.V[t] + row_products(loop.K, X - loop.Z[t])
        u_inf = np.max(np.abs(U), axis=1)
        over = np.flatnonzero(u_inf > robot.u_max + u_slack)
        report.add("input", t, over, value=u_inf[over])
        X_next = row_products(loop.A, X) + row_products(loop.B, U) + row_products(loop.E, D[t])
        _check_pieces(loop, t, X, X_next, s_values, report, body)
        X = X_next
    return Simulation(runs=runs, steps=steps, mode=loop.mode, found=report.found(body), loop=loop, positions=positions)


def _clashes(loop: ClosedLoop, Q: np.ndarray, body: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """The clash codes of the points Q (``World.point_clashes``) and, for a body, its clashes in words.

    A body's clash is the exact one-point ``World.body_clash`` (code 0 for
    any overlap, ``OUTSIDE`` for the workspace), point by point.
    """
    world = loop.world
    if not body:
        return world.point_clashes(Q), None
    text = np.array([world.body_clash(q) for q in Q], dtype=object)
    codes = np.array([-1 if c is None else 0 if "obstacle" in c else OUTSIDE for c in text], int)
    return codes, text


def _check_pieces(loop: ClosedLoop, t: int, X: np.ndarray, X_next: np.ndarray, s_values, report: _Report,
                  body: bool) -> None:
    """Record piece t's violations at its interior points: the body's clash, and a label the nominal keeps changing.

    A region whose nominal label is the same at samples t and t+1 must keep
    it all along the disturbed piece; one the nominal enters or leaves may
    change anywhere on it (the rule for disturbed pieces, docs/design.md).
    Each run reports its piece's first clashing point and its first point
    with a wrong label, in the order of s.
    """
    pos = list(loop.position)
    ctrl = np.stack([X[:, pos]] + [row_products(C, X) for C in loop.piece.middle] + [X_next[:, pos]])
    points = []
    for s in s_values:  # de Casteljau, as PathModel.point
        s = float(s)
        pts = ctrl
        while len(pts) > 1:
            pts = (1 - s) * pts[:-1] + s * pts[1:]
        points.append(pts[0])
    Q = np.stack(points)  # (s, runs, w)
    S, R, w = Q.shape
    flat = Q.reshape(S * R, w)
    codes, text = _clashes(loop, flat, body)
    codes = codes.reshape(S, R)
    runs, first = _first_along_s(codes != -1)
    pick = first * R + runs
    report.add("piece clash", t, runs, point=flat[pick], code=codes[first, runs],
               text=None if text is None else text[pick])
    held = (loop.nominal[t] == loop.nominal[t + 1]) & loop.checked(t)
    if held.any():
        labels = loop.world.labels_of_points(flat, loop.names, tol=0.0)
        wrong = np.any((labels != loop.nominal[t]) & held, axis=1).reshape(S, R)
        runs, first = _first_along_s(wrong)
        pick = first * R + runs
        report.add("piece label", t, runs, point=flat[pick], labels=labels[pick])


def _first_along_s(hit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The runs (columns) with a hit at some piece point (rows) and the first such point of each."""
    runs = np.flatnonzero(hit.any(axis=0))
    return runs, np.argmax(hit[:, runs], axis=0)


def _check_samples(loop: ClosedLoop, t: int, X: np.ndarray, report: _Report, body: bool) -> None:
    """Record sample t's violations: the body's clash, the state bounds, the labels against the nominal's."""
    robot, world = loop.robot, loop.world
    p = X[:, list(loop.position)]
    codes, text = _clashes(loop, p, body)
    runs = np.flatnonzero(codes != -1)
    report.add("sample clash", t, runs, point=p[runs], code=codes[runs], text=None if text is None else text[runs])
    if robot.state_bounds is not None:
        sb = np.asarray(robot.state_bounds)
        out = ((X < sb[:, 0] - BOUND_TOLERANCE * (1 + np.abs(sb[:, 0])))
               | (X > sb[:, 1] + BOUND_TOLERANCE * (1 + np.abs(sb[:, 1]))))
        runs = np.flatnonzero(out.any(axis=1))
        index = np.argmax(out[runs], axis=1)
        report.add("state", t, runs, code=index, value=X[runs, index])
    labels = world.labels_of_points(p, loop.names, tol=0.0)
    runs = np.flatnonzero(np.any((labels != loop.nominal[t]) & loop.checked(t), axis=1))
    report.add("sample label", t, runs, point=p[runs], labels=labels[runs])


def _names(loop: ClosedLoop, mask) -> list[str]:
    """The sorted names of the regions where ``mask`` (over ``loop.names``) is true."""
    return [name for name, on in zip(loop.names, mask) if on]


def _detail(loop: ClosedLoop, f: _Found, i: int, t: int, phase: int, code: int, value: float, point: list,
            words: dict) -> str:
    """Violation i's detail in words (the point, the obstacle or the bound, the regions that differ).

    ``t``, ``phase``, ``code``, ``value`` and ``point`` (rounded) are row i of
    ``f`` as Python numbers, read once for all rows; ``words`` keeps the
    label differences already put in words (runs repeat them step by step).
    """
    name = _PHASES[phase]
    between = f"between samples {t} and {t + 1}: "
    if phase in _CLASH_PHASES:
        clash = (f.text[i] if f.text is not None else "is outside the workspace" if code == OUTSIDE
                 else f"is inside obstacle '{loop.world.obstacles[code].name}'")
        return (f"position {point} " if name == "sample clash" else f"{between}{point} ") + clash
    if name == "state":
        return f"x[{code}] = {value:.6g} outside state_bounds"
    if name == "input":
        return f"|u|_inf = {value:.6g} > u_max = {loop.robot.u_max:g}"
    key = (phase, t, f.labels[i].tobytes())
    if key not in words:
        words[key] = _label_words(loop, name, t, f.labels[i])
    return words[key] if name == "sample label" else f"{between}at {point} {words[key]}"


def _label_words(loop: ClosedLoop, phase: str, t: int, labels: np.ndarray) -> str:
    """How ``labels`` (a run's, over ``loop.names``) differ from the nominal's at sample t or on piece t."""
    nominal = loop.nominal[t]
    if phase == "sample label":
        return (f"regions {_names(loop, (labels ^ nominal) & loop.checked(t))} differ from the nominal's labels "
                f"{_names(loop, nominal)}")
    held = (nominal == loop.nominal[t + 1]) & loop.checked(t)
    want = nominal & held
    return f"regions {_names(loop, (labels & held) ^ want)} differ from the nominal's labels {_names(loop, want)} at both samples"


__all__ = ["BOUND_TOLERANCE", "ClosedLoop", "MODES", "PIECE_POINTS", "Simulation", "Violation", "closed_loop", "draw",
           "nominal_sequence", "replay", "simulate"]
