"""The batched geometry of the verifier and of the 3D abstraction against the plain checks they replace.

* The verifier's candidates (one box-and-row index over every sample and path
  piece at once), its labels (asked only where a region's bounds allow) and
  its on-boundary distances (one shapely call per region) must give
  :func:`~ltlplan.verify.robot.check_robot` the very same result as visiting
  every piece, asking ``World.labels_at`` at every sample and measuring every
  distance one by one — on random plans whose first arc passes a polygon's
  corner (an obstacle's or a region's) by a few tolerances, inside or out.
* The contact rows (:mod:`ltlplan.continuous.contact`) found from a k-d tree
  and each cell's axis rows must mark the rows the one-pass-per-vertex
  reference marks, on random 3D box worlds, a polytope world and the 2D worlds.
* The 3D cut and its box pairs, ``dedupe_points`` and the transition rows'
  dedupe must equal their loops.
* The merge's hopeless pairs and the facet pairs the adjacency does not clip
  are filters only: with every pair kept the merge (cells, edges, facets,
  areas) and the transition rows come out the same, and a filtered pair's
  union or facet intersection is indeed None.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, reject, settings
from hypothesis import strategies as st

from benchmarks.scenarios import boxes_3d
from ltlplan.abstraction import abstract, adjacency, decompose3d
from ltlplan.abstraction.graph import RELATIVE_TOLERANCE
from ltlplan.continuous import candidate as cand
from ltlplan.continuous import contact, transitions
from ltlplan.continuous import formulations as F
from ltlplan.continuous.sparse import dynamics_triplets
from ltlplan.continuous import problem as P
from ltlplan.errors import WorldError
from ltlplan.verify import geometry as geo
from ltlplan.verify import robot as vrobot
from ltlplan.verify.pathcheck import world_pieces
from ltlplan.verify.question import geometry_tolerance
from ltlplan.world import World, load_world
from ltlplan.world.convex import dedupe_points, subtract
from tests.support.verify_helpers import plan, simulate, world

pytestmark = pytest.mark.filterwarnings("ignore::ltlplan.errors.LtlplanWarning")

WORLDS = Path(__file__).resolve().parents[1] / "specs" / "worlds"

# ---------------------------------------------------------------------------- the verifier


def _shape(draw):
    x, y = draw(st.integers(1, 30)) / 4, draw(st.integers(1, 30)) / 4
    dx, dy = draw(st.integers(1, 8)) / 4, draw(st.integers(1, 8)) / 4
    if draw(st.booleans()):
        return {"box": [[x, x + dx], [y, y + dy]]}
    return {"polygon": [[x, y], [x + dx, y], [x, y + dy]]}


def _corners(spec: dict) -> list[tuple[float, float]]:
    if "box" in spec:
        (x0, x1), (y0, y1) = spec["box"]
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return [tuple(p) for p in spec["polygon"]]


@st.composite
def corner_plans(draw):
    """A world of boxes and triangles and a plan whose first piece passes a shape's corner within a few eps."""
    obstacles = [{"name": f"o{i}", **_shape(draw)} for i in range(draw(st.integers(0, 4)))]
    regions = {f"r{i}": _shape(draw) for i in range(draw(st.integers(1, 3)))}
    shapes = [o for o in obstacles] + list(regions.values())
    corner = np.array(draw(st.sampled_from([c for s in shapes for c in _corners(s)])), float)
    arc = draw(st.booleans())
    v = np.array([draw(st.floats(-1, 1)), draw(st.floats(-1, 1))])
    u = np.array([draw(st.floats(-0.5, 0.5)), draw(st.floats(-0.5, 0.5))])
    off = np.array([draw(st.floats(-4, 4)), draw(st.floats(-4, 4))]) * 1e-9 * 10.0  # a few eps of a 10 m world
    if arc:  # γ(1/2) = p + v/2 + u/8 with dt = 1: the arc's midpoint is at the corner, give or take off
        p = corner - v / 2 - u / 8 + off
        robot = {"model": "double_integrator", "dt": 1.0, "x0": [*p, *v], "u_max": 1.0}
    else:  # the chord's midpoint
        p = corner - u / 2 + off
        robot = {"model": "single_integrator", "dt": 1.0, "x0": list(p), "u_max": 1.0}
    fp = draw(st.sampled_from([{}, {}, {"radius": 0.1}]))
    try:
        w = world({"box": [[-2, 12], [-2, 12]]}, {**robot, **fp}, obstacles=obstacles, regions=regions)
    except WorldError:
        reject()
    steps = draw(st.integers(1, 6))
    inputs = [u] + [np.array([draw(st.floats(-1, 1)), draw(st.floats(-1, 1))]) for _ in range(steps - 1)]
    X = simulate(w, inputs)
    eps = geometry_tolerance(w)
    labels = [w.labels_at(x[list(w.robot.position)], tol=eps) for x in X]
    return w, plan(w, X, inputs, labels), frozenset(regions)


def _plain(monkeypatch):
    """check_robot's reference: every piece visited, labels and distances one point at a time."""
    monkeypatch.setattr(vrobot, "world_pieces", lambda w: world_pieces(w, indexed=False))
    monkeypatch.setattr(vrobot, "recompute_labels",
                        lambda w, P: tuple(w.labels_at(p, tol=geometry_tolerance(w)) for p in P))
    monkeypatch.setattr(geo, "boundary_distances",
                        lambda shape, P: np.array([geo.boundary_distance(shape, p) for p in P], dtype=float))


@settings(max_examples=120, deadline=None)
@given(case=corner_plans())
def test_the_batched_checks_agree_with_the_plain_ones_near_corners(case):
    w, p, ap = case
    fast = vrobot.check_robot(p, w, ap)
    with pytest.MonkeyPatch.context() as mp:
        _plain(mp)
        slow = vrobot.check_robot(p, w, ap)
    assert (fast.violation, fast.labels, fast.word, fast.events) == (slow.violation, slow.labels, slow.word, slow.events)


def test_a_near_miss_of_a_corner_is_told_from_a_touch():
    """A chord passing a triangle's corner 0.5 eps away is rejected, one passing 5 eps away is accepted: both ways."""
    tri = {"name": "t", "polygon": [[4, 4], [6, 4], [4, 6]]}

    def make(x0):
        return world({"box": [[0, 10], [0, 10]]}, {"model": "single_integrator", "dt": 1.0, "x0": list(x0), "u_max": 2.0},
                     obstacles=[tri], regions={"r": {"box": [[7, 8], [7, 8]]}})

    w = make([8.0, 3.0])
    eps = geometry_tolerance(w)
    for gap, ok in ((0.5, False), (5.0, True)):
        # to (6 + gap·eps, 3), then up along x = 6 + gap·eps: past the corner (6, 4) that far
        inputs = [[-2.0 + gap * eps, 0.0], [0.0, 2.0]]
        p = plan(w, simulate(w, inputs), inputs, [frozenset()] * 3)
        fast = vrobot.check_robot(p, w, frozenset({"r"}))
        with pytest.MonkeyPatch.context() as mp:
            _plain(mp)
            slow = vrobot.check_robot(p, w, frozenset({"r"}))
        assert fast.violation == slow.violation
        assert (fast.violation is None) == ok, fast.violation


# ---------------------------------------------------------------------------- the contact rows


def reference_contact_rows(cells, real, atoms=None, *, tol):
    """The contact rows by one pass over every row per distinct vertex (the plain form of the same rule)."""
    cells = tuple(cells)
    out = [np.array(r, dtype=bool) for r in real]
    dim = cells[0].dim
    keep = None if atoms is None else frozenset(atoms)
    labels = [c.labels if keep is None else c.labels & keep for c in cells]
    A = np.vstack([c.A for c in cells])
    b = np.concatenate([c.b for c in cells])
    starts = np.concatenate([[0], np.cumsum([len(c.b) for c in cells])])
    vertices = np.vstack([c.vertices for c in cells])
    _, first = np.unique(np.round(vertices / max(tol, 1e-12)).astype(np.int64), axis=0, return_index=True)
    probes = contact._sphere(contact.PROBES_3D) if dim == 3 else None
    for q in vertices[np.sort(first)]:
        slack = A @ q - b
        holders = [i for i in range(len(cells)) if not np.any(slack[starts[i]:starts[i + 1]] > tol)]
        active = [np.flatnonzero(np.abs(slack[starts[i]:starts[i + 1]]) <= tol) for i in holders]
        if len({labels[i] for i in holders}) == 1:
            dirs = probes if dim == 3 else contact._directions_2d(np.vstack([cells[i].A[k] for i, k in zip(holders, active)]))
            covered = np.zeros(len(dirs), dtype=bool)
            for i, k in zip(holders, active):
                covered |= np.all(dirs @ cells[i].A[k].T <= 1e-12, axis=1) if len(k) else True
            if covered.all():
                continue
        for i, k in zip(holders, active):
            if len(k) and not out[i][k].any():
                out[i][k] = True
    return tuple(out)


def _contact_both(world):
    graph = abstract(world)
    scale = max(1.0, P.default_margin(graph.cells) / P.RELATIVE_MARGIN)
    tol = P.ROW_MATCH_TOLERANCE * scale
    base = [np.zeros(len(c.b), bool) for c in graph.cells]  # every row starts not real: every contact shows
    return contact.contact_rows(graph.cells, base, None, tol=tol), reference_contact_rows(graph.cells, base, None, tol=tol)


POLYTOPES = {
    "workspace": {"box": [[0, 10], [0, 10], [0, 10]]},
    "obstacles": [{"name": "tet", "vertices": [[2, 2, 2], [5, 2, 2], [2, 5, 2], [2, 2, 6]]},
                  {"name": "box", "box": [[6, 8], [6, 8], [1, 9]]}],
    "regions": {"goal": {"vertices": [[7, 1, 1], [9, 1, 1], [8, 3, 1], [8, 2, 4]]}},
    "robot": {"model": "single_integrator", "dt": 0.5, "x0": [0.5, 0.5, 0.5], "u_max": 1.0},
}


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_contact_rows_agree_with_the_plain_pass_on_random_box_worlds(seed):
    new, old = _contact_both(World.from_dict(boxes_3d(12, seed=seed, dt=0.5)))
    assert all(np.array_equal(x, y) for x, y in zip(new, old))


def test_contact_rows_agree_with_the_plain_pass_on_polytopes_and_2d_worlds():
    worlds = [World.from_dict(POLYTOPES)] + [w for w in map(load_world, sorted(WORLDS.glob("*.json")))
                                              if w.workspace.dim == 2][:4]
    for w in worlds:
        new, old = _contact_both(w)
        assert sum(int(x.sum()) for x in old) > 0  # the comparison sees contact rows
        assert all(np.array_equal(x, y) for x, y in zip(new, old))


# ---------------------------------------------------------------------------- the 3D cut, pairs and dedupes


def reference_cut(world, tol):
    """The cut with every cell's bounds recomputed for every shape (the plain form of decompose3d.cut)."""
    cells = [(decompose3d._poly(world.workspace), frozenset())]
    shapes = [(decompose3d._poly(o.shape), None) for o in world.obstacles if not o.shape.empty]
    shapes += [(decompose3d._poly(s), name) for name, s in world.regions.items() if not s.empty]
    for Q, name in shapes:
        lo = np.array([c.V.min(axis=0) for c, _ in cells])
        hi = np.array([c.V.max(axis=0) for c, _ in cells])
        touched = set(decompose3d._overlapping(lo, hi, Q.V.min(axis=0), Q.V.max(axis=0), tol).tolist())
        out = []
        for k, (C, labels) in enumerate(cells):
            if k not in touched:
                out.append((C, labels))
                continue
            pieces, inside = subtract(C, Q, tol)
            out.extend((p, labels) for p in pieces)
            if inside is not None and name is not None:
                out.append((inside, labels | {name}))
        cells = out
    return cells


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_cut_equals_the_plain_cut_and_its_adjacency_is_symmetric(seed):
    w = World.from_dict(boxes_3d(20, seed=seed, dt=0.5))
    tol = RELATIVE_TOLERANCE * w.scale
    new, old = decompose3d.cut(w, tol), reference_cut(w, tol)
    assert len(new) == len(old)
    for (P1, l1), (P2, l2) in zip(new, old):
        assert l1 == l2 and np.array_equal(P1.A, P2.A) and np.array_equal(P1.b, P2.b) and np.array_equal(P1.V, P2.V)
    cells, edges = decompose3d.merge(new, tol)
    polys = [c for c, _ in cells]
    for i, j, face, area in edges:  # each edge is found from either side, with the same area
        got = adjacency.shared_facet(polys[j], polys[i], tol)
        assert got is not None and abs(got[1] - area) <= 1e-9 * max(1.0, area)


boxes = st.lists(st.tuples(st.integers(0, 12), st.integers(0, 12), st.integers(1, 4), st.integers(1, 4)),
                 min_size=0, max_size=30)


@settings(max_examples=150, deadline=None)
@given(boxes, st.sampled_from([0.0, 1e-9, 0.5]))
def test_box_pairs_by_the_sweep_equal_every_pair(bs, tol):
    los = np.array([[x, y] for x, y, _, _ in bs], float).reshape(-1, 2) / 2
    his = los + np.array([[dx, dy] for _, _, dx, dy in bs], float).reshape(-1, 2) / 2
    I, J = adjacency.candidate_pairs(los, his, tol)
    want = [(i, j) for i in range(len(bs)) for j in range(i + 1, len(bs))
            if np.all(his[j] >= los[i] - tol) and np.all(los[j] <= his[i] + tol)]
    assert list(zip(I.tolist(), J.tolist())) == want


def _loop_dedupe(V, tol):
    keep = []
    for i, v in enumerate(V):
        if not keep or np.min(np.max(np.abs(V[keep] - v), axis=1)) > tol:
            keep.append(i)
    return V[keep]


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6), st.integers(0, 6)), min_size=1, max_size=40),
       st.sampled_from([0.0, 1.0, 2.0]))
def test_dedupe_points_keeps_the_loops_points(pts, tol):
    V = np.array(pts, float) / 2
    assert np.array_equal(dedupe_points(V, tol), _loop_dedupe(V, tol))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.6, 0.8)]), st.integers(0, 3),
                          st.integers(0, 2)), min_size=1, max_size=12))
def test_transition_dedupe_keeps_the_loops_rows(rows):
    A = np.array([a for a, _, _ in rows], float)
    b = np.array([k for _, k, _ in rows], float)
    real = np.array([r for _, _, r in rows], np.int8)  # the row codes: a kept row takes the largest of its copies'
    keep, reals = [], real.copy()
    for k in range(len(b)):
        same = [q for q in keep if np.abs(A[k] - A[q]).max() <= 1e-8 and abs(b[k] - b[q]) <= 1e-8 * (1 + abs(b[q]))]
        if same:
            reals[same[0]] = max(reals[same[0]], reals[k])
        else:
            keep.append(k)
    got = transitions._dedupe(A, b, real, 1e-8)
    assert np.array_equal(got[0], A[keep]) and np.array_equal(got[1], b[keep]) and np.array_equal(got[2], reals[keep])


# ---------------------------------------------------------------------------- the merge's and the adjacency's filters


def _merge_parts(pieces, tol):
    cells, edges = decompose3d.merge(pieces, tol)
    return cells, edges


def _same_merge(got, want):
    (c1, e1), (c2, e2) = got, want
    assert len(c1) == len(c2) and len(e1) == len(e2)
    for (P1, l1), (P2, l2) in zip(c1, c2):
        assert l1 == l2 and np.array_equal(P1.A, P2.A) and np.array_equal(P1.b, P2.b) and np.array_equal(P1.V, P2.V)
    for (i1, j1, f1, a1), (i2, j2, f2, a2) in zip(e1, e2):
        assert (i1, j1) == (i2, j2) and np.array_equal(f1, f2) and a1 == a2


def _keep_all(monkeypatch):
    """The merge and the adjacency with their filters off: every same-label pair pushed, every facet pair clipped."""
    monkeypatch.setattr(decompose3d, "hopeless_pairs", lambda polys, I, J, tol: np.zeros(len(I), dtype=bool))
    monkeypatch.setattr(decompose3d, "hopeless_with", lambda M, others, tol: np.zeros(len(others), dtype=bool))
    monkeypatch.setattr(adjacency, "_maybe_wide", lambda boxes, R, I, r, J, s, tol: np.ones(len(I), dtype=bool))


@pytest.mark.parametrize("world", [boxes_3d(25, seed=4, dt=0.5), boxes_3d(40, seed=5, dt=0.5), POLYTOPES],
                         ids=["boxes25", "boxes40", "polytopes"])
def test_the_merge_and_adjacency_filters_change_nothing(world, monkeypatch):
    w = World.from_dict(world)
    tol = RELATIVE_TOLERANCE * w.scale
    pieces = decompose3d.cut(w, tol)
    got = _merge_parts(pieces, tol)
    polys = [c for c, _ in pieces]
    pairs = adjacency.adjacent_pairs(polys, tol)
    # every filtered pair is one the plain test rejects
    I = np.array([i for i, j, _, _ in pairs], dtype=int)
    J = np.array([j for i, j, _, _ in pairs], dtype=int)
    hopeless = decompose3d.hopeless_pairs(polys, I, J, tol)
    assert hopeless.any()  # the comparison sees the filter at work
    for i, j, no in zip(I.tolist(), J.tolist(), hopeless.tolist()):
        if no:
            assert decompose3d.merge_pair(polys[i], polys[j], tol) is None
    with monkeypatch.context() as m:
        _keep_all(m)
        want = _merge_parts(pieces, tol)
        plain = adjacency.adjacent_pairs(polys, tol)
    _same_merge(got, want)
    assert len(pairs) == len(plain)
    for (i1, j1, f1, a1), (i2, j2, f2, a2) in zip(pairs, plain):
        assert (i1, j1) == (i2, j2) and np.array_equal(f1, f2) and a1 == a2


def reference_transition_rows(ci, cj, *, tol, scale, real_i, real_j):
    """The rows of ``Q_ij`` by deleting the common hyperplane's rows and looping over the kept rows (no widening)."""
    pairs = transitions.opposite_rows(ci, cj, tol=tol, scale=scale)
    if len(pairs) > 1:
        pairs.sort(key=lambda pr: -transitions._facet_overlap(ci, cj, *pr))
    h, hp = pairs[0]
    A = np.vstack([np.delete(ci.A, h, axis=0), np.delete(cj.A, hp, axis=0)])
    b = np.concatenate([np.delete(ci.b, h), np.delete(cj.b, hp)])
    real = np.concatenate([np.delete(real_i, h), np.delete(real_j, hp)]).astype(np.int8)
    keep = []
    for k in range(len(b)):
        same = [q for q in keep if np.abs(A[k] - A[q]).max() <= tol and abs(b[k] - b[q]) <= tol * (1 + abs(b[q]))]
        if same:
            real[same[0]] = max(real[same[0]], real[k])
        else:
            keep.append(k)
    return A[keep], b[keep], real[keep], (h, hp)


@pytest.mark.parametrize("seed", [6, 7])
def test_transition_rows_equal_the_plain_rows_on_random_box_worlds(seed):
    graph = abstract(World.from_dict(boxes_3d(30, seed=seed, dt=0.5)))
    scale = max(1.0, P.default_margin(graph.cells) / P.RELATIVE_MARGIN)
    real = P.real_rows(graph.cells, dict(zip(graph.edges, graph.measures)), None, scale=scale)
    for i, j in graph.edges:
        ci, cj = graph.cells[i], graph.cells[j]
        tr = transitions.transition_rows(ci, cj, tol=P.ROW_MATCH_TOLERANCE, scale=scale, real_i=real[i], real_j=real[j])
        A, b, r, shared = reference_transition_rows(ci, cj, tol=P.ROW_MATCH_TOLERANCE, scale=scale,
                                                    real_i=real[i], real_j=real[j])
        assert tr.shared == shared
        assert np.array_equal(tr.A, A) and np.array_equal(tr.b, b) and np.array_equal(tr.real, r)


# ---------------------------------------------------------------------------- the faces' measures


def reference_face_measure(cell, k, tol):
    """The length or area of one face: its points' largest distance (2D) or their hull in an orthonormal basis (3D)."""
    from scipy.spatial import ConvexHull, QhullError

    V = cell.vertices
    on = V[np.abs(V @ cell.A[k] - cell.b[k]) <= tol]
    if len(on) < cell.dim:
        return 0.0
    if cell.dim == 2:
        return float(np.max(np.linalg.norm(on[:, None, :] - on[None, :, :], axis=2)))
    a = cell.A[k]
    basis = np.linalg.svd(np.eye(3) - np.outer(a, a))[0][:, :2]
    try:
        return float(ConvexHull(on @ basis).volume)
    except QhullError:
        return 0.0


def _same_faces(cells, tol):
    got = P.face_measures(cells, tol)
    assert len(got) == len(cells)
    for c, faces in zip(cells, got):
        want = [reference_face_measure(c, k, tol) for k in range(len(c.b))]
        assert faces.shape == (len(c.b),)
        assert np.allclose(faces, want, rtol=1e-9, atol=1e-12), (faces, want)
        assert np.all(faces > 0)  # a cell's rows are facets: each face has length or area


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 40), st.integers(0, 40), st.integers(0, 40)), min_size=4, max_size=14),
       st.integers(0, 3))
def test_face_measures_equal_the_hull_of_each_face_on_random_polytopes(pts, rotate):
    from ltlplan.abstraction.cells import Cell
    from ltlplan.errors import DegenerateError
    from ltlplan.world.convex import from_vertices

    X = np.array(pts, float) / 4
    if rotate:  # a rotation about a skew axis: no face is axis-parallel
        t = 0.3 * rotate
        Rz = np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])
        Rx = np.array([[1, 0, 0], [0, np.cos(2 * t), -np.sin(2 * t)], [0, np.sin(2 * t), np.cos(2 * t)]])
        X = X @ (Rz @ Rx).T
    cells = []
    for dims in ((0, 1, 2), (0, 1)):  # the 3D hull and the 2D hull of the first two coordinates
        try:
            A, b, V = from_vertices(X[:, dims], 1e-9)
        except DegenerateError:
            continue
        cells.append([Cell(0, A, b, V, frozenset())])
    if not cells:
        reject()
    for cs in cells:
        _same_faces(cs, 1e-9)


@pytest.mark.parametrize("world", [boxes_3d(30, seed=8, dt=0.5), POLYTOPES], ids=["boxes30", "polytopes"])
def test_face_measures_equal_the_hull_of_each_face_on_abstracted_worlds(world):
    graph = abstract(World.from_dict(world))
    scale = max(1.0, P.default_margin(graph.cells) / P.RELATIVE_MARGIN)
    _same_faces(graph.cells, P.ROW_MATCH_TOLERANCE * scale)


# ---------------------------------------------------------------------------- the transitions in one batch


def _all_pairs_and_codes(graph, seed):
    """The graph's edges plus pairs that share no hyperplane, and random row codes 0/1/2 (a fixed seed)."""
    rng = np.random.default_rng(seed)
    n = len(graph.cells)
    extra = {(int(min(i, j)), int(max(i, j))) for i, j in rng.integers(0, n, size=(20, 2)) if i != j}
    pairs = list(graph.edges) + sorted(extra - set(graph.edges))
    codes = [rng.integers(0, 3, size=len(c.b)).astype(np.int8) for c in graph.cells]
    return pairs, codes


@pytest.mark.parametrize("world", [boxes_3d(30, seed=9, dt=0.5), POLYTOPES, "2d"], ids=["boxes30", "polytopes", "2d"])
def test_the_transition_table_equals_transition_rows_pair_by_pair(world):
    w = load_world(sorted(WORLDS.glob("*.json"))[0]) if world == "2d" else World.from_dict(world)
    graph = abstract(w)
    scale = max(1.0, P.default_margin(graph.cells) / P.RELATIVE_MARGIN)
    pairs, codes = _all_pairs_and_codes(graph, 3)
    tol = P.ROW_MATCH_TOLERANCE
    matched = transitions.matched_rows(graph.cells, pairs, tol=tol, scale=scale)
    table = transitions.transition_table(graph.cells, pairs, tol=tol, scale=scale, real=codes)
    assert list(table) == pairs
    assert any(len(m) == 0 for m in matched) and any(len(m) == 1 for m in matched)  # both paths are taken
    for (i, j), m in zip(pairs, matched):
        ci, cj = graph.cells[i], graph.cells[j]
        assert m == transitions.opposite_rows(ci, cj, tol=tol, scale=scale)
        want = transitions.transition_rows(ci, cj, tol=tol, scale=scale, real_i=codes[i], real_j=codes[j])
        got = table[(i, j)]
        assert got.cells == want.cells and got.shared == want.shared
        assert np.array_equal(got.A, want.A) and np.array_equal(got.b, want.b) and np.array_equal(got.real, want.real)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0), (0.6, 0.8)]),
                          st.integers(-2, 2), st.integers(0, 2)), min_size=2, max_size=10),
       st.lists(st.tuples(st.sampled_from([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0), (-0.6, -0.8)]),
                          st.integers(-2, 2), st.integers(0, 2)), min_size=2, max_size=10))
def test_the_batched_dedupe_of_two_cells_rows_equals_the_loop(rows_i, rows_j):
    """Rows that repeat (within or across the cells, exactly or within tol) are dropped as the loop drops them."""
    from ltlplan.abstraction.cells import Cell

    def cell(k, rows):
        A = np.array([a for a, _, _ in rows], float)
        b = np.array([v for _, v, _ in rows], float) + np.array([1e-9 * (t % 2) for t in range(len(rows))])
        return Cell(k, A, b, np.zeros((0, 2)), frozenset()), np.array([r for _, _, r in rows], np.int8)

    (ci, ri), (cj, rj) = cell(0, rows_i), cell(1, rows_j)
    matched = transitions.opposite_rows(ci, cj, tol=1e-8, scale=1.0)
    if len(matched) != 1:
        reject()  # the batch is for one common hyperplane (the others take transition_rows itself)
    got = transitions.transition_table([ci, cj], [(0, 1)], tol=1e-8, real=[ri, rj])[(0, 1)]
    want = transitions.transition_rows(ci, cj, tol=1e-8, real_i=ri, real_j=rj)
    assert got.shared == want.shared
    assert np.array_equal(got.A, want.A) and np.array_equal(got.b, want.b) and np.array_equal(got.real, want.real)


@pytest.mark.parametrize("world", [boxes_3d(12, seed=1, dt=0.5), POLYTOPES, "2d"], ids=["boxes12", "polytopes", "2d"])
@pytest.mark.parametrize("share", [0.5, 0.9])
def test_contact_rows_skip_only_points_whose_holders_keep_a_margin_already(world, share):
    """With rows real from the start (random, or as real_rows finds them), the marks equal the plain pass's."""
    w = load_world(sorted(WORLDS.glob("*.json"))[1]) if world == "2d" else World.from_dict(world)
    graph = abstract(w)
    scale = max(1.0, P.default_margin(graph.cells) / P.RELATIVE_MARGIN)
    tol = P.ROW_MATCH_TOLERANCE * scale
    rng = np.random.default_rng(int(share * 10))
    faces = P.face_measures(graph.cells, tol)
    shared = P._shared(graph.cells, dict(zip(graph.edges, graph.measures)), None, scale)
    bases = [[rng.random(len(c.b)) < share for c in graph.cells],
             [~((f > 0) & (s >= f * (1 - 1e-9))) for f, s in zip(faces, shared)]]
    marked = []
    for base in bases:
        new = contact.contact_rows(graph.cells, base, None, tol=tol)
        old = reference_contact_rows(graph.cells, base, None, tol=tol)
        assert all(np.array_equal(x, y) for x, y in zip(new, old))
        marked.append(any(not np.array_equal(x, y) for x, y in zip(new, base)))
    assert marked[0]  # the comparison sees marks made where random rows were left not real


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 40), st.integers(0, 40), st.integers(0, 40)), min_size=4, max_size=12),
       st.sampled_from([2, 3]), st.sampled_from([1e-6, 0.05, 0.5]))
def test_the_grown_box_is_the_box_of_the_grown_polytope(pts, w, grow):
    """Against scipy's vertices of ``{A p <= b + grow}``: the box holds them all and is no larger than they span."""
    from scipy.spatial import HalfspaceIntersection

    from ltlplan.abstraction.cells import Cell
    from ltlplan.errors import DegenerateError
    from ltlplan.world.convex import from_vertices

    try:
        A, b, V = from_vertices(np.array(pts, float)[:, :w] / 4, 1e-9)
    except DegenerateError:
        reject()
    cell = Cell(0, A, b, V, frozenset())
    boxes = contact._grown_boxes([cell, cell], grow)  # two of the same row count: solved together
    assert set(boxes) == {0, 1} and all(np.array_equal(x, y) for x, y in zip(boxes[0], boxes[1]))
    got = boxes[0]
    X = HalfspaceIntersection(np.hstack([A, -(b + grow)[:, None]]), V.mean(axis=0)).intersections
    lo, hi = got
    assert np.all(X >= lo - 1e-9) and np.all(X <= hi + 1e-9)
    assert np.allclose(lo, X.min(axis=0), atol=1e-7) and np.allclose(hi, X.max(axis=0), atol=1e-7)


# ---------------------------------------------------------------------------- the sparse LP from cached blocks


def reference_assemble_sparse(problem, cells, loop):
    """The sparse matrix block by block, each block's nonzeros found anew (the plain form of assemble_sparse)."""
    robot = problem.robot
    n, m, K = robot.n, robot.m, len(cells) - 1
    nx = n * (K + 1)
    ri, ci, vals, kind, step, other, lo, hi, reals, extras, counts = [], [], [], [], [], [], [], [], [], [], []
    nrows = 0

    def add_block(rows_local, cols, values, count, k, s, o, lo_b, hi_b, real=None, extra=None):
        nonlocal nrows
        ri.append(rows_local + nrows)
        ci.append(cols)
        vals.append(values)
        kind.append(np.full(count, k))
        step.append(np.full(count, s) if np.isscalar(s) else s)
        other.append(np.full(count, o))
        lo.append(np.broadcast_to(lo_b, count))
        hi.append(np.broadcast_to(hi_b, count))
        reals.append(np.zeros(count, np.int8) if real is None else np.asarray(real, np.int8))
        extras.append(extra)
        counts.append(count)
        nrows += count

    if K > 0:
        add_block(*dynamics_triplets(robot, K), K * n, cand.DYN, np.repeat(np.arange(K), n), -1, 0.0, 0.0)
    nonzeros: dict = {}  # per block key: the nonzeros of its (cnt, n) rows over the state of its step
    for t, k, o, key, rows, b_rows, real, extra in F._position_blocks(problem, cells, 0):
        if key not in nonzeros:
            L = rows.matrix()
            r, c = np.nonzero(L)
            nonzeros[key] = (r, c, L[r, c])
        r, c, values = nonzeros[key]
        add_block(r, n * t + c, values, len(b_rows), k, t, o, -np.inf, b_rows, real, extra)
    if loop is not None:
        rows_local = np.concatenate([np.arange(n), np.arange(n)])
        cols = np.concatenate([n * K + np.arange(n), n * loop + np.arange(n)])
        add_block(rows_local, cols, np.concatenate([np.ones(n), -np.ones(n)]), n, cand.CLOSE, K, loop, 0.0, 0.0)

    ncols = nx + 2 * m * K
    matrix = sp.coo_matrix((np.concatenate(vals), (np.concatenate(ri), np.concatenate(ci))), shape=(nrows, ncols)).tocsc()
    col_kind, col_step, col_sign = F._columns(n, m, K, range(K + 1))

    def recover(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X = values[:nx].reshape(K + 1, n).copy()
        u = values[nx : nx + m * K] - values[nx + m * K :]
        return X, u.reshape(K, m)

    return cand.CandidateLp.create(
        cells, loop, n, m, None, matrix,
        np.concatenate(kind).astype(np.int8), np.concatenate(step).astype(np.int64),
        np.concatenate(other).astype(np.int64), np.concatenate(lo).astype(float), np.concatenate(hi).astype(float),
        col_kind, col_step, col_sign, recover, np.concatenate(reals).astype(np.int8), cand.tight_steps(problem, K, loop),
        F._joined(extras, counts),
    )


@pytest.mark.parametrize("robust", [False, True])
def test_the_sparse_matrix_from_cached_blocks_equals_the_plain_assembly(robust):
    """On random walks over a polygon world's cells (stays, moves, lassos), candidate after candidate in one
    session: the same matrix, row kinds, steps, bounds, codes and label extras."""
    from benchmarks.scenarios import random_polygons
    from ltlplan.continuous.session import LpSession

    w = World.from_dict(random_polygons(30, seed=2, dt=0.5))
    graph = abstract(w)
    labels = P.LabelMargin((0.05, 0.02)) if robust else None
    problem = P.ContinuousProblem.build(w.robot, graph, formulation="sparse", labels=labels)
    session = LpSession(problem)
    rng = np.random.default_rng(5)
    extra_seen = False
    for trial in range(6):
        seq = [int(rng.integers(len(graph.cells)))]
        for _ in range(int(rng.integers(0, 40))):
            nb = graph.neighbors(seq[-1])
            seq.append(seq[-1] if rng.random() < 0.3 or not nb else int(rng.choice(nb)))
        loop = int(rng.integers(len(seq))) if trial % 2 else None
        got = F.assemble(session, tuple(seq), loop, start=None)
        want = reference_assemble_sparse(problem, tuple(seq), loop)
        assert (got.matrix != want.matrix).nnz == 0 and got.matrix.shape == want.matrix.shape
        for name in ("kind", "step", "other", "lo", "hi", "real", "col_kind", "col_step", "col_sign"):
            assert np.array_equal(getattr(got, name), getattr(want, name)), name
            assert getattr(got, name).dtype == getattr(want, name).dtype, name
        a, b = got.layout.label_extra, want.layout.label_extra
        assert (a is None) == (b is None) and (a is None or np.array_equal(a, b))
        extra_seen = extra_seen or (a is not None and bool(np.any(a > 0)))
    assert any(key[0] == "sparse" for key in session.row_operators)  # the blocks came from the cache
    assert extra_seen == robust  # the robust problem's label rows keep more than the margin somewhere


@pytest.mark.parametrize("world", [boxes_3d(20, seed=4, dt=0.5), POLYTOPES], ids=["boxes20", "polytopes"])
def test_the_facets_prepared_in_one_batch_equal_those_prepared_one_by_one(world):
    """Every facet of the cut's pieces (also those with fewer than 3 points, between others): the same ring and box."""
    w = World.from_dict(world)
    tol = RELATIVE_TOLERANCE * w.scale
    polys = [c for c, _ in decompose3d.cut(w, tol)]
    faces = np.array([(c, r) for c, P in enumerate(polys) for r in range(len(P.b))])
    rng = np.random.default_rng(0)
    faces = np.vstack([faces, [[0, 0], [len(polys) - 1, 0]]])  # and a row of the last cell: another cell's plane
    batch, single = adjacency._Facets(polys, tol), adjacency._Facets(polys, tol)
    batch.prepare(faces[rng.permutation(len(faces))])
    for c, r in faces.tolist():
        assert batch._prepared_facets[(c, r)] == single._prepared(c, r)
        assert batch._boxes[(c, r)] == single._box(c, r)
    # rows touching a box at an edge (2 points) and at a vertex (1), after facets of 4: their points stay out of those boxes
    from ltlplan.world.convex import Polytope

    V = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 2.0) for z in (0.0, 3.0)])
    A = np.vstack([np.eye(3), -np.eye(3), [[1, 1, 0]] / np.sqrt(2), [[1, 1, 1]] / np.sqrt(3)])
    b = np.r_[1, 2, 3, 0, 0, 0, 3 / np.sqrt(2), 6 / np.sqrt(3)]
    cube = [Polytope(A, b, V)]
    faces = np.array([(0, r) for r in range(len(b))])
    batch, single = adjacency._Facets(cube, 1e-9), adjacency._Facets(cube, 1e-9)
    batch.prepare(faces[::-1])
    for c, r in faces.tolist():
        assert batch._prepared_facets[(c, r)] == single._prepared(c, r)
        assert batch._boxes[(c, r)] == single._box(c, r)
    assert batch._boxes[(0, 6)] is None and batch._boxes[(0, 7)] is None
