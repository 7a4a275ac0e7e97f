"""Other witnesses: the transformed graphs' runs, against brute-force enumeration of the cell graph's runs."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ltlplan
from ltlplan.abstraction.cells import Cell
from ltlplan.planner.timing import collapse
from ltlplan.planner.witnesses import avoiding_graph, prefixed_graph, touching
from ltlplan.world.world import World


@st.composite
def graphs(draw, max_n=6):
    n = draw(st.integers(2, max_n))
    edges = draw(st.sets(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda e: e[0] < e[1]),
                         min_size=1))
    adjacency = [sorted({j for i, j in edges if i == c} | {i for i, j in edges if j == c}) for c in range(n)]
    return adjacency, [frozenset({f"p{c % 2}"}) for c in range(n)]


def _paths(adjacency, starts, length):
    """Every node sequence of ``length`` moves (a stay is a move to the same node) from ``starts``."""
    frontier = [[s] for s in starts]
    for _ in range(length):
        frontier = [p + [v] for p in frontier for v in (*adjacency[p[-1]], p[-1])]
    return frontier


def _passes(cells):
    """The moves p -> c -> n between distinct cells of a cell sequence (stays in between ignored)."""
    v = collapse(cells)[0]
    return set(zip(v, v[1:], v[2:]))


@settings(max_examples=40, deadline=None)
@given(graphs(), st.data())
def test_runs_of_the_prefixed_graph_are_runs_of_the_graph_that_start_with_the_visits(graph, data):
    adjacency, labels = graph
    walk = [data.draw(st.integers(0, len(adjacency) - 1))]
    for _ in range(data.draw(st.integers(0, 3))):
        if adjacency[walk[-1]]:
            walk.append(data.draw(st.sampled_from(adjacency[walk[-1]])))
    visits = tuple(walk)  # one visit too: the run starts in that cell
    adj, labs, starts, cell_of = prefixed_graph(adjacency, labels, visits)
    assert len(adj) == len(labs) == len(cell_of) and len(starts) == 1
    assert all(labs[u] == labels[cell_of[u]] for u in range(len(adj)))
    for length in range(1, 6):
        for p in _paths(adj, starts, length):
            cells = [int(cell_of[u]) for u in p]
            assert all(b == a or b in adjacency[a] for a, b in itertools.pairwise(cells))
            seen = collapse(cells)[0]
            k = min(len(seen), len(visits))
            assert seen[:k] == visits[:k]  # a prefix of the visits, then free
            if any(u < len(adjacency) for u in p):  # left the copies: every visit was made
                assert seen[:len(visits)] == visits


@settings(max_examples=40, deadline=None)
@given(graphs(max_n=5), st.data())
def test_the_avoiding_graph_has_exactly_the_runs_without_the_banned_passes(graph, data):
    """Sound (no run of it makes a banned pass) and complete (every such run of the cell graph is one of it)."""
    adjacency, labels = graph
    n = len(adjacency)
    triples = [(p, c, q) for c in range(n) for p in adjacency[c] for q in adjacency[c]]
    banned = set(data.draw(st.lists(st.sampled_from(triples), max_size=4))) if triples else set()
    initial = data.draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=2, unique=True))
    adj, labs, starts, cell_of = avoiding_graph(adjacency, labels, initial, banned)
    assert all(labs[u] == labels[cell_of[u]] for u in range(len(adj)))
    for length in range(0, 5):
        mine = {tuple(int(cell_of[u]) for u in p) for p in _paths(adj, starts, length)}
        theirs = {tuple(p) for p in _paths(adjacency, initial, length) if not _passes(p) & banned}
        assert mine == theirs


def _box(lo, hi, id=0):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d = len(lo)
    A = np.vstack([np.eye(d), -np.eye(d)])
    b = np.concatenate([hi, -lo])
    corners = np.array(list(itertools.product(*zip(lo, hi))))
    return Cell(id=id, A=A, b=b, vertices=corners, labels=frozenset())


@pytest.mark.parametrize("other, meets", [
    (([1, 0], [2, 1]), True),        # a shared edge
    (([1, 1], [2, 2]), True),        # a shared corner
    (([1.5, 0], [2, 1]), False),     # apart
    (([0.5, 0.5], [0.8, 0.8]), True),  # inside
])
def test_touching_cells(other, meets):
    a = _box([0, 0], [1, 1])
    assert touching(a, _box(*other, id=1), 1e-9) is meets
    assert touching(_box(*other, id=1), a, 1e-9) is meets


FAINEKOS = {  # robustness sweep 2: four targets, a rotated obstacle and hazard, a single integrator at dt 0.25
    "workspace": {"box": [[0, 10], [0, 10]]},
    "obstacles": [{"vertices": [[4.633974596215562, 3.633974596215561], [6.366025403784438, 4.633974596215562],
                                [5.366025403784438, 6.366025403784438], [3.6339745962155616, 5.366025403784438]]},
                  {"box": [[0, 2], [4, 5]]}],
    "regions": {"p1": {"box": [[0.5, 2], [7.5, 9.5]]}, "p2": {"box": [[8, 9.5], [8, 9.5]]},
                "p3": {"box": [[8, 9.5], [0.5, 2]]}, "p4": {"box": [[3.5, 5], [0.5, 1.5]]},
                "haz": {"halfspaces": {"A": [[0.9396926207859084, -0.3420201433256687],
                                             [-0.9396926207859084, 0.3420201433256687],
                                             [0.3420201433256687, 0.9396926207859084],
                                             [-0.3420201433256687, -0.9396926207859084]],
                                       "b": [5.959767772198684, -4.459767772198684, 6.552911486423315,
                                             -5.752911486423314]}}},
    "robot": {"model": "single_integrator", "dt": 0.25, "x0": [3, 8], "u_max": 1.0},
}


@pytest.mark.parametrize("spec", ["G F p2 & G F p3 & G (p2 -> X !p2)", "G (p2 -> X (!p2 U p3)) & G F p2"])
def test_a_region_to_stay_in_for_one_sample_is_touched_not_crossed(spec):
    """p2 is 1.5 m wide; the robot moves 0.25 m a sample.  The witness crossed it (unknown at 20 s and 90 s)."""
    plan = ltlplan.plan(World.from_dict(FAINEKOS), spec, timeout=60)
    assert plan.status == "sat"
    word = [set(lab) for lab in plan.labels]
    assert all(not ("p2" in a and "p2" in b) for a, b in itertools.pairwise(word))  # never two samples in p2


#: A start on o0's top face at 1.6 m/s with a position bound x <= 3.069 (from the refutation sweep): the product's
#: witness goes round o0's right side, wholly beyond the bound, and the timing search failed on it for 4 s.
BOUNDED = {"workspace": {"box": [[0.0, 4.9], [0.0, 8.8]]}, "obstacles": [{"name": "o0", "box": [[2.512, 3.775], [3.826, 5.84]]}],
           "regions": {"goal": {"box": [[1.285, 3.001], [0.034, 2.461]]}, "a": {"box": [[2.547, 4.495], [3.703, 5.946]]},
                       "b": {"box": [[0.162, 2.368], [1.689, 4.035]]}, "bad": {"box": [[0.067, 4.842], [7.206, 7.24]]}},
           "robot": {"model": "double_integrator", "dt": 0.25, "x0": [3.069, 5.84, -1.409, 0.835], "u_max": 2.0,
                     "state_bounds": [[None, 3.069], [None, None], [None, None], [None, None]]}}


@settings(max_examples=60, deadline=None)
@given(st.floats(-1, 6), st.floats(-1, 6), st.floats(0, 5), st.floats(0, 5))
def test_beyond_bounds_are_the_cells_no_point_within_the_bounds_can_lie_in(x0, y0, w, h):
    from types import SimpleNamespace

    from ltlplan.planner.witnesses import beyond_bounds

    cell = Cell(0, A=np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]]), b=np.array([x0 + w, -x0, y0 + h, -y0]),
                vertices=np.array([[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]]), labels=frozenset())
    robot = SimpleNamespace(position=(0, 1), state_bounds=np.array([[-np.inf, 2.0], [1.0, np.inf], [-1, 1], [-1, 1]]))
    meets = x0 <= 2.0 + 1e-9 and y0 + h >= 1.0 - 1e-9  # the box [x0, x0+w] x [y0, y0+h] meets x <= 2, y >= 1
    assert (0 in beyond_bounds([cell], robot, tol=1e-9)) == (not meets)


def test_a_witness_within_the_position_bounds_is_timed_first():
    from ltlplan.planner.witnesses import beyond_bounds
    from ltlplan.verify import verify_plan

    world = World.from_dict(BOUNDED)
    graph = ltlplan.abstract(world)
    beyond = beyond_bounds(graph.cells, world.robot, tol=1e-9)
    assert beyond and all(np.all(graph.cells[c].vertices[:, 0] > 3.069) for c in beyond)
    from tests.test_planner_braking import context
    from ltlplan.planner import sources

    ctx, state = context(world, "F goal")
    product = sources.witness(ctx, state)
    assert beyond.intersection(product.cells)  # round o0's right side
    bounded = sources.BoundedWitness().find(ctx, state, product)
    assert bounded is not None and not beyond.intersection(bounded.witness.cells)
    assert sources.BoundedWitness().find(ctx, state, bounded.witness) is None  # nothing to avoid: no new witness
    result = ltlplan.plan(world, "F goal", timeout=30)
    assert result.status == "sat" and verify_plan(result, world, "F goal").ok
