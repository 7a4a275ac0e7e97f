"""Print formulas in Spot syntax with the fewest parentheses that keep the tree.

``parse(to_string(f)) == f`` for every formula ``f`` (exactly, not just up to
meaning).  Conventions: constants print as ``1`` and ``0`` (as Spot does);
operators as ``!  X  F  G  &  |  xor  ->  <->  U  R  W  M``; a letter operator
is followed by a space (``G F a``, ``X !a``), ``!`` is not (``!a``); an atom is
printed bare when Spot's lexing reads the bare word as exactly that atom,
otherwise double-quoted with ``"`` and ``\\`` escaped.

Parentheses follow the precedence levels of the grammar (``grammar/ltl.lark``)::

    level 1  ->  <->      right-associative
    level 2  |            left-associative
    level 3  xor          left-associative
    level 4  &            left-associative
    level 5  U R W M      right-associative
    level 6  ! X F G      prefix
    level 7  atoms, constants

A child is parenthesised iff its level is lower than its parent's, or equal on
the side the parent's associativity does not absorb (``a & (b & c)``,
``(a U b) U c``, ``(a -> b) -> c``).
"""

from __future__ import annotations

from ltlplan.errors import SpecError
from ltlplan.spec.lexer import ATOM_RE
from ltlplan.spec.tree import Node, depth, size

# The node classes (ltlplan.spec.formula) print through this module, so it does
# not import them: it reads a node's ``children()``, an operator's ``symbol``, and
# an atom's ``name`` or a constant's ``value``.

_KEYWORDS = frozenset({"U", "R", "V", "W", "M", "xor"})

#: (level, right-associative) of each binary operator, by its symbol.
_BINARY_LEVEL: dict[str, tuple[int, bool]] = {
    "->": (1, True), "<->": (1, True),
    "|": (2, False),
    "xor": (3, False),
    "&": (4, False),
    "U": (5, True), "R": (5, True), "W": (5, True), "M": (5, True),
}
_UNARY_LEVEL = 6
_LEAF_LEVEL = 7


def _level(f: Node) -> int:
    n = len(f.children())
    return _BINARY_LEVEL[f.symbol][0] if n == 2 else _UNARY_LEVEL if n == 1 else _LEAF_LEVEL


def is_bare_atom(name: str) -> bool:
    """True iff Spot lexes the unquoted word ``name`` as exactly one atom named ``name``.

    That is: ``name`` is a word of letters, digits, ``_`` and ``.`` not starting
    with a digit, nor with ``F``, ``G`` or ``X`` unless a digit follows, and is not
    a keyword (``true``/``false`` in any case, ``U R V W M xor``).  ``let`` is bare:
    it is a keyword only where it starts a definition.
    """
    return (
        ATOM_RE.fullmatch(name) is not None
        and name not in _KEYWORDS
        and name.lower() not in ("true", "false")
    )


def quote_atom(name: str) -> str:
    """``name`` in double quotes, with ``\\`` and ``"`` escaped: it always reads back as the atom ``name``."""
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _atom(name: str) -> str:
    return name if is_bare_atom(name) else quote_atom(name)


#: The largest formula (tree nodes) printed; :func:`ltlplan.spec.parser.parse` accepts no larger one.
MAX_PRINT_SIZE = 100_000
#: The deepest formula printed (the printer recurses; parse accepts 128 levels, NNF may double that).
MAX_PRINT_DEPTH = 512


def to_string(f: Node) -> str:
    """Spot syntax for ``f`` that parses back to a formula equal to ``f``.

    A formula built in Python can share subformulas and stand for a tree far
    larger than its objects; one whose tree exceeds :data:`MAX_PRINT_SIZE`
    nodes or :data:`MAX_PRINT_DEPTH` levels raises :class:`~ltlplan.errors.SpecError`
    instead of printing for ever (its text could not be parsed back anyway).
    """
    if not callable(getattr(f, "children", None)):
        raise TypeError(f"not a formula node: {f!r}")
    n = size(f)
    if n > MAX_PRINT_SIZE:
        raise SpecError(f"the formula has {n} nodes written out, more than the {MAX_PRINT_SIZE} that can be printed")
    d = depth(f)
    if d > MAX_PRINT_DEPTH:
        raise SpecError(f"the formula is {d} levels deep, more than the {MAX_PRINT_DEPTH} that can be printed")
    return _to_string(f)


def _to_string(f: Node) -> str:
    kids = f.children()
    if len(kids) == 1:
        arg = _to_string(kids[0])
        if _level(kids[0]) < _UNARY_LEVEL:
            arg = f"({arg})"
        symbol = f.symbol
        return f"{symbol}{arg}" if symbol == "!" or arg.startswith("(") else f"{symbol} {arg}"
    if len(kids) == 2:
        level, right_assoc = _BINARY_LEVEL[f.symbol]
        left, right = _to_string(kids[0]), _to_string(kids[1])
        left_level, right_level = _level(kids[0]), _level(kids[1])
        if left_level < level or (left_level == level and right_assoc):
            left = f"({left})"
        if right_level < level or (right_level == level and not right_assoc):
            right = f"({right})"
        return f"{left} {f.symbol} {right}"
    name = getattr(f, "name", None)
    if name is not None:
        return _atom(name)
    return "1" if f.value else "0"


__all__ = ["to_string", "is_bare_atom", "quote_atom", "MAX_PRINT_SIZE", "MAX_PRINT_DEPTH"]
