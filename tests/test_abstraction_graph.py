"""The CellGraph type: point location against the exact cell geometry, the networkx form, immutability."""

from __future__ import annotations

import dataclasses

import networkx as nx
import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from ltlplan.abstraction import Cell, CellGraph, abstract, locate
from ltlplan.world import World

#: A room with an obstacle and two regions touching at a corner: cells meet at
#: corners where three or more of them touch, and along label boundaries.
ROOM = {
    "workspace": {"box": [[0.0, 10.0], [0.0, 8.0]]},
    "obstacles": [{"box": [[6.0, 7.0], [1.0, 5.0]]}],
    "regions": {"a": {"box": [[1.0, 4.0], [1.0, 4.0]]}, "b": {"box": [[4.0, 6.0], [4.0, 7.0]]}},
    "robot": {"model": "single_integrator", "dt": 1.0, "x0": [0.5, 0.5], "u_max": 1.0},
}

BOX3D = {
    "workspace": {"box": [[0.0, 4.0], [0.0, 4.0], [0.0, 4.0]]},
    "obstacles": [{"box": [[1.0, 2.0], [1.0, 2.0], [0.0, 2.0]]}],
    "regions": {"goal": {"box": [[3.0, 4.0], [3.0, 4.0], [3.0, 4.0]]}},
    "robot": {"model": "single_integrator", "dt": 1.0, "x0": [0.5, 0.5, 0.5], "u_max": 1.0},
}


@pytest.fixture(scope="module")
def room():
    world = World.from_dict(ROOM)
    return world, abstract(world)


def test_abstract_returns_a_cell_graph_of_the_world(room):
    world, g = room
    assert isinstance(g, CellGraph) and g.world is world and g.time_s >= 0
    assert len(g) == len(g.cells) > 1 and [c.id for c in g.cells] == list(range(len(g)))
    assert g.labels == tuple(c.labels for c in g.cells)
    assert {"a"} in g.labels and {"b"} in g.labels and frozenset() in g.labels
    assert all(i < j for i, j in g.edges) and len(set(g.edges)) == len(g.edges)
    for i in range(len(g)):  # neighbours are exactly the edges' other ends, in edge order
        assert g.neighbors(i) == tuple(j if k == i else k for k, j in g.edges if i in (k, j))


def exact_holders(g: CellGraph, p) -> set[int]:
    """The cells whose polygon contains p (shapely, exact up to its own rounding)."""
    return {c.id for c in g.cells if Polygon(c.vertices).distance(Point(p)) <= 1e-12}


def test_locate_on_corners_and_shared_boundaries_matches_the_geometry(room):
    _, g = room
    points = [v for c in g.cells for v in c.vertices]  # every cell corner
    points += [facet.mean(axis=0) for facet in g.facets]  # a point inside every shared boundary piece
    corners_shared_by_three = 0
    for p in points:
        got = locate(g, p)
        assert got == g.locate(p) == sorted(got)
        exact = exact_holders(g, p)
        assert exact <= set(got), (p, exact, got)
        for i in got:  # nothing far away: within tol of the polygon (unit rows, convex cells)
            assert Polygon(g.cells[i].vertices).distance(Point(p)) <= 1e-6
        corners_shared_by_three += len(exact) >= 3
    assert corners_shared_by_three > 0  # the room does have corners where several cells meet
    for (i, j), facet in zip(g.edges, g.facets):
        assert {i, j} <= set(g.locate(facet.mean(axis=0)))


def test_locate_inside_outside_and_with_tolerance(room):
    world, g = room
    for c in g.cells:
        assert g.locate(c.center, tol=0.0) == [c.id]  # an interior point: that cell only
    assert g.locate((6.5, 3.0)) == []  # inside the obstacle
    assert g.locate((-1e-6, 4.0)) == []  # just outside the workspace
    assert g.locate((-1e-6, 4.0), tol=1e-5) != []  # ... but within a larger tolerance
    assert g.locate(world.robot.p0) == [c.id for c in g.cells if c.contains(world.robot.p0)]


def test_to_networkx_is_the_graph_the_abstraction_used_to_return(room):
    world, g = room
    G = g.to_networkx()
    assert isinstance(G, nx.Graph) and G.graph["world"] is world and G.graph["time_s"] == g.time_s
    assert list(G.nodes) == list(range(len(g)))
    assert all(G.nodes[i]["cell"] is g.cells[i] for i in G.nodes)
    assert G.number_of_edges() == len(g.edges)
    for (i, j), facet, measure in zip(g.edges, g.facets, g.measures):
        assert G.edges[i, j]["measure"] == measure and G.edges[i, j]["facet"] is facet
    assert all(tuple(G.neighbors(i)) == g.neighbors(i) for i in G.nodes)
    assert nx.is_connected(G)


def test_networkx_round_trip(room):
    _, g = room
    back = CellGraph.from_networkx(g.to_networkx())
    assert back.cells == g.cells and back.edges == g.edges and back.adjacency == g.adjacency
    assert back.measures == g.measures and back.world is g.world and back.time_s == g.time_s
    assert all(np.array_equal(a, b) for a, b in zip(back.facets, g.facets))


def test_a_3d_cell_graph_locates_and_round_trips():
    world = World.from_dict(BOX3D)
    g = abstract(world)
    assert g.world is world and all(len(f) >= 3 and m > 0 for f, m in zip(g.facets, g.measures))
    for c in g.cells:
        assert c.id in g.locate(c.center) and all(c.id in g.locate(v) for v in c.vertices)
    assert g.locate((1.5, 1.5, 1.0)) == []  # inside the obstacle
    back = CellGraph.from_networkx(g.to_networkx())
    # networkx keeps each node's neighbour order, not one order of all edges: those orders come back
    assert back.adjacency == g.adjacency and set(back.edges) == set(g.edges)
    data = dict(zip(g.edges, zip(g.facets, g.measures)))
    assert all(np.array_equal(f, data[e][0]) and m == data[e][1] for e, f, m in zip(back.edges, back.facets, back.measures))


def test_a_cell_graph_is_immutable(room):
    _, g = room
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.cells = ()
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.edges = ()
    assert all(isinstance(x, tuple) for x in (g.cells, g.edges, g.facets, g.measures, g.adjacency))
    assert all(isinstance(a, tuple) for a in g.adjacency) and all(isinstance(e, tuple) for e in g.edges)
    with pytest.raises(ValueError):
        g.facets[0][0, 0] = 1.0  # read-only arrays
    with pytest.raises(ValueError):
        g.cells[0].A[0, 0] = 1.0
    got = g.locate(g.cells[0].center)
    got.append(99)  # a fresh list each call: nothing inside changes
    assert g.locate(g.cells[0].center) == [0]


def test_an_inconsistent_cell_graph_is_refused(room):
    _, g = room
    f, m = g.facets, g.measures
    with pytest.raises(ValueError, match="id"):
        CellGraph(g.cells[1:], (), (), ())
    with pytest.raises(ValueError, match="pair i < j"):
        CellGraph(g.cells, ((1, 0),), f[:1], m[:1])
    with pytest.raises(ValueError, match="pair i < j"):
        CellGraph(g.cells, ((0, len(g)),), f[:1], m[:1])
    with pytest.raises(ValueError, match="twice"):
        CellGraph(g.cells, (g.edges[0], g.edges[0]), f[:2], m[:2])
    with pytest.raises(ValueError, match="facets"):
        CellGraph(g.cells, g.edges, f[:-1], m)
    with pytest.raises(TypeError):
        CellGraph((object(),), (), (), ())


def test_cells_given_by_hand():
    square = Cell(id=0, A=[[1, 0], [-1, 0], [0, 1], [0, -1]], b=[1, 0, 1, 0],
                  vertices=[[0, 0], [1, 0], [1, 1], [0, 1]], labels=frozenset({"a"}))
    right = Cell(id=1, A=[[1, 0], [-1, 0], [0, 1], [0, -1]], b=[2, -1, 1, 0],
                 vertices=[[1, 0], [2, 0], [2, 1], [1, 1]], labels=frozenset())
    g = CellGraph((square, right), ((0, 1),), ([[1, 0], [1, 1]],), (1,))
    assert g.world is None and g.neighbors(0) == (1,) and g.neighbors(1) == (0,)
    assert g.locate((1.0, 0.5)) == [0, 1] and g.locate((0.5, 0.5)) == [0] and g.locate((1.0, 1.0)) == [0, 1]
    assert g.locate((2.0 + 1e-6, 0.5)) == []
    assert g.measures == (1.0,) and not g.facets[0].flags.writeable
    empty = CellGraph((), (), (), ())
    assert len(empty) == 0 and empty.locate((0.0, 0.0)) == [] and empty.to_networkx().number_of_nodes() == 0
