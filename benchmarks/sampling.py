"""The "Sampling rate" section of the benchmark suite (issue 10): cost against the horizon K.

A user picks the sampling period ``dt`` from the robot's control rate, so the
same mission has a horizon K about proportional to 1/dt.  This section plans
the same missions at several ``dt`` in both planner modes (``"first"`` and
``"shortest"``, :func:`ltlplan.plan`) and, in the same run, with the peers:

* ``maze`` — the suite's mazes ``Instance(k, "double_integrator", dt=dt)``,
  ``F goal``, for every k of ``sampling_passages`` and dt of ``sampling_dts``;
* ``patrol`` — :func:`patrol_world`: two rooms, one wall with one door,
  ``G F a & G F b``, at each dt of ``sampling_patrol_dts``;
* ``spec`` — every ``*.ltl`` of ``specs_dir`` on a copy of its world file with
  the robot's dt replaced (``sampling_spec_dts``);
* ``random`` — random controllable systems ``Instance(k, "random", n, seed,
  dt)`` for each ``(k, n, dt)`` of ``sampling_random`` and seed of
  ``sampling_random_seeds``;
* ``peer`` — the one-shot MILP and OMPL's planners on the maze and random
  instances of ``sampling_peer_dts`` (mazes with >= 2 passages).

A record per run (``record["group"]`` is one of the names above).  To keep a
full run within a few tens of minutes, a (problem, mode) that timed out is not
run again: its later runs and its runs at a smaller dt (a longer horizon) are
recorded with status ``"skipped"`` and ``skip_reason`` — never as a time.
The same holds for the MILP per maze, and for an OMPL planner that solved
none of its seeds at a dt (it is not run at smaller dt).  The skip state lives in the task list
of one run; a resumed run measures again what it did not record.
"""

from __future__ import annotations

import json
import math
import statistics
import threading
import time
from collections import defaultdict
from pathlib import Path

from benchmarks.records import (
    Instance,
    Task,
    error_record,
    load_results,
    merge_results,
    ompl_status,
    resolve_world,
    save_results,
    spec_headers,
)
from benchmarks.scenarios import robot
from benchmarks.tables import fmt_s, table

SECTION = "sampling"
MODES = ("first", "shortest")
#: The extra mode measured on some mazes: the shortest-bound search with the seed's free end (``free_end=True``),
#: the semantics of issue 10's baseline.
FREE_END_MODE = "shortest-free"
#: What a run of the section may measure (``sampling_parts``).
PARTS = ("ours", "milp", "ompl")

#: Issue 10's measurements at the time it was filed (``F goal``, double
#: integrator, the seed's semantics — the plan may end at any speed — and
#: the bound-by-bound search): passages -> dt -> (K, seconds), None for unknown at 40 s.
ISSUE10_BASELINE = {
    1: {1.0: (13, 0.14), 0.5: (23, 0.39), 0.25: (44, 2.5)},
    2: {1.0: (29, 1.3), 0.5: (56, 7.7), 0.25: None},
    3: {1.0: (35, 0.8), 0.5: (63, 8.9), 0.25: None},
    4: {1.0: (51, 2.3), 0.5: None},
}
ISSUE10_BASELINE_TIMEOUT = 40.0
#: Table I today (4 passages, dt 1, shortest bound), the target's reference.
TABLE1_TODAY_S = 1.2

# -- worlds -----------------------------------------------------------------------------------


def patrol_world_dict(dt: float, *, u_max: float = 1.0) -> dict:
    """Two 10 m x 10 m rooms side by side, one 0.5 m wall between them with a 2 m door; a in the left room, b in the right.

    The double integrator starts at rest in the left room, inside ``a``;
    ``G F a & G F b`` makes it cross the door twice per lap.
    """
    return {
        "description": "Two 10 m rooms joined by one 2 m door in the wall between them; a (left) and b (right) at the far ends.",
        "workspace": {"box": [[0.0, 20.5], [0.0, 10.0]]},
        "obstacles": [{"name": "wall_low", "box": [[10.0, 10.5], [0.0, 4.0]]},
                      {"name": "wall_high", "box": [[10.0, 10.5], [6.0, 10.0]]}],
        "regions": {"a": {"box": [[1.0, 3.0], [4.0, 6.0]]}, "b": {"box": [[17.5, 19.5], [4.0, 6.0]]}},
        "robot": robot("double_integrator", (2.0, 5.0), dt=dt, u_max=u_max),
    }


PATROL_SPEC = "G F a & G F b"


def patrol_world(dt: float):
    """The validated :func:`patrol_world_dict`."""
    from ltlplan.world import World

    return World.from_dict(patrol_world_dict(dt), source="patrol (benchmarks.sampling)")


def world_with_dt(path: Path, dt: float):
    """The world file at ``path`` with the robot's ``dt`` replaced."""
    from ltlplan.world import World

    d = json.loads(Path(path).read_text(encoding="utf-8"))
    d["robot"]["dt"] = dt
    return World.from_dict(d, source=f"{path} (robot dt {dt:g})")


# -- one run ------------------------------------------------------------------------------------

_KEYS = ("time_total_s", "time_first_plan_s", "first_horizon", "lower_bound", "lp_calls", "sat_calls", "iterations",
         "clauses_learned", "stopped_in", "end", "unsat_reason")


def run_plan(world_fn, spec, *, mode: str, timeout: float, head: dict) -> dict:
    """Plan ``spec`` on ``world_fn()`` in ``mode``: the record (``head`` + status, K, stats, or the error)."""
    from ltlplan.planner import plan

    head = {"section": SECTION, **head, "mode": mode, "timeout_s": timeout, "skipped": False, "skip_reason": None}
    t = time.perf_counter()
    try:
        world = world_fn()
        if mode == FREE_END_MODE:
            result = plan(world, spec, mode="shortest", free_end=True, timeout=timeout)
        else:
            result = plan(world, spec, mode=mode, timeout=timeout)
    except Exception as exc:  # noqa: BLE001 - a crash in one run is a result, not the end of the benchmark
        rec = error_record(exc, wall_s=time.perf_counter() - t, timeout=timeout)
        return {**head, "status": "error", "horizon": None, "wall_s": rec["wall_s"], "timed_out": False,
                "error": rec["error"], **{k: None for k in _KEYS}}
    wall = time.perf_counter() - t
    s = result.stats.as_dict()
    rec = {**head, "status": result.status.value, "horizon": int(result.horizon) if result.horizon is not None else None,
           "loop": result.loop, "wall_s": wall, "error": None, **{k: s.get(k) for k in _KEYS}}
    rec["timed_out"] = result.status == "unknown" and (s.get("time_total_s") or wall) >= timeout * 0.999
    return rec


def skipped_record(head: dict, *, mode: str, timeout: float, reason: str) -> dict:
    """A run not made (see the module docstring): status ``"skipped"`` and why."""
    return {"section": SECTION, **head, "mode": mode, "timeout_s": timeout, "skipped": True, "skip_reason": reason,
            "status": "skipped", "horizon": None, "loop": None, "wall_s": 0.0, "timed_out": False, "error": None,
            **{k: None for k in _KEYS}}


class _Skips:
    """Which (problem, mode) timed out, at which dt: later runs and smaller dt of it are skipped."""

    def __init__(self) -> None:
        self.timed_out: dict[tuple, float] = {}

    def reason(self, family: tuple, dt: float) -> str | None:
        at = self.timed_out.get(family)
        if at is None or dt > at:  # a coarser dt has a shorter horizon: still worth a run
            return None
        return f"timed out at dt {at:g}" if dt < at else "an earlier run timed out"

    def note(self, family: tuple, dt: float, rec: dict) -> None:
        if rec.get("timed_out") or rec.get("status") == "timeout":
            self.timed_out[family] = max(dt, self.timed_out.get(family, 0.0))


def _plan_task(key, skips: _Skips, family, dt, world_fn, spec, *, mode, timeout, head) -> Task:
    def go() -> list[dict]:
        why = skips.reason(family, dt)
        if why is not None:
            return [skipped_record(head, mode=mode, timeout=timeout, reason=why)]
        rec = run_plan(world_fn, spec, mode=mode, timeout=timeout, head=head)
        skips.note(family, dt, rec)
        return [rec]

    return Task(key, go)


# -- tasks ------------------------------------------------------------------------------------------


def _dts(values) -> list[float]:
    """Largest first: a timeout at a coarse dt skips the finer ones."""
    return sorted({float(v) for v in values}, reverse=True)


def maze_instance(k: int, dt: float) -> Instance:
    return Instance(k, "double_integrator", dt=dt)


def random_instance(k: int, n: int, seed: int, dt: float) -> Instance:
    return Instance(k, "random", n=n, system_seed=seed, dt=dt)


def _inst_head(group: str, inst: Instance, dt: float, run: int) -> dict:
    return {"group": group, **inst.fields(), "dt": dt, "run": run, "spec": "F goal",
            "problem": f"{inst.name}-dt{dt:g}"}


def sampling_tasks(config, ompl: dict | None = None) -> list[Task]:
    """The tasks of the section, ours first (in the order: mode, group, problem, dt descending, run), then the peers."""
    skips = _Skips()
    tasks: list[Task] = []
    runs = config.runs
    timeout = config.sampling_timeout
    parts = set(config.sampling_parts)
    for mode in config.sampling_modes if "ours" in parts else ():
        for k in config.sampling_passages:
            for dt in _dts(config.sampling_dts):
                inst = maze_instance(k, dt)
                for r in range(runs):
                    head = _inst_head("maze", inst, dt, r)
                    tasks.append(_plan_task(f"{SECTION}/maze/{head['problem']}/{mode}/run{r}", skips, ("maze", k, mode), dt,
                                            inst.world, "F goal", mode=mode, timeout=timeout, head=head))
        for dt in _dts(config.sampling_patrol_dts):
            for r in range(runs):
                head = {"group": "patrol", "instance": "patrol", "problem": f"patrol-dt{dt:g}", "dt": dt, "run": r,
                        "spec": PATROL_SPEC, "model": "double_integrator", "n": 4, "passages": None}
                tasks.append(_plan_task(f"{SECTION}/patrol/dt{dt:g}/{mode}/run{r}", skips, ("patrol", mode), dt,
                                        lambda dt=dt: patrol_world(dt), PATROL_SPEC, mode=mode, timeout=timeout, head=head))
        for k, n, dt in config.sampling_random:
            for s in config.sampling_random_seeds:
                inst = random_instance(k, n, s, dt)
                for r in range(runs):
                    head = _inst_head("random", inst, dt, r)
                    tasks.append(_plan_task(f"{SECTION}/random/{head['problem']}/{mode}/run{r}", skips,
                                            ("random", k, n, s, mode), dt, inst.world, "F goal", mode=mode,
                                            timeout=timeout, head=head))
        if mode in config.sampling_spec_modes:
            tasks += _spec_tasks(config, mode, skips)
    if "ours" in parts:
        for k in config.sampling_free_end_passages:
            for dt in _dts(config.sampling_free_end_dts):
                inst = maze_instance(k, dt)
                head = _inst_head("maze", inst, dt, 0)
                tasks.append(_plan_task(f"{SECTION}/maze/{head['problem']}/{FREE_END_MODE}/run0", skips,
                                        ("maze", k, FREE_END_MODE), dt, inst.world, "F goal", mode=FREE_END_MODE,
                                        timeout=timeout, head=head))
    if "milp" in parts:
        tasks += _milp_tasks(config)
    if "ompl" in parts:
        tasks += _ompl_tasks(config, ompl)
    return tasks


def _spec_tasks(config, mode: str, skips: _Skips) -> list[Task]:

    out = []
    paths = sorted(Path(config.specs_dir).glob("*.ltl"))
    if config.sampling_specs:
        paths = [p for p in paths if p.stem in config.sampling_specs or p.name in config.sampling_specs]
    for path in paths:
        headers = spec_headers(path.read_text(encoding="utf-8", errors="replace"))
        world_path = resolve_world(path, headers["world"]) if "world" in headers else None
        for dt in _dts(config.sampling_spec_dts):
            head = {"group": "spec", "instance": path.stem, "problem": f"{path.stem}-dt{dt:g}", "dt": dt, "run": 0,
                    "spec": path.name, "world": headers.get("world"), "expect": headers.get("expect"),
                    "passages": None, "model": None, "n": None}
            key = f"{SECTION}/spec/{path.name}/dt{dt:g}/{mode}"
            if world_path is None:
                why = "no '# world:' header" if "world" not in headers else f"world file {headers['world']} not found"
                out.append(Task(key, lambda head=head, why=why: [
                    {**skipped_record(head, mode=mode, timeout=config.sampling_spec_timeout, reason=why), "status": "error",
                     "skipped": False, "error": why}]))
                continue
            out.append(_spec_task(key, skips, path, world_path, dt, mode, config.sampling_spec_timeout, head))
    return out


def _spec_task(key, skips, path, world_path, dt, mode, timeout, head) -> Task:
    from ltlplan.spec import parse_file

    def go() -> list[dict]:
        family = ("spec", path.name, mode)
        why = skips.reason(family, dt)
        if why is not None:
            return [skipped_record(head, mode=mode, timeout=timeout, reason=why)]
        try:
            formula = parse_file(path)
        except Exception as exc:  # noqa: BLE001 - recorded
            return [{**skipped_record(head, mode=mode, timeout=timeout, reason=""), "status": "error", "skipped": False,
                     "skip_reason": None, "error": f"{type(exc).__name__}: {exc}"}]
        rec = run_plan(lambda: world_with_dt(world_path, dt), formula, mode=mode, timeout=timeout, head=head)
        skips.note(family, dt, rec)
        return [rec]

    return Task(key, go)


def peer_problems(config) -> list[tuple[str, Instance, float]]:
    """``(group, instance, dt)`` the peers run on: mazes with >= 2 passages at ``sampling_peer_dts``, and the random systems."""
    out = [("maze", maze_instance(k, dt), dt) for k in config.sampling_passages if k >= 2
           for dt in _dts(config.sampling_peer_dts)]
    out += [("random", random_instance(k, n, s, dt), dt) for k, n, dt in config.sampling_random
            for s in config.sampling_random_seeds]
    return out


def _peer_head(group: str, inst: Instance, dt: float) -> dict:
    return {"section": SECTION, "group": "peer", "of": group, **inst.fields(), "dt": dt, "problem": f"{inst.name}-dt{dt:g}"}


def _milp_tasks(config) -> list[Task]:
    if not config.sampling_milp:
        return []
    timed_out: dict[tuple, float] = {}
    out = []
    for group, inst, dt in peer_problems(config):
        family = (group, inst.passages, inst.n, inst.system_seed)

        def go(group=group, inst=inst, dt=dt, family=family) -> list[dict]:
            from ltlplan.abstraction import abstract
            from benchmarks.peers import solve_milp

            head = {**_peer_head(group, inst, dt), "peer": "milp", "seed": None, "time_limit_s": config.sampling_milp_time_limit}
            at = timed_out.get(family)
            if at is not None and dt < at:
                return [{**head, "solved": False, "status": "skipped", "time_s": None, "steps": None,
                         "skip_reason": f"timed out at dt {at:g}", "error": None}]
            try:
                world = inst.world()
                res = solve_milp(world, abstract(world), time_limit=config.sampling_milp_time_limit)
            except Exception as exc:  # noqa: BLE001 - recorded
                return [{**head, "solved": False, "status": "error", "time_s": None, "steps": None, "skip_reason": None,
                         "error": f"{type(exc).__name__}: {exc}"}]
            status = res.info.get("status")
            if status == "timeout" or (not res.solved and res.time_s >= config.sampling_milp_time_limit * 0.99):
                timed_out[family] = max(dt, timed_out.get(family, 0.0))
            return [{**head, "solved": bool(res.solved), "status": status, "time_s": float(res.time_s), "steps": res.steps,
                     "skip_reason": None, "error": res.info.get("violation"), "bound": res.info.get("bound")}]

        out.append(Task(f"{SECTION}/peer/{inst.name}-dt{dt:g}/milp", go))
    return out


def _ompl_tasks(config, ompl: dict | None) -> list[Task]:
    if ompl is None:
        ompl = ompl_status()
    planners = [p for p in (config.sampling_ompl_planners or ompl["planners"]) if p in ompl["planners"]]
    seeds = config.sampling_ompl_seeds
    # (family, planner) -> {dt: [solved, ...]}: a planner that solved no seed at a dt is not run at a smaller one
    seen: dict[tuple, dict[float, list[bool]]] = defaultdict(lambda: defaultdict(list))
    lock = threading.Lock()
    out = []
    for group, inst, dt in peer_problems(config):
        family = (group, inst.passages, inst.n, inst.system_seed)
        for p in planners:
            for s in range(1, seeds + 1):
                def go(group=group, inst=inst, dt=dt, p=p, s=s, family=family) -> list[dict]:
                    from benchmarks.peers import solve_ompl

                    limit = config.sampling_ompl_time_limit
                    head = {**_peer_head(group, inst, dt), "peer": f"ompl-{p}", "seed": s, "time_limit_s": limit,
                            "skip_reason": None}
                    with lock:
                        failed = [d for d, solved in seen[(family, p)].items()
                                  if d > dt and len(solved) == seeds and not any(solved)]
                    if failed:
                        return [{**head, "solved": False, "status": "skipped", "time_s": None, "steps": None, "error": None,
                                 "skip_reason": f"no seed solved at dt {max(failed):g}"}]
                    try:
                        res = solve_ompl(inst.world(), planner=p, seed=s, time_limit=limit, isolate=True)
                    except Exception as exc:  # noqa: BLE001 - recorded (a crashed trial process included)
                        with lock:
                            seen[(family, p)][dt].append(False)
                        return [{**head, "solved": False, "status": "error", "time_s": None, "steps": None,
                                 "error": f"{type(exc).__name__}: {exc}"}]
                    with lock:
                        seen[(family, p)][dt].append(bool(res.solved))
                    return [{**head, "solved": bool(res.solved), "status": res.info.get("status"), "time_s": float(res.time_s),
                             "steps": res.steps, "error": res.info.get("violation")}]

                out.append(Task(f"{SECTION}/peer/{inst.name}-dt{dt:g}/ompl-{p}/seed{s}", go, parallel=True))
    return out


def log_line(rec: dict) -> str:
    """One progress line of a record."""
    if rec.get("group") == "peer":
        t = "-" if rec.get("time_s") is None else f"{rec['time_s']:.2f} s"
        return f"sampling peer {rec['problem']} {rec['peer']} seed {rec['seed']}: {rec['status']} in {t}, steps {rec['steps']}"
    what = f"sampling {rec['group']} {rec['problem']} {rec['mode']} run {rec['run']}"
    if rec["status"] == "skipped":
        return f"{what}: skipped ({rec['skip_reason']})"
    if rec["status"] == "error":
        return f"{what}: error: {rec['error']}"
    first = f", first plan {rec['time_first_plan_s']:.3f} s K={rec['first_horizon']}" if rec.get("time_first_plan_s") else ""
    return (f"{what}: {'timeout' if rec['timed_out'] else rec['status']} K={rec['horizon']} lb={rec['lower_bound']} "
            f"in {rec['time_total_s']:.3f} s{first} ({rec['lp_calls']} LPs, {rec['sat_calls']} SAT calls)")


# -- statistics -------------------------------------------------------------------------------------


def _median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def _ours(results: dict) -> list[dict]:
    return [r for r in results["records"] if r.get("section") == SECTION and r.get("group") != "peer"]


def _peers(results: dict) -> list[dict]:
    return [r for r in results["records"] if r.get("section") == SECTION and r.get("group") == "peer"]


def _by(recs, *keys):
    out = defaultdict(list)
    for r in recs:
        out[tuple(r.get(k) for k in keys)].append(r)
    return out


def summarize(runs: list[dict]) -> dict:
    """Medians over the runs of one (problem, mode) that were made (skipped runs are not counted as runs).

    ``status`` is ``"sat"`` when every run made is, ``"timeout"`` when every
    one timed out, else the counts; ``time_s`` is the median total time with a
    timed-out run counted at its limit (never flattering); None when nothing ran.
    """
    made = [r for r in runs if r["status"] != "skipped"]
    out = {"runs": len(made), "skipped": len(runs) - len(made),
           "skip_reason": next((r["skip_reason"] for r in runs if r["status"] == "skipped"), None)}
    if not made:
        out.update(status="skipped", time_s=None, first_s=None, K=None, first_K=None, lower_bound=None, lps=None,
                   sats=None, all_sat=False, timeout_s=runs[0]["timeout_s"] if runs else None)
        return out
    counts = defaultdict(int)
    for r in made:
        counts["timeout" if r.get("timed_out") else r["status"]] += 1
    status = next(iter(counts)) if len(counts) == 1 else ", ".join(f"{k} {v}/{len(made)}" for k, v in sorted(counts.items()))
    ok = [r for r in made if r["status"] == "sat"]

    def t_all(key):
        vals = []
        for r in made:
            if r["status"] == "sat":
                vals.append(r.get(key))
            elif r.get("timed_out"):
                vals.append(r["timeout_s"])
            else:
                vals.append(r.get("time_total_s") if r.get("time_total_s") is not None else r.get("wall_s"))
        return vals

    out.update(status=status, all_sat=len(ok) == len(made), time_s=_median(t_all("time_total_s")),
               first_s=_median([r.get("time_first_plan_s") for r in ok]), K=_median([r["horizon"] for r in ok]),
               first_K=_median([r.get("first_horizon") for r in ok]),
               lower_bound=_median([r.get("lower_bound") for r in made]), lps=_median([r.get("lp_calls") for r in made]),
               sats=_median([r.get("sat_calls") for r in made]), timeout_s=made[0]["timeout_s"],
               time_range=(min(v for v in t_all("time_total_s") if v is not None),
                           max(v for v in t_all("time_total_s") if v is not None)) if len(made) > 1 else None)
    return out


def loglog_slope(points: list[tuple[float, float]]) -> float | None:
    """The least-squares slope b of ``log t = a + b log K`` over ``(K, t)`` points (None below two distinct K)."""
    pts = [(math.log(k), math.log(t)) for k, t in points if k and t and k > 0 and t > 0]
    if len({x for x, _ in pts}) < 2:
        return None
    n = len(pts)
    mx = sum(x for x, _ in pts) / n
    my = sum(y for _, y in pts) / n
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sxx


def proven_shortest(rec: dict) -> bool:
    """Whether a shortest-mode record's plan was proven shortest: its K is the lower bound it reports.

    At the time limit shortest mode returns the timed plan instead (K above
    the lower bound), shortened for as long as the time allowed.
    """
    return rec.get("lower_bound") == rec["horizon"]


def slopes(results: dict) -> dict[tuple[int, str], dict]:
    """Per (maze, mode): the log-log slope of the median total time against the median K over the dt that answered sat.

    First mode also gets the slope of the time to the first plan against the
    first plan's K.  Shortest mode counts a dt only when every run's plan is
    :func:`proven_shortest`: the timed plan returned at the time limit costs
    the limit, which says nothing about how the cost grows.
    ``points`` lists (dt, K, seconds).
    """
    out = {}
    mazes = [r for r in _ours(results) if r["group"] == "maze"]
    for (k, mode), recs in sorted(_by(mazes, "passages", "mode").items()):
        pts, first = [], []
        for (dt,), runs in sorted(_by(recs, "dt").items(), reverse=True):
            s = summarize(runs)
            proven = mode == "first" or all(proven_shortest(r) for r in runs if r["status"] != "skipped")
            if s["all_sat"] and s["K"] and proven:
                pts.append((dt, s["K"], s["time_s"]))
                if s["first_s"] and s["first_K"]:
                    first.append((dt, s["first_K"], s["first_s"]))
        out[(k, mode)] = {"points": pts, "slope": loglog_slope([(K, t) for _, K, t in pts]),
                          "first_points": first, "first_slope": loglog_slope([(K, t) for _, K, t in first])}
    return out


def peer_summary(results: dict) -> dict[str, dict]:
    """Per peer problem: the MILP's answer and each OMPL planner's median (a failed seed at its limit), the best planner."""
    out = {}
    for (problem,), recs in _by(_peers(results), "problem").items():
        row = {"problem": problem, "of": recs[0]["of"], "passages": recs[0]["passages"], "n": recs[0]["n"], "dt": recs[0]["dt"],
               "milp": None, "ompl": {}}
        for (peer,), runs in _by(recs, "peer").items():
            limit = runs[0]["time_limit_s"]
            solved = [r for r in runs if r["solved"]]
            made = [r for r in runs if r["status"] != "skipped"]
            v = {"runs": len(made), "solved": len(solved), "limit": limit,
                 "median_s": _median([r["time_s"] if r["solved"] else limit for r in made]),
                 "median_steps": _median([r["steps"] for r in solved]),
                 "status": ", ".join(sorted({str(r["status"]) for r in runs})),
                 "skip_reason": next((r.get("skip_reason") for r in runs if r["status"] == "skipped"), None)}
            if peer == "milp":
                row["milp"] = v
            else:
                row["ompl"][peer[5:]] = v
        ran = [p for p, v in row["ompl"].items() if v["runs"]]
        if ran:
            row["best_ompl"] = min(ran, key=lambda p: (row["ompl"][p]["median_s"], -row["ompl"][p]["solved"]))
        elif row["ompl"]:  # every planner skipped: none solved a seed at a larger dt
            row["ompl_skipped"] = next(iter(row["ompl"].values()))["skip_reason"]
        out[problem] = row
    return out


# -- rendering ----------------------------------------------------------------------------------------


def _fmt(x) -> str:
    return fmt_s(x)


def _int(x) -> str:
    if x is None:
        return "–"
    return f"{x:g}" if isinstance(x, float) else str(x)


def _time_cell(s: dict) -> str:
    if s["status"] == "skipped":
        return f"not run ({s['skip_reason']})"
    if s["status"] == "timeout":
        return f"> {_fmt(s['timeout_s'])} (timeout)"
    t = _fmt(s["time_s"])
    if s.get("time_range") and s["time_range"][0] != s["time_range"][1]:
        t += f" ({_fmt(s['time_range'][0])}–{_fmt(s['time_range'][1])})"
    return t if s["all_sat"] else f"{t} ({s['status']})"


def _status(s: dict) -> str:
    if s["status"] == "skipped":
        return "–"
    return s["status"] if s["runs"] <= 1 or not s["all_sat"] else f"sat {s['runs']}/{s['runs']}"


def _ratio(peer_s, ours_s, ok: bool) -> str:
    if peer_s is None or not ours_s:
        return "–"
    r = peer_s / ours_s
    txt = f"{r:.0f}x" if r >= 100 else f"{r:.1f}x"
    return txt if ok else f"{txt}?"


def _peer_cells(prow: dict | None, ours: dict) -> list[str]:
    if prow is None:
        return ["–", "–", "–", "–"]
    cells = []
    m = prow["milp"]
    if m is None:
        cells += ["–", "–"]
    elif m["runs"] == 0:
        cells += [f"not run ({m['skip_reason']})", "–"]
    else:
        cells += [_fmt(m["median_s"]) if m["solved"] else f"> {_fmt(m['limit'])} ({m['status']})",
                  _ratio(m["median_s"], ours.get("first_s"), ours["all_sat"]) + ("" if m["solved"] else " (at least)")]
    best = prow.get("best_ompl")
    if best is None and prow.get("ompl_skipped"):
        cells += [f"not run (every planner: {prow['ompl_skipped']})", "–"]
    elif best is None:
        cells += ["–", "–"]
    else:
        b = prow["ompl"][best]
        cells += [f"{best} {b['solved']}/{b['runs']}, {_fmt(b['median_s'])}" + ("" if b["solved"] == b["runs"] else "*"),
                  _ratio(b["median_s"], ours.get("first_s"), ours["all_sat"])
                  + (" (at least)" if b["solved"] < b["runs"] / 2 else "")]
    return cells


def _mode_summaries(recs) -> dict:
    return {key: summarize(runs) for key, runs in _by(recs, "problem", "mode").items()}


def render_sampling(results: dict) -> str:
    """The section's tables: mazes, slopes, patrol, random systems, specs, peers, and issue 10's targets."""
    ours = _ours(results)
    if not ours and not _peers(results):
        return "_Not run._"
    S = _mode_summaries(ours)
    P = peer_summary(results)
    out = [_run_line(results), ""]
    # mazes
    mazes = [r for r in ours if r["group"] == "maze"]
    if mazes:
        body = []
        for (k, dt, problem), _ in sorted(_by(mazes, "passages", "dt", "problem").items(), key=lambda x: (x[0][0], -x[0][1])):
            f = S.get((problem, "first"))
            s = S.get((problem, "shortest"))
            row = [str(k), f"{dt:g}"]
            if f:
                row += [_status(f), _int(f["first_K"]), _int(f["K"]), _fmt(f["first_s"]), _time_cell(f), _int(f["lps"]),
                        _int(f["sats"])]
            else:
                row += ["–"] * 7
            if s:
                row += [_status(s), _int(s["K"]), _int(s["lower_bound"]), _time_cell(s), _int(s["lps"]), _int(s["sats"])]
            else:
                row += ["–"] * 6
            fe = S.get((problem, FREE_END_MODE))
            row.append("–" if fe is None else (f"K {_int(fe['K'])}, {_time_cell(fe)}" if fe["all_sat"] else _time_cell(fe)))
            base = ISSUE10_BASELINE.get(k, {}).get(dt, "absent")
            row.append("–" if base == "absent" else f"unknown at {ISSUE10_BASELINE_TIMEOUT:g} s" if base is None
                       else f"{base[0]}, {_fmt(base[1])}")
            row += _peer_cells(P.get(problem), f or {"time_s": None, "all_sat": False})
            body.append(row)
        out.append("**Mazes** (`F goal`, double integrator, u_max 1; `Instance(k, \"double_integrator\", dt=dt)`)\n")
        out.append(_table(["passages", "dt", "first: status", "first K", "final K", "first plan [s]", "total [s]", "LPs",
                           "SAT calls", "shortest: status", "K", "lower bound", "total [s]", "LPs", "SAT calls",
                           "shortest, free end: K, total [s]", "issue 10, free end (K, s)", "MILP [s]", "MILP / ours (first plan)",
                           "best OMPL: solved, median [s]", "OMPL / ours (first plan)"], body))
        out.append("")
        sl = slopes(results)
        body = []
        for k in sorted({k for k, _ in sl}):
            row = [str(k)]
            for mode in MODES:
                v = sl.get((k, mode))
                if v is None:
                    row += ["–", "–"]
                    continue
                pts = ", ".join(f"dt {dt:g}: K {K:g}, {_fmt(t)} s" for dt, K, t in v["points"])
                row += [("–" if v["slope"] is None else f"{v['slope']:.2f}"), pts or "none sat"]
                if mode == "first":
                    row.append("–" if v["first_slope"] is None else f"{v['first_slope']:.2f}")
            body.append(row)
        out.append("**Log-log slope of time against K** per maze (least squares over the dt values every run of which "
                   "answered sat — in shortest mode, with its plan proven shortest; median time and K of those runs)\n")
        out.append(_table(["passages", "first: slope (total)", "first: points (dt, final K, total)",
                           "first: slope (first plan vs first K)", "shortest: slope", "shortest: points"], body))
        out.append("")
    for group, title, spec in (("patrol", "Two-room patrol across one wall", f"`{PATROL_SPEC}`"),
                               ("random", "Random systems", "`F goal`")):
        recs = [r for r in ours if r["group"] == group]
        if not recs:
            continue
        body = []
        for (problem, dt), _ in sorted(_by(recs, "problem", "dt").items(), key=lambda x: (x[0][0].split("-dt")[0], -x[0][1])):
            row = [problem]
            for mode in MODES:
                s = S.get((problem, mode))
                if s is None:
                    row += ["–"] * 5
                    continue
                row += [_status(s), _int(s["K"]), _int(s["lower_bound"]) if mode == "shortest" else _fmt(s["first_s"]),
                        _time_cell(s), f"{_int(s['lps'])} / {_int(s['sats'])}"]
            if group == "random":
                m = S.get((problem, "first")) or {"time_s": None, "all_sat": False}
                row += _peer_cells(P.get(problem), m)
            body.append(row)
        head = ["problem", "first: status", "K", "first plan [s]", "total [s]", "LPs / SAT", "shortest: status", "K",
                "lower bound", "total [s]", "LPs / SAT"]
        if group == "random":
            head += ["MILP [s]", "MILP / ours (first plan)", "best OMPL: solved, median [s]", "OMPL / ours (first plan)"]
        out.append(f"**{title}** ({spec})\n")
        out.append(_table(head, body))
        out.append("")
    specs = [r for r in ours if r["group"] == "spec"]
    if specs:
        dts = _dts({r["dt"] for r in specs})
        modes = [m for m in MODES if any(r["mode"] == m for r in specs)]
        body = []
        for (name,), recs in sorted(_by(specs, "spec").items()):
            row = [f"`{name}`"]
            for mode in modes:
                for dt in dts:
                    s = S.get((f"{name[:-4]}-dt{dt:g}", mode))
                    row.append("–" if s is None else f"{_status(s)}, K {_int(s['K'])}, {_time_cell(s)}")
            body.append(row)
        tot = []
        for mode in modes:
            for dt in dts:
                ss = [S[(f"{n[:-4]}-dt{dt:g}", mode)] for (n,) in _by(specs, "spec") if (f"{n[:-4]}-dt{dt:g}", mode) in S]
                tot.append(f"{mode} mode, dt {dt:g}: {sum(1 for s in ss if s['all_sat'])}/{len(ss)} sat")
        out.append(f"**The specs of `specs/`** on their world with the robot's dt replaced ({', '.join(tot)})\n")
        out.append(_table(["spec"] + [f"{m}, dt {dt:g}: status, K, time [s]" for m in modes for dt in dts], body))
        out.append("")
    peers = _peers(results)
    if peers:
        planners = sorted({p for row in P.values() for p in row["ompl"]})
        body = []
        for problem, row in sorted(P.items(), key=lambda x: (x[1]["of"], x[1]["passages"] or 0, x[1]["n"] or 0, -x[1]["dt"])):
            cells = [problem]
            for p in planners:
                v = row["ompl"].get(p)
                cells.append("–" if v is None else f"not run ({v['skip_reason']})" if not v["runs"] else
                             f"{v['solved']}/{v['runs']}, {_fmt(v['median_s'])}, {_int(v['median_steps'])}")
            m = row["milp"]
            cells.append("–" if m is None else (f"not run ({m['skip_reason']})" if m["runs"] == 0 else
                                                f"{m['status']}, {_fmt(m['median_s'])}, {_int(m['median_steps'])}"))
            body.append(cells)
        out.append("**Peers, every planner** (same run; OMPL: solved seeds, median time with a failed seed at its limit, "
                   "median steps; MILP: status, time, steps)\n")
        out.append(_table(["problem"] + [f"OMPL {p}" for p in planners] + ["MILP"], body))
        out.append("")
    out.append("Times are end-to-end (`Plan.stats.time_total_s`: abstraction included); *first plan* is "
               "`time_first_plan_s`, when first mode had its first verified timing (before compressing it). Medians over "
               "the runs made; a timed-out run counts at its limit. A (problem, mode) that timed out is not run again at "
               "a smaller dt or in later runs (\"not run\"). Our plans end where the robot can stay (a hold at the end); "
               "the peers (and issue 10's baseline) only reach the goal, at any speed. *X / ours* is X's median time "
               "divided by our first mode's time to its first plan (`?`: not every run of ours was sat; \"at least\": "
               "the peer's median is at its time limit). First mode's *total* includes compressing the plan, which goes "
               "on until no shorter timing is found or the time limit. OMPL's best planner is "
               "the one with the lowest median on that problem.")
    out.append("\n" + consistency_line(results))
    tr = target_rows(results)
    if tr:
        out.append("\n**Issue 10's targets** (from this run)\n")
        out.append(_table(["target", "measured", "met"], tr))
    return "\n".join(out)


def _run_line(results: dict) -> str:
    """Machine, load and OMPL of the run that measured this section (``meta["sampling_run"]`` when it was merged in)."""
    meta = results.get("meta", {})
    run = meta.get("sampling_run") or meta
    m = run.get("machine") or {}
    load = run.get("load_average") or {}
    ompl = run.get("ompl") or {}
    o = (f"OMPL {ompl.get('version')} with {', '.join(ompl.get('planners', []))}"
         + (f" ({', '.join(ompl['missing'])} skipped: {ompl.get('note')})" if ompl.get("missing") else "")
         if ompl.get("available") else f"OMPL not available ({ompl.get('note', 'not importable')}): no OMPL rows")
    return (f"Run: {m.get('cpu', '?')}, {m.get('cores', '?')} cores, Python {m.get('python', '?')}, started "
            f"{run.get('started', '?')}, {_fmt(run.get('duration_s'))} s; load average (1, 5, 15 min) at the start "
            f"{load.get('start')}, at the end {load.get('end')} — the 2 cores were shared with other work, so seconds are "
            f"inflated (LP and SAT counts are not); {o}.")


def consistency(results: dict) -> list[str]:
    """Runs that contradict each other: a plan shorter than a bound the shortest search proved infeasible (same semantics).

    Every sat run of first mode on a problem must have K >= every lower bound
    that shortest mode reported on it, every *proven* shortest plan (its K
    equal to its lower bound) must be no longer than any first-mode plan, and
    the proven shortest plans must agree on K; each violation is one line.
    (A plan not proven shortest, :func:`proven_shortest`, may differ in K from
    run to run.)
    """
    bad = []
    ours = _ours(results)
    for (problem,), recs in _by(ours, "problem").items():
        lbs = [r["lower_bound"] for r in recs if r["mode"] == "shortest" and r.get("lower_bound") is not None]
        short = [r["horizon"] for r in recs if r["mode"] == "shortest" and r["status"] == "sat" and proven_shortest(r)]
        for r in recs:
            if r["mode"] != "first" or r["status"] != "sat":
                continue
            if lbs and r["horizon"] < max(lbs):
                bad.append(f"{problem} run {r['run']}: first mode K {r['horizon']} below the proven lower bound {max(lbs)}")
            if short and r["horizon"] < min(short):
                bad.append(f"{problem} run {r['run']}: first mode K {r['horizon']} below shortest mode's K {min(short)}")
        if short and len(set(short)) > 1:
            bad.append(f"{problem}: shortest mode returned different K {sorted(set(short))}")
    return bad


def consistency_line(results: dict) -> str:
    """One sentence: whether the runs agree (see :func:`consistency`)."""
    bad = consistency(results)
    if not bad:
        return ("Consistency: every first-mode plan is at least as long as every lower bound and every plan shortest mode "
                "proved on the same problem, and the proven shortest plans agree on K.")
    return "**Inconsistent runs** (a planner bug): " + "; ".join(bad)


def _table(header, rows) -> str:
    return table(header, rows)


def _yes(ok: bool | None) -> str:
    return "(not measured)" if ok is None else "yes" if ok else "**no**"


def target_rows(results: dict) -> list[list[str]]:
    """Issue 10's targets: what each asks, what this run measured, whether it is met."""
    ours = _ours(results)
    if not ours:
        return []
    S = _mode_summaries(ours)
    rows = []

    def maze(k, dt, mode):
        return S.get((f"{maze_instance(k, dt).name}-dt{dt:g}", mode))

    # 1. every maze <= 4 passages at dt >= 0.25 sat within 60 s, both modes
    sel, bad = [], []
    for r in ours:
        if r["group"] == "maze" and r["passages"] <= 4 and r["dt"] >= 0.25 and r["mode"] in MODES:
            key = (r["problem"], r["mode"])
            if key not in sel:
                sel.append(key)
    for key in sel:
        s = S[key]
        if not (s["all_sat"] and s["time_s"] is not None and s["time_s"] <= 60.0):
            bad.append(f"{key[0]} {key[1]} ({'not run: ' + s['skip_reason'] if s['status'] == 'skipped' else s['status']})")
    if sel:
        rows.append(["every maze with <= 4 passages at dt >= 0.25 sat within 60 s, both modes",
                     f"{len(sel) - len(bad)}/{len(sel)}" + (f"; not: {', '.join(bad)}" if bad else ""), _yes(not bad)])
    # 2. first plan times
    for k, dt, limit in ((4, 0.5, 2.0), (4, 0.25, 5.0), (2, 0.1, 10.0)):
        s = maze(k, dt, "first")
        if s is None:
            continue
        ok = s["all_sat"] and s["first_s"] is not None and s["first_s"] <= limit
        rows.append([f"first plan, {k} passages at dt {dt:g} <= {limit:g} s",
                     f"first plan {_fmt(s['first_s'])} s (K {_int(s['first_K'])}), total {_fmt(s['time_s'])} s "
                     f"(K {_int(s['K'])}); {s['status']}", _yes(ok)])
    # 3. slopes
    sl = slopes(results)
    for mode in MODES:
        vals = {k: v for (k, m), v in sl.items() if m == mode}
        if not vals:
            continue
        txt = ", ".join(f"{k} passage{'s' if k > 1 else ''}: " + ("–" if v["slope"] is None else f"{v['slope']:.2f}")
                        for k, v in sorted(vals.items()))
        known = [v["slope"] for v in vals.values() if v["slope"] is not None]
        ok = bool(known) and len(known) == len(vals) and max(known) <= 1.5
        rows.append([f"slope of time against K <= 1.5 on every maze ({mode} mode)", txt, _yes(ok) if known else _yes(None)])
    # 4. patrol
    for dt, limit in ((0.5, 2.0), (0.25, 5.0)):
        s = S.get((f"patrol-dt{dt:g}", "first"))
        if s is None:
            continue
        sh = S.get((f"patrol-dt{dt:g}", "shortest"))
        extra = f"; shortest mode {_time_cell(sh)}" if sh else ""
        rows.append([f"two-room patrol at dt {dt:g} <= {limit:g} s (first mode)",
                     f"{_time_cell(s)} s total, first plan {_fmt(s['first_s'])} s, K {_int(s['K'])}{extra}",
                     _yes(s["all_sat"] and s["time_s"] <= limit)])
    # 5. specs at dt 0.25
    for mode in MODES:
        ss = {p: s for (p, m), s in S.items() if m == mode and p.endswith("-dt0.25")
              and any(r["group"] == "spec" and r["problem"] == p for r in ours)}
        if ss:
            bad = [p[:-7] for p, s in sorted(ss.items()) if not (s["all_sat"] and s["time_s"] <= 60.0)]
            rows.append([f"every spec of specs/ at dt 0.25 sat within 60 s ({mode} mode)",
                         f"{len(ss) - len(bad)}/{len(ss)}" + (f"; not: {', '.join(bad)}" if bad else ""), _yes(not bad)])
    # 6. Table I, Fig. 4 n = 50
    for mode in MODES:
        s = maze(4, 1.0, mode)
        if s is not None:
            rows.append([f"Table I (4 passages, dt 1) no slower than today ({TABLE1_TODAY_S:g} s), {mode} mode",
                         f"{_time_cell(s)} s, K {_int(s['K'])}", _yes(s["all_sat"] and s["time_s"] <= TABLE1_TODAY_S)])
    for mode in MODES:
        ss = [(p, s) for (p, m), s in S.items() if m == mode and p.startswith("maze4-n50-") and p.endswith("-dt1")]
        for p, s in ss:
            rows.append([f"Fig. 4 n = 50 on 4 passages (dt 1) <= 10 s, {mode} mode ({p})", f"{_time_cell(s)} s, K {_int(s['K'])}",
                         _yes(s["all_sat"] and s["time_s"] <= 10.0)])
    # 7. faster than OMPL
    P = peer_summary(results)
    cand = [row for row in P.values() if (row.get("best_ompl") or row.get("ompl_skipped")) and row["dt"] <= 0.5
            and ((row["of"] == "maze" and (row["passages"] or 0) >= 2) or (row["of"] == "random" and (row["n"] or 0) >= 10))]
    if cand:
        lost, inferred = [], 0
        for row in cand:
            s = S.get((row["problem"], "first"))
            if row.get("best_ompl"):
                b = row["ompl"][row["best_ompl"]]
                ompl_s, name = b["median_s"], f"{row['best_ompl']} {_fmt(b['median_s'])}"
                unsolved = b["solved"] < b["runs"] / 2  # the median is at the limit: OMPL's time is a lower bound
            else:
                ompl_s, name, unsolved = math.inf, "not run", True
                inferred += 1
            ours_s = s.get("first_s") if s else None
            if not (s and s["all_sat"] and ours_s is not None and (ours_s < ompl_s or unsolved and ours_s <= ompl_s)):
                lost.append(f"{row['problem']} (ours {_fmt(ours_s)}, {name})")
        rows.append(["faster than OMPL's best planner on mazes >= 2 passages at dt <= 0.5 and n >= 10, ours 100% sat "
                     "(our first-mode time to the first plan against OMPL's median time to its first solution)",
                     f"{len(cand) - len(lost)}/{len(cand)}" + (f"; not: {'; '.join(lost)}" if lost else "")
                     + (f" ({inferred} with OMPL not run: no seed solved at a larger dt)" if inferred else ""),
                     _yes(not lost)])
    # 8. shortest mode against issue 10 at dt 0.5
    for mode in (FREE_END_MODE, "shortest"):
        row = _versus_issue10(maze, mode)
        if row:
            rows.append(row)
    return rows


def _versus_issue10(maze, mode: str) -> list[str] | None:
    sp = []
    for k, by_dt in sorted(ISSUE10_BASELINE.items()):
        if 0.5 not in by_dt:
            continue
        s = maze(k, 0.5, mode)
        if s is None or s["status"] == "skipped":
            continue
        base = by_dt[0.5]
        base_s = ISSUE10_BASELINE_TIMEOUT if base is None else base[1]
        prefix = ">" if base is None else ""
        if s["all_sat"]:
            sp.append((k, f"{k}: {prefix}{base_s / s['time_s']:.1f}x ({_fmt(s['time_s'])} s vs {prefix}{_fmt(base_s)} s)",
                       base_s / s["time_s"] >= 4.0 if base is not None else None))
        else:
            sp.append((k, f"{k}: ours {_time_cell(s)} vs {prefix}{_fmt(base_s)} s", False))
    if not sp:
        return None
    ok = all(x is True for _, _, x in sp) if all(x is not None for _, _, x in sp) else (
        False if any(x is False for _, _, x in sp) else None)
    what = ("shortest mode, free end: issue 10's semantics" if mode == FREE_END_MODE
            else "shortest mode, plans ending at rest (issue 10 measured the free end)")
    return [f">= 4x faster than issue 10's numbers on the dt 0.5 mazes ({what}; issue 10's numbers are from "
            "another session)", "; ".join(t for _, t, _ in sp), _yes(ok)]


__all__ = [
    "SECTION", "MODES", "ISSUE10_BASELINE", "PATROL_SPEC", "patrol_world_dict", "patrol_world", "world_with_dt",
    "run_plan", "skipped_record", "sampling_tasks", "peer_problems", "log_line", "summarize", "loglog_slope", "slopes",
    "peer_summary", "render_sampling", "target_rows", "render_targets", "consistency", "consistency_line",
]


def render_targets(results: dict) -> str:
    """Issue 10's targets as a markdown table ('' when the section did not run)."""
    rows = target_rows(results)
    return _table(["target", "measured", "met"], rows) if rows else ""


# -- joining the two processes of one run ----------------------------------------------------------------


def join_runs(ours: dict, peers: dict, base: dict | None = None) -> dict:
    """One result from the two processes of one sampling run (``--sampling-parts ours`` and ``milp ompl``).

    The records are ours from ``ours`` and the peer records from ``peers``;
    ``meta["sampling_run"]`` describes the run (both commands, machine, load,
    OMPL).  With ``base`` (the page's earlier result) the section is merged
    into it (:func:`benchmarks.records.merge_results`) and ``base``'s own
    meta is kept, since the setup block describes the earlier sections.
    """
    a, b = ours["meta"], peers["meta"]
    recs = [r for r in ours["records"] if r.get("section") == SECTION and r.get("group") != "peer"]
    recs += [r for r in peers["records"] if r.get("section") == SECTION and r.get("group") == "peer"]
    cmd = f"{a.get('command')}  &  {b.get('command')} (two processes at the same time)"
    meta = dict(a)
    meta.update(command=cmd, complete=bool(a.get("complete")) and bool(b.get("complete")),
                duration_s=max(a.get("duration_s") or 0.0, b.get("duration_s") or 0.0), ompl=b.get("ompl", a.get("ompl")),
                load_average={**(a.get("load_average") or {}), "peers_start": (b.get("load_average") or {}).get("start"),
                              "peers_end": (b.get("load_average") or {}).get("end")})
    meta["section_durations_s"] = {SECTION: meta["duration_s"]}
    meta["provenance"] = {SECTION: {"command": cmd, "started": a.get("started"), "git": a.get("git")}}
    run = {k: meta.get(k) for k in ("machine", "ompl", "load_average", "command", "started", "git", "duration_s")}
    run["peers_started"] = b.get("started")
    config = dict(ours["config"])
    config.update({k: v for k, v in peers["config"].items() if k.startswith(("sampling_ompl", "sampling_milp")) or k == "jobs"})
    config["sampling_parts"] = list(PARTS)
    joined = {"meta": {**meta, "sampling_run": run}, "config": config, "records": recs}
    if base is None:
        return joined
    merged = merge_results(base, joined)
    for k in ("machine", "ompl", "load_average", "command", "started", "git", "duration_s", "complete", "resumed"):
        if k in base["meta"]:
            merged["meta"][k] = base["meta"][k]
    merged["meta"]["sampling_run"] = run
    return merged


def main(argv=None) -> int:
    """``python -m benchmarks.sampling join OURS PEERS [--merge BASE] --out OUT``."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m benchmarks.sampling", description=join_runs.__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    j = sub.add_parser("join", help="join the two processes of one sampling run")
    j.add_argument("ours")
    j.add_argument("peers")
    j.add_argument("--merge", metavar="JSON", help="merge the section into this earlier result")
    j.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    base = load_results(args.merge) if args.merge else None
    save_results(join_runs(load_results(args.ours), load_results(args.peers), base), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
