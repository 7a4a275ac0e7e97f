"""A team ``unsat`` that sees the separation: the product of the robots' small pieces, too-close pairs removed.

The product of the robots' proof graphs (:func:`~ltlplan.planner.team_joint.graph_proof`)
ignores the separation d, so two robots that must pass each other in a
corridor narrower than d still have a run there.  This proof cuts each
robot's cells into small closed convex **pieces** (:func:`pieces_of`: every
cell cut by an axis grid of spacing ``h``, so a piece's diameter is at most
``h √dim``), labels each piece with its cell's letter, and joins two pieces
where their closed polytopes meet.  A team **state** is one piece
per robot; a state is removed when some pair of its pieces is *too close
everywhere* (:func:`too_close`: the largest distance between a point of one
and a point of the other, the largest over their vertex pairs, is below d).

**Sizes.**  Two points closer than ``d − 2δ`` always lie in a removed state
when the pieces' diameter is δ, so smaller pieces see more of the separation
at the price of a larger product: δ = d/2 first (an axis-aligned corridor of width ``w`` is
then closed to passing when ``√(w² + d²/8) < d``, ``w < 0.93 d``), then d/4
when that product still has a run (``w < 0.98 d``), each within the guards
below.  The grid is aligned across the robot's cells so that pieces of
neighbouring cells line up.

**Moves.**  One robot moves to a piece its piece meets, the others keep theirs;
and a set of two or more robots moves at once when each of them changes its
letter and every mixture of their old and new pieces is a state.

**Why every team plan is a run.**  Each robot's path is made of quadratic
Bézier pieces (a chord or an arc per step), so the instants at which it lies
in a given closed polytope form finitely many closed intervals per step.
Under :func:`~ltlplan.planner.emptiness.cells_hold_path_letters` the points
of step t before the robot's switch point carry the letter ``w_t`` and lie in
closed cells of that letter, those after it in cells of ``w_{t+1}``; the
pieces of those cells cover the two parts of the step, so each robot has a
finite time-ordered chain of pieces of its letter, each holding it on a closed
interval, consecutive ones meeting at the instant of the change.  Merge the
robots' chains on one time axis.  Between two consecutive change instants
every robot stays in its piece; at any instant of that stretch the robots'
positions lie in the state's pieces and are d apart, so no pair is too close
everywhere: the state is kept.  At a change instant τ each robot that changes
lies in both its old and its new closed piece, so every mixture of old and new
pieces holds the robots' positions at τ and is kept: the robots that keep
their letter change one at a time first (the team letter does not change),
then the ones that switch letters move together — one robot alone is a
one-robot move, several at once is exactly the set move above, whose
mixtures are kept.  So the run's letters are the refined word's (the letter
between the robots' switch points) with repetitions, and when all the
robots switching on a step switch at one point (the sample word, which the
verifier requires for formulas with ``X``), the run changes the team letter
once on that step.

**The graph asked.**  The states of one team letter connected by moves are
merged into one node (the letter's component), nodes joined where a move
joins their states; a run of the states is a run of the nodes with exactly
its word, and a step of a plan is a stay or one move of the nodes when its
team letter switches at most once.  So, as for the product of the proof
graphs: for a formula without ``X`` every plan's refined word is a run up to
stuttering, which such a formula cannot see; for a formula with ``X`` the
plan's sample word is a run.  When :func:`~ltlplan.discrete.product.graph_satisfiable`
finds no run, no team plan exists: ``unsat`` (:data:`UNSAT_SEPARATION`).

**Bounds.**  The distance test keeps the verifier's tolerance (a plan it
accepts may come ``eps`` closer than d) and the pieces' meeting tolerance; the
cut stops at :data:`MAX_PIECES` pieces per robot and the product at
:data:`MAX_STATES` states, and the run's deadline is honoured: beyond them
nothing is claimed (None), as with ``samples_only`` (the path between
samples is not part of the plan) or labels that do not hold path letters.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ltlplan.abstraction.adjacency import touching_pairs
from ltlplan.discrete.product import graph_satisfiable
from ltlplan.errors import SizeLimitReached, TimeLimitReached
from ltlplan.planner.emptiness import TOUCH_TOLERANCE, cells_hold_path_letters, letters_of
from ltlplan.spec.formula import Formula
from ltlplan.verify import geometry_tolerance
from ltlplan.world.convex import Polytope, split
from ltlplan.world.team import team_letter

#: A piece's largest diameter as fractions of the separation (the grid spacing is one over √dim), coarse first.
PIECE_FRACTIONS = (0.5, 0.25)
#: The most pieces one robot's cells are cut into; beyond it the proof is not tried.
MAX_PIECES = 600
#: The largest product of the robots' piece counts the proof builds (states before the removal).
MAX_STATES = 250_000
#: Piece pairs measured at once by :func:`too_close` (bounds its memory).
CHUNK = 20_000
#: Why the separation-aware proof gives ``unsat``.
UNSAT_SEPARATION = "no run of the team's cells keeps the robots d apart and satisfies the formula"


@dataclass(frozen=True, eq=False)
class Pieces:
    """One robot's cover of its free space: each piece (closed, convex) and letter, the meeting pairs, the start pieces."""

    polytopes: tuple[Polytope, ...]
    letters: tuple[frozenset[str], ...]
    edges: np.ndarray
    initial: tuple[int, ...]

    def __len__(self) -> int:
        return len(self.polytopes)

    @property
    def vertices(self) -> tuple[np.ndarray, ...]:
        """Each piece's vertices."""
        return tuple(np.asarray(P.V, float) for P in self.polytopes)


def cut_cell(P: Polytope, h: float, origin: np.ndarray, tol: float, limit: int) -> list[Polytope] | None:
    """``P`` cut by the grid planes ``x_k = origin_k + m h`` of every axis: closed pieces covering it (None over limit).

    Each piece is cut into slabs along one axis at a time, so every split makes a new piece.
    """
    pieces = [P]
    for k in range(P.V.shape[1]):
        axis = np.eye(P.V.shape[1])[k]
        out = []
        for Q in pieces:
            lo, hi = Q.V[:, k].min(), Q.V[:, k].max()
            rest = Q
            for m in range(int(math.floor((lo - origin[k]) / h)) + 1, int(math.ceil((hi - origin[k]) / h))):
                below, rest = split(rest, axis, origin[k] + m * h, tol)
                if below is not None:
                    out.append(below)
                if rest is None:
                    break
            if rest is not None:
                out.append(rest)
            if len(out) > limit:
                return None
        pieces = out
    return pieces


def pieces_of(graph, letters, initial, x0, size: float, tol: float, limit: int = MAX_PIECES, *,
              cache: dict | None = None) -> Pieces | None:
    """A robot's :class:`Pieces`: its cells (letters ``letters``) cut into pieces of diameter ≤ ``size``.

    The start pieces are those containing ``x0`` (within ``tol``) with the letter of the start cells ``initial``.
    None when the cut would make more than ``limit`` pieces.  ``cache`` keeps the cut of cells met before (robots
    of one world often share their cells).
    """
    key = (size, limit, tuple(letters), tuple((c.A.tobytes(), c.b.tobytes()) for c in graph.cells))
    cut = cache.get(key) if cache is not None else None
    if cut is None:
        cut = _cover(graph, letters, size, tol, limit)
        if cache is not None:
            cache[key] = cut
    if cut is False:
        return None
    polys, labels, edges = cut
    start_letters = {letters[c] for c in initial}
    starts = tuple(k for k, (P, w) in enumerate(zip(polys, labels))
                   if w in start_letters and np.all(P.A @ x0 <= P.b + tol))
    return Pieces(tuple(polys), tuple(labels), edges, starts)


def _cover(graph, letters, size: float, tol: float, limit: int):
    """``(pieces, their letters, meeting pairs)`` of :func:`pieces_of`, or False over ``limit`` pieces."""
    dim = graph.cells[0].vertices.shape[1]
    h = size / math.sqrt(dim)
    origin = np.min([c.vertices.min(axis=0) for c in graph.cells], axis=0)
    polys, labels = [], []
    for c, cell in enumerate(graph.cells):
        cut = cut_cell(Polytope(cell.A, cell.b, cell.vertices), h, origin, tol, limit - len(polys))
        if cut is None:
            return False
        polys.extend(cut)
        labels.extend([letters[c]] * len(cut))
    return polys, labels, np.array(touching_pairs(polys, tol), dtype=np.int64).reshape(-1, 2)


def max_distances(U: tuple[np.ndarray, ...], V: tuple[np.ndarray, ...]) -> np.ndarray:
    """``D[i, j]``: the largest distance between a point of polytope ``conv(U[i])`` and one of ``conv(V[j])``.

    The distance is convex in the pair of points, so its maximum over the product of two polytopes is at a pair
    of vertices.
    """
    A, B = _padded(U), _padded(V)
    diff = A[:, None, :, None, :] - B[None, :, None, :, :]
    return np.sqrt(np.einsum("ijabk,ijabk->ijab", diff, diff).max(axis=(2, 3)))


def _padded(Ws: tuple[np.ndarray, ...]) -> np.ndarray:
    """The vertex arrays stacked, each padded with copies of its first vertex to the longest's length."""
    n = max(len(W) for W in Ws)
    return np.stack([np.vstack([W, np.repeat(W[:1], n - len(W), axis=0)]) for W in Ws])


def too_close(U: tuple[np.ndarray, ...], V: tuple[np.ndarray, ...], d: float, slack: float) -> np.ndarray:
    """``C[i, j]``: no point of piece ``U[i]`` and point of piece ``V[j]`` are d apart, with ``slack`` to spare.

    ``slack`` covers the verifier's tolerance and points up to the meeting tolerance outside a piece.  Only the
    pairs whose first vertices are closer than d can be too close; the others are not measured.
    """
    A, B = _padded(U), _padded(V)
    out = np.zeros((len(U), len(V)), dtype=bool)
    I, J = np.nonzero(np.linalg.norm(A[:, None, 0, :] - B[None, :, 0, :], axis=-1) + slack < d)
    for lo in range(0, len(I), CHUNK):
        i, j = I[lo:lo + CHUNK], J[lo:lo + CHUNK]
        diff = A[i][:, :, None, :] - B[j][:, None, :, :]
        out[i, j] = np.sqrt(np.einsum("pabk,pabk->pab", diff, diff).max(axis=(1, 2))) + slack < d
    return out


def _moves(sizes, edges_by_robot, subset, kept):
    """The moves of the robots in ``subset`` along their ``edges_by_robot`` (both ways), every mixture kept.

    Returns ``(src, dst)`` flat state indices.
    """
    n = len(sizes)
    others = [k for k in range(n) if k not in subset]
    axes = list(subset) + others
    shape = [2 * len(edges_by_robot[k]) for k in subset] + [sizes[k] for k in others]
    corners = []
    for choice in itertools.product((0, 1), repeat=len(subset)):
        idx = [None] * n
        for pos, k in enumerate(subset):
            both = np.concatenate([edges_by_robot[k], edges_by_robot[k][:, ::-1]])
            idx[k] = both[:, choice[pos]]
        for k in others:
            idx[k] = np.arange(sizes[k])
        grids = np.meshgrid(*[idx[k] for k in axes], indexing="ij") if shape else []
        ordered = [None] * n
        for pos, k in enumerate(axes):
            ordered[k] = grids[pos].ravel()
        corners.append(np.ravel_multi_index(ordered, sizes))
    ok = np.logical_and.reduce([kept[c] for c in corners])
    return corners[0][ok], corners[-1][ok]


def separation_proof(world, robots, formula: Formula, *, samples_only: bool, deadline: float) -> bool | None:
    """True when no run of the robots' pieces keeps them d apart and satisfies ``formula`` (module docstring).

    ``robots`` are the joint search's :class:`~ltlplan.planner.team_joint.RobotSetup`.  The pieces are tried
    coarse first (:data:`PIECE_FRACTIONS` of d): finer pieces remove more states, at a larger product.  False:
    the finest product built has a run; None: no claim (no separation, ``samples_only``, a fixed start letter
    or irregular labels, a guard exceeded at the coarsest size, the deadline).
    """
    d = float(world.separation)
    if d <= 0 or samples_only:
        return None
    for r in robots.values():
        fixed = {0: r.start_letter} if r.start_letter is not None else {}
        if not cells_hold_path_letters(r.view, r.graph, r.regions, fixed):
            return None
    found = None
    for fraction in PIECE_FRACTIONS:
        result = _proof_at(world, robots, formula, fraction * d, deadline)
        if result is None:  # a guard or the deadline: finer pieces would not fit either
            break
        found = result
        if found:
            break
    return found


def _proof_at(world, robots, formula: Formula, size: float, deadline: float) -> bool | None:
    """:func:`separation_proof` with pieces of diameter at most ``size``."""
    tol = TOUCH_TOLERANCE * float(world.scale)
    if 3 ** len(robots) > MAX_STATES:  # the set moves enumerate 3^N choices (each robot: stays, old or new piece)
        return None
    pieces, cache = {}, {}
    for n, r in robots.items():
        x0 = np.asarray(r.robot.x0, float)[list(r.robot.position)]
        limit = min(MAX_PIECES, MAX_STATES // math.prod(len(p) for p in pieces.values()))  # the product's guard too
        pieces[n] = pieces_of(r.graph, letters_of(r.graph.labels, r.regions), r.initial, x0, size, tol, limit,
                              cache=cache)
        if pieces[n] is None or not pieces[n].initial or time.perf_counter() > deadline:
            return None
    states = product(world, pieces, deadline=deadline)
    if states is None or time.perf_counter() > deadline:
        return None
    adjacency, labels, initial = _components(states, [p.initial for p in pieces.values()])
    if not initial:
        return True  # no start keeps the robots apart: no plan at all
    try:
        return graph_satisfiable(adjacency, labels, initial, formula, deadline=deadline) is None
    except (SizeLimitReached, TimeLimitReached):
        return None


@dataclass(frozen=True, eq=False)
class Product:
    """The team's states (one piece per robot, flat index ``np.ravel_multi_index(pieces, sizes)``) and moves.

    ``kept[s]``: no pair of state s's pieces is too close everywhere; ``label[s]`` indexes ``team`` (the team
    letters); ``src[e] -> dst[e]`` are the moves between kept states, both ways.
    """

    sizes: tuple[int, ...]
    kept: np.ndarray
    label: np.ndarray
    team: tuple[frozenset[str], ...]
    src: np.ndarray
    dst: np.ndarray


def product(world, pieces: dict[str, Pieces], *, deadline: float | None = None) -> Product | None:
    """The :class:`Product` of the robots' pieces (module docstring: the removal and the moves).

    None once ``deadline`` (a ``time.perf_counter()`` instant) has passed: a large team's moves are one array per
    set of robots that switch together, 2^N of them.
    """
    names = list(pieces)
    d = float(world.separation)
    slack = 2 * TOUCH_TOLERANCE * float(world.scale) + geometry_tolerance(world)
    sizes = tuple(len(pieces[n]) for n in names)
    kept = np.ones(sizes, dtype=bool)
    for a, b in itertools.combinations(range(len(names)), 2):
        close = too_close(pieces[names[a]].vertices, pieces[names[b]].vertices, d, slack)
        shape = [1] * len(names)
        shape[a], shape[b] = sizes[a], sizes[b]
        kept &= ~close.reshape(shape)
    kept = kept.ravel()
    label, team = _team_labels(world, names, pieces)
    moves = [_moves(sizes, [pieces[n].edges for n in names], (k,), kept) for k in range(len(names))]
    switching = [_switching_edges(pieces[n]) for n in names]
    for together in range(2, len(names) + 1):
        for subset in itertools.combinations(range(len(names)), together):
            if deadline is not None and time.perf_counter() > deadline:
                return None
            moves.append(_moves(sizes, switching, subset, kept))
    return Product(sizes, kept, label, tuple(team), np.concatenate([m[0] for m in moves]),
                   np.concatenate([m[1] for m in moves]))


def _switching_edges(p: Pieces) -> np.ndarray:
    """The meeting pairs of ``p`` whose pieces carry different letters (a letter switch of the robot)."""
    keep = [k for k, (i, j) in enumerate(p.edges) if p.letters[i] != p.letters[j]]
    return p.edges[keep].reshape(-1, 2)


def _team_labels(world, names, pieces) -> tuple[np.ndarray, list[frozenset[str]]]:
    """Each flat state's team letter as an id into the returned letters (one team letter per combination)."""
    ids, distinct = [], []
    for n in names:
        letters = sorted(set(pieces[n].letters), key=sorted)
        distinct.append(letters)
        ids.append(np.array([letters.index(w) for w in pieces[n].letters]))
    team, code = [], np.zeros([len(x) for x in distinct], dtype=np.int64)
    for c in itertools.product(*(range(len(x)) for x in distinct)):
        w = team_letter(world, {n: distinct[k][c[k]] for k, n in enumerate(names)})
        code[c] = team.index(w) if w in team else len(team)
        if code[c] == len(team):
            team.append(w)
    return code[np.ix_(*ids)].ravel(), team


def _components(states: Product, starts) -> tuple[list[tuple[int, ...]], list[frozenset[str]], list[int]]:
    """``(adjacency, labels, initial)`` of the kept states merged along same-letter moves, joined by the others."""
    kept, label, src, dst = states.kept, states.label, states.src, states.dst
    nodes = np.flatnonzero(kept)
    index = np.full(len(kept), -1, dtype=np.int64)
    index[nodes] = np.arange(len(nodes))
    a, b = index[src], index[dst]
    same = label[src] == label[dst]
    m = len(nodes)
    graph = coo_matrix((np.ones(int(same.sum())), (a[same], b[same])), shape=(m, m))
    count, comp = connected_components(graph, directed=False)
    first = np.zeros(count, dtype=np.int64)
    first[comp[::-1]] = nodes[::-1]  # some state of each component (all carry its letter)
    u, v = comp[a[~same]], comp[b[~same]]
    joined = np.unique(np.minimum(u, v) * count + np.maximum(u, v))
    adjacency = [[] for _ in range(count)]
    for u, v in zip((joined // count).tolist(), (joined % count).tolist()):
        adjacency[u].append(v)
        adjacency[v].append(u)
    start_states = np.ravel_multi_index(np.array(list(itertools.product(*starts))).T, states.sizes)
    initial = sorted({int(comp[index[s]]) for s in start_states if kept[s]})
    return [tuple(sorted(x)) for x in adjacency], [states.team[label[s]] for s in first], initial


__all__ = ["separation_proof", "pieces_of", "product", "too_close", "max_distances", "Pieces", "Product", "UNSAT_SEPARATION",
           "MAX_PIECES", "MAX_STATES", "PIECE_FRACTIONS"]
