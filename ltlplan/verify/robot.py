"""One robot's part of a plan in its own world: its stated robot, its numbers, its samples and its path pieces.

Items 2–5 of :mod:`ltlplan.verify.verifier`; the team verifier
(:mod:`ltlplan.verify.team`) runs them for every robot of a team.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ltlplan.errors import TimeLimitReached, WorldError
from ltlplan.options import StoppedIn
from ltlplan.plans import Plan
from ltlplan.plans.fileformat import times_problem
from ltlplan.verify import geometry as geo
from ltlplan.verify.claims import robot_mismatch
from ltlplan.verify.motion import state_checks
from ltlplan.verify.pathcheck import fmt_point, piece_events, piece_safety, sample_safety, switch_problem, world_pieces
from ltlplan.verify.question import TOLERANCE, geometry_tolerance, recompute_labels
from ltlplan.world.paths import control_points, path_of


@dataclass(frozen=True, eq=False)
class RobotCheck:
    """What :func:`check_robot` found: the first violation (or None) and what the run's checks need.

    ``labels`` are the recomputed regions of every sample (all regions), ``word`` their part in the atoms
    ``ap``, ``ctrl`` the control points of each path piece, ``events`` each piece's label switches
    (:func:`~ltlplan.verify.pathcheck.piece_events`; empty with ``samples_only``).
    """

    violation: str | None
    labels: tuple[frozenset[str], ...] = ()
    word: tuple[frozenset[str], ...] = ()
    ctrl: tuple[np.ndarray, ...] = ()
    events: tuple[tuple, ...] = ()


def check_robot(plan: Plan, world, ap: frozenset[str], *, samples_only: bool = False, tol: float = TOLERANCE,
                where: str = "", deadline: float | None = None) -> RobotCheck:
    """One robot's checks (items 2–5 of :mod:`ltlplan.verify.verifier`) of a sat ``plan`` in its own one-robot ``world``.

    ``ap`` are the regions whose labels must be faithful (the spec's atoms for one robot; for a team the regions
    the spec reads of this robot); ``where`` prefixes every message (``"robot 'alice': "``); past ``deadline``
    (:func:`time.perf_counter`) the path pieces' checks stop with :class:`~ltlplan.errors.TimeLimitReached`.
    """
    robot = world.robot
    bad = _numbers_problem(plan, robot, tol)
    if bad:
        return RobotCheck(where + bad)
    eps = geometry_tolerance(world)
    g = world_pieces(world)
    P = plan.states[:, list(robot.position)]
    p0 = np.asarray(robot.p0, float)
    at_start = [float(np.linalg.norm(p - p0)) <= eps for p in P]
    bad = _sample_problem(plan, world, g, ap, P, at_start, eps)
    if bad:
        return RobotCheck(where + bad)
    labels = recompute_labels(world, P)
    bad = _label_problem(plan, world, ap, P, labels, eps)
    if bad:
        return RobotCheck(where + bad, labels)
    word = tuple(w & ap for w in labels)
    ctrl = tuple(control_points(robot, plan.states, t) for t in range(plan.horizon))
    events: list = []
    if not samples_only:
        bad = _piece_problem(robot, g, P, ctrl, word, ap, p0, eps, deadline, events)
        if bad:
            return RobotCheck(where + bad, labels)
    return RobotCheck(None, labels, word, ctrl, tuple(events))


def _numbers_problem(plan: Plan, robot, tol: float) -> str | None:
    """Items 2–3: the stated robot and time stamps, the shapes, and the run's numbers (:func:`state_checks`)."""
    A, B = np.asarray(robot.A, float), np.asarray(robot.B, float)
    n, m = B.shape
    K = plan.horizon
    X, U = plan.states, plan.inputs
    bad = robot_mismatch(plan.dynamics, robot) or (
        plan.file_times is not None
        and times_problem(plan.file_times, K, getattr(robot, "dt", None), owner="the world's robot"))
    if bad:
        return bad
    if X.shape != (K + 1, n):
        return f"states: expected shape ({K + 1}, {n}) for horizon {K}, got {X.shape}"
    if K > 0 and U.shape != (K, m):
        return f"inputs: expected shape ({K}, {m}) for horizon {K}, got {U.shape}"
    if len(plan.cells) != K + 1 or len(plan.labels) != K + 1:
        return f"cells and labels must have {K + 1} entries each"
    if plan.loop is not None and not 0 <= plan.loop < K:
        return f"loop: {plan.loop} is not in 0..{K - 1}"
    return state_checks(plan, robot, A, B, tol)


def _sample_problem(plan: Plan, world, g, ap, P: np.ndarray, at_start: list[bool], eps: float) -> str | None:
    """Item 4's positions: every sample in free space, the plan's labels regions, no sample on a region's boundary."""
    near = g.near(P[:, None, :], eps)
    for t, p in enumerate(P):
        if at_start[t]:
            continue  # x0's own position is in free space (checked above); it may lie on a wall
        bad = sample_safety(g, p, eps, near.blockers(t))
        if bad:
            return f"step {t}: position {fmt_point(p)} {bad}"
    for t, names in enumerate(plan.labels):
        strange = sorted(set(names) - set(world.regions))
        if strange:
            return f"step {t}: labels {sorted(names)} in the plan name {strange}, which are not regions of the world"
    steps = [t for t in range(1, plan.horizon + 1) if not at_start[t]]
    names = sorted(ap)
    if not steps or not names:
        return None
    D = np.column_stack([geo.boundary_distances(world.label_shapes[r], P[steps]) for r in names])
    on = D <= eps
    if not on.any():
        return None
    i, j = np.unravel_index(int(np.argmax(on)), on.shape)  # the first (step, region) in the order of steps, then names
    t, r, d = steps[i], names[j], float(D[i, j])
    return (
        f"step {t}: position {fmt_point(P[t])} lies on the boundary of region {r!r} (distance {d:.3g} <= {eps:.3g}):"
        " a sample away from x0 must lie clearly inside or outside every region of the spec"
    )


def _label_problem(plan: Plan, world, ap, P: np.ndarray, labels, eps: float) -> str | None:
    """Item 4's labels: the plan's labels are the recomputed ones (a region off the spec may differ on its boundary)."""
    for t, (mine, theirs) in enumerate(zip(labels, plan.labels)):
        for r in sorted(set(world.regions)):
            if (r in mine) == (r in theirs):
                continue
            if r in ap or geo.boundary_distance(world.label_shapes[r], P[t]) > eps:
                return f"step {t}: labels {sorted(theirs)} in the plan, but position {fmt_point(P[t])} lies in {sorted(mine)}"
    return None


def _piece_problem(robot, g, P, ctrl, word, ap, p0, eps: float, deadline: float | None, events: list) -> str | None:
    """Item 5: every path piece in free space, its labels switching at most once; each piece's switches into ``events``."""
    kind = "arc" if path_of(robot).kind == "arc" else "segment"
    near = g.near(np.array(ctrl), eps) if ctrl else None
    for t in range(len(ctrl)):
        if deadline is not None and time.perf_counter() > deadline:
            raise TimeLimitReached("the time limit", stage=StoppedIn.VERIFICATION)
        what = f"the {kind} {fmt_point(P[t])} -> {fmt_point(P[t + 1])}"
        bad = piece_safety(g, ctrl[t], p0, eps, near.blockers(t))
        if bad:
            return f"step {t}: {what} {bad}"
        bad, found = piece_events(g, ctrl[t], word[t], word[t + 1], ap, p0, eps, near.regions(t))
        bad = bad or switch_problem([(s, r, k, ctrl[t]) for s, r, k in found], eps)
        if bad:
            return f"step {t}: along {what}, {bad}"
        events.append(found)
    return None


def check_start(world, *, path: str = "robot.x0") -> None:
    """x0 within state_bounds and in free space: an input error, as when a world file is read."""
    robot = world.robot
    x0 = np.asarray(robot.x0, float)
    if robot.state_bounds is not None:
        for i, (lo, hi) in enumerate(np.asarray(robot.state_bounds, float)):
            if not lo <= x0[i] <= hi:
                raise WorldError(
                    f"x0[{i}] = {x0[i]:g} is outside state_bounds[{i}] = [{lo:g}, {hi:g}]", source=world.source, path=path
                )
    p0 = x0[list(robot.position)]
    bad = world.body_clash(p0)
    if bad is not None:
        raise WorldError(f"the start position {fmt_point(p0)} {bad}", source=world.source, path=path)
