"""What one planner run did: :class:`PlanStats`, frozen, with its plan-file form.

The planner counts into a :class:`~ltlplan.planner.stats.Tally` while it runs
and freezes it into the :class:`PlanStats` of the
:class:`~ltlplan.plans.result.Plan` it returns.
In a plan file the stats are one flat JSON object (:meth:`PlanStats.as_dict`,
read back by :meth:`PlanStats.from_dict`): the field names below, the LP solves
by purpose as ``lp_calls_<purpose>`` next to the numerical events, and the
quality measures by name.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping


def _frozen_map(d: Mapping | None) -> Mapping:
    return MappingProxyType(dict(d or {}))


@dataclass(frozen=True)
class PlanStats:
    """The counts and times of one run of :func:`ltlplan.plan`.

    * the search: ``mode`` (``"first"`` or ``"shortest"``), ``end`` (``"stay"``
      or ``"free"``), the abstraction's ``cells`` and ``edges``;
      ``iterations`` (SAT models checked), ``sat_calls``, ``lp_calls``,
      ``clauses_learned``, ``verification_failures`` (feasible LPs whose
      trajectory failed exact verification, with their messages),
      ``undecided_candidates`` (candidates whose LP HiGHS could not decide),
      ``margin_candidates`` (candidates of the relaxation that only exist
      within the margin δ of a boundary: :mod:`ltlplan.planner.relaxed`);
      all three kinds are set aside unproven, so a run that had any never answers
      ``unsat`` from the dynamics (``stopped_in = "unproven"`` instead);
      ``formulation``: the LP formulation the run solved with (``"sparse"`` or
      ``"condensed"``: :func:`ltlplan.planner.search.plan`'s formulation race);
    * the bounds: ``lower_bound`` — every bound below it is proven to have no
      plan *of the cell abstraction* (0: none proven; a robot fast enough to
      cross a wedge cell's corner between two samples may have a shorter
      one: :mod:`ltlplan.planner.relaxed`); ``first_horizon`` and ``time_first_plan_s`` — the
      bound and time of the first verified plan of the first mode's timing
      search (before shortening), ``timing_visits`` its cell visits,
      ``timing_shapes_timed_out`` the endings (at rest, lasso) it gave up on
      when their share of the time ran out;
    * the answer's reason: ``stopped_in`` (an ``unknown``: ``"automaton"``,
      ``"sat"``, ``"lp"``, ``"timing"``, ``"verification"`` (a found plan's
      check ran out of time: it is not reported), ``"max_horizon"``, ``"unproven"``, or
      ``"unsat_check"``: the cell abstraction admits no feasible run, but the
      relaxation that would prove it for the robot's real paths,
      :mod:`ltlplan.planner.relaxed`, did not finish),
      ``unsat_reason`` and a few ``unsat_lemmas`` in words (an ``unsat``);
    * why ``unsat`` in the formula's terms (:mod:`ltlplan.planner.conflict`):
      ``conflict``, the 1-based positions of a set of the spec's ``conflict_of``
      top-level conjuncts that is proven unsatisfiable, ``conflict_formula``
      their conjunction, ``conflict_minimal`` whether no conjunct of it can be
      dropped (else ``conflict_note`` says what was left undecided),
      ``conflict_checked_by`` (``"automaton"``: each subset's cell-graph
      product; ``"planner"``: each subset planned again) and
      ``time_conflict_s``, its time, not counted in ``time_total_s``;
      ``automaton_limit``: why the automaton stage gave no decision (its size
      budget; :class:`~ltlplan.errors.SizeLimitReached`), when the search went
      on without it;
    * a robot with a footprint (:mod:`ltlplan.world.cspace`): ``configuration``,
      the configuration space the answer was planned in — ``"exact"`` (a box
      footprint), ``"outer"`` (a disc's or ball's circumscribed polytope: its
      plans are the disc's), ``"inner"`` (the inscribed one: a relaxation,
      planned after the outer space's ``unsat`` or when x0 lies outside the
      outer space's free space; its ``unsat`` is a proof and its plans are
      verified on the disc), ``"point"`` (a body smaller than half the LP's
      margin: the reference point's own world, a relaxation whose plans keep
      the margin from the walls) — and ``configuration_note`` saying why;
    * a team (:mod:`ltlplan.planner.team`): ``team_stage``, the stage that produced the plan — ``"delays"``
      (each robot's own plan, some started late), ``"repair"`` (some robots planned again around the fixed runs
      of the robots before them), ``"joint"`` (the joint search), prefixed ``"assignment+"`` when a robot was
      named for each "some robot" atom first;
    * seconds: ``time_abstraction_s``, ``time_automaton_s``, ``time_sat_s``,
      ``time_lp_s``, ``time_verify_s``, ``time_timing_s``, ``time_total_s``;
    * ``lp``: the LP solves by purpose (``lp_calls_check``, ``lp_calls_core``,
      ...) and numerical events (fallbacks, time limits) by name;
    * ``quality``: the returned plan's measures (effort, energy, path length,
      duration, clearance; :mod:`ltlplan.planner.quality`) and the objective
      step (``objective``, ``objective_status``).
    """

    mode: str | None = None
    end: str | None = None
    cells: int | None = None
    edges: int | None = None
    formulation: str | None = None
    iterations: int = 0
    sat_calls: int = 0
    lp_calls: int = 0
    clauses_learned: int = 0
    closure_lemmas_shifted: int = 0
    verification_failures: int = 0
    undecided_candidates: int = 0
    margin_candidates: int = 0
    verification_messages: tuple[str, ...] = ()
    lower_bound: int = 0
    first_horizon: int | None = None
    time_first_plan_s: float | None = None
    timing_visits: int | None = None
    timing_shapes_timed_out: int = 0
    stopped_in: str | None = None
    unsat_reason: str | None = None
    unsat_lemmas: tuple[str, ...] = ()
    conflict: tuple[int, ...] = ()
    conflict_of: int | None = None
    conflict_formula: str | None = None
    conflict_minimal: bool | None = None
    conflict_checked_by: str | None = None
    conflict_note: str | None = None
    time_conflict_s: float | None = None
    automaton_limit: str | None = None
    configuration: str | None = None
    configuration_note: str | None = None
    team_stage: str | None = None
    time_abstraction_s: float = 0.0
    time_automaton_s: float = 0.0
    time_sat_s: float = 0.0
    time_lp_s: float = 0.0
    time_verify_s: float = 0.0
    time_timing_s: float | None = None
    time_total_s: float = 0.0
    lp: Mapping[str, int] = field(default_factory=dict)
    quality: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "verification_messages", tuple(self.verification_messages))
        object.__setattr__(self, "unsat_lemmas", tuple(self.unsat_lemmas))
        object.__setattr__(self, "conflict", tuple(self.conflict))
        object.__setattr__(self, "lp", _frozen_map(self.lp))
        object.__setattr__(self, "quality", _frozen_map(self.quality))

    def __reduce__(self):  # the read-only mappings do not pickle; rebuild from plain dicts
        return (PlanStats, tuple(dict(v) if isinstance(v, MappingProxyType) else v
                                 for v in (getattr(self, f.name) for f in dataclasses.fields(self))))

    def as_dict(self) -> dict:
        """The flat JSON object of a plan file (fields that are None or empty are left out)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            if f.name in ("lp", "quality"):
                continue
            v = getattr(self, f.name)
            if v is None or (isinstance(v, tuple) and not v):
                continue
            out[f.name] = list(v) if isinstance(v, tuple) else v
        out.update(self.lp)
        out.update(self.quality)
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "PlanStats":
        """The stats of a plan file: the named fields, :data:`QUALITY_KEYS` into ``quality``, the rest into ``lp``."""
        names = {f.name for f in dataclasses.fields(cls)} - {"lp", "quality"}
        known = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items() if k in names}
        quality = {k: v for k, v in d.items() if k in QUALITY_KEYS}
        lp = {k: v for k, v in d.items() if k not in names and k not in QUALITY_KEYS}
        return cls(**known, lp=lp, quality=quality)


#: The names :mod:`ltlplan.planner.quality` reports (its measures and the objective step).
QUALITY_KEYS = frozenset({
    "effort", "energy", "path_length", "duration", "min_clearance", "min_clearance_free_space",
    "min_clearance_regions", "min_clearance_note", "objective", "objective_status", "clearance_margin",
    "time_objective_s",
})
