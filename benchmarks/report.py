"""Markdown tables and pictures of a benchmark result (:func:`benchmarks.suite.run_suite`).

``render_sections(results)`` returns the generated blocks by name;
``update_document(text, blocks)`` replaces, in a markdown file, the text
between ``<!-- BEGIN ltlplan-bench NAME -->`` and ``<!-- END ltlplan-bench NAME -->``
with each block (appending a section for a block whose markers are missing),
so hand-written prose and other authors' sections stay untouched;
``write_figures(results, directory)`` draws Fig. 4 and the encoding sizes.

Statistics: a cell "m (a–b)" is the median m over the runs and their range
[a, b]; a time limit hit is written "> limit"; a median over runs that did not
all succeed counts the failures at the time limit (so it never flatters).
"""

from __future__ import annotations

import re
import statistics
from collections import defaultdict

from benchmarks import sampling
from benchmarks.tables import fmt_s, place_blocks, table

#: The seed's Table I (seconds): abstraction, DIS-PLAN, CON-PLAN, RRT, LTL OPT (MATLAB + SAT4J + CPLEX, i7 3.4 GHz, 8 GB).
SEED_TABLE1 = {
    1: (1.9975, 0.1360, 0.2542, 10.4381, "> 7200"),
    2: (7.1461, 1.1290, 0.9294, 122.3017, "time out"),
    3: (19.3267, 3.6495, 1.0053, 423.6957, "time out"),
    4: (43.0985, 4.0913, 1.9204, 1002.4193, "time out"),
}
#: The seed's Fig. 4 at n = 50 (seconds, DIS-PLAN + CON-PLAN) by passages, as its text states them.
SEED_FIG4_N50 = {1: 1.64, 4: 152.0}
SEED_MACHINE = "MATLAB + SAT4J + CPLEX on an Intel Core i7 3.4 GHz, 8 GB"

#: Targets of the issue (seconds, ratios).
TARGET_MAZE4_S = 0.5
TARGET_N50_S = 5.0
TARGET_MILP_SPEEDUP = 20.0
TARGET_OVERHEAD = 10.0

BLOCKS = ("setup", "targets", "table1", "peers", "fig4", "strategies", "limit", "ltl", "encoding", "sampling", "teams",
          "scale")
TITLES = {
    "setup": "Machine, versions, command", "targets": "Targets", "table1": "Table I: the seed's mazes",
    "peers": "Peers on the same instances", "fig4": "Fig. 4: time against the state dimension",
    "strategies": "Counterexample strategies", "limit": "The limit: one LP of the final cell sequence",
    "ltl": "LTL workload", "encoding": "Scaling of the encoding", "sampling": "Sampling rate", "teams": "Teams",
    "scale": "Scale",
}


# -- small helpers --------------------------------------------------------------------------


def _median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def fmt_spread(values, digits: int = 3) -> str:
    """``median (min–max)`` of the values (just the value when there is one)."""
    values = [v for v in values if v is not None]
    if not values:
        return "–"
    if len(values) == 1 or min(values) == max(values):
        return fmt_s(values[0] if len(values) == 1 else statistics.median(values), digits)
    return f"{fmt_s(statistics.median(values), digits)} ({fmt_s(min(values), digits)}–{fmt_s(max(values), digits)})"


def _int(x) -> str:
    return "–" if x is None else f"{x:g}" if isinstance(x, float) else str(x)


def _ratio(x) -> str:
    if x is None:
        return "–"
    return f"{x:.0f}x" if x >= 100 else f"{x:.1f}x"


def _section(results: dict, name: str) -> list[dict]:
    return [r for r in results["records"] if r.get("section") == name]


def _by(recs, *keys):
    out = defaultdict(list)
    for r in recs:
        out[tuple(r.get(k) for k in keys)].append(r)
    return out


def _ok(recs):
    return [r for r in recs if r["status"] == "sat"]


def _status_cell(recs) -> str:
    """``sat`` when every run is, else the counts of each status (timeouts and errors named)."""
    counts = defaultdict(int)
    for r in recs:
        counts["timeout" if r.get("timed_out") else r["status"]] += 1
    if set(counts) == {"sat"}:
        return "sat" if len(recs) == 1 else f"sat {len(recs)}/{len(recs)}"
    return ", ".join(f"{k} {v}/{len(recs)}" for k, v in sorted(counts.items()))


def _time_all(recs, key: str = "time_total_s"):
    """The times of all runs, a failed run counted at its time limit (an error at its own time)."""
    out = []
    for r in recs:
        if r["status"] == "sat":
            out.append(r[key])
        elif r["status"] == "error":
            out.append(r.get("wall_s"))
        else:
            out.append(r.get("timeout_s") if r.get("timed_out") else r.get(key))
    return out


def _total_cell(recs) -> str:
    """The total time of our runs: the spread over successful runs, or '> limit' / 'error'."""
    ok = _ok(recs)
    if len(ok) == len(recs):
        return fmt_spread([r["time_total_s"] for r in ok])
    if not ok:
        if all(r.get("timed_out") for r in recs):
            return f"> {fmt_s(recs[0]['timeout_s'])} (timeout)"
        return "error" if all(r["status"] == "error" for r in recs) else _status_cell(recs)
    return f"{fmt_spread([r['time_total_s'] for r in ok])}; {len(recs) - len(ok)} failed"


#: The sections whose records each generated block draws on.
BLOCK_SECTIONS = {
    "setup": ("table1", "fig4", "strategies", "ltl", "encoding", "peers", "sampling"), "targets": ("table1", "fig4", "peers"),
    "table1": ("table1",), "peers": ("peers", "table1", "fig4"), "fig4": ("fig4",), "strategies": ("strategies",),
    "limit": ("table1", "fig4"), "ltl": ("ltl",), "encoding": ("encoding",), "sampling": ("sampling",),
    "teams": ("teams",), "scale": ("scale",),
}


#: The suite's command line (before issue 11 it was the ``ltlplan bench`` subcommand, with the same options).
COMMAND = "python -m benchmarks"

#: Old spellings in recorded commands and their present ones: the options and the code are the same.
_RENAMED = ((re.compile(r"\bltlplan bench\b"), COMMAND), (re.compile(r"\bltlplan\.bench\b"), "benchmarks"))


def current_command(recorded: str | None) -> str:
    """A recorded command as it is typed today (``ltlplan bench`` is now ``python -m benchmarks``).

    Results keep the command that made them; the generated text shows the one a
    reader can rerun, so a result measured before the benchmarks left the
    library is rendered with the new spelling of the same options.
    """
    text = recorded or COMMAND
    for pattern, now in _RENAMED:
        text = pattern.sub(now, text)
    return text


def generated_by(results: dict, sections=None) -> str:
    """The provenance line of a block: the command(s), start time(s) and commit(s) that measured its sections."""
    meta = results.get("meta", {})
    default = {"command": meta.get("command"), "started": meta.get("started", "?"), "git": meta.get("git")}
    prov = meta.get("provenance")
    if not prov:  # a result without per-section provenance: one run made everything
        stamps = {name: default for name in sections or ("all",)}
    else:
        stamps = {name: prov[name] for name in sections or tuple(prov) if name in prov} or {"none": default}
    groups: dict[tuple, list[str]] = defaultdict(list)
    for name, stamp in stamps.items():
        groups[(stamp.get("command"), stamp.get("started"), stamp.get("git"))].append(name)
    parts = []
    for (cmd, started, git), names in groups.items():
        which = "" if len(groups) == 1 else f" ({', '.join(names)})"
        parts.append(f"`{current_command(cmd)}`{which}, run {started or '?'} at commit {git or '?'}")
    return "_Generated from the results of " + "; ".join(parts) + "._"


# -- blocks ------------------------------------------------------------------------------------


def render_setup(results: dict) -> str:
    """The machine, versions, command and durations."""
    meta = results.get("meta", {})
    m = meta.get("machine", {})
    v = m.get("versions", {})
    lines = [
        f"* machine: {m.get('cpu', '?')}, {m.get('cores', '?')} cores ({m.get('usable_cores', '?')} usable), "
        f"{m.get('memory', '?')} RAM; {m.get('platform', '?')}",
        "* versions: Python " + str(m.get("python", "?")) + ", " + ", ".join(f"{k} {v[k] or 'not installed'}" for k in v)
        + f", ltlplan {m.get('ltlplan', '?')}",
        f"* command: `{current_command(meta.get('command'))}`; git {meta.get('git') or '?'}; started {meta.get('started', '?')}; "
        f"took {fmt_s(meta.get('duration_s'))} s ("
        + ", ".join(f"{k} {fmt_s(s)} s" for k, s in meta.get("section_durations_s", {}).items()) + ")",
    ]
    if meta.get("complete") is False:
        lines.append("* **this result is incomplete: the run stopped after the sections listed above**")
    load = meta.get("load_average") or {}
    if load.get("start") or load.get("end"):
        lines.append(f"* load average (1, 5, 15 min) at the start {load.get('start')}, at the end {load.get('end')} "
                     f"(the machine's {m.get('cores', '?')} cores are shared: a load above the core count inflates every time)")
    ompl = meta.get("ompl", {})
    if not ompl.get("available", False):
        lines.append(f"* **OMPL: not available — {ompl.get('note', 'not importable')}; the OMPL rows are skipped.**")
    elif ompl.get("missing"):
        lines.append(f"* OMPL {ompl.get('version')}: planners {', '.join(ompl['planners'])}; "
                     f"**{', '.join(ompl['missing'])} skipped: {ompl.get('note')}**")
    else:
        lines.append(f"* OMPL {ompl.get('version')}: planners {', '.join(ompl['planners'])}")
    prov = meta.get("provenance") or {}
    if len({(v.get("command"), v.get("started")) for v in prov.values()}) > 1:
        lines.append("* the sections come from different runs: " + "; ".join(
            f"{k}: `{current_command(v.get('command'))}`, {v.get('started')}, git {v.get('git')}" for k, v in prov.items()))
    return "\n".join(lines)


def render_table1(results: dict) -> str:
    """Table I per model: per-phase medians, iterations, clauses, plan length; the seed's numbers beside."""
    recs = _section(results, "table1")
    if not recs:
        return "_Not run._"
    out = []
    for (model,), mrecs in sorted(_by(recs, "model").items()):
        rows = []
        for (k,), runs in sorted(_by(mrecs, "passages").items()):
            ok = _ok(runs)
            seed = SEED_TABLE1.get(k)
            med = (lambda key: fmt_s(_median([r[key] for r in ok]), 4)) if ok else (lambda key: "–")
            rows.append([
                str(k), _int(_median([r["cells_in_abstraction"] for r in runs])), _status_cell(runs),
                med("time_abstraction_s"), med("time_sat_s"), med("time_lp_s"), med("time_verify_s"), _total_cell(runs),
                _int(_median([r["iterations"] for r in ok])), _int(_median([r["lp_calls"] for r in ok])),
                _int(_median([r["clauses_learned"] for r in ok])), _int(_median([r["horizon"] for r in ok])),
                *(("%.4f" % seed[0], "%.4f" % seed[1], "%.4f" % seed[2], "%.4f" % sum(seed[:3])) if seed else ("", "", "", "")),
            ])
        runs_per_maze = max(len(v) for v in _by(mrecs, "passages").values())
        out.append(f"**{model.replace('_', ' ')}** (up to {runs_per_maze} runs per maze)\n")
        out.append(table(
            ["passages", "cells", "status", "abstraction [s]", "DIS-PLAN (SAT) [s]", "CON-PLAN (LP) [s]", "verification [s]",
             "total [s] median (min–max)", "iterations", "LPs", "clauses learned", "plan length K",
             "seed: abstraction", "seed: DIS-PLAN", "seed: CON-PLAN", "seed: sum"], rows))
        out.append("")
    out.append("Phase columns are medians over the runs; *total* is the planner's end-to-end time (parsing, "
               "abstraction, automaton check, SAT, LP, verification). The seed's columns are its Table I "
               f"({SEED_MACHINE}).")
    return "\n".join(out)


def _ours_for_peers(results: dict) -> dict[str, list[dict]]:
    """Our runs by instance name (Table I's runs and Fig. 4's)."""
    out = defaultdict(list)
    for r in _section(results, "table1") + _section(results, "fig4"):
        out[r["instance"]].append(r)
    return out


def peer_summary(results: dict) -> list[dict]:
    """Per peer instance: our median time and bound, each peer's success, median time and steps, the best OMPL planner.

    The best OMPL planner is the one with the lowest median time over all its
    seeds, a failed seed counted at the time limit.
    """
    ours = _ours_for_peers(results)
    rows = []
    for (inst,), recs in _by(_section(results, "peers"), "instance").items():
        names = recs[0].get("instances") or [inst]
        mine = [r for n in names for r in ours.get(n, [])]
        ok = _ok(mine)
        row = {"instance": inst, "instances": names, "passages": recs[0]["passages"], "model": recs[0]["model"], "n": recs[0]["n"],
               "ours_s": _median(_time_all(mine)) if mine else None, "ours_all_sat": bool(mine) and len(ok) == len(mine),
               "ours_K": _median([r["horizon"] for r in ok]), "peers": {}}
        for (peer,), runs in sorted(_by(recs, "peer").items()):
            solved = [r for r in runs if r["solved"]]
            limit = runs[0]["time_limit_s"]
            row["peers"][peer] = {
                "runs": len(runs), "solved": len(solved), "limit": limit,
                "median_s": _median([r["time_s"] if r["solved"] else limit for r in runs]),
                "median_solved_s": _median([r["time_s"] for r in solved]),
                "median_steps": _median([r["steps"] for r in solved]),
                "status": ", ".join(sorted({r["status"] for r in runs})),
            }
        ompl = {p: v for p, v in row["peers"].items() if p.startswith("ompl-")}
        if ompl:
            best = min(ompl, key=lambda p: (ompl[p]["median_s"], -ompl[p]["solved"]))
            row["best_ompl"] = best
        rows.append(row)
    rows.sort(key=lambda r: (r["model"] == "random", r["model"], r["n"], r["passages"]))
    return rows


def render_peers(results: dict) -> str:
    """Ours against the MILP and every OMPL planner, instance by instance."""
    rows = peer_summary(results)
    if not rows:
        return "_Not run._"
    meta = results.get("meta", {}).get("ompl", {})
    planners = sorted({p for r in rows for p in r["peers"] if p.startswith("ompl-")})
    head = ["instance", "ours [s]", "ours K", "MILP [s]", "ours vs MILP"]
    head += [f"{p[5:]}: solved, median [s], steps" for p in planners]
    head += ["best OMPL", "ours vs best OMPL", "OMPL steps / ours"]
    body = []
    for r in rows:
        milp = r["peers"].get("milp")
        cells = [" = ".join(r["instances"]), fmt_s(r["ours_s"]) + ("" if r["ours_all_sat"] else " (not all sat)"), _int(r["ours_K"])]
        if milp:
            milp_t = fmt_s(milp["median_solved_s"]) if milp["solved"] else f"> {fmt_s(milp['limit'])} ({milp['status']})"
            speed = _speedup(milp["median_s"], r["ours_s"], milp["solved"] == milp["runs"] and r["ours_all_sat"])
            cells += [milp_t, speed]
        else:
            cells += ["–", "–"]
        for p in planners:
            v = r["peers"].get(p)
            if v is None:
                cells.append("–")
                continue
            t = fmt_s(v["median_s"]) if v["solved"] == v["runs"] else f"{fmt_s(v['median_s'])}*"
            cells.append(f"{v['solved']}/{v['runs']}, {t}, {_int(v['median_steps'])}")
        best = r.get("best_ompl")
        if best:
            b = r["peers"][best]
            cells += [best[5:], _speedup(b["median_s"], r["ours_s"], r["ours_all_sat"]),
                      _ratio(b["median_steps"] / r["ours_K"]) if b["median_steps"] and r["ours_K"] else "–"]
        else:
            cells += ["–", "–", "–"]
        body.append(cells)
    notes = ["", "Peers run on the same maze, linear model, input bound and collision model (every sample in the free space, "
             "every segment between samples clear of the obstacles), and every trajectory a peer returns is re-verified "
             "on the exact world. The unicycle's flat model, start and input bound are exactly the double integrator's, "
             "so one peer run stands for both (`unicycle = double_integrator`). *ours* is the median end-to-end time "
             "of Table I / Fig. 4 on that instance (system seed 0 for random systems). OMPL: median over its seeds, a "
             "failed seed counted at the time limit (`*`: not all seeds solved); steps are the median over solved seeds. "
             "*ours vs X* is X's median time / ours."]
    if not meta.get("available", True):
        notes.append(f"\n**OMPL rows skipped: {meta.get('note')}.**")
    elif meta.get("missing"):
        notes.append(f"\nOMPL planners not run: {', '.join(meta['missing'])} ({meta.get('note')}).")
    return table(head, body) + "\n" + "\n".join(notes)


def _speedup(theirs, ours, valid: bool) -> str:
    if theirs is None or ours is None or ours <= 0:
        return "–"
    s = theirs / ours
    text = f"{s:.0f}x" if s >= 10 else f"{s:.1f}x"
    return text if valid else f"{text} (censored)"


def fig4_summary(results: dict) -> dict[tuple[int, int], list[dict]]:
    """Fig. 4's runs by (passages, n)."""
    return dict(_by(_section(results, "fig4"), "passages", "n"))


def render_fig4(results: dict) -> str:
    """Median total time (and DIS+CON) by n and maze, with the seed's n = 50 numbers."""
    groups = fig4_summary(results)
    if not groups:
        return "_Not run._"
    mazes = sorted({k for k, _ in groups})
    ns = sorted({n for _, n in groups})
    body, body2 = [], []
    for n in ns:
        body.append([str(n)] + [_fig4_cell(groups.get((k, n), []), "time_total_s") for k in mazes])
        body2.append([str(n)] + [_fig4_cell(groups.get((k, n), []), None) for k in mazes])
    seed_row = ["seed, n = 50"] + [fmt_s(SEED_FIG4_N50[k]) if k in SEED_FIG4_N50 else "" for k in mazes]
    systems = max(len(v) for v in groups.values())
    out = [f"End-to-end time [s], median (min–max) over {systems} random systems per cell:", "",
           table(["n"] + [f"{k} passage{'s' if k > 1 else ''}" for k in mazes], body), "",
           "DIS-PLAN + CON-PLAN time [s] (the seed's measure: SAT and LP, no abstraction), same runs:", "",
           table(["n"] + [f"{k} passage{'s' if k > 1 else ''}" for k in mazes], body2 + [seed_row]), "",
           "![Fig. 4](figures/fig4.png)"]
    return "\n".join(out)


def _fig4_cell(recs, key) -> str:
    if not recs:
        return ""
    ok = _ok(recs)
    vals = [r[key] if key else r["time_sat_s"] + r["time_lp_s"] for r in ok]
    text = fmt_spread(vals) if ok else ""
    if len(ok) < len(recs):
        text = (text + "; " if text else "") + _status_cell(recs)
    return text


def render_strategies(results: dict) -> str:
    """trivial vs prefix vs core vs dilate: status, iterations, LPs, clauses, time, per instance."""
    recs = _section(results, "strategies")
    if not recs:
        return "_Not run._"
    order = {"trivial": 0, "prefix": 1, "core": 2, "dilate": 3}
    body = []
    for (inst, method), runs in sorted(_by(recs, "instance", "explain").items(), key=lambda kv: (kv[0][0], order.get(kv[0][1], 9))):
        r = runs[0]
        if r["status"] == "sat":
            t = fmt_s(r["time_total_s"])
        elif r.get("timed_out"):
            t = f"timeout (> {fmt_s(r['timeout_s'])})"
        elif r["status"] == "error":
            t = "error"
        else:
            t = fmt_s(r["time_total_s"])
        body.append([inst, method, "timeout" if r.get("timed_out") else r["status"], _int(r["horizon"]),
                     _int(r["iterations"]), _int(r["lp_calls"]), _int(r["clauses_learned"]), t])
    wins = _strategy_wins(recs)
    text = table(["instance", "method", "status", "K reached", "iterations", "LPs", "clauses learned", "time [s]"], body)
    text += "\n\nFastest method per instance (sat runs only): " + (", ".join(f"{i}: {m}" for i, m in wins.items()) or "none")
    errors = [f"{r['instance']} {r['explain']}: {r['error']}" for r in recs if r["status"] == "error"]
    if errors:
        text += "\n\nErrors: " + "; ".join(errors)
    return text


def _strategy_wins(recs) -> dict[str, str]:
    out = {}
    for (inst,), runs in sorted(_by(recs, "instance").items()):
        ok = _ok(runs)
        if ok:
            out[inst] = min(ok, key=lambda r: r["time_total_s"])["explain"]
    return out


def limit_rows(results: dict) -> list[list]:
    """Per instance (Table I) or per (maze, n) (Fig. 4): median total, final LP and overhead ratio over sat runs."""
    rows = []
    for section, keys in (("table1", ("instance",)), ("fig4", ("passages", "n"))):
        for key, runs in sorted(_by(_section(results, section), *keys).items()):
            ok = [r for r in _ok(runs) if r.get("final_lp_s")]
            name = key[0] if section == "table1" else f"maze{key[0]}-n{key[1]} (random)"
            rows.append([section, name, len(ok), len(runs), _median([r["time_total_s"] for r in ok]),
                         _median([r["final_lp_s"] for r in ok]), _median([r["final_lp_solve_s"] for r in ok]),
                         _median([r["overhead_ratio"] for r in ok]), _median([r["lp_calls"] for r in ok])])
    return rows


def render_limit(results: dict) -> str:
    """The overhead ratio of every instance."""
    rows = limit_rows(results)
    if not rows:
        return "_Not run._"
    body = [[name, f"{ok}/{n}", fmt_s(total), fmt_s(lp, 4), fmt_s(solve, 4), _ratio(ratio), _int(lps)]
            for _, name, ok, n, total, lp, solve, ratio, lps in rows]
    ratios = [r[7] for r in rows if r[7] is not None]
    text = table(["instance", "sat runs", "total [s]", "final LP [s]", "of which solver [s]", "overhead ratio", "LPs solved"], body)
    if ratios:
        below = sum(1 for x in ratios if x < TARGET_OVERHEAD)
        text += (f"\n\nOverhead ratio = total / final LP (medians over sat runs): median {_ratio(statistics.median(ratios))}, "
                 f"max {_ratio(max(ratios))}; {below}/{len(ratios)} instances below {TARGET_OVERHEAD:g}x. "
                 "*final LP* is the wall time of one `check` of the plan's cell sequence (assembly and solve) on a freshly "
                 "built problem, the least of several solves; *of which solver* is the back end's own time.")
    return text


def render_ltl(results: dict) -> str:
    """Every spec on its world: status, bound, time."""
    recs = _section(results, "ltl")
    if not recs:
        return "_Not run (or no specs found)._"
    body = []
    for r in sorted(recs, key=lambda r: r["spec"]):
        status = "timeout" if r.get("timed_out") else r["status"]
        match = "" if not r.get("expect") or r["status"] == "error" else ("yes" if r["expect"] == r["status"] else "**no**")
        t = f"> {fmt_s(r['timeout_s'])}" if r.get("timed_out") else fmt_s(r["time_total_s"])
        body.append([f"`{r['spec']}`", r.get("world") or "–", r.get("expect") or "–", status, match, _int(r["horizon"]),
                     _int(r["loop"]) if r["status"] == "sat" else "", t, _int(r["iterations"]), _int(r["lp_calls"]),
                     (r["error"] or "")[:120]])
    counts = defaultdict(int)
    for r in recs:
        counts["timeout" if r.get("timed_out") else r["status"]] += 1
    text = table(["spec", "world", "expected", "status", "as expected", "K", "loop", "time [s]", "iterations", "LPs", "error"], body)
    text += "\n\nTotals: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + f" of {len(recs)} specs."
    return text


def linear_fit(xs, ys) -> tuple[float, float, float]:
    """Least-squares ``y = a + b x``: returns (a, b, R²) (R² = 1 for an exact line)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    b = sxy / sxx if sxx else 0.0
    a = my - b * mx
    ss_tot = sum((y - my) ** 2 for y in ys)
    ss_res = sum((y - a - b * x) ** 2 for x, y in zip(xs, ys))
    # A constant y (ss_tot at rounding level) lies exactly on the line: R² = 1, not 0/0.
    if ss_tot <= 1e-24 * max(1.0, sum(y * y for y in ys)):
        return a, b, 1.0
    # Residuals no larger than the rounding of the ys (a few ulps of the largest |y| each) are an exact line:
    # with a small slope on a large offset they are all there is of ss_res, and R² would read them as misfit.
    if ss_res <= n * (8 * 2.2e-16 * max(abs(y) for y in ys)) ** 2:
        return a, b, 1.0
    return a, b, 1.0 - ss_res / ss_tot


def render_encoding(results: dict) -> str:
    """Variables and clauses per bound: values at a few bounds, the per-bound slope and how linear it is."""
    recs = _section(results, "encoding")
    if not recs:
        return "_Not run._"
    body = []
    for (formula, enc), rows in _by(recs, "formula", "encoder").items():
        rows = sorted(rows, key=lambda r: r["bound"])
        Kmax = rows[-1]["bound"]
        marks = sorted({max(1, Kmax // 3), max(1, 2 * Kmax // 3), Kmax})
        at = {r["bound"]: r for r in rows}
        fit = [r for r in rows if r["bound"] >= 1]
        xs = [r["bound"] for r in fit]
        _, bv, r2v = linear_fit(xs, [r["variables"] for r in fit])
        _, bc, r2c = linear_fit(xs, [r["clauses"] for r in fit])
        inc = at[Kmax]
        body.append([f"`{formula}`", enc, rows[0]["cells"]]
                    + [f"{at[k]['variables']} / {at[k]['clauses']}" for k in marks]
                    + [f"{bv:.0f} / {bc:.0f}", f"{r2v:.5f} / {r2c:.5f}",
                       f"{inc['incremental_variables']} / {inc['incremental_clauses']}"])
    Kmax = max(r["bound"] for r in recs)
    marks = sorted({max(1, Kmax // 3), max(1, 2 * Kmax // 3), Kmax})
    head = ["formula", "encoder", "cells"] + [f"K = {k}: variables / clauses" for k in marks]
    head += ["per bound (fit slope)", "R² of the linear fit", f"incremental solver at K = {Kmax}"]
    text = table(head, body)
    text += ("\n\nSizes of the bound-K problem (a fresh encoder that builds bound K only), on a 6 x 6 grid of cells with "
             "regions a, b, c, goal; the fit is over K = 1..%d. The last column is what the planner's incremental "
             "solver holds after bounds 0..K (bound-specific clauses are guarded by activation literals)." % Kmax)
    text += "\n\n![encoding sizes](figures/encoding.png)"
    return text


def target_rows(results: dict) -> list[list[str]]:
    """Each target of the issue: what it asks, what was measured, whether it is met."""
    rows = []
    t1 = _section(results, "table1")
    for (model,), runs in sorted(_by([r for r in t1 if r["passages"] == 4], "model").items()):
        med = _median(_time_all(runs))
        rows.append([f"4-passage maze end to end <= {TARGET_MAZE4_S} s ({model})", f"{fmt_s(med)} s median ({_status_cell(runs)})",
                     _yes(med is not None and med <= TARGET_MAZE4_S and len(_ok(runs)) == len(runs))])
    f4 = [r for r in _section(results, "fig4") if r["passages"] == 4 and r["n"] == 50]
    if f4:
        med = _median(_time_all(f4))
        rows.append([f"n = 50 on the 4-passage maze <= {TARGET_N50_S} s", f"{fmt_s(med)} s median ({_status_cell(f4)})",
                     _yes(med is not None and med <= TARGET_N50_S and len(_ok(f4)) == len(f4))])
    summary = peer_summary(results)
    cand = [r for r in summary if r.get("best_ompl") and ((r["model"] != "random" and r["passages"] >= 2) or (r["model"] == "random" and r["n"] >= 10))]
    if cand:
        won = [r for r in cand if r["ours_all_sat"] and r["ours_s"] is not None and r["ours_s"] < r["peers"][r["best_ompl"]]["median_s"]]
        lost = [r["instance"] for r in cand if r not in won]
        rows.append(["faster than the best OMPL planner (mazes >= 2 passages, n >= 10), ours 100% sat",
                     f"{len(won)}/{len(cand)} instances" + (f"; not on {', '.join(lost)}" if lost else ""), _yes(not lost)])
        ratios = [r["peers"][r["best_ompl"]]["median_steps"] / r["ours_K"] for r in cand
                  if r["ours_K"] and r["peers"][r["best_ompl"]]["median_steps"]]
        if ratios:
            rows.append(["plan length: best OMPL planner's steps / ours", f"median {_ratio(statistics.median(ratios))} "
                         f"(range {_ratio(min(ratios))}–{_ratio(max(ratios))})", "(reported)"])
    milp = [r for r in summary if "milp" in r["peers"] and 2 <= r["passages"] <= 4 and r["model"] != "random"]
    if milp:
        speed = [(r["instance"], r["peers"]["milp"]["median_s"] / r["ours_s"]) for r in milp if r["ours_s"]]
        ok = all(s >= TARGET_MILP_SPEEDUP for _, s in speed) and all(r["ours_all_sat"] for r in milp)
        rows.append([f">= {TARGET_MILP_SPEEDUP:g}x faster than the one-shot MILP (2–4 passages)",
                     ", ".join(f"{i}: {_ratio(s)}" for i, s in speed), _yes(ok)])
    ratios = [r[7] for r in limit_rows(results) if r[7] is not None]
    if ratios:
        rows.append([f"overhead ratio (total / final LP) below {TARGET_OVERHEAD:g}",
                     f"median {_ratio(statistics.median(ratios))}, max {_ratio(max(ratios))}; "
                     f"{sum(1 for x in ratios if x < TARGET_OVERHEAD)}/{len(ratios)} instances below", _yes(max(ratios) < TARGET_OVERHEAD)])
    return rows


def _yes(ok: bool) -> str:
    return "yes" if ok else "**no**"


def render_targets(results: dict) -> str:
    """The targets table."""
    rows = target_rows(results)
    return table(["target", "measured", "met"], rows) if rows else "_No section with a target was run._"


def render_sampling(results: dict) -> str:
    """The "Sampling rate" block (:func:`benchmarks.sampling.render_sampling`)."""
    return sampling.render_sampling(results)


def _render_teams(results: dict) -> str | None:
    """The Teams block (:func:`benchmarks.teams.render_suite`): None when the result has no team records."""
    from benchmarks.teams import render_suite

    return render_suite(results)


def _render_scale(results: dict) -> str | None:
    """The Scale block (:func:`benchmarks.scale.render_suite`): None when the result has no scale records."""
    from benchmarks.scale import render_suite

    return render_suite(results)


RENDERERS = {
    "setup": render_setup, "targets": render_targets, "table1": render_table1, "peers": render_peers,
    "fig4": render_fig4, "strategies": render_strategies, "limit": render_limit, "ltl": render_ltl,
    "encoding": render_encoding, "sampling": render_sampling, "teams": _render_teams, "scale": _render_scale,
}


def render_sections(results: dict) -> dict[str, str]:
    """Every generated block, by name, each ending with its provenance line (the Teams block only when measured)."""
    out = {}
    for name in BLOCKS:
        body = RENDERERS[name](results)
        if body is not None:
            out[name] = body + "\n\n" + generated_by(results, BLOCK_SECTIONS[name])
    return out


# -- the document -----------------------------------------------------------------------------------


def update_document(text: str, blocks: dict[str, str]) -> str:
    """``text`` with each block placed between its markers; a block without markers is appended as a new section."""
    return place_blocks(text, blocks, TITLES)


# -- pictures -------------------------------------------------------------------------------------------


def write_figures(results: dict, directory) -> list[str]:
    """Draw ``fig4.png`` (log time against n, per maze), ``encoding.png`` and ``scale.png``; the paths written."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    groups = fig4_summary(results)
    if groups:
        fig, ax = plt.subplots(figsize=(6.0, 4.0), dpi=100)
        for k in sorted({k for k, _ in groups}):
            ns = sorted(n for kk, n in groups if kk == k)
            med, lo, hi, xs, failed = [], [], [], [], []
            for n in ns:
                # as in the table: a run that did not end sat counts at its time limit
                t = [x for x in _time_all(groups[(k, n)]) if x is not None]
                if t:
                    xs.append(n)
                    m = statistics.median(t)
                    med.append(m)
                    lo.append(m - min(t))
                    hi.append(max(t) - m)
                    failed.append(len(_ok(groups[(k, n)])) < len(groups[(k, n)]))
            if xs:
                line = ax.errorbar(xs, med, yerr=[lo, hi], marker="o", capsize=3, label=f"{k} passage{'s' if k > 1 else ''}")
                bad = [(x, m) for x, m, f in zip(xs, med, failed) if f]
                if bad:  # hollow markers: some run hit its limit (the median is then a lower bound)
                    ax.plot(*zip(*bad), marker="o", markersize=11, markerfacecolor="none",
                            markeredgecolor=line[0].get_color(), linestyle="none")
        for k, t in SEED_FIG4_N50.items():
            ax.plot([50], [t], marker="x", color="k", linestyle="none")
            ax.annotate(f"seed, {k} p.", (50, t), textcoords="offset points", xytext=(5, 0), fontsize=8)
        ax.set_yscale("log")
        ax.set_xlabel("number of states n")
        ax.set_ylabel("end-to-end time [s] (median, min–max)")
        ax.plot([], [], marker="o", markersize=11, markerfacecolor="none", markeredgecolor="gray", linestyle="none",
                label="some runs at the time limit")
        ax.set_title("Time against the state dimension (cf. the seed's Fig. 4)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        written.append(_save(fig, directory / "fig4.png"))
    recs = _section(results, "encoding")
    if recs:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.0, 3.4), dpi=100)
        for (formula, enc), rows in _by(recs, "formula", "encoder").items():
            rows = sorted(rows, key=lambda r: r["bound"])
            K = [r["bound"] for r in rows]
            label = f"{formula} ({enc})"
            a1.plot(K, [r["variables"] for r in rows], label=label)
            a2.plot(K, [r["clauses"] for r in rows], label=label)
        a1.set_title("SAT variables")
        a2.set_title("clauses")
        for a in (a1, a2):
            a.set_xlabel("bound K")
            a.grid(True, alpha=0.3)
        a1.legend(fontsize=6)
        written.append(_save(fig, directory / "encoding.png"))
    scale_rows = _section(results, "scale")
    if scale_rows:
        from benchmarks.scale import write_figure

        path = write_figure(scale_rows, directory / "scale.png")
        if path is not None:
            written.append(path)
    return written



def _save(fig, path) -> str:
    """Lay out, write and close a figure; its path."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return str(path)

__all__ = [
    "SEED_TABLE1", "SEED_FIG4_N50", "BLOCKS", "TITLES", "RENDERERS", "fmt_s", "fmt_spread", "table", "generated_by",
    "render_sections", "render_setup", "render_targets", "render_table1", "render_peers", "render_fig4",
    "render_strategies", "render_limit", "render_ltl", "render_encoding", "render_sampling", "peer_summary", "fig4_summary",
    "limit_rows", "target_rows", "linear_fit", "update_document", "write_figures",
]
