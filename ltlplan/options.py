"""The planner's option vocabulary: one enum per choice, and :class:`PlanOptions`, the options of a run.

Every value the planner, the command line and :mod:`ltlplan.batch` accept
for a choice is a member of one of these enums, so the three take one
vocabulary instead of copies.  The enums are ``str`` enums: a member equals
its string (``Mode.FIRST == "first"``), hashes like it, prints as it and is
written as it by :mod:`json`, so statistics, plan files and messages read the
same as with plain strings.

This module imports only the standard library: the command line parses its
options without importing the planner (start-up stays short), and every
stage of ``ltlplan`` may import it.

::

    options = PlanOptions(mode="shortest", timeout=30)   # strings are converted: options.mode is Mode.SHORTEST
    PlanOptions(mode="fastest")     # ValueError: mode must be one of ('first', 'shortest'), not 'fastest'
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, fields


class Choice(str, enum.Enum):
    """A ``str`` enum whose members print as their values (``f"{Mode.FIRST}"`` is ``first``)."""

    __str__ = str.__str__
    __format__ = str.__format__

    @classmethod
    def values(cls) -> tuple[str, ...]:
        """The members' values, in definition order (the allowed strings of the choice)."""
        return tuple(member.value for member in cls)

    @classmethod
    def parse(cls, name: str, value, *, optional: bool = False):
        """``value`` as a member of this enum; a ValueError naming the option ``name`` and the allowed values if it is none.

        ``optional``: None is allowed too (and returned as None).
        """
        if value is None and optional:
            return None
        try:
            return cls(value)
        except ValueError:
            allowed = (None, *cls.values()) if optional else cls.values()
            raise ValueError(f"{name} must be one of {allowed}, not {value!r}") from None


class Mode(Choice):
    """What the search returns: the first verified plan (shortened within the time limit), or the shortest bound's."""

    FIRST = "first"
    SHORTEST = "shortest"


class Semantics(Choice):
    """How a spec is read: over infinite runs (LTL: lassos) or finite runs that end at the last step (LTLf)."""

    LTL = "ltl"
    LTLF = "ltlf"


class Objective(Choice):
    """What the returned trajectory optimizes over its cell sequence (:mod:`ltlplan.continuous.objective`)."""

    NONE = "none"
    EFFORT = "effort"
    ENERGY = "energy"
    CLEARANCE = "clearance"


class Encoding(Choice):
    """The DIS-PLAN encoding: ``auto`` (reach-avoid when the formula has its shape, else BMC), ``bmc``, ``reach``."""

    AUTO = "auto"
    BMC = "bmc"
    REACH = "reach"


class ExplainMethod(Choice):
    """CON-PLAN's counterexample strategy (:func:`ltlplan.continuous.explain`)."""

    PREFIX = "prefix"
    CORE = "core"
    DILATE = "dilate"


class StoppedIn(Choice):
    """Where a run that gave no proven answer stopped (``PlanStats.stopped_in``)."""

    #: The time or size limit ran out building the automaton or its product with the cell graph.
    AUTOMATON = "automaton"
    #: ... in a SAT call.
    SAT = "sat"
    #: ... in an LP.
    LP = "lp"
    #: ... choosing the durations of a witness's visits (or looking for a stop).
    TIMING = "timing"
    #: ... checking a found plan against the exact world (the plan is not reported).
    VERIFICATION = "verification"
    #: ... checking a found plan against the disturbance's worst case.
    ROBUST_VERIFICATION = "robust_verification"
    #: The bound limit ``max_horizon`` was reached.
    MAX_HORIZON = "max_horizon"
    #: No candidate left, but some were set aside without a proof: nothing proven.
    UNPROVEN = "unproven"
    #: The time ran out proving an unsat of the cell abstraction on the robot's real paths.
    UNSAT_CHECK = "unsat_check"
    #: A team mission the joint search does not plan (a finite-run semantics: it plans infinite runs only).
    JOINT = "joint"
    #: No schedule of the team's own plans kept the robots apart.
    SEPARATION = "separation"
    #: The team's plans do not fit one horizon within the limit.
    TEAM_HORIZON = "team_horizon"


#: The allowed strings of each choice (the enums' values, in order).
MODES = Mode.values()
SEMANTICS = Semantics.values()
OBJECTIVES = Objective.values()
ENCODINGS = Encoding.values()
EXPLAIN_METHODS = ExplainMethod.values()
STOPPED_IN = StoppedIn.values()
#: The defaults of :func:`ltlplan.plan`: a verified plan at the cost of about one LP per visit, shortened
#: within the time limit (the shortest mode's cost grows with K: docs/benchmarks.md, "Sampling rate").
DEFAULT_MODE = Mode.FIRST
#: Chosen by measurement: docs/benchmarks.md, "Counterexample strategies".
DEFAULT_EXPLAIN = ExplainMethod.DILATE
#: The check LP's own cost, so no re-solve (docs/design-continuous.md, "Objectives").
DEFAULT_OBJECTIVE = Objective.EFFORT
DEFAULT_ENCODING = Encoding.AUTO
DEFAULT_TIMEOUT = 60.0

#: The options that are choices: field name -> (enum, whether None is allowed).
_CHOICES = {
    "mode": (Mode, False),
    "explain_method": (ExplainMethod, False),
    "encoding": (Encoding, False),
    "semantics": (Semantics, True),
    "objective": (Objective, False),
}


@dataclass(frozen=True)
class PlanOptions:
    """The options of one planning run: :func:`ltlplan.plan`'s keywords, with its defaults.

    Strings are converted to the enums (``mode="first"`` gives
    ``Mode.FIRST``); a value outside a choice is a ValueError naming the
    option and the allowed values.  ``semantics=None`` reads the spec's
    ``# semantics:`` header line (else ``ltl``).  ``dataclasses.asdict`` of
    it is JSON-able, and ``PlanOptions(**that)`` gives it back.
    """

    mode: Mode = DEFAULT_MODE
    max_horizon: int | None = None
    timeout: float = DEFAULT_TIMEOUT
    free_end: bool = False
    explain_method: ExplainMethod = DEFAULT_EXPLAIN
    samples_only: bool = False
    encoding: Encoding = DEFAULT_ENCODING
    seed: int | None = None
    semantics: Semantics | None = None
    objective: Objective = DEFAULT_OBJECTIVE
    explain_unsat: bool = True

    def __post_init__(self) -> None:
        # checked in the order plan() checks them, so the first bad option named is the same
        for name, (choice, optional) in _CHOICES.items():
            object.__setattr__(self, name, choice.parse(name, getattr(self, name), optional=optional))

    def as_kwargs(self) -> dict:
        """The options as keyword arguments of :func:`ltlplan.plan` (a shallow dict, members kept)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


__all__ = [
    "Choice", "Mode", "Semantics", "Objective", "Encoding", "ExplainMethod", "StoppedIn", "PlanOptions",
    "MODES", "SEMANTICS", "OBJECTIVES", "ENCODINGS", "EXPLAIN_METHODS", "STOPPED_IN",
    "DEFAULT_MODE", "DEFAULT_EXPLAIN", "DEFAULT_OBJECTIVE", "DEFAULT_ENCODING", "DEFAULT_TIMEOUT",
]
