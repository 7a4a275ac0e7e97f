"""The bundled world files and the scenario generators."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from ltlplan.abstraction import abstract, locate
from benchmarks.scenarios import GAP_WIDTH, MAZE_SIZE, WALL_THICKNESS, boxes_3d, maze, random_polygons
from ltlplan.world import World, load_world

WORLDS = Path(__file__).resolve().parent.parent / "specs" / "worlds"
FILES = sorted(WORLDS.glob("*.json"))


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_every_bundled_world_loads_without_warnings(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        world = load_world(path)
    assert world.source == str(path)
    G = abstract(world)
    assert locate(G, world.robot.p0)


def test_bundled_mazes_are_the_generator_output():
    for k in range(1, 5):
        assert json.loads((WORLDS / f"maze{k}.json").read_text()) == maze(k)


def start_cells(world, G):
    here = world.labels_at(world.robot.p0)
    return [c for c in locate(G, world.robot.p0) if G.cells[c].labels == here]


def reachable(G, sources, allowed=lambda c: True) -> set[int]:
    H = G.to_networkx().subgraph([c.id for c in G.cells if allowed(c)])
    out = set()
    for s in sources:
        if s in H:
            out |= nx.node_connected_component(H, s)
    return out


def test_rooms_world():
    world = load_world(WORLDS / "rooms.json")
    assert list(world.regions) == ["r1", "r2", "r3", "r4", "home", "goal", "charger", "hazard", "door"]
    assert world.robot.model == "double_integrator"
    assert "home" in world.labels_at(world.robot.p0)
    G = abstract(world)
    start = start_cells(world, G)
    assert start
    safe = reachable(G, start, lambda c: "hazard" not in c.labels)
    everything = reachable(G, start)
    for name in world.regions:
        carriers = {c for c in range(len(G.cells)) if name in G.cells[c].labels}
        assert carriers & everything, f"{name} unreachable"
        if name != "hazard":
            assert carriers & safe, f"{name} unreachable while avoiding hazard"
    # door is a doorway: outside every room, adjacent to r1 and r2 cells, and removing it
    # leaves r1 and r2 connected only through the other rooms
    door = {c for c in range(len(G.cells)) if "door" in G.cells[c].labels}
    rooms = {"r1", "r2", "r3", "r4"}
    assert all(not (G.cells[c].labels & rooms) for c in door)
    nbr_labels = set().union(*(G.cells[n].labels for c in door for n in G.neighbors(c)))
    assert {"r1", "r2"} <= nbr_labels
    r1r2 = reachable(G, start, lambda c: c.labels & {"r1", "r2", "door"} and "r3" not in c.labels and "r4" not in c.labels)
    without_door = reachable(G, start, lambda c: c.labels & {"r1", "r2"} and "door" not in c.labels)
    assert any("r2" in G.cells[c].labels for c in r1r2)
    assert not any("r2" in G.cells[c].labels for c in without_door)


def test_walled_goal_is_unreachable():
    world = load_world(WORLDS / "walled.json")
    G = abstract(world)
    goal = {c for c in range(len(G.cells)) if "goal" in G.cells[c].labels}
    assert goal and not (goal & reachable(G, start_cells(world, G)))


def test_room3d_world():
    world = load_world(WORLDS / "room3d.json")
    assert world.dim == 3 and set(world.regions) == {"goal", "home"}
    kinds = {o.kind for o in world.obstacles}
    assert {"box", "halfspaces", "vertices"} <= kinds
    G = abstract(world)
    goal = {c for c in range(len(G.cells)) if "goal" in G.cells[c].labels}
    assert goal & reachable(G, start_cells(world, G))
    assert "home" in world.labels_at(world.robot.p0)


def test_unicycle_world():
    world = load_world(WORLDS / "unicycle.json")
    assert world.robot.model == "unicycle" and world.robot.unicycle_x0 is not None
    G = abstract(world)
    goal = {c for c in range(len(G.cells)) if "goal" in G.cells[c].labels}
    assert goal & reachable(G, start_cells(world, G))


@pytest.mark.parametrize("k", range(0, 7))
def test_maze_generator(k):
    d = maze(k)
    world = World.from_dict(d)
    walls = [o for o in d["obstacles"]]
    assert len(walls) == k
    ws = box(0, 0, MAZE_SIZE, MAZE_SIZE)
    for i, wall in enumerate(walls, start=1):
        (x0, x1), (y0, y1) = wall["box"]
        assert math.isclose(y1 - y0, WALL_THICKNESS)
        assert math.isclose((y0 + y1) / 2, MAZE_SIZE * i / (k + 1))
        gap = ws.intersection(box(0, y0, MAZE_SIZE, y1)).difference(box(x0, y0, x1, y1))
        assert math.isclose(gap.area, GAP_WIDTH * WALL_THICKNESS)
        assert gap.centroid.x > MAZE_SIZE / 2 if i % 2 else gap.centroid.x < MAZE_SIZE / 2  # alternating sides
    assert world.robot.model == "double_integrator" and np.allclose(world.robot.x0, [2, 2, 0, 0])
    goal = world.regions["goal"]
    assert goal.bounds[0][0] > MAZE_SIZE / 2 and goal.bounds[0][1] > MAZE_SIZE / 2  # top right
    G = abstract(world)
    gcells = {c for c in range(len(G.cells)) if "goal" in G.cells[c].labels}
    assert gcells & reachable(G, start_cells(world, G))
    for model in ("single_integrator", "unicycle"):
        assert World.from_dict(maze(k, model=model)).robot.model == model


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_polygons_generator(seed):
    d = random_polygons(60, seed=seed)
    assert len(d["obstacles"]) == 60
    polys = [Polygon(o["polygon"]) for o in d["obstacles"]]
    assert all(p.is_valid for p in polys)
    tree = shapely.STRtree(polys)
    a, b = tree.query(polys, predicate="intersects")
    assert all(i == j for i, j in zip(a, b)), "obstacles must not touch or overlap"
    nonconvex = sum(1 for p in polys if p.convex_hull.area - p.area > 1e-9)
    assert 0 < nonconvex < len(polys)
    World.from_dict(d)
    assert random_polygons(60, seed=seed) == d  # deterministic


def test_boxes_3d_generator():
    d = boxes_3d(50, seed=0)
    assert len(d["obstacles"]) == 50
    world = World.from_dict(d)
    assert world.dim == 3 and world.obstacle_hit(world.robot.p0, world.robot.p0) is None
    assert boxes_3d(50, seed=0) == d


def test_the_examples_in_the_format_documentation_are_valid():
    import re

    text = (WORLDS.parent.parent / "docs" / "world-format.md").read_text()
    blocks = re.findall(r"```json\n(.*?)```", text, flags=re.S)
    first = json.loads(blocks[0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        World.from_dict(first)
        for line in blocks[1].strip().splitlines():  # one shape per line
            shape = json.loads(line)
            dim = 3 if ("box" in shape and len(shape["box"]) == 3) or ("vertices" in shape and len(shape["vertices"][0]) == 3) else 2
            d = {"workspace": {"box": [[-100, 100]] * dim}, "obstacles": [shape],
                 "robot": {"model": "single_integrator", "dt": 1, "x0": [99] * dim, "u_max": 1}}
            World.from_dict(d)
        custom = json.loads("{" + blocks[2] + "}")
        d = dict(first, robot=custom["robot"])
        assert World.from_dict(d).robot.n == 4
