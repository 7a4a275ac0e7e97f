"""The team encoder's separation clauses against their definition, with free robots and with a fixed one.

The encoder writes the separation's clauses compactly (a fixed robot's cells are constants, side exclusions grouped
by one robot's cell, a long clause where that is shorter); here every model at a small bound is enumerated and
compared with the definition read off the geometry (docs/design-teams.md, "Separation as SAT choices"): at most
one side a step; a side only where the robots are near at one of its samples; a near sample needs a side; a side
the two cells cannot keep at a sample is excluded; two cells too close to hold both robots are excluded; two sides
of consecutive steps that the cells at their shared sample cannot keep at once are excluded.  Also the helpers
that make the team planner cheaper: the shared abstraction, the vectorised labels, the axis test of the verifier.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from benchmarks.scenarios.teams import scenario
from ltlplan.abstraction.graph import abstract
from ltlplan.discrete.team import TeamEncoder, cell_geometry, robot_graph
from ltlplan.errors import TimeLimitReached
from ltlplan.planner.team_runs import sample_labels, team_graphs
from ltlplan.spec import parse
from ltlplan.verify.team import apart_by_axis, closest_approach
from ltlplan.world import World
from tests.support.small_graphs import paths
from tests.test_team_joint import _box

#: Five box cells: 0 and 1 side by side, 2 above 1, 3 to the right, 4 small above 3 (two robots never fit in it);
#: d = 1.
BOXES = [((0, 0), (1, 0.8)), ((1, 0), (3, 0.8)), ((1.2, 0.8), (2, 2.5)), ((3.5, 0), (4, 1)), ((3.6, 1), (3.9, 1.3))]
ADJACENCY = [[1], [0, 2, 3], [1], [1, 4], [3]]
D = 1.0


def _geometry():
    cells = [_box(*b) for b in BOXES]
    vertices = [c[0] for c in cells]
    polytopes = [c[1] for c in cells]
    return cell_geometry(["x", "y"], {"x": vertices, "y": vertices}, D, 2, {"x": polytopes, "y": polytopes})


def _allowed(g, px, py, sides) -> bool:
    """Whether the cell paths and the side of every step (None: no side) meet the definition (module docstring)."""
    key = ("x", "y")
    near, table, apart, clash = g.near[key], g.sides[key], g.apart[key], g.clash.get(key, {})
    for t, k in enumerate(sides):
        pairs = [(px[s], py[s]) for s in (t, t + 1)]
        if k is not None and not any(ab in near for ab in pairs):
            return False
        for ab in pairs:
            if ab in near and k is None:
                return False
            if ab in apart:
                return False
            if k is not None and ab in table and k not in table[ab]:
                return False
        if t > 0 and sides[t - 1] is not None and k is not None and (sides[t - 1], k) in clash.get(pairs[0], ()):
            return False
    return True


def _brute_force(g, bound: int, fixed_y=None) -> set:
    out = set()
    starts_x, starts_y = [0, 3], [3]
    for px in paths(ADJACENCY, starts_x, bound):
        for py in ([tuple(fixed_y)] if fixed_y is not None else paths(ADJACENCY, starts_y, bound)):
            for loop in range(bound):
                if px[bound] != px[loop] or py[bound] != py[loop]:
                    continue
                for sides in itertools.product([None] + list(range(g.num_sides)), repeat=bound):
                    if _allowed(g, px, py, sides):
                        out.add((px, py, loop, sides))
    return out


def _models(enc: TeamEncoder, bound: int, num_sides: int) -> set:
    """Every model at ``bound``: cells, loop and the side (or None) of every step, each blocked exactly."""
    out = set()
    while (cand := enc.solve_team(bound)) is not None:
        sides = tuple(cand.sides.get(("x", "y", t)) for t in range(bound))
        out.add((cand.cells["x"], cand.cells["y"], cand.loop, sides))
        clause = [-enc.robot_cell_lit(n, t, c) for n, cs in cand.cells.items() for t, c in enumerate(cs)
                  if n not in enc.fixed]
        for t, k in enumerate(sides):
            lits = [enc.side_lit("x", "y", t, s) for s in range(num_sides)]
            clause += [-lits[k]] if k is not None else lits
        clause.append(-enc.loop_lit(bound, cand.loop))
        enc.add_clause(clause, bound=bound)
    return out


def _graphs():
    return {"x": robot_graph(ADJACENCY, [()] * 5, [0, 3]), "y": robot_graph(ADJACENCY, [()] * 5, [3])}


@pytest.mark.parametrize("bound", [1, 2])
def test_the_separation_clauses_of_free_robots_are_their_definition(bound):
    g = _geometry()
    assert g.apart[("x", "y")] and g.clash[("x", "y")]  # every kind of clause is exercised
    with TeamEncoder(_graphs(), parse("true"), geometry=g) as enc:
        assert _models(enc, bound, g.num_sides) == _brute_force(g, bound)


@pytest.mark.parametrize("path", [(3, 1, 1), (3, 4, 4), (3, 1, 0)])
def test_a_fixed_robot_is_constants_and_its_clauses_are_the_definition(path):
    """y fixed to ``path``: the models are exactly the definition's with y on that path, and y has no variables."""
    g = _geometry()
    with TeamEncoder(_graphs(), parse("true"), geometry=g, fixed={"y": lambda s: path[min(s, len(path) - 1)]}) as enc:
        got = _models(enc, 2, g.num_sides)
        assert {abs(enc.robot_cell_lit("y", t, c)) for t in range(3) for c in range(5)} == {enc.top}
    assert got == _brute_force(g, 2, fixed_y=path)


def test_the_encoder_stops_building_at_its_deadline():
    g = _geometry()
    with pytest.raises(TimeLimitReached):
        TeamEncoder(_graphs(), parse("G F true"), geometry=g, deadline=0.0).solve_team(3)


def test_point_robots_share_one_abstraction_with_their_own_view():
    world = World.from_dict(scenario("corners", 4, 0.5).world)
    graphs = team_graphs(world)
    own = abstract(world.view("r2"))
    assert len({id(g.cells) for g in graphs.values()}) == 1
    assert graphs["r2"].world.robot == world.robots["r2"]
    assert [(c.A.tolist(), c.b.tolist()) for c in graphs["r2"].cells] == [(c.A.tolist(), c.b.tolist()) for c in own.cells]
    assert graphs["r2"].edges == own.edges


def test_the_vectorised_labels_are_labels_at():
    world = World.from_dict(scenario("swap", 4, 0.5).world)
    robot = world.robots["r0"]
    rng = np.random.default_rng(3)
    lo, hi = world.workspace.bounds
    X = np.zeros((300, 4))
    X[:, :2] = rng.uniform(lo, hi, size=(300, 2))
    X[:50, :2] = np.round(X[:50, :2] * 2) / 2  # on region boundaries too
    assert sample_labels(world, robot, X) == tuple(world.labels_at(x[:2]) for x in X)


def test_the_axis_test_only_clears_pieces_that_are_apart():
    rng = np.random.default_rng(11)
    cleared = 0
    for _ in range(2000):
        a, b = rng.uniform(-2, 2, size=(3, 2)), rng.uniform(-2, 2, size=(rng.choice([2, 3]), 2))
        if apart_by_axis(a, b, 0.8):
            cleared += 1
            assert closest_approach(a, b)[0] >= 0.8 - 1e-12
    assert cleared > 100


def test_the_pieces_product_gives_nothing_past_its_deadline():
    from ltlplan.planner.team_proof import product
    from tests.test_team_proof import _pieces, _small_world

    starts = (np.array([0.5, 0.5]), np.array([3.5, 2.5]))
    world = _small_world(4.0, 3.0, (1.0, 2.5, 1.5), 0.8, starts)
    pieces = {"alice": _pieces(world, "alice", starts[0]), "bob": _pieces(world, "bob", starts[1])}
    assert product(world, pieces, deadline=0.0) is None
    assert product(world, pieces).kept.any()
