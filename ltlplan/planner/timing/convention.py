"""The timing convention: how durations expand a visit sequence into a candidate, and the first guess.

See :mod:`ltlplan.planner.timing` for the convention in full.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ltlplan.continuous import ContinuousProblem, LpResult, LpSession, TimeLimitReached
from ltlplan.options import StoppedIn

#: Samples a timing may have at most, by default (a robot at dt 0.1 s over a long mission needs ~500).
MAX_TOTAL = 2000
#: A blamed visit grows to ``ceil(GROWTH * d)`` (at least +1).
GROWTH = 1.5
#: Growth of the lap's visits when only the closure fails (2.0 was measured: fewer LPs, but
#: longer first timings and slower LPs, so no faster; docs/design-timing.md).
CLOSURE_GROWTH = 1.5
#: Bisection steps of compress's uniform scale.
SCALE_STEPS = 5
#: Repeated failures at the same visit widen the blame to this many more earlier visits each time.
WIDEN_EVERY = 2
#: In a run of closure failures, the Farkas ray's hint is confirmed by the diagnosis LP every this many rounds.
CONFIRM_EVERY = 4


@dataclass(frozen=True, eq=False)
class Timing:
    """A feasible timing of a visit sequence.

    ``durations[i] >= 1`` samples of visit ``visits[i]``; ``cells`` / ``loop``
    the expanded candidate (module docstring; ``rest``: the at-rest ending,
    then ``loop_visit`` is the last visit) whose LP is feasible, and
    ``result`` its :class:`~ltlplan.continuous.LpResult` (``feasible`` True,
    states and inputs set).  ``lp_calls`` and ``time_s``: what finding it cost
    (for :func:`compress`, including the timing it started from).
    """

    visits: tuple[int, ...]
    loop_visit: int | None
    durations: tuple[int, ...]
    cells: tuple[int, ...]
    loop: int | None
    result: LpResult
    lp_calls: int = 0
    time_s: float = 0.0
    rest: bool = False

    @property
    def K(self) -> int:
        """The bound of the expanded candidate (number of transitions)."""
        return len(self.cells) - 1


def loop_offset(durations: Sequence[int], loop_visit: int | None, rest: bool = False) -> int:
    """``o``: the loop sample's offset inside visit ``loop_visit`` (and the lap's re-entry samples)."""
    return 0 if loop_visit is None or rest else int(durations[loop_visit]) // 2


def ending_visit(n_visits: int, loop_visit: int | None, rest: bool) -> int | None:
    """The loop visit of an ending: ``loop_visit``, checked against ``rest`` (which means the last visit)."""
    if rest:
        if loop_visit not in (None, n_visits - 1):
            raise ValueError(f"timing: rest=True ends in the last visit {n_visits - 1}, not a loop to visit {loop_visit}")
        return n_visits - 1
    return loop_visit


def expand(visits: Sequence[int], durations: Sequence[int], loop_visit: int | None = None, *,
           rest: bool = False) -> tuple[tuple[int, ...], int | None]:
    """The candidate ``(cells, loop)`` of ``visits`` with ``durations`` (see the module docstring)."""
    visits, durations = tuple(int(v) for v in visits), tuple(int(d) for d in durations)
    if len(visits) != len(durations):
        raise ValueError(f"timing: {len(visits)} visits but {len(durations)} durations")
    if any(d < 1 for d in durations):
        raise ValueError(f"timing: every duration must be >= 1, got {durations}")
    loop_visit = ending_visit(len(visits), loop_visit, rest)
    cells = tuple(v for v, d in zip(visits, durations) for _ in range(d))
    if rest:
        return cells + (visits[-1],), len(cells) - 1
    if loop_visit is None:
        return cells, None
    o = loop_offset(durations, loop_visit)
    return cells + (visits[loop_visit],) * (o + 1), sum(durations[:loop_visit]) + o


def collapse(cells: Sequence[int], loop: int | None = None) -> tuple[tuple[int, ...], int | None]:
    """``(visits, loop_visit)`` of a candidate: its cells with repeats collapsed.

    A lasso's run is ``c_0 .. c_{l-1} (c_l .. c_{K-1})^ω``; its visits are those
    of ``c_0 .. c_{K-1}``, and ``loop_visit`` the visit holding sample l.  When
    the last of them is the loop visit's cell again (a lap that re-enters
    ``v_j`` before the loop sample, as :func:`expand` builds them) it merges
    with the next lap's visit j and is dropped, so that ``v_m != v_j`` unless
    ``j = m``: the canonical form :func:`expand` takes.
    """
    cells = tuple(int(c) for c in cells)
    path = cells if loop is None else cells[:-1]
    visits: list[int] = []
    loop_visit = None
    for t, c in enumerate(path):
        if not visits or c != visits[-1]:
            visits.append(c)
        if loop is not None and t == loop:
            loop_visit = len(visits) - 1
    if loop_visit is not None and loop_visit < len(visits) - 1 and visits[-1] == visits[loop_visit]:
        visits.pop()
    return tuple(visits), loop_visit


def _portal(problem: ContinuousProblem, a: int, b: int) -> np.ndarray:
    """A point of the common facet of the adjacent cells a and b (the mean of the facet's vertices)."""
    ca, cb = problem.cells[a], problem.cells[b]
    tol = 1e-7 * max(1.0, float(np.max(np.abs(ca.vertices))) if ca.vertices.size else 1.0)
    pts = [p for p in ca.vertices if np.all(cb.A @ p <= cb.b + tol)]
    pts += [p for p in cb.vertices if np.all(ca.A @ p <= ca.b + tol)]
    if pts:
        return np.mean(pts, axis=0)
    return (ca.center + cb.center) / 2  # no vertex in common (e.g. a fallback transition): between the cells


def _rest_to_rest_steps(problem: ContinuousProblem, limit: int) -> np.ndarray:
    """``reach[T]``: a distance the position can move in T steps from rest *to rest*, T = 0..limit.

    From rest, ``p_t = Σ_{k<t} P A^{t-1-k} B u_k``, so along position coordinate
    q the largest displacement after t steps is ``r_q(t) = ū Σ_{j<t} |(P A^j B)_q|_1``.
    Moving d and stopping needs roughly half the time accelerating and half
    braking: ``reach(T) = 2 min_q r_q(floor(T/2))``, exact for the double
    integrator up to one step, a scale estimate for other systems.
    """
    dyn = problem.robot
    P = list(dyn.position)
    power = dyn.B.copy()
    r = np.zeros(len(P))
    half = np.zeros(limit // 2 + 2)
    for t in range(1, len(half)):
        r = r + dyn.u_max * np.abs(power[P]).sum(axis=1)
        power = dyn.A @ power
        half[t] = float(np.min(r))
    return 2 * half[np.arange(limit + 1) // 2]


def grown(d: int, growth: float) -> int:
    """A blamed visit's next duration: ``max(d + 1, ceil(growth · d))``."""
    return max(d + 1, math.ceil(growth * d))


def stop_steps(problem: ContinuousProblem) -> int:
    """The first guess of the samples an at-rest ending spends in its last visit.

    The closure ``x_K = x_{K-1}`` asks for an equilibrium; the ``d`` samples
    of the last visit and the closure step give ``d + 1`` inputs after the
    arrival, and from a generic arrival state (the robot arrives moving) these
    reach every direction only when ``d + 1 >= μ``, the controllability index
    of ``(A, B)`` (:func:`~ltlplan.continuous.dynamics.controllability_index`,
    kept in ``problem.arrays.index``).
    The guess is the largest duration at most ``μ - 1`` of the closure
    growth's own sequence from 1 (1, 2, 3, 5, 8, …: :func:`grown` by :data:`CLOSURE_GROWTH`),
    so the durations the repairs try from it are the ones they would try
    from 1, without the rounds below it: the same plan with fewer LPs.  A
    guess, not a bound (the LP may prepare the stop in the visits before).
    Single and double integrators (μ = 1, 2) keep 1; the random 100-state
    system with 2 inputs (μ = 50) starts at 41, eight rounds into that sequence.
    """
    mu = problem.arrays.index
    d = 1
    while grown(d, CLOSURE_GROWTH) <= mu - 1:
        d = grown(d, CLOSURE_GROWTH)
    return d


def estimate(problem: ContinuousProblem, visits: Sequence[int], loop_visit: int | None = None, *,
             rest: bool = False, max_total: int = MAX_TOTAL) -> tuple[int, ...]:
    """Initial durations without an LP: per visit, the rest-to-rest steps for its entry-to-exit distance.

    Entry of visit 0 is ``P x0``; the entry and exit of the other visits are
    the midpoints of the facets shared with the neighbouring visits (the exit
    of the last visit of a lasso is its facet with ``v_j``).  A last visit with
    nowhere to go gets 1 sample, or :func:`stop_steps` when the run ends at
    rest (``rest``).  Distances are in the infinity norm (each input
    coordinate is bounded on its own).
    """
    visits = tuple(int(v) for v in visits)
    m = len(visits) - 1
    reach = _rest_to_rest_steps(problem, max_total)
    out = []
    for i, v in enumerate(visits):
        entry = problem.robot.p0 if i == 0 else _portal(problem, visits[i - 1], v)
        if i < m:
            nxt = visits[i + 1]
        elif loop_visit is not None and visits[loop_visit] != v:
            nxt = visits[loop_visit]
        else:
            out.append(min(stop_steps(problem), max_total) if rest else 1)
            continue
        dist = float(np.max(np.abs(_portal(problem, v, nxt) - entry)))
        steps = int(np.searchsorted(reach, dist))  # the first T with reach[T] >= dist
        out.append(max(1, min(steps, max_total)))
    return tuple(out)


class SessionClock:
    """The caller's deadline, applied to the session's LPs for the duration of a call (then restored)."""

    def __init__(self, session: LpSession, deadline: float | None) -> None:
        self.session, self.deadline = session, deadline
        self.saved = session.deadline

    def __enter__(self):
        if self.deadline is not None:
            limit = self.deadline if self.saved is None else min(self.saved, self.deadline)
            self.session.deadline = limit
        return self

    def __exit__(self, *exc) -> None:
        self.session.deadline = self.saved

    def check(self) -> None:
        limit = self.session.deadline
        if limit is not None and time.perf_counter() >= limit:
            raise TimeLimitReached("the time limit was reached during the timing search", stage=StoppedIn.TIMING)
