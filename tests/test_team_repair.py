"""The team repair's mechanisms: sides steered by an LP, several free robots at once, a robot kept on its route."""

from __future__ import annotations

import time

import numpy as np
import pytest

from benchmarks.scenarios.teams import scenario
from ltlplan.discrete.team import TeamEncoder, cell_geometry
from ltlplan.errors import TimeLimitReached
from ltlplan.planner import search
from ltlplan.planner.team import own_part, split
from ltlplan.planner.team_joint import Tally
from ltlplan.planner.team_priorities import combine, partners, too_close_on_paths
from ltlplan.planner.team_repair import repair
from ltlplan.planner.team_runs import settled
from ltlplan.spec import parse
from ltlplan.spec.transform import conjunction
from ltlplan.verify import verify_team_plan
from ltlplan.world import World
from tests.test_team_joint import GRAPHS, all_models, brute_force
from tests.test_verify_team import part, single, team_world


def _swap(n: int):
    """The swap scenario's world, formula, each robot's conjuncts and each robot's own plan."""
    sc = scenario("swap", n, 0.5)
    world = World.from_dict(sc.world)
    formula = parse(sc.formula)
    parts, _ = split(formula, world)
    plans = {r: search.plan(world.view(r), own_part(parts[r], r, world), timeout=60) for r in world.robots}
    assert all(p.status == "sat" for p in plans.values())
    return sc, world, parts, plans


def _repair(world, free, pinned, parts, plans, spec: str, timeout: float = 60.0):
    """``repair`` of the robots ``free`` (their own plans) around the ``pinned`` plans, a verified team or None."""
    names = list(pinned) + list(free)
    sub = World(dim=world.dim, workspace=world.workspace, obstacles=world.obstacles, regions=world.regions,
                source=world.source, robots={n: world.robots[n] for n in names}, separation=world.separation)
    tally = Tally()
    team = repair(sub, {n: plans[n] for n in free}, conjunction([c for n in free for c in parts[n]]),
                  {n: settled(p) for n, p in pinned.items()},
                  check=conjunction([c for n in names for c in parts[n]]), spec=spec, samples_only=False,
                  explain_method="dilate", deadline=time.perf_counter() + timeout, tally=tally)
    return sub, team, tally


def test_a_robot_is_repaired_around_a_robot_crossing_the_same_door_at_its_own_bound():
    """r1 meets r0 in the door: with SAT choosing the sides its repair enumerated side choices for a minute."""
    sc, world, parts, plans = _swap(4)
    sub, team, tally = _repair(world, ["r1"], {"r0": plans["r0"]}, parts, plans, sc.formula)
    assert team is not None, tally.failures[-3:]
    assert team.horizon <= plans["r1"].horizon + 2
    assert verify_team_plan(team, sub, conjunction(parts["r0"] + parts["r1"])).ok


def test_two_free_robots_are_repaired_together():
    """The pair repair plans both robots of a head-on swap at once (nothing pinned): each alone would pass through the other."""
    sc, world, parts, plans = _swap(2)
    team, _ = combine(plans, world, spec=sc.formula, semantics="ltl", free_end=False)
    assert not verify_team_plan(team, world, sc.formula).ok  # their own plans collide
    sub, team, tally = _repair(world, ["r0", "r1"], {}, parts, plans, sc.formula)
    assert team is not None, tally.failures[-3:]
    assert set(team.robots) == {"r0", "r1"}
    assert verify_team_plan(team, world, sc.formula).ok


def test_within_keeps_a_robot_in_the_allowed_cells_only_while_assumed():
    formula = parse("G F a")
    with TeamEncoder(GRAPHS, formula) as enc:
        keep = enc.within("x", {0, 1}, 3)
        kept = set()
        while (cand := enc.solve_team(3, assumptions=[keep])) is not None:
            kept.add((cand.cells["x"], cand.cells["y"], cand.loop))
            enc.block_team(cand)
    every = brute_force(formula, 3)
    assert kept == {m for m in every if set(m[0]) <= {0, 1}}
    assert any(2 in m[0] for m in every)
    with TeamEncoder(GRAPHS, formula) as enc:
        enc.within("x", {0, 1}, 3)  # not assumed: no model is lost
        assert all_models(enc, 3) == every


def test_a_crossing_between_far_samples_is_too_close_on_the_paths():
    """Two robots swap places along one line: their samples are 4 m apart, their chords cross at step 0."""
    world = team_world({"r0": single([1, 5]), "r1": single([5, 5])}, separation=0.5)
    team, _ = combine({"r0": part(world, "r0", [[1, 5], [5, 5]]), "r1": part(world, "r1", [[5, 5], [1, 5]])},
                      world, spec="true", semantics="ltl", free_end=True)
    assert team is not None
    why = too_close_on_paths(team, world, "r1")
    assert why is not None and "step 0" in why
    apart, _ = combine({"r0": part(world, "r0", [[1, 5], [1, 7]]), "r1": part(world, "r1", [[5, 5], [5, 3]])},
                       world, spec="true", semantics="ltl", free_end=True)
    assert too_close_on_paths(apart, world, "r1") is None


def test_partners_are_the_robots_met_first():
    world = team_world({"r0": single([1, 5]), "r1": single([9, 5]), "r2": single([5, 9])}, separation=0.5)
    plans = {"r0": part(world, "r0", [[1, 5], [1, 5], [1, 5]]),  # r2 reaches it at sample 2
             "r1": part(world, "r1", [[9, 5], [5, 7], [5, 7]])}  # r2 passes it at sample 1
    mover = part(world, "r2", [[5, 9], [5, 7.2], [1, 5.2]])
    assert partners(plans, "r2", mover, world) == ["r1", "r0"]


def test_the_geometry_gives_nothing_past_its_stop():
    cells = {"a": [np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])],
             "b": [np.array([[2.0, 0.0], [3.0, 0.0], [2.0, 1.0], [3.0, 1.0]])]}
    assert cell_geometry(["a", "b"], cells, 1.5, 2, stop=time.perf_counter() + 60).near[("a", "b")] == {(0, 0)}
    with pytest.raises(TimeLimitReached):
        cell_geometry(["a", "b"], cells, 1.5, 2, stop=time.perf_counter() - 1)
