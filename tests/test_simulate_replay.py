"""The simulation of all runs at once finds exactly the violations a run-by-run simulation with the one-point
world queries finds on the same draws (an oracle written here), on worlds with obstacles, gaps, labels between
samples, state bounds, a polygon, a body and a chord model."""

from __future__ import annotations

import numpy as np
import pytest

from ltlplan import plan
from ltlplan.planner.simulate import (BOUND_TOLERANCE, MODES, PIECE_POINTS, Violation, closed_loop, draw, replay,
                                      simulate)
from ltlplan.verify import geometry_tolerance
from ltlplan.world import World

#: Per-state disturbance bounds of the double integrator (position, velocity).
DIST = {"box": [[-0.005, 0.005]] * 2 + [[-0.02, 0.02]] * 2}


def oracle(loop, e0, D) -> list[Violation]:
    """The violations of the runs ``x_0 = x̄ + e0[r]``, ``d_t = D[t, r]``, one run and one point at a time."""
    world, robot = loop.world, loop.robot
    P = np.eye(robot.n)[list(loop.position)]
    names = frozenset(loop.names)
    tol = geometry_tolerance(world)
    nominal = [world.labels_at(P @ z, tol=tol) & names for z in loop.Z]
    slack = BOUND_TOLERANCE * max(1.0, robot.u_max)
    found: list[Violation] = []
    for r in range(len(e0)):
        seen: set = set()

        def report(t, kind, detail):
            if (t, kind) not in seen:
                seen.add((t, kind))
                found.append(Violation(r, t, kind, detail))

        x = np.asarray(robot.x0, float) + e0[r]
        for t in range(len(loop.Z)):
            p = P @ x
            clash = world.body_clash(p)
            if clash is not None:
                report(t, "obstacle" if "obstacle" in clash else "workspace", f"position {np.round(p, 6).tolist()} {clash}")
            if robot.state_bounds is not None:
                sb = np.asarray(robot.state_bounds)
                out = np.flatnonzero((x < sb[:, 0] - BOUND_TOLERANCE * (1 + np.abs(sb[:, 0])))
                                     | (x > sb[:, 1] + BOUND_TOLERANCE * (1 + np.abs(sb[:, 1]))))
                if out.size:
                    report(t, "state", f"x[{int(out[0])}] = {x[out[0]]:.6g} outside state_bounds")
            labels = world.labels_at(p, tol=0.0) & names
            if labels != nominal[t]:
                report(t, "label", f"regions {sorted(labels ^ nominal[t])} differ from the nominal's labels "
                       f"{sorted(nominal[t])}")
            if t == len(loop.Z) - 1:
                break
            u = loop.V[t] + loop.K @ (x - loop.Z[t])
            if np.max(np.abs(u)) > robot.u_max + slack:
                report(t, "input", f"|u|_inf = {np.max(np.abs(u)):.6g} > u_max = {robot.u_max:g}")
            x_next = loop.A @ x + loop.B @ u + loop.E @ D[t, r]
            held = names - (nominal[t] ^ nominal[t + 1])
            want = nominal[t] & held
            clashed = labelled = False
            for s in np.arange(1, PIECE_POINTS + 1) / (PIECE_POINTS + 1):
                q = loop.piece.point(P, x, x_next, float(s))
                clash = None if clashed else world.body_clash(q)
                if clash is not None:
                    clashed = True
                    report(t, "obstacle" if "obstacle" in clash else "workspace",
                           f"between samples {t} and {t + 1}: {np.round(q, 6).tolist()} {clash}")
                if held and not labelled:
                    labels = world.labels_at(q, tol=0.0) & held
                    if labels != want:
                        labelled = True
                        report(t, "label", f"between samples {t} and {t + 1}: at {np.round(q, 6).tolist()} regions "
                               f"{sorted(labels ^ want)} differ from the nominal's labels {sorted(want)} at both samples")
            x = x_next
    return found


def _gap(disturbance=None, **robot):
    """A wall at x in [4.5, 5.5] with a 0.1 m gap at y = 5, a polygon rock, the goal beyond, a hazard strip."""
    spec = {"model": "double_integrator", "dt": 0.5, "x0": [1, 5, 0, 0], "u_max": 1.0, **robot}
    if disturbance is not None:
        spec["disturbance"] = disturbance
    return World.from_dict({
        "workspace": {"box": [[0, 10], [0, 10]]},
        "obstacles": [{"name": "low", "box": [[4.5, 5.5], [0, 4.95]]},
                      {"name": "high", "box": [[4.5, 5.5], [5.05, 10]]},
                      {"name": "rock", "polygon": [[2, 5.1], [3, 5.1], [3, 6], [2.5, 5.4], [2, 6]]}],
        "regions": {"goal": {"box": [[8, 9], [4.5, 5.5]]}, "hazard": {"box": [[6, 9], [5.6, 5.8]]},
                    "lane": {"box": [[0, 10], [4.9, 5.1]]}},
        "robot": spec}, source="gap.json")


def _room(disturbance):
    """An open room crossed by a single integrator (a chord model) past a thin hazard."""
    return World.from_dict({
        "workspace": {"box": [[0, 6], [0, 4]]},
        "obstacles": [{"name": "pillar", "box": [[2.8, 3.2], [0, 1.8]]}],
        "regions": {"goal": {"box": [[5, 6], [1.5, 2.5]]}, "hazard": {"box": [[1, 5], [2.2, 2.24]]}},
        "robot": {"model": "single_integrator", "dt": 0.5, "x0": [0.5, 2.0], "u_max": 1.0,
                  "disturbance": disturbance}}, source="room.json")


@pytest.fixture(scope="module")
def gap_plan():
    """The plan made without the disturbance through the gap (every kind of violation once disturbed)."""
    found = plan(_gap(), "F goal & G !hazard", timeout=60)
    assert found.found
    return found


def _same(found, world, runs, atoms=None):
    """simulate and the oracle agree on the same draws, in every mode; the violations of each mode.

    The oracle compares labels on both sides: ``atoms`` (default every region of the world) given alone asks that.
    """
    atoms = frozenset(world.regions) if atoms is None else atoms
    kinds = {}
    for mode in MODES:
        loop = closed_loop(found, world, mode=mode, atoms=atoms)
        e0, D = draw(loop, runs, np.random.default_rng(3))
        fast = replay(loop, e0, D)
        assert list(fast.violations) == oracle(loop, e0, D), mode
        again = simulate(found, world, runs=runs, mode=mode, seed=3, atoms=atoms)
        assert again.violations == fast.violations and np.array_equal(again.positions, fast.positions)
        kinds[mode] = {v.constraint for v in fast.violations}
    return kinds


def test_the_nominal_plan_through_the_gap_disturbed_has_the_oracles_violations(gap_plan):
    kinds = _same(gap_plan, _gap(DIST), 40)
    assert {"obstacle", "input", "label"} <= kinds["worst"] | kinds["vertex"] | kinds["uniform"]


def test_a_wide_initial_box_and_state_bounds_have_the_oracles_violations():
    start = {"x0": [0.1, 5, 0, 0], "state_bounds": [[None, None], [None, None], [-0.9, 0.9], [-0.9, 0.9]]}
    nominal = plan(_gap(**start), "F goal & G !hazard", timeout=60)  # from 0.1 m off the wall
    assert nominal.found
    world = _gap({**DIST, "x0_box": [[-0.3, 0.3]] * 2 + [[-0.2, 0.2]] * 2}, **start)
    kinds = _same(nominal, world, 40, atoms={"goal", "hazard"})
    assert {"obstacle", "state", "workspace"} <= kinds["uniform"] | kinds["vertex"] | kinds["worst"]


def test_a_body_keeps_the_exact_clash_and_has_the_oracles_violations():
    world = _gap(DIST, radius=0.02)
    nominal = plan(_gap(radius=0.02), "F goal", timeout=60)
    assert nominal.found
    kinds = _same(nominal, world, 6)
    assert "obstacle" in kinds["worst"] | kinds["uniform"] | kinds["vertex"]


def test_a_chord_model_has_the_oracles_violations():
    disturbance = {"box": [[-0.03, 0.03]] * 2}
    nominal = plan(_room({"box": [[0, 0]] * 2}), "F goal & G !hazard", timeout=60)
    assert nominal.found
    kinds = _same(nominal, _room(disturbance), 40)
    assert kinds["vertex"] | kinds["uniform"] | kinds["worst"]


def test_no_violation_is_no_violation_and_the_same_seed_gives_the_same_runs(gap_plan):
    quiet = _gap({"box": [[0, 0]] * 4})
    runs = simulate(gap_plan, quiet, runs=5, mode="uniform", seed=1)
    assert runs.violations == () and runs.failed_runs == 0
    assert np.allclose(runs.positions[:, : gap_plan.horizon + 1], gap_plan.positions[None], atol=1e-9)
    a, b = (simulate(gap_plan, _gap(DIST), runs=7, mode="vertex", seed=5) for _ in range(2))
    assert np.array_equal(a.positions, b.positions) and a.violations == b.violations
    assert a.failed_runs == len({v.run for v in a.violations}) > 0
    assert a.count == len(a.violations) and a.first(3) == a.violations[:3]
    assert [(int(r), int(t)) for r, t in zip(*a.where)] == [(v.run, v.step) for v in a.violations]
