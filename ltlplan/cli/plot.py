"""``ltlplan plot PLAN --world W``: redraw a stored plan (picture, animation, CSV) without planning.

:func:`add_output_flags`, :func:`check_outputs` and :func:`write_outputs` are
shared with ``ltlplan run`` (its ``--animate`` and ``--csv``).
"""

from __future__ import annotations

import argparse
import sys

from ltlplan.cli.inputs import positive_float


def add_output_flags(p: argparse.ArgumentParser) -> None:
    """The ``--animate``, ``--fps`` and ``--csv`` flags of ``run`` and ``plot``."""
    p.add_argument("--animate", metavar="GIF", help="write an animation of the plan (.gif; .mp4 needs ffmpeg)")
    p.add_argument("--fps", type=positive_float, default=8.0, metavar="N", help="animation frames per second (default 8)")
    p.add_argument("--csv", metavar="CSV", help="write k, t, states and inputs of the plan as CSV (for a controller)")


def check_outputs(args) -> None:
    """Fail early (before planning) on an animation format that cannot be written."""
    if getattr(args, "animate", None):
        from ltlplan.plot.animate import check_output

        check_output(args.animate)


def write_outputs(plan, world, args, *, graph=None) -> None:
    """Write ``args.animate`` and ``args.csv`` for ``plan``.

    A plan without a trajectory has nothing to animate or export: that is a
    note on stderr (``run``'s status already says why).
    """
    wanted = [f for f in ("animate", "csv") if getattr(args, f, None)]
    if wanted and not plan.found:
        print(f"ltlplan: note: the plan is {plan.status}; no {' and no '.join(getattr(args, f) for f in wanted)} written",
              file=sys.stderr)
        return
    if getattr(args, "animate", None):
        from ltlplan.plot.animate import animate_plan

        if graph is None:
            from ltlplan.abstraction import abstract

            graph = abstract(world)
        animate_plan(plan, world, args.animate, graph=graph, fps=args.fps)
    if getattr(args, "csv", None):
        from ltlplan.planner.plan import write_plan_csv

        write_plan_csv(plan, args.csv)


def register(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "plot",
        help="redraw a stored plan: picture, animation, CSV of states and inputs",
        description="Draw a plan file written by 'ltlplan run --out' in its world, without planning. Exit 2 on bad input.",
    )
    p.add_argument("plan", metavar="PLAN", help="a plan file (JSON)")
    p.add_argument("--world", required=True, metavar="W", help="the plan's world file (JSON)")
    p.add_argument("--out", metavar="PNG", help="write a still picture (PNG, PDF, SVG by extension)")
    add_output_flags(p)
    return p


def run(args) -> int:
    from ltlplan.errors import InputError
    from ltlplan.planner import load_plan
    from ltlplan.world import load_world

    if not (args.out or args.animate or args.csv):
        raise InputError("nothing to write: give --out PNG, --animate GIF or --csv CSV")
    check_outputs(args)
    plan = load_plan(args.plan)
    world = load_world(args.world)
    graph = None
    if plan.found or args.animate or args.csv:
        from ltlplan.plot.animate import check_plan_fits

        check_plan_fits(plan, world)  # an unsat/unknown plan has nothing to animate or export
    if args.out or args.animate:
        from ltlplan.abstraction import abstract

        graph = abstract(world)
    if args.out:
        from ltlplan.plot.plan import plot_plan

        plot_plan(plan, world, args.out, graph=graph)
    write_outputs(plan, world, args, graph=graph)
    written = [x for x in (args.out, args.animate, args.csv) if x]
    print(f"wrote {', '.join(written)}")
    return 0
