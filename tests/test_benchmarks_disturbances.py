"""The Disturbances benchmark's instances and its bisection (benchmarks/disturbances.py), without the long runs."""

from __future__ import annotations

import numpy as np

from benchmarks import disturbances as bench


def test_an_instance_pushes_the_robot_by_a_fraction_of_its_input_bound():
    world = bench.instance("maze2", 0.25, 0.1)
    robot = world.robot
    assert robot.dt == 0.25
    d = robot.disturbance
    assert np.allclose(d.E, robot.B) and np.allclose(d.hi, 0.1 * robot.u_max) and np.allclose(d.lo, -0.1 * robot.u_max)
    assert bench.instance("maze2", 0.25, 0.0).robot.disturbance is None


def test_the_random_system_is_pushed_through_its_own_input_matrix():
    world = bench.instance("rooms", 0.5, 0.05, "random10")
    robot = world.robot
    assert robot.n == 10 and robot.dt == 0.5 and np.allclose(robot.p0, [2, 2])
    d = robot.disturbance
    assert np.allclose(d.E, robot.B) and d.E.shape == (10, 2) and np.allclose(d.hi, 0.05 * robot.u_max)
    assert bench.instance("rooms", 0.5, 0.0, "random10").robot.disturbance is None


class _Answer:
    """What the bisection reads of a plan: found, status, stats."""

    def __init__(self, found):
        from types import SimpleNamespace

        self.found = found
        self.status = SimpleNamespace(value="sat" if found else "unsat")
        self.stats = SimpleNamespace(unsat_reason=None if found else "no plan for this feedback law and tube: x",
                                     stopped_in=None)


def _fake_planner(monkeypatch, limit):
    calls = []

    def fake_plan(world, spec, timeout):
        bound = float(world.robot.disturbance.hi[0]) / world.robot.u_max
        calls.append((world.robot.n, bound))
        return _Answer(bound <= limit)

    monkeypatch.setattr(bench, "plan", fake_plan)
    return calls


def test_the_bisection_brackets_the_largest_bound_to_five_percent(monkeypatch):
    calls = _fake_planner(monkeypatch, 0.137)
    got = bench.bisect("maze2", 0.5, 0.1, 0.4, timeout=1.0)
    lo, hi = got["lo"], got["hi"]
    assert lo <= 0.137 < hi and hi - lo <= bench.BISECT_PRECISION * hi and got["plans"] == len(calls)
    assert got["hi_status"] == "unsat" and got["hi_reason"].startswith("no plan for this feedback law")


def test_the_largest_bound_doubles_from_the_table_then_bisects_for_the_given_system(monkeypatch):
    calls = _fake_planner(monkeypatch, 0.61)
    rows = [{"world": "rooms", "system": "random10", "dt": 0.5, "fraction": f, "status": s}
            for f, s in ((0.05, "sat"), (0.1, "sat"), (0.2, "unknown"))]
    got = bench.largest_bound(rows, "rooms", "random10", 0.5, timeout=1.0)
    assert {n for n, _ in calls} == {10}  # the random system's instances, not the double integrator's
    assert np.allclose([b for _, b in calls[:4]], [0.2, 0.4, 0.8, 0.6])  # doubling from 2 x 0.1, then the bisection
    assert got["lo"] <= 0.61 < got["hi"] and got["hi"] - got["lo"] <= bench.BISECT_PRECISION * got["hi"]
    assert got["plans"] == len(calls) and got["hi_status"] == "unsat"
    assert bench.bounds_table([got]).splitlines()[-1].startswith("| rooms | random10 | 0.5 | ")


def test_the_table_has_a_row_per_run():
    rows = [{"world": "maze2", "system": "random10", "dt": 0.5, "fraction": 0.05, "status": "sat", "K": 70,
             "time_s": 3.2, "time_ratio": 1.6, "tube_width": 0.17, "clearance_m": 0.0851, "nominal_clearance_m": 1e-06,
             "robust_failed": {"uniform": 0, "vertex": 0}, "nominal_failed": {"uniform": 40, "vertex": 50}},
            {"world": "maze2", "system": "double", "dt": 0.5, "fraction": 0.1, "status": "unknown", "K": None,
             "time_s": 30.1, "time_ratio": None, "tube_width": 0.34, "clearance_m": None, "nominal_clearance_m": 1e-06,
             "nominal_failed": {"uniform": 50, "vertex": 50}}]
    lines = bench.table(rows, 50).splitlines()
    assert lines[-2] == "| maze2 | random10 | 0.5 | 0.05 | sat | 70 | 3.20 | 1.60 | 0.17 | 0.0851 / 1e-06 | 0 / 0 | 40 / 50 |"
    assert lines[-1] == "| maze2 | double | 0.5 | 0.1 | unknown | – | 30.10 | – | 0.34 | – / 1e-06 | – | 50 / 50 |"


def test_a_row_carries_the_clearances_and_the_time_ratio():
    nominal = bench.timed_plan(bench.instance("maze2", 1.0, 0.0), "F goal", 30)
    assert nominal.plan.found
    row = bench.measure("maze2", 1.0, 0.05, runs=20, timeout=30, nominal=nominal)
    assert row["status"] == "sat" and row["robust_failed"] == {"uniform": 0, "vertex": 0}
    assert abs(row["time_ratio"] - row["time_s"] / row["nominal_time_s"]) < 0.01 * row["time_ratio"]  # of the rounded times
    # the tube (a square here: both axes are pushed alike) keeps the robust path off the walls by its half-width
    assert row["clearance_m"] >= row["tube_width"] / 2 - 1e-6 and row["nominal_clearance_m"] >= 0
