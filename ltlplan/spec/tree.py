"""Walks over formula trees that need only ``children()``: node count and height.

These sit below :mod:`ltlplan.spec.formula` (which prints through
:mod:`ltlplan.spec.printer`, whose size and depth guards use them), so they
read nothing but the ``children()`` method of a node.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol


class Node(Protocol):
    """What these walks read of a formula node."""

    def children(self) -> tuple[Node, ...]:
        """The direct subformulas, left to right."""


def distinct_nodes(f: Any) -> list[Any]:
    """Each distinct node object of ``f`` once, children before parents.

    Iterative and linear in the number of distinct objects, so the functions
    built on it are fast at any depth and on shared subtrees (let-definitions
    and NNF share subtrees, whose tree can be exponentially larger).
    """
    order: list[Any] = []
    seen: set[int] = set()
    stack: list[tuple[Any, bool]] = [(f, False)]
    while stack:
        g, expanded = stack.pop()
        if expanded:
            order.append(g)
        elif id(g) not in seen:
            seen.add(id(g))
            stack.append((g, True))
            stack.extend((c, False) for c in g.children())
    return order


def _bottom_up(f: Any, combine: Callable[[Any, list[int]], int]) -> int:
    """Fold ``combine(node, values of its children)`` over the tree, each object once."""
    value: dict[int, int] = {}
    for g in distinct_nodes(f):
        value[id(g)] = combine(g, [value[id(c)] for c in g.children()])
    return value[id(f)]


def size(f: Any) -> int:
    """The number of nodes of the formula tree written out (atoms and constants count 1)."""
    return _bottom_up(f, lambda g, sizes: 1 + sum(sizes))


def depth(f: Any) -> int:
    """The height of the formula tree (an atom or a constant has depth 1)."""
    return _bottom_up(f, lambda g, depths: 1 + max(depths, default=0))


__all__ = ["Node", "distinct_nodes", "size", "depth"]
