"""The exact-geometry predicates of a world (used by the plan verifier) and the world's JSON round trip."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

from benchmarks.scenarios import boxes_3d, maze, random_polygons
from ltlplan.world import World

WORLD2 = {
    "workspace": {"polygon": [[0, 0], [20, 0], [20, 20], [0, 20]], "holes": [[[16, 16], [18, 16], [18, 18], [16, 18]]]},
    "obstacles": [
        {"name": "block", "box": [[2, 4], [2, 4]]},
        {"name": "cee", "polygon": [[6, 2], [10, 2], [10, 3], [7, 3], [7, 5], [10, 5], [10, 6], [6, 6]]},
        {"name": "diamond", "halfspaces": {"A": [[1, 1], [-1, 1], [-1, -1], [1, -1]], "b": [26, 2, -22, 2]}},
        {"name": "tri", "vertices": [[2, 10], [6, 10], [4, 13]]},
    ],
    "regions": {"home": {"box": [[0, 2], [0, 2]]}, "big": {"box": [[0, 10], [0, 10]]}},
    "robot": {"model": "single_integrator", "dt": 1.0, "x0": [1, 1], "u_max": 1.0},
}


@pytest.fixture(scope="module")
def w2() -> World:
    return World.from_dict(WORLD2, source="w2.json")


def test_world_fields(w2):
    assert w2.dim == 2 and w2.source == "w2.json"
    assert [o.name for o in w2.obstacles] == ["block", "cee", "diamond", "tri"]
    assert list(w2.regions) == ["home", "big"]
    with pytest.raises(TypeError):
        w2.regions["x"] = None  # read-only mapping
    d = copy.deepcopy(WORLD2)
    del d["obstacles"][1]["name"]
    assert World.from_dict(d).obstacles[1].name == "obstacles[1]"


def test_in_workspace(w2):
    assert w2.in_workspace([0, 0]) and w2.in_workspace([20, 10]) and w2.in_workspace([10, 10])
    assert not w2.in_workspace([17, 17])  # in the hole
    assert w2.in_workspace([16, 17])  # on the hole's boundary (closed)
    assert not w2.in_workspace([20.1, 5])
    assert w2.in_workspace([20 + 5e-10, 5]) and not w2.in_workspace([20 + 5e-10, 5], tol=0.0)


@pytest.mark.parametrize("p, q, hit", [
    ((0, 3), (5, 3), "block"),  # straight through
    ((3, 3), (3, 3), "block"),  # a point inside
    ((4, 3), (4, 3), None),  # a point on the boundary
    ((1, 1), (3, 3), "block"),  # ends inside
    ((0, 2), (6, 2), None),  # runs along the bottom edge
    ((1, 5), (5, 1), "block"),  # the diagonal x + y = 6 crosses the block
    ((3, 5), (5, 3), None),  # x + y = 8 only touches the corner (4, 4)
    ((8, 4), (9.5, 4), None),  # inside the C's notch
    ((8, 4), (8, 2.5), "cee"),  # into the C's lower arm
    ((10, 2), (10, 6), None),  # across the C's mouth: boundary, free, boundary
    ((12, 12), (12, 12), "diamond"),
    ((12, 10), (14, 12), None),  # along the diamond's edge x - y = 2
    ((2, 10), (6, 10), None),  # along the triangle's base
    ((4, 9), (4, 14), "tri"),
])
def test_obstacle_hit(w2, p, q, hit):
    assert w2.obstacle_hit(p, q, tol=0.0) == hit
    assert w2.obstacle_hit(q, p, tol=0.0) == hit


def test_tolerance_shrinks_obstacles(w2):
    assert w2.obstacle_hit((0, 2 + 1e-10), (6, 2 + 1e-10), tol=1e-9) is None
    assert w2.obstacle_hit((0, 2 + 1e-10), (6, 2 + 1e-10), tol=0.0) == "block"
    assert w2.obstacle_hit((0, 2.001), (6, 2.001), tol=1e-9) == "block"
    assert w2.obstacle_hit((8, 3 - 1e-10), (9, 3 - 1e-10), tol=1e-9) is None
    assert w2.obstacle_hit((8, 3 - 1e-3), (9, 3 - 1e-3), tol=1e-9) == "cee"


def test_labels_at(w2):
    assert w2.labels_at([1, 1]) == {"home", "big"}
    assert w2.labels_at([2, 2]) == {"home", "big"}  # closed regions
    assert w2.labels_at([2 + 5e-10, 1]) == {"home", "big"}
    assert w2.labels_at([2 + 5e-10, 1], tol=0.0) == {"big"}
    assert w2.labels_at([15, 15]) == frozenset()


def test_3d_predicates():
    d = {
        "workspace": {"box": [[0, 10]] * 3},
        "obstacles": [{"name": "pillar", "box": [[4, 6], [4, 6], [0, 10]]},
                      {"name": "tet", "vertices": [[1, 1, 1], [3, 1, 1], [1, 3, 1], [1, 1, 3]]},
                      {"name": "slab", "halfspaces": {"A": [[0, 0, 1], [0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]],
                                                      "b": [9, -8, 3, 0, 10, -8]}}],
        "regions": {"goal": {"box": [[8, 9], [8, 9], [8, 9]]}},
        "robot": {"model": "double_integrator", "dt": 1, "x0": [9, 1, 1, 0, 0, 0], "u_max": 1},
    }
    w = World.from_dict(d)
    assert w.obstacle_hit([0, 5, 5], [10, 5, 5]) == "pillar"
    assert w.obstacle_hit([0, 4, 5], [10, 4, 5]) is None  # along a face
    assert w.obstacle_hit([1.2, 1.2, 1.2], [1.2, 1.2, 1.2]) == "tet"
    assert w.obstacle_hit([3, 1, 1], [1, 3, 1]) is None  # along an edge of the tetrahedron
    assert w.obstacle_hit([1, 9, 8.5], [2, 9, 8.5]) == "slab"
    assert w.labels_at([8.5, 8.5, 9]) == {"goal"}
    assert w.in_workspace([10, 10, 10]) and not w.in_workspace([10, 10, 10.1])


def interior_oracle(poly: Polygon, p, q) -> bool:
    """Whether the closed segment pq meets the open interior of poly: cut pq at its boundary crossings,
    and test the end points and the middle of every piece for strict containment."""
    seg = LineString([p, q])
    ts = {0.0, 1.0}
    for g in shapely.get_parts(seg.intersection(poly.boundary)):
        for c in shapely.get_coordinates(g):
            ts.add(seg.project(Point(c), normalized=True))
    ts = sorted(ts)
    probes = ts + [(a + b) / 2 for a, b in zip(ts, ts[1:])]
    return any(poly.contains_properly(seg.interpolate(t, normalized=True)) for t in probes)


grid = st.integers(0, 20).map(float)


@st.composite
def star(draw):
    n = draw(st.integers(3, 8))
    step = 2 * math.pi / n
    pts = [[round(10 + draw(st.floats(1, 8)) * math.cos(step * k)), round(10 + draw(st.floats(1, 8)) * math.sin(step * k))]
           for k in range(n)]
    poly = Polygon(pts)
    assume(poly.is_valid and poly.area > 1 and len({tuple(p) for p in pts}) == n)
    return pts


@given(star(), st.tuples(grid, grid), st.tuples(grid, grid))
def test_obstacle_hit_matches_an_independent_oracle(pts, p, q):
    d = {"workspace": {"box": [[-1, 21], [-1, 21]]}, "obstacles": [{"polygon": pts}, {"vertices": pts}],
         "robot": {"model": "single_integrator", "dt": 1, "x0": [-0.5, -0.5], "u_max": 1}}
    w = World.from_dict(d)
    poly, hull = Polygon(pts), Polygon(pts).convex_hull
    assert (w.obstacles[0].shape.meets_segment(p, q, tol=0.0)) == interior_oracle(poly, p, q)
    assert (w.obstacles[1].shape.meets_segment(p, q, tol=0.0)) == interior_oracle(hull, p, q)


@pytest.mark.parametrize("d", [WORLD2, maze(3), maze(2, model="unicycle"), random_polygons(12, seed=4), boxes_3d(6, seed=2)],
                         ids=["shapes", "maze", "unicycle", "polygons", "boxes"])
def test_to_dict_round_trips(d):
    w = World.from_dict(d)
    again = World.from_dict(w.to_dict())
    assert again.to_dict() == w.to_dict()
    assert np.array_equal(again.robot.A, w.robot.A) and np.array_equal(again.robot.x0, w.robot.x0)
    assert [o.name for o in again.obstacles] == [o.name for o in w.obstacles]
    for a, b in zip(again.obstacles, w.obstacles):
        assert a.kind == b.kind
        assert math.isclose(a.shape.measure, b.shape.measure)
    assert list(again.regions) == list(w.regions)
