"""The benchmark suite: the seed's Table I and Fig. 4, strategies, the LP limit, LTL workload, encoding size, peers.

``run_suite(config)`` runs the sections below and returns one JSON-ready
result ``{"meta": ..., "config": ..., "records": [...]}``; every number in
``docs/benchmarks.md`` is rendered from such a result by
:mod:`benchmarks.report`.  Sections (``record["section"]``):

* ``table1`` — the seed's mazes (:func:`benchmarks.scenarios.maze`) with the
  unicycle and the double integrator, ``runs`` runs each, end to end
  (abstraction included);
* ``fig4`` — random controllable systems (:mod:`benchmarks.systems`) with n
  states on the mazes, one run per system seed;
* ``strategies`` — the three counterexample methods on the same instances;
* ``ltl`` — every spec of a directory on the world its header names;
* ``encoding`` — SAT variables and clauses of the BMC encoding per bound;
* ``peers`` — the one-shot MILP and OMPL's planners on the same instances;
* ``sampling`` — cost against the horizon: mazes, a patrol, the specs and
  random systems at several sampling periods dt, both planner modes, with the
  peers in the same run (:mod:`benchmarks.sampling`).
* ``teams`` — 2 to 16 robots: swap, corners, patrols, coverage with prioritized
  planning and the team MILP (:mod:`benchmarks.teams`).

Every run of our planner also measures *the limit*: the time of one
feasibility LP of the final, feasible cell sequence (``check`` on a freshly
built problem, the least of ``lp_repeats`` solves) — what any planner that
solves LPs over cell sequences must spend at least — and the overhead ratio
``time_total_s / final_lp_s``.

Each section is a list of :class:`Task` s, each with a unique ``key`` that its
records carry, so a long run can be checkpointed after every task and resumed
(``run_suite(..., resume=partial)``).  Our planner runs in this process, one
run at a time (after an untimed warm-up); a run that raises is recorded with
status ``"error"`` and its message, never dropped.  OMPL trials run each in a
fresh process (``solve_ompl(isolate=True)``), ``jobs`` at a time.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from benchmarks import sampling
from benchmarks.records import (
    SECTIONS,
    STAT_KEYS,
    Instance,
    Log,
    Task,
    error_record,
    load_results,
    merge_results,
    ompl_status,
    package_version,
    plan_record,
    records,
    resolve_world,
    save_results,
    spec_headers,
)


#: Formulas whose encoding size is measured; atoms of :func:`encoding_graph`.
ENCODING_FORMULAS = (
    "F goal",
    "!c U goal",
    "G F a & G F b",
    "G (a -> F b) & G F a",
    "F (a & F (b & F goal))",
    "G !c & G F a & G F goal",
)


@dataclass(frozen=True)
class SuiteConfig:
    """What the suite runs and its limits (seconds).  :data:`FULL` and :data:`QUICK` are the presets."""

    sections: tuple[str, ...] = SECTIONS
    table1_passages: tuple[int, ...] = (1, 2, 3, 4, 6, 8)
    table1_models: tuple[str, ...] = ("unicycle", "double_integrator")
    runs: int = 5
    timeout: float = 120.0
    fig4_ns: tuple[int, ...] = (4, 10, 20, 30, 40, 50, 100)
    fig4_passages: tuple[int, ...] = (1, 2, 3, 4)
    fig4_systems: int = 5
    fig4_timeout: float = 60.0
    strategy_passages: tuple[int, ...] = (1, 2, 3, 4)
    strategy_ns: tuple[int, ...] = (10, 50)
    strategy_timeout: float = 60.0
    specs_dir: str = "specs"
    ltl_timeout: float = 60.0
    encoding_max_bound: int = 30
    encoding_formulas: tuple[str, ...] = ENCODING_FORMULAS
    ompl_seeds: int = 10
    ompl_time_limit: float = 60.0
    ompl_planners: tuple[str, ...] | None = None  # None: every planner the installed bindings can build
    milp_time_limit: float = 600.0
    peer_ns: tuple[int, ...] = (10, 20, 30, 40, 50, 100)  # random-system instances (system seed 0) the peers run on
    jobs: int = 1
    lp_repeats: int = 3
    # the "sampling" section (benchmarks.sampling); it runs `runs` runs of each of our problems
    sampling_passages: tuple[int, ...] = (1, 2, 3, 4, 6)
    sampling_dts: tuple[float, ...] = (1.0, 0.5, 0.25, 0.1)
    sampling_modes: tuple[str, ...] = ("first", "shortest")
    sampling_timeout: float = 60.0
    sampling_patrol_dts: tuple[float, ...] = (0.5, 0.25)
    sampling_random: tuple[tuple[int, int, float], ...] = ((2, 10, 0.5), (2, 50, 0.5), (4, 10, 0.5), (4, 50, 0.5),
                                                           (4, 50, 1.0))  # (passages, n, dt)
    sampling_random_seeds: tuple[int, ...] = (0,)
    sampling_spec_dts: tuple[float, ...] = (0.5, 0.25)
    sampling_spec_modes: tuple[str, ...] = ("first",)
    sampling_specs: tuple[str, ...] = ()  # spec file names or stems; empty: every *.ltl of specs_dir
    sampling_spec_timeout: float = 60.0
    sampling_peer_dts: tuple[float, ...] = (0.5, 0.25, 0.1)
    sampling_milp: bool = True
    sampling_milp_time_limit: float = 60.0
    sampling_ompl_seeds: int = 5
    sampling_ompl_time_limit: float = 30.0
    sampling_ompl_planners: tuple[str, ...] | None = None  # None: every planner the installed bindings can build
    sampling_free_end_passages: tuple[int, ...] = (1, 2, 3, 4)  # shortest mode with free_end=True (issue 10's semantics)
    sampling_free_end_dts: tuple[float, ...] = (1.0, 0.5)
    # the "teams" section (benchmarks.teams)
    teams_sizes: tuple[int, ...] = (2, 4, 8, 16)
    teams_dts: tuple[float, ...] = (0.5, 0.25)
    teams_timeout: float = 60.0
    teams_milp_time_limit: float = 60.0
    # the "scale" section (benchmarks.scale): the curves and their points, one child process a point
    scale_points: tuple[tuple[str, tuple[int, ...]], ...] | None = None  # None: benchmarks.scale.CURVES
    scale_timeout: float = 60.0
    sampling_parts: tuple[str, ...] = ("ours", "milp", "ompl")  # a subset runs only those (e.g. in two processes)

    def __post_init__(self) -> None:
        unknown = set(self.sections) - set(SECTIONS)
        if unknown:
            raise ValueError(f"unknown sections {sorted(unknown)}; known: {', '.join(SECTIONS)}")
        for name in ("runs", "fig4_systems", "ompl_seeds", "jobs", "lp_repeats", "sampling_ompl_seeds"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1")
        bad_parts = set(self.sampling_parts) - {"ours", "milp", "ompl"}
        if bad_parts:
            raise ValueError(f"unknown sampling parts {sorted(bad_parts)}; known: ours, milp, ompl")
        bad_modes = set(self.sampling_modes) - {"first", "shortest"}
        if bad_modes:
            raise ValueError(f"unknown sampling modes {sorted(bad_modes)}; known: first, shortest")
        if any(not dt > 0 for dt in (*self.sampling_dts, *self.sampling_patrol_dts, *self.sampling_spec_dts,
                                     *self.sampling_peer_dts, *(r[2] for r in self.sampling_random))):
            raise ValueError("every sampling dt must be > 0")

    def as_dict(self) -> dict:
        """The configuration as JSON."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


FULL = SuiteConfig()
QUICK = SuiteConfig(
    table1_passages=(1, 2), runs=2, timeout=30.0,
    fig4_ns=(4, 10), fig4_passages=(1, 2), fig4_systems=1, fig4_timeout=30.0,
    strategy_passages=(1, 2), strategy_ns=(), strategy_timeout=20.0,
    ltl_timeout=10.0, encoding_max_bound=12,
    ompl_seeds=2, ompl_time_limit=10.0, milp_time_limit=30.0, peer_ns=(10,),
    sampling_passages=(1, 2), sampling_dts=(1.0, 0.5), sampling_timeout=10.0, sampling_patrol_dts=(1.0,),
    sampling_random=((1, 10, 1.0),), sampling_spec_dts=(1.0,), sampling_specs=("visit", "patrolling"),
    sampling_spec_timeout=10.0, sampling_peer_dts=(1.0,), sampling_milp_time_limit=10.0, sampling_ompl_seeds=2,
    sampling_ompl_time_limit=5.0, sampling_free_end_passages=(1,), sampling_free_end_dts=(1.0,),
    teams_sizes=(2,), teams_dts=(0.5,), teams_timeout=10.0, teams_milp_time_limit=10.0,
    scale_points=(("waypoints", (2, 4)), ("polygons", (10,)), ("n", (4,))), scale_timeout=20.0,
)


# -- instances ------------------------------------------------------------------------------


def table1_instances(config: SuiteConfig) -> list[Instance]:
    """The seed's Table I: each maze with each named model."""
    return [Instance(k, model) for model in config.table1_models for k in config.table1_passages]


def fig4_instances(config: SuiteConfig) -> list[Instance]:
    """The seed's Fig. 4: each maze with ``fig4_systems`` random systems of each n."""
    return [Instance(k, "random", n, s) for k in config.fig4_passages for n in config.fig4_ns for s in range(config.fig4_systems)]


def strategy_instances(config: SuiteConfig) -> list[Instance]:
    """The instances the counterexample methods are compared on."""
    out = [Instance(k, "double_integrator") for k in config.strategy_passages]
    out += [Instance(2, "random", n, 0) for n in config.strategy_ns]
    return out


def peer_instances(config: SuiteConfig) -> list[Instance]:
    """The instances the peers run on: Table I's mazes and the random systems of ``peer_ns`` (system seed 0)."""
    out = table1_instances(config)
    out += [Instance(k, "random", n, 0) for k in config.fig4_passages for n in config.peer_ns]
    return out


# -- our planner ------------------------------------------------------------------------------


def final_lp_seconds(world, graph, cells, loop, *, repeats: int) -> tuple[float, float] | None:
    """``(wall, solver)`` seconds of one feasibility LP of ``cells``/``loop``, the least of ``repeats`` solves.

    Each solve gets a freshly built :class:`~ltlplan.continuous.ContinuousProblem`
    (building it — the transition rows of every adjacent pair — is not timed;
    assembling and solving this one LP is).  None if the LP is not feasible,
    which would mean ``graph`` is not the planner's abstraction.
    """
    from ltlplan.continuous import ContinuousProblem, check

    best_wall = best_solve = math.inf
    for _ in range(repeats):
        problem = ContinuousProblem.build(world.robot, graph)
        t = time.perf_counter()
        result = check(problem, cells, loop)
        wall = time.perf_counter() - t
        if not result.feasible:
            return None
        best_wall, best_solve = min(best_wall, wall), min(best_solve, result.time_s)
    return best_wall, best_solve


def run_ours(instance: Instance, *, section: str, timeout: float, explain: str | None = None, run: int = 0,
             lp_repeats: int = 3, spec: str = "F goal", mode: str = "shortest") -> dict:
    """Plan ``spec`` on ``instance`` end to end (abstraction included) and measure the final LP.

    The record has the instance fields, the planner's statistics
    (:func:`plan_record`), ``final_lp_s``/``final_lp_solve_s`` and
    ``overhead_ratio = time_total_s / final_lp_s`` (None unless sat).
    """
    from ltlplan.abstraction import abstract
    from ltlplan.planner import DEFAULT_EXPLAIN, plan

    explain = explain or DEFAULT_EXPLAIN
    world = instance.world()
    head = {"section": section, **instance.fields(), "explain": explain, "run": run, "mode": mode}
    t = time.perf_counter()
    try:
        result = plan(world, spec, timeout=timeout, explain_method=explain, mode=mode)
    except Exception as exc:  # noqa: BLE001 - a crash in one run is a result of the benchmark, not its end
        return {**head, **error_record(exc, wall_s=time.perf_counter() - t, timeout=timeout),
                "final_lp_s": None, "final_lp_solve_s": None, "overhead_ratio": None}
    rec = {**head, **plan_record(result, wall_s=time.perf_counter() - t, timeout=timeout)}
    rec.update(final_lp_s=None, final_lp_solve_s=None, overhead_ratio=None)
    if result.status == "sat":
        limit = final_lp_seconds(world, abstract(world), result.cells, result.loop, repeats=lp_repeats)
        if limit is not None:
            rec.update(final_lp_s=limit[0], final_lp_solve_s=limit[1], overhead_ratio=rec["time_total_s"] / limit[0])
    return rec


def _warm_up() -> None:
    """One untimed small run, so imports and first-call set-up are not charged to the first instance."""
    from ltlplan.planner import plan

    try:
        plan(Instance(1, "double_integrator").world(), "F goal", timeout=30.0)
    except Exception:  # noqa: BLE001 - the measured runs will record the failure
        pass


def _ours_task(key: str, instance: Instance, **options) -> Task:
    return Task(key, lambda: [run_ours(instance, **options)])


def table1_tasks(config: SuiteConfig, _ompl=None) -> list[Task]:
    """Table I: ``runs`` runs of each maze with each named model."""
    return [_ours_task(f"table1/{inst.name}/run{r}", inst, section="table1", timeout=config.timeout, run=r,
                       lp_repeats=config.lp_repeats)
            for inst in table1_instances(config) for r in range(config.runs)]


def fig4_tasks(config: SuiteConfig, _ompl=None) -> list[Task]:
    """Fig. 4: one run per random system."""
    return [_ours_task(f"fig4/{inst.name}", inst, section="fig4", timeout=config.fig4_timeout, lp_repeats=config.lp_repeats)
            for inst in fig4_instances(config)]


def strategy_tasks(config: SuiteConfig, _ompl=None) -> list[Task]:
    """The counterexample methods on the same instances, with a per-run time limit."""
    from ltlplan.planner import EXPLAIN_METHODS

    return [_ours_task(f"strategies/{inst.name}/{method}", inst, section="strategies", timeout=config.strategy_timeout,
                       explain=method, lp_repeats=config.lp_repeats)
            for inst in strategy_instances(config) for method in EXPLAIN_METHODS]


def _line(rec: dict) -> str:
    """A one-line progress report of a record."""
    what = f"{rec['section']} {rec['instance']} {rec.get('explain', '')} run {rec.get('run', 0)}"
    if rec["status"] == "error":
        return f"{what}: error: {rec['error']}"
    ratio = rec.get("overhead_ratio")
    return (f"{what}: {rec['status']} K={rec['horizon']} in {rec['time_total_s']:.3f} s "
            f"({rec['iterations']} iterations, {rec['lp_calls']} LPs)" + (f", overhead {ratio:.1f}x" if ratio else ""))


def profile_instance(instance: Instance, *, timeout: float = 120.0, explain: str | None = None, top: int = 30) -> str:
    """cProfile one end-to-end run of ``instance``: its statistics and the functions that take the time.

    Two listings: by cumulative time (where the time goes, callers included)
    and by own time (the hot spots), ``top`` lines each.
    """
    import cProfile
    import io
    import pstats

    profiler = cProfile.Profile()
    profiler.enable()
    try:
        rec = run_ours(instance, section="profile", timeout=timeout, explain=explain, lp_repeats=1)
    finally:
        profiler.disable()
    out = io.StringIO()
    out.write(_line(rec) + "\n")
    out.write("stats: " + json.dumps({k: rec.get(k) for k in STAT_KEYS}) + "\n\n")
    for order in ("cumulative", "tottime"):
        out.write(f"== by {order} time ==\n")
        pstats.Stats(profiler, stream=out).strip_dirs().sort_stats(order).print_stats(top)
    return out.getvalue()


# -- LTL workload ---------------------------------------------------------------------------------


def ltl_record(path: Path, *, timeout: float) -> dict:
    """Plan the spec at ``path`` on the world its ``# world:`` header names: status, bound, time (or the error)."""
    from ltlplan.planner import plan
    from ltlplan.spec import parse_file
    from ltlplan.world import load_world

    headers = spec_headers(path.read_text(encoding="utf-8", errors="replace"))
    head = {"section": "ltl", "spec": path.name, "world": headers.get("world"), "expect": headers.get("expect")}
    world_path = resolve_world(path, headers["world"]) if "world" in headers else None
    if world_path is None:
        why = "no '# world:' header" if "world" not in headers else f"world file {headers['world']} not found"
        return {**head, **error_record(FileNotFoundError(why), wall_s=0.0, timeout=timeout)}
    t = time.perf_counter()
    try:
        result = plan(load_world(world_path), parse_file(path), timeout=timeout)
    except Exception as exc:  # noqa: BLE001 - recorded, see run_ours
        return {**head, **error_record(exc, wall_s=time.perf_counter() - t, timeout=timeout)}
    return {**head, **plan_record(result, wall_s=time.perf_counter() - t, timeout=timeout)}


def ltl_tasks(config: SuiteConfig, _ompl=None) -> list[Task]:
    """Every ``*.ltl`` in ``specs_dir``, one task each."""
    return [Task(f"ltl/{path.name}", lambda path=path: [ltl_record(path, timeout=config.ltl_timeout)])
            for path in sorted(Path(config.specs_dir).glob("*.ltl"))]


# -- encoding size ----------------------------------------------------------------------------------


def encoding_graph(side: int = 6) -> tuple[list[tuple[int, ...]], list[frozenset[str]], list[int]]:
    """A ``side`` x ``side`` grid of cells (4-neighbours) with regions a, b, c and goal; start at cell 0.

    ``a`` is the top-left corner cell, ``b`` the bottom-right, ``goal`` the
    top-right and ``c`` the centre: what :data:`ENCODING_FORMULAS` speak of.
    """
    def idx(i: int, j: int) -> int:
        return i * side + j

    adjacency = []
    for i in range(side):
        for j in range(side):
            adjacency.append(tuple(idx(a, b) for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
                                   if 0 <= a < side and 0 <= b < side))
    labels = [set() for _ in range(side * side)]
    labels[idx(side - 1, 0)].add("a")
    labels[idx(0, side - 1)].add("b")
    labels[idx(side // 2, side // 2)].add("c")
    labels[idx(side - 1, side - 1)].add("goal")
    return adjacency, [frozenset(s) for s in labels], [0]


def encoding_sizes(formula: str, *, max_bound: int, encoder: str = "bmc") -> list[dict]:
    """Variables and clauses of the encoding of ``formula`` on :func:`encoding_graph`, per bound K.

    Two counts per K: ``single`` — a fresh encoder that builds bound K only (the
    size of the bound-K problem), and ``incremental`` — one encoder that has
    built bounds 0..K in turn (what the planner's solver holds at bound K).
    ``encoder`` is ``"bmc"`` or ``"reach"`` (reach-avoid formulas only).
    """
    from ltlplan.discrete import BmcEncoder, ReachEncoder
    from ltlplan.spec import parse

    f = parse(formula)
    cls = BmcEncoder if encoder == "bmc" else ReachEncoder
    adjacency, labels, initial = encoding_graph()
    out = []
    with cls(adjacency, labels, initial, f) as inc:
        for K in range(max_bound + 1):
            t = time.perf_counter()
            inc.solve(K)
            solve_s = time.perf_counter() - t
            with cls(adjacency, labels, initial, f) as one:
                one.solve(K)
                single = one.stats
            grown = inc.stats
            out.append({"section": "encoding", "formula": formula, "encoder": encoder, "bound": K,
                        "cells": len(adjacency), "variables": single["variables"], "clauses": single["clauses"],
                        "incremental_variables": grown["variables"], "incremental_clauses": grown["clauses"],
                        "incremental_solve_s": solve_s})
    return out


def encoding_tasks(config: SuiteConfig, _ompl=None) -> list[Task]:
    """:func:`encoding_sizes` of every formula: BMC, and the reach-avoid encoding too where it applies."""
    from ltlplan.discrete import reach_avoid_form
    from ltlplan.spec import parse

    out = []
    for formula in config.encoding_formulas:
        encoders = ("bmc", "reach") if reach_avoid_form(parse(formula)) is not None else ("bmc",)
        out += [Task(f"encoding/{enc}/{formula}",
                     lambda formula=formula, enc=enc: encoding_sizes(formula, max_bound=config.encoding_max_bound, encoder=enc))
                for enc in encoders]
    return out


# -- peers -------------------------------------------------------------------------------------


def _problem_key(world, passages: int) -> tuple:
    """What the peers see of an instance: the maze and the linear model (the unicycle's is the double integrator's)."""
    r = world.robot
    bounds = None if r.state_bounds is None else r.state_bounds.tobytes()
    return (passages, r.A.tobytes(), r.B.tobytes(), r.x0.tobytes(), tuple(r.position), r.u_max, bounds)


def peer_tasks(config: SuiteConfig, ompl: dict | None = None) -> list[Task]:
    """The MILP (Table I's mazes) and each OMPL planner (``ompl_seeds`` seeds) on :func:`peer_instances`.

    Instances whose linear problem is identical (the unicycle's flat model and
    the double integrator) are solved once; the record lists every instance it
    stands for in ``instances``.  Without OMPL only the MILP tasks exist.
    """
    ompl = ompl or ompl_status()
    groups: dict[tuple, list[Instance]] = {}
    for inst in peer_instances(config):
        groups.setdefault(_problem_key(inst.world(), inst.passages), []).append(inst)
    tasks = [Task(f"peers/{insts[0].name}/milp", lambda insts=insts: [_milp_trial(insts, config.milp_time_limit)])
             for insts in groups.values() if insts[0].model != "random"]  # the MILP is compared on the seed's mazes only
    planners = [p for p in (config.ompl_planners or ompl["planners"]) if p in ompl["planners"]]
    tasks += [Task(f"peers/{insts[0].name}/ompl-{p}/seed{s}",
                   lambda insts=insts, p=p, s=s: [_ompl_trial(insts, p, s, config.ompl_time_limit)], parallel=True)
              for insts in groups.values() for p in planners for s in range(1, config.ompl_seeds + 1)]
    return tasks


def _milp_trial(insts: list[Instance], limit: float) -> dict:
    from ltlplan.abstraction import abstract
    from benchmarks.peers import solve_milp

    world = insts[0].world()
    try:
        return _peer_record(insts, "milp", None, limit, solve_milp(world, abstract(world), time_limit=limit))
    except Exception as exc:  # noqa: BLE001 - recorded
        return _peer_error(insts, "milp", None, limit, exc)


def _ompl_trial(insts: list[Instance], planner: str, seed: int, limit: float) -> dict:
    from benchmarks.peers import solve_ompl

    try:
        res = solve_ompl(insts[0].world(), planner=planner, seed=seed, time_limit=limit, isolate=True)
        return _peer_record(insts, f"ompl-{planner}", seed, limit, res)
    except Exception as exc:  # noqa: BLE001 - recorded (a crashed trial process included)
        return _peer_error(insts, f"ompl-{planner}", seed, limit, exc)


def _peer_fields(insts: list[Instance]) -> dict:
    return {"section": "peers", **insts[0].fields(), "instances": [i.name for i in insts]}


def _peer_record(insts, peer: str, seed, limit: float, res) -> dict:
    return {**_peer_fields(insts), "peer": peer, "seed": seed, "solved": bool(res.solved), "status": res.info.get("status"),
            "time_s": float(res.time_s), "steps": res.steps, "time_limit_s": limit, "error": res.info.get("violation")}


def _peer_error(insts, peer: str, seed, limit: float, exc: BaseException) -> dict:
    return {**_peer_fields(insts), "peer": peer, "seed": seed, "solved": False, "status": "error", "time_s": None,
            "steps": None, "time_limit_s": limit, "error": f"{type(exc).__name__}: {exc}"}


def _peer_line(rec: dict) -> str:
    t = "-" if rec["time_s"] is None else f"{rec['time_s']:.2f} s"
    return f"peers {rec['instance']} {rec['peer']} seed {rec['seed']}: {rec['status']} in {t}, steps {rec['steps']}" + (
        f" ({rec['error']})" if rec["error"] else "")


# -- the whole suite -----------------------------------------------------------------------------


def machine_info() -> dict:
    """The CPU (``/proc/cpuinfo``), core counts, memory, Python and the versions of the packages that matter."""
    import platform
    import sys

    cpu, mem = platform.processor() or platform.machine(), None
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            names = [line.split(":", 1)[1].strip() for line in fh if line.startswith("model name")]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    try:
        with open("/proc/meminfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("MemTotal"):
                    mem = f"{int(line.split()[1]) / 2**20:.1f} GiB"
    except OSError:
        pass
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    packages = ("numpy", "scipy", "highspy", "python-sat", "ompl", "shapely", "networkx", "clarabel", "lark")
    return {"cpu": cpu, "cores": os.cpu_count(), "usable_cores": usable, "memory": mem,
            "platform": platform.platform(), "python": sys.version.split()[0],
            "versions": {p: package_version(p) for p in packages}, "ltlplan": package_version("ltlplan") or _ltlplan_version()}


def _ltlplan_version() -> str:
    from ltlplan import __version__

    return __version__


def _git_commit() -> str | None:
    import subprocess

    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=10,
                             cwd=Path(__file__).resolve().parent)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True,
                               timeout=10, cwd=Path(__file__).resolve().parent)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode:
        return None
    return out.stdout.strip() + (" (with uncommitted changes)" if dirty.stdout.strip() else "")


def _load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages: other work on the machine inflates every time measured."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def sampling_tasks(config: SuiteConfig, ompl=None) -> list[Task]:
    """The "sampling" section: :func:`benchmarks.sampling.sampling_tasks`."""
    return sampling.sampling_tasks(config, ompl)


#: The task builders of each section.
def team_tasks(config: SuiteConfig, ompl=None) -> list[Task]:
    """The "teams" section: :func:`benchmarks.teams.suite_tasks` at the config's team sizes, steps and limits."""
    from benchmarks import teams

    return teams.suite_tasks(teams.TeamsConfig(sizes=config.teams_sizes, dts=config.teams_dts,
                                               timeout=config.teams_timeout,
                                               milp_time_limit=config.teams_milp_time_limit))


def scale_tasks(config: SuiteConfig, ompl=None) -> list[Task]:
    """The "scale" section: one task a point of :mod:`benchmarks.scale` (each in its own child process)."""
    from benchmarks import scale

    points = scale.CURVES.items() if config.scale_points is None else config.scale_points
    return [Task(f"scale/{curve}/{x}",
                 lambda curve=curve, x=x: [{"section": "scale", **scale.run_point(curve, x, config.scale_timeout)}])
            for curve, xs in points for x in xs]


TASKS = {"table1": table1_tasks, "fig4": fig4_tasks, "strategies": strategy_tasks, "ltl": ltl_tasks,
         "encoding": encoding_tasks, "peers": peer_tasks, "sampling": sampling_tasks, "teams": team_tasks,
         "scale": scale_tasks}


def _log_line(rec: dict) -> str:
    section = rec.get("section")
    if section == "sampling":
        return sampling.log_line(rec)
    if section == "teams":
        from benchmarks.teams import log_line

        return log_line(rec)
    if section == "scale":
        return f"scale {rec['curve']} {rec['x']}: {rec['status']} K={rec.get('K')} in {rec.get('wall_s')} s"
    if section == "peers":
        return _peer_line(rec)
    if section == "ltl":
        tail = f" K={rec['horizon']} in {rec['time_total_s']:.3f} s" if rec["error"] is None else f": {rec['error']}"
        return f"ltl {rec['spec']}: {rec['status']}{tail}"
    if section == "encoding":
        return f"encoding {rec['encoder']} {rec['formula']}: K={rec['bound']}: {rec['variables']} variables, {rec['clauses']} clauses"
    return _line(rec)


def execute(task: Task, log: Log | None = None) -> list[dict]:
    """Run one task; its records get the task's ``key`` and the last one is logged."""
    recs = task.run()
    for r in recs:
        r["key"] = task.key
    if log is not None and recs:
        log(_log_line(recs[-1]))
    return recs


def run_section(name: str, config: SuiteConfig, log: Log | None = None, *, ompl: dict | None = None) -> list[dict]:
    """The records of one section (no warm-up, no checkpoints: see :func:`run_suite`)."""
    out = []
    tasks = TASKS[name](config, ompl)
    for t in tasks:
        if not t.parallel:
            out.extend(execute(t, log))
    with ThreadPoolExecutor(max_workers=config.jobs) as pool:
        for recs in pool.map(lambda t: execute(t, log), [t for t in tasks if t.parallel]):
            out.extend(recs)
    return out


def run_suite(config: SuiteConfig = FULL, *, log: Log | None = None, command: str | None = None,
              checkpoint: Callable[[dict], None] | None = None, resume: dict | None = None) -> dict:
    """Run the sections of ``config`` and return ``{"meta", "config", "records"}`` (JSON-ready).

    ``checkpoint``, if given, receives the partial result after every task
    (``meta["complete"]`` is False until the end), so an interrupted run keeps
    what it measured; ``resume`` is such a partial result: its records whose
    task ``key`` is part of this run are taken over instead of measured again
    (``meta["resumed"]`` counts them).
    """
    log = log or (lambda _msg: None)
    started = time.time()
    t0 = time.perf_counter()
    load_start = _load_average()
    ompl = ompl_status()
    if ("peers" in config.sections or "sampling" in config.sections) and not ompl["available"]:
        log(f"peers: {ompl['note']}; the OMPL rows are skipped")
    done: dict[str, list[dict]] = {}
    for r in (resume or {}).get("records", []):
        done.setdefault(r.get("key"), []).append(r)
    records: list[dict] = []
    durations: dict[str, float] = {}
    resumed = 0
    machine, git = machine_info(), _git_commit()

    def result(complete: bool) -> dict:
        meta = {"machine": machine, "command": command, "git": git,
                "load_average": {"start": load_start, "end": _load_average()},
                "started": time.strftime("%Y-%m-%d %H:%M:%S %Z", time.localtime(started)),
                "duration_s": time.perf_counter() - t0, "section_durations_s": dict(durations), "ompl": ompl,
                "complete": complete, "resumed": resumed}
        if resume is not None:
            meta["resumed_from"] = {k: resume.get("meta", {}).get(k) for k in ("command", "started", "git")}
        stamp = {"command": command, "started": meta["started"], "git": git}
        meta["provenance"] = {name: stamp for name in durations}
        return {"meta": meta, "config": config.as_dict(), "records": list(records)}

    def finished(recs: list[dict]) -> None:
        records.extend(recs)
        if checkpoint is not None:
            checkpoint(result(False))

    warmed = False
    for name in SECTIONS:
        if name not in config.sections:
            continue
        t = time.perf_counter()
        tasks = TASKS[name](config, ompl)
        todo = [task for task in tasks if task.key not in done]
        resumed += len(tasks) - len(todo)
        if not warmed and todo and name in ("table1", "fig4", "strategies", "sampling"):
            _warm_up()
            warmed = True
        for task in tasks:
            if task.key in done:
                finished(done[task.key])
            elif not task.parallel:
                finished(execute(task, log))
        todo = [task for task in todo if task.parallel]
        with ThreadPoolExecutor(max_workers=config.jobs) as pool:
            for recs in pool.map(lambda task: execute(task, log), todo):
                finished(recs)
        durations[name] = durations.get(name, 0.0) + time.perf_counter() - t
        if not tasks:
            log(f"{name}: nothing to run" + (f" (no *.ltl files in {config.specs_dir})" if name == "ltl" else ""))
    return result(True)


def config_from_dict(d: dict) -> SuiteConfig:
    """The :class:`SuiteConfig` a result file's ``config`` describes (unknown keys are ignored)."""
    names = {f.name for f in dataclasses.fields(SuiteConfig)}
    kw = {k: (tuple(tuple(x) if isinstance(x, list) else x for x in v) if isinstance(v, list) else v)
          for k, v in d.items() if k in names}
    return SuiteConfig(**kw)


__all__ = [
    "SECTIONS", "ENCODING_FORMULAS", "Instance", "SuiteConfig", "FULL", "QUICK",
    "table1_instances", "fig4_instances", "strategy_instances", "peer_instances",
    "final_lp_seconds", "plan_record", "profile_instance", "error_record", "run_ours", "Task", "TASKS", "execute",
    "table1_tasks", "fig4_tasks", "strategy_tasks", "ltl_tasks", "encoding_tasks", "peer_tasks", "sampling_tasks",
    "team_tasks", "run_section",
    "spec_headers", "ltl_record", "encoding_graph", "encoding_sizes", "ompl_status",
    "machine_info", "run_suite", "config_from_dict", "save_results", "load_results", "records", "merge_results",
]

