"""Property tests of the 3D abstraction against independent oracles.

* Box worlds (box workspace, box obstacles and regions — overlapping,
  touching, partly outside): exact box arithmetic.  The cells must then be
  boxes themselves, so volumes, overlaps, containment, labels and shared face
  areas are all computed exactly, and the free volume by coordinate
  compression.
* Convex-polytope worlds (hulls and rotated boxes): scipy only — volumes by
  ConvexHull, the free volume by inclusion–exclusion over obstacle
  intersections (HalfspaceIntersection), interiors by LPs, shared faces by
  shapely in an orthonormal basis of each common plane.
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from ltlplan.abstraction import abstract, locate
from benchmarks.scenarios import boxes_3d
from ltlplan.world import World

# Coordinates on a 0.5 grid (coincidences) or anywhere at a resolution of 2^-16.  Features
# far below that (a vertex 1e-8 off another shape's plane, facets 1e-8 from coplanar) are
# within the abstraction's snapping tolerance, where exactness is not promised; they are
# exercised separately by test_near_degenerate_worlds_stay_sane.
def fine(x: float) -> float:
    return round(x * 2**16) / 2**16


grid = st.integers(-2, 22).map(lambda k: k / 2.0)
anywhere = st.floats(-1.0, 11.0, allow_nan=False, allow_infinity=False).map(fine)
coord = st.one_of(grid, anywhere)
side = st.one_of(st.integers(1, 12).map(lambda k: k / 2.0), st.floats(0.1, 6.0).map(fine))


@st.composite
def boxes3(draw):
    lo = [draw(coord) for _ in range(3)]
    return [[x, x + draw(side)] for x in lo]


def box_cells(bounds):
    """Coordinate compression: the grid of intervals between all distinct coordinates, per axis."""
    return [sorted(set(c)) for c in bounds]


@st.composite
def box_worlds(draw):
    L = draw(st.sampled_from([10.0, 8.0]))
    ws = [[0.0, L]] * 3
    obstacles = draw(st.lists(boxes3(), max_size=6))
    regions = {f"r{k}": b for k, b in enumerate(draw(st.lists(boxes3(), max_size=2)))}
    axes = []
    for a in range(3):
        cs = {0.0, L}
        for b in obstacles + list(regions.values()):
            cs.update(min(max(v, 0.0), L) for v in b[a])
        axes.append(sorted(cs))
    free_cells = []
    for idx in itertools.product(*(range(len(ax) - 1) for ax in axes)):
        lo = np.array([axes[a][idx[a]] for a in range(3)])
        hi = np.array([axes[a][idx[a] + 1] for a in range(3)])
        mid = (lo + hi) / 2
        if not any(all(b[a][0] < mid[a] < b[a][1] for a in range(3)) for b in obstacles):
            labels = frozenset(n for n, b in regions.items() if all(b[a][0] < mid[a] < b[a][1] for a in range(3)))
            free_cells.append((lo, hi, labels))
    assume(free_cells)
    lo, hi, _ = max(free_cells, key=lambda c: np.prod(c[1] - c[0]))
    p0 = ((lo + hi) / 2).tolist()
    d = {"workspace": {"box": ws}, "obstacles": [{"box": b} for b in obstacles],
         "regions": {n: {"box": b} for n, b in regions.items()},
         "robot": {"model": "double_integrator", "dt": 1.0, "x0": p0 + [0.0, 0.0, 0.0], "u_max": 1.0}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        world = World.from_dict(d)
    free_volume = sum(float(np.prod(h - l_)) for l_, h, _ in free_cells)
    return world, obstacles, regions, free_volume


def as_box(cell) -> tuple[np.ndarray, np.ndarray]:
    """The (lo, hi) of a cell that must be an axis-aligned box."""
    A, b = cell.A, cell.b
    assert A.shape == (6, 3)
    lo, hi = np.full(3, np.nan), np.full(3, np.nan)
    for a_row, beta in zip(A, b):
        k = int(np.argmax(np.abs(a_row)))
        assert np.allclose(np.abs(a_row), np.eye(3)[k])
        if a_row[k] > 0:
            hi[k] = beta
        else:
            lo[k] = -beta
    assert not np.any(np.isnan(lo)) and not np.any(np.isnan(hi)) and np.all(hi > lo)
    corners = np.array(list(itertools.product(*zip(lo, hi))))
    V = cell.vertices
    assert len(V) == 8
    assert all(np.min(np.max(np.abs(V - c), axis=1)) <= 1e-9 for c in corners)
    return lo, hi


def overlap(lo1, hi1, lo2, hi2) -> np.ndarray:
    return np.clip(np.minimum(hi1, hi2) - np.maximum(lo1, lo2), 0.0, None)


@pytest.mark.slow
@given(box_worlds())
def test_box_worlds_are_decomposed_exactly(case):
    world, obstacles, regions, free_volume = case
    G = abstract(world)
    cells = G.cells
    shared_piece = {e: (facet, m) for e, facet, m in zip(G.edges, G.facets, G.measures)}
    boxes = [as_box(c) for c in cells]
    eps = 1e-9 * 1000.0
    vols = [float(np.prod(hi - lo)) for lo, hi in boxes]
    assert abs(sum(vols) - free_volume) <= 1e-9 * free_volume
    for c, v in zip(cells, vols):
        assert abs(ConvexHull(c.vertices).volume - v) <= 1e-9 * v
        assert abs(c.measure - v) <= 1e-9 * v
    L = world.workspace.hi
    for (lo, hi), c in zip(boxes, cells):
        assert np.all(lo >= -1e-12) and np.all(hi <= L + 1e-12)
        for b in obstacles:
            assert np.prod(overlap(lo, hi, *np.array(b).T)) <= eps
        for name, b in regions.items():
            inter = float(np.prod(overlap(lo, hi, *np.array(b).T)))
            if name in c.labels:
                assert abs(inter - np.prod(hi - lo)) <= eps
            else:
                assert inter <= eps
    for i, j in itertools.combinations(range(len(boxes)), 2):
        (lo1, hi1), (lo2, hi2) = boxes[i], boxes[j]
        ov = overlap(lo1, hi1, lo2, hi2)
        assert np.prod(ov) <= eps, (i, j)
        shared = 0.0
        for a in range(3):
            if hi1[a] == lo2[a] or hi2[a] == lo1[a]:  # cuts are exact: faces touch exactly
                others = [k for k in range(3) if k != a]
                shared = max(shared, float(np.prod(ov[others])))
        if shared > 0:
            assert (i, j) in shared_piece, (i, j, shared)
            F, m = shared_piece[i, j]
            assert abs(m - shared) <= 1e-9 * max(shared, 1.0)
            # the facet is the shared rectangle, its vertices in boundary order (Newell's vector area)
            vector_area = 0.5 * np.linalg.norm(np.sum(np.cross(F, np.roll(F, -1, axis=0)), axis=0))
            assert abs(vector_area - shared) <= 1e-9 * max(shared, 1.0)
            for lo, hi in (boxes[i], boxes[j]):
                assert np.all((F >= lo - 1e-9) & (F <= hi + 1e-9))
        else:
            assert (i, j) not in shared_piece, (i, j)
    # every point of the free space is located in a cell containing it
    for c in cells:
        assert c.id in locate(G, c.center)


# ---------------------------------------------------------------------------
# General convex polytopes


def lp_depth(A1, b1, A2, b2) -> float:
    """max t with a ball-free margin: A1 x + t <= b1, A2 x + t <= b2 (unit rows); <= 0 iff interiors are disjoint."""
    A = np.vstack([A1, A2])
    b = np.r_[b1, b2]
    res = linprog(np.r_[0, 0, 0, -1.0], A_ub=np.hstack([A, np.ones((len(A), 1))]), b_ub=b,
                  bounds=[(None, None)] * 3 + [(None, 1.0)], method="highs")
    return -math.inf if res.status == 2 else float(res.x[3])


def unit(A, b):
    n = np.linalg.norm(A, axis=1)
    return A / n[:, None], b / n


def intersection_volume(polys) -> float:
    """Volume of the intersection of convex polytopes (A, b), by scipy's HalfspaceIntersection."""
    A = np.vstack([p[0] for p in polys])
    b = np.concatenate([p[1] for p in polys])
    A, b = unit(A, b)
    res = linprog(np.r_[0, 0, 0, -1.0], A_ub=np.hstack([A, np.ones((len(A), 1))]), b_ub=b,
                  bounds=[(None, None)] * 3 + [(None, 1.0)], method="highs")
    if res.status != 0 or res.x[3] <= 1e-9:
        return 0.0
    hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), res.x[:3])
    return float(ConvexHull(hs.intersections).volume)


@st.composite
def hull3(draw):
    c = np.array([draw(st.floats(1.0, 9.0).map(fine)) for _ in range(3)])
    pts = c + np.array(draw(st.lists(st.tuples(*[st.floats(-2.5, 2.5).map(fine)] * 3), min_size=4, max_size=8)))
    try:
        hull = ConvexHull(pts)
    except Exception:
        assume(False)
    assume(hull.volume > 0.05)
    return {"vertices": pts.tolist()}


@st.composite
def rotated_box3(draw):
    c = np.array([draw(st.floats(1.0, 9.0).map(fine)) for _ in range(3)])
    half = np.array([draw(st.floats(0.3, 3.0).map(fine)) for _ in range(3)])
    q = np.array([draw(st.floats(-1, 1)) for _ in range(4)])
    assume(np.linalg.norm(q) > 0.1)
    w, x, y, z = q / np.linalg.norm(q)
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    A = np.vstack([R.T, -R.T])
    b = np.r_[R.T @ c + half, -(R.T @ c) + half]
    return {"halfspaces": {"A": A.tolist(), "b": b.tolist()}}


def hrep(shape: dict):
    """(A, b) of a shape dict, computed here with scipy (independent of ltlplan)."""
    if "box" in shape:
        lo, hi = np.array(shape["box"]).T
        return np.vstack([np.eye(3), -np.eye(3)]), np.r_[hi, -lo]
    if "halfspaces" in shape:
        return unit(np.array(shape["halfspaces"]["A"], float), np.array(shape["halfspaces"]["b"], float))
    hull = ConvexHull(np.array(shape["vertices"]))
    return hull.equations[:, :3], -hull.equations[:, 3]


@st.composite
def polytope_worlds(draw):
    obstacles = draw(st.lists(st.one_of(hull3(), rotated_box3(), boxes3().map(lambda b: {"box": b})), min_size=1, max_size=3))
    regions = {f"r{k}": s for k, s in enumerate(draw(st.lists(st.one_of(hull3(), rotated_box3()), max_size=1)))}
    H = [hrep(o) for o in obstacles]
    p0 = None
    for cand in itertools.product([0.25, 5.0, 9.75], repeat=3):
        if all(np.any(A @ np.array(cand) >= b) for A, b in H):
            p0 = list(cand)
            break
    assume(p0 is not None)
    d = {"workspace": {"box": [[0.0, 10.0]] * 3}, "obstacles": obstacles, "regions": regions,
         "robot": {"model": "single_integrator", "dt": 1.0, "x0": p0, "u_max": 1.0}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        world = World.from_dict(d)
    W = hrep({"box": [[0.0, 10.0]] * 3})
    free = 1000.0
    for k in range(1, len(H) + 1):
        for subset in itertools.combinations(H, k):
            free += (-1) ** k * intersection_volume([W, *subset])
    return world, H, {n: hrep(s) for n, s in regions.items()}, free, d


def convex_intersection_area(P1: np.ndarray, P2: np.ndarray) -> float:
    """Area of the intersection of two convex polygons given by points: qhull H-reps, an LP, HalfspaceIntersection."""
    H = [ConvexHull(P).equations for P in (P1, P2)]
    A = np.vstack([h[:, :2] for h in H])
    b = -np.concatenate([h[:, 2] for h in H])
    res = linprog(np.r_[0, 0, -1.0], A_ub=np.hstack([A, np.ones((len(A), 1))]), b_ub=b,
                  bounds=[(None, None)] * 2 + [(None, 1.0)], method="highs")
    if res.status != 0 or res.x[2] <= 1e-9:
        return 0.0
    try:
        hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), res.x[:2])
        return float(ConvexHull(hs.intersections).volume)
    except QhullError:  # a sliver qhull cannot resolve: positive but tiny
        return math.nan


def shared_area(c1, c2) -> float:
    """Area of the boundary shared by two convex cells, intersecting facets in each common plane's orthonormal basis."""
    best = 0.0
    for a1, b1 in zip(c1.A, c1.b):
        for a2, b2 in zip(c2.A, c2.b):
            if np.linalg.norm(a1 + a2) > 1e-6 or abs(b1 + b2) > 1e-6:
                continue
            e1 = np.cross(a1, [1.0, 0, 0] if abs(a1[0]) < 0.9 else [0, 1.0, 0])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(a1, e1)
            F1 = c1.vertices[np.abs(c1.vertices @ a1 - b1) <= 1e-7]
            F2 = c2.vertices[np.abs(c2.vertices @ a2 - b2) <= 1e-7]
            if len(F1) < 3 or len(F2) < 3:
                continue
            area = convex_intersection_area(F1 @ np.c_[e1, e2], F2 @ np.c_[e1, e2])
            best = area if math.isnan(area) else max(best, area)
            if math.isnan(best):
                return best
    return best


@pytest.mark.slow
@settings(max_examples=20)
@given(polytope_worlds())
def test_polytope_worlds_are_decomposed_exactly(case):
    world, H, R, free, _ = case
    G = abstract(world)
    cells = G.cells
    measures = dict(zip(G.edges, G.measures))
    vols = [ConvexHull(c.vertices).volume for c in cells]
    assert abs(sum(vols) - free) <= 1e-7 * free
    tol = 1e-9 * world.scale  # the abstraction snaps cuts within this (documented)
    for c in cells:
        assert np.allclose(np.linalg.norm(c.A, axis=1), 1.0)
        assert np.all(c.A @ c.vertices.T <= c.b[:, None] + tol)
        # irredundant: every row holds a facet (3 affinely independent vertices)
        for a, b in zip(c.A, c.b):
            F = c.vertices[np.abs(c.vertices @ a - b) <= tol]
            D = (F - F[0]) - np.outer((F - F[0]) @ a, a)  # in-plane spread
            assert len(F) >= 3 and np.linalg.matrix_rank(D, tol=tol) == 2
        assert np.all((c.vertices >= -1e-9) & (c.vertices <= 10 + 1e-9))
        for A, b in H:
            assert lp_depth(c.A, c.b, A, b) <= 1e-7
        for name, (A, b) in R.items():
            if name in c.labels:
                assert np.all(c.vertices @ A.T <= b + 1e-7)
            else:
                assert lp_depth(c.A, c.b, A, b) <= 1e-7
    for i, j in itertools.combinations(range(len(cells)), 2):
        assert lp_depth(cells[i].A, cells[i].b, cells[j].A, cells[j].b) <= 1e-7, (i, j)
        area = shared_area(cells[i], cells[j])
        if area > 1e-6:
            assert (i, j) in measures, (i, j, area)
            assert abs(measures[i, j] - area) <= 1e-6 * max(1.0, area)
        elif area == 0.0:
            assert (i, j) not in measures, (i, j, area)


@pytest.mark.parametrize("seed", [0, 1])
def test_random_box_scenario_cells_are_boxes_and_cover_the_free_volume(seed):
    d = boxes_3d(15, seed=seed)
    world = World.from_dict(d)
    G = abstract(world)
    boxes = [as_box(c) for c in G.cells]
    # free volume by coordinate compression (grid cells between all distinct coordinates)
    obs = np.array([o["box"] for o in d["obstacles"]])  # (n, 3, 2)
    axes = [np.unique(np.clip(np.r_[0.0, 20.0, obs[:, a, :].ravel()], 0.0, 20.0)) for a in range(3)]
    mids = [(ax[:-1] + ax[1:]) / 2 for ax in axes]
    lens = [np.diff(ax) for ax in axes]
    X, Y, Z = np.meshgrid(*mids, indexing="ij")
    blocked = np.zeros(X.shape, dtype=bool)
    for b in obs:
        blocked |= (b[0, 0] < X) & (X < b[0, 1]) & (b[1, 0] < Y) & (Y < b[1, 1]) & (b[2, 0] < Z) & (Z < b[2, 1])
    volume = np.einsum("i,j,k->ijk", *lens)
    free = float(volume[~blocked].sum())
    assert abs(sum(float(np.prod(h - lo)) for lo, h in boxes) - free) <= 1e-9 * free
    assert locate(G, world.robot.p0)


NEAR_DEGENERATE = [
    # a hull with a vertex 1e-8 off the plane of a facet (two facets 1e-8 from coplanar)
    {"obstacles": [{"vertices": [[1, 1, 1], [1, 1, -1], [1, 1.00000001, 0], [1, 0, 1], [2, 1, 1]]}], "regions": {}},
    {"obstacles": [{"vertices": [[1, 1, 1], [1, 1, -0.5], [0, 1.00000001, 0], [1, 0, 1], [2, 1, 1]]}], "regions": {}},
    # a region vertex 1.3e-8 below an obstacle's top face
    {"obstacles": [{"box": [[1.5, 2], [1, 1.5], [5.5, 9]]}],
     "regions": {"r0": {"vertices": [[1, 1, 10], [1, 1, 8.999999987234347], [1, 2, 9], [2, 1, 8.5]]}}},
    {"obstacles": [{"box": [[3, 3.5], [6.5, 7], [5.5, 9]]}],
     "regions": {"r0": {"vertices": [[1, 1, 11.40612607832585], [1, 1, 8.999999987234347], [1, 3.3129393971512293, 9],
                                     [3.3355602935956075, 1, 8.5]]}}},
    # boxes 1e-9 apart
    {"obstacles": [{"box": [[2, 4], [2, 4], [2, 4]]}, {"box": [[4 + 1e-9, 6], [2, 4], [2, 4 + 1e-9]]}],
     "regions": {"r0": {"box": [[1, 4 - 1e-10], [1, 5], [1, 5]]}}},
]


@pytest.mark.parametrize("case", NEAR_DEGENERATE)
def test_near_degenerate_worlds_stay_sane(case):
    """Below the snapping tolerance only sanity is promised: valid cells, the volume to 1e-6, consistent edges."""
    d = {"workspace": {"box": [[0.0, 10.0]] * 3}, **case,
         "robot": {"model": "single_integrator", "dt": 1.0, "x0": [9.5, 9.5, 9.5], "u_max": 1.0}}
    world = World.from_dict(d)
    G = abstract(world)
    H = [hrep(o) for o in d["obstacles"]]
    W = hrep({"box": [[0.0, 10.0]] * 3})
    free = 1000.0
    for k in range(1, len(H) + 1):
        for subset in itertools.combinations(H, k):
            free += (-1) ** k * intersection_volume([W, *subset])
    cells = G.cells
    assert abs(sum(ConvexHull(c.vertices).volume for c in cells) - free) <= 1e-6 * free
    tol = 1e-9 * world.scale
    for c in cells:
        assert len(c.vertices) >= 4
        assert np.all(c.A @ c.vertices.T <= c.b[:, None] + tol)
    for facet, measure in zip(G.facets, G.measures):
        assert measure > 0 and len(facet) >= 3
