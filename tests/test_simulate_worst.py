"""The ``worst`` simulation attains the tube: along each of its directions at each target step the simulated
error reaches the exact support bound ``h_T(c)`` of the error system (the tube the planner tightened by), and
the directions cover the position axes, the world's face normals, the input rows and the bounded states."""

from __future__ import annotations

import numpy as np
import pytest

from ltlplan import plan
from ltlplan.continuous.robust import tube_of
from ltlplan.planner.simulate import closed_loop, draw, simulate
from ltlplan.planner.worst_case import worst_directions, worst_targets
from ltlplan.world import World

DIST = {"box": [[-0.005, 0.005]] * 2 + [[-0.02, 0.02]] * 2, "x0_box": [[-0.01, 0.01]] * 2 + [[0, 0]] * 2}


def _world(disturbance=DIST, **robot):
    """An open room with a diamond rock (faces at 45°) and a goal beyond it."""
    spec = {"model": "double_integrator", "dt": 0.5, "x0": [1, 2, 0, 0], "u_max": 1.0, **robot}
    if disturbance is not None:
        spec["disturbance"] = disturbance
    return World.from_dict({
        "workspace": {"box": [[0, 8], [0, 4]]},
        "obstacles": [{"name": "rock", "polygon": [[4, 1], [5, 2], [4, 3], [3, 2]]}],
        "regions": {"goal": {"box": [[6.5, 7.5], [1.5, 2.5]]}},
        "robot": spec}, source="room.json")


@pytest.fixture(scope="module")
def robust_plan():
    found = plan(_world(), "F goal", timeout=60)
    assert found.found
    return found


def test_the_directions_are_the_axes_the_face_normals_the_input_rows_and_the_bounded_states(robust_plan):
    world = _world(state_bounds=[[None, None], [None, None], [-2, 2], [None, None]])
    loop = closed_loop(robust_plan, world, mode="worst")
    dirs = worst_directions(loop)
    unit = dirs / np.linalg.norm(dirs, axis=1, keepdims=True)

    def has(c):
        c = np.asarray(c, float) / np.linalg.norm(c)
        return bool(np.any(np.all(np.abs(unit - c) < 1e-9, axis=1)))

    s = np.sqrt(0.5)
    for c in ([1, 0, 0, 0], [0, -1, 0, 0], [s, s, 0, 0], [-s, s, 0, 0], [0, 0, 1, 0], [0, 0, -1, 0]):
        assert has(c), c
    for row in loop.K:
        assert has(row) and has(-row)
    assert not has([0, 0, 0, 1])  # the unbounded vy is no direction of its own
    assert len({tuple(np.round(u, 9)) for u in unit}) == len(unit)  # no repeats


def test_every_step_of_every_direction_is_a_target_when_the_runs_allow_and_a_prefix_spreads_the_steps(robust_plan):
    loop = closed_loop(robust_plan, _world(), mode="worst")
    dirs = worst_directions(loop)
    pairs = len(dirs) * loop.steps
    C, T = worst_targets(loop, pairs + 5, np.random.default_rng(0))
    got = {(tuple(np.round(c, 12)), int(t)) for c, t in zip(C[:pairs], T[:pairs])}
    assert got == {(tuple(np.round(c, 12)), t) for c in dirs for t in range(1, loop.steps + 1)}
    _, T = worst_targets(loop, 4 * len(dirs), np.random.default_rng(0))
    first = sorted(set(T.tolist()))
    assert len(first) == 4 and first[-1] - first[0] >= loop.steps // 2  # four steps, spread over the run


def test_the_worst_runs_reach_the_tube_exactly_along_the_position_axes(robust_plan):
    world = _world()
    loop = closed_loop(robust_plan, world, mode="worst")
    C, T = worst_targets(loop, len(worst_directions(loop)) * loop.steps, np.random.default_rng(0))
    e0, D = draw(loop, len(C), np.random.default_rng(0))
    tube = tube_of(world.robot)
    P = np.eye(4)[:2]
    exact = tube.system.support(np.vstack([P, -P]), loop.steps)  # h_t(±e_x), h_t(±e_y)
    # the error system run on the draws, e_{t+1} = A_K e_t + E d_t
    A_K = loop.A + loop.B @ loop.K
    E = np.array(e0)
    errors = [E]
    for t in range(loop.steps):
        E = E @ A_K.T + D[t] @ loop.E.T
        errors.append(E)
    errors = np.array(errors)  # (steps + 1, runs, n)
    checked = 0
    for k, c in enumerate(np.vstack([P, -P])):
        runs = np.flatnonzero(np.all(np.abs(C - c) < 1e-12, axis=1))
        assert runs.size == loop.steps
        reached = errors[T[runs], runs] @ c
        assert np.allclose(reached, exact[k, T[runs]], rtol=1e-9, atol=1e-12)
        checked += runs.size
    assert checked == 4 * loop.steps
    # and the full simulation of those runs has no violation: the robust plan keeps the tube's promise
    assert simulate(robust_plan, world, runs=len(C), mode="worst", seed=0).count == 0


def test_the_worst_runs_break_a_plan_made_without_the_disturbance():
    nominal = plan(_world(disturbance=None), "F goal", timeout=60)
    assert nominal.found
    runs = simulate(nominal, _world(), runs=200, mode="worst", seed=0)
    assert runs.count > 0
