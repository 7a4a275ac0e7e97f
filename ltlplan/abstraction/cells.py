"""Convex cells of the free space and the cell adjacency graph.

The abstraction (``ltlplan.abstraction``) turns a world into a
:class:`~ltlplan.abstraction.graph.CellGraph` whose ``cells[i]`` is the
:class:`Cell` with id i.  Two cells are adjacent iff they share a boundary
piece of dimension w-1 and positive measure (the seed's footnote 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlplan.world.convex import measure


@dataclass(frozen=True, eq=False)
class Cell:
    """A convex cell ``{p in R^w : A p <= b}`` of the free space.

    ``A`` (k x w) and ``b`` (k,) are irredundant with unit-norm rows;
    ``vertices`` (v x w) are the cell's vertices (in 2D in counter-clockwise
    boundary order); ``labels`` is the set of region names the cell lies in.
    Arrays are read-only.
    """

    id: int
    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray
    labels: frozenset[str]

    def __post_init__(self) -> None:
        for name in ("A", "b", "vertices"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def dim(self) -> int:
        """The workspace dimension w."""
        return self.A.shape[1]

    @property
    def center(self) -> np.ndarray:
        """The mean of the vertices (a point of the interior for a full-dimensional cell)."""
        return self.vertices.mean(axis=0)

    @property
    def measure(self) -> float:
        """The cell's area (2D) or volume (3D)."""
        return measure(self.vertices)

    def contains(self, p, tol: float = 1e-9) -> bool:
        """Whether the point p satisfies ``A p <= b + tol``."""
        return bool(np.all(self.A @ np.asarray(p, dtype=float) <= self.b + tol))
