"""``ltlplan run SPEC --world W``: plan a mission and print (and optionally save and draw) the plan."""

from __future__ import annotations

import argparse
import importlib
import sys
import time

from ltlplan.cli.inputs import SpecInput, add_planning_options, add_question_options, add_spec_options, planning_kwargs

SAT, UNSAT = "sat", "unsat"
EXIT = {SAT: 0, UNSAT: 3, "unknown": 4}
#: The smallest time limit handed to the planner once the start-up time is subtracted.
MIN_PLANNING_TIME = 0.01


def register(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "run",
        help="plan a mission: find a verified trajectory satisfying SPEC in a world",
        description="Plan a trajectory whose region trace satisfies SPEC. Exit 0 sat, 3 unsat, 4 unknown, 2 bad input.",
    )
    p.add_argument("spec", nargs="?", metavar="SPEC", help="an LTL spec file (.ltl); or give -f FORMULA or -F FILE")
    add_spec_options(p)
    p.add_argument("--world", required=True, metavar="W", help="a world file (JSON)")
    p.add_argument("--out", metavar="PLAN", help="write the plan file (JSON) here")
    p.add_argument("--plot", metavar="PNG", help="draw the plan into this picture")
    from ltlplan.cli.plot import add_output_flags

    add_output_flags(p)  # --animate GIF, --fps, --csv
    add_planning_options(p)
    add_question_options(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("-q", "--quiet", action="store_true", help="print only the status line")
    g.add_argument("-v", "--verbose", action="store_true", help="also print the states and inputs")
    p.set_defaults(parser=p)
    return p


def spec_input(args) -> SpecInput:
    """The one spec of a ``run``: the SPEC argument, ``-F FILE`` or ``-f FORMULA`` (a usage error otherwise)."""
    inputs = list(args.inputs or []) + ([SpecInput("file", args.spec)] if args.spec is not None else [])
    if len(inputs) != 1:
        args.parser.error("give exactly one spec: SPEC, -F FILE or -f FORMULA" + (f" (got {len(inputs)})" if inputs else ""))
    return inputs[0]


def run(args) -> int:
    from ltlplan.io.outputs import Outputs
    from ltlplan.planner import plan, save_plan
    from ltlplan.world import load_world

    spec = spec_input(args)
    outputs = Outputs([args.out, args.plot, args.animate, args.csv],  # before any work: no output may be an input
                      inputs=[("spec", spec.value if spec.kind == "file" else None), ("world", args.world)])
    from ltlplan.cli.plot import check_outputs, check_rate, write_outputs

    check_outputs(args, picture=args.plot)  # a format that cannot be written fails before planning
    mission = spec.mission()
    world = load_world(args.world)
    mission.check_atoms(world)
    check_rate(args, world)
    team = world.is_team
    if args.plot:
        importlib.import_module("ltlplan.plot.plan")  # matplotlib's import counts in the start-up, not after the limit
    progress = _Progress() if sys.stderr.isatty() and not args.quiet else None
    started = getattr(args, "started", None)
    spent = time.perf_counter() - started if started is not None else 0.0
    options = planning_kwargs(args) | {"timeout": max(args.timeout - spent, MIN_PLANNING_TIME)}
    result = plan(world, mission, progress=progress, **options)
    if progress is not None:
        progress.clear()
    print(format_team_plan(result, quiet=args.quiet, verbose=args.verbose) if team
          else format_plan(result, quiet=args.quiet, verbose=args.verbose))
    with outputs:  # every output written, or none
        if args.out:
            save_plan(result, args.out, outputs=outputs)
        if args.plot:
            from ltlplan.plot.plan import plot_plan
            from ltlplan.plot.team import plot_team_plan

            (plot_team_plan if team else plot_plan)(result, world, args.plot, outputs=outputs)
        write_outputs(result, world, args, outputs=outputs)
    return EXIT[result.status]


def format_plan(p, *, quiet: bool = False, verbose: bool = False) -> str:
    """The human-readable report of a plan."""
    from ltlplan.planner.conflict import conflict_of
    from ltlplan.plans.result import ending

    s = p.stats
    head = f"status: {p.status}   bound: {p.horizon}"
    if p.status == SAT:
        head += f"   loop: {p.loop if p.loop is not None else 'none (finite run)'}"
    if quiet:
        return head
    lines = [head, f"spec: {p.spec}" + ("   (LTLf: a finite run, the mission ends at the last step)" if p.semantics == "ltlf" else "")]
    if p.status == SAT:
        lb = s.lower_bound
        lines.append(f"mode: {s.mode or '?'}   bounds proven infeasible: {'below ' + str(lb) if lb else 'none'}"
                     f"   end: {ending(p)}")
    elif p.status == UNSAT:
        lines.append(f"reason: {s.unsat_reason or 'no run of the cell graph satisfies the formula'}")
        lines += [f"  {lemma}" for lemma in s.unsat_lemmas]
        found = conflict_of(s)
        if found is not None:
            lines.append(f"conflict: {found.describe()}")
            if found.note:
                lines.append(f"  {found.note}")
    else:
        where = {"time": "the time limit", "lp": "the time limit (in an LP)", "sat": "the time limit (in a SAT call)", "timing": "the time limit (choosing the durations)",
                 "automaton": "the time limit (building the automaton or its product with the cell graph)", "max_horizon": "the bound limit --max-horizon",
                 "unproven": "no candidate left, but some were set aside without a proof (LPs the solver could not decide, "
                             "or trajectories that failed verification): nothing proven",
                 "unsat_check": "the time limit, while checking an unsat of the cell abstraction against the robot's "
                                "real paths (a fast robot may cross a cell in less than a sample, which the "
                                "abstraction cannot describe): nothing proven"}
        lines.append(f"stopped: {where.get(s.stopped_in, s.stopped_in or '?')} at bound {p.horizon}")
        if s.timing_shapes_timed_out and p.end == "stay":
            lines.append("note: no timing of the visits ended where the robot can stay within its share of the time; "
                         "a robot that cannot come to rest again once it moves has no such plan (--free-end drops "
                         "the requirement)")
    if s.automaton_limit:
        lines.append(f"note: no decision from the automaton stage ({s.automaton_limit}); the bounded search went on without it")
    lines += _footprint_lines(s)
    if p.status == SAT:
        lines.append(_clearance_line(s.quality))
        lines.append("cells:")
        for t, (c, labels) in enumerate(zip(p.cells, p.labels)):
            mark = "  <- loop starts" if p.loop is not None and t == p.loop else ""
            lines.append(f"  {t:4d}  cell {c:<5d} {{{', '.join(sorted(labels))}}}{mark}")
        if verbose:
            lines.append("states / inputs:")
            for t in range(p.horizon + 1):
                x = " ".join(f"{v: .4f}" for v in p.states[t])
                u = " ".join(f"{v: .4f}" for v in p.inputs[t]) if t < p.horizon else ""
                lines.append(f"  {t:4d}  x = [{x}]" + (f"  u = [{u}]" if u else ""))
    lines.append(
        f"cells in abstraction: {'?' if s.cells is None else s.cells}   iterations: {s.iterations}   "
        f"SAT calls: {s.sat_calls}   LPs: {s.lp_calls}   clauses learned: {s.clauses_learned}"
    )
    lines.append(
        "time [s]: abstraction {:.4f}   automaton {:.4f}   SAT {:.4f}   LP {:.4f}   verification {:.4f}   total {:.4f}".format(
            s.time_abstraction_s, s.time_automaton_s, s.time_sat_s, s.time_lp_s, s.time_verify_s, s.time_total_s,
        ) + ("" if s.time_conflict_s is None else f"   (then the conflict {s.time_conflict_s:.4f})")
    )
    return "\n".join(lines)


def format_team_plan(p, *, quiet: bool = False, verbose: bool = False) -> str:
    """The human-readable report of a team plan: the status, the reason, each robot's cells (and states)."""
    from ltlplan.plans.result import ending

    s = p.stats
    head = f"status: {p.status}   bound: {p.horizon}   robots: {', '.join(p.robots)}"
    if p.status == SAT:
        head += f"   loop: {p.loop if p.loop is not None else 'none (finite run)'}"
    if quiet:
        return head
    lines = [head, f"spec: {p.spec}"]
    if p.status == SAT:
        ends = "; ".join(f"{name} {ending(part)}" for name, part in p.robots.items())
        lines.append(f"planner: {_team_stage(s.team_stage)}, verified as a team   end: {ends}")
        for name, part in p.robots.items():
            lines.append(f"robot {name}:")
            for t, (c, labels) in enumerate(zip(part.cells, part.labels)):
                mark = "  <- loop starts" if p.loop is not None and t == p.loop else ""
                lines.append(f"  {t:4d}  cell {c:<5d} {{{', '.join(sorted(labels))}}}{mark}")
                if verbose:
                    x = " ".join(f"{v: .4f}" for v in part.states[t])
                    u = " ".join(f"{v: .4f}" for v in part.inputs[t]) if t < p.horizon else ""
                    lines.append(f"        x = [{x}]" + (f"  u = [{u}]" if u else ""))
    elif p.status == UNSAT:
        lines.append(f"reason: {s.unsat_reason}")
        lines += [f"  {lemma}" for lemma in s.unsat_lemmas]
    else:
        where = {"joint": "the mission couples robots and the joint search plans infinite runs only: nothing proven",
                 "separation": "no schedule of the robots' own plans kept them apart: nothing proven",
                 "team_horizon": "the robots' plans do not fit one horizon within the limit: nothing proven"}
        lines.append(f"stopped: {where.get(s.stopped_in, s.stopped_in or '?')}")
    lines += [f"note: {m}" for m in s.verification_messages[-1:]] if p.status != SAT else []
    if p.status == SAT and s.verification_failures:
        lines.append(f"schedule: {s.verification_failures} combination(s) rejected by the team verifier before this one")
    lines.append(f"iterations: {s.iterations}   SAT calls: {s.sat_calls}   LPs: {s.lp_calls}   "
                 f"time [s]: verification {s.time_verify_s:.4f}   total {s.time_total_s:.4f}")
    return "\n".join(lines)


#: How each team stage (``stats.team_stage``) made the plan, in the report's words.
TEAM_STAGES = {
    "delays": "each robot's part alone, then scheduled by start delays",
    "repair": "each robot's part alone, then the conflicting robots planned again against the others' runs",
    "joint": "the joint search over every robot's cells",
}


def _team_stage(stage: str | None) -> str:
    """The report's words for ``stage`` (an ``assignment+`` prefix: a robot named for each "some robot" station)."""
    prefix, _, rest = (stage or "").rpartition("+")
    words = TEAM_STAGES.get(rest, "each robot's part alone, then scheduled")
    return f"a robot named for each station; {words}" if prefix == "assignment" else words


def _clearance_line(quality) -> str:
    """The plan's clearance (the body's, for a robot with a footprint): the least distance to what it keeps away from."""
    q = dict(quality)
    if q.get("min_clearance") is None:
        return f"clearance: {q.get('min_clearance_note') or 'not measured'}"
    parts = [f"free space {q['min_clearance_free_space']:.4g}" if q.get("min_clearance_free_space") is not None else None,
             f"regions {q['min_clearance_regions']:.4g}" if q.get("min_clearance_regions") is not None else None]
    line = f"clearance: {q['min_clearance']:.4g} ({', '.join(x for x in parts if x)})"
    if q.get("clearance_margin") is not None:
        line += f"   certified margin (--objective clearance): {q['clearance_margin']:.4g}"
    return line


def _footprint_lines(s) -> list[str]:
    """What a robot with a footprint was planned in (nothing for a point robot)."""
    if s.configuration_note is None:
        return []
    if s.unsat_reason and s.unsat_reason.startswith("no plan for this feedback law and tube"):
        return [f"footprint (the robot's body with the tracking tube): {s.configuration_note}",
                "robust: unsat proves only that no nominal plan keeps the constraints tightened by this feedback "
                "law's tube, not that no robust plan exists"]
    return [f"footprint: {s.configuration_note}"]


class _Progress:
    """A one-line progress display on stderr, shown once a run takes longer than a second."""

    def __init__(self) -> None:
        self.start = time.perf_counter()
        self.shown = False

    def __call__(self, info: dict) -> None:
        if time.perf_counter() - self.start < 1.0:
            return
        sys.stderr.write(
            ("\rchecking the unsat on the real paths: " if info.get("unsat_check") else "\r")
            + f"bound {info['bound']}  iterations {info['iterations']}  LPs {info['lp_calls']}  "
            f"clauses {info['clauses_learned']}  {info['elapsed_s']:.1f} s "
        )
        sys.stderr.flush()
        self.shown = True

    def clear(self) -> None:
        if self.shown:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()
