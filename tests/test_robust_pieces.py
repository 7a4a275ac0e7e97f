"""Robust plans between samples: the tube around each path piece keeps the labels (planner, verify, simulate),
and the tube in the CSV and the picture."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan import plan
from ltlplan.continuous.robust import THIN_PREFIX, tighten, tube_of
from ltlplan.planner.simulate import simulate
from ltlplan.plans.export import csv_rows
from ltlplan.plot.plan import tube_outline
from ltlplan.spec import parse
from ltlplan.verify import geometry_tolerance, verify_plan
from ltlplan.verify.tube import piece_label_violation
from ltlplan.world import World
from ltlplan.world.paths import control_points

#: Per-state disturbance bounds of the double integrator: the tube's half-width is ~0.06 m.
DIST = {"box": [[-0.005, 0.005]] * 2 + [[-0.02, 0.02]] * 2}
SPEC = "F goal & G !hazard"


def _world(hazard=None, *, disturbance=DIST):
    """An open room, the robot at (1, 5), the goal at x in [8, 9]; ``hazard`` a box [[x0, x1], [y0, y1]] or None."""
    robot = {"model": "double_integrator", "dt": 0.5, "x0": [1, 5, 0, 0], "u_max": 1.0}
    if disturbance is not None:
        robot["disturbance"] = disturbance
    regions = {"goal": {"box": [[8, 9], [4.5, 5.5]]}}
    if hazard is not None:
        regions["hazard"] = {"box": hazard}
    return World.from_dict({"workspace": {"box": [[0, 10], [0, 10]]}, "obstacles": [], "regions": regions,
                            "robot": robot}, source="room.json")


@pytest.fixture(scope="module")
def straight():
    """A robust plan to the goal with no hazard, and the middle of one of its pieces, far from both samples."""
    found = plan(_world(), "F goal", timeout=60)
    assert found.found
    X = np.asarray(found.states)
    t = found.horizon // 2
    ctrl = control_points(_world().robot, X, t)
    middle = 0.25 * ctrl[0] + 0.5 * ctrl[1] + 0.25 * ctrl[2]
    assert min(np.linalg.norm(middle - ctrl[0]), np.linalg.norm(middle - ctrl[2])) > 0.2
    return found, t, middle


def _box(centre, half):
    return [[float(centre[0] - half), float(centre[0] + half)], [float(centre[1] - half), float(centre[1] + half)]]


def test_a_hazard_between_two_samples_is_a_violation_of_the_piece_not_of_the_samples(straight):
    found, t, middle = straight
    world = _world(_box(middle, 0.01))  # 2 cm: thinner than the tube, and 0.2 m from the samples
    tube = tube_of(world.robot)
    tol = geometry_tolerance(world)
    bad = piece_label_violation(found, world, tube, {"goal", "hazard"}, tol=tol)
    assert bad is not None and f"between samples {t} and {t + 1}" in bad and "'hazard'" in bad
    tight = tighten(world, {"goal"}, formula=parse("F goal"))  # the goal only wanted: kept on its inside only
    words = [tight.world.labels_at(p, tol=tol) for p in found.positions]
    assert piece_label_violation(found, world, tube, {"goal"}, tol=tol, labels=tight.labels, words=words) is None
    assert not verify_plan(found, world, SPEC).ok
    assert verify_plan(found, world, "F goal").ok


def test_simulate_finds_the_label_a_disturbed_run_changes_between_samples(straight):
    found, t, middle = straight
    world = _world(_box(middle, 0.04))
    for mode in ("uniform", "vertex", "worst"):
        runs = simulate(found, world, runs=30, mode=mode, seed=0, atoms={"goal", "hazard"})
        between = [v for v in runs.violations if v.constraint == "label" and "between samples" in v.detail]
        assert between and {v.step for v in between} == {t}, mode


def test_a_region_thinner_than_the_tube_is_an_obstacle_of_the_tightened_world_and_the_plan_keeps_its_tube_out(straight):
    _, _, middle = straight
    world = _world(_box(middle, 0.01))
    tight = tighten(world, {"goal", "hazard"})
    assert [ob.name for ob in tight.world.obstacles] == [f"{THIN_PREFIX}hazard"]
    assert tighten(world, {"goal"}).world.obstacles == ()
    found = plan(world, SPEC, timeout=60)
    assert found.found and verify_plan(found, world, SPEC).ok
    for mode in ("vertex", "worst"):
        assert simulate(found, world, runs=30, mode=mode, seed=2, formula=SPEC).violations == ()


def test_a_start_whose_tube_meets_a_thin_region_is_said_so():
    world = _world([[0.97, 0.99], [4.0, 6.0]], disturbance={**DIST, "x0_box": [[-0.05, 0.05]] * 2 + [[0, 0]] * 2})
    answer = plan(world, SPEC, timeout=10)
    assert answer.status.value == "unsat" and "thinner than the tube" in answer.stats.unsat_reason


def test_the_csv_carries_the_tube_and_the_gain_and_the_picture_shades_the_tube(straight, tmp_path):
    found, _, _ = straight
    block = found.extra["robust"]
    rows = csv_rows(found)
    header = rows[0]
    assert header[-10:] == ["tube x [m]", "tube y [m]"] + [f"K[{i}][{j}]" for i in range(2) for j in range(4)]
    h = np.array([[float(v) for v in row[-10:-8]] for row in rows[1:]])
    assert np.allclose(h, block["position_half_widths_per_step"])
    assert np.allclose([float(v) for v in rows[1][-8:]], np.ravel(block["K"]))
    resampled = csv_rows(found, rate=4.0)
    between = [row for row in resampled[1:] if float(row[1]) % 0.5]  # rows between samples: the piece's bound
    k = int(between[0][0])
    assert np.allclose([float(v) for v in between[0][-10:-8]], block["piece_half_widths_per_step"][k])
    outline = tube_outline(found, _world().robot)
    assert outline.area > 0 and outline.contains(outline.representative_point())
    from shapely.geometry import Point

    assert all(outline.buffer(1e-9).contains(Point(p)) for p in found.positions)
    from ltlplan.plot.plan import plot_plan

    plot_plan(found, _world(), str(tmp_path / "tube.png"), cells=False)
    assert (tmp_path / "tube.png").stat().st_size > 0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0, 1), min_size=2, max_size=2), st.lists(st.lists(st.floats(0, 1), min_size=2, max_size=2),
                                                                   min_size=1, max_size=30))
def test_the_pieces_boxes_are_rounded_up_within_the_all_time_bound_to_few_values(bound, rows):
    from ltlplan.verify.tube import BOX_LEVELS, _coarse

    bound = np.asarray(bound)
    H = np.minimum(np.asarray(rows), bound)  # the exact boxes lie in the all-time one
    C = _coarse(H, bound)
    assert np.all(C >= H) and np.all(C <= np.maximum(bound, H))
    for axis in range(2):
        assert len(np.unique(C[:, axis])) <= BOX_LEVELS + 1
