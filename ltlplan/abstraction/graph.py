"""The cell graph: the frozen :class:`CellGraph`, ``abstract(world)`` that builds it, the cells file.

A :class:`CellGraph` holds the cells ``cells[i]`` (``cells[i].id == i``), the
adjacent pairs ``edges[k] = (i, j)`` with ``i < j``, and for each edge the
shared boundary piece (``facets[k]``: its vertices) and its size
(``measures[k]``: length in 2D, area in 3D).  It is immutable: tuples and
read-only arrays, with the neighbour lists and the stacked rows of
:meth:`CellGraph.locate` derived once when it is made.
:meth:`CellGraph.to_networkx` gives the same graph as a networkx ``Graph``
(nodes carry ``"cell"``, edges ``"facet"`` and ``"measure"``, and
``G.graph["world"]``, ``G.graph["time_s"]``).  Cells are numbered by their
centres, bottom to top (then left to right), so pictures read naturally.

Tolerances are relative to the workspace diagonal: 2D works on a snapping
grid of about 1e-12 of it (:mod:`ltlplan.abstraction.decompose2d`), 3D snaps
cuts within ``RELATIVE_TOLERANCE`` = 1e-9 of it
(:mod:`ltlplan.abstraction.decompose3d`).
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ltlplan.abstraction import decompose2d, decompose3d
from ltlplan.abstraction.adjacency import adjacent_pairs
from ltlplan.abstraction.cells import Cell
from ltlplan.world.convex import Polytope
from ltlplan.world.cspace import configuration_world

if TYPE_CHECKING:
    from ltlplan.world.world import World

#: The abstraction's length tolerance as a fraction of the workspace diagonal.
RELATIVE_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class CellGraph:
    """The cells of a world's free space and their adjacency: the abstraction's output, immutable.

    ``cells[i]`` is the :class:`Cell` with id i; ``edges`` are the adjacent
    pairs ``(i, j)``, ``i < j``, each once, in the order the abstraction found
    them; ``facets[k]`` (vertices of the shared boundary piece) and
    ``measures[k]`` (its length in 2D, area in 3D) belong to ``edges[k]``.
    ``world`` is the world it was made from (None for cells given by hand),
    ``time_s`` how long that took.  Derived on construction:
    ``adjacency[i]``, the neighbours of i in edge order (what
    ``networkx.Graph.neighbors`` lists for the same edges).
    """

    cells: tuple[Cell, ...]
    edges: tuple[tuple[int, int], ...]
    facets: tuple[np.ndarray, ...]
    measures: tuple[float, ...]
    world: World | None = None
    time_s: float = 0.0
    adjacency: tuple[tuple[int, ...], ...] = field(init=False, repr=False)
    # A, b of all cells stacked, and where each cell's rows start: one product locates a point.
    _rows: tuple[np.ndarray, np.ndarray, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        cells = tuple(self.cells)
        n = len(cells)
        for i, c in enumerate(cells):
            if not isinstance(c, Cell):
                raise TypeError(f"cells[{i}] is not a Cell: {c!r}")
            if c.id != i:
                raise ValueError(f"cells[{i}] has id {c.id}; ids must be 0..N-1 in order")
        edges = tuple((int(i), int(j)) for i, j in self.edges)
        if len(set(edges)) != len(edges):
            raise ValueError("an edge is listed twice")
        for i, j in edges:
            if not 0 <= i < j < n:
                raise ValueError(f"edge ({i}, {j}) is not a pair i < j of cell ids in 0..{n - 1}")
        if not len(self.facets) == len(self.measures) == len(edges):
            raise ValueError(f"{len(edges)} edges, {len(self.facets)} facets and {len(self.measures)} measures")
        neighbours: list[list[int]] = [[] for _ in range(n)]
        for i, j in edges:
            neighbours[i].append(j)
            neighbours[j].append(i)
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "edges", edges)
        object.__setattr__(self, "facets", tuple(_frozen(f) for f in self.facets))
        object.__setattr__(self, "measures", tuple(float(m) for m in self.measures))
        object.__setattr__(self, "time_s", float(self.time_s))
        object.__setattr__(self, "adjacency", tuple(tuple(a) for a in neighbours))
        object.__setattr__(self, "_rows", _stacked_rows(cells))

    def __len__(self) -> int:
        """N, the number of cells."""
        return len(self.cells)

    @property
    def labels(self) -> tuple[frozenset[str], ...]:
        """``labels[i]``: the regions cell i lies in."""
        return tuple(c.labels for c in self.cells)

    def neighbors(self, i: int) -> tuple[int, ...]:
        """The cells adjacent to cell i."""
        return self.adjacency[i]

    def locate(self, p, *, tol: float = 1e-9) -> list[int]:
        """All cells whose closed polytope grown by ``tol`` contains p (``A p <= b + tol``), in id order."""
        A, b, starts = self._rows
        if not len(starts):
            return []
        worst = np.maximum.reduceat(A @ np.asarray(p, dtype=float) - b, starts)
        return np.flatnonzero(worst <= tol).tolist()

    def to_networkx(self):
        """The same graph as a ``networkx.Graph``: nodes ``0..N-1`` with ``"cell"``, edges with ``"facet"``, ``"measure"``.

        ``G.graph`` holds ``"world"`` and ``"time_s"``.  Edges are added in
        :attr:`edges` order, so ``G.neighbors(i)`` lists :attr:`adjacency` ``[i]``.
        """
        import networkx as nx  # only for users who want it: the library itself does not need networkx

        G = nx.Graph()
        G.graph["world"] = self.world
        for cell in self.cells:
            G.add_node(cell.id, cell=cell)
        for (i, j), facet, measure in zip(self.edges, self.facets, self.measures):
            G.add_edge(i, j, facet=facet, measure=measure)
        G.graph["time_s"] = self.time_s
        return G

    @classmethod
    def from_networkx(cls, G) -> "CellGraph":
        """The cell graph of a networkx graph in the form :meth:`to_networkx` makes.

        The edges are put in an order that keeps every ``G.neighbors(i)``
        order (so ``from_networkx(g.to_networkx())`` is ``g`` again).
        """
        cells = tuple(G.nodes[i]["cell"] for i in range(G.number_of_nodes()))
        edges = []
        for i, j, data in _in_neighbour_order(G):
            edges.append((min(i, j), max(i, j), data.get("facet", np.zeros((0, cells[i].dim))), data.get("measure", 0.0)))
        return cls(cells, tuple(e[:2] for e in edges), tuple(e[2] for e in edges), tuple(e[3] for e in edges),
                   world=G.graph.get("world"), time_s=G.graph.get("time_s", 0.0))


def _in_neighbour_order(G) -> list[tuple[int, int, dict]]:
    """G's edges in an order whose incidences list every ``G.neighbors(v)`` in G's order.

    Each node's consecutive incident edges must come in that order: a
    topological order of these precedences (Kahn's, ties broken by G's own
    edge order) exists, since the order the edges were added is one.
    """
    listed = list(G.edges(data=True))
    index = {frozenset((i, j)): k for k, (i, j, _) in enumerate(listed)}
    after: list[list[int]] = [[] for _ in listed]
    waiting = [0] * len(listed)
    for v in G.nodes:
        incident = [index[frozenset((v, u))] for u in G.neighbors(v)]
        for a, b in zip(incident, incident[1:]):
            after[a].append(b)
            waiting[b] += 1
    ready = [k for k, w in enumerate(waiting) if w == 0]
    heapq.heapify(ready)
    order = []
    while ready:
        k = heapq.heappop(ready)
        order.append(listed[k])
        for b in after[k]:
            waiting[b] -= 1
            if waiting[b] == 0:
                heapq.heappush(ready, b)
    if len(order) != len(listed):  # pragma: no cover - networkx keeps insertion order, so there is no cycle
        raise ValueError("the neighbour orders of the graph are inconsistent")
    return order


def _stacked_rows(cells: Sequence[Cell]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, b, starts)``: every cell's rows stacked, and the index of each cell's first row."""
    if not cells:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=int)
    A = _frozen(np.vstack([c.A for c in cells]))
    b = _frozen(np.concatenate([c.b for c in cells]))
    starts = np.cumsum([0] + [len(c.b) for c in cells[:-1]])
    starts.setflags(write=False)
    return A, b, starts


def abstract(world, *, side: str = "outer") -> CellGraph:
    """Decompose the free space of ``world`` into convex label-pure cells and their adjacency graph.

    For a robot with a footprint the free space is that of its reference
    point, the configuration space (:func:`~ltlplan.world.cspace.configuration_world`;
    ``side`` picks a disc's outer or inner polytope), and ``graph.world`` is
    that configuration-space world.
    """
    start = time.perf_counter()
    if world.robot is not None and not world.robot.footprint.is_point:  # a team's robots are points
        world = configuration_world(world, side=side)
    tol = RELATIVE_TOLERANCE * world.scale
    if world.dim == 2:
        cells, edges = _cells_2d(world, tol)
    else:
        cells, edges = _cells_3d(world, tol)
    return CellGraph(tuple(cells), tuple((i, j) for i, j, _, _ in edges), tuple(f for _, _, f, _ in edges),
                     tuple(m for _, _, _, m in edges), world=world, time_s=time.perf_counter() - start)


def _frozen(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


def _polygon_rows(V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit outward rows of a counter-clockwise convex polygon: edge p→q gives n = (q_y - p_y, p_x - q_x)/|q - p|."""
    D = np.concatenate([V[1:], V[:1]]) - V  # q - p along each edge (np.roll's values, without its overhead)
    N = np.c_[D[:, 1], -D[:, 0]]
    N = N / np.linalg.norm(N, axis=1)[:, None] + 0.0  # + 0.0 turns -0.0 into 0.0
    return N, np.einsum("ij,ij->i", N, V)


def _thin(V: np.ndarray, tol: float) -> bool:
    """Whether a convex polygon is narrower than tol (2·area/perimeter)."""
    W = np.concatenate([V[1:], V[:1]])  # each vertex's successor
    x, y = V[:, 0], V[:, 1]
    area = 0.5 * abs(float(np.dot(x, W[:, 1]) - np.dot(y, W[:, 0])))
    perimeter = float(np.sum(np.linalg.norm(W - V, axis=1)))
    return len(V) < 3 or 2 * area <= tol * perimeter


def _numbering(centres: np.ndarray) -> np.ndarray:
    """Old index of each new id: sort by the last coordinate, then the ones before it."""
    keys = tuple(np.round(centres[:, k], 9) for k in range(centres.shape[1]))
    return np.lexsort(keys)


def _cells_2d(world, tol: float):
    dec = decompose2d.decompose(world)
    debris = decompose2d.debris_width(world.scale)
    polys, labels = [], []
    for piece, lab in zip(dec.pieces, dec.labels):
        V = decompose2d.corners(dec.points, piece, dec.straight_tol)
        if _thin(V, debris):
            continue  # rounding debris (see decompose2d)
        A, b = _polygon_rows(V)
        polys.append(Polytope(A, b, V))
        labels.append(lab)
    return _numbered(polys, labels, tol)


def _cells_3d(world, tol: float):
    pieces, edges = decompose3d.decompose(world, tol)
    return _numbered([P for P, _ in pieces], [lab for _, lab in pieces], tol, edges)


def _numbered(polys: list[Polytope], labels: list[frozenset[str]], tol: float, edges=None):
    """Cells numbered by their centres, and the adjacency between them (computed unless given)."""
    w = polys[0].V.shape[1] if polys else 2
    order = _numbering(np.array([P.V.mean(axis=0) for P in polys]) if polys else np.zeros((0, w))).tolist()
    cells = [Cell(id=k, A=polys[old].A, b=polys[old].b, vertices=polys[old].V, labels=labels[old])
             for k, old in enumerate(order)]
    if edges is None:
        return cells, adjacent_pairs([polys[old] for old in order], tol)
    new = {old: k for k, old in enumerate(order)}
    return cells, [(min(new[i], new[j]), max(new[i], new[j]), face, m) for i, j, face, m in edges]


# ---------------------------------------------------------------------------
# Point location


def locate(graph: CellGraph, p, *, tol: float = 1e-9) -> list[int]:
    """All cells of ``graph`` whose closed polytope grown by ``tol`` contains p: :meth:`CellGraph.locate`."""
    return graph.locate(p, tol=tol)


# ---------------------------------------------------------------------------
# The cells file


def cells_to_json(graph: CellGraph) -> dict:
    """The cells-file form of a cell graph (see ``docs/world-format.md``, "The cells file")."""
    cells = []
    for c in graph.cells:
        cells.append(
            {
                "id": c.id,
                "vertices": c.vertices.tolist(),
                "halfspaces": {"A": c.A.tolist(), "b": c.b.tolist()},
                "labels": sorted(c.labels),
                "neighbors": sorted(graph.neighbors(c.id)),
            }
        )
    stats = {"cells": len(graph.cells), "edges": len(graph.edges), "time_s": graph.time_s}
    return {"cells": cells, "stats": stats}


__all__ = ["CellGraph", "abstract", "locate", "cells_to_json", "RELATIVE_TOLERANCE"]
