"""Team plans' outputs: ``--csv`` (one table, a ``robot`` column) and ``--animate`` (each robot in its colour), atomic."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from ltlplan.cli.main import main
from ltlplan.plans.export import team_csv_rows
from ltlplan.plans import load_plan
from ltlplan.plot.animate import frame_schedule
from ltlplan.plot.team import TIGHT, animate_team_plan, tight_pairs
from ltlplan.world import load_world

TEAMS = Path(__file__).resolve().parent.parent / "specs" / "teams"
WORLD = TEAMS / "swap.json"


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """The swap's team plan, planned once through the CLI with its CSV and animation."""
    d = tmp_path_factory.mktemp("team-outputs")
    code = main(["run", str(TEAMS / "swap.ltl"), "--world", str(WORLD), "--out", str(d / "p.json"),
                 "--csv", str(d / "p.csv"), "--animate", str(d / "p.gif"), "-q"])
    assert code == 0
    return d


def _table(path) -> list[list[str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.reader(fh))


def test_run_writes_one_table_with_a_robot_column_holding_each_robots_states(stored):
    plan = load_plan(stored / "p.json")
    rows = _table(stored / "p.csv")
    assert rows[0][:3] == ["robot", "k", "t [s]"] and rows[0][3:5] == ["x [m]", "y [m]"]
    for name, part in plan.robots.items():
        mine = [r for r in rows[1:] if r[0] == name]
        assert [int(r[1]) for r in mine] == list(range(plan.horizon + 1))
        states = np.array([[float(v) for v in r[3:7]] for r in mine])
        assert np.array_equal(states, part.states)  # repr: the numbers read back exactly
        assert mine[-1][7:] == ["", ""]  # the last sample holds no input
    assert len(rows) == 1 + len(plan.robots) * (plan.horizon + 1)


def test_plot_writes_the_same_csv_and_a_resampled_one(stored, capsys):
    world = str(WORLD)
    assert main(["plot", str(stored / "p.json"), "--world", world, "--csv", str(stored / "q.csv")]) == 0
    assert (stored / "q.csv").read_bytes() == (stored / "p.csv").read_bytes()
    assert main(["plot", str(stored / "p.json"), "--world", world, "--csv", str(stored / "r.csv"),
                 "--csv-rate", "4"]) == 0
    plan = load_plan(stored / "p.json")
    rows = _table(stored / "r.csv")
    per_robot = len(np.arange(0, plan.horizon * plan.dt + 1e-9, 0.25))
    assert len(rows) == 1 + len(plan.robots) * per_robot
    assert "wrote" in capsys.readouterr().out


def test_the_header_is_the_union_of_the_robots_columns(stored, monkeypatch):
    from ltlplan.plans import export

    plan = load_plan(stored / "p.json")
    own = export.csv_rows
    first = next(iter(plan.robots))

    def uneven(part, *, rate=None):  # one robot with a column the other lacks (a unicycle's heading)
        rows = own(part, rate=rate)
        if part is plan.robots[first]:
            rows = [rows[0] + ["theta [rad]"]] + [r + ["0.5"] for r in rows[1:]]
        return rows

    monkeypatch.setattr(export, "csv_rows", uneven)
    rows = team_csv_rows(plan)
    assert rows[0][-1] == "theta [rad]" and rows[0].count("theta [rad]") == 1
    assert {r[-1] for r in rows[1:] if r[0] == first} == {"0.5"}
    assert {r[-1] for r in rows[1:] if r[0] != first} == {""}


def test_the_animation_has_a_frame_per_substep_for_the_team(stored, tmp_path):
    from PIL import Image

    plan = load_plan(stored / "p.json")
    with Image.open(stored / "p.gif") as im:
        assert im.n_frames == len(frame_schedule(plan))
    count = animate_team_plan(plan, load_world(WORLD), str(tmp_path / "a.gif"), substeps=1, loop_repeats=1)
    assert count == len(frame_schedule(plan, substeps=1, loop_repeats=1)) and (tmp_path / "a.gif").stat().st_size


def test_tight_pairs_are_those_within_five_percent_above_the_separation():
    at = {"a": np.array([0.0, 0.0]), "b": np.array([1.0 + TIGHT * 0.99, 0.0]), "c": np.array([5.0, 0.0]),
          "d": np.array([5.0, 1.2])}
    assert [(i, j) for i, j, _ in tight_pairs(at, 1.0)] == [("a", "b")]
    assert tight_pairs(at, 0.0) == []  # no separation, nothing is tight


def test_a_failing_output_leaves_none_of_the_others(stored, tmp_path):
    csv_out = tmp_path / "t.csv"
    code = main(["plot", str(stored / "p.json"), "--world", str(WORLD), "--csv", str(csv_out),
                 "--animate", str(tmp_path / "missing" / "a.gif")])
    assert code == 2 and not csv_out.exists()


def test_a_team_plan_without_a_trajectory_has_nothing_to_export(tmp_path, capsys):
    out = tmp_path / "u.json"
    code = main(["run", str(TEAMS / "locked_out.ltl"), "--world", str(TEAMS / "two_rooms.json"), "--out", str(out),
                 "--csv", str(tmp_path / "u.csv"), "-q"])
    assert code == 3 and not (tmp_path / "u.csv").exists()
    assert "no " in capsys.readouterr().err
    code = main(["plot", str(out), "--world", str(TEAMS / "two_rooms.json"), "--csv", str(tmp_path / "v.csv")])
    assert code == 2 and not (tmp_path / "v.csv").exists()


def test_the_report_names_the_stage_that_made_the_team_plan():
    from ltlplan.cli.run import TEAM_STAGES, _team_stage

    assert _team_stage("delays") == TEAM_STAGES["delays"]
    assert _team_stage("assignment+repair") == "a robot named for each station; " + TEAM_STAGES["repair"]
    assert all(_team_stage(k) != _team_stage(None) for k in TEAM_STAGES)
    assert not any("not built" in words for words in TEAM_STAGES.values())
