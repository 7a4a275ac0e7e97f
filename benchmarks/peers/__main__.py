"""Run the peers on the seed's mazes and print a table: ``python -m benchmarks.peers --help``.

Each OMPL trial runs isolated in a fresh process (so every (maze, planner,
seed) is reproducible); ``--jobs`` trials run at a time.  The MILP is
deterministic and runs once per maze.  Times are wall-clock seconds of the
whole peer call (the MILP's includes building every bound's model; the
abstraction is computed before and not counted).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from concurrent.futures import ThreadPoolExecutor

from benchmarks.peers import available_planners, solve_milp, solve_ompl
from benchmarks.scenarios import maze
from ltlplan.abstraction import abstract
from ltlplan.world import World


def _record(peer: str, passages: int, seed, res) -> dict:
    info = {k: v for k, v in res.info.items() if k not in ("attempts", "cells")}
    if "attempts" in res.info:
        info["attempts"] = [[K, status, round(secs, 4)] for K, status, secs, _ in res.info["attempts"]]
    return {"peer": peer, "passages": passages, "seed": seed, "solved": res.solved, "status": res.info["status"],
            "time_s": res.time_s, "steps": res.steps, "info": info}


def _median(values) -> str:
    return f"{statistics.median(values):.2f}" if values else "–"


def _table(records, limits: dict) -> str:
    rows = ["| peer | passages | solved | median time [s] (solved) | median time [s] (all, failures at the limit) | median steps |",
            "|---|---|---|---|---|---|"]
    keys = sorted({(r["peer"], r["passages"]) for r in records}, key=lambda k: (k[0] != "milp", k[0], k[1]))
    for peer, k in keys:
        runs = [r for r in records if r["peer"] == peer and r["passages"] == k]
        ok = [r for r in runs if r["solved"]]
        limit = limits[peer]
        all_times = [r["time_s"] if r["solved"] else limit for r in runs]
        rows.append(f"| {peer} | {k} | {len(ok)}/{len(runs)} | {_median([r['time_s'] for r in ok])} | "
                    f"{_median(all_times)} | {_median([r['steps'] for r in ok])} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.peers", description=__doc__.split("\n")[0])
    ap.add_argument("--passages", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--model", default="double_integrator")
    ap.add_argument("--planners", nargs="*", default=None, help="OMPL planners (default: all available)")
    ap.add_argument("--seeds", type=int, default=10, help="OMPL seeds 1..N per maze and planner")
    ap.add_argument("--ompl-time-limit", type=float, default=60.0)
    ap.add_argument("--milp-time-limit", type=float, default=600.0)
    ap.add_argument("--no-milp", action="store_true")
    ap.add_argument("--jobs", type=int, default=1, help="OMPL trials run at a time (each in its own process)")
    ap.add_argument("--json", help="also write every trial's record to this file")
    args = ap.parse_args(argv)

    planners = available_planners() if args.planners is None else tuple(args.planners)
    worlds = {k: World.from_dict(maze(k, model=args.model)) for k in args.passages}
    records, limits = [], {"milp": args.milp_time_limit}
    if not args.no_milp:
        for k, world in worlds.items():
            res = solve_milp(world, abstract(world), time_limit=args.milp_time_limit)
            records.append(_record("milp", k, None, res))
            print(f"milp passages={k}: {res.info['status']} in {res.time_s:.2f} s, steps={res.steps}", file=sys.stderr, flush=True)
    trials = [(k, p, s) for k in args.passages for p in planners for s in range(1, args.seeds + 1)]

    def run(trial):
        k, planner, seed = trial
        res = solve_ompl(worlds[k], planner=planner, seed=seed, time_limit=args.ompl_time_limit, isolate=True)
        print(f"ompl-{planner} passages={k} seed={seed}: {res.info['status']} in {res.time_s:.2f} s, steps={res.steps}",
              file=sys.stderr, flush=True)
        return _record(f"ompl-{planner}", k, seed, res)

    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        records.extend(pool.map(run, trials))
    for p in planners:
        limits[f"ompl-{p}"] = args.ompl_time_limit
    print(_table(records, limits))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"args": vars(args), "records": records}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
