"""The "Teams" benchmark: N robots × six missions × two time steps, ltlplan and two peers in one run.

``python -m benchmarks.teams [--sizes 2 4 8 16] [--dts 0.5 0.25] [--families ...] [--seeds 0 1 ...]
[--timeout S] [--milp-time-limit S] [--out teams.json] [--doc docs/benchmarks.md]`` runs the instances of
:mod:`benchmarks.scenarios.teams` (swap through doors, exchange around a central block, per-robot
patrols, coverage, a random field per seed, a corridor too narrow to pass) and records, per instance
and solver, the status, the bound K, the wall time, the LP and SAT calls.  The solvers:

* ``ltlplan`` — ``ltlplan.plan(world, formula)``, whatever the library does with a team world;
* ``prioritized`` — the decoupled baseline built from our single-robot planner: each robot's part
  planned alone by ``search.plan`` in its own world, then robot k (in the world's order) started at
  x0 up to 12 steps late, the fewest steps that keep it clear of robots 1..k-1 (checked by the team
  verifier; :func:`ltlplan.planner.team_priorities.schedule`).  The earlier robots' positions are not
  constraints of robot k's plan: only its start is shifted (``plan_team``'s repair and joint search are
  not used).  For coverage the stations are assigned
  round-robin first (station s_j to robot r_(j mod N), ``G F rj.sj``), and the team plan is then
  checked against the original mission by the team verifier;
* ``milp`` — the one-shot big-M MILP for teams (:mod:`benchmarks.peers.team_milp`), for the
  reach-and-stay families (swap, corners, field, corridor) only.

With ``--doc`` the block between ``<!-- BEGIN ltlplan-bench teams -->`` and its END marker in the
document is regenerated (:func:`render`).  Not timed tests: tests run a tiny instance set and check
the records' counts and statuses.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass

from benchmarks.scenarios.teams import FAMILIES, SEEDED, Scenario, scenario

#: The solvers, in the table's order.
SOLVERS = ("ltlplan", "prioritized", "milp")
#: The families the team MILP plans (reach and stay).
MILP_FAMILIES = ("swap", "corners", "field", "corridor")
COMMAND = "python -m benchmarks.teams"


@dataclass(frozen=True)
class TeamsConfig:
    """What one run measures: the team sizes, time steps, families, solvers and their time limits (seconds)."""

    sizes: tuple[int, ...] = (2, 4, 8, 16)
    dts: tuple[float, ...] = (0.5, 0.25)
    families: tuple[str, ...] = FAMILIES
    solvers: tuple[str, ...] = SOLVERS
    seeds: tuple[int, ...] = (0,)
    timeout: float = 60.0
    milp_time_limit: float = 60.0

    def __post_init__(self) -> None:
        if set(self.families) - set(FAMILIES) or set(self.solvers) - set(SOLVERS):
            raise ValueError(f"families are {', '.join(FAMILIES)}; solvers are {', '.join(SOLVERS)}")


def _stats(result) -> dict:
    s = result.stats
    return {"status": result.status.value, "horizon": int(result.horizon), "loop": result.loop,
            "lp_calls": int(s.lp_calls), "sat_calls": int(s.sat_calls), "stopped_in": s.stopped_in and str(s.stopped_in),
            "verification_failures": int(s.verification_failures), "team_stage": s.team_stage}


def run_ltlplan(sc: Scenario, *, timeout: float) -> dict:
    """``ltlplan.plan`` on the scenario's team world and mission."""
    import ltlplan
    from ltlplan.world import World

    world = World.from_dict(sc.world)
    t = time.perf_counter()
    result = ltlplan.plan(world, sc.formula, timeout=timeout)
    return dict(_stats(result), wall_s=time.perf_counter() - t)


def assigned(sc: Scenario) -> str:
    """The prioritized baseline's per-robot mission: the formula itself, or coverage's stations assigned round-robin."""
    if sc.family != "coverage":
        return sc.formula
    return " & ".join(f"G F r{j % sc.n}.s{j}" for j in range(sc.n))


def run_prioritized(sc: Scenario, *, timeout: float) -> dict:
    """The decoupled baseline (module docstring): per-robot plans, then start delays, checked on the real mission.

    Built here from the library's pieces, so it stays the simplest decoupled planner whatever ``plan_team`` adds:
    ``search.plan`` on each robot's part in its own world, then
    :func:`~ltlplan.planner.team_priorities.schedule` (start delays only), verified against the scenario's mission.
    """
    from ltlplan.planner import search
    from ltlplan.planner.team import own_part, split
    from ltlplan.planner.team_priorities import schedule
    from ltlplan.spec import parse
    from ltlplan.verify.team import verify_team_plan
    from ltlplan.world import World

    world = World.from_dict(sc.world)
    t = time.perf_counter()
    deadline = t + timeout
    parts, _ = split(parse(assigned(sc)), world)
    rec = {"status": "unknown", "horizon": 0, "loop": None, "lp_calls": 0, "sat_calls": 0, "stopped_in": None,
           "verification_failures": 0}
    plans = {}
    for name, conjs in parts.items():
        result = search.plan(world.view(name), own_part(conjs, name, world),
                             timeout=max(0.01, deadline - time.perf_counter()))
        rec["lp_calls"] += int(result.stats.lp_calls)
        rec["sat_calls"] += int(result.stats.sat_calls)
        if not result.found:
            rec.update(status=result.status.value, stopped_in=f"robot {name}: {result.stats.stopped_in}")
            return dict(rec, wall_s=time.perf_counter() - t)
        plans[name] = result
    team, failures = schedule(plans, parts, world, spec=sc.formula, deadline=deadline)
    rec["verification_failures"] = len(failures)
    if team is None:
        stopped = "time" if time.perf_counter() > deadline else "separation"
        return dict(rec, stopped_in=stopped, wall_s=time.perf_counter() - t)
    verdict = verify_team_plan(team, world, sc.formula)
    rec.update(status="sat" if verdict.ok else "rejected", horizon=int(team.horizon), loop=team.loop,
               violation=verdict.violation)
    return dict(rec, wall_s=time.perf_counter() - t)


def run_milp(sc: Scenario, *, time_limit: float) -> dict:
    """The team MILP peer on a reach-and-stay scenario (abstraction included in the wall time)."""
    from benchmarks.peers.team_milp import solve_team_milp
    from ltlplan.abstraction import abstract
    from ltlplan.world import World

    world = World.from_dict(sc.world)
    t = time.perf_counter()
    out = solve_team_milp(world, abstract(world), sc.goals, time_limit=time_limit)
    attempts = out.get("attempts", [])
    return {"status": {"solved": "sat"}.get(out["status"], out["status"]), "horizon": out.get("bound"),
            "milp_calls": len(attempts), "binaries": attempts[-1][3].get("binaries") if attempts else None,
            "violation": out.get("violation"), "wall_s": time.perf_counter() - t}


def measure(family: str, n: int, dt: float, solver: str, config: TeamsConfig, seed: int = 0) -> dict:
    """One record: the instance, the solver and its numbers (status "error" with the message if it raised)."""
    sc = scenario(family, n, dt, seed)
    head = {"section": "teams", "family": family, "n": n, "dt": dt, "solver": solver, "seed": sc.seed}
    t = time.perf_counter()
    try:
        if solver == "ltlplan":
            rec = run_ltlplan(sc, timeout=config.timeout)
        elif solver == "prioritized":
            rec = run_prioritized(sc, timeout=config.timeout)
        else:
            rec = run_milp(sc, time_limit=config.milp_time_limit)
    except Exception as exc:  # a benchmark records a failure and goes on
        rec = {"status": "error", "error": f"{type(exc).__name__}: {exc}", "wall_s": time.perf_counter() - t}
    return head | rec


def tasks(config: TeamsConfig) -> list[tuple[str, int, float, str, int]]:
    """The (family, n, dt, solver, seed) of a run, small teams first; the MILP only on its families.

    A :data:`SEEDED` family runs once per seed of ``config.seeds``, the others once (seed 0).
    """
    return [(f, n, dt, s, seed) for n in config.sizes for dt in config.dts for f in config.families
            for seed in (config.seeds if f in SEEDED else (0,)) for s in config.solvers
            if s != "milp" or f in MILP_FAMILIES]


def log_line(rec: dict) -> str:
    """One record as a progress line."""
    seed = f" seed={rec['seed']}" if rec.get("seed") is not None else ""
    return (f"teams: {rec['family']} N={rec['n']} dt={rec['dt']}{seed} {rec['solver']}: {rec['status']} "
            f"K={rec.get('horizon')} {rec['wall_s']:.2f} s (load {os.getloadavg()[0]:.2f})")


def suite_tasks(config: TeamsConfig) -> list:
    """The tasks of the suite's "teams" section (``python -m benchmarks --sections teams``), one per measurement."""
    from benchmarks.records import Task

    return [Task(f"teams/{f}/{n}/{dt:g}/{s}" if f not in SEEDED else f"teams/{f}/{n}/{dt:g}/seed{seed}/{s}",
                 lambda f=f, n=n, dt=dt, s=s, seed=seed: [measure(f, n, dt, s, config, seed)])
            for f, n, dt, s, seed in tasks(config)]


def run(config: TeamsConfig, *, log=None, checkpoint=None) -> dict:
    """Measure every task of ``config``; ``{"meta", "config", "records"}`` (``checkpoint`` gets it after each)."""
    log = log or (lambda _m: None)
    records: list[dict] = []
    meta = {"command": COMMAND, "started": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "load_average_start": os.getloadavg()}
    result = {"meta": meta, "config": {k: getattr(config, k) for k in config.__dataclass_fields__}, "records": records}
    for family, n, dt, solver, seed in tasks(config):
        rec = measure(family, n, dt, solver, config, seed)
        records.append(rec)
        log(log_line(rec))
        meta["load_average_end"] = os.getloadavg()
        if checkpoint is not None:
            checkpoint(result)
    return result


def _cell(rec: dict | None) -> str:
    """``status K t`` of one record for the table (``—`` when not run)."""
    if rec is None:
        return "—"
    k = "" if rec.get("horizon") in (None, 0) or rec["status"] != "sat" else f" K={rec['horizon']}"
    extra = f", {rec['stopped_in']}" if rec.get("stopped_in") and rec["status"] != "sat" else ""
    stage = f" ({rec['team_stage']})" if rec.get("team_stage") and rec["status"] == "sat" else ""
    return f"{rec['status']}{k}{extra}, {rec['wall_s']:.1f} s{stage}"


def _index(results: dict) -> dict:
    """The records by (family, n, dt, seed, solver); seed None for the families without one."""
    return {(r["family"], r["n"], r["dt"], r.get("seed"), r["solver"]): r for r in results["records"]}


def table(results: dict) -> str:
    """The results table: one row per instance, ltlplan's counts and every solver's status, K and time."""
    by = _index(results)
    keys = sorted({k[:4] for k in by}, key=lambda k: (FAMILIES.index(k[0]), k[1], -k[2], k[3] or 0))
    lines = ["| mission | N | dt | ltlplan | LPs | SAT | prioritized | team MILP |", "|---|---|---|---|---|---|---|---|"]
    for key in keys:
        family, n, dt, seed = key
        ours = by.get(key + ("ltlplan",))
        name = family if seed is None else f"{family} (seed {seed})"
        lines.append(f"| {name} | {n} | {dt:g} | {_cell(ours)} | {ours and ours.get('lp_calls', '')} | "
                     f"{ours and ours.get('sat_calls', '')} | {_cell(by.get(key + ('prioritized',)))} | "
                     f"{_cell(by.get(key + ('milp',)))} |")
    return "\n".join(lines)


def targets(results: dict) -> list[str]:
    """The issue's targets this run can judge, each ``met``/``missed``/``not measured`` with the numbers."""
    by = _index(results)

    def ours(family, n, limit, status="sat"):
        r = by.get((family, n, 0.5, None, "ltlplan"))
        if r is None:
            return "not measured"
        ok = r["status"] == status and r["wall_s"] <= limit
        return f"{'met' if ok else 'missed'} ({_cell(r)})"

    field = sorted((k[3], r) for k, r in by.items() if k[:3] == ("field", 16, 0.5) and k[4] == "ltlplan")
    if field:
        won = [seed for seed, r in field if r["status"] == "sat" and r["wall_s"] <= 60.0]
        slowest = max(r["wall_s"] for _, r in field)
        field_text = (f"{'met' if len(won) == len(field) >= 10 else 'missed'} ({len(won)} of {len(field)} seeds sat "
                      f"within 60 s, slowest {slowest:.1f} s"
                      + ("" if len(field) >= 10 else "; fewer than 10 seeds measured") + ")")
    else:
        field_text = "not measured"
    faster = [(k, by[k]["wall_s"], by[k[:4] + ("ltlplan",)]) for k in by
              if k[4] == "milp" and k[1] >= 4 and k[0] != "corridor"]
    lost = [f"{f} N={n} dt={dt:g}" + ("" if seed is None else f" seed {seed}")
            for (f, n, dt, seed, _), t, r in faster if r is None or not (r["status"] == "sat" and
            (by[(f, n, dt, seed, "milp")]["status"] != "sat" or r["wall_s"] < t))]
    swap = [k for k in by if k[0] == "swap" and k[4] == "prioritized" and by[k]["status"] != "sat"]
    won = [f"N={k[1]} dt={k[2]:g}" for k in swap if by.get(k[:4] + ("ltlplan",), {}).get("status") == "sat"]
    return [
        f"2 robots swapping through one door, sat and verified, <= 2 s: {ours('swap', 2, 2.0)}",
        f"the same with no pocket and a door narrower than the separation (the corridor, N = 2), unsat <= 5 s: "
        f"{ours('corridor', 2, 5.0, 'unsat')}",
        f"4 robots exchanging corners, dt 0.5, <= 5 s: {ours('corners', 4, 5.0)}",
        f"8 robots with per-robot patrols in the rooms world, <= 30 s: {ours('patrols', 8, 30.0)}",
        f"16 robots reach-avoid on a 40 m field with 30 obstacles, dt 0.5, 100 % sat within 60 s over 10 seeds: "
        f"{field_text}",
        f"faster than the team MILP on every instance with >= 4 robots: "
        f"{'met' if faster and not lost else 'missed' if faster else 'not measured'}"
        + (f" (not on {', '.join(lost)})" if lost else ""),
        f"sat where prioritized planning fails (the swap): prioritized fails on {len(swap)} swap instance(s), "
        f"ltlplan sat on {len(won)} of them" + (f" ({', '.join(won)})" if won else ""),
    ]


def render(results: dict) -> str:
    """The generated block of docs/benchmarks.md: the table, the targets, the limits, the load and the command."""
    meta = results["meta"]
    return render_block(results, results["config"], meta.get("load_average_start"), meta.get("load_average_end")) + (
        f"\n\nGenerated by `{meta['command']}` on {meta['started']}.")


def render_block(results: dict, config: dict, load_start, load_end) -> str:
    """The table, the targets, the time limits (``timeout``, ``milp_time_limit`` in ``config``) and the load."""
    lines = [table(results), "", "Targets (issue 24):", ""] + [f"* {t}" for t in targets(results)]
    lines += ["", f"Time limits: ltlplan and prioritized {config['timeout']:g} s, team MILP "
              f"{config['milp_time_limit']:g} s. Load average (1, 5, 15 min) at the start {_load(load_start)}, at the "
              f"end {_load(load_end)}: the machine was shared, so the seconds are upper bounds."]
    return "\n".join(lines)


def render_suite(results: dict) -> str | None:
    """The block from a suite result (``python -m benchmarks``), or None when it measured no team."""
    recs = [r for r in results.get("records", []) if r.get("section") == "teams"]
    if not recs:
        return None
    cfg = results.get("config", {})
    load = results.get("meta", {}).get("load_average", {})
    return render_block({"records": recs}, {"timeout": cfg.get("teams_timeout", float("nan")),
                                            "milp_time_limit": cfg.get("teams_milp_time_limit", float("nan"))},
                        load.get("start"), load.get("end"))


def _load(values) -> str:
    return "?" if not values else " / ".join(f"{v:.2f}" for v in values)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=COMMAND, description="Run the Teams benchmark (ltlplan, prioritized planning, "
                                "the team MILP) and write the results; with --doc, regenerate its block.")
    p.add_argument("--sizes", type=int, nargs="+", default=list(TeamsConfig.sizes), metavar="N")
    p.add_argument("--dts", type=float, nargs="+", default=list(TeamsConfig.dts), metavar="DT")
    p.add_argument("--families", nargs="+", default=list(FAMILIES), choices=FAMILIES)
    p.add_argument("--solvers", nargs="+", default=list(SOLVERS), choices=SOLVERS)
    p.add_argument("--seeds", type=int, nargs="+", default=list(TeamsConfig.seeds), metavar="SEED",
                   help="the instances of the seeded families (field)")
    p.add_argument("--timeout", type=float, default=TeamsConfig.timeout, metavar="S")
    p.add_argument("--milp-time-limit", type=float, default=TeamsConfig.milp_time_limit, metavar="S")
    p.add_argument("--out", metavar="JSON", help="write the results here (after every measurement)")
    p.add_argument("--from", dest="source", metavar="JSON", help="render this earlier result instead of running")
    p.add_argument("--doc", metavar="MD", help="regenerate the Teams block of this markdown file")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.source:
        with open(args.source, encoding="utf-8") as fh:
            results = json.load(fh)
    else:
        config = TeamsConfig(sizes=tuple(args.sizes), dts=tuple(args.dts), families=tuple(args.families),
                             solvers=tuple(args.solvers), seeds=tuple(args.seeds), timeout=args.timeout,
                             milp_time_limit=args.milp_time_limit)

        def save(result: dict) -> None:
            if args.out:
                from ltlplan.io.outputs import write_text

                write_text(args.out, json.dumps(result, indent=1, default=str) + "\n")

        results = run(config, log=lambda m: print(m, file=sys.stderr, flush=True), checkpoint=save)
    if args.doc:
        from benchmarks.tables import place_blocks
        from ltlplan.io.outputs import write_text

        with open(args.doc, encoding="utf-8") as fh:
            text = fh.read()
        write_text(args.doc, place_blocks(text, {"teams": render(results)}, {"teams": "Teams"}))
    else:
        print(render(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
