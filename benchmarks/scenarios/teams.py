"""Team scenarios: world dicts and missions for N robots (the "Teams" benchmark and its tests).

Six families, each a deterministic function of the team size N, dt (and for ``field`` a seed):

* :func:`swap_rooms` — two rooms joined by doors in a 1 m wall (one 2 m door per four robots);
  half the robots start in each room and must end in the other, at their partner's start
  (``F G ri.gi``);
* :func:`exchange_corners` — an open square field with a central block and small obstacles; the
  robots start on a ring around the block and must end at the diametrically opposite point;
* :func:`patrols` — the rooms world (one door per four robots), each robot its own two stations in its
  own room, ``G F ri.ai & G F ri.bi``;
* :func:`coverage` — the rooms world with N stations ``s0 .. s(N-1)`` and the mission
  ``G F s0 & ... & G F s(N-1)`` over plain region names: "some robot visits each station
  infinitely often", which couples the robots (no conjunct reads one robot only);
* :func:`field` — a 40 m square field with 30 random box obstacles; N robots at random starts go to
  random goals and stay (``F G ri.gi``), the obstacles avoided; one instance per seed;
* :func:`corridor` — a corridor :data:`CORRIDOR_WIDTH` wide (narrower than the separation) between two
  dead ends, half the robots at each end, each going to the other end: no two robots can pass each
  other, so no plan exists (the proof must see the separation).

Every robot is a 2D double integrator (``u_max`` 1 m/s²) starting at rest; robots are named
``r0 .. r(N-1)`` and kept :data:`SEPARATION` apart.  :func:`scenario` returns a :class:`Scenario`
(the world dict, the formula text, and for the reach missions each robot's goal region).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from dataclasses import field as dataclass_field

import numpy as np

#: The least distance between any two robots (metres) in every scenario.
SEPARATION = 0.5
#: The robots' input bound (m/s²).
U_MAX = 1.0
#: The families, in the benchmark's order.
FAMILIES = ("swap", "corners", "patrols", "coverage", "field", "corridor")
#: The families whose instance depends on a seed.
SEEDED = ("field",)
#: The field family: side (metres), number of obstacles, least distances (metres) between starts, between
#: goals, and of a start or goal from any obstacle.
FIELD_SIDE, FIELD_OBSTACLES, FIELD_SPACING, FIELD_CLEARANCE = 40.0, 30, 2.0, 1.0
#: The corridor family's width (metres): 0.8 of the separation.
CORRIDOR_WIDTH = 0.8 * SEPARATION
#: A region's half-width (metres): goals and stations are 1 m squares.
HALF = 0.5


@dataclass(frozen=True)
class Scenario:
    """One team instance: ``world`` (a dict ``World.from_dict`` reads), ``formula`` and the reach goals.

    ``goals`` maps each robot to its goal region for the reach-and-stay families (swap, corners), where
    the mission is ``⋀_i F G ri.goal_i``; it is empty for patrols and coverage.
    """

    family: str
    n: int
    dt: float
    world: dict
    formula: str
    goals: dict = dataclass_field(default_factory=dict)
    seed: int | None = None


def _robot(p, dt: float) -> dict:
    """A 2D double integrator at rest at ``p``."""
    return {"model": "double_integrator", "dt": dt, "x0": [float(p[0]), float(p[1]), 0.0, 0.0], "u_max": U_MAX}


def _square(p, half: float = HALF) -> dict:
    """The box of half-width ``half`` around ``p``."""
    return {"box": [[p[0] - half, p[0] + half], [p[1] - half, p[1] + half]]}


def _check_n(n: int) -> int:
    if not isinstance(n, int) or n < 2 or n % 2:
        raise ValueError(f"a team scenario needs an even number of robots >= 2, got {n!r}")
    return n


def rooms(n: int) -> tuple[dict, list[tuple[float, float]], list[tuple[float, float]], float]:
    """The rooms layout for ``n`` robots: (workspace and walls, left starts, right starts, height).

    The field is 20 m wide and ``max(10, 1.5·n)`` m high; a 1 m wall at x = 10 has
    ``max(1, n // 4)`` doors 2 m wide, evenly spaced.  Half the robots start at
    x = 4 (left room), the others at x = 16, 1.5 m apart along y (n/2 rows), at least a
    metre from the wall's row ends.
    """
    n = _check_n(n)
    height = max(10.0, 1.5 * n)
    doors = max(1, n // 4)
    centres = [height * (k + 1) / (doors + 1) for k in range(doors)]
    edges = [0.0] + [c for centre in centres for c in (centre - 1.0, centre + 1.0)] + [height]
    walls = [{"name": f"wall{k}", "box": [[9.5, 10.5], [edges[2 * k], edges[2 * k + 1]]]}
             for k in range(doors + 1) if edges[2 * k + 1] > edges[2 * k]]
    half = n // 2
    ys = [height * (k + 0.5) / half for k in range(half)]
    base = {"workspace": {"box": [[0.0, 20.0], [0.0, height]]}, "obstacles": walls}
    return base, [(4.0, y) for y in ys], [(16.0, y) for y in ys], height


def _team(base: dict, starts, regions: dict, dt: float, description: str) -> dict:
    world = dict(base, description=description, regions=regions)
    world["robots"] = {f"r{i}": _robot(p, dt) for i, p in enumerate(starts)}
    world["separation"] = SEPARATION
    return world


def _reach(family: str, n: int, dt: float, base: dict, starts, ends, description: str) -> Scenario:
    goals = {f"r{i}": f"g{i}" for i in range(n)}
    regions = {f"g{i}": _square(p) for i, p in enumerate(ends)}
    formula = " & ".join(f"F G r{i}.g{i}" for i in range(n))
    return Scenario(family, n, dt, _team(base, starts, regions, dt, description), formula, goals)


def swap_rooms(n: int, dt: float = 0.5) -> Scenario:
    """N robots swap rooms through the doors: robot i ends at the start of its partner in the other room."""
    base, left, right, _ = rooms(n)
    starts = left + right
    ends = right + left
    return _reach("swap", n, dt, base, starts, ends,
                  f"{n} robots swap rooms through {len(base['obstacles']) - 1} door(s), {SEPARATION} m apart")


def exchange_corners(n: int, dt: float = 0.5) -> Scenario:
    """N robots on a ring of radius 8 m around a 4 m central block exchange diametrically opposite points.

    The field is 20 m × 20 m with the block at its centre and four 1 m posts on the diagonals
    (at 5.5 m from the centre), so the straight lines through the centre are blocked.
    """
    n = _check_n(n)
    c, radius = 10.0, 8.0
    points = [(c + radius * math.cos(2 * math.pi * (k + 0.5) / n), c + radius * math.sin(2 * math.pi * (k + 0.5) / n))
              for k in range(n)]
    ends = points[n // 2:] + points[: n // 2]
    posts = [{"name": f"post{k}", **_square((c + 3.9 * sx, c + 3.9 * sy))}
             for k, (sx, sy) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1)))]
    base = {"workspace": {"box": [[0.0, 20.0], [0.0, 20.0]]},
            "obstacles": [{"name": "block", "box": [[8.0, 12.0], [8.0, 12.0]]}] + posts}
    return _reach("corners", n, dt, base, points, ends,
                  f"{n} robots exchange opposite points around a central block, {SEPARATION} m apart")


def _stations(starts, *, towards: float) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Two stations per start: 1.2 m closer to the room's outer wall (x = ``towards``), 0.6 m above and below."""
    step = -1.2 if towards < 10 else 1.2
    return [((x + step, y - 0.6), (x + step, y + 0.6)) for x, y in starts]


def patrols(n: int, dt: float = 0.5) -> Scenario:
    """Every robot patrols its own two stations in its own room: ``G F ri.ai & G F ri.bi``."""
    base, left, right, _ = rooms(n)
    pairs = _stations(left, towards=0.0) + _stations(right, towards=20.0)
    regions = {}
    for i, (a, b) in enumerate(pairs):
        regions[f"a{i}"], regions[f"b{i}"] = _square(a, 0.3), _square(b, 0.3)
    formula = " & ".join(f"G F r{i}.a{i} & G F r{i}.b{i}" for i in range(n))
    world = _team(base, left + right, regions, dt, f"{n} robots, each patrolling its own two stations")
    return Scenario("patrols", n, dt, world, formula)


def coverage(n: int, dt: float = 0.5) -> Scenario:
    """N stations, one in front of each robot's start (0.8 m towards the outer wall), each visited by some robot."""
    base, left, right, _ = rooms(n)
    points = [(x - 0.8, y) for x, y in left] + [(x + 0.8, y) for x, y in right]
    regions = {f"s{j}": _square(p, 0.3) for j, p in enumerate(points)}
    formula = " & ".join(f"G F s{j}" for j in range(n))
    world = _team(base, left + right, regions, dt, f"{n} robots cover {n} stations (some robot at each)")
    return Scenario("coverage", n, dt, world, formula)


def _clear(p, boxes, clearance: float) -> bool:
    """True when ``p`` is at least ``clearance`` from every box ``((x0, x1), (y0, y1))``."""
    return all(max(x0 - p[0], p[0] - x1, y0 - p[1], p[1] - y1) >= clearance for (x0, x1), (y0, y1) in boxes)


def _spread(rng, count: int, boxes, *, side: float, spacing: float, clearance: float) -> list[tuple[float, float]]:
    """``count`` random points of the field, ``spacing`` apart and ``clearance`` from the boxes and the border."""
    points: list[tuple[float, float]] = []
    for _ in range(10_000 * count):
        if len(points) == count:
            return points
        p = tuple(float(v) for v in rng.uniform(clearance, side - clearance, 2))
        if _clear(p, boxes, clearance) and all(math.dist(p, q) >= spacing for q in points):
            points.append(p)
    raise ValueError(f"no room for {count} points {spacing} m apart in this field")


def field(n: int, dt: float = 0.5, seed: int = 0) -> Scenario:
    """N robots cross a 40 m field with 30 random boxes (1–3 m sides) from random starts to random goals.

    The boxes are drawn first (they may overlap); then the starts and the goals, each set
    :data:`FIELD_SPACING` apart and :data:`FIELD_CLEARANCE` from every box and the border, a
    robot's goal at least 10 m from its start.  The mission is ``⋀ F G ri.gi``.
    """
    if not isinstance(n, int) or n < 2:
        raise ValueError(f"the field scenario needs at least 2 robots, got {n!r}")
    rng = np.random.default_rng(seed)
    boxes = []
    for _ in range(FIELD_OBSTACLES):
        size = rng.uniform(1.0, 3.0, 2)
        corner = rng.uniform(0.0, FIELD_SIDE - size)
        boxes.append(((float(corner[0]), float(corner[0] + size[0])), (float(corner[1]), float(corner[1] + size[1]))))
    starts = _spread(rng, n, boxes, side=FIELD_SIDE, spacing=FIELD_SPACING, clearance=FIELD_CLEARANCE)
    for _ in range(1000):
        ends = _spread(rng, n, boxes, side=FIELD_SIDE, spacing=FIELD_SPACING, clearance=FIELD_CLEARANCE)
        if all(math.dist(a, b) >= 10.0 for a, b in zip(starts, ends)):
            break
    else:
        raise ValueError("no goals 10 m from their starts in this field")
    base = {"workspace": {"box": [[0.0, FIELD_SIDE], [0.0, FIELD_SIDE]]},
            "obstacles": [{"name": f"box{k}", "box": [list(bx), list(by)]} for k, (bx, by) in enumerate(boxes)]}
    sc = _reach("field", n, dt, base, starts, ends,
                f"{n} robots cross a {FIELD_SIDE:g} m field with {FIELD_OBSTACLES} random boxes (seed {seed}), "
                f"{SEPARATION} m apart")
    return replace(sc, seed=seed)


def corridor(n: int, dt: float = 0.5) -> Scenario:
    """Half the robots at each end of a corridor :data:`CORRIDOR_WIDTH` wide swap ends: no plan exists.

    The corridor is ``max(10, N + 4)`` m long; the robots of one end stand 1 m apart along it; robot i's
    goal is the start of its partner at the other end.  Two robots kept :data:`SEPARATION` apart cannot pass each other in a
    corridor narrower than that, so the answer is ``unsat``.
    """
    n = _check_n(n)
    length, w = max(10.0, n + 4.0), CORRIDOR_WIDTH
    left = [(0.5 + k, w / 2) for k in range(n // 2)]
    right = [(length - 0.5 - k, w / 2) for k in range(n // 2)]
    base = {"workspace": {"box": [[0.0, length], [0.0, w]]}, "obstacles": []}
    sc = _reach("corridor", n, dt, base, left + right, right + left,
                f"{n} robots swap the ends of a corridor {w:g} m wide, {SEPARATION} m apart: they cannot pass")
    goals = {f"g{i}": {"box": [[x - 0.3, x + 0.3], [0.0, w]]} for i, (x, _) in enumerate(right + left)}
    return replace(sc, world=dict(sc.world, regions=goals))


#: The generator of each family.
GENERATORS = {"swap": swap_rooms, "corners": exchange_corners, "patrols": patrols, "coverage": coverage,
              "field": field, "corridor": corridor}


def scenario(family: str, n: int, dt: float = 0.5, seed: int = 0) -> Scenario:
    """The instance of ``family`` (one of :data:`FAMILIES`) with ``n`` robots at time step ``dt``.

    ``seed`` chooses the instance of a :data:`SEEDED` family and is ignored by the others.
    """
    if family not in GENERATORS:
        raise ValueError(f"unknown team family {family!r}; known: {', '.join(FAMILIES)}")
    if family in SEEDED:
        return GENERATORS[family](n, dt, seed)
    return GENERATORS[family](n, dt)


__all__ = ["SEPARATION", "U_MAX", "FAMILIES", "SEEDED", "CORRIDOR_WIDTH", "Scenario", "rooms", "swap_rooms",
           "exchange_corners", "patrols", "coverage", "field", "corridor", "GENERATORS", "scenario"]
