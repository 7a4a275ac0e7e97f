"""LTL formula objects: immutable, hashable, structurally equal.

A formula is a tree of the node classes below, one explicit class per
operator (in the style of pylogics).  Nodes are frozen dataclasses with
required, typed fields, compared by structure, so
``parse("a U b") == Until(Atom("a"), Atom("b"))`` and formulas can be
dictionary keys and set members.  ``str(f)`` prints Spot syntax that parses
back to an equal formula (see :mod:`ltlplan.spec.printer`).

Binary operators are binary nodes (``a & b & c`` is ``And(And(a, b), c)``,
``a U b U c`` is ``Until(a, Until(b, c))``): the tree is exactly what was
written, which keeps ``parse(str(f)) == f`` exact.

Semantics (on an infinite word w = w_0 w_1 …, position i; ``w, i ⊨ φ``)::

    w, i ⊨ a        iff  a ∈ w_i
    w, i ⊨ X φ      iff  w, i+1 ⊨ φ
    w, i ⊨ φ U ψ    iff  ∃ j ≥ i: w, j ⊨ ψ and ∀ i ≤ k < j: w, k ⊨ φ
    w, i ⊨ φ R ψ    iff  ∀ j ≥ i: w, j ⊨ ψ or ∃ i ≤ k < j: w, k ⊨ φ
    F φ = 1 U φ     G φ = 0 R φ     φ W ψ = (φ U ψ) | G φ     φ M ψ = ψ U (φ & ψ)

Construction checks the field types (a ``TypeError`` for a missing field, a
non-formula operand, a non-str atom name or a non-bool constant; a
``ValueError`` for an empty atom name, which could not be printed back): one
``isinstance`` per field, negligible next to parsing (about 50 µs a token).
Every node computes its hash once, at construction, from its class name and
its children's hashes (already computed), because the encoders hash formulas a
lot; equality compares the class, then the hash, then the fields.  The hash is
not pickled: a pickle rebuilds the node through its constructor, so the hash
is that of the process that loads it (str hashes differ between processes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ltlplan.spec.printer import to_string


class Formula:
    """Base class of all formula nodes (abstract: build one of the concrete classes below).

    Subclasses are frozen dataclasses declared with ``eq=False``: equality and
    hashing are defined here and on :class:`Unary`, :class:`Binary`,
    :class:`Atom` and :class:`Constant`, once, on the cached hash.
    """

    __slots__ = ("_hash",)
    _hash: int

    def __init__(self, *args: object, **kwargs: object) -> None:
        # Concrete classes are dataclasses with their own __init__; only a bare Formula() lands here.
        raise TypeError(f"{type(self).__name__} is abstract: build one of its operator classes")

    def children(self) -> tuple[Formula, ...]:
        """The direct subformulas, left to right."""
        return ()

    def __str__(self) -> str:
        return to_string(self)

    def __hash__(self) -> int:
        return self._hash

    def __reduce__(self):
        # Rebuild through the constructor: validates, and recomputes the hash in
        # the loading process (str hashes differ between processes).
        return type(self), self._fields()

    def _fields(self) -> tuple:
        raise NotImplementedError  # pragma: no cover - every concrete class defines it


# Each __post_init__ checks its fields and sets ``_hash`` = the hash of (class name,
# *fields), reading a child's cached ``_hash`` directly, inline: they run once per node
# built, and the parser and NNF build many.
def _wrong(owner: Formula, field: str, kind: type) -> TypeError:
    value = getattr(owner, field)
    return TypeError(f"{type(owner).__name__}.{field} must be a {kind.__name__}, got {value!r}")


@dataclass(frozen=True, slots=True, eq=False)
class Constant(Formula):
    """``true`` or ``false`` (printed ``1`` and ``0``): holds at every position, or at none."""

    value: bool

    def __post_init__(self) -> None:
        if not isinstance(self.value, bool):
            raise _wrong(self, "value", bool)
        object.__setattr__(self, "_hash", hash(("Constant", self.value)))

    def _fields(self) -> tuple:
        return (self.value,)

    def __eq__(self, other: object) -> bool:
        if type(other) is not Constant:
            return NotImplemented
        return self.value is other.value

    # Defining __eq__ would otherwise set __hash__ to None.
    __hash__ = Formula.__hash__


@dataclass(frozen=True, slots=True, eq=False)
class Atom(Formula):
    """An atomic proposition, the name of a labelled region: ``w, i ⊨ a`` iff ``a ∈ w_i``.

    The name is a non-empty str (the printer quotes it when Spot would not read
    the bare word as this atom).
    """

    name: str

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise _wrong(self, "name", str)
        if not self.name:
            raise ValueError("Atom.name must not be empty")
        object.__setattr__(self, "_hash", hash(("Atom", self.name)))

    def _fields(self) -> tuple:
        return (self.name,)

    def __eq__(self, other: object) -> bool:
        if type(other) is not Atom:
            return NotImplemented
        return self is other or self.name == other.name

    # Defining __eq__ would otherwise set __hash__ to None.
    __hash__ = Formula.__hash__


@dataclass(frozen=True, slots=True, eq=False)
class Unary(Formula):
    """A node with one operand (abstract base of ``! X F G``)."""

    arg: Formula
    #: The operator's Spot spelling.
    symbol: ClassVar[str]

    def __post_init__(self) -> None:
        if type(self) is Unary:
            raise TypeError("Unary is abstract: build Not, Next, Eventually or Always")
        if not isinstance(self.arg, Formula):
            raise _wrong(self, "arg", Formula)
        object.__setattr__(self, "_hash", hash((type(self).__name__, self.arg._hash)))

    def children(self) -> tuple[Formula, ...]:
        return (self.arg,)

    def _fields(self) -> tuple:
        return (self.arg,)

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self is other or (self._hash == other._hash and self.arg == other.arg)

    # Defining __eq__ would otherwise set __hash__ to None.
    __hash__ = Formula.__hash__


@dataclass(frozen=True, slots=True, eq=False)
class Binary(Formula):
    """A node with two operands (abstract base of ``& | xor -> <-> U R W M``)."""

    left: Formula
    right: Formula
    #: The operator's Spot spelling.
    symbol: ClassVar[str]

    def __post_init__(self) -> None:
        if type(self) is Binary:
            raise TypeError("Binary is abstract: build one of And, Or, Xor, Implies, Equiv, Until, Release, "
                            "WeakUntil, StrongRelease")
        if not isinstance(self.left, Formula):
            raise _wrong(self, "left", Formula)
        if not isinstance(self.right, Formula):
            raise _wrong(self, "right", Formula)
        object.__setattr__(self, "_hash", hash((type(self).__name__, self.left._hash, self.right._hash)))

    def children(self) -> tuple[Formula, ...]:
        return (self.left, self.right)

    def _fields(self) -> tuple:
        return (self.left, self.right)

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self is other or (
            self._hash == other._hash and self.left == other.left and self.right == other.right
        )

    # Defining __eq__ would otherwise set __hash__ to None.
    __hash__ = Formula.__hash__


# -- unary operators -----------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class Not(Unary):
    """Negation ``!a``: ``w, i ⊨ !a`` iff not ``w, i ⊨ a``."""

    symbol: ClassVar[str] = "!"


@dataclass(frozen=True, slots=True, eq=False)
class Next(Unary):
    """Next ``X a``: a holds at the next position, ``w, i+1 ⊨ a``."""

    symbol: ClassVar[str] = "X"


@dataclass(frozen=True, slots=True, eq=False)
class Eventually(Unary):
    """Eventually ``F a`` = ``1 U a``: a holds now or at some later position."""

    symbol: ClassVar[str] = "F"


@dataclass(frozen=True, slots=True, eq=False)
class Always(Unary):
    """Always ``G a`` = ``0 R a``: a holds now and at every later position."""

    symbol: ClassVar[str] = "G"


# -- Boolean binary operators --------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class And(Binary):
    """Conjunction ``a & b``: both hold at this position."""

    symbol: ClassVar[str] = "&"


@dataclass(frozen=True, slots=True, eq=False)
class Or(Binary):
    """Disjunction ``a | b``: at least one holds at this position."""

    symbol: ClassVar[str] = "|"


@dataclass(frozen=True, slots=True, eq=False)
class Xor(Binary):
    """Exclusive or ``a xor b`` = ``!(a <-> b)``: exactly one holds at this position."""

    symbol: ClassVar[str] = "xor"


@dataclass(frozen=True, slots=True, eq=False)
class Implies(Binary):
    """Implication ``a -> b`` = ``!a | b``."""

    symbol: ClassVar[str] = "->"


@dataclass(frozen=True, slots=True, eq=False)
class Equiv(Binary):
    """Equivalence ``a <-> b`` = ``(a & b) | (!a & !b)``: both hold or neither does."""

    symbol: ClassVar[str] = "<->"


# -- temporal binary operators -------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class Until(Binary):
    """Strong until ``a U b``: b holds at some position j ≥ i, and a at every position from i before j."""

    symbol: ClassVar[str] = "U"


@dataclass(frozen=True, slots=True, eq=False)
class Release(Binary):
    """Release ``a R b`` = ``!(!a U !b)``: b holds up to and including the first position where a holds, or forever."""

    symbol: ClassVar[str] = "R"


@dataclass(frozen=True, slots=True, eq=False)
class WeakUntil(Binary):
    """Weak until ``a W b`` = ``(a U b) | G a``: like ``U`` without the obligation that b ever holds."""

    symbol: ClassVar[str] = "W"


@dataclass(frozen=True, slots=True, eq=False)
class StrongRelease(Binary):
    """Strong release ``a M b`` = ``b U (a & b)``: like ``R`` with the obligation that a holds some time."""

    symbol: ClassVar[str] = "M"


TRUE = Constant(True)
FALSE = Constant(False)

__all__ = [
    "Formula", "Constant", "Atom", "Unary", "Binary",
    "Not", "Next", "Eventually", "Always",
    "And", "Or", "Xor", "Implies", "Equiv", "Until", "Release", "WeakUntil", "StrongRelease",
    "TRUE", "FALSE",
]
