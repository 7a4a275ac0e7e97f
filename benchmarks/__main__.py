"""``python -m benchmarks [--quick] [--out results.json] [--doc docs/benchmarks.md]``: the benchmark suite.

Run from a checkout (the repository root on the path): the benchmarks are not
part of the installed ``ltlplan``; they import it, it never imports them.

Runs the seed's Table I and Fig. 4, the counterexample strategies, the LTL
workload, the encoding sizes, the peers and the sampling-rate section
(:mod:`benchmarks.suite`, :mod:`benchmarks.sampling`),
writes the results as JSON and, with ``--doc``, regenerates the tables of
``docs/benchmarks.md`` and its figures (:mod:`benchmarks.report`).
``--from results.json`` renders an earlier result without running anything;
``--merge old.json --sections ...`` reruns some sections and keeps the rest;
``--resume partial.json`` continues an interrupted run (``--out`` is written
after every measurement).

Exit statuses as ``ltlplan``'s: 0 done, 2 bad input or usage, 5 a numerical
back end failed or another internal error, 130 interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from benchmarks.report import COMMAND, render_sections, render_targets, update_document, write_figures
from benchmarks.sampling import render_targets as render_sampling_targets
from benchmarks.suite import (
    FULL,
    QUICK,
    SECTIONS,
    Instance,
    load_results,
    merge_results,
    profile_instance,
    run_suite,
    save_results,
)
from ltlplan.errors import InputError, LtlplanError, SolverError

#: Options that override a field of the preset, by option name.
_OVERRIDES = {
    "runs": "runs", "timeout": "timeout", "fig4_timeout": "fig4_timeout", "fig4_systems": "fig4_systems",
    "strategy_timeout": "strategy_timeout", "ltl_timeout": "ltl_timeout", "ompl_seeds": "ompl_seeds",
    "ompl_time_limit": "ompl_time_limit", "milp_time_limit": "milp_time_limit", "jobs": "jobs", "specs": "specs_dir",
    "sampling_timeout": "sampling_timeout", "sampling_modes": "sampling_modes",
    "sampling_ompl_seeds": "sampling_ompl_seeds", "sampling_ompl_time_limit": "sampling_ompl_time_limit",
    "sampling_milp_time_limit": "sampling_milp_time_limit", "sampling_parts": "sampling_parts",
}


def _positive(kind):
    def parse(text: str):
        value = kind(text)
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        return value

    return parse


#: The command that runs this module (recorded in the results, printed in the generated text).
PROG = COMMAND


def build_parser() -> argparse.ArgumentParser:
    """The parser of the suite's options."""
    p = argparse.ArgumentParser(
        prog=PROG,
        description="Run the benchmark suite (Table I, Fig. 4, strategies, LTL workload, peers, sampling rate) "
        "and write results.json; with --doc, regenerate docs/benchmarks.md's tables.",
    )
    p.add_argument("--quick", action="store_true", help="the small CI-sized suite (a few minutes)")
    p.add_argument("--out", metavar="JSON", help="write the results here")
    p.add_argument("--doc", metavar="MD", help="update the generated sections of this markdown file (e.g. docs/benchmarks.md)")
    p.add_argument("--figures", metavar="DIR", help="write the PNG figures here (default: figures/ next to --doc)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--from", dest="source", metavar="JSON", help="render this earlier result instead of running")
    g.add_argument("--merge", metavar="JSON", help="run --sections and take the other sections from this result")
    g.add_argument("--resume", metavar="JSON", help="continue an interrupted run: take over the runs this (partial) result already has")
    g.add_argument("--profile", metavar="INSTANCE", help="cProfile one run (e.g. maze4-double_integrator, maze4-n50-s0) and print where the time goes")
    p.add_argument("--sections", nargs="+", choices=SECTIONS, metavar="NAME", help=f"run only these ({', '.join(SECTIONS)})")
    p.add_argument("--runs", type=_positive(int), metavar="N", help="runs per Table I instance")
    p.add_argument("--timeout", type=_positive(float), metavar="S", help="time limit of one Table I run")
    p.add_argument("--fig4-timeout", type=_positive(float), metavar="S", help="time limit of one Fig. 4 run")
    p.add_argument("--fig4-systems", type=_positive(int), metavar="N", help="random systems per (maze, n)")
    p.add_argument("--strategy-timeout", type=_positive(float), metavar="S", help="time limit of one strategy run")
    p.add_argument("--ltl-timeout", type=_positive(float), metavar="S", help="time limit of one spec of the LTL workload")
    p.add_argument("--specs", metavar="DIR", help="the directory of the LTL workload's specs (default specs)")
    p.add_argument("--ompl-seeds", type=_positive(int), metavar="N", help="OMPL seeds per instance and planner")
    p.add_argument("--ompl-time-limit", type=_positive(float), metavar="S", help="time limit of one OMPL trial")
    p.add_argument("--milp-time-limit", type=_positive(float), metavar="S", help="time limit of one MILP call")
    p.add_argument("--sampling-timeout", type=_positive(float), metavar="S",
                   help="time limit of one run of ours in the sampling section (default 60)")
    p.add_argument("--sampling-modes", nargs="+", choices=("first", "shortest"), metavar="MODE",
                   help="planner modes of the sampling section (default: first shortest)")
    p.add_argument("--sampling-parts", nargs="+", choices=("ours", "milp", "ompl"), metavar="PART",
                   help="what the sampling section measures: ours, milp, ompl (default all; run parts in separate "
                        "processes and join them with --resume)")
    p.add_argument("--sampling-ompl-seeds", type=_positive(int), metavar="N", help="OMPL seeds per problem and planner in the sampling section")
    p.add_argument("--sampling-ompl-time-limit", type=_positive(float), metavar="S", help="time limit of one OMPL trial in the sampling section")
    p.add_argument("--sampling-milp-time-limit", type=_positive(float), metavar="S", help="time limit of one MILP call in the sampling section")
    p.add_argument("--jobs", type=_positive(int), metavar="N", help="OMPL trials run at a time, each in its own process (default 1)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    return p


def config_of(args):
    """The suite configuration the options describe: the preset with the overrides."""
    base = QUICK if args.quick else FULL
    changes = {field: (tuple(v) if isinstance(v, list) else v) for opt, field in _OVERRIDES.items()
               if (v := getattr(args, opt)) is not None}
    if args.sections:
        changes["sections"] = tuple(s for s in SECTIONS if s in args.sections)
    return dataclasses.replace(base, **changes)


def command_of(args) -> str:
    """The canonical command line of these options (recorded in the results)."""
    parts = PROG.split()
    if args.quick:
        parts.append("--quick")
    if args.sections:
        parts += ["--sections", *args.sections]
    for opt in _OVERRIDES:
        value = getattr(args, opt)
        if value is not None:
            parts += ["--" + opt.replace("_", "-"), *(map(str, value) if isinstance(value, list) else [str(value)])]
    if args.merge:
        parts += ["--merge", args.merge]
    if args.resume:
        parts += ["--resume", args.resume]
    if args.out:
        parts += ["--out", args.out]
    return " ".join(parts)


def run(args) -> int:
    """Run (or load) the suite the options describe, write what they ask for, print the targets."""
    log = (lambda _msg: None) if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    if args.profile:
        print(profile_instance(Instance.parse(args.profile), timeout=args.timeout or FULL.timeout))
        return 0
    if args.source:
        results = load_results(args.source)
    else:
        old = load_results(args.merge) if args.merge else None

        def combined(partial: dict) -> dict:
            return merge_results(old, partial) if old is not None else partial

        save = (lambda partial: save_results(combined(partial), args.out)) if args.out else None
        resume = load_results(args.resume) if args.resume else None
        results = combined(run_suite(config_of(args), log=log, command=command_of(args), checkpoint=save, resume=resume))
        if args.out:
            save_results(results, args.out)
            log(f"results written to {args.out}")
    if args.doc:
        doc = Path(args.doc)
        text = doc.read_text(encoding="utf-8") if doc.exists() else "# Benchmarks\n"
        doc.parent.mkdir(parents=True, exist_ok=True)
        doc.write_text(update_document(text, render_sections(results)), encoding="utf-8")
        log(f"{doc} updated")
    figures = args.figures or (str(Path(args.doc).parent / "figures") if args.doc else None)
    if figures:
        for path in write_figures(results, figures):
            log(f"figure written to {path}")
    print(render_targets(results))
    sampling = render_sampling_targets(results)
    if sampling:
        print("\nSampling rate (issue 10):\n" + sampling)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run, and map the library's errors to exit statuses."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on usage errors, 0 on --help
        return int(exc.code or 0)
    try:
        return run(args)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except SolverError as err:  # not the user's fault: a back end failed
        print(f"{PROG}: solver failure: {err}", file=sys.stderr)
        return 5
    except InputError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    except LtlplanError as err:
        print(f"{PROG}: internal error: {err}", file=sys.stderr)
        return 5
    except OSError as err:  # unreadable or unwritable files named on the command line
        name = f"{err.filename}: " if err.filename is not None else ""
        print(f"{PROG}: error: {name}{err.strerror or err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # the guard matters: OMPL trials start fresh (spawned) processes that import this module
    sys.exit(main())
