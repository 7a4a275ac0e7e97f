"""Robust plans end to end: the tightened planner, its honest unsat, verification, and closed-loop simulation
(a deliberately non-robust plan through a thin gap is caught by the simulation: a test that can fail)."""

from __future__ import annotations

import json

import numpy as np

from ltlplan import plan
from ltlplan.continuous.robust import UNSAT_PREFIX, tube_of
from ltlplan.planner.simulate import simulate
from ltlplan.verify import verify_plan
from ltlplan.world import World

#: Per-state disturbance bounds of the double integrator (position, velocity): the tube's half-width is ~0.067 m.
DIST = {"box": [[-0.005, 0.005]] * 2 + [[-0.02, 0.02]] * 2}


def _world(*, disturbance=None, gap=(4.95, 5.05), bottom=0.0, goal=((8, 9), (4.5, 5.5))):
    """A wall at x in [4.5, 5.5] with a gap at y in ``gap``, open below y = ``bottom`` (0: closed)."""
    robot = {"model": "double_integrator", "dt": 0.5, "x0": [1, 5, 0, 0], "u_max": 1.0}
    if disturbance is not None:
        robot["disturbance"] = disturbance
    return World.from_dict({
        "workspace": {"box": [[0, 10], [0, 10]]},
        "obstacles": [{"name": "low", "box": [[4.5, 5.5], [bottom, gap[0]]]},
                      {"name": "high", "box": [[4.5, 5.5], [gap[1], 10]]}],
        "regions": {"goal": {"box": [list(goal[0]), list(goal[1])]}},
        "robot": robot}, source="gap.json")


def test_the_tube_is_wider_than_the_gap():
    assert 2 * tube_of(_world(disturbance=DIST).robot).position[1] > 0.1


def test_a_gap_no_tube_fits_is_an_honest_unsat_and_the_nominal_plan_through_it_fails_in_simulation():
    nominal = plan(_world(), "F goal", timeout=60)
    assert nominal.found
    robust = plan(_world(disturbance=DIST), "F goal", timeout=60)
    assert robust.status.value == "unsat"
    assert robust.stats.unsat_reason.startswith(UNSAT_PREFIX)
    disturbed = _world(disturbance=DIST)
    runs = simulate(nominal, disturbed, runs=20, mode="worst", seed=0, atoms={"goal"})
    assert any(v.constraint == "obstacle" for v in runs.violations)
    assert not verify_plan(nominal, disturbed, "F goal").ok


def test_a_robust_plan_goes_the_long_way_round_and_no_disturbed_run_violates_anything():
    world = _world(disturbance=DIST, bottom=1.0)
    found = plan(world, "F goal", timeout=60)
    assert found.found
    assert verify_plan(found, world, "F goal").ok
    P = found.positions
    in_wall = (P[:, 0] >= 4.4) & (P[:, 0] <= 5.6)
    assert in_wall.any() and np.all(P[in_wall, 1] < 1.0)  # below the wall, not through the 0.1 m gap
    robust = found.extra["robust"]
    assert np.allclose(robust["K"], world.robot.disturbance.K)
    assert len(robust["position_half_widths_per_step"]) == len(found.states)
    for mode in ("uniform", "vertex", "worst"):
        runs = simulate(found, world, runs=30, mode=mode, seed=1, formula="F goal")
        assert runs.violations == (), runs.violations[:3]


def test_a_region_thinner_than_the_tube_cannot_be_visited_robustly():
    thin = ((8, 8.1), (4.5, 5.5))
    assert plan(_world(bottom=1.0, goal=thin), "F goal", timeout=60).found
    answer = plan(_world(disturbance=DIST, bottom=1.0, goal=thin), "F goal", timeout=60)
    assert answer.status.value == "unsat" and answer.stats.unsat_reason.startswith(UNSAT_PREFIX)


def test_a_tube_that_eats_the_input_is_said_so():
    answer = plan(_world(disturbance={"box": [[-0.5, 0.5]] * 4}, bottom=1.0), "F goal", timeout=10)
    assert answer.status.value == "unsat" and "the tube eats the input" in answer.stats.unsat_reason


def test_a_robust_plan_file_round_trips_and_verifies(tmp_path):
    from ltlplan.planner import load_plan
    from ltlplan.plans import save_plan

    world = _world(disturbance=DIST, bottom=1.0)
    found = plan(world, "F goal", timeout=60)
    path = tmp_path / "p.json"
    save_plan(found, str(path))
    back = load_plan(path)
    assert verify_plan(back, world, "F goal").ok
    forged = json.loads(path.read_text())
    forged["robust"]["K"] = (np.asarray(forged["robust"]["K"]) * 0.5).tolist()
    path.write_text(json.dumps(forged))
    verdict = verify_plan(load_plan(path), world, "F goal")
    assert not verdict.ok and "robust.K" in verdict.violation


def test_the_simulate_command(tmp_path):
    from ltlplan.cli.main import main
    from ltlplan.plans import save_plan

    robust_world = _world(disturbance=DIST, bottom=1.0)
    (tmp_path / "w.json").write_text(json.dumps(robust_world.to_dict()))
    save_plan(plan(robust_world, "F goal", timeout=60), str(tmp_path / "robust.json"))
    save_plan(plan(_world(), "F goal", timeout=60), str(tmp_path / "nominal.json"))
    closed = _world(disturbance=DIST)
    (tmp_path / "closed.json").write_text(json.dumps(closed.to_dict()))
    (tmp_path / "goal.ltl").write_text("F goal\n")
    args = ["--world", str(tmp_path / "w.json"), "--spec", str(tmp_path / "goal.ltl"), "--runs", "10", "--seed", "0"]
    assert main(["simulate", str(tmp_path / "robust.json"), *args, "--disturbance", "vertex"]) == 0
    assert main(["simulate", str(tmp_path / "nominal.json"), "--world", str(tmp_path / "closed.json"), "--runs", "5",
                 "--disturbance", "worst"]) == 1
    assert main(["simulate", str(tmp_path / "nominal.json"), "--world", str(tmp_path / "nominal.json")]) == 2


def _corridor(width: float, *, disturbance=DIST) -> World:
    """A 4 m corridor ``width`` wide between two rooms; the goal in the right room."""
    lo, hi = 1.5 - width / 2, 1.5 + width / 2
    robot = {"model": "double_integrator", "dt": 0.5, "x0": [1, 1.5, 0, 0], "u_max": 1.0, "disturbance": disturbance}
    return World.from_dict({
        "workspace": {"box": [[0, 10], [0, 3]]},
        "obstacles": [{"name": "below", "box": [[3, 7], [0, lo]]}, {"name": "above", "box": [[3, 7], [hi, 3]]}],
        "regions": {"goal": {"box": [[8, 9.5], [0.5, 2.5]]}},
        "robot": robot}, source="corridor.json")


def test_the_label_margin_is_kept_from_label_faces_only_so_a_tight_corridor_is_passed():
    # the body (tube box) leaves width - 2 h of room; the label margin 2‖h‖₂ kept from the walls too would leave none
    world = _corridor(0.4)
    h = tube_of(world.robot).position
    assert 0.4 - 2 * h[1] - 2 * (2 * np.linalg.norm(h)) < 0 < 0.4 - 2 * h[1]
    found = plan(world, "F goal", timeout=60)
    assert found.found and verify_plan(found, world, "F goal").ok
    assert np.any((found.positions[:, 0] > 3) & (found.positions[:, 0] < 7))  # through the corridor
    for mode in ("vertex", "worst"):
        assert simulate(found, world, runs=30, mode=mode, seed=2, formula="F goal").violations == ()
