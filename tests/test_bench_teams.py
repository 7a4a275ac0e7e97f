"""The Teams benchmark: its scenario generators, the team MILP's check, and a tiny run of the section (not timed)."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest

from benchmarks import teams
from benchmarks.peers.team_milp import NORMALS, separation_violation
from benchmarks.scenarios.teams import FAMILIES, SEPARATION, scenario
from ltlplan.planner.team import split
from ltlplan.spec import parse
from ltlplan.world import World


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("n", [2, 4, 8, 16])
def test_every_scenario_is_a_team_world_whose_robots_start_free_and_apart(family, n):
    sc = scenario(family, n, 0.25)
    world = World.from_dict(sc.world)
    assert world.is_team and list(world.robots) == [f"r{i}" for i in range(n)]
    assert world.separation == SEPARATION and all(r.dt == 0.25 for r in world.robots.values())
    starts = {name: r.x0[:2] for name, r in world.robots.items()}
    for a, b in combinations(starts, 2):
        assert np.linalg.norm(starts[a] - starts[b]) >= 2 * SEPARATION
    for p in starts.values():
        assert world.in_workspace(p) and world.obstacle_hit(p, p) is None
    formula = parse(sc.formula)
    from ltlplan.plans.inputs import check_formula_atoms

    check_formula_atoms(formula, world)  # every atom names a robot and a region of the world
    parts, why = split(formula, world)
    assert (parts is None) == (family == "coverage"), why  # coverage couples the robots, the others split
    assert bool(sc.goals) == (family in teams.MILP_FAMILIES)
    assert sc == scenario(family, n, 0.25)  # deterministic
    for name, goal in sc.goals.items():  # a goal holds its robot, clear of the obstacles, apart from the others
        (x0, x1), (y0, y1) = sc.world["regions"][goal]["box"]
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        assert world.in_workspace(centre) and world.obstacle_hit(centre, centre) is None
    centres = [np.mean(sc.world["regions"][g]["box"], axis=1) for g in sc.goals.values()]
    assert all(np.linalg.norm(a - b) >= 2 * SEPARATION for a, b in combinations(centres, 2))


def test_the_field_is_one_instance_per_seed_with_its_obstacles_and_distant_goals():
    a, b = scenario("field", 16, 0.5, seed=1), scenario("field", 16, 0.5, seed=2)
    assert a.seed == 1 and a != b and a == scenario("field", 16, 0.5, seed=1)
    assert len(a.world["obstacles"]) == 30 and a.world["workspace"]["box"] == [[0.0, 40.0], [0.0, 40.0]]
    for i in range(16):
        start = np.array(a.world["robots"][f"r{i}"]["x0"][:2])
        goal = np.mean(a.world["regions"][f"g{i}"]["box"], axis=1)
        assert np.linalg.norm(start - goal) >= 10.0
    assert scenario("swap", 2, 0.5, seed=5) == scenario("swap", 2, 0.5)  # the seed is the field's only


def test_the_corridor_is_narrower_than_the_separation_and_holds_every_robot():
    for n in (2, 4, 16):
        sc = scenario("corridor", n)
        (x0, x1), (y0, y1) = sc.world["workspace"]["box"]
        assert y1 - y0 < SEPARATION and not sc.world["obstacles"]
        assert x1 - x0 >= n + 4 - 1e-9 or x1 - x0 == 10.0


def test_the_rooms_have_one_door_per_four_robots():
    for n, doors in ((2, 1), (4, 1), (8, 2), (16, 4)):
        assert len(scenario("swap", n).world["obstacles"]) == doors + 1


def test_a_bad_team_size_or_family_is_refused():
    with pytest.raises(ValueError, match="even number"):
        scenario("swap", 3)
    with pytest.raises(ValueError, match="unknown team family"):
        scenario("relay", 2)


def test_the_milp_check_finds_a_crossing_between_far_samples():
    world = World.from_dict(scenario("corners", 2).world)
    # head-on at 4 m/s: the samples are 2 m apart, the arcs' middle control points meet at (1, 0)
    a = np.array([[0.0, 0.0, 4.0, 0.0], [2.0, 0.0, 4.0, 0.0]])
    b = np.array([[2.0, 0.0, -4.0, 0.0], [0.0, 0.0, -4.0, 0.0]])
    assert np.linalg.norm(a[:, :2] - b[:, :2], axis=1).min() == 2.0
    assert "robots r0 and r1 at step 0: 0.0000 m apart" in separation_violation(world, {"r0": a, "r1": b})
    apart = b + np.array([0.0, 1.0, 0.0, 0.0])  # the same, 1 m to the side: always >= 1 m > d
    assert separation_violation(world, {"r0": a, "r1": apart}) is None
    assert np.allclose(np.linalg.norm(NORMALS, axis=1), 1.0) and len(NORMALS) == 8


def test_the_prioritized_baseline_assigns_coverage_round_robin():
    sc = scenario("coverage", 4)
    assert teams.assigned(sc) == "G F r0.s0 & G F r1.s1 & G F r2.s2 & G F r3.s3"
    assert teams.assigned(scenario("swap", 2)) == scenario("swap", 2).formula


def test_a_tiny_run_of_the_section_records_every_solver_and_renders_its_table():
    config = teams.TeamsConfig(sizes=(2,), dts=(0.5,), families=("swap", "coverage"), timeout=30.0,
                               milp_time_limit=60.0)
    assert teams.tasks(config) == [("swap", 2, 0.5, "ltlplan", 0), ("swap", 2, 0.5, "prioritized", 0),
                                   ("swap", 2, 0.5, "milp", 0), ("coverage", 2, 0.5, "ltlplan", 0),
                                   ("coverage", 2, 0.5, "prioritized", 0)]
    seeded = teams.TeamsConfig(sizes=(16,), dts=(0.5,), families=("field",), solvers=("ltlplan",), seeds=(0, 1, 2))
    assert teams.tasks(seeded) == [("field", 16, 0.5, "ltlplan", s) for s in (0, 1, 2)]
    seen = []
    result = teams.run(config, checkpoint=lambda r: seen.append(len(r["records"])))
    assert seen == [1, 2, 3, 4, 5]
    by = {(r["family"], r["solver"]): r for r in result["records"]}
    assert all(r["status"] in ("sat", "unsat", "unknown", "timeout") for r in by.values()), by
    milp = by["swap", "milp"]
    assert milp["status"] == "sat" and milp["horizon"] >= 1 and milp["milp_calls"] >= 1  # verified by _check
    assert by["coverage", "ltlplan"]["status"] != "unsat"  # nothing proven about a coupled mission by parts
    assert by["coverage", "prioritized"]["status"] == "sat"  # checked on the coverage mission itself
    for r in by.values():
        if r["solver"] != "milp":
            assert r["lp_calls"] >= 0 and r["sat_calls"] >= 0
    text = teams.render(result)
    assert "| mission | N | dt | ltlplan |" in text and "Targets (issue 24)" in text and "Load average" in text


def test_the_suite_runs_the_section_by_its_tasks_and_renders_its_block_only_when_measured():
    from benchmarks import report, suite

    config = suite.SuiteConfig(sections=("teams",), teams_sizes=(2,), teams_dts=(0.5,))
    keys = [t.key for t in suite.TASKS["teams"](config)]
    assert keys[:3] == ["teams/swap/2/0.5/ltlplan", "teams/swap/2/0.5/prioritized", "teams/swap/2/0.5/milp"]
    assert "teams/field/2/0.5/seed0/ltlplan" in keys and "teams/corridor/2/0.5/milp" in keys
    assert len(keys) == 16 and "teams" in suite.SECTIONS
    rec = {"section": "teams", "family": "swap", "n": 2, "dt": 0.5, "solver": "ltlplan", "status": "sat",
           "horizon": 14, "wall_s": 1.0, "lp_calls": 3, "sat_calls": 1}
    result = {"meta": {"load_average": {"start": [1.0, 1.0, 1.0], "end": [2.0, 2.0, 2.0]}},
              "config": config.as_dict(), "records": [rec]}
    block = report.render_sections(result)["teams"]
    assert "| swap | 2 | 0.5 | sat K=14, 1.0 s | 3 | 1 | — | — |" in block
    assert "Time limits: ltlplan and prioritized 60 s, team MILP 60 s" in block
    assert "teams" not in report.render_sections(dict(result, records=[]))


def test_the_targets_judge_the_field_over_its_seeds_and_the_corridor_by_its_proof():
    def rec(family, n, status, wall, seed=None, solver="ltlplan"):
        return {"family": family, "n": n, "dt": 0.5, "seed": seed, "solver": solver, "status": status,
                "horizon": 20, "wall_s": wall}

    records = [rec("field", 16, "sat", 10.0 + s, seed=s) for s in range(10)] + [rec("corridor", 2, "unsat", 1.5)]
    lines = teams.targets({"records": records})
    field = next(t for t in lines if t.startswith("16 robots"))
    assert "met (10 of 10 seeds sat within 60 s, slowest 19.0 s)" in field
    assert "unsat <= 5 s: met (unsat, 1.5 s)" in next(t for t in lines if "corridor" in t)
    records[3] = rec("field", 16, "unknown", 60.2, seed=3)
    records[-1] = rec("corridor", 2, "unknown", 1.5)
    lines = teams.targets({"records": records})
    assert "missed (9 of 10 seeds" in next(t for t in lines if t.startswith("16 robots"))
    assert "unsat <= 5 s: missed" in next(t for t in lines if "corridor" in t)
    assert "| field (seed 3) | 16 | 0.5 | unknown, 60.2 s |" in teams.table({"records": records})
    few = teams.targets({"records": [rec("field", 16, "sat", 1.0, seed=0)]})
    assert "fewer than 10 seeds measured" in next(t for t in few if t.startswith("16 robots"))
