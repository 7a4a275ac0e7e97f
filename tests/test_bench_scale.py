"""The Scale curves: every point's problem builds, the targets are judged on the rows, the tables render."""

from __future__ import annotations

import pytest

from benchmarks.scale import CURVES, QUICK, TARGETS, Target, problem, render, render_curve, render_targets
from ltlplan.spec import parse


@pytest.mark.parametrize("curve", sorted(CURVES))
def test_each_curve_builds_its_smallest_point(curve):
    world, spec = problem(curve, QUICK[curve][0])
    assert world.robot.n >= 4
    assert parse(spec) is not None


def test_every_target_names_a_point_of_the_full_run():
    assert all(t.x in CURVES[t.curve] for t in TARGETS)


def row(curve, x, status="sat", wall=1.0, verify=0.1, rss=100, first=0.5):
    return {"curve": curve, "x": x, "status": status, "K": 40, "stopped_in": None, "timeout": 60.0, "wall_s": wall,
            "first_plan_s": first, "automaton_s": 0.0, "lp_s": 0.5, "verify_s": verify, "lp_calls": 5, "cells": 9,
            "peak_rss_mb": rss, "load": 1.0}


def test_targets_are_judged_on_status_time_and_memory():
    fast = Target("t", "n", 100, "wall_s", 10.0)
    assert fast.judge([row("n", 100, wall=9.0)]) == "met"
    assert fast.judge([row("n", 100, wall=11.0)]) == "not met"
    assert fast.judge([row("n", 100, status="unknown", wall=1.0)]) == "not met"
    assert fast.judge([row("n", 50)]) == "not measured"
    assert Target("t", "n", 100, "first_plan_s", 3.0).judge([row("n", 100, status="unknown", first=None)]) == "not met"
    within = Target("t", "waypoints", 200, "wall_s", None, statuses=("sat", "unknown"), memory_mb=2048.0)
    assert within.judge([row("waypoints", 200, status="unknown", wall=61.0)]) == "met"  # the limit + 10 %
    assert within.judge([row("waypoints", 200, status="unknown", wall=70.0)]) == "not met"
    assert within.judge([row("waypoints", 200, status="unknown", rss=3000)]) == "not met"


def test_tables_show_the_slope_and_the_verification_share():
    rows = [row("n", 4, wall=1.0), row("n", 16, wall=4.0, verify=2.0)]
    text = render_curve("n", rows)
    assert "Slope of log(total time) against log(n), sat points: 1.00." in text
    assert "| 16 | sat | 40 | 0.5 | 4.0 | 0.5 (5) | 0.100 | 2.0 (50%) | 100 | 1.0 |" in text
    assert "1 of 2 rows (not: n 16) | not met |" in render_targets(rows)
    meta = {"started": "now", "cpus": 2, "git": "abc", "timeout": 60.0, "load_start": [1, 2, 3], "load_end": [1, 1, 1]}
    assert "load average (1, 5, 15 min) 1.00, 2.00, 3.00 at the start" in render({"meta": meta, "rows": rows})


def test_the_suite_runs_one_task_a_point_and_renders_the_block_and_the_figure(tmp_path):
    from benchmarks import report, suite
    from benchmarks.scale import render_suite, write_figure

    config = suite.SuiteConfig(sections=("scale",), scale_points=(("waypoints", (2, 4)), ("n", (4,))))
    assert [t.key for t in suite.TASKS["scale"](config)] == ["scale/waypoints/2", "scale/waypoints/4", "scale/n/4"]
    full = suite.SuiteConfig(sections=("scale",))
    assert len(suite.TASKS["scale"](full)) == sum(len(xs) for xs in CURVES.values())
    recs = [dict(row("n", 4, wall=1.0), section="scale"), dict(row("n", 16, wall=4.0), section="scale"),
            dict(row("hidden", 20, status="unknown", wall=61.0), section="scale")]
    result = {"meta": {"load_average": {"start": [1.0, 1.0, 1.0], "end": [2.0, 2.0, 2.0]}}, "records": recs}
    block = report.render_sections(result)["scale"]
    assert "| n = 100, 4 passages: total ≤ 10 s |  | not measured |" in block and "(against state dimension n)" in block
    assert "Load average (1, 5, 15 min) 1.00, 1.00, 1.00 at the start" in block
    assert render_suite({"records": []}) is None and "scale" not in report.render_sections({"records": []})
    path = write_figure([r for r in recs], tmp_path / "scale.png")
    assert path and (tmp_path / "scale.png").stat().st_size > 0
    assert write_figure([], tmp_path / "none.png") is None
    assert str(tmp_path / "scale.png") in report.write_figures(result, tmp_path)


def test_the_peers_plan_a_small_reach_point_and_their_columns_render(tmp_path):
    from benchmarks.scale import write_figure
    from benchmarks.scale_peers import PEER_CURVES, measure_peer, peer_cell

    got = measure_peer("milp", "boxes", 3, 30.0, problem)
    assert got["status"] == "sat" and got["K"] >= 1 and got["wall_s"] > 0  # a verified trajectory (check_reach)
    with pytest.raises(ValueError, match="no peer"):
        measure_peer("milp", "polygons", 10, 30.0, problem)  # G F a & G F goal: not a reach mission
    assert all(parse(problem(c, QUICK[c][0])[1]) == parse("F goal") for c in PEER_CURVES)
    peers = [got, {"curve": "boxes", "x": 5, "peer": "ompl-KPIECE1", "status": "timeout", "wall_s": 30.1, "K": None}]
    text = render_curve("boxes", [row("boxes", 3), row("boxes", 5)], peers)
    assert "| milp [s] | ompl-KPIECE1 [s] |" in text
    assert f"| {got['wall_s']} (K {got['K']}) |  |" in text and "|  | timeout at 30.1 |" in text
    assert peer_cell(peers, "milp", 99) == ""
    assert write_figure([row("boxes", 3), row("boxes", 5)], tmp_path / "p.png", peers)
