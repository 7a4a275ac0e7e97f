"""Repair by measurement: lengthen the visits before the earliest infeasible sample until the LP is feasible.

See :mod:`ltlplan.planner.timing` (":func:`retime`").
"""

from __future__ import annotations

import time
from typing import Callable, Mapping, Sequence

import numpy as np

from ltlplan.continuous import ContinuousProblem, LpSession, check
from ltlplan.continuous.explain import earliest_infeasible_prefix, full_system, prefix_system
from ltlplan.continuous.lp import CandidateSolver, effort_cost, ray_support, search_cost
from ltlplan.continuous.candidate import cell_ids
from ltlplan.continuous.session import session_for
from ltlplan.planner.timing.convention import (CLOSURE_GROWTH, CONFIRM_EVERY, GROWTH, MAX_TOTAL, WIDEN_EVERY,
                                              SessionClock, Timing, ending_visit, estimate, expand,
                                              grown, loop_offset)

def _validate(problem: ContinuousProblem, visits, loop_visit, fixed) -> tuple[tuple[int, ...], int | None, dict[int, int]]:
    visits = cell_ids(problem, visits, who="timing", item="visit", empty="at least one visit is needed")
    for i in range(len(visits) - 1):
        a, b = visits[i], visits[i + 1]
        if a == b:
            raise ValueError(f"timing: visits {i} and {i + 1} are the same cell {a}; consecutive visits must differ")
        if (min(a, b), max(a, b)) not in problem.transitions:
            raise ValueError(f"timing: visits {i} and {i + 1} (cells {a}, {b}) are not adjacent")
    m = len(visits) - 1
    if loop_visit is not None:
        loop_visit = int(loop_visit)
        if not 0 <= loop_visit <= m:
            raise ValueError(f"timing: loop_visit {loop_visit} must be in 0..{m}")
        a, b = visits[m], visits[loop_visit]
        if loop_visit < m and (a == b or (min(a, b), max(a, b)) not in problem.transitions):
            raise ValueError(f"timing: the lasso closes from visit {m} (cell {a}) to visit {loop_visit} (cell {b}), "
                               "which must be adjacent cells (for 'stay in the last cell' use loop_visit = m)")
    fixed = {int(i): int(d) for i, d in (fixed or {}).items()}
    for i, d in fixed.items():
        if not 0 <= i <= m or d < 1:
            raise ValueError(f"timing: fixed duration {d} of visit {i} must be >= 1 for a visit in 0..{m}")
    return visits, loop_visit, fixed


def _samples(durations: Sequence[int], loop_visit: int | None, rest: bool) -> int:
    """Samples of the expanded candidate, K + 1."""
    return sum(durations) + (0 if loop_visit is None else loop_offset(durations, loop_visit, rest) + 1)


def _visit_of_steps(durations: Sequence[int], loop_visit: int | None, rest: bool) -> list[int]:
    """The visit of every step of the expanded candidate; a lap's re-entry and closure samples get ``m + 1``."""
    out = [i for i, d in enumerate(durations) for _ in range(d)]
    if loop_visit is not None:
        out += [len(durations)] * (loop_offset(durations, loop_visit, rest) + 1)
    return out


def _failing_step(solver: CandidateSolver, d: Sequence[int], loop_visit: int | None, rest: bool):
    """A step s of the infeasible candidate, in the visit holding its earliest infeasible step; or ``"closure"``.

    The prefix ``0 .. E_i`` with ``E_i = min(start_{i+1}, K)`` (the entry
    sample of the next visit; the lasso's appended samples count as one more
    visit) is infeasible for all i from some i* on (a longer prefix has more
    constraints), so i* comes by bisection.  The earliest infeasible step then
    is ``E_{i*}`` itself when the prefix ``0 .. E_{i*} - 1`` is feasible, else
    inside visit i* (``E_{i*} - 1``, the step returned, is in it).  0 means
    visit 0 cannot hold the start; ``"closure"``: the path is feasible without
    the lasso's closure.
    """
    K = solver.K
    starts = np.cumsum([0] + list(d))  # start_i, i = 0..m+1
    ends = [int(min(starts[i + 1], K)) for i in range(len(d))]
    if solver.loop is not None:
        ends.append(K)

    def infeasible(end: int) -> bool:
        # With the effort as its cost (the verdict is the same): measured on the hidden-modes system's K = 709
        # candidate, the bisection's prefixes took 67, 55, 28 and 43 dual simplex iterations instead of 365,
        # 108, 532 and 163 without one (docs/design-timing.md).
        return not solver.feasible(prefix_system(end - 1), purpose="timing", cost=effort_cost)

    hi = len(ends) - 1
    if solver.loop is not None and not infeasible(ends[hi]):
        return "closure"
    lo = -1  # ends[lo] feasible (-1: nothing), ends[hi] infeasible
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if infeasible(ends[mid]) else (mid, hi)
    end = ends[hi]  # >= 1: visit 0 has a sample
    if (hi > 0 and end - 1 == ends[hi - 1]) or not infeasible(end - 1):  # the prefix 0 .. end-1 is feasible
        return end
    return end - 1


def _closure_hint(solver: CandidateSolver) -> bool:
    """Whether the Farkas ray of the candidate's (infeasible) LP uses the closure rows: a hint, not a proof.

    One warm re-solve of the system just found infeasible, with the check's
    own cost (so it starts from the basis that certified it).  A ray without the closure proves the path itself
    infeasible; one with it only suggests that the closure is to blame.
    """
    out, lp = solver.solve(full_system(solver), purpose="timing", want_ray=True, cost=search_cost(solver.problem))
    if out.feasible:
        return False
    support = ray_support(lp, out.ray)
    return support is not None and support.closure



def _first_guess(problem, visits, loop_visit, rest, durations, fixed, max_total) -> list[int] | None:
    """The first durations: ``durations`` or the estimate, ``fixed`` in place, shrunk into ``max_total`` samples.

    None when no free visit is left to shrink.
    """
    if durations is None:
        d = list(estimate(problem, visits, loop_visit, rest=rest, max_total=max_total))
    else:
        d = [int(x) for x in durations]
        if len(d) != len(visits) or min(d) < 1:
            raise ValueError(f"timing: durations must be {len(visits)} integers >= 1, got {tuple(durations)}")
    for i, x in fixed.items():
        d[i] = x
    while _samples(d, loop_visit, rest) > max_total:  # a too generous guess: shrink it into the limit
        free = [i for i in range(len(d)) if i not in fixed and d[i] > 1]
        if not free:
            return None
        for i in free:
            d[i] = max(1, int(0.9 * d[i]))
    return d


def _carried(repaired, d: list[int], fixed, loop_visit, rest, max_total) -> list[int]:
    """``d`` with the visits before the last at least as long as an earlier ending's path repairs made them.

    A path failure is the infeasibility of a prefix ``0 .. s`` with ``x0`` and
    without the closure: it involves only the visits up to the one holding
    ``s``, the same in every ending of the visits, so each ending would make
    the repairs of the one before again (the hidden-modes system: 709 → 805 →
    905 samples, a check and 3-5 diagnosis LPs of seconds each per round).
    The last visit is not carried (its duration is the ending's own: a stop,
    an orbit).  ``d`` itself when nothing was carried or the carried guess
    would exceed ``max_total``.
    """
    if repaired is None:
        return d
    out = [max(x, repaired[i]) if i < len(d) - 1 and i not in fixed else x for i, x in enumerate(d)]
    return out if _samples(out, loop_visit, rest) <= max_total else d


def _record_path_repair(session: LpSession, visits: tuple[int, ...], d: list[int]) -> None:
    """Keep the durations of the visits before the last after a path repair (elementwise the longest so far)."""
    before = session.path_repairs.get(visits, (1,) * len(d))
    session.path_repairs[visits] = tuple(max(a, b) for a, b in zip(before, d[:-1])) + (1,)


def _blame(s, d, loop_visit, rest, fixed, failures: dict[int, int]) -> tuple[list[int], float]:
    """The visits to lengthen for a failure at step ``s`` (or ``"closure"``), and by how much.

    Only the closure failing: the lap (the stop, for rest) needs more time.
    Else the visit before the one holding s, widened to more earlier visits
    when it fails again (``failures`` counts them, updated here).
    """
    m = len(d) - 1
    if s == "closure":
        blamed = [i for i in range(loop_visit, m + 1) if i not in fixed]
        first, growth = m, CLOSURE_GROWTH
    else:
        first = _visit_of_steps(d, loop_visit, rest)[s] - 1
        blamed, growth = [], GROWTH
    if not blamed:
        failures[first] = failures.get(first, 0) + 1
        width = 1 + (failures[first] - 1) // WIDEN_EVERY
        blamed = [i for i in range(first, -1, -1) if i not in fixed][:width]
    return blamed, growth

def retime(
    problem: ContinuousProblem,
    visits: Sequence[int],
    *,
    loop_visit: int | None = None,
    rest: bool = False,
    durations: Sequence[int] | None = None,
    fixed: Mapping[int, int] | None = None,
    deadline: float | None = None,
    max_total: int = MAX_TOTAL,
    max_rounds: int = 200,
    locate: str = "visit",
    admissible: Callable[[tuple[int, ...], int | None], bool] | None = None,
    session: LpSession | None = None,
) -> Timing | None:
    """A feasible timing of ``visits`` (``loop_visit`` as in the module docstring), or None if it gives up.

    ``rest``: the at-rest ending (module docstring).  ``durations`` is the
    first guess (default :func:`estimate`); ``fixed`` maps visit indices to
    durations that are never changed.  Gives up (None) when a repair would need
    more than ``max_total`` samples (``K + 1``), after ``max_rounds``
    candidates, or when no visit before the failing sample may grow (the
    robot cannot stay in ``v_0`` or a fixed visit).  None proves nothing: it is
    not a lemma.  Raises :class:`~ltlplan.continuous.TimeLimitReached` once
    ``deadline`` (a ``time.perf_counter()`` instant) or the session's own
    deadline passes.  Bad input (visits not adjacent, a lasso that cannot
    close) raises :class:`~ltlplan.errors.LtlplanError`.

    ``locate`` is how the failing sample is found in an infeasible candidate:
    ``"visit"`` (bisection over the visits' boundaries, ~log2(m) LPs, then one
    LP to tell an entry from an overshoot; measured cheaper) or ``"step"``
    (:func:`~ltlplan.continuous.explain.earliest_infeasible_prefix`, the exact
    step, ~log2(K) LPs).

    ``admissible(cells, loop)``, when given, must accept a candidate before
    its LP is solved (the planner's word check for a formula with ``X``,
    whose truth may depend on the durations); a candidate it refuses ends the
    search (None): the repairs only know how to add time, not how to satisfy
    the formula.
    """
    if locate not in ("visit", "step"):
        raise ValueError(f"timing: locate must be 'visit' or 'step', not {locate!r}")
    session = session_for(problem, session)
    t0, calls0 = time.perf_counter(), session.stats.calls
    loop_visit = ending_visit(len(visits), loop_visit, rest)
    visits, loop_visit, fixed = _validate(problem, visits, loop_visit, fixed)
    d = _first_guess(problem, visits, loop_visit, rest, durations, fixed, max_total)
    if d is None:
        return None
    if durations is None and admissible is None:
        d = _carried(session.path_repairs.get(visits), d, fixed, loop_visit, rest, max_total)
    failures: dict[int, int] = {}
    closures = 0  # failures in a row blamed on the closure (0: the last failure was not)
    with SessionClock(session, deadline) as clock:
        for _ in range(max_rounds):
            clock.check()
            cells, loop = expand(visits, d, loop_visit, rest=rest)
            if admissible is not None and not admissible(cells, loop):
                return None
            solver = CandidateSolver.of(session, cells, loop)
            if locate == "step":
                k = earliest_infeasible_prefix(solver, purpose="timing")
                result = check(problem, cells, loop, session=session) if k is None else None
                s = "closure" if k is None else k + 1
            else:
                result = check(problem, cells, loop, session=session)
                s = None
                if not result.feasible:
                    # In a run of closure failures the ray's hint stands in for the diagnosis LP (the dearer
                    # one: random maze 2, n = 50: 10 diagnoses 3.1 s, 11 checks 1.1 s); every CONFIRM_EVERY-th
                    # round is diagnosed, so a wrong hint costs at most that many repairs.
                    hinted = closures % CONFIRM_EVERY != 0 and _closure_hint(solver)
                    s = "closure" if hinted else _failing_step(solver, d, loop_visit, rest)
                    closures = closures + 1 if s == "closure" else 0
            if result is not None and result.feasible:
                return Timing(visits, loop_visit, tuple(d), cells, loop, result,
                              session.stats.calls - calls0, time.perf_counter() - t0, rest)
            if s == 0:
                return None  # x0 is not in v_0
            blamed, growth = _blame(s, d, loop_visit, rest, fixed, failures)
            if not blamed:
                return None
            for i in blamed:
                d[i] = grown(d[i], growth)
            if s != "closure":
                _record_path_repair(session, visits, d)
            if _samples(d, loop_visit, rest) > max_total:
                return None
    return None
