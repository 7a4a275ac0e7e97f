"""An ``unsat`` from the dynamics is confirmed on the relaxation of :mod:`ltlplan.planner.relaxed`.

The abstraction's LP is a restriction (segment-safe sets, neighbouring cells,
the margin): a fast robot can fly a plan that no candidate describes.  The
scenario: a 2 × 2 block ``[6, 8] × [4, 6]``, a double integrator (dt 0.2,
ū = 1) at x = 4 moving right at speed v.  Facts from the math, checked here
with oracles written from it (not from the planner):

* from y = 5.6 at v = 2.3 the robot can pass above the block: braking fully
  it reaches x = 6 after 1.16 s, by when it can have risen 0.68 m > 0.4 m;
* from y = 5 at v = 2.8 it cannot: it cannot stop before the block (3.9 m
  braking distance > 2 m), some sample falls in x ∈ [6, 8] at step 5 or
  earlier (steps are shorter than 2 m), and by then it has moved at most
  (5 dt)² / 2 = 0.5 m < 1 m sideways, so that sample is in the block.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import ltlplan
from ltlplan.abstraction import abstract
from ltlplan.continuous import ContinuousProblem, check
from ltlplan.planner import verify_plan
from ltlplan.plans import Plan
from ltlplan.planner.relaxed import complete_adjacency, relaxed_problem
from ltlplan.spec import parse
from ltlplan.world.world import World

DT = 0.2


def _world(y0: float, v: float) -> World:
    return World.from_dict({
        "workspace": {"box": [[0, 10], [0, 10]]},
        "obstacles": [{"name": "block", "box": [[6, 8], [4, 6]]}],
        "regions": {"a": {"box": [[1, 3], [1, 3]]}, "b": {"box": [[8.5, 9.5], [8.5, 9.5]]}},
        "robot": {"model": "double_integrator", "dt": DT, "x0": [4, y0, v, 0], "u_max": 1.0},
    })


def _over_the_block(y0: float, v: float, *, T: int = 40, corner: int = 5, margin: float = 0.02):
    """States and inputs of a stop above the block: samples 0..corner with x <= 6 - margin, then y >= 6 + margin.

    Sample ``corner`` is in the quadrant above-left of the block's corner, so every segment lies in a
    half-plane free of the block (the arc is within ū dt² / 8 = 0.005 of its chord).  An LP written from
    the exact discretization of the double integrator; None if infeasible.
    """
    A1, B1 = np.array([[1.0, DT], [0.0, 1.0]]), np.array([DT * DT / 2, DT])
    nx, nu = 4 * (T + 1), 2 * T
    N = nx + nu
    eq, rhs = [], []
    for t in range(T):
        for axis in range(2):
            for r in range(2):  # (position, velocity) of this axis
                row = np.zeros(N)
                row[4 * (t + 1) + axis + 2 * r] = 1.0
                for c in range(2):
                    row[4 * t + axis + 2 * c] -= A1[r, c]
                row[nx + 2 * t + axis] = -B1[r]
                eq.append(row)
                rhs.append(0.0)
    ub, ubr = [], []
    for t in range(T + 1):
        if t <= corner:
            row = np.zeros(N)
            row[4 * t] = 1.0
            ub.append(row)
            ubr.append(6 - margin)
        if t >= corner:
            row = np.zeros(N)
            row[4 * t + 1] = -1.0
            ub.append(row)
            ubr.append(-(6 + margin))
    bounds = [(0.1, 9.9), (0.1, 9.9), (None, None), (None, None)] * (T + 1) + [(-1, 1)] * nu  # off the walls
    bounds[:4] = [(4, 4), (y0, y0), (v, v), (0, 0)]
    bounds[4 * T + 2:4 * T + 4] = [(0, 0), (0, 0)]  # at rest at T
    res = linprog(np.zeros(N), A_ub=np.array(ub), b_ub=ubr, A_eq=np.array(eq), b_eq=rhs, bounds=bounds, method="highs")
    if res.status != 0:
        return None
    return res.x[:nx].reshape(T + 1, 4), res.x[nx:].reshape(T, 2)


def test_the_fast_robot_has_a_plan_over_the_block_but_no_abstract_run():
    world = _world(5.6, 2.3)
    found = _over_the_block(5.6, 2.3)
    assert found is not None
    states, inputs = found
    states = np.vstack([states, states[-1]])  # held at rest: the stay ending
    inputs = np.vstack([inputs, [0.0, 0.0]])
    labels = tuple(world.labels_at(p, tol=1e-9) for p in states[:, :2])
    hand = Plan(status="sat", spec="G !a", horizon=len(states) - 1, loop=len(states) - 2, cells=(0,) * len(states),
                labels=labels, states=states, inputs=inputs)
    assert verify_plan(hand, world, parse("G !a")).ok  # a real plan, by the verifier
    # ... which the abstraction cannot describe: every crossing into the cell above the block needs two
    # consecutive samples in the corner's quadrant
    graph = abstract(world)
    problem = ContinuousProblem.build(world.robot, graph)
    start = graph.locate(np.array([4.0, 5.6]), tol=1e-9)
    above = graph.locate(np.array([7.0, 7.0]), tol=1e-9)
    assert len(start) == 1 and len(above) == 1 and above[0] in graph.adjacency[start[0]]
    for k in range(1, 15):
        assert not check(problem, [start[0]] * k + [above[0]] * (40 - k)).feasible
    # ... unless the segment-safe set is widened along the start's drift (what the planner builds for a moving
    # start): the block's top face stays, its left face goes, and the crossing above the corner is a candidate
    widened = ContinuousProblem.build(world.robot, graph, widen_along=np.array([2.3 * DT, 0.0]))
    assert any(check(widened, [start[0]] * k + [above[0]] * (40 - k)).feasible for k in range(1, 15))


@pytest.mark.parametrize("spec", ["G !a", "F b"])
def test_the_fast_robot_over_the_block_is_planned(spec):
    """Before: ``unsat`` ("the dynamics rule out every run"), a wrong answer; then the relaxation's plan; now the
    widened abstraction's (either is verified)."""
    world = _world(5.6, 2.3)
    p = ltlplan.plan(world, spec, timeout=30)
    assert p.status == "sat" and verify_plan(p, world, parse(spec)).ok
    assert p.states[0, 2] == 2.3 and np.any(p.states[:, 0] > 6)  # it does go past the block's face


def test_an_abstract_unsat_the_relaxation_cannot_settle_in_time_is_unknown():
    """Menghi's literal strict ordered visit on rooms.json: leave r2 one sample after entering it.

    No run of the cell graph does (a room is several cells wide), but a robot fast enough could cross a room
    between two samples, which only the dynamics rule out: the relaxation does not finish in 6 s.
    """
    world = ltlplan.load_world(Path(__file__).parent.parent / "specs" / "worlds" / "rooms.json")
    spec = "F(r2 & F(r4 & F r3)) & (!r4 U r2) & (!r3 U r4) & (!r2 U (r2 & X(!r2 U r4))) & (!r4 U (r4 & X(!r4 U r3)))"
    p = ltlplan.plan(world, spec, timeout=6)
    assert p.status == "unknown" and p.stats.stopped_in == "unsat_check"


@pytest.mark.parametrize("spec", ["F a", "G F a & G F b"])
def test_a_real_collision_is_still_proven(spec):
    v, y0 = 2.8, 5.0
    assert v * v / 2 > 6 - 4  # no stop before the block
    tau = v - math.sqrt(v * v - 2 * (6 - 4))  # x reaches 6 braking fully
    t1 = math.ceil(tau / DT - 1e-9)
    assert t1 == 5 and (t1 * DT) ** 2 / 2 < 1 - 1e-9 and (v + t1 * DT) * DT < 2  # at most 0.5 m sideways
    assert _over_the_block(y0, v) is None  # the oracle agrees: no way above it
    p = ltlplan.plan(_world(y0, v), spec, timeout=30)
    assert p.status == "unsat" and p.stats.unsat_reason == "the dynamics rule out every run"
    assert p.stats.unsat_lemmas


def test_the_relaxation_keeps_only_the_samples_cell_rows():
    world = _world(5.0, 0.0)
    graph = abstract(world)
    problem = ContinuousProblem.build(world.robot, graph)
    relaxed = relaxed_problem(problem)
    assert relaxed.samples_only and not problem.samples_only and relaxed.margin == problem.margin
    n = len(graph.cells)
    adj = complete_adjacency(n)
    assert all(set(adj[i]) == set(range(n)) - {i} for i in range(n))
    # a jump between cells that share no face is a candidate of the relaxation (not of the problem)
    far = next((i, j) for i in range(n) for j in range(n) if i != j and j not in graph.adjacency[i])
    with pytest.raises(ValueError, match="not adjacent"):
        check(problem, [far[0], far[1]])
    check(relaxed, [far[0], far[1]])  # validated: its LP is solved (feasible or not)


def test_progress_says_when_the_unsat_is_being_checked(monkeypatch):
    from ltlplan.planner import pipeline

    seen = []
    p = ltlplan.plan(World.from_dict(STRIP), "F goal", timeout=30, progress=seen.append)
    assert p.status == "sat" and not any(info["unsat_check"] for info in seen)  # braking first plans it
    monkeypatch.setattr(pipeline, "braked", lambda *args: None)
    seen.clear()
    p = ltlplan.plan(World.from_dict(STRIP), "F goal", timeout=30, progress=seen.append)  # the relaxation plans it
    assert p.status == "sat"
    flags = [info["unsat_check"] for info in seen]
    assert flags[0] is False and flags[-1] is True  # the abstraction's search, then the relaxation's
    assert flags == sorted(flags)  # once checking, it stays so


def _open_box_plan_exists(x0, *, T: int = 40, lo=0.0, hi=10.0, goal=(7.0, 9.0), margin=0.02) -> bool:
    """Whether a plan of ``F a`` that ends at rest exists in the open box, by construction (an LP from the math).

    Sufficient, not necessary: samples and the arc's middle control points ``p_t + dt v_t / 2`` in the box
    shrunk by ``margin`` (the arc lies in the hull of its control points, the box is convex), one sample in
    ``a`` shrunk by ``margin``, at rest at step T.
    """
    A1, B1 = np.array([[1.0, DT_OPEN], [0.0, 1.0]]), np.array([DT_OPEN * DT_OPEN / 2, DT_OPEN])
    nx, nu = 4 * (T + 1), 2 * T
    N = nx + nu

    def var(t, i):
        return 4 * t + i

    eq, rhs = [], []
    for t in range(T):
        for axis in range(2):
            for r in range(2):
                row = np.zeros(N)
                row[var(t + 1, axis + 2 * r)] = 1.0
                for c in range(2):
                    row[var(t, axis + 2 * c)] -= A1[r, c]
                row[nx + 2 * t + axis] = -B1[r]
                eq.append(row)
                rhs.append(0.0)
    ub, ubr = [], []
    for t in range(T):  # the middle control point p_t + (dt / 2) v_t, both coordinates, in the shrunk box
        for axis in range(2):
            for sign in (1.0, -1.0):
                row = np.zeros(N)
                row[var(t, axis)], row[var(t, axis + 2)] = sign, sign * DT_OPEN / 2
                ub.append(row)
                ubr.append(sign * (hi - margin) if sign > 0 else -(lo + margin))
    bounds = [(lo + margin, hi - margin)] * 2 + [(None, None)] * 2
    bounds = bounds * (T + 1) + [(-1, 1)] * nu
    bounds[:4] = [(x0[0], x0[0]), (x0[1], x0[1]), (x0[2], x0[2]), (x0[3], x0[3])]
    bounds[var(T, 2)] = bounds[var(T, 3)] = (0.0, 0.0)
    for t in range(1, T + 1):
        b = list(bounds)
        b[var(t, 0)] = b[var(t, 1)] = (goal[0] + margin, goal[1] - margin)
        res = linprog(np.zeros(N), A_ub=np.array(ub), b_ub=ubr, A_eq=np.array(eq), b_eq=rhs, bounds=b, method="highs")
        if res.status == 0:
            return True
    return False


DT_OPEN = 0.5


@settings(max_examples=12, deadline=None)
@given(st.floats(1.0, 9.0), st.floats(1.0, 9.0), st.floats(-4.0, 4.0), st.floats(-4.0, 4.0))
def test_an_unsat_of_a_fast_start_is_never_contradicted_by_a_constructed_plan(px, py, vx, vy):
    """A start anywhere in an open 10 × 10 box at up to 4 m/s, ``F a``: an ``unsat`` must have no plan.

    The oracle builds plans from the math (a sufficient LP, no code shared with the planner); a sat is verified.
    """
    world = World.from_dict({
        "workspace": {"box": [[0, 10], [0, 10]]},
        "regions": {"a": {"box": [[7, 9], [7, 9]]}},
        "robot": {"model": "double_integrator", "dt": DT_OPEN, "x0": [px, py, vx, vy], "u_max": 1.0},
    })
    p = ltlplan.plan(world, "F a", timeout=20)
    if p.status == "unsat":
        assert not _open_box_plan_exists((px, py, vx, vy))
    elif p.status == "sat":
        assert verify_plan(p, world, parse("F a")).ok


def test_the_constructed_plan_oracle_is_not_vacuous():
    assert _open_box_plan_exists((2.0, 2.0, 0.0, 0.0))  # from rest: a plan exists and the LP finds it
    assert _open_box_plan_exists((5.0, 5.0, 1.0, 1.0))
    assert not _open_box_plan_exists((8.0, 5.0, 4.0, 0.0))  # 4 m/s, 2 m from the wall, 8 m to stop


@pytest.mark.parametrize("dt", [0.5, 0.25])
def test_a_collision_with_a_wall_thinner_than_a_step_is_proven_on_the_finer_grid(dt):
    """Sweep 3's "braking impossible": 2 m/s towards a 0.5 m wall 0.5 m ahead (x ∈ [7, 7.5], y ∈ [0, 8]).

    The math: stopping takes v² / 2ū = 2 m > 0.5 m, and going round the wall's end (y = 8, 4 m away)
    before reaching it would need (4 m) / (the 0.5 s until x = 7) far beyond ū = 1.  Its samples can jump
    the wall (1 m a step at dt 0.5), so the plain relaxation cannot prove it; on dt / 4 they cannot.
    """
    v, gap, side = 2.0, 0.5, 4.0
    assert v * v / 2 > gap
    t_wall = v - math.sqrt(v * v - 2 * gap)  # braking fully, x reaches the wall
    assert t_wall ** 2 / 2 < side  # the most it can move sideways by then
    world = World.from_dict({
        "workspace": {"box": [[0, 10], [0, 10]]},
        "obstacles": [{"name": "wall", "box": [[7, 7.5], [0, 8]]}],
        "regions": {"b": {"box": [[0, 1], [8, 9]]}, "goal": {"box": [[8.5, 10], [0, 1.5]]}},
        "robot": {"model": "double_integrator", "dt": dt, "x0": [6.5, 4.0, v, 0.0], "u_max": 1.0},
    })
    for spec in ("F b", "F goal"):
        p = ltlplan.plan(world, spec, timeout=30)
        assert p.status == "unsat" and p.stats.unsat_reason == "the dynamics rule out every run"
        assert p.stats.unsat_lemmas[0].startswith("(steps of dt / 4")


# ---------------------------------------------------------------------------- a moving start at a corner

# Issue 21's review world: a double integrator at 1 m/s just right of a block (x >= 7.54) and 4 cm below the
# bottom-left corner (8.16, 3.34) of the region bad, heading right: it cannot stop before x = 8.79 (v² / 2ū = 1 m),
# so it must pass under bad; the decomposition's diagonal from o0's corner to bad's makes the start's cell a wedge.
CORNER_PASS = {
    "workspace": {"box": [[0, 20], [0, 20]]},
    "obstacles": [{"name": "o0", "box": [[6.55, 7.54], [1.09, 5.37]]}, {"name": "o1", "box": [[3.14, 4.46], [4.46, 8.12]]}],
    "regions": {"goal": {"box": [[5.25, 8.95], [8.27, 10.82]]}, "bad": {"box": [[8.16, 8.77], [3.34, 5.58]]}},
    "robot": {"model": "double_integrator", "dt": 0.25, "x0": [7.788, 3.297, 1.0, 0.0], "u_max": 0.5},
}
# Falling past a block's top-left corner (4.34, 7.48) at 1.46 m/s, 19 cm left of its face, dt 1.
FALLING_PAST = {
    "workspace": {"box": [[0, 20], [0, 20]]},
    "obstacles": [{"name": "o0", "box": [[4.34, 5.69], [6.2, 7.48]]}],
    "regions": {"a": {"box": [[6.68, 9.87], [5.4, 7.9]]}, "b": {"box": [[11.97, 15.29], [10.32, 11.23]]}},
    "robot": {"model": "double_integrator", "dt": 1.0, "x0": [4.149, 8.036, 0.102, -1.461], "u_max": 0.5},
}


@pytest.mark.parametrize("world, spec", [(CORNER_PASS, "F goal & G !bad"), (FALLING_PAST, "G F a & G F b")])
def test_a_moving_start_passes_a_corner_on_the_widened_abstraction(world, spec):
    """Before: the cell search ruled out every run and the relaxation ran out of time (``unknown`` at 15 s).

    The segment-safe set between the wedge and the cell past the corner kept both faces of the corner; widened
    along the start's drift it keeps the face the robot runs along, and the abstraction has the pass.
    """
    w = World.from_dict(world)
    p = ltlplan.plan(w, spec, timeout=30)
    assert p.status == "sat" and verify_plan(p, w, parse(spec)).ok
    assert p.stats.stopped_in is None


STRIP = {
    "workspace": {"box": [[0, 10], [0, 4]]},
    "regions": {"s": {"box": [[5, 5.05], [0, 4]]}, "goal": {"box": [[8, 9.5], [1, 3]]}},
    "robot": {"model": "double_integrator", "dt": 0.5, "x0": [4.3, 2, 2, 0], "u_max": 1.0},
}


def test_what_the_widened_abstraction_still_cannot_describe_a_strip_thinner_than_a_step():
    """A 5 cm strip 0.7 m ahead of a start at 2 m/s, dt 0.5: sample 1 is at x >= 4.3 + 1 - ū dt² / 2 = 5.175.

    The strip's cell is the start cell's only neighbour, so in every run of the cells the first sample out of
    the start's cell is in the strip: sample 1 is past it, and sample 1 in the strip is infeasible.  The strip is
    no atom of the formula, so crossing it between two samples is a plan; the relaxation (any cell after any
    other) finds it.
    """
    world = World.from_dict(STRIP)
    graph = abstract(world)
    start, strip = graph.locate(np.array([4.3, 2.0]))[0], graph.locate(np.array([5.02, 2.0]))[0]
    assert set(graph.adjacency[start]) == {strip}  # the only way out of the start's cell
    problem = ContinuousProblem.build(world.robot, graph, widen_along=np.array([1.0, 0.0]))
    assert not check(problem, [start, strip]).feasible
    assert 4.3 + 2 * 0.5 - 1.0 * 0.5 ** 2 / 2 > 5.05
    p = ltlplan.plan(world, "F goal", timeout=30)
    assert p.status == "sat" and verify_plan(p, world, parse("F goal")).ok
    assert p.states[0, 0] < 5 and p.states[1, 0] > 5.05  # the strip crossed between samples 0 and 1
