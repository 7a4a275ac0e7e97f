"""Paths of the cell graph as plain data: the validated transition system and the candidate path.

The transition system is nodes ``0..N-1`` (the cells), an undirected adjacency,
the label set of each node and the nodes allowed at step 0.  A path of bound K
is ``c_0 .. c_K`` with ``c_{t+1} ∈ adj(c_t) ∪ {c_t}`` (staying put is always
allowed).  A *lasso* with loop ``l`` (``0 <= l < K``) closes with
``c_K = c_l`` and denotes the infinite run ``c_0 .. c_{K-1} (c_l .. c_{K-1})^ω``;
:func:`check_loop` and :class:`Candidate` are where that invariant is checked.
"""

from __future__ import annotations

import operator
from collections.abc import Collection, Sequence
from dataclasses import dataclass


def as_integer(x) -> int | None:
    """x as an int if it is an integer (Python or numpy, not bool), else None."""
    if isinstance(x, bool):
        return None
    try:
        return operator.index(x)
    except TypeError:
        return None


def check_loop(bound, loop) -> tuple[int, int]:
    """``(K, l)`` as ints when ``loop`` is a loop index of a lasso of bound ``bound`` (``0 <= l < K``), else ValueError."""
    k, l = as_integer(bound), as_integer(loop)
    if k is None or l is None or not 0 <= l < k:
        raise ValueError(f"a loop index at bound {bound!r} is an integer in 0..bound-1, got {loop!r}")
    return k, l


@dataclass(frozen=True)
class Candidate:
    """A discrete plan: cells ``c_0 .. c_K`` and the loop index of a lasso (or None).

    For a lasso ``cells[K] == cells[loop]`` and the infinite run is
    ``cells[:K]`` followed by ``cells[loop:K]`` forever.
    """

    cells: tuple[int, ...]
    loop: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "cells", tuple(int(c) for c in self.cells))
        if not self.cells:
            raise ValueError("a candidate needs at least one cell")
        if self.loop is not None:
            k, loop = check_loop(len(self.cells) - 1, self.loop)
            if self.cells[k] != self.cells[loop]:
                raise ValueError(f"a lasso must close: cells[{k}] = {self.cells[k]} != cells[{loop}]")

    @property
    def bound(self) -> int:
        """K, the index of the last cell."""
        return len(self.cells) - 1


@dataclass(frozen=True)
class TransitionSystem:
    """The validated cell graph: ``moves[i]`` = neighbours of i plus i itself, sorted."""

    moves: tuple[tuple[int, ...], ...]
    labels: tuple[frozenset[str], ...]
    initial: tuple[int, ...]

    @property
    def size(self) -> int:
        """N, the number of nodes."""
        return len(self.moves)


def _node(x, n: int, what: str) -> int:
    """x as a node id in 0..n-1, or a ValueError naming ``what`` it is."""
    i = as_integer(x)
    if i is None or not 0 <= i < n:
        raise ValueError(f"{what} {x!r} is not a node id in 0..{n - 1}")
    return i


def transition_system(
    adjacency: Sequence[Collection[int]], labels: Sequence[Collection[str]], initial: Collection[int]
) -> TransitionSystem:
    """Check and freeze the plain-data graph; raise ValueError on inconsistent data."""
    n = len(adjacency)
    if len(labels) != n:
        raise ValueError(f"{len(labels)} label sets for {n} nodes")
    if n == 0:
        raise ValueError("the graph has no nodes")
    neigh = [{_node(j, n, f"node {i}: neighbour") for j in adj} for i, adj in enumerate(adjacency)]
    for i, nodes in enumerate(neigh):
        for j in nodes:
            if i not in neigh[j]:
                raise ValueError(f"adjacency is not symmetric: {j} is a neighbour of {i} but not the converse")
    init = {_node(i, n, "initial node") for i in initial}
    return TransitionSystem(
        moves=tuple(tuple(sorted(nodes | {i})) for i, nodes in enumerate(neigh)),
        labels=tuple(frozenset(lab) for lab in labels),
        initial=tuple(sorted(init)),
    )


__all__ = ["Candidate", "TransitionSystem", "transition_system", "check_loop", "as_integer"]
