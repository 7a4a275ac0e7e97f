"""Property tests of the 2D abstraction against exact geometry computed independently with shapely.

Random worlds: box or polygonal workspaces (with holes), obstacles that are
boxes, simple polygons (convex or not), convex hulls and halfspace polytopes,
overlapping, touching (coordinates on a coarse grid make coincidences likely)
or partly outside the workspace, and random regions.  The oracle never looks
at the triangulation: it compares the cells' polygons with the free space
``workspace - union(obstacles)`` computed by shapely.
"""

from __future__ import annotations

import math
import warnings

import networkx as nx
import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from ltlplan.abstraction import abstract, cells_to_json, locate
from ltlplan.abstraction.decompose2d import free_faces
from ltlplan.abstraction.graph import RELATIVE_TOLERANCE
from benchmarks.abstraction import reflex_vertices
from benchmarks.scenarios import maze, random_polygons
from ltlplan.world import World

# Half the coordinates on a 0.5 grid (coincident edges, touching shapes), half
# anywhere at a resolution of 2^-30.  (Arbitrary floats would include subnormal
# offsets such as 1e-313, on which the oracle, GEOS itself, is not reliable;
# near-coincidences are tested separately below.)
grid = st.integers(-4, 24).map(lambda k: k / 2.0)
anywhere = st.floats(-2.0, 12.0, allow_nan=False, allow_infinity=False).map(lambda x: round(x * 2**30) / 2**30)
coord = st.one_of(grid, anywhere)


side = st.one_of(st.integers(1, 12).map(lambda k: k / 2.0), st.floats(0.05, 6.0))


@st.composite
def boxes(draw):
    x0, y0, w, h = draw(coord), draw(coord), draw(side), draw(side)
    return {"box": [[x0, x0 + w], [y0, y0 + h]]}


@st.composite
def stars(draw):
    """A star-shaped simple polygon: increasing angles, radii in [0.3, 1] x R."""
    cx, cy = draw(coord), draw(coord)
    R = draw(st.floats(0.3, 4.0))
    n = draw(st.integers(3, 9))
    step = 2 * math.pi / n
    jitter = draw(st.lists(st.floats(-0.35, 0.35), min_size=n, max_size=n))
    radii = draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n))
    phase = draw(st.floats(0, 2 * math.pi))
    pts = [[cx + R * r * math.cos(phase + step * (k + j)), cy + R * r * math.sin(phase + step * (k + j))]
           for k, (j, r) in enumerate(zip(jitter, radii))]
    assume(Polygon(pts).is_valid and Polygon(pts).area > 1e-2)
    return {"polygon": pts}


@st.composite
def hulls(draw):
    pts = draw(st.lists(st.tuples(coord, coord), min_size=3, max_size=7))
    assume(shapely.MultiPoint(pts).convex_hull.area > 1e-2)
    return {"vertices": [list(p) for p in pts]}


@st.composite
def rotated_boxes(draw):
    """A rotated rectangle given by halfspaces."""
    cx, cy = draw(coord), draw(coord)
    a, b = draw(st.floats(0.2, 4.0)), draw(st.floats(0.2, 4.0))
    t = draw(st.floats(0, math.pi))
    c, s = math.cos(t), math.sin(t)
    A = [[c, s], [-c, -s], [-s, c], [s, -c]]
    off = [c * cx + s * cy, -(c * cx + s * cy), -s * cx + c * cy, s * cx - c * cy]
    return {"halfspaces": {"A": A, "b": [off[0] + a, off[1] + a, off[2] + b, off[3] + b]}}


shapes = st.one_of(boxes(), stars(), hulls(), rotated_boxes())


@st.composite
def workspaces(draw):
    kind = draw(st.sampled_from(["box", "box", "polygon"]))
    if kind == "box":
        return {"box": [[0.0, 10.0], [0.0, draw(st.sampled_from([10.0, 7.5]))]]}
    # A polygonal workspace: an L or a star, with up to two box holes inside it.
    shell = draw(st.sampled_from([
        [[0, 0], [10, 0], [10, 4], [4, 4], [4, 10], [0, 10]],
        [[0, 0], [10, 0], [10, 10], [5, 6], [0, 10]],
        [[0, 2], [5, 0], [10, 2], [10, 8], [5, 10], [0, 8]],
    ]))
    holes = []
    for _ in range(draw(st.integers(0, 2))):
        h = draw(boxes())["box"]
        ring = [[h[0][0], h[1][0]], [h[0][1], h[1][0]], [h[0][1], h[1][1]], [h[0][0], h[1][1]]]
        candidate = Polygon(shell, holes + [ring])
        if candidate.is_valid and Polygon(shell).contains(Polygon(ring)):
            holes.append(ring)
    out = {"polygon": [[float(x), float(y)] for x, y in shell]}
    if holes:
        out["holes"] = holes
    return out


def geometry(shape: dict) -> Polygon:
    """The exact shapely geometry of a shape dict (independent of ltlplan's readers)."""
    if "box" in shape:
        (x0, x1), (y0, y1) = shape["box"]
        return box(x0, y0, x1, y1)
    if "polygon" in shape:
        return Polygon(shape["polygon"], shape.get("holes", []))
    if "vertices" in shape:
        return shapely.MultiPoint([tuple(p) for p in shape["vertices"]]).convex_hull
    # halfspaces: intersect a big box with each half-plane {a·p <= b}, as a large polygon
    g = box(-100, -100, 100, 100)
    for (a1, a2), b in zip(shape["halfspaces"]["A"], shape["halfspaces"]["b"]):
        n = np.array([a1, a2]) / math.hypot(a1, a2)
        beta = b / math.hypot(a1, a2)
        d = np.array([-n[1], n[0]])
        o = n * beta
        half = Polygon([o + 1e3 * d, o - 1e3 * d, o - 1e3 * d - 1e3 * n, o + 1e3 * d - 1e3 * n])
        g = g.intersection(half)
    return g


@st.composite
def worlds(draw):
    ws = draw(workspaces())
    obstacles = draw(st.lists(shapes, max_size=6))
    regions = {f"r{k}": s for k, s in enumerate(draw(st.lists(shapes, max_size=3)))}
    free = geometry(ws).difference(shapely.union_all([geometry(o) for o in obstacles]))
    assume(free.area > 0.5)
    inner = free.buffer(-1e-3)
    assume(not inner.is_empty)
    p0 = inner.representative_point()
    d = {"workspace": ws, "obstacles": obstacles, "regions": regions,
         "robot": {"model": "single_integrator", "dt": 1.0, "x0": [p0.x, p0.y], "u_max": 1.0}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        world = World.from_dict(d)
    return world, d, free


def shared_length(U: np.ndarray, W: np.ndarray, delta: float) -> float:
    """Total length of boundary shared by two convex polygons (vertex arrays): for each edge of the first,
    the length of the union of its parts along which an edge of the second runs within delta (a union: a
    sliver's two long sides may both run within delta of one edge)."""
    total = 0.0
    for a, b in zip(U, np.roll(U, -1, axis=0)):
        d = b - a
        L = float(np.linalg.norm(d))
        d = d / L
        n = np.array([-d[1], d[0]])
        parts = []
        for c, e in zip(W, np.roll(W, -1, axis=0)):
            tc, te = (c - a) @ d, (e - a) @ d
            if abs(te - tc) <= 1e-300:
                continue
            lo, hi = max(0.0, min(tc, te)), min(L, max(tc, te))
            if hi <= lo:
                continue
            # the second edge's offsets from the first's line at the ends of the overlap
            off = lambda t: abs(((c - a) + (e - c) * (t - tc) / (te - tc)) @ n)  # noqa: E731
            if off(lo) <= delta and off(hi) <= delta:
                parts.append((lo, hi))
        reach = -math.inf
        for lo, hi in sorted(parts):
            total += max(0.0, hi - max(lo, reach))
            reach = max(reach, hi)
    return total


def _clip_ring(ring: np.ndarray, convex: np.ndarray) -> np.ndarray:
    """Sutherland–Hodgman: the closed ring (m x 2, not repeated at the end) clipped to a counter-clockwise
    convex polygon.

    Clipping to a half-plane H replaces each excursion of the ring outside H by
    the chord along H's boundary, so the clipped curve winds around a point p
    exactly as the ring does when p is in the convex polygon, and 0 times
    otherwise.  Its signed area is therefore the integral of the ring's winding
    number over the convex polygon, with no topology to get wrong: near-
    coincident edges only move output points by rounding noise.
    """
    out = ring
    for a, b in zip(convex, np.roll(convex, -1, axis=0)):
        if len(out) == 0:
            break
        side = (b[0] - a[0]) * (out[:, 1] - a[1]) - (b[1] - a[1]) * (out[:, 0] - a[0])
        nxt, snxt = np.roll(out, -1, axis=0), np.roll(side, -1)
        pieces = []
        for p, q, sp, sq in zip(out, nxt, side, snxt):
            if sp >= 0:
                pieces.append(p)
            if (sp >= 0) != (sq >= 0):
                pieces.append(p + (sp / (sp - sq)) * (q - p))
        out = np.array(pieces).reshape(-1, 2)
    return out


def _signed_area(ring: np.ndarray) -> float:
    if len(ring) < 3:
        return 0.0
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def area_within(geom, convex: np.ndarray) -> float:
    """Area of (a polygonal shapely geometry) ∩ (a counter-clockwise convex polygon), without GEOS overlay.

    With shells counter-clockwise and holes clockwise a valid polygon's rings
    wind once around its interior points and 0 times around the rest, so the
    sum of the rings' clipped signed areas (:func:`_clip_ring`) is the area of
    the intersection.  GEOS's floating-point overlay is not usable here: cells
    run within a few snapping-grid steps of the free space's edges, and on such
    nearly coincident edges it can return wrong results (e.g. the intersection
    of a cell lying inside the free space as two points, see
    ``test_cell_along_a_nearly_coincident_edge_lies_in_free_space``).
    """
    total = 0.0
    for part in shapely.get_parts(geom):
        if not isinstance(part, Polygon) or part.is_empty:
            continue
        part = shapely.geometry.polygon.orient(part, 1.0)
        for r in [part.exterior, *part.interiors]:
            total += _signed_area(_clip_ring(np.asarray(r.coords)[:-1], convex))
    return total


def cell_polygons(G):
    return [Polygon(c.vertices) for c in G.cells]


def check_cells(world, d, free, G) -> None:
    scale = world.scale
    eps_area = 1e-9 * max(free.area, 1.0)
    polys = cell_polygons(G)
    cells = G.cells
    assert [c.id for c in cells] == list(range(len(cells)))
    # Convex, counter-clockwise, canonical H-representation matching the vertices.
    for c, P in zip(cells, polys):
        assert P.is_valid and P.area > 0
        assert Polygon(c.vertices).exterior.is_ccw
        # (areas of slivers a few grid steps wide carry the shoelace formula's absolute rounding, ~1e-16 scale²)
        assert abs(P.convex_hull.area - P.area) <= 1e-9 * P.area + 1e-15 * scale**2
        assert np.allclose(np.linalg.norm(c.A, axis=1), 1.0)
        assert len(c.A) == len(c.vertices)
        slack = c.A @ c.vertices.T - c.b[:, None]
        assert np.all(slack <= 1e-9 * scale)
        # Irredundant: row k is the edge from vertex k to vertex k+1 (both on it).
        ends = np.abs(slack[np.arange(len(c.A)), np.arange(len(c.A))]), np.abs(np.roll(slack, -1, axis=1)[np.arange(len(c.A)), np.arange(len(c.A))])
        assert np.all(ends[0] <= 1e-12 * scale) and np.all(ends[1] <= 1e-12 * scale)
        assert abs(c.measure - P.area) <= 1e-9 * P.area + 1e-15 * scale**2
    # Union is exactly the free space: inside it, disjoint, same total area.
    total = sum(P.area for P in polys)
    assert abs(total - free.area) <= 1e-9 * free.area
    for c, P in zip(cells, polys):
        assert P.area - area_within(free, c.vertices) <= eps_area
    tree = shapely.STRtree(polys)
    left, right = tree.query(polys, predicate="intersects")
    for i, j in zip(left.tolist(), right.tolist()):
        if i < j:
            assert area_within(polys[j], cells[i].vertices) <= eps_area, (i, j)
    # Label purity and labels.
    for name, shape in d["regions"].items():
        R = geometry(shape)
        for c, P in zip(cells, polys):
            inside = area_within(R, c.vertices)
            if name in c.labels:
                assert P.area - inside <= eps_area
            else:
                assert inside <= eps_area
    # Adjacency: symmetric by construction (undirected); exactly the pairs sharing boundary of positive length.
    shared = {e: (facet, m) for e, facet, m in zip(G.edges, G.facets, G.measures)}
    for i, j in zip(left.tolist(), right.tolist()):
        if i >= j:
            continue
        exact = polys[i].boundary.intersection(polys[j].boundary).length
        # Within the abstraction's own length tolerance (RELATIVE_TOLERANCE x scale): two cells may keep
        # vertices from two nearly coincident inputs, a sliver of debris (dropped) apart, and still be neighbours.
        # Measured from both sides, the smaller: a sliver cell's two long sides both lie within the tolerance
        # of its neighbour's edge, so from the sliver's side the shared boundary would count twice.
        tol = RELATIVE_TOLERANCE * scale
        near = min(shared_length(cells[i].vertices, cells[j].vertices, tol),
                   shared_length(cells[j].vertices, cells[i].vertices, tol))
        if (i, j) in shared:
            facet, m = shared[i, j]
            assert m > 0 and abs(near - m) <= 1e-7 * scale, (i, j, near, m)
            for p in facet:
                assert polys[i].exterior.distance(Point(p)) <= 1e-7 * scale
                assert polys[j].exterior.distance(Point(p)) <= 1e-7 * scale
        else:
            assert exact <= 1e-9 * scale, (i, j, exact)
    for i, j in G.edges:
        assert i in G.neighbors(j) and j in G.neighbors(i)
        assert polys[i].distance(polys[j]) <= 1e-9 * scale


@given(worlds())
def test_random_worlds_are_decomposed_exactly(case):
    world, d, free = case
    G = abstract(world)
    assert G.world is world and G.time_s >= 0
    check_cells(world, d, free, G)


@given(worlds(), st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=10))
def test_locate_finds_exactly_the_cells_covering_a_point(case, fractions):
    world, d, free = case
    G = abstract(world)
    polys = cell_polygons(G)
    x0, y0, x1, y1 = free.bounds
    cells = G.cells
    for fx, fy in fractions:
        p = (x0 + fx * (x1 - x0), y0 + fy * (y1 - y0))
        got = locate(G, p, tol=1e-9)
        # Exactly the cells with A p <= b + tol, and every cell whose polygon covers p.
        assert got == [k for k, c in enumerate(cells) if np.all(c.A @ np.array(p) <= c.b + 1e-9)]
        assert {k for k, P in enumerate(polys) if P.distance(Point(p)) <= 1e-12} <= set(got)
        if free.distance(Point(p)) > 1e-6 * world.scale:
            assert locate(G, p, tol=0.0) == []
    assert locate(G, world.robot.p0) != []


def test_touching_and_overlapping_obstacles_and_a_hole_touching_the_shell():
    d = {
        "workspace": {"polygon": [[0, 0], [10, 0], [10, 10], [0, 10]], "holes": [[[0, 0], [2, 1], [1, 2]]]},
        "obstacles": [
            {"box": [[3, 5], [3, 5]]}, {"box": [[5, 7], [3, 5]]},  # share an edge
            {"box": [[4, 6], [4, 8]]},  # overlaps both
            {"box": [[7, 8], [5, 6]]},  # touches a corner only
            {"box": [[9, 12], [-1, 3]]},  # partly outside
            {"polygon": [[1, 6], [3, 6], [3, 9], [2, 7], [1, 9]]},  # non-convex
        ],
        "regions": {"a": {"box": [[0, 10], [8, 10]]}, "b": {"box": [[2, 9], [0, 3]]}},
        "robot": {"model": "single_integrator", "dt": 1, "x0": [1, 4], "u_max": 1},
    }
    world = World.from_dict(d)
    free = geometry(d["workspace"]).difference(shapely.union_all([geometry(o) for o in d["obstacles"]]))
    G = abstract(world)
    check_cells(world, d, free, G)


def check_coarse(world, G) -> None:
    """Per face with r reflex vertices and h holes, Hertel–Mehlhorn keeps at most 2r diagonals:
    at most 2r - h + 1 pieces (each kept diagonal is essential at a reflex end, each reflex
    vertex makes at most two essential)."""
    faces = free_faces(world)
    cells = G.cells
    for f in faces:
        inside = sum(1 for c in cells if f.polygon.covers(Point(c.center)))
        r, h = reflex_vertices(f.polygon), len(f.polygon.interiors)
        assert inside <= 2 * r - h + 1, (inside, r, h)


@given(worlds())
def test_cells_are_coarse(case):
    world, _, _ = case
    check_coarse(world, abstract(world))


def test_maze_family_is_coarse():
    for k in range(0, 6):
        world = World.from_dict(maze(k))
        G = abstract(world)
        check_coarse(world, G)
        assert nx.is_connected(G.to_networkx())


def test_cells_json_format():
    world = World.from_dict(maze(2))
    G = abstract(world)
    out = cells_to_json(G)
    assert out["stats"]["cells"] == len(G.cells) == len(out["cells"])
    assert out["stats"]["edges"] == len(G.edges)
    for entry in out["cells"]:
        c = G.cells[entry["id"]]
        assert np.allclose(entry["vertices"], c.vertices)
        assert np.allclose(entry["halfspaces"]["A"], c.A) and np.allclose(entry["halfspaces"]["b"], c.b)
        assert entry["labels"] == sorted(c.labels)
        assert entry["neighbors"] == sorted(G.neighbors(entry["id"]))


@pytest.mark.parametrize("seed", [0, 1])
def test_random_polygon_scenarios(seed):
    d = random_polygons(40, seed=seed)
    world = World.from_dict(d)
    free = geometry(d["workspace"]).difference(shapely.union_all([geometry(o) for o in d["obstacles"]]))
    G = abstract(world)
    check_cells(world, d, free, G)


def test_faces_are_label_pure_and_cover_the_free_space():
    d = random_polygons(10, seed=3)
    world = World.from_dict(d)
    faces = free_faces(world)
    free = geometry(d["workspace"]).difference(shapely.union_all([geometry(o) for o in d["obstacles"]]))
    assert abs(sum(f.polygon.area for f in faces) - free.area) <= 1e-9 * free.area


def test_nearly_coincident_regions_keep_cells_convex():
    # r1 is r0 turned by 1e-11 rad: their corners differ by ~1e-11, below the snapping
    # grid's debris width; the cell around them must still be convex (a chain of tiny
    # edges must not turn the corner at (1, 1) as if it were straight).
    t = 1e-11
    A = [[1.0, t], [-1.0, -t], [-t, 1.0], [t, -1.0]]
    d = {
        "workspace": {"box": [[0.0, 10.0], [0.0, 10.0]]},
        "regions": {"r0": {"box": [[-1.0, 1.0], [-1.0, 1.0]]}, "r1": {"halfspaces": {"A": A, "b": [1.0] * 4}}},
        "robot": {"model": "single_integrator", "dt": 1.0, "x0": [5.0, 5.0], "u_max": 1.0},
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        world = World.from_dict(d)
    G = abstract(world)
    for P in cell_polygons(G):
        assert abs(P.convex_hull.area - P.area) <= 1e-9 * P.area
    assert abs(sum(P.area for P in cell_polygons(G)) - 100.0) <= 1e-9 * 100.0


def test_cell_along_a_nearly_coincident_edge_lies_in_free_space():
    # Found by hypothesis: the triangle obstacle crosses the workspace's bottom-left edge at
    # (1.0119..., 1.5952...), an intersection point that snap rounding moves by ~3e-12, so the
    # cell below it runs along the workspace edge at that distance.  GEOS's floating overlay
    # then computed that cell's intersection with the free space as two points (area 0, so
    # "2 m² outside the free space"), although every point of the cell is free; the exact
    # outside area (rational arithmetic) is 2e-16.  The cells must cover this pocket exactly.
    s, c = 0.24740395925452294, 0.9689124217106447
    d = {
        "workspace": {"polygon": [[0.0, 2.0], [5.0, 0.0], [10.0, 2.0], [10.0, 8.0], [5.0, 10.0], [0.0, 8.0]]},
        "obstacles": [
            {"halfspaces": {"A": [[c, s], [-c, -s], [-s, c], [s, -c]],
                            "b": [9.066038115681161, -4.066038115681161, 6.483840332653347, -0.4838403326533478]}},
            {"box": [[5.5, 6.0], [0.0, 2.0]]},
            {"vertices": [[0.0, 2.0], [-2.0, 0.5], [3.5, 2.5]]},
        ],
        "regions": {},
        "robot": {"model": "single_integrator", "dt": 1.0, "x0": [1.4598776775075148, 5.0], "u_max": 1.0},
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        world = World.from_dict(d)
    free = geometry(d["workspace"]).difference(shapely.union_all([geometry(o) for o in d["obstacles"]]))
    G = abstract(world)
    check_cells(world, d, free, G)
    # The pocket between the workspace edge, the triangle and the rotated box is one cell.
    pocket = Polygon([(1.0119047619047619, 1.5952380952380953), (5.0, 0.0), (3.819930823486936, 1.4747528367317473)])
    hits = locate(G, pocket.centroid.coords[0])
    assert len(hits) == 1
    assert area_within(pocket, G.cells[hits[0]].vertices) >= pocket.area * (1 - 1e-9)


@given(st.lists(st.tuples(st.integers(0, 40), st.integers(0, 40)), min_size=3, max_size=8),
       st.lists(st.tuples(st.integers(0, 40), st.integers(0, 40)), min_size=3, max_size=8))
def test_area_within_agrees_with_overlay_on_generic_shapes(ring, hull):
    # The oracle itself, on shapes with integer coordinates (where GEOS's overlay is reliable):
    # a polygon, possibly non-convex, possibly with a hole, against a convex polygon.
    P = Polygon([(x / 4, y / 4) for x, y in ring])
    assume(P.is_valid and P.area > 0)
    P = P.difference(box(4.25, 4.25, 5.75, 5.75))  # a hole when the square is inside P
    K = shapely.MultiPoint([(x / 4, y / 4) for x, y in hull]).convex_hull
    assume(isinstance(K, Polygon) and K.area > 0)
    convex = np.asarray(shapely.geometry.polygon.orient(K, 1.0).exterior.coords)[:-1]
    assert abs(area_within(P, convex) - P.intersection(K).area) <= 1e-12 * max(P.area, 1.0)


# Found by hypothesis: a region (r2) that is an obstacle's polygon with one vertex moved ~1e-10 away, so its
# boundary runs a sliver's width off the obstacle's.  The cells on both sides of the dropped debris keep vertices
# from the two inputs (1.7e-10 apart) and are neighbours within the abstraction's tolerance; a kept sliver cell
# of r2 (area 6e-11) is convex within the rounding of its area.
_SLIVER_OBSTACLE = [[2.49972470911225, -0.01658960827377841], [2.3934749311526247, 0.3085084740399156],
                    [2.0515569299599656, 0.24462600633028203], [1.82337850073585, 0.3308018228451649],
                    [1.7680431793111744, 0.09325252455527402], [1.76236919911166, -0.07766339207867554],
                    [1.73577062323995, -0.42447948885310766], [2.0704387102250266, -0.4950135231504638],
                    [2.372147741856749, -0.33392522850321255]]
_SLIVER_REGION = [[2.49972470911225, -0.01658960827377841], [2.3934749311526247, 0.3085084740399156],
                  [2.0515569299599656, 0.24462600633028203], [1.8822523338239001, 0.2205345485634433],
                  [1.7680431792460718, 0.0932525243933377], [1.76236919911166, -0.07766339207867554],
                  [1.73577062323995, -0.42447948885310766], [2.0704387102250266, -0.4950135231504638],
                  [2.372147741856749, -0.33392522850321255]]


@pytest.mark.parametrize("scale", [1.0, 2.0])
def test_a_region_a_sliver_off_an_obstacle_is_decomposed_exactly(scale):
    square = {"halfspaces": {"A": [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]], "b": [1.0, 1.0, 1.0, 1.0]}}
    obstacle = (np.array(_SLIVER_OBSTACLE) * [1.0, scale]).tolist()
    region = (np.array(_SLIVER_REGION) * [1.0, scale]).tolist()
    d = {"workspace": {"box": [[0.0, 10.0], [0.0, 10.0]]},
         "obstacles": [{"box": [[0.0, 0.5], [0.0, 0.5]]}, square, {"polygon": obstacle}],
         "regions": {"r0": {"box": [[0.0, 0.5], [0.0, 0.5]]}, "r1": square, "r2": {"polygon": region}},
         "robot": {"model": "single_integrator", "dt": 1.0, "x0": [5.0, 5.5], "u_max": 1.0}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the regions lie (almost) inside obstacles
        world = World.from_dict(d)
    free = geometry(d["workspace"]).difference(shapely.union_all([geometry(o) for o in d["obstacles"]]))
    check_cells(world, d, free, abstract(world))
