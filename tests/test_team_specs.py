"""The team missions of specs/teams/ through the CLI: each answer, each sat plan re-verified from its file."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

import pytest

from ltlplan.cli.main import main
from ltlplan.world import load_world

TEAMS = Path(__file__).resolve().parent.parent / "specs" / "teams"

CASES = [
    ("separate_patrols", "two_rooms", 0),
    ("swap", "swap", 0),
    ("swap_kept_apart", "two_rooms", 0),
    ("locked_out", "two_rooms", 3),
    ("coprime_patrols", "patrols", 0),
    ("swap_pocket", "pocket", 0),
    ("doorway", "doorway", 0),
    ("exchange_corners", "corners", 0),
    ("drone_cart", "drone_ground", 0),
    ("swap_corridor", "corridor", 3),
    ("coverage", "stations", 0),
    ("fleet_patrol", "stations", 0),
]

#: Why each unsat mission is unsat, as the CLI prints it.
REASONS = {
    "locked_out": "reason: the part of robot 'bob' alone (F a & G !door) is unsat",
    "swap_corridor": "reason: no run of the team's cells keeps the robots d apart and satisfies the formula",
}


def test_every_team_spec_is_listed():
    assert {p.stem for p in TEAMS.glob("*.ltl")} == {spec for spec, _, _ in CASES}


@pytest.mark.parametrize("spec, world, code", CASES)
def test_a_team_mission_through_the_cli(spec, world, code, tmp_path, capsys):
    spec_file, world_file, out = TEAMS / f"{spec}.ltl", TEAMS / f"{world}.json", tmp_path / "plan.json"
    assert main(["run", str(spec_file), "--world", str(world_file), "--out", str(out), "--timeout", "60"]) == code
    printed = capsys.readouterr().out
    data = json.loads(out.read_text())
    assert data["format"] == 3 and set(data["robots"]) == set(load_world(world_file).robots)
    if code == 0:
        assert main(["verify", str(out), "--world", str(world_file), "--spec", str(spec_file)]) == 0
        assert "ok:" in capsys.readouterr().out
        # the plan is the team's, not one robot's: dropping a robot is a violation
        data["robots"].pop(sorted(data["robots"])[0])
        out.write_text(json.dumps(data))
        assert main(["verify", str(out), "--world", str(world_file), "--spec", str(spec_file)]) == 1
    else:
        assert REASONS[spec] in printed


def test_the_kept_apart_swap_keeps_its_distance_and_the_plot_draws_it(tmp_path):
    world_file = TEAMS / "two_rooms.json"
    out, png = tmp_path / "plan.json", tmp_path / "plan.png"
    assert main(["run", str(TEAMS / "swap_kept_apart.ltl"), "--world", str(world_file), "--out", str(out), "-q",
                 "--plot", str(png)]) == 0
    assert png.stat().st_size > 0
    from ltlplan.planner import load_plan
    from ltlplan.world.paths import control_points
    from ltlplan.verify.team import closest_approach

    plan, world = load_plan(out), load_world(world_file)
    gaps = [closest_approach(control_points(world.robots["alice"], plan.robots["alice"].states, t),
                             control_points(world.robots["bob"], plan.robots["bob"].states, t))[0]
            for t in range(plan.horizon)]
    assert min(gaps) >= world.separation * (1 - 1e-9)
    assert main(["plot", str(out), "--world", str(world_file), "--out", str(tmp_path / "again.png")]) == 0


def test_a_team_plan_file_records_its_world_and_fits_only_a_team_world_like_it(tmp_path, capsys):
    world_file, spec_file = TEAMS / "swap.json", TEAMS / "swap.ltl"
    out = tmp_path / "plan.json"
    assert main(["run", str(spec_file), "--world", str(world_file), "--out", str(out), "-q"]) == 0
    assert main(["verify", str(out), "--world", str(world_file), "--spec", str(spec_file), "--strict-world"]) == 0
    # the same plan in the other team world: another world (refused with --strict-world)
    other = TEAMS / "two_rooms.json"
    assert main(["verify", str(out), "--world", str(other), "--spec", str(spec_file), "--strict-world"]) == 2
    assert "planned in another world" in capsys.readouterr().err
    # a team plan in a one-robot world does not fit: a located error, exit 2
    one = tmp_path / "one.json"
    doc = json.loads(world_file.read_text())
    doc["robot"] = doc.pop("robots")["alice"]
    one.write_text(json.dumps(doc))
    assert main(["plot", str(out), "--world", str(one), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "a team plan" in err or "team world" in err


def _own_period(states, loop: int) -> int:
    """The least p with ``states[t + p] == states[t]`` on the whole loop: the robot's own period in the team's lasso."""
    K = len(states) - 1
    return next(p for p in range(1, K - loop + 1) if (K - loop) % p == 0
                and np.allclose(states[loop + p:], states[loop:K + 1 - p]))


def test_patrols_on_coprime_periods_are_judged_on_the_refined_word():
    """Each robot's patrol on its own period, coprime to the other's, side by side on their lcm: on some step both
    switch at different points, so the X-free mission is judged on the refined word, and the one-switch rule (a
    formula with X) refuses the same plan."""
    from ltlplan import plan as plan_one
    from ltlplan.planner.team_priorities import combine
    from ltlplan.verify import verify_team_plan

    world = load_world(TEAMS / "patrols.json")
    spec = (TEAMS / "coprime_patrols.ltl").read_text().strip()
    own = {"alice": plan_one(world.view("alice"), "G F a & G F b", timeout=60),
           "bob": plan_one(world.view("bob"), "G F c & G F d", timeout=60)}
    assert all(p.found for p in own.values())
    periods = [p.horizon - p.loop for p in own.values()]
    if math.gcd(*periods) != 1:
        pytest.skip(f"the robots' own periods {periods} are not coprime: the case this test is about did not arise")
    team, why = combine(own, world, spec=spec, semantics="ltl", free_end=False)
    assert team is not None, why
    assert team.horizon - team.loop == math.lcm(*periods)
    assert [_own_period(team.robots[n].states, team.loop) for n in ("alice", "bob")] == periods
    assert verify_team_plan(team, world, spec).ok
    v = verify_team_plan(team, world, f"({spec}) & X true")
    assert not v.ok and "the team's labels: the labels switch more than once" in v.violation


def test_loops_of_coprime_periods_are_planned_on_one_period_not_their_lcm(tmp_path):
    """The planner re-times the shorter loops to the longest period (planner/team_periods.py): the team's loop
    is one period long, each robot's run repeats on it, and the plan verifies from its file."""
    from ltlplan.planner import load_plan

    world_file, spec_file = TEAMS / "stations.json", TEAMS / "fleet_patrol.ltl"
    out = tmp_path / "plan.json"
    assert main(["run", str(spec_file), "--world", str(world_file), "--out", str(out), "-q", "--timeout", "60"]) == 0
    plan = load_plan(out)
    periods = {n: _own_period(p.states, plan.loop) for n, p in plan.robots.items()}
    assert set(periods.values()) == {plan.horizon - plan.loop}  # every robot repeats on the team's one period
    assert main(["verify", str(out), "--world", str(world_file), "--spec", str(spec_file)]) == 0


def test_a_batch_over_a_team_world_records_the_teams_answers_and_resumes(tmp_path, capsys):
    """``ltlplan batch`` goes through the dispatcher: each record holds the team's status (sat and unsat by the
    decomposed planner, sat by the joint search for a mission that does not split), a sat record's plan file is a
    verified team plan, and a sweep cut short resumes with the pairs not yet recorded."""
    from ltlplan.batch import read_records
    from ltlplan.planner import TeamPlan, load_plan, verify_plan

    joint = tmp_path / "someone_in_c.ltl"
    joint.write_text("F c\n")  # "some robot in c": no per-robot split
    world = str(TEAMS / "two_rooms.json")
    specs = [str(TEAMS / "separate_patrols.ltl"), str(TEAMS / "locked_out.ltl"), str(joint)]
    expected = {specs[0]: "sat", specs[1]: "unsat", specs[2]: "sat"}
    out, plans = tmp_path / "results.jsonl", tmp_path / "plans"
    args = ["batch", *specs, "--world", world, "--jobs", "1", "--out", str(out), "--plans-dir", str(plans), "-q",
            "--timeout", "60"]
    assert main(args) == 0  # unknown and unsat are answers, not errors
    records, _ = read_records(str(out))
    assert {r["spec"]: r["status"] for r in records} == expected
    by_spec = {r["spec"]: r for r in records}
    assert by_spec[specs[2]]["stats"].get("stopped_in") is None  # planned by the joint search
    assert "the part of robot 'bob' alone" in by_spec[specs[1]]["stats"]["unsat_reason"]
    sat = by_spec[specs[0]]
    p = load_plan(sat["plan"])
    assert isinstance(p, TeamPlan) and p.horizon == sat["horizon"] and p.loop == sat["loop"]
    assert verify_plan(p, load_world(world), (TEAMS / "separate_patrols.ltl").read_text()).ok
    # cut the sweep after its first record, in the middle of the second line: the rerun plans only what is missing
    lines = out.read_text().splitlines(keepends=True)
    out.write_text(lines[0] + lines[1][: len(lines[1]) // 2])
    capsys.readouterr()
    assert main(args) == 0
    again, _ = read_records(str(out))
    assert {r["spec"]: r["status"] for r in again} == expected and len(again) == 3
    assert again[0] == records[0]  # the record kept is not planned again


def test_the_drone_and_the_cart_share_the_hall_the_cart_on_its_floor(tmp_path):
    """A 3D team of two models: the cart (a custom model with no vertical input) keeps its height, the drone flies;
    never both in the door, 1 m apart along both paths."""
    world_file, spec_file = TEAMS / "drone_ground.json", TEAMS / "drone_cart.ltl"
    out = tmp_path / "plan.json"
    assert main(["run", str(spec_file), "--world", str(world_file), "--out", str(out), "-q", "--timeout", "60"]) == 0
    from ltlplan.planner import load_plan
    from ltlplan.verify.team import closest_approach
    from ltlplan.world.paths import control_points

    plan, world = load_plan(out), load_world(world_file)
    cart, drone = plan.robots["cart"].states, plan.robots["drone"].states
    assert np.allclose(cart[:, 2], 0.4) and drone.shape[1] == 6 and world.dim == 3
    assert world.regions["dock"].contains(cart[-1, :3]) and world.regions["perch"].contains(drone[-1, :3])
    gaps = [closest_approach(control_points(world.robots["drone"], drone, t),
                             control_points(world.robots["cart"], cart, t))[0] for t in range(plan.horizon)]
    assert min(gaps) >= world.separation * (1 - 1e-9)
