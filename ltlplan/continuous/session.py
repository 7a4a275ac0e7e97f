"""The mutable side of CON-PLAN: one :class:`LpSession` per run holds the deadline, the LP counts and the caches.

A :class:`~ltlplan.continuous.problem.ContinuousProblem` is immutable data;
everything that changes while a run solves its LPs lives in the session, in
the open, and is passed to :func:`~ltlplan.continuous.check`,
:func:`~ltlplan.continuous.explain` and the other solving functions as their
``session`` keyword.  None of it changes what an LP means: caches only save
work, the deadline only stops solves (they then have no verdict).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


#: Purposes of guide LPs (:mod:`ltlplan.continuous.stopping`: the quickest stop, the equilibrium of a cell):
#: counted by purpose only, not in :attr:`LpStats.calls` (see there).
GUIDES = frozenset({"stop", "equilibrium"})


@dataclass
class LpStats:
    """Counts of LP solves and their time, per purpose (``check``, ``prefix``, ``core``, ...), and events.

    ``by_purpose`` counts every solve.  ``calls`` and ``time_s`` (a run's
    ``lp_calls``) count the LPs of candidate cell sequences — checks,
    explanations, timings, objectives — the seed's measure of the search's
    work, which the benchmark tables compare across versions.  The
    :data:`GUIDES` (a few LPs per run that only guide which witness to time)
    are left out of them, so a change in how often a guide is consulted does
    not read as a change in the search; they are reported as
    ``lp_calls_stop`` and ``lp_calls_equilibrium``.
    """

    calls: int = 0
    time_s: float = 0.0
    by_purpose: dict[str, list] = field(default_factory=dict)
    events: dict[str, int] = field(default_factory=dict)

    def record(self, purpose: str, seconds: float) -> None:
        """Count one solve of ``seconds`` made for ``purpose`` (in ``calls`` unless it is one of the :data:`GUIDES`)."""
        if purpose not in GUIDES:
            self.calls += 1
            self.time_s += seconds
        entry = self.by_purpose.setdefault(purpose, [0, 0.0])
        entry[0] += 1
        entry[1] += seconds

    def solved(self, purpose: str, outcome) -> None:
        """Count the solve ``outcome`` (a back end's :class:`~ltlplan.continuous.backends.Outcome`) and its fallbacks."""
        self.record(purpose, outcome.seconds)
        for retry in outcome.retries:
            self.count(f"retry_{retry}")

    def absorb(self, other: "LpStats") -> None:
        """Add ``other``'s solves and events to these (a run that changed sessions keeps one count)."""
        self.calls += other.calls
        self.time_s += other.time_s
        for purpose, (calls, seconds) in other.by_purpose.items():
            entry = self.by_purpose.setdefault(purpose, [0, 0.0])
            entry[0] += calls
            entry[1] += seconds
        for event, k in other.events.items():
            self.events[event] = self.events.get(event, 0) + k

    def count(self, event: str) -> None:
        """Count a noteworthy event (a fallback, a disagreement)."""
        self.events[event] = self.events.get(event, 0) + 1

    def counts(self) -> dict[str, int]:
        """The solves by purpose (``lp_calls_<purpose>``) and the events by name: what a plan's stats report."""
        return {**{f"lp_calls_{k}": v[0] for k, v in self.by_purpose.items()}, **self.events}

    def as_dict(self) -> dict:
        """A JSON-friendly summary."""
        return {"lp_calls": self.calls, "lp_time_s": self.time_s, **self.counts()}


class LpSession:
    """The run-time state of CON-PLAN on one problem (mutable on purpose; see the module docstring).

    * ``problem``: the :class:`~ltlplan.continuous.problem.ContinuousProblem` it serves;
    * ``deadline``: a ``time.perf_counter()`` instant (None: no limit); every
      later solve must end by it or raises
      :class:`~ltlplan.errors.TimeLimitReached`;
    * ``stats``: :class:`LpStats` of every solve made in the session;
    * ``row_operators``: condensed row blocks shared by the candidates, keyed
      by block, and the powers of the base operators the blocks share, or the
      sparse form's blocks (keys ``("sparse", ...)``; filled by
      :mod:`~ltlplan.continuous.formulations`);
    * ``hop_tables``: hop distances and predecessors in the cell graph, keyed by
      source cell (filled by :mod:`~ltlplan.continuous.generalize`);
    * ``last_candidate``: the solver of the last candidate, so that
      ``explain`` after ``check`` of the same candidate starts from its warm
      model and known verdicts (set by :mod:`~ltlplan.continuous.lp`);
    * ``path_repairs``: per visit sequence, the durations its path repairs
      reached (filled by :func:`~ltlplan.planner.timing.retime`), so that the
      next ending of the same visits starts from them.
    """

    def __init__(self, problem, *, deadline: float | None = None) -> None:
        self.problem = problem
        self.stats = LpStats()
        self.deadline = deadline
        self.row_operators: dict = {}
        self.hop_tables: dict = {}
        self.last_candidate = None
        self.path_repairs: dict[tuple[int, ...], tuple[int, ...]] = {}

    @property
    def deadline(self) -> float | None:
        """The instant every later solve must end by (None: no limit)."""
        return self._deadline

    @deadline.setter
    def deadline(self, deadline: float | None) -> None:
        if deadline is not None and (isinstance(deadline, bool) or not isinstance(deadline, (int, float))
                                     or math.isnan(deadline)):
            raise ValueError(f"deadline must be a time.perf_counter() instant or None, not {deadline!r}")
        self._deadline = None if deadline is None else float(deadline)


def session_for(problem, session: LpSession | None) -> LpSession:
    """``session`` (checked to serve ``problem``), or a new session for ``problem`` when None."""
    if session is None:
        return LpSession(problem)
    if not isinstance(session, LpSession):
        raise TypeError(f"session must be an LpSession, not {type(session).__name__}")
    if session.problem is not problem:
        raise ValueError("session: this LpSession was made for another ContinuousProblem")
    return session
