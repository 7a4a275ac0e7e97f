"""The graphs whose witnesses the timing search tries when the product's own fails (:mod:`~ltlplan.planner.sources`).

The product's witness is the shortest accepting lasso of the cell graph; it
knows nothing of the robot.  When the timing search cannot fly it, the planner
asks the same emptiness check (:func:`~ltlplan.discrete.graph_satisfiable`)
over a transformed graph whose runs, mapped back by ``cell_of``, are exactly
the runs of the cell graph of some kind:

* :func:`prefixed_graph`: runs that start with given visits (a moving start:
  :mod:`~ltlplan.planner.coasting`);
* :func:`avoiding_graph`: runs that never pass straight through a cell from
  one given neighbour to another (a visit a formula with ``X`` keeps to a
  sample or two, in a region the robot cannot cross that fast: it should touch
  the region and come back instead).

Each returns ``(adjacency, labels, starts, cell_of)``; staying put on a node
is a repeated letter, as on any node (the emptiness check adds the
self-loops).  :func:`short_passes` names the passes to avoid.
"""

from __future__ import annotations

import numpy as np

def short_passes(cells, timed, ending, fixed, *, tol: float) -> set[tuple[int, int, int]]:
    """The passes ``(q, p, r)`` through the ``fixed`` visits of ``timed`` (its ``ending``), q and r apart.

    q and r touching (a shared face or corner, :func:`touching`) may be
    passed in a sample or two however wide p is: the robot cuts p's corner
    between them.
    """
    lv = ending.loop_visit(timed)
    m = len(timed) - 1
    out = set()
    for i in fixed:
        nxt = timed[i + 1] if i < m else (timed[lv] if lv is not None else None)
        if i > 0 and nxt is not None and not touching(cells[timed[i - 1]], cells[nxt], tol):
            out.add((timed[i - 1], timed[i], nxt))
    return out


def prefixed_graph(adjacency, labels, visits):
    """The graph whose runs start with ``visits`` and then go on in the original graph.

    Nodes ``N .. N+m-1`` are copies of ``visits[:-1]`` (m = len(visits) - 1),
    each leading only to the next, the last to the real node ``visits[-1]``;
    the one start is node N (the real node of a single visit).
    """
    N, m = len(adjacency), len(visits) - 1
    if m == 0:  # one visit: the run starts in it
        return [tuple(a) for a in adjacency], list(labels), [int(visits[0])], np.arange(N)
    adj = [tuple(a) for a in adjacency] + [(N + i + 1,) for i in range(m - 1)] + [(int(visits[-1]),)]
    labs = list(labels) + [labels[v] for v in visits[:-1]]
    cell_of = np.concatenate([np.arange(N), np.asarray(visits[:-1], dtype=int)])
    return adj, labs, [N], cell_of


def avoiding_graph(adjacency, labels, initial, banned):
    """The graph whose runs from ``initial`` are the cell graph's runs without a move ``p → c → n`` for ``(p, c, n)`` in ``banned``.

    A move is between distinct cells; stays in between do not count (``p c c
    n`` is the same pass).  Nodes are pairs (the previous distinct cell, or
    -1 at the start; the current cell): the line graph of the cell graph plus
    the start nodes ``(-1, c)``.
    """
    index: dict[tuple[int, int], int] = {}
    cell_of: list[int] = []

    def node(p: int, c: int) -> int:
        if (p, c) not in index:
            index[(p, c)] = len(cell_of)
            cell_of.append(c)
        return index[(p, c)]

    starts = [node(-1, int(c)) for c in initial]
    for p, nbrs in enumerate(adjacency):  # every move p -> c: each node's successors (c, n) exist below
        for c in nbrs:
            node(p, int(c))
    pairs = list(index)
    adj = [tuple(node(c, int(n)) for n in adjacency[c] if (p, c, int(n)) not in banned) for p, c in pairs]
    return adj, [labels[c] for c in cell_of], starts, np.asarray(cell_of, dtype=int)


def beyond_bounds(cells, robot, *, tol: float) -> frozenset[int]:
    """The cells no sample can lie in: every vertex beyond one of the robot's position bounds by more than ``tol``."""
    bounds = getattr(robot, "state_bounds", None)
    if bounds is None:
        return frozenset()
    B = np.asarray(bounds, dtype=float)[list(robot.position)]
    lo = np.where(np.isnan(B[:, 0]), -np.inf, B[:, 0])
    hi = np.where(np.isnan(B[:, 1]), np.inf, B[:, 1])
    if not (np.isfinite(lo).any() or np.isfinite(hi).any()):
        return frozenset()
    out = set()
    for i, cell in enumerate(cells):
        V = np.asarray(cell.vertices, dtype=float)
        if np.any(np.all(V > hi + tol, axis=0) | np.all(V < lo - tol, axis=0)):
            out.add(i)
    return frozenset(out)


def touching(a, b, tol: float) -> bool:
    """Whether the closed convex cells a and b meet (a common face, edge or vertex), within ``tol``.

    Two convex polytopes of a decomposition meet in a face of one of them,
    whose vertices are vertices of that cell: so some vertex of one lies in
    the other (or they are the same cell).
    """
    return a is b or any(b.contains(v, tol) for v in a.vertices) or any(a.contains(v, tol) for v in b.vertices)
