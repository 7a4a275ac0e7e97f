"""Deciding whether some run of a cell graph satisfies an LTL formula.

A run of the graph (adjacency over nodes 0..N-1, staying put always allowed)
is an infinite path c₀ c₁ … with c₀ initial and c_{t+1} ∈ adj(c_t) ∪ {c_t}; its
word is labels(c₀) labels(c₁) ….  Every finite path extends to a run, so

    some run satisfies φ  ⇔  the product of the graph with a generalized Büchi
                             automaton A_φ for φ has a reachable accepting cycle.

Product: states (c, q); an automaton transition q --λ--> q' that admits
labels(c) gives an edge (c, q) → (c', q') for every c' ∈ adj(c) ∪ {c}, carrying
the transition's acceptance marks (parallel edges are merged and their marks
united: a cycle may take a different one on every pass).  The product is
explored breadth-first from the initial states (c₀, q₀) only.

Emptiness: a cycle is accepting iff it carries every mark; one exists iff some
reachable strongly connected component has an internal edge (it is
non-trivial) and, for every acceptance set, an internal edge marked with it.
Components come from ``scipy.sparse.csgraph.connected_components``.

Witness: for an accepting component, a member s near an initial state (the
few nearest by breadth-first distance are tried), a shortest prefix to s, and a
cycle through s inside the component that carries every mark.  The cycle is a
shortest one, found breadth-first over (node, marks collected so far), when the
component size times 2^(number of acceptance sets) is at most
``EXACT_CYCLE_BUDGET``; otherwise a nearest-neighbour tour (go to the nearest
edge covering a missing mark, the last one charged for the way back to s, then
return to s).  The product lasso's cell sequence is put in canonical form (loop
reduced to its primitive root, prefix rolled into the loop), which changes the
representation, never the infinite path; the shortest of the candidates is
returned.  The witness is therefore short but not guaranteed shortest: its
bound is an upper bound on the shortest satisfying lasso, not a lower bound.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Collection, Sequence

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from ltlplan.errors import TimeLimitReached
from ltlplan.discrete.automaton import GBA, ltl_to_gba
from ltlplan.discrete.paths import Candidate
from ltlplan.spec.formula import Formula

__all__ = ["Witness", "graph_satisfiable", "gba_accepts_lasso"]

#: Largest (component size) · 2^(acceptance sets) for which the accepting cycle
#: is searched exactly (breadth-first over node × marks); above it, greedily.
EXACT_CYCLE_BUDGET = 50_000
#: How many members of an accepting component (the nearest to the start) are
#: tried as the point where the witness's loop closes.
ENTRY_CANDIDATES = 4


@dataclass(frozen=True)
class Witness(Candidate):
    """A lasso c₀ … c_K of the graph with ``cells[K] == cells[loop]``, 0 <= loop < K.

    Its infinite path is c₀ … c_{K-1} followed by c_loop … c_{K-1} forever, the
    same convention as the BMC's lasso candidates (checked by :class:`Candidate`).
    """

    loop: int


def graph_satisfiable(
    adjacency: Sequence[Collection[int]],
    labels: Sequence[Collection[str]],
    initial: Collection[int],
    formula: Formula,
    *,
    automaton: GBA | None = None,
    deadline: float | None = None,
    start_letter: Collection[str] | None = None,
) -> Witness | None:
    """A lasso of the graph whose word satisfies ``formula``, or None iff no run does.

    ``adjacency[i]`` are the nodes reachable from i in one move (a self-loop is
    always added), ``labels[i]`` the atoms true at i, ``initial`` the allowed
    start nodes.  ``automaton`` may pass a prebuilt ``ltl_to_gba(formula)``.
    Raises ValueError on a malformed graph, and :class:`~ltlplan.errors.TimeLimitReached` once
    ``deadline`` (a ``time.perf_counter()`` instant) has passed.
    """
    n = len(adjacency)
    if len(labels) != n:
        raise ValueError(f"labels has {len(labels)} entries but adjacency has {n} nodes")
    successors = []
    for i, nbrs in enumerate(adjacency):
        bad = [j for j in nbrs if not (isinstance(j, (int, np.integer)) and 0 <= j < n)]
        if bad:
            raise ValueError(f"adjacency[{i}] has nodes outside 0..{n - 1}: {bad}")
        successors.append(tuple(sorted({int(j) for j in nbrs} | {i})))
    starts = sorted({int(c) for c in initial})
    bad = [c for c in starts if not 0 <= c < n]
    if bad:
        raise ValueError(f"initial nodes outside 0..{n - 1}: {bad}")
    gba = ltl_to_gba(formula, deadline=deadline) if automaton is None else automaton
    product = _Product(gba, successors, [frozenset(l) for l in labels], starts, deadline=deadline,
                       start_letter=None if start_letter is None else frozenset(start_letter))
    found = product.accepting_lasso()
    return None if found is None else Witness(*found)


def gba_accepts_lasso(gba: GBA, word: Sequence[Collection[str]], loop: int) -> bool:
    """True iff ``gba`` accepts word[0..K-1] followed by word[loop..K-1] forever."""
    k = len(word)
    if not 0 <= loop < k:
        raise ValueError(f"loop {loop} outside 0..{k - 1} for a word of length {k}")
    successors = [(i + 1,) for i in range(k - 1)] + [(loop,)]
    product = _Product(gba, successors, [frozenset(w) for w in word], [0])
    return product.accepting_components().size > 0


class _Product:
    """The reachable part of (Kripke structure) × (automaton), built once."""

    def __init__(self, gba: GBA, successors, labels, starts, *, deadline: float | None = None,
                 start_letter: frozenset[str] | None = None) -> None:
        self.gba = gba
        self.full = (1 << gba.num_acceptance_sets) - 1
        # Nodes are numbered in breadth-first discovery order, which is also the
        # order they are expanded in, so the edges come out grouped by source:
        # node u's edges are dst[first[u]:first[u+1]], with marks kind[...].
        self.cell: list[int] = []
        self.dist: list[int] = []
        self.parent: list[int] = []
        self.first: list[int] = [0]
        self.dst: list[int] = []
        self.kind: list[int] = []  # index into self.masks
        self.masks: list[int] = []  # the distinct mark bitmasks
        mask_index: dict[int, int] = {}
        n = len(successors)
        index = [-1] * (n * gba.num_states)  # node of (c, q) at q * n + c, -1 if not yet found
        moves: dict[tuple[int, frozenset[str]], list[tuple[int, int]]] = {}
        state: list[int] = []

        def add(c: int, q: int, dist: int, parent: int) -> int:
            index[q * n + c] = len(self.cell)
            self.cell.append(c)
            state.append(q)
            self.dist.append(dist)
            self.parent.append(parent)
            return index[q * n + c]

        def kind_of(mask: int) -> int:
            if mask not in mask_index:
                mask_index[mask] = len(self.masks)
                self.masks.append(mask)
            return mask_index[mask]

        for q0 in sorted(gba.initial):
            for c in starts:
                if index[q0 * n + c] < 0:
                    add(c, q0, 0, -1)
        if start_letter is not None:  # position 0 reads its own letter: its nodes are not the later (c, q)
            for c, q in zip(self.cell, state):
                index[q * n + c] = -1
        n_start = len(self.cell)
        u = 0
        while u < len(self.cell):
            if deadline is not None and u % 1024 == 0 and time.perf_counter() > deadline:
                raise TimeLimitReached(stage="automaton", message=f"the time limit was reached while exploring the product ({u} nodes so far)")
            c, q = self.cell[u], state[u]
            key = (q, start_letter if start_letter is not None and u < n_start else labels[c])
            if key not in moves:
                moves[key] = [(q2, kind_of(m)) for q2, m in self._moves(*key)]
            for q2, k in moves[key]:
                base = q2 * n
                for c2 in successors[c]:
                    v = index[base + c2]
                    self.dst.append(add(c2, q2, self.dist[u] + 1, u) if v < 0 else v)
                self.kind.extend([k] * len(successors[c]))
            self.first.append(len(self.dst))
            u += 1

    def out(self, u: int):
        """The edges leaving node u: pairs (successor, marks bitmask)."""
        a, b = self.first[u], self.first[u + 1]
        return zip(self.dst[a:b], [self.masks[k] for k in self.kind[a:b]])

    def _moves(self, q: int, letter: frozenset[str]) -> list[tuple[int, int]]:
        """Automaton successors of q on ``letter``, with the union of the marks of parallel transitions."""
        merged: dict[int, int] = {}
        for t in self.gba.outgoing(q):
            if t.admits(letter):
                bits = sum(1 << j for j in t.marks)
                merged[t.target] = merged.get(t.target, 0) | bits
        return sorted(merged.items())

    def accepting_components(self) -> np.ndarray:
        """The accepting strongly connected components, as labels into ``self.component``."""
        n = len(self.cell)
        self.component = np.zeros(n, dtype=np.int64)
        if not self.dst:
            return np.zeros(0, dtype=np.int64)
        src = np.repeat(np.arange(n), np.diff(self.first))
        dst = np.array(self.dst, dtype=np.int64)
        graph = csr_matrix((np.ones(src.size, dtype=np.int8), dst, np.array(self.first)), shape=(n, n))
        _, self.component = connected_components(graph, directed=True, connection="strong")
        comp = self.component
        inside = comp[src] == comp[dst]
        # The union of the marks of each component's internal edges, over the
        # few distinct (component, mark kind) pairs.
        kinds = len(self.masks)
        pairs = np.unique(comp[src[inside]] * kinds + np.array(self.kind)[inside])
        covered: dict[int, int] = {}
        for c, k in zip(*np.divmod(pairs, kinds)):
            covered[int(c)] = covered.get(int(c), 0) | self.masks[k]
        return np.array(sorted(c for c, m in covered.items() if m == self.full), dtype=np.int64)

    def accepting_lasso(self) -> tuple[tuple[int, ...], int] | None:
        """Cells and loop index of a short accepting lasso (canonical form), or None if there is none."""
        accepting = self.accepting_components()
        if accepting.size == 0:
            return None
        members: dict[int, list[int]] = {int(c): [] for c in accepting}
        for u, c in enumerate(self.component.tolist()):
            if c in members:
                members[c].append(u)
        # Components in order of their distance from the start; in each, its
        # members nearest to the start are tried as the point where the lasso's
        # loop closes.  A heuristic: the shortest lasso may close elsewhere.
        entries = []
        for c, ms in members.items():
            ms.sort(key=self.dist.__getitem__)
            entries.append((self.dist[ms[0]], c, ms))
        entries.sort()
        best: tuple[tuple[int, ...], int] | None = None
        for d, c, ms in entries:
            if best is not None and d >= len(best[0]) - 1:
                break
            local = self._restricted(ms)
            for s in ms[:ENTRY_CANDIDATES]:
                if best is not None and self.dist[s] >= len(best[0]) - 1:
                    break
                prefix = self._path_from_start(s)
                nodes = prefix + _accepting_cycle(local, s, self.full)[1:]
                lasso = _canonical_lasso([self.cell[u] for u in nodes], len(prefix) - 1)
                if best is None or len(lasso[0]) < len(best[0]):
                    best = lasso
        return best

    def _restricted(self, members: list[int]) -> dict[int, list[tuple[int, int]]]:
        """The edges (successor, marks) of each member that stay among the members."""
        inside = set(members)
        return {u: [(v, m) for v, m in self.out(u) if v in inside] for u in members}

    def _path_from_start(self, s: int) -> list[int]:
        path = [s]
        while self.parent[path[-1]] >= 0:
            path.append(self.parent[path[-1]])
        return path[::-1]


# Cycle search inside one strongly connected component, given as ``local``:
# node -> [(successor, marks bitmask)], every successor a key.

def _accepting_cycle(local, s: int, full: int) -> list[int]:
    """Nodes s … s of a cycle carrying every mark of ``full`` (at least one move)."""
    if len(local) * (full + 1) <= EXACT_CYCLE_BUDGET:
        return _shortest_accepting_cycle(local, s, full)
    return _greedy_accepting_cycle(local, s, full)


def _shortest_accepting_cycle(local, s: int, full: int) -> list[int]:
    """A shortest such cycle: breadth-first search over (node, marks collected so
    far), from (s, none) to (s, all) in at least one move."""
    parent: dict[tuple[int, int], tuple[int, int] | None] = {(s, 0): None}
    order = [(s, 0)]
    for u, seen in order:  # the list grows while it is walked: a queue
        for v, m in local[u]:
            key = (v, seen | m)
            if v == s and key[1] == full:
                cycle = [s]
                at: tuple[int, int] | None = (u, seen)
                while at is not None:
                    cycle.append(at[0])
                    at = parent[at]
                return cycle[::-1]
            if key not in parent:
                parent[key] = (u, seen)
                order.append(key)
    raise AssertionError("no accepting cycle in an accepting component")


def _greedy_accepting_cycle(local, s: int, full: int) -> list[int]:
    """Such a cycle by a nearest-neighbour tour.

    Each leg goes to the nearest edge that covers a still-missing mark, except
    that an edge completing the cover is charged for the way back to s as well
    (with no marks at all: any one edge).
    """
    back = _distances_to(local, s)
    missing = full
    cycle = [s]
    while missing or len(cycle) == 1:
        cur = cycle[-1]
        order, via = _bfs_from(local, cur)
        best = None
        for u in order:
            du, seen = via[u][2], via[u][3]
            for v, m in local[u]:
                if m & missing or not missing:
                    done = not missing & ~(seen | m)
                    cost = du + 1 + (back[v] if done else 0)
                    if best is None or cost < best[0]:
                        best = (cost, u, v, m)
        _, u, v, m = best
        leg = [u]
        while leg[-1] != cur:
            leg.append(via[leg[-1]][0])
        missing &= ~(via[u][3] | m)
        cycle.extend(reversed(leg[:-1]))
        cycle.append(v)
    while cycle[-1] != s:  # back to s along a shortest path
        cycle.append(min((v for v, _ in local[cycle[-1]]), key=back.__getitem__))
    return cycle


def _bfs_from(local, s: int) -> tuple[list[int], dict[int, tuple[int, int, int, int]]]:
    """Breadth-first from s: the nodes in order and, per node, (predecessor,
    marks of that edge, distance, union of the marks on the tree path)."""
    via = {s: (-1, 0, 0, 0)}
    order = [s]
    for u in order:  # the list grows while it is walked: a queue
        _, _, du, seen = via[u]
        for v, m in local[u]:
            if v not in via:
                via[v] = (u, m, du + 1, seen | m)
                order.append(v)
    return order, via


def _distances_to(local, s: int) -> dict[int, int]:
    """Distances to s (breadth-first on reversed edges)."""
    preds: dict[int, list[int]] = {u: [] for u in local}
    for u, edges in local.items():
        for v, _ in edges:
            preds[v].append(u)
    dist = {s: 0}
    order = [s]
    for v in order:
        for u in preds[v]:
            if u not in dist:
                dist[u] = dist[v] + 1
                order.append(u)
    return dist


def _canonical_lasso(cells: list[int], loop: int) -> tuple[tuple[int, ...], int]:
    """The shortest lasso with the same infinite sequence as cells[0..K-1], cells[loop..K-1]^ω."""
    prefix, period = cells[:loop], cells[loop:-1]
    p = next(p for p in range(1, len(period) + 1)
             if len(period) % p == 0 and period == period[:p] * (len(period) // p))
    period = period[:p]
    while prefix and prefix[-1] == period[-1]:
        period = [prefix.pop()] + period[:-1]
    return tuple(prefix + period + period[:1]), len(prefix)
