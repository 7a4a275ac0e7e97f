"""OMPL kinodynamic planners (RRT, SST, KPIECE1, EST) on the world's exact model (a benchmark peer).

The robot is the world's discrete-time linear model, given to ``ompl.control``
as it is:

* state space ``R^n``, control space ``R^m`` with bounds ``±u_max``;
* propagation step = one model step (``dt``, or 1 when the model has none): the
  propagator applies ``x+ = A x + B u`` once per step of the requested duration;
  controls last 1..``max_control_steps`` steps;
* a state is valid iff it is finite, within the state bounds, its position is in
  the workspace and outside every obstacle's interior;
* a motion is valid iff every segment between consecutive step positions is
  clear of the obstacles.  OMPL's control planners only check states, so the
  propagator checks each step's segment (and, for a multi-step call, each
  intermediate state) itself and returns a NaN state — which the validity check
  rejects — when one fails.  ``propagateWhileValid``, which every planner here
  uses, propagates one step at a time and checks each, so no step goes unchecked;
* the goal is the position in the goal region (a sampleable goal: positions are
  drawn in the region, the other coordinates in the sampling box).

Every predicate is the world's own (``in_workspace``, ``obstacle_hit``,
``labels_at``) with the verifier's tolerance, so the collision model is exactly
the one the other peers and ltlplan are judged by.  A returned path is
re-simulated with our dynamics from ``x_0`` (one input per step), truncated at
the first sample in the goal and passed through
:func:`~benchmarks.peers.verify.check_reach`; a path that fails is counted as
a failure (status ``"rejected"``).

The state space needs finite bounds for sampling.  Position coordinates use the
workspace's bounding box; other coordinates use the state bounds where finite
and otherwise ``x0_i ± R_i``, where R is the largest change of each coordinate
reachable with ``|u| <= u_max`` within H steps and H is the first horizon at
which the reachable change of a position coordinate spans half the workspace's
largest side — for a double integrator the speed reached by accelerating fully
across half the workspace.  These bounds only shape sampling: states outside
them stay valid.

Two Python bindings exist: the classic Boost.Python ones (``ompl`` 1.x on PyPI)
and the nanobind ones (``ompl`` 2.x).  Both are supported; in ``ompl`` 2.0.x the
binding of ``ompl.control.SST`` has no constructor, so SST is only available
with the classic bindings (see :func:`available_planners`).
"""

from __future__ import annotations

import math
import multiprocessing
import time
import types
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from benchmarks.peers.problem import PeerResult, simulate
from benchmarks.peers.verify import GEOMETRY_TOLERANCE, TOLERANCE, check_reach, first_goal_step
from ltlplan.errors import SolverError
from ltlplan.world import Robot

PLANNERS = ("RRT", "SST", "KPIECE1", "EST")


def _modules():
    """``(ompl.base, ompl.control, ompl.util)``, or a SolverError naming the missing package."""
    try:
        from ompl import base as ob
        from ompl import control as oc
        from ompl import util as ou
    except ImportError as exc:  # ompl is the optional "bench" extra
        raise SolverError(f"OMPL is not installed (pip install 'ltlplan[bench]'): {exc}") from exc
    return ob, oc, ou


class _Bindings:
    """The few calls in which the classic (1.x) and nanobind (2.x) bindings differ."""

    def __init__(self) -> None:
        self.ob, self.oc, self.ou = _modules()
        self.classic = hasattr(self.ob, "StateValidityCheckerFn")

    def validity_checker(self, fn):
        return self.ob.StateValidityCheckerFn(fn) if self.classic else fn

    def propagator(self, fn):
        return self.oc.StatePropagatorFn(fn) if self.classic else fn

    def state(self, space, x):
        if self.classic:
            s = self.ob.State(space)
            for i, v in enumerate(x):
                s[i] = float(v)
            return s
        s = space.allocState()
        for i, v in enumerate(x):
            s[i] = float(v)
        return s

    def uints(self, values):
        if not self.classic:
            return [int(v) for v in values]
        out = self.ou.vectorUint()
        for v in values:
            out.append(int(v))
        return out

    def planner(self, name: str, si):
        try:
            return getattr(self.oc, name)(si)
        except TypeError as exc:  # a nanobind class bound without a constructor
            raise SolverError(f"OMPL's Python bindings cannot construct the {name} planner: {exc}") from exc


def available_planners() -> tuple[str, ...]:
    """The planners of :data:`PLANNERS` the installed OMPL bindings can construct (empty without OMPL).

    A nanobind class bound without a constructor keeps Python's slot wrapper as
    its ``__init__``; the check constructs nothing, so it does not start OMPL's
    random generator before a seed is set.
    """
    try:
        api = _Bindings()
    except SolverError:
        return ()
    return tuple(
        name for name in PLANNERS if not isinstance(vars(getattr(api.oc, name)).get("__init__"), types.WrapperDescriptorType)
    )


#: The seed OMPL's global generator was started with by this module, if any.
_PROCESS_SEED: list[int] = []


def _seed_once(ou, seed: int) -> bool:
    """Seed OMPL's global generator if this is the process's first run; whether the seed took effect.

    OMPL derives every generator from one seed fixed at its first use; a later
    ``setSeed`` is ignored (with an error message), so it is not called again.
    """
    if _PROCESS_SEED:
        return False
    ou.RNG.setSeed(int(seed))
    _PROCESS_SEED.append(int(seed))
    return True


def _reach_change(robot: Robot, span: float, *, max_horizon: int = 10_000) -> np.ndarray:
    """Per coordinate, ``u_max Σ_{k<H} |A^k B| 1``: the largest change reachable in H steps.

    H is the first horizon at which some position coordinate's reachable change
    is at least ``span`` (or ``max_horizon``).
    """
    total = np.zeros(robot.n)
    AkB = np.array(robot.B)
    pos = list(robot.position)
    for _ in range(max_horizon):
        step = robot.u_max * np.abs(AkB).sum(axis=1)
        if not np.all(np.isfinite(total + step)):
            break
        total = total + step
        if total[pos].max() >= span:
            break
        AkB = robot.A @ AkB
    return total


def sampling_box(world, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """The finite box OMPL samples states in (see the module docstring)."""
    w_lo, w_hi = (np.asarray(v, dtype=float) for v in world.workspace.bounds)
    pos = list(robot.position)
    R = _reach_change(robot, 0.5 * float(np.max(w_hi - w_lo)))
    lo, hi = robot.x0 - R, robot.x0 + R
    if robot.state_bounds is not None:
        sb_lo, sb_hi = robot.state_bounds[:, 0], robot.state_bounds[:, 1]
        lo = np.where(np.isfinite(sb_lo), sb_lo, lo)
        hi = np.where(np.isfinite(sb_hi), sb_hi, hi)
    lo[pos], hi[pos] = w_lo, w_hi
    lo, hi = np.minimum(lo, robot.x0), np.maximum(hi, robot.x0)
    flat = hi - lo <= 0  # OMPL needs a positive width
    lo[flat] -= 1.0
    hi[flat] += 1.0
    return lo, hi


class _Model:
    """The world's exact predicates on states, with counters."""

    def __init__(self, world, robot: Robot, goal: str) -> None:
        self.world, self.robot, self.goal = world, robot, goal
        self.region = world.regions[goal]
        self.pos = list(robot.position)
        sb = robot.state_bounds
        self.lo = None if sb is None else sb[:, 0] - TOLERANCE * (1 + np.abs(sb[:, 0]))
        self.hi = None if sb is None else sb[:, 1] + TOLERANCE * (1 + np.abs(sb[:, 1]))
        self.g_lo, self.g_hi = (np.asarray(v, dtype=float) for v in self.region.bounds)
        self.counts = {"propagation_steps": 0, "state_checks": 0, "segment_checks": 0}

    def valid(self, x: np.ndarray) -> bool:
        self.counts["state_checks"] += 1
        if not np.all(np.isfinite(x)):
            return False
        if self.lo is not None and (np.any(x < self.lo) or np.any(x > self.hi)):
            return False
        p = x[self.pos]
        return bool(self.world.in_workspace(p, tol=GEOMETRY_TOLERANCE)) and self.world.obstacle_hit(p, p, tol=GEOMETRY_TOLERANCE) is None

    def step(self, x: np.ndarray, u: np.ndarray) -> np.ndarray | None:
        """``A x + B u`` if the segment between the two positions is clear, else None."""
        self.counts["propagation_steps"] += 1
        y = self.robot.A @ x + self.robot.B @ u
        self.counts["segment_checks"] += 1
        if not np.all(np.isfinite(y)) or self.world.obstacle_hit(x[self.pos], y[self.pos], tol=GEOMETRY_TOLERANCE) is not None:
            return None
        return y

    def goal_distance(self, x: np.ndarray) -> float:
        """0 in the goal region, else the distance to its bounding box (at least 1e-6)."""
        p = x[self.pos]
        if self.goal in self.world.labels_at(p, tol=GEOMETRY_TOLERANCE):
            return 0.0
        gap = np.maximum(0.0, np.maximum(self.g_lo - p, p - self.g_hi))
        return max(float(np.linalg.norm(gap)), 1e-6)


def _read(s, n: int) -> np.ndarray:
    return np.fromiter((s[i] for i in range(n)), dtype=float, count=n)


def _write(s, x) -> None:
    for i, v in enumerate(x):
        s[i] = float(v)


def _goal_class(api: _Bindings):
    """A sampleable goal region on the position, defined once the OMPL module is loaded."""

    class PositionGoal(api.ob.GoalSampleableRegion):
        def __init__(self, si, model: _Model, box, rng: np.random.Generator) -> None:
            super().__init__(si)
            # OMPL's test is distanceGoal < threshold (strict): distance 0 is in the goal.
            self.setThreshold(1e-9)
            self.model, self.box, self.rng = model, box, rng
            self.n = model.robot.n

        def distanceGoal(self, s) -> float:
            return self.model.goal_distance(_read(s, self.n))

        def sampleGoal(self, s) -> None:
            lo, hi = self.box
            x = self.rng.uniform(lo, hi)
            m = self.model
            for _ in range(100):  # rejection sampling in the region's bounding box
                p = self.rng.uniform(m.g_lo, m.g_hi)
                if m.region.contains(p, tol=GEOMETRY_TOLERANCE):
                    break
            x[m.pos] = p
            _write(s, x)

        def maxSampleCount(self) -> int:
            return 1 << 30

    return PositionGoal


def solve_ompl(
    world,
    *,
    planner: str = "RRT",
    seed: int,
    time_limit: float,
    goal: str = "goal",
    max_control_steps: int = 10,
    params: dict | None = None,
    isolate: bool = False,
) -> PeerResult:
    """Plan ``F goal`` for ``world``'s robot with an OMPL control planner.

    ``planner`` is one of :data:`PLANNERS`; the search stops at the first exact
    solution or after ``time_limit`` seconds.  ``params`` are planner parameters
    by OMPL name (e.g. ``{"goal_bias": 0.1}``).  OMPL seeds all its generators
    from one seed fixed at its first use in a process: ``seed`` takes effect
    only in the process's first run (``info["seed_effective"]``), later runs are
    random but depend on what ran before.  With ``isolate`` the run happens in a
    fresh process (``spawn``; ``world`` travels as ``world.to_dict()``), so each
    (world, planner, seed) is reproducible;
    ``time_s`` is then measured in that process and excludes its start-up.
    ``info`` has ``status``, the planner's own time, the counters of propagation
    steps, state and segment checks, and for a found path its steps before
    truncation at the goal.
    """
    options = dict(planner=planner, seed=seed, time_limit=time_limit, goal=goal, max_control_steps=max_control_steps, params=params)
    if not isolate:
        return _solve_ompl(world, **options)
    with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(_solve_ompl_from_dict, world.to_dict(), **options).result()


def _solve_ompl_from_dict(world_dict: dict, **options) -> PeerResult:
    """:func:`_solve_ompl` on a world sent as its JSON form (a World holds unpicklable read-only mappings)."""
    from ltlplan.world import World

    return _solve_ompl(World.from_dict(world_dict), **options)


def _solve_ompl(world, *, planner, seed, time_limit, goal, max_control_steps, params) -> PeerResult:
    if planner not in PLANNERS:
        raise ValueError(f"unknown planner {planner!r}; known: {', '.join(PLANNERS)}")
    if goal not in world.regions:
        raise ValueError(f"the world has no region {goal!r}")
    t_start = time.perf_counter()
    api = _Bindings()
    ob, oc, ou = api.ob, api.oc, api.ou
    robot = world.robot
    model = _Model(world, robot, goal)
    n, m = robot.n, robot.m
    dt = robot.dt if robot.dt is not None else 1.0

    seeded = False

    def result(status: str, **info) -> PeerResult:
        info.update(status=status, planner=planner, seed=seed, seed_effective=seeded, **model.counts)
        return PeerResult(f"ompl-{planner}", False, time.perf_counter() - t_start, None, None, None, info)

    if not model.valid(robot.x0):
        return result("infeasible", reason="the start state is not valid")

    old_level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_ERROR)
    try:
        seeded = _seed_once(ou, seed)
        lo, hi = sampling_box(world, robot)
        space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        for i in range(n):
            bounds.setLow(i, float(lo[i]))
            bounds.setHigh(i, float(hi[i]))
        space.setBounds(bounds)
        # KPIECE1 and EST grid the projection onto the workspace coordinates.
        space.registerDefaultProjection(ob.RealVectorOrthogonalProjectionEvaluator(space, api.uints(robot.position)))
        cspace = oc.RealVectorControlSpace(space, m)
        cbounds = ob.RealVectorBounds(m)
        cbounds.setLow(-robot.u_max)
        cbounds.setHigh(robot.u_max)
        cspace.setBounds(cbounds)
        ss = oc.SimpleSetup(cspace)

        def is_valid(s) -> bool:
            return model.valid(_read(s, n))

        def propagate(s, c, duration, out) -> None:
            x, u = _read(s, n), _read(c, m)
            for k in range(max(1, int(round(duration / dt)))):
                if k and not model.valid(x):
                    break
                x = model.step(x, u)
                if x is None:
                    break
            else:
                _write(out, x)
                return
            _write(out, [math.nan] * n)

        ss.setStateValidityChecker(api.validity_checker(is_valid))
        ss.setStatePropagator(api.propagator(propagate))
        si = ss.getSpaceInformation()
        si.setPropagationStepSize(dt)
        si.setMinMaxControlDuration(1, int(max_control_steps))
        ss.setStartState(api.state(space, robot.x0))
        goal_obj = _goal_class(api)(si, model, (lo, hi), np.random.default_rng(seed))
        ss.setGoal(goal_obj)
        plan = api.planner(planner, si)
        for key, value in (params or {}).items():
            if not plan.params().setParam(key, str(value)):
                raise ValueError(f"planner {planner} has no parameter {key!r} (or rejects {value!r})")
        ss.setPlanner(plan)
        if planner == "SST":
            # SST optimises until time runs out; any cost satisfies this objective, so it stops at the first path.
            objective = ob.PathLengthOptimizationObjective(si)
            objective.setCostThreshold(ob.Cost(math.inf))
            ss.setOptimizationObjective(objective)
        ss.setup()
        pdef = ss.getProblemDefinition()
        remaining = max(1e-3, time_limit - (time.perf_counter() - t_start))
        ptc = ob.plannerOrTerminationCondition(
            ob.timedPlannerTerminationCondition(remaining), ob.exactSolnPlannerTerminationCondition(pdef)
        )
        ss.solve(ptc)
        planner_time = float(ss.getLastPlanComputationTime())
        if not pdef.hasExactSolution():
            return result("timeout", planner_time_s=planner_time)
        path = ss.getSolutionPath()
        controls = np.array([_read(path.getControl(i), m) for i in range(path.getControlCount())])
        durations = np.array([path.getControlDuration(i) / dt for i in range(path.getControlCount())])
        ompl_states = np.array([_read(path.getState(i), n) for i in range(path.getStateCount())])
    finally:
        ou.setLogLevel(old_level)

    reps = np.rint(durations).astype(int)
    info = {"planner_time_s": planner_time, "ompl_steps": int(reps.sum()), "controls": len(controls)}
    if np.any(np.abs(durations - reps) > 1e-6) or np.any(reps < 1):
        return result("rejected", violation="a control duration is not a whole number of steps", **info)
    X = simulate(robot, controls, steps_per_input=reps)
    U = np.repeat(controls, reps, axis=0)
    boundaries = np.concatenate([[0], np.cumsum(reps)])
    scale = 1.0 + float(np.max(np.abs(X)))
    if np.max(np.abs(X[boundaries] - ompl_states)) > TOLERANCE * scale:
        return result("rejected", violation="OMPL's states differ from the model's simulation", **info)
    reach = first_goal_step(world, robot, X, goal)
    if reach is None:
        return result("rejected", violation="the simulated path never enters the goal", **info)
    X, U = X[: reach + 1], U[:reach]
    violation = check_reach(world, X, U, goal=goal)
    if violation is not None:
        return result("rejected", violation=violation, **info)
    info.update(status="solved", planner=planner, seed=seed, seed_effective=seeded, **model.counts)
    return PeerResult(f"ompl-{planner}", True, time.perf_counter() - t_start, reach, X, U, info)
