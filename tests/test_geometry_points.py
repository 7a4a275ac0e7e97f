"""The many-point geometry questions (``Shape.contains_points``/``interior_points``, ``World.point_clashes``,
``World.labels_of_points``) give the one-point questions' answers, on random points and on points on and a
rounding error off the shapes' vertices and edges: polygons (with a hole, non-convex), boxes, convex polytopes,
2D and 3D, and the eroded label sets of a footprint."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlplan.world import World
from ltlplan.world.convex import row_products
from ltlplan.world.world import OUTSIDE

PLANAR = {
    "workspace": {"polygon": [[0, 0], [10, 0], [10, 6], [6, 6], [6, 10], [0, 10]]},
    "obstacles": [
        {"name": "block", "box": [[1, 2], [1, 3]]},
        {"name": "ring", "polygon": [[3, 1], [5, 1], [5, 4], [3, 4]], "holes": [[[3.5, 1.5], [3.5, 3.5], [4.5, 3.5], [4.5, 1.5]]]},
        {"name": "wedge", "vertices": [[6.1, 1], [9, 1.7], [7.3, 4.9]]},
        {"name": "slab", "halfspaces": {"A": [[1, 1], [-1, -1], [1, -1], [-1, 1]], "b": [12, -11, 1, 1]}},
        {"name": "overlap", "box": [[1.5, 2.5], [2.5, 3.5]]},
    ],
    "regions": {
        "room": {"box": [[0, 5], [5, 10]]},
        "ell": {"polygon": [[0.5, 4.5], [2.5, 4.5], [2.5, 5.5], [1.5, 5.5], [1.5, 7], [0.5, 7]]},
        "tri": {"vertices": [[2, 6], [5.5, 6.3], [3, 9.7]]},
        "inside_ring": {"box": [[3.6, 4.4], [1.6, 3.4]]},
    },
    "robot": {"model": "single_integrator", "dt": 1.0, "x0": [0.2, 0.2], "u_max": 1.0},
}

SPATIAL = {
    "workspace": {"box": [[0, 4], [0, 4], [0, 3]]},
    "obstacles": [
        {"name": "cube", "box": [[1, 2], [1, 2], [0, 1]]},
        {"name": "tetra", "vertices": [[2.5, 0.5, 0.5], [3.7, 0.9, 0.4], [3.1, 2.3, 0.6], [3.0, 1.2, 2.2]]},
    ],
    "regions": {"shelf": {"box": [[0, 4], [3, 4], [2, 3]]},
                "oct": {"vertices": [[1, 3, 1.5], [2, 3, 1.5], [1.5, 2.5, 1.5], [1.5, 3.5, 1.5], [1.5, 3, 1], [1.5, 3, 2]]}},
    "robot": {"model": "single_integrator", "dt": 1.0, "x0": [0.2, 0.2, 0.2], "u_max": 1.0},
}


def _world(doc, **robot) -> World:
    return World.from_dict({**doc, "robot": {**doc["robot"], **robot}}, source="points.json")


WORLDS = {"planar": _world(PLANAR), "spatial": _world(SPATIAL),
          "footprint": _world(PLANAR, half_widths=[0.3, 0.2], region_mode="footprint", x0=[0.5, 0.5])}


def _corners(world: World) -> np.ndarray:
    """Every vertex of every shape of ``world`` (the obstacles', the regions', the label sets' and the workspace's)."""
    shapes = [world.workspace] + [ob.shape for ob in world.obstacles] + list(world.regions.values())
    shapes += list(world.label_shapes.values())
    pts = []
    for shape in shapes:
        if hasattr(shape, "vertices"):
            pts.extend(shape.vertices)
        elif hasattr(shape, "geometry") and not shape.geometry.is_empty:
            import shapely

            pts.extend(shapely.get_coordinates(shape.geometry.boundary))
    return np.array(pts, dtype=float)


NUDGES = (0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6)


@st.composite
def points(draw, world: World) -> np.ndarray:
    """Up to 40 points: random ones in the workspace's box and ones on (or a nudge off) a vertex or an edge."""
    corners = _corners(world)
    lo, hi = world.workspace.bounds
    out = []
    for _ in range(draw(st.integers(1, 40))):
        how = draw(st.sampled_from(["random", "vertex", "edge"]))
        if how == "random":
            p = [draw(st.floats(float(a) - 0.5, float(b) + 0.5)) for a, b in zip(lo, hi)]
        else:
            i = draw(st.integers(0, len(corners) - 1))
            p = corners[i]
            if how == "edge":
                j = draw(st.integers(0, len(corners) - 1))
                s = draw(st.sampled_from([0.5, 0.25, 1 / 3, draw(st.floats(0, 1))]))
                p = (1 - s) * corners[i] + s * corners[j]
            p = np.asarray(p) + np.array([draw(st.sampled_from(NUDGES)) for _ in range(world.dim)])
        out.append(p)
    return np.array(out, dtype=float)


def _one_point_clash(world: World, p) -> int:
    """The clash code of p from the one-point questions (body_clash, and obstacle_hit for the obstacle's index)."""
    clash = world.body_clash(p)
    if clash is None:
        return -1
    if "outside" in clash:
        return OUTSIDE
    hit = world.obstacle_hit(p, p, tol=0.0)
    return [ob.name for ob in world.obstacles].index(hit)


@pytest.mark.parametrize("name", ["planar", "spatial"])
@given(data=st.data())
def test_point_clashes_are_body_clash_point_by_point(name, data):
    world = WORLDS[name]
    P = data.draw(points(world))
    assert world.point_clashes(P).tolist() == [_one_point_clash(world, p) for p in P]


@pytest.mark.parametrize("name", ["planar", "spatial", "footprint"])
@given(data=st.data())
def test_labels_of_points_are_labels_at_point_by_point(name, data):
    world = WORLDS[name]
    P = data.draw(points(world))
    names = sorted(world.regions)
    for tol in (0.0, 1e-9):
        table = world.labels_of_points(P, names, tol=tol)
        assert [set(np.array(names)[row]) for row in table] == [set(world.labels_at(p, tol=tol)) for p in P]


@pytest.mark.parametrize("name", ["planar", "spatial", "footprint"])
@given(data=st.data())
def test_every_shape_answers_for_many_points_as_for_one(name, data):
    world = WORLDS[name]
    P = data.draw(points(world))
    shapes = [world.workspace] + [ob.shape for ob in world.obstacles] + list(world.label_shapes.values())
    for shape in shapes:
        for tol in (0.0, 1e-9):
            assert shape.contains_points(P, tol=tol).tolist() == [shape.contains(p, tol=tol) for p in P]
        assert shape.interior_points(P).tolist() == [shape.meets_segment(p, p, tol=0.0) for p in P]


def test_the_footprint_world_has_eroded_and_empty_label_sets_and_refuses_point_clashes():
    world = WORLDS["footprint"]
    kinds = {shape.kind for shape in world.label_shapes.values()}
    assert "empty" in kinds or "planar" in kinds  # the eroded sets, not the file's shapes
    with pytest.raises(ValueError, match="point robot"):
        world.point_clashes(np.zeros((1, 2)))


def test_row_products_are_the_one_vector_products_bit_for_bit():
    rng = np.random.default_rng(0)
    for n, k in ((2, 6), (3, 8), (4, 4), (10, 10), (10, 2)):
        M = np.asfortranarray(rng.normal(size=(k, n)))  # the one-vector callers' matrices are C-ordered
        X = rng.normal(size=(500, n)) * 10
        assert np.array_equal(row_products(M, X), np.array([np.ascontiguousarray(M) @ x for x in X]))
