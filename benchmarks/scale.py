"""The "Scale" curves: plan time against the number of waypoints, the world's size and the state dimension n.

``python -m benchmarks.scale [--quick] [--curves waypoints polygons boxes n hidden patrol] [--timeout 60]
[--peers] [--out scale.json] [--doc docs/benchmarks.md] [--from scale.json]``

Each point is one ``ltlplan.plan(world, spec, timeout=...)`` in a child process
of its own (its peak resident memory is the point's alone), on the project's
generators:

* ``waypoints`` — ``F w1 & … & F wN & G !hazard`` on 200 random polygons
  (:mod:`benchmarks.waypoints`, the flat chain a user writes);
* ``patrol`` — ``G F w1 & … & G F wN & G !hazard`` on the same world;
* ``polygons`` — ``G F a & G F goal`` on ``random_polygons(N, seed=0, dt=0.5)``
  (the verifier's cost grows with the world);
* ``boxes`` — ``F goal`` on ``boxes_3d(N, seed=0, dt=0.5)``;
* ``n`` — ``F goal`` for the random system of n states (:mod:`benchmarks.systems`,
  seed 0) on the 4-passage maze at dt 0.5 (the LPs' cost grows with n);
* ``hidden`` — the 20-state system (seed 0) through the 2-passage maze at dt 0.2,
  at rest at the end.

A curve's table gives status, K, the first plan's time and the total, the LP
time and calls (the one-LP limit: the total is about calls × seconds per LP),
the verifier's time and share, the peak memory and the load average when the
point started; under it the least-squares slope of log(total time) against
log(size).  With ``--peers`` the one-shot MILP and OMPL's KPIECE1 plan the same
points of the reach curves in the same run (:mod:`benchmarks.scale_peers`), a
column each.  :data:`TARGETS` are the issue's targets for these rows, marked met
or not met.  ``--doc`` writes the tables between the ``scale`` markers of the
document.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass

from benchmarks.sampling import loglog_slope
from benchmarks.scale_peers import PEER_CURVES, PEERS, measure_peer, peer_cell
from benchmarks.waypoints import plan_row, run_in_child

#: The points of each curve (the full run).
CURVES = {
    "waypoints": (2, 4, 8, 16, 50, 200),
    "patrol": (10,),
    "polygons": (50, 200, 500),
    "boxes": (10, 50, 150, 300),
    "n": (4, 10, 20, 50, 100),
    "hidden": (20,),
}
#: A few seconds' worth of points (tests, a first look).
QUICK = {"waypoints": (2, 4), "patrol": (2,), "polygons": (10, 20), "boxes": (5, 10), "n": (4,), "hidden": (4,)}
#: What each curve's size is, and its spec.
AXIS = {
    "waypoints": ("waypoints N", "F w1 & … & F wN & G !hazard, 200 polygons, dt 0.5"),
    "patrol": ("stations N", "G F w1 & … & G F wN & G !hazard, 200 polygons, dt 0.5"),
    "polygons": ("polygons N", "G F a & G F goal, random_polygons(N, seed=0, dt=0.5)"),
    "boxes": ("3D boxes N", "F goal, boxes_3d(N, seed=0, dt=0.5)"),
    "n": ("state dimension n", "F goal, random system (seed 0), 4-passage maze, dt 0.5"),
    "hidden": ("state dimension n", "F goal, random system (seed 0), 2-passage maze, dt 0.2, at rest"),
}
#: Of the 200-polygon world of the waypoint missions.
POLYGONS = 200


def problem(curve: str, x: int):
    """The world and the spec of the point ``x`` of ``curve``."""
    from benchmarks import waypoints
    from benchmarks.records import Instance
    from benchmarks.scenarios import boxes_3d, random_polygons
    from ltlplan.world import World

    if curve in ("waypoints", "patrol"):
        return waypoints.world(x, POLYGONS), waypoints.mission("reach" if curve == "waypoints" else "patrol", x)
    if curve == "polygons":
        return World.from_dict(random_polygons(x, seed=0, dt=0.5)), "G F a & G F goal"
    if curve == "boxes":
        return World.from_dict(boxes_3d(x, seed=0, dt=0.5)), "F goal"
    if curve == "n":
        return World.from_dict(Instance(4, "random", n=x, system_seed=0, dt=0.5).world_dict()), "F goal"
    if curve == "hidden":
        return World.from_dict(Instance(2, "random", n=x, system_seed=0, dt=0.2).world_dict()), "F goal"
    raise ValueError(f"unknown curve {curve!r}; known: {', '.join(CURVES)}")


def measure(curve: str, x: int, timeout: float) -> dict:
    """One point, in this process."""
    w, spec = problem(curve, x)
    return {"curve": curve, "x": x, "load": round(os.getloadavg()[0], 2), **plan_row(w, spec, timeout)}


def run_point(curve: str, x: int, timeout: float) -> dict:
    """:func:`measure` in a child process."""
    return run_in_child("benchmarks.scale", ["--child", curve, str(x), "--timeout", str(timeout)],
                        {"curve": curve, "x": x})


def run_peer(peer: str, curve: str, x: int, timeout: float) -> dict:
    """:func:`~benchmarks.scale_peers.measure_peer` in a child process."""
    return run_in_child("benchmarks.scale", ["--child-peer", peer, curve, str(x), "--timeout", str(timeout)],
                        {"curve": curve, "x": x, "peer": peer})


def run(curves: dict[str, tuple[int, ...]], timeout: float, log=lambda _msg: None, *, peers: bool = False) -> dict:
    """Every point of ``curves``, with the machine's load and the commit: ``{"meta", "rows", "peers"}``.

    ``peers``: the peers plan the points of the reach curves too, each right after ltlplan's point.
    """
    rows, peer_rows = [], []
    meta = {"started": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "timeout": timeout,
            "load_start": list(os.getloadavg()), "cpus": os.cpu_count(), "git": _git_commit()}
    for curve, xs in curves.items():
        for x in xs:
            row = run_point(curve, x, timeout)
            rows.append(row)
            log(f"scale {curve} {x}: {row['status']} K={row.get('K')} in {row.get('wall_s')} s")
            for peer in PEERS if peers and curve in PEER_CURVES else ():
                got = run_peer(peer, curve, x, timeout)
                peer_rows.append(got)
                log(f"scale {curve} {x} {peer}: {got['status']} K={got.get('K')} in {got.get('wall_s')} s")
    meta["load_end"] = list(os.getloadavg())
    return {"meta": meta, "rows": rows, "peers": peer_rows}


def _git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout.strip() or None


@dataclass(frozen=True)
class Target:
    """One of the issue's targets: the row (curve, x) and the bound on one of its fields."""

    label: str
    curve: str
    x: int
    field: str
    #: The bound on the field; None: the row's own time limit, +10 % (the child's start and the last stage's check).
    limit: float | None
    #: The statuses that count as met (a plan, unless the target says "or unknown").
    statuses: tuple[str, ...] = ("sat",)
    #: The largest peak resident memory, MB (None: not bounded).
    memory_mb: float | None = None

    def judge(self, rows: list[dict]) -> str:
        """"met", "not met" (a field left empty, as the first plan's time of a run without one, is not met),
        or "not measured" when the run has no such row."""
        row = next((r for r in rows if r.get("curve") == self.curve and r.get("x") == self.x), None)
        if row is None or "wall_s" not in row:
            return "not measured"
        if row.get(self.field) is None:
            return "not met"
        limit = self.limit if self.limit is not None else 1.1 * row["timeout"]
        ok = row["status"] in self.statuses and row[self.field] <= limit
        if self.memory_mb is not None:
            ok = ok and row.get("peak_rss_mb", float("inf")) < self.memory_mb
        return "met" if ok else "not met"


#: The issue's targets for the rows of this section.
TARGETS = (
    Target("n = 100, 4 passages: first plan ≤ 3 s", "n", 100, "first_plan_s", 3.0),
    Target("n = 100, 4 passages: total ≤ 10 s", "n", 100, "wall_s", 10.0),
    Target("20-state hidden modes, 2 passages, dt 0.2, at rest: ≤ 10 s", "hidden", 20, "wall_s", 10.0),
    Target("150 3D boxes: ≤ 3 s", "boxes", 150, "wall_s", 3.0),
    Target("500 polygons, G F a & G F goal: ≤ 5 s", "polygons", 500, "wall_s", 5.0),
    Target("F w1 & … & F w16 & G !hazard: ≤ 5 s", "waypoints", 16, "wall_s", 5.0),
    Target("50 waypoints: ≤ 30 s", "waypoints", 50, "wall_s", 30.0),
    Target("200 waypoints: sat or unknown within the limit, < 2 GiB", "waypoints", 200, "wall_s", None,
           statuses=("sat", "unknown"), memory_mb=2048.0),
    Target("G F patrol of 10 stations: ≤ 10 s", "patrol", 10, "wall_s", 10.0),
)


def _cell(v, fmt="{}") -> str:
    return "" if v is None else fmt.format(v)


def render_curve(curve: str, rows: list[dict], peers: list[dict] = ()) -> str:
    """The markdown table of one curve and its log-log slope; a column per peer run on it (``peers``' rows)."""
    axis, what = AXIS[curve]
    names = [p for p in PEERS if any(r.get("peer") == p for r in peers)]
    lines = [f"**{what}** (against {axis})", "",
             f"| {axis} | status | K | first plan [s] | total [s] | LP [s] (calls) | s per LP | verify [s] (share) "
             "| peak RSS [MB] | load |" + "".join(f" {p} [s] |" for p in names),
             "|---|---|---|---|---|---|---|---|---|---|" + "---|" * len(names)]
    for r in rows:
        extra = "".join(f" {peer_cell(peers, p, r['x'])} |" for p in names)
        if "wall_s" not in r:
            lines.append(f"| {r['x']} | {r['status']} | | | | | | | | |{extra}")
            continue
        status = r["status"] + (f" ({r['stopped_in']})" if r.get("stopped_in") else "")
        per_lp = r["lp_s"] / r["lp_calls"] if r.get("lp_calls") else None
        share = r["verify_s"] / r["wall_s"] if r["wall_s"] else None
        lines.append(f"| {r['x']} | {status} | {_cell(r['K'])} | {_cell(r['first_plan_s'])} | {r['wall_s']} "
                     f"| {r['lp_s']} ({r['lp_calls']}) | {_cell(per_lp, '{:.3f}')} "
                     f"| {r['verify_s']} ({_cell(share, '{:.0%}')}) | {r['peak_rss_mb']} | {r.get('load', '')} |"
                     + extra)
    slope = loglog_slope([(r["x"], r["wall_s"]) for r in rows if r.get("status") == "sat" and "wall_s" in r])
    if slope is not None:
        lines += ["", f"Slope of log(total time) against log({axis.split()[-1]}), sat points: {slope:.2f}."]
    return "\n".join(lines)


def render_targets(rows: list[dict]) -> str:
    """The targets table: each target, the measured value, met / not met."""
    lines = ["| target | measured | |", "|---|---|---|"]
    for t in TARGETS:
        row = next((r for r in rows if r.get("curve") == t.curve and r.get("x") == t.x), {})
        got = row.get(t.field)
        measured = "" if not row else (f"{got} s, {row['status']}" if got is not None else f"none, {row['status']}")
        if t.memory_mb is not None and row.get("peak_rss_mb") is not None:
            measured += f", {row['peak_rss_mb']} MB"
        lines.append(f"| {t.label} | {measured} | {t.judge(rows)} |")
    share = [r for r in rows if r.get("wall_s") and r.get("verify_s") is not None]
    over = [f"{r['curve']} {r['x']}" for r in share if r["verify_s"] > 0.2 * r["wall_s"]]
    lines.append(f"| verification ≤ 20 % of the plan time on every row | {len(share) - len(over)} of {len(share)} rows"
                 + (f" (not: {', '.join(over)})" if over else "") + f" | {'not met' if over else 'met'} |")
    return "\n".join(lines)


def render(result: dict) -> str:
    """The section's markdown: the run's machine and load, the targets, one table per curve."""
    meta, rows = result["meta"], result["rows"]
    load = ", ".join(f"{v:.2f}" for v in meta["load_start"]) + " at the start, " + \
        ", ".join(f"{v:.2f}" for v in meta["load_end"]) + " at the end"
    head = (f"Run {meta['started']} on {meta['cpus']} CPUs (commit {meta.get('git') or 'unknown'}), time limit "
            f"{meta['timeout']:g} s a point, load average (1, 5, 15 min) {load}; each point one `ltlplan.plan` "
            "in a child process, one run.")
    peers = result.get("peers", [])
    if peers:
        head += (" Peers on the reach curves in the same run, each point right after ltlplan's: the one-shot MILP "
                 "(time including the abstraction) and OMPL's KPIECE1 (seed 1), same time limit.")
    return _tables(head, rows, peers)


def _tables(head: str, rows: list[dict], peers: list[dict] = ()) -> str:
    """``head``, the targets and one table per curve measured (with its peers' columns)."""
    parts = [head, "", render_targets(rows)]
    for curve in CURVES:
        mine = [r for r in rows if r.get("curve") == curve]
        if mine:
            parts += ["", render_curve(curve, mine, [r for r in peers if r.get("curve") == curve])]
    return "\n".join(parts)


def render_suite(results: dict) -> str | None:
    """The block from a suite result (``python -m benchmarks --sections scale``), or None when it has no point."""
    rows = [r for r in results.get("records", []) if r.get("section") == "scale"]
    if not rows:
        return None
    load = results.get("meta", {}).get("load_average", {})
    start, end = load.get("start"), load.get("end")
    text = (f"Load average (1, 5, 15 min) {'?' if not start else ', '.join(f'{v:.2f}' for v in start)} at the "
            f"start of the run, {'?' if not end else ', '.join(f'{v:.2f}' for v in end)} at the end; each point one "
            "`ltlplan.plan` in a child process, one run.")
    return _tables(text, rows)


def write_figure(rows: list[dict], path, peers: list[dict] = ()) -> str | None:
    """Draw every curve log-log (total time, and the time of one LP beside it), one panel each; the path, or None.

    A point that ended without a plan is drawn hollow at its time (a lower bound of the time to a plan); the
    peers' solved points (``peers``' rows) are drawn beside ltlplan's.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curves = [c for c in CURVES if any(r.get("curve") == c and r.get("wall_s") for r in rows)]
    if not curves:
        return None
    cols = min(3, len(curves))
    rows_n = -(-len(curves) // cols)
    fig, axes = plt.subplots(rows_n, cols, figsize=(3.6 * cols, 3.2 * rows_n), dpi=100, squeeze=False)
    for ax in axes.flat[len(curves):]:
        ax.set_visible(False)
    for ax, curve in zip(axes.flat, curves):
        mine = sorted((r for r in rows if r.get("curve") == curve and r.get("wall_s")), key=lambda r: r["x"])
        xs = [r["x"] for r in mine]
        sat = [r.get("status") == "sat" for r in mine]
        slope = loglog_slope([(r["x"], r["wall_s"]) for r, ok in zip(mine, sat) if ok])
        label = "total" + ("" if slope is None else f" (slope {slope:.2f})")
        line = ax.plot(xs, [r["wall_s"] for r in mine], marker="o", label=label)[0]
        ax.plot([x for x, ok in zip(xs, sat) if not ok], [r["wall_s"] for r, ok in zip(mine, sat) if not ok],
                marker="o", markersize=10, markerfacecolor="white", markeredgecolor=line.get_color(), linestyle="none")
        one = [(r["x"], r["lp_s"] / r["lp_calls"]) for r in mine if r.get("lp_calls") and r.get("lp_s")]
        if one:
            ax.plot(*zip(*one), marker=".", linestyle="--", label="one LP")
        for peer in PEERS:
            solved = sorted((r["x"], r["wall_s"]) for r in peers
                            if r.get("curve") == curve and r.get("peer") == peer and r.get("status") == "sat")
            if solved:
                ax.plot(*zip(*solved), marker="s", linestyle=":", label=peer)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(AXIS[curve][0])
        ax.set_title(curve, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for row in axes:
        row[0].set_ylabel("seconds")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return str(path)


def main(argv: list[str] | None = None) -> int:
    """Run (or load) the curves, write the JSON and the document, print the tables."""
    p = argparse.ArgumentParser(prog="python -m benchmarks.scale", description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="a few small points of each curve")
    p.add_argument("--curves", nargs="+", choices=tuple(CURVES), metavar="CURVE", help="only these curves")
    p.add_argument("--timeout", type=float, default=60.0, help="time limit of one point (default 60)")
    p.add_argument("--out", metavar="JSON", help="write the result here")
    p.add_argument("--from", dest="source", metavar="JSON", help="render this earlier result instead of running")
    p.add_argument("--doc", metavar="MD", help="write the tables between the scale markers of this document")
    p.add_argument("--figure", metavar="PNG", help="draw the curves (log-log, one panel a curve) here")
    p.add_argument("--peers", action="store_true", help=f"the peers ({', '.join(PEERS)}) on the curves "
                   f"{', '.join(PEER_CURVES)} too")
    p.add_argument("--child", nargs=2, metavar=("CURVE", "X"), help=argparse.SUPPRESS)
    p.add_argument("--child-peer", nargs=3, metavar=("PEER", "CURVE", "X"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        print(json.dumps(measure(args.child[0], int(args.child[1]), args.timeout)))
        return 0
    if args.child_peer:
        peer, curve, x = args.child_peer
        print(json.dumps(measure_peer(peer, curve, int(x), args.timeout, problem)))
        return 0
    if args.source:
        with open(args.source, encoding="utf-8") as fh:
            result = json.load(fh)
    else:
        preset = QUICK if args.quick else CURVES
        curves = {c: xs for c, xs in preset.items() if not args.curves or c in args.curves}
        result = run(curves, args.timeout, log=lambda msg: print(msg, file=sys.stderr, flush=True), peers=args.peers)
        if args.out:
            with open(args.out, "w", encoding="utf-8") as fh:
                json.dump(result, fh, indent=1)
    text = render(result)
    if args.figure:
        write_figure(result["rows"], args.figure, result.get("peers", []))
    if args.doc:
        from benchmarks.tables import place_blocks  # not benchmarks.report, which imports this module

        with open(args.doc, encoding="utf-8") as fh:
            doc = fh.read()
        with open(args.doc, "w", encoding="utf-8") as fh:
            fh.write(place_blocks(doc, {"scale": text}, {"scale": "Scale"}))
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
