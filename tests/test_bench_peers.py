"""Tests of the benchmark peers: the one-shot MILP and the OMPL planners.

The worlds are grids of unit squares with some squares blocked; the free squares
are an exact convex partition of the free space, so the cell graph is built
here by hand (4-neighbours), independently of ltlplan's abstraction.  Oracles:

* geometry — shapely, on the obstacle boxes, for every sample and segment;
* the MILP's optimal bound — an exhaustive search over cell walks, one LP per
  walk prefix, in which the segment set of a step between two edge-sharing
  squares is their union (a 2x1 rectangle), derived from the grid, not from the
  cells' half-spaces.
"""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from shapely.geometry import LineString, Point, box

from ltlplan.abstraction import CellGraph
from ltlplan.abstraction.cells import Cell
from benchmarks.peers import check_reach, simulate, solve_milp
from benchmarks.peers.milp import default_margin
from ltlplan.world import World

# --------------------------------------------------------------------------
# Grid worlds


def grid_world(rows, cols, blocked, start, goal, *, model="single_integrator", dt=1.0, u_max=0.7, regions=None, x0=None):
    """A world of ``rows x cols`` unit squares, ``blocked`` ones as obstacles, the goal a free square.

    The robot starts at the centre of square ``start`` (at rest); squares are (row, col).
    """
    sq = lambda r, c: [[c, c + 1], [r, r + 1]]  # noqa: E731
    centre = [start[1] + 0.5, start[0] + 0.5]
    if x0 is None:
        x0 = centre if model == "single_integrator" else centre + [0.0, 0.0]
    d = {
        "workspace": {"box": [[0, cols], [0, rows]]},
        "obstacles": [{"name": f"b{r}{c}", "box": sq(r, c)} for r, c in sorted(blocked)],
        "regions": {"goal": {"box": sq(*goal)}, **(regions or {})},
        "robot": {"model": model, "dt": dt, "x0": x0, "u_max": u_max},
    }
    return World.from_dict(d)


def square_cell(k, r, c, labels):
    A = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
    b = np.array([c + 1.0, -c, r + 1.0, -r])
    V = np.array([[c, r], [c + 1, r], [c + 1, r + 1], [c, r + 1]], dtype=float)
    return Cell(k, A, b, V, frozenset(labels))


def grid_graph(rows, cols, blocked, world):
    """The free squares as cells (labels from the world's regions at the centre) and their 4-adjacency."""
    free = [(r, c) for r in range(rows) for c in range(cols) if (r, c) not in blocked]
    G = nx.Graph()
    index = {}
    for k, (r, c) in enumerate(free):
        labels = world.labels_at((c + 0.5, r + 0.5), tol=0.0)
        G.add_node(k, cell=square_cell(k, r, c, labels), square=(r, c))
        index[r, c] = k
    for (r, c), k in index.items():
        for dr, dc in ((0, 1), (1, 0)):
            if (r + dr, c + dc) in index:
                G.add_edge(k, index[r + dr, c + dc])
    return CellGraph.from_networkx(G)


def shapely_violation(world, blocked, states):
    """The first sample or segment meeting an obstacle's interior by more than 1e-7, by shapely."""
    robot = world.robot
    P = np.asarray(states)[:, list(robot.position)]
    obstacles = [box(c, r, c + 1, r + 1).buffer(-1e-7) for r, c in blocked]
    ws = box(0, 0, world.workspace.hi[0], world.workspace.hi[1]).buffer(1e-7)
    for t, p in enumerate(P):
        if not ws.covers(Point(p)) or any(o.intersects(Point(p)) for o in obstacles):
            return f"sample {t}"
    for t in range(len(P) - 1):
        seg = LineString([P[t], P[t + 1]])
        if any(o.intersects(seg) for o in obstacles):
            return f"segment {t}"
    return None


def assert_valid_run(world, blocked, res, goal_square):
    robot = world.robot
    X, U = res.states, res.inputs
    assert X.shape == (res.steps + 1, robot.n) and U.shape == (res.steps, robot.m)
    assert np.allclose(X[0], robot.x0)
    for t in range(res.steps):
        assert np.allclose(X[t + 1], robot.A @ X[t] + robot.B @ U[t], atol=1e-7)
    assert np.all(np.abs(U) <= robot.u_max * (1 + 1e-7))
    assert shapely_violation(world, blocked, X) is None
    r, c = goal_square
    assert box(c, r, c + 1, r + 1).buffer(1e-9).covers(Point(X[-1][list(robot.position)]))
    assert check_reach(world, X, U) is None


# --------------------------------------------------------------------------
# The brute-force oracle for the MILP's optimal bound


def walk_lp_feasible(world, squares, margin):
    """Whether some run visits the squares ``squares[0..K]`` in order, one per step (independent LP)."""
    robot = world.robot
    K = len(squares) - 1
    n, m = robot.n, robot.m
    nv = K * n + K * m  # x_1..x_K, u_0..u_{K-1}
    xs = lambda t: slice((t - 1) * n, t * n)  # noqa: E731
    us = lambda t: slice(K * n + t * m, K * n + (t + 1) * m)  # noqa: E731
    A_eq, b_eq, A_ub, b_ub = [], [], [], []
    for t in range(K):
        for k in range(n):
            row = np.zeros(nv)
            row[xs(t + 1)][k] = 1.0
            row[xs(t + 1).start + k] = 1.0
            rhs = 0.0
            if t == 0:
                rhs = float(robot.A[k] @ robot.x0)
            else:
                row[xs(t)] -= robot.A[k]
            row[us(t)] -= robot.B[k]
            A_eq.append(row)
            b_eq.append(rhs)

    def inside(t, lo, hi):
        for axis, idx in enumerate(robot.position):
            for sign, bound in ((1.0, hi[axis] - margin), (-1.0, -(lo[axis] + margin))):
                row = np.zeros(nv)
                row[xs(t).start + idx] = sign
                A_ub.append(row)
                b_ub.append(bound)

    for t in range(1, K + 1):
        r, c = squares[t]
        inside(t, (c, r), (c + 1, r + 1))
    for t in range(K):
        (r0, c0), (r1, c1) = squares[t], squares[t + 1]
        if (r0, c0) == (r1, c1):
            continue
        lo, hi = (min(c0, c1), min(r0, r1)), (max(c0, c1) + 1, max(r0, r1) + 1)
        if t >= 1:
            inside(t, lo, hi)
        inside(t + 1, lo, hi)
    if K == 0:
        return True
    res = linprog(
        np.zeros(nv),
        A_ub=np.array(A_ub),
        b_ub=np.array(b_ub),
        A_eq=np.array(A_eq),
        b_eq=np.array(b_eq),
        bounds=[(-robot.u_max, robot.u_max) if i >= K * n else (None, None) for i in range(nv)],
        method="highs",
    )
    return res.status == 0


def oracle_min_bound(world, rows, cols, blocked, start, goal, k_cap, margin):
    """The least K <= k_cap with a feasible walk start -> goal of K steps (exhaustive), or None."""
    free = {(r, c) for r in range(rows) for c in range(cols)} - set(blocked)
    H = nx.Graph()
    H.add_nodes_from(free)
    H.add_edges_from(((r, c), (r + dr, c + dc)) for r, c in free for dr, dc in ((0, 1), (1, 0)) if (r + dr, c + dc) in free)
    if goal not in nx.node_connected_component(H, start):
        return None
    to_goal = nx.single_source_shortest_path_length(H, goal)

    def extend(walk, K):
        if not walk_lp_feasible(world, walk, margin):
            return False  # a prefix that no run follows has no feasible extension
        if len(walk) == K + 1:
            return walk[-1] == goal
        left = K + 1 - len(walk)
        for nxt in [walk[-1], *H.neighbors(walk[-1])]:
            if to_goal[nxt] <= left - 1 and extend(walk + [nxt], K):
                return True
        return False

    for K in range(k_cap + 1):
        if extend([start], K):
            return K
    return None


@st.composite
def grids(draw):
    rows = draw(st.integers(2, 4))
    cols = draw(st.integers(2, 4))
    squares = list(itertools.product(range(rows), range(cols)))
    start, goal = draw(st.lists(st.sampled_from(squares), min_size=2, max_size=2, unique=True))
    blocked = draw(st.sets(st.sampled_from([s for s in squares if s not in (start, goal)]), max_size=len(squares) // 3))
    model = draw(st.sampled_from(["single_integrator", "double_integrator"]))
    u_max = draw(st.floats(0.35, 1.3)) if model == "single_integrator" else draw(st.floats(0.3, 0.9))
    return rows, cols, frozenset(blocked), start, goal, model, u_max


# --------------------------------------------------------------------------
# MILP


L_BLOCKED = frozenset({(1, 0), (1, 1), (1, 2), (2, 0), (2, 1), (2, 2)})  # an L corridor in a 3 x 4 grid


def test_milp_solves_an_l_corridor_with_a_verified_run():
    world = grid_world(3, 4, L_BLOCKED, (0, 0), (2, 3), model="double_integrator", u_max=0.6)
    res = solve_milp(world, grid_graph(3, 4, L_BLOCKED, world), time_limit=60)
    assert res.solved and res.info["status"] == "solved"
    assert_valid_run(world, L_BLOCKED, res, (2, 3))
    assert res.info["bound"] == res.steps >= res.info["lower_bound"]


def test_milp_reports_a_walled_in_goal_as_infeasible():
    blocked = frozenset({(0, 2), (1, 2), (2, 2), (2, 3)})  # goal (0, 3)... (1, 3) cut off by column 2 and (2, 3)
    world = grid_world(3, 4, blocked, (0, 0), (1, 3))
    res = solve_milp(world, grid_graph(3, 4, blocked, world), time_limit=30)
    assert not res.solved and res.info["status"] == "infeasible" and res.info["proof"] == "graph"
    assert res.states is None and res.steps is None


def test_milp_at_a_fixed_bound_below_the_optimum_is_infeasible_and_at_it_solves():
    world = grid_world(3, 4, L_BLOCKED, (0, 0), (2, 3), u_max=0.8)
    G = grid_graph(3, 4, L_BLOCKED, world)
    best = solve_milp(world, G, time_limit=60)
    assert best.solved
    below = solve_milp(world, G, time_limit=60, bound=best.steps - 1)
    assert not below.solved and below.info["status"] == "infeasible"
    at = solve_milp(world, G, time_limit=60, bound=best.steps)
    assert at.solved and at.steps == best.steps
    assert_valid_run(world, L_BLOCKED, at, (2, 3))


def test_milp_above_the_optimum_stops_at_the_first_goal_sample():
    world = grid_world(3, 4, L_BLOCKED, (0, 0), (2, 3), u_max=0.8)
    G = grid_graph(3, 4, L_BLOCKED, world)
    best = solve_milp(world, G, time_limit=60)
    res = solve_milp(world, G, time_limit=60, bound=best.steps + 3)
    assert res.solved and best.steps <= res.steps <= best.steps + 3 and res.info["bound"] == best.steps + 3
    assert_valid_run(world, L_BLOCKED, res, (2, 3))
    assert not any("goal" in world.labels_at(x, tol=1e-9) for x in res.states[:-1])


def test_milp_times_out_with_no_time():
    world = grid_world(3, 4, L_BLOCKED, (0, 0), (2, 3))
    res = solve_milp(world, grid_graph(3, 4, L_BLOCKED, world), time_limit=0.0)
    assert not res.solved and res.info["status"] == "timeout"


def test_milp_until_keeps_out_of_the_avoid_region_before_the_goal():
    # An open 3 x 3 room: the direct route along the bottom row crosses the square (0, 1), which is to be avoided.
    regions = {"hot": {"box": [[1, 2], [0, 1]]}}
    world = grid_world(3, 3, frozenset(), (0, 0), (0, 2), u_max=1.0, regions=regions)
    G = grid_graph(3, 3, frozenset(), world)
    free = solve_milp(world, G, time_limit=60)
    res = solve_milp(world, G, time_limit=60, avoid="hot")
    assert free.solved and res.solved
    assert check_reach(world, free.states, free.inputs, avoid="hot") is not None  # the free run does cross it
    assert check_reach(world, res.states, res.inputs, avoid="hot") is None
    assert_valid_run(world, frozenset(), res, (0, 2))
    assert free.steps == 2 and res.steps == 4  # around through the middle row: four cell changes


@settings(max_examples=30)
@given(grids())
def test_milp_optimal_bound_matches_exhaustive_walk_search(grid):
    rows, cols, blocked, start, goal, model, u_max = grid
    world = grid_world(rows, cols, blocked, start, goal, model=model, u_max=u_max)
    k_cap = 7
    G = grid_graph(rows, cols, blocked, world)
    expected = oracle_min_bound(world, rows, cols, blocked, start, goal, k_cap, default_margin(G))
    res = solve_milp(world, G, time_limit=120, max_bound=k_cap)
    if expected is None:
        assert not res.solved and res.info["status"] == "infeasible"
    else:
        assert res.solved and res.steps == expected, res.info
        assert_valid_run(world, blocked, res, goal)


def cube_cell(k, corner, labels=()):
    lo = np.array(corner, dtype=float)
    A = np.vstack([np.eye(3), -np.eye(3)])
    b = np.r_[lo + 1.0, -lo]
    V = np.array(list(itertools.product(*[(v, v + 1.0) for v in lo])))
    return Cell(k, A, b, V, frozenset(labels))


def test_milp_in_3d_goes_around_a_blocked_cube():
    # A 2 x 2 x 1 stack of unit cubes with (1, 1, 0) blocked: the run must go through (1, 0, 0) or (0, 1, 0).
    d = {
        "workspace": {"box": [[0, 2], [0, 2], [0, 1]]},
        "obstacles": [{"name": "block", "box": [[1, 2], [1, 2], [0, 1]]}],
        "regions": {"goal": {"box": [[0, 1], [1, 2], [0, 1]]}},
        "robot": {"model": "double_integrator", "dt": 1.0, "x0": [1.5, 0.5, 0.5, 0, 0, 0], "u_max": 0.5},
    }
    world = World.from_dict(d)
    G = nx.Graph()
    for k, (corner, labels) in enumerate([((1, 0, 0), ()), ((0, 0, 0), ()), ((0, 1, 0), ("goal",))]):
        G.add_node(k, cell=cube_cell(k, corner, labels))
    G.add_edges_from([(0, 1), (1, 2)])
    res = solve_milp(world, CellGraph.from_networkx(G), time_limit=60)
    assert res.solved and check_reach(world, res.states, res.inputs) is None
    # Independent oracle: dense points along every segment stay out of the block's interior.
    P = res.states[:, :3]
    s = np.linspace(0.0, 1.0, 201)[:, None]
    for t in range(res.steps):
        pts = P[t] + s * (P[t + 1] - P[t])
        inside = np.all((pts > [1 + 1e-7, 1 + 1e-7, 1e-7]) & (pts < [2 - 1e-7, 2 - 1e-7, 1 - 1e-7]), axis=1)
        assert not inside.any()
    assert P[-1][1] >= 1.0 and P[-1][0] <= 1.0


# --------------------------------------------------------------------------
# Verification


def test_check_reach_finds_each_kind_of_violation():
    # Single integrator, B = I: start at (2.8, 0.9) in the free bottom row, just below the blocked square (1, 2).
    world = grid_world(3, 4, L_BLOCKED, (0, 2), (2, 3), u_max=1.0, x0=[2.8, 0.9])
    x0 = np.array([2.8, 0.9])
    step = lambda *us: (np.cumsum(np.vstack([x0, *us]), axis=0), np.array(us, dtype=float))  # noqa: E731
    X, U = step([0.2, -0.4], [0.5, 0.0], [0.0, 0.9], [0.0, 0.9])  # around the corner, up to (3.5, 2.3)
    assert check_reach(world, X, U) is None
    assert "x0" in check_reach(world, X + 0.1, U)
    Xd = X.copy()
    Xd[2, 0] += 1e-3
    assert "dynamics" in check_reach(world, Xd, U)
    assert "u_max" in check_reach(world, *step([0.0, -0.5], [1.5, 0.0]))
    assert "inside obstacle" in check_reach(world, *step([-0.5, 0.5]))
    assert "outside the workspace" in check_reach(world, *step([0.0, -0.95]))
    # Both samples free, the segment through the blocked square's corner region.
    assert "segment" in check_reach(world, *step([0.3, 0.3]))
    assert "no position" in check_reach(world, X[:-1], U[:-1])
    assert "shape" in check_reach(world, X[:, :1], U)


def test_runner_table_counts_failures_at_the_limit():
    from benchmarks.peers.__main__ import _table

    recs = [
        {"peer": "ompl-RRT", "passages": 1, "solved": True, "time_s": 2.0, "steps": 30},
        {"peer": "ompl-RRT", "passages": 1, "solved": True, "time_s": 4.0, "steps": 40},
        {"peer": "ompl-RRT", "passages": 1, "solved": False, "time_s": 60.01, "steps": None},
        {"peer": "milp", "passages": 1, "solved": True, "time_s": 0.5, "steps": 13},
    ]
    lines = _table(recs, {"milp": 600.0, "ompl-RRT": 60.0}).splitlines()
    assert lines[2] == "| milp | 1 | 1/1 | 0.50 | 0.50 | 13.00 |"
    assert lines[3] == "| ompl-RRT | 1 | 2/3 | 3.00 | 4.00 | 35.00 |"


def test_simulate_holds_each_input_for_its_steps():
    robot = grid_world(2, 2, set(), (0, 0), (1, 1), model="double_integrator", dt=0.5).robot
    U = np.array([[0.1, -0.2], [0.3, 0.0]])
    X = simulate(robot, U, steps_per_input=[2, 1])
    assert X.shape == (4, robot.n) and np.array_equal(X[0], robot.x0)
    for t, u in enumerate([U[0], U[0], U[1]]):
        assert np.allclose(X[t + 1], robot.A @ X[t] + robot.B @ u)
    assert simulate(robot, U).shape == (3, robot.n)  # one step per input by default
    assert np.array_equal(simulate(robot, U)[1], X[1])
