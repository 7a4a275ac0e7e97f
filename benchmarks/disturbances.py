"""Disturbances: robust against nominal plans under simulated disturbances, and the largest bound with a robust plan.

``python -m benchmarks.disturbances [--worlds rooms maze2 maze4] [--systems double random10] [--dt 0.5 0.25]
[--fractions 0 0.01 0.05 0.1 0.2] [--runs N] [--timeout T] [--repeat R] [--bisect WORLD ...] [--out JSONL]``

Each instance is a bundled world (``specs/worlds/``: the rooms world with
``F goal & G !hazard``, the mazes with ``F goal``) with its robot — the
double integrator (``double``) or the random 10-state system of the other
benchmarks (``random10``: :func:`benchmarks.systems.random_robot` with
n = 10, seed 0, at the world's start) — pushed through its input matrix by
``d`` with ``|d_i| <= f·ū`` each step (``"disturbance": {"E": B, "box":
...}``: ``w = B d``, the LQR gain), for each time step dt and fraction f.
Per instance: the robust plan's status, K, time and its ratio to the time
of the plan made without the disturbance (f = 0), the tube's width (twice
the largest position half-width), the minimum clearance of the plan's
nominal path from the obstacles and the workspace's walls (measured on the
world's shapes, :func:`ltlplan.planner.quality.clearance`) and that of the
plan made without the disturbance, and, for both plans, the runs with a
violation among ``--runs`` uniform and ``--runs`` vertex disturbances
(:func:`ltlplan.planner.simulate.simulate`, which also checks the labels
between samples; the labels of the regions the spec names).  ``--bisect WORLD ...`` then brackets the largest f
with a robust ``sat`` for those worlds and every system at the first dt, to 5 % (relative), by
doubling and bisection from the largest f of the table that was ``sat``, with what the plan at the bracket's
top answered (``unsat`` and why, or ``unknown``: only the time limit).  One JSON line
per run; a Markdown table at the end.  The specs are parsed once before
any timing (the parser's tables are built on the first parse of a process,
which would otherwise land in the first plan's time, the nominal's).  No timing assertion anywhere:
report the load average (``uptime``) with the times.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from benchmarks.systems import random_robot
from ltlplan import plan
from ltlplan.continuous.robust import tube_of
from ltlplan.planner import quality
from ltlplan.planner.simulate import simulate
from ltlplan.spec import parse
from ltlplan.world import World

WORLDS = Path(__file__).resolve().parents[1] / "specs" / "worlds"
SPECS = {"rooms": "F goal & G !hazard", "maze2": "F goal", "maze4": "F goal"}
#: The robots: the world's double integrator, or the random system with 10 states (seed 0) in its place.
SYSTEMS = ("double", "random10")
#: The relative precision of the bisection over the disturbance bound.
BISECT_PRECISION = 0.05


def instance(name: str, dt: float, fraction: float, system: str = "double") -> World:
    """The bundled world ``name`` with ``system``'s robot, dt and, for fraction > 0, an input disturbance of ``fraction·ū``."""
    doc = json.loads((WORLDS / f"{name}.json").read_text())
    robot = dict(doc["robot"], dt=dt)
    if system == "random10":
        robot = random_robot(10, seed=0, dt=dt, u_max=float(robot["u_max"]), p0=robot["x0"][:2])
    elif system != "double":
        raise ValueError(f"system must be one of {SYSTEMS}, not {system!r}")
    if fraction > 0:
        bound = fraction * float(robot["u_max"])
        if system == "double":
            w = len(robot["x0"]) // 2
            B = np.vstack([0.5 * dt * dt * np.eye(w), dt * np.eye(w)])
        else:
            B = np.asarray(robot["B"])
        robot["disturbance"] = {"E": B.tolist(), "box": [[-bound, bound]] * B.shape[1]}
    doc["robot"] = robot
    return World.from_dict(doc, source=f"{name}.json")


@dataclass(frozen=True)
class Timed:
    """A plan and the seconds it took."""

    plan: object
    seconds: float


def timed_plan(world: World, spec: str, timeout: float, repeat: int = 1) -> Timed:
    """``plan(world, spec)`` and its wall-clock time: the median of ``repeat`` plans (the last plan's answer)."""
    seconds = []
    for _ in range(max(1, repeat)):
        started = time.perf_counter()
        found = plan(world, spec, timeout=timeout)
        seconds.append(time.perf_counter() - started)
    return Timed(found, statistics.median(seconds))


def clearance(found, world: World) -> float | None:
    """The minimum distance of ``found``'s (nominal) path from the obstacles and the walls of ``world`` (None without a plan).

    Measured on the world's own shapes for its point robot
    (:func:`ltlplan.planner.quality.clearance`), not the plan's
    ``min_clearance_free_space``: a robust plan is judged with the tube as
    its body, whose clearance is what the tube leaves to spare.
    """
    if not found.found:
        return None
    value = quality.clearance(found, world)["min_clearance_free_space"]
    return None if value is None else round(float(value), 6)


def _failed(found, world, spec: str, runs: int, seed: int) -> dict:
    """Runs with a violation of ``found`` in the disturbed ``world``, per disturbance mode.

    Only the labels of the regions ``spec`` names are compared: the tube
    keeps those (the rooms world's r1..r4 may switch where the spec does not
    care), each atom the X-free spec reads with one polarity on one side only.
    """
    return {mode: simulate(found, world, runs=runs, mode=mode, seed=seed, formula=spec).failed_runs
            for mode in ("uniform", "vertex")}


def measure(name: str, dt: float, fraction: float, *, runs: int, timeout: float, nominal: Timed,
            system: str = "double", repeat: int = 1) -> dict:
    """One row: the robust plan of the instance and the simulated violations of it and of ``nominal``."""
    world = instance(name, dt, fraction, system)
    robust = timed_plan(world, SPECS[name], timeout, repeat)
    found = robust.plan
    row = {"world": name, "system": system, "dt": dt, "fraction": fraction, "status": found.status.value,
           "K": found.horizon if found.found else None, "time_s": round(robust.seconds, 3),
           "nominal_time_s": round(nominal.seconds, 3), "time_ratio": None,
           "clearance_m": clearance(found, world), "nominal_clearance_m": clearance(nominal.plan, world)}
    if found.found and nominal.plan.found:
        row["time_ratio"] = round(robust.seconds / nominal.seconds, 3)
    if fraction > 0:
        row["tube_width"] = round(2 * float(np.max(tube_of(world.robot).position)), 6)
        if found.found:
            row["robust_failed"] = _failed(found, world, SPECS[name], runs, seed=1)
        if nominal.plan.found:
            row["nominal_failed"] = _failed(nominal.plan, world, SPECS[name], runs, seed=1)
    return row


def bisect(name: str, dt: float, lo: float, hi: float, *, timeout: float, system: str = "double") -> dict:
    """The bracket ``lo < hi`` of the largest f with a robust ``sat``: lo has one, hi not, ``hi - lo <= BISECT_PRECISION · hi``.

    Returns ``{"lo", "hi", "plans", "hi_status", "hi_reason"}``: the number of
    bisection plans, and what the plan at hi answered (``unsat`` with its
    reason, or ``unknown`` when the time limit bit: then hi is only where
    this limit stops finding one).
    """
    count, last = 0, None
    while hi - lo > BISECT_PRECISION * hi:
        mid = 0.5 * (lo + hi)
        count += 1
        found = plan(instance(name, dt, mid, system), SPECS[name], timeout=timeout)
        if found.found:
            lo = mid
        else:
            hi, last = mid, found
    return {"lo": lo, "hi": hi, "plans": count, "hi_status": None if last is None else last.status.value,
            "hi_reason": None if last is None else (last.stats.unsat_reason or last.stats.stopped_in or "")}


def largest_bound(rows: list[dict], name: str, system: str, dt: float, *, timeout: float) -> dict:
    """The bisection for one world, system and dt, from the largest f of ``rows`` with a robust ``sat``."""
    sat = [r["fraction"] for r in rows
           if r["world"] == name and r["system"] == system and r["dt"] == dt and r["status"] == "sat"]
    lo = max(sat, default=0.0)
    hi = 2 * max(lo, 0.05)
    doubling, last = 0, None
    while True:
        doubling += 1
        last = plan(instance(name, dt, hi, system), SPECS[name], timeout=timeout)
        if not last.found:
            break
        lo, hi = hi, 2 * hi
    result = bisect(name, dt, lo, hi, timeout=timeout, system=system)
    if result["hi_status"] is None:  # hi was never lowered: the doubling's last plan is hi's answer
        result.update(hi_status=last.status.value, hi_reason=last.stats.unsat_reason or last.stats.stopped_in or "")
    return {"world": name, "system": system, "dt": dt, "plans": result["plans"] + doubling,
            **{k: v for k, v in result.items() if k != "plans"}}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", nargs="+", default=list(SPECS), choices=list(SPECS))
    ap.add_argument("--systems", nargs="+", default=list(SYSTEMS), choices=list(SYSTEMS),
                    help="the robots (default both: the double integrator and the random 10-state system)")
    ap.add_argument("--dt", nargs="+", type=float, default=[0.5, 0.25])
    ap.add_argument("--fractions", nargs="+", type=float, default=[0.0, 0.01, 0.05, 0.1, 0.2])
    ap.add_argument("--runs", type=int, default=10_000, help="simulated runs per plan and mode (default 10000)")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=1,
                    help="plan each instance this many times and report the median time (default 1)")
    ap.add_argument("--bisect", nargs="+", choices=list(SPECS), default=None, metavar="WORLD",
                    help="bracket the largest f with a robust sat to 5 %% for these worlds, every system, the first dt")
    ap.add_argument("--out", default=None, help="also write the JSON lines here")
    args = ap.parse_args(argv)
    for spec in SPECS.values():  # the parser's tables are built once per process: in no plan's time
        parse(spec)
    rows = []
    out = open(args.out, "w", encoding="utf-8") if args.out else None
    try:
        for name in args.worlds:
            for system in args.systems:
                for dt in args.dt:
                    nominal = timed_plan(instance(name, dt, 0.0, system), SPECS[name], args.timeout, args.repeat)
                    for f in args.fractions:
                        row = measure(name, dt, f, runs=args.runs, timeout=args.timeout, nominal=nominal, system=system,
                                      repeat=args.repeat)
                        rows.append(row)
                        line = json.dumps(row)
                        print(line, flush=True)
                        if out:
                            out.write(line + "\n")
        bounds = []
        for name in args.bisect or ():
            for system in args.systems:
                found = largest_bound(rows, name, system, args.dt[0], timeout=args.timeout)
                bounds.append(found)
                line = json.dumps({"bisection": found})
                print(line, flush=True)
                if out:
                    out.write(line + "\n")
    finally:
        if out:
            out.close()
    print(table(rows, args.runs))
    if bounds:
        print()
        print(bounds_table(bounds))


def table(rows: list[dict], runs: int) -> str:
    """The Markdown table of ``rows``."""
    lines = ["| world | system | dt | f·ū | status | K | time [s] | robust / nominal time | tube width [m] "
             "| clearance [m] (robust / nominal) | robust: failed runs (uniform / vertex) "
             f"| nominal: failed runs (uniform / vertex) of {runs} |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def pair(d):
        return "–" if d is None else f"{d['uniform']} / {d['vertex']}"

    def number(x, form):
        return "–" if x is None else format(x, form)

    for r in rows:
        lines.append(f"| {r['world']} | {r.get('system', 'double')} | {r['dt']:g} | {r['fraction']:g} | {r['status']} | "
                     f"{r['K'] or '–'} | {r['time_s']:.2f} | {number(r.get('time_ratio'), '.2f')} | "
                     f"{r.get('tube_width', 0):.4g} | {number(r.get('clearance_m'), '.3g')} / "
                     f"{number(r.get('nominal_clearance_m'), '.3g')} | {pair(r.get('robust_failed'))} | "
                     f"{pair(r.get('nominal_failed'))} |")
    return "\n".join(lines)


def bounds_table(bounds: list[dict]) -> str:
    """The Markdown table of the bisections."""
    lines = ["| world | system | dt | largest f with a robust sat | the first f without one | its answer | plans |",
             "|---|---|---|---|---|---|---|"]
    for b in bounds:
        why = b["hi_status"] + (f" ({b['hi_reason']})" if b.get("hi_reason") else "")
        lines.append(f"| {b['world']} | {b['system']} | {b['dt']:g} | {b['lo']:.4g} | {b['hi']:.4g} | {why} | "
                     f"{b['plans']} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
