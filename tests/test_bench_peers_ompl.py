"""Tests of the OMPL peer.

``ompl`` is only in the optional ``bench`` extra (the benchmark's peers), not a
runtime or test dependency of ltlplan, so these tests skip when it is absent.
Every found path is re-checked here with shapely on the obstacle boxes and with
our own simulation of the dynamics, independently of the peer's verification.
"""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString, Point, box

pytest.importorskip("ompl")  # optional benchmark extra, see the module docstring

from benchmarks.peers import available_planners, check_reach, solve_ompl  # noqa: E402
from benchmarks.peers import ompl_planners  # noqa: E402
from ltlplan.world import World  # noqa: E402


def world_of(obstacles, goal, x0, *, size=(10.0, 4.0), model="single_integrator", u_max=1.0, dt=1.0):
    d = {
        "workspace": {"box": [[0, size[0]], [0, size[1]]]},
        "obstacles": [{"box": [[x0_, x1_], [y0_, y1_]]} for (x0_, y0_, x1_, y1_) in obstacles],
        "regions": {"goal": {"box": [[goal[0], goal[2]], [goal[1], goal[3]]]}},
        "robot": {"model": model, "dt": dt, "x0": x0, "u_max": u_max},
    }
    return World.from_dict(d)


def independent_check(world, res, obstacles, goal):
    """Dynamics by our own simulation, inputs, samples and segments by shapely, the end in the goal box."""
    robot = world.robot
    X, U = res.states, res.inputs
    assert X.shape == (res.steps + 1, robot.n) and U.shape == (res.steps, robot.m)
    x = np.array(robot.x0)
    for t in range(res.steps):
        x = robot.A @ x + robot.B @ U[t]
        assert np.allclose(X[t + 1], x, atol=1e-9)
    assert np.all(np.abs(U) <= robot.u_max + 1e-12)
    P = X[:, list(robot.position)]
    solids = [box(*o).buffer(-1e-7) for o in obstacles]
    ws = box(0, 0, *world.workspace.hi).buffer(1e-7)
    assert all(ws.covers(Point(p)) for p in P)
    assert not any(s.intersects(LineString([P[t], P[t + 1]])) for t in range(res.steps) for s in solids)
    assert box(*goal).buffer(1e-9).covers(Point(P[-1]))
    assert not any(box(*goal).buffer(-1e-9).covers(Point(p)) for p in P[:-1])  # truncated at the first entry


# A thin wall (0.2 m) with a gap at the top; a step can be 1 m long, so a planner
# checking only the samples would jump straight through it.
GAP_WALL = [(4.9, 0.0, 5.1, 3.2)]
FULL_WALL = [(4.9, 0.0, 5.1, 4.0)]
GOAL = (8.0, 0.0, 10.0, 2.0)


@pytest.mark.parametrize("planner", available_planners())
def test_each_planner_finds_a_verified_path_around_a_thin_wall(planner):
    world = world_of(GAP_WALL, GOAL, [1.0, 1.0, 0.0, 0.0], model="double_integrator", u_max=0.5)
    res = solve_ompl(world, planner=planner, seed=3, time_limit=60)
    assert res.solved, res.info
    assert res.info["status"] == "solved" and res.name == f"ompl-{planner}"
    independent_check(world, res, GAP_WALL, GOAL)
    assert check_reach(world, res.states, res.inputs) is None
    # It went through the gap: some sample lies above the wall's top.
    assert np.max(res.states[:, 1]) > 3.2


def test_no_path_through_a_full_wall():
    world = world_of(FULL_WALL, GOAL, [1.0, 1.0])
    res = solve_ompl(world, planner="RRT", seed=1, time_limit=1.0)
    assert not res.solved and res.info["status"] == "timeout" and res.states is None
    assert res.info["segment_checks"] > 0


def test_a_path_that_skips_segment_checks_is_rejected(monkeypatch):
    # Disable the propagator's segment check: OMPL then hops over the full wall,
    # and the re-verification must refuse the path.
    def step_without_segments(self, x, u):
        self.counts["propagation_steps"] += 1
        return self.robot.A @ x + self.robot.B @ u

    monkeypatch.setattr(ompl_planners._Model, "step", step_without_segments)
    world = world_of(FULL_WALL, GOAL, [1.0, 1.0])
    res = solve_ompl(world, planner="RRT", seed=2, time_limit=30)
    assert not res.solved and res.info["status"] == "rejected"
    assert "segment" in res.info["violation"]


def test_isolated_runs_with_one_seed_are_identical():
    world = world_of(GAP_WALL, GOAL, [1.0, 1.0])
    a = solve_ompl(world, planner="RRT", seed=11, time_limit=30, isolate=True)
    b = solve_ompl(world, planner="RRT", seed=11, time_limit=30, isolate=True)
    assert a.solved and b.solved and a.info["seed_effective"] and b.info["seed_effective"]
    assert np.array_equal(a.states, b.states) and np.array_equal(a.inputs, b.inputs)
    independent_check(world, a, GAP_WALL, GOAL)


def test_sampling_box_covers_the_workspace_and_the_start():
    world = world_of(GAP_WALL, GOAL, [1.0, 1.0, 0.3, -0.2], model="double_integrator", u_max=0.5)
    robot = world.robot
    lo, hi = ompl_planners.sampling_box(world, robot)
    assert np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo < hi)
    assert np.allclose(lo[:2], [0, 0]) and np.allclose(hi[:2], [10, 4])
    assert np.all(lo <= robot.x0) and np.all(robot.x0 <= hi)
    # Velocities: the speed reached accelerating at 0.5 m/s² over half the longest side (5 m) is sqrt(2·0.5·5) ≈ 2.2.
    assert np.all(hi[2:] - robot.x0[2:] >= 2.0) and np.all(hi[2:] - robot.x0[2:] <= 4.0)


def test_unknown_planner_and_goal_are_refused():
    world = world_of(GAP_WALL, GOAL, [1.0, 1.0])
    with pytest.raises(ValueError, match="unknown planner"):
        solve_ompl(world, planner="PRM", seed=1, time_limit=1)
    with pytest.raises(ValueError, match="no region"):
        solve_ompl(world, planner="RRT", seed=1, time_limit=1, goal="nowhere")
