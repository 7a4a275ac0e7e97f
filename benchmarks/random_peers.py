"""Ours (first mode, time to the first verified plan) against OMPL (time to its first verified solution) on random systems.

``python -m benchmarks.random_peers OUT.json``: the random systems of issue 10
(n = 10 and 50, system seed 0, on the mazes with 2 and 4 passages, dt 0.5,
``F goal``), three runs of ours and OMPL's RRT and KPIECE1 with three seeds
each (15 s limit, each OMPL run in a fresh process), one after the other in
one process.  A quicker, focused cut of the Sampling-rate section's random
part (``python -m benchmarks --sections sampling``), which also runs the mazes.
Needs OMPL (``pip install '.[bench]'``).
"""
import json
import statistics
import sys
import time

import ltlplan
from benchmarks.sampling import random_instance
from benchmarks.peers import solve_ompl


def main() -> None:
    """Run the comparison and write the runs as JSON to ``sys.argv[1]``; one summary line per instance."""
    rows = []
    for k, n in ((2, 10), (2, 50), (4, 10), (4, 50)):
        inst = random_instance(k, n, 0, 0.5)
        w = inst.world()
        ours = []
        for _ in range(3):
            t = time.perf_counter(); p = ltlplan.plan(w, "F goal", timeout=60)
            ours.append((p.status.value, p.stats.time_first_plan_s, time.perf_counter() - t, p.horizon))
        peers = {}
        for planner in ("RRT", "KPIECE1"):
            res = []
            for seed in range(3):
                r = solve_ompl(w, planner=planner, seed=seed, time_limit=15.0, isolate=True)
                res.append((r.solved, r.time_s if r.solved else 15.0))
            peers[planner] = res
        row = {"maze": k, "n": n, "ours": ours, "ompl": peers}
        rows.append(row)
        med_first = statistics.median(o[1] for o in ours if o[0] == "sat")
        line = f"maze{k} n{n} dt0.5: ours first plan median {med_first:.2f} s (sat {sum(o[0]=='sat' for o in ours)}/3, total {statistics.median(o[2] for o in ours):.1f} s)"
        for planner, res in peers.items():
            line += f"; {planner} median {statistics.median(t for _, t in res):.2f} s solved {sum(s for s, _ in res)}/3"
        print(line, flush=True)
    json.dump(rows, open(sys.argv[1], "w"), indent=1)


if __name__ == "__main__":
    main()
