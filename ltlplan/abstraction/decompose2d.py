"""2D free space → coarse convex cells: arrangement faces, triangulation, Hertel–Mehlhorn.

1. **Faces.**  The boundaries of the workspace, the obstacles and the regions
   are snapped to a fine grid (a power of two near 1e-12 of the workspace
   diagonal, so features closer than that coincide exactly), noded together
   once (GEOS, snap-rounding on that grid) and polygonized into the faces of
   their arrangement.  A face's interior meets no boundary, so one interior point
   decides whether the whole face is free and which regions contain it.  Free
   faces are label-pure by construction; free faces with different label sets
   share boundary, equal ones touch at points only.  Because every face comes
   from the same noding, faces share boundary vertices bit for bit.
2. **Triangles.**  Each free face (a polygon with holes) is triangulated by
   GEOS's constrained Delaunay triangulation, which adds no points.
3. **Hertel–Mehlhorn.**  Inside a face, a diagonal (an edge between two
   triangles of the face) is removed when the two pieces it separates have a
   convex union — the angles at both ends stay at most π.  Removal only makes
   angles larger, so a single pass leaves every remaining diagonal essential,
   and the result has at most 4 times the minimum number of convex pieces
   (Hertel & Mehlhorn 1983).  Edges on face boundaries are never removed: they
   separate different label sets.  The result depends on the order in which
   diagonals are tried; the pass is run longest-first, shortest-first and in
   triangulation order, and each face keeps the run with the fewest pieces.
Adjacency is computed from the cells' geometry (:mod:`ltlplan.abstraction.adjacency`),
not from the triangulation: snap rounding can leave slivers one grid step wide
between faces, and the cells on both sides are still neighbours.

Tolerances, multiples of the snapping grid g (about 1e-12 of the workspace
diagonal): a corner counts as straight when its vertex lies within 4g of the
chord of its neighbours — the rounding noise of snapped intersection points —
and it turns by less than 1e-9 rad (so that a chain of tiny edges cannot turn
a real corner), so straight seams do not cost cells while a cell's polygon
differs from its triangles by no more than that; a corner is convex when it
turns left or is straight; faces and cells narrower than 16g
(2·area/perimeter) are rounding debris and are dropped.  Everything wider is
kept exactly, however thin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import STRtree

#: Input coordinates are snapped to a grid of about this fraction of the workspace diagonal.
SNAP = 1e-12

#: A corner is straight only if it also turns by less than this (radians).
ANGLE_TOL = 1e-9


@dataclass(frozen=True)
class Face:
    """A label-pure face of the free space."""

    polygon: shapely.Polygon
    labels: frozenset[str]


@dataclass(frozen=True)
class Decomposition:
    """Convex pieces as counter-clockwise vertex-id lists into ``points``, with their labels.

    ``pieces[k]`` may contain straight vertices (where neighbours have corners).
    """

    points: np.ndarray
    pieces: tuple[tuple[int, ...], ...]
    labels: tuple[frozenset[str], ...]
    triangles: int
    straight_tol: float


def snap_grid(scale: float) -> float:
    """The snapping grid: the power of two nearest below 1e-12 x scale.

    A power of two keeps coordinates that are dyadic numbers of moderate size
    (integers, halves, ...) exactly where they are.
    """
    return 2.0 ** math.floor(math.log2(SNAP * scale)) if scale > 0 else SNAP


def straight_tolerance(scale: float) -> float:
    """How far a vertex may lie from its neighbours' chord and still count as straight (4 grid steps)."""
    return 4.0 * snap_grid(scale)


def debris_width(scale: float) -> float:
    """Faces and cells narrower than this (16 grid steps) are rounding debris."""
    return 16.0 * snap_grid(scale)


def free_faces(world) -> list[Face]:
    """The label-pure faces of the free space of a 2D world (see the module docstring)."""
    grid = snap_grid(world.scale)
    snap = lambda g: shapely.set_precision(g, grid)  # noqa: E731
    ws = snap(world.workspace.geometry)
    obstacles = [snap(o.shape.geometry) for o in world.obstacles]
    names = list(world.regions)
    regions = [snap(world.regions[n].geometry) for n in names]
    lines = shapely.union_all([g.boundary for g in [ws] + obstacles + regions], grid_size=grid)
    faces = np.asarray(shapely.get_parts(shapely.polygonize(shapely.get_parts(lines))), dtype=object)
    if len(faces) == 0:
        return []
    faces = faces[shapely.area(faces) > 0.5 * debris_width(world.scale) * shapely.length(faces)]
    probes = shapely.point_on_surface(faces)
    inside_ws = shapely.within(probes, ws)
    blocked = np.zeros(len(faces), dtype=bool)
    if obstacles:
        hits = STRtree(obstacles).query(probes, predicate="within")
        blocked[hits[0]] = True
    free = inside_ws & ~blocked
    member = np.zeros((len(faces), len(names)), dtype=bool)
    if names:
        hits = STRtree(regions).query(probes, predicate="within")
        member[hits[0], hits[1]] = True
    return [
        Face(faces[k], frozenset(n for n, inside in zip(names, member[k]) if inside))
        for k in np.flatnonzero(free)
    ]


def triangulate(faces: list[Face]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(points, triangles, face_of)``: counter-clockwise triangles (T x 3 point ids) of the faces."""
    if not faces:
        return np.zeros((0, 2)), np.zeros((0, 3), dtype=int), np.zeros(0, dtype=int)
    collections = shapely.constrained_delaunay_triangles(np.array([f.polygon for f in faces], dtype=object))
    tris, face_of = shapely.get_parts(collections, return_index=True)
    coords = shapely.get_coordinates(shapely.get_exterior_ring(tris)).reshape(len(tris), 4, 2)[:, :3]
    points, ids = np.unique(coords.reshape(-1, 2), axis=0, return_inverse=True)
    ids = ids.reshape(-1, 3)
    a, b, c = points[ids[:, 0]], points[ids[:, 1]], points[ids[:, 2]]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    cw = cross < 0
    ids[cw] = ids[cw][:, ::-1]
    keep = cross != 0  # GEOS does not emit flat triangles; guard anyway
    return points, ids[keep], face_of[keep]


def _turn(points, a: int, b: int, c: int) -> tuple[float, float, float, float]:
    """For the corner a→b→c: cross and dot of its edge vectors, the sine of the turn, b's distance to chord ac.

    ``points`` is a sequence of ``(x, y)``: a list of Python floats (``ndarray.tolist()``) is read far
    faster than an array's rows, with the same values.
    """
    (ax, ay), (bx, by), (cx, cy) = points[a], points[b], points[c]
    ux, uy, vx, vy = bx - ax, by - ay, cx - bx, cy - by
    cross, dot = ux * vy - uy * vx, ux * vx + uy * vy
    chord = math.hypot(cx - ax, cy - ay)
    sine = cross / (math.hypot(ux, uy) * math.hypot(vx, vy))
    return cross, dot, sine, (abs(cross) / chord if chord > 0 else math.inf)


def _straight(points, a: int, b: int, c: int, tol: float) -> bool:
    """Whether a→b→c goes straight on: b within tol of the chord ac and the turn below ANGLE_TOL.

    Both are needed: the distance alone would let a chain of tiny edges turn a
    corner of any angle, the angle alone would let long edges bend far.
    """
    cross, dot, sine, dist = _turn(points, a, b, c)
    return dot > 0 and dist <= tol and abs(sine) <= ANGLE_TOL


def _convex(points, a: int, b: int, c: int, tol: float) -> bool:
    """Whether the corner a→b→c of a counter-clockwise piece is convex (a left turn) or straight."""
    return _turn(points, a, b, c)[0] >= 0 or _straight(points, a, b, c, tol)


#: The diagonal orders Hertel–Mehlhorn is run with; ``"best"`` keeps, per face, the fewest pieces.
ORDERS = ("longest", "shortest", "given")


def _edge_owner(triangles: np.ndarray) -> dict[tuple[int, int], int]:
    """Directed edge (u, v) → the triangle that has it (counter-clockwise)."""
    owner: dict[tuple[int, int], int] = {}
    for t, (a, b, c) in enumerate(triangles.tolist()):
        owner[(a, b)] = owner[(b, c)] = owner[(c, a)] = t
    return owner


def hertel_mehlhorn(
    points: np.ndarray, triangles: np.ndarray, face_of: np.ndarray, *, tol: float, order: str = "longest"
) -> np.ndarray:
    """Merge the triangles of each face into convex pieces; returns each triangle's piece (a root triangle id).

    ``order`` is the order in which diagonals are tried: ``"longest"`` first,
    ``"shortest"`` first, or ``"given"`` (triangulation order).
    """
    T = len(triangles)
    owner = _edge_owner(triangles)
    diagonals = [(u, v) for (u, v), t in owner.items() if u < v and (v, u) in owner and face_of[owner[(v, u)]] == face_of[t]]
    if diagonals and order != "given":
        d = np.array(diagonals)
        length = np.hypot(*(points[d[:, 0]] - points[d[:, 1]]).T)
        diagonals = [diagonals[k] for k in np.argsort(-length if order == "longest" else length, kind="stable")]

    parent = list(range(T))

    def find(t: int) -> int:
        while parent[t] != t:
            parent[t] = parent[parent[t]]
            t = parent[t]
        return t

    piece: dict[int, list[int]] = {t: list(tri) for t, tri in enumerate(triangles.tolist())}
    xy = points.tolist()  # the corner tests read Python floats (see _turn)
    for u, v in diagonals:
        P, Q = find(owner[(u, v)]), find(owner[(v, u)])
        if P == Q:  # cannot happen for convex pieces (they share at most one edge); be safe
            continue
        p, q = piece[P], piece[Q]
        i = p.index(u)  # p: ... u, v ...
        j = q.index(v)  # q: ... v, u ...
        if not _convex(xy, p[i - 1], u, q[(j + 2) % len(q)], tol):
            continue
        if not _convex(xy, q[j - 1], v, p[(i + 2) % len(p)], tol):
            continue
        # p rotated to run from v to u, then q's vertices strictly after u up to strictly before v.
        q_rot = q[j + 1 :] + q[: j + 1]  # starts at u, ends at v
        piece[P] = p[i + 1 :] + p[: i + 1] + q_rot[1:-1]
        parent[Q] = P
        del piece[Q]
    return np.array([find(t) for t in range(T)], dtype=int)


def _boundary(triangles: np.ndarray, members: np.ndarray, owner: dict) -> list[int]:
    """The counter-clockwise boundary of a convex union of triangles (the edges without a partner inside)."""
    inside = set(members.tolist())
    nxt = {}
    for t in members.tolist():
        a, b, c = triangles[t].tolist()
        for u, v in ((a, b), (b, c), (c, a)):
            if owner.get((v, u)) not in inside:
                nxt[u] = v
    start = next(iter(nxt))
    ring, u = [start], nxt[start]
    while u != start:
        ring.append(u)
        u = nxt[u]
    return ring


def decompose(world, *, order: str = "best") -> Decomposition:
    """Coarse convex cells of a 2D world's free space (see the module docstring).

    ``order="best"`` runs Hertel–Mehlhorn with each diagonal order of
    :data:`ORDERS` and keeps, face by face, the order with the fewest pieces.
    """
    faces = free_faces(world)
    points, triangles, face_of = triangulate(faces)
    straight = straight_tolerance(world.scale)
    orders = ORDERS if order == "best" else (order,)
    runs = [hertel_mehlhorn(points, triangles, face_of, tol=straight, order=o) for o in orders]
    roots = runs[0]
    if len(runs) > 1 and len(triangles):
        # pieces per face for each run; keep the run with the fewest, face by face
        counts = np.array([np.bincount(face_of[np.unique(r, return_index=True)[1]], minlength=len(faces)) for r in runs])
        best = np.argmin(counts, axis=0)
        stacked = np.array(runs)
        roots = stacked[best[face_of], np.arange(len(triangles))]
    owner = _edge_owner(triangles)
    ids = sorted(set(roots.tolist()))
    index = {r: k for k, r in enumerate(ids)}
    piece_of = np.array([index[r] for r in roots.tolist()], dtype=int)
    members = _group(piece_of, len(ids))
    pieces = tuple(tuple(_boundary(triangles, m, owner)) for m in members)
    labels = tuple(faces[face_of[m[0]]].labels for m in members)
    return Decomposition(points, pieces, labels, len(triangles), straight)


def _group(keys: np.ndarray, n: int) -> list[np.ndarray]:
    """Indices grouped by key 0..n-1, each group in increasing order."""
    order = np.argsort(keys, kind="stable")
    bounds = np.searchsorted(keys[order], np.arange(n + 1))
    return [order[bounds[k] : bounds[k + 1]] for k in range(n)]


def corners(points: np.ndarray, piece: tuple[int, ...], tol: float) -> np.ndarray:
    """The piece's vertices without straight ones (within tol of their neighbours' chord), counter-clockwise.

    Straight vertices are dropped one at a time, re-testing the neighbours
    against the new chord.
    """
    piece = list(piece)
    xy = points[piece].tolist()  # the piece's own points, read as Python floats (see _turn)
    ring = list(range(len(piece)))
    k = 0
    stable = 0
    while len(ring) > 3 and stable < len(ring):
        n = len(ring)
        if _straight(xy, ring[(k - 1) % n], ring[k % n], ring[(k + 1) % n], tol):
            del ring[k % n]
            stable = 0
        else:
            k += 1
            stable += 1
    return points[[piece[i] for i in ring]]
