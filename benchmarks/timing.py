"""Benchmarks of the timing search alone (:mod:`ltlplan.planner.timing`), for ``docs/design-timing.md``.

``python -m benchmarks.timing [--quick] [--variant NAME ...] [--json out.json]``

For each instance the visit sequence is the product witness of
:func:`ltlplan.discrete.graph_satisfiable` (collapsed), and each variant is
timed from a freshly built :class:`~ltlplan.continuous.ContinuousProblem`
(abstraction excluded): ``retime`` (LPs, seconds, K of the first feasible
timing), then ``compress`` (LPs, seconds, K).  Endings: ``free`` (the finite
run, the robot may still move at the end; the planner's plans today),
``rest`` (a lasso on the last visit with ``d_m = 1``: the robot stops) and
``lasso`` (the witness's own lasso, for the specs that need one).
Variants: ``estimate`` (the module's method), ``uniform`` (every duration
the same, doubled until feasible — the baseline), ``ones`` (start from
``d_i = 1`` and let the prefix repair do everything).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from benchmarks.records import Instance
from ltlplan.abstraction import abstract
from ltlplan.continuous import ContinuousProblem, LpSession, TimeLimitReached, check, formulation_for
from ltlplan.discrete import graph_satisfiable
from ltlplan.planner import timing as T
from ltlplan.planner.start import initial_cells
from ltlplan.spec import parse
from ltlplan.world import World

#: Seconds each retime may take before it counts as a timeout.
RETIME_LIMIT = 60.0
ROOMS = Path(__file__).resolve().parents[1] / "specs" / "worlds" / "rooms.json"  # benchmarks/ is at the root


def instances(quick: bool = False):
    """``(name, world, spec)`` of the measured instances."""
    out = []
    mazes = [(4, 0.5), (4, 0.25), (2, 0.1)] if quick else [(1, 0.5), (2, 0.5), (3, 0.5), (4, 0.5), (4, 0.25), (2, 0.1),
                                                           (1, 1.0), (2, 1.0), (3, 1.0), (4, 1.0), (4, 0.1)]
    for k, dt in mazes:
        out.append((f"maze{k} di dt={dt}", Instance(k, "double_integrator", dt=dt).world(), "F goal"))
    if not quick:
        for k in (2, 4):
            for n in (10, 50):
                out.append((f"maze{k} n={n} s1 dt=0.5", Instance(k, "random", n=n, system_seed=1, dt=0.5).world(), "F goal"))
    rooms = json.loads(ROOMS.read_text())
    for dt in (1.0, 0.5) if not quick else (0.5,):
        rooms["robot"]["dt"] = dt
        out.append((f"rooms GF r1&GF r2 dt={dt}", World.from_dict(rooms, source=str(ROOMS)), "G F r1 & G F r2"))
    return out


def witness_visits(world, spec: str):
    """``(problem, visits, loop_visit)``: the problem and the collapsed product witness."""
    graph = abstract(world)
    adjacency, labels = graph.adjacency, graph.labels
    wit = graph_satisfiable(adjacency, labels, initial_cells(world, graph)[0], parse(spec))
    visits, loop_visit = T.collapse(wit.cells, wit.loop)
    if spec == "F goal":  # the witness loops in the goal; the plan need only get there
        loop_visit = None
    return graph, visits, loop_visit


def uniform_retime(session, visits, loop_visit=None, rest=False, max_total=T.MAX_TOTAL):
    """The baseline: every duration D, D = 1, 2, 4, ... until the LP is feasible."""
    problem = session.problem
    t0, c0 = time.perf_counter(), session.stats.calls
    D = 1
    while True:
        d = [D] * len(visits)
        if sum(d) + D > max_total:
            return None
        cells, loop = T.expand(visits, d, loop_visit, rest=rest)
        r = check(problem, cells, loop, session=session)
        if r.feasible:
            return T.Timing(tuple(visits), loop_visit if not rest else len(visits) - 1, tuple(d), cells, loop, r,
                            session.stats.calls - c0, time.perf_counter() - t0, rest)
        D *= 2


def run_one(world, graph, visits, loop_visit, *, variant: str, ending: str, compress_lps: int | None = None):
    n = np.asarray(world.robot.A).shape[0]
    problem = ContinuousProblem.build(world.robot, graph, formulation=formulation_for(n))
    session = LpSession(problem)
    rest = ending == "rest"
    if ending == "lasso":
        if loop_visit is None:
            return None
    else:
        loop_visit = None
    t0 = time.perf_counter()
    if variant == "uniform":
        tm = uniform_retime(session, visits, loop_visit, rest)
    else:
        guess = [1] * len(visits) if variant == "ones" else None
        try:
            tm = T.retime(problem, visits, loop_visit=loop_visit, rest=rest, durations=guess, deadline=t0 + RETIME_LIMIT,
                         session=session)
        except TimeLimitReached:
            tm = "timeout"
    t1 = time.perf_counter()
    row = {"variant": variant, "ending": ending, "visits": len(visits), "retime_s": t1 - t0,
           "retime_lps": session.stats.calls}
    if tm is None or tm == "timeout":
        row["retime_K"] = tm
        return row
    row.update(retime_K=tm.K, estimate=list(T.estimate(problem, visits, loop_visit)), first=list(tm.durations))
    c0 = session.stats.calls
    tc = T.compress(problem, tm, deadline=time.perf_counter() + 60, max_lps=compress_lps, session=session)
    row.update(compress_s=time.perf_counter() - t1, compress_lps=session.stats.calls - c0, compress_K=tc.K,
               final=list(tc.durations))
    return row


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.timing", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the three target mazes and the rooms lasso only")
    ap.add_argument("--variant", action="append", choices=("estimate", "uniform", "ones"))
    ap.add_argument("--ending", action="append", choices=("free", "rest", "lasso"))
    ap.add_argument("--json", help="write the rows here")
    args = ap.parse_args(argv)
    variants = args.variant or ["estimate"]
    endings = args.ending or ["free", "rest", "lasso"]
    rows = []
    print(f"{'instance':28} {'variant':8} {'end':4} {'m+1':>3} | {'retime LPs':>10} {'s':>6} {'K':>5} | "
          f"{'compress LPs':>12} {'s':>6} {'K':>5}")
    for name, world, spec in instances(args.quick):
        graph, visits, loop_visit = witness_visits(world, spec)
        for variant in variants:
            for ending in endings:
                row = run_one(world, graph, visits, loop_visit, variant=variant, ending=ending)
                if row is None:
                    continue
                row["instance"] = name
                rows.append(row)
                if row["retime_K"] in (None, "timeout"):
                    print(f"{name:28} {variant:8} {ending:4} {row['visits']:3} | {row['retime_lps']:10} "
                          f"{row['retime_s']:6.2f}  {row['retime_K'] or 'none'}")
                    continue
                print(f"{name:28} {variant:8} {ending:4} {row['visits']:3} | {row['retime_lps']:10} {row['retime_s']:6.2f} "
                      f"{row['retime_K']:5} | {row['compress_lps']:12} {row['compress_s']:6.2f} {row['compress_K']:5}",
                      flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
