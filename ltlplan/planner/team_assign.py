"""Assignment for "some robot" missions: name a robot for each plain region atom, so that the mission splits.

A plain region atom ``r`` holds when some robot is in r, so robot i's atom
``i.r`` implies it.  In negation normal form (:func:`~ltlplan.spec.transform.nnf`),
where every operator is monotone in its operands, replacing a *positive*
occurrence of ``r`` by ``i.r`` therefore gives a formula that implies the
original on every team word: every plan of the strengthened mission is a plan
of the mission posed.  A *negative* occurrence ``!r`` is exactly ``!r0.r &
... & !r(N-1).r`` (no robot is in r), an equivalence.  :func:`strengthen` names
one robot per conjunct with positive plain atoms (so that the conjunct reads
one robot: the mission splits), replaces the negative ones by the conjunction,
and spreads ``G`` over ``&`` (``G (a & b)`` ≡ ``G a & G b``) so that
``G !hazard`` becomes one conjunct per robot.

The robot of a conjunct: the robot whose atoms it already reads when it reads
one robot's; else by a balanced nearest-first rule (:func:`assign`): the pairs
(conjunct, robot) by the distance from the robot's start to the conjunct's
nearest plain region, each robot taking at most ⌈m/N⌉ of the m conjuncts.

The strengthened mission is stronger than the one posed: its ``unsat`` says
nothing about the original (the caller goes on to the joint search), its plans
are verified against the original.
"""

from __future__ import annotations

import math

import numpy as np

from ltlplan.spec.formula import Always, And, Atom, Binary, Formula, Not, Unary
from ltlplan.spec.transform import atoms, conjunction, conjuncts, nnf, polarities


def positive_plain(f: Formula, regions) -> frozenset[str]:
    """The plain region atoms (names in ``regions``) with a positive occurrence in ``f``'s NNF."""
    return frozenset(a for a, signs in polarities(f).items() if True in signs) & frozenset(regions)


def owners(f: Formula, robots) -> frozenset[str]:
    """The robots (of ``robots``) whose own atoms ``i.r`` ``f`` reads."""
    return frozenset(a.partition(".")[0] for a in atoms(f) if "." in a and a.partition(".")[0] in robots)


def named(f: Formula, robot: str | None, robots, regions) -> Formula:
    """The NNF formula ``f`` with each positive plain atom ``r`` read as ``robot.r`` and each ``!r`` as ``⋀_i !i.r``.

    Plain atoms are the names in ``regions``; ``robot`` may be None when ``f`` has no positive plain atom.
    """
    if isinstance(f, Atom) and f.name in regions:
        return Atom(f"{robot}.{f.name}")
    if isinstance(f, Not) and isinstance(f.arg, Atom):
        if f.arg.name in regions:
            return conjunction([Not(Atom(f"{i}.{f.arg.name}")) for i in robots])
        return f
    if isinstance(f, Unary):
        return type(f)(named(f.arg, robot, robots, regions))
    if isinstance(f, Binary):
        return type(f)(named(f.left, robot, robots, regions), named(f.right, robot, robots, regions))
    return f


def spread(f: Formula) -> list[Formula]:
    """``f`` as a list of conjuncts: ``a & b`` is a's and b's, ``G (a & b)`` is ``G a``'s and ``G b``'s."""
    if isinstance(f, And):
        return spread(f.left) + spread(f.right)
    if isinstance(f, Always):
        return [Always(g) for g in spread(f.arg)]
    return [f]


def distance_to(region, p) -> float:
    """The distance from the point p to the bounding box of ``region`` (a shape)."""
    lo, hi = (np.asarray(v, float) for v in region.bounds)
    p = np.asarray(p, float)
    return float(np.linalg.norm(np.maximum(np.maximum(lo - p, p - hi), 0.0)))


def assign(stations: dict[int, frozenset[str]], world) -> dict[int, str]:
    """A robot for each station (``{key: its plain regions}``): nearest start first, at most ⌈m/N⌉ each."""
    robots = list(world.robots)
    if not stations:
        return {}
    cap = math.ceil(len(stations) / len(robots))
    starts = {n: np.asarray(world.robots[n].x0, float)[list(world.robots[n].position)] for n in robots}
    pairs = sorted((min(distance_to(world.regions[r], starts[n]) for r in regions), key, k)
                   for key, regions in stations.items() for k, n in enumerate(robots))
    out: dict[int, str] = {}
    load = dict.fromkeys(robots, 0)
    for _, key, k in pairs:
        n = robots[k]
        if key in out or load[n] >= cap:
            continue
        out[key] = n
        load[n] += 1
    return out


def strengthen(formula: Formula, world) -> Formula | None:
    """The mission with a robot named for each plain region atom (module docstring), or None if it has none.

    None too when the formula reads a team atom (a count): a count has no robot of its own.
    """
    robots, regions = tuple(world.robots), frozenset(world.regions)
    parts = [nnf(c) for c in conjuncts(formula)]
    read = set().union(*(atoms(c) for c in parts))
    if read & set(world.team_atoms) or not read & regions:
        return None
    own = {k: owners(c, robots) for k, c in enumerate(parts)}
    stations = {k: positive_plain(c, regions) for k, c in enumerate(parts)}
    free = {k: regs for k, regs in stations.items() if regs and not own[k]}
    chosen = assign(free, world)
    out = []
    for k, c in enumerate(parts):
        robot = chosen.get(k) or (min(own[k]) if own[k] else None)
        out += spread(named(c, robot, robots, regions))
    return conjunction(out)


__all__ = ["strengthen", "assign", "named", "spread", "positive_plain", "owners"]
