"""``ltlplan simulate PLAN --world W``: the closed loop ``u = v + K (x − z)`` under the world's disturbance.

Every violation of every run is counted (obstacle, workspace, input, state,
label) and the first ones printed with their run and step; a robust plan
has none (:mod:`ltlplan.planner.simulate`).
"""

from __future__ import annotations

import argparse

#: How many violations are printed (all are counted).
SHOWN = 10


def register(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "simulate",
        help="run a plan's closed loop under the world's disturbance and report every violation",
        description="Simulate the closed loop u = v + K (x - z) of a plan under the disturbance of the world's robot "
        "(K: the plan's, or for a plan made without the disturbance the world's). Exit 0 with no violation, 1 with "
        "violations, 2 on bad input (a world without 'disturbance').",
    )
    p.add_argument("plan", metavar="PLAN", help="a plan file (JSON) written by 'ltlplan run --out'")
    p.add_argument("--world", required=True, metavar="W", help="the world file (JSON) with robot.disturbance")
    labels = p.add_mutually_exclusive_group()
    labels.add_argument("--spec", metavar="S", help="the spec file whose regions' labels are compared, those an X-free spec reads "
                        "with one polarity on one side only (default: the plan's own spec)")
    labels.add_argument("--all-regions", action="store_true",
                        help="compare every region's label on both sides, whatever the spec reads")
    p.add_argument("--runs", type=int, default=100, metavar="N", help="the number of runs (default 100)")
    p.add_argument("--disturbance", choices=("uniform", "vertex", "worst"), default="uniform",
                   help="how each step's disturbance is drawn (default uniform): uniform in the box, a random vertex, "
                   "or the worst case of each constraint (the sequence that pushes the error furthest along a face "
                   "normal, an axis or an input row at a target step)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="the random seed")
    p.add_argument("--plot", metavar="PNG", help="draw the world, the nominal path and the runs")
    return p


def run(args) -> int:
    from ltlplan.errors import InputError
    from ltlplan.planner import load_plan
    from ltlplan.planner.simulate import simulate
    from ltlplan.world import load_world

    plan = load_plan(args.plan, warn_times=False)
    world = load_world(args.world)
    if world.robot.disturbance is None:
        raise InputError(f"{args.world}: robot: no 'disturbance' to simulate (see docs/world-format.md)")
    if args.runs < 1:
        raise InputError(f"--runs must be >= 1, got {args.runs}")
    if not plan.found:
        raise InputError(f"{args.plan}: the plan's status is {plan.status.value}: there is no trajectory to simulate")
    formula, atoms = None, None
    if args.spec:
        from ltlplan.cli.inputs import SpecInput

        formula = SpecInput("file", args.spec).read()[1]
        labels = f"of the spec in {args.spec}"
        if str(formula) != plan.spec:
            labels += f" (not the plan's own spec, {plan.spec})"
    elif args.all_regions:
        atoms = frozenset(world.regions)
        labels = "every region's, on both sides"
    else:
        formula = _plan_spec(plan, args.plan)
        labels = f"of the plan's spec, {plan.spec}"
    result = simulate(plan, world, runs=args.runs, mode=args.disturbance, seed=args.seed, formula=formula, atoms=atoms)
    kind = "robust" if "robust" in plan.extra else "nominal (made without the disturbance)"
    print(f"simulated {result.runs} runs of {result.steps} steps, {args.disturbance} disturbances, {kind} plan")
    print(f"labels compared: {labels}")
    print(f"violations: {result.count} in {result.failed_runs} of {result.runs} runs")
    for v in result.first(SHOWN):
        print(f"  run {v.run}, step {v.step}, {v.constraint}: {v.detail}")
    if result.count > SHOWN:
        print(f"  ... and {result.count - SHOWN} more")
    if args.plot:
        _plot(world, plan, result, args.plot)
        print(f"wrote {args.plot}")
    return 0 if not result.count else 1


def _plan_spec(plan, path: str):
    """The plan file's own spec, parsed (errors name the plan file's ``spec``)."""
    from ltlplan.spec import parse

    return parse(plan.spec, source=f"{path}: spec")


def _plot(world, plan, result, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ltlplan.plot.plan import draw_tube
    from ltlplan.plot.world import draw_world

    if world.dim != 2:
        from ltlplan.errors import InputError

        raise InputError("--plot draws 2D worlds only")
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_world(ax, world)
    draw_tube(ax, plan, world)
    for run in result.positions:
        ax.plot(run[:, 0], run[:, 1], color="tab:orange", lw=0.4, alpha=0.4)
    P = plan.positions
    ax.plot(P[:, 0], P[:, 1], color="black", lw=1.2, marker=".", label="nominal")
    runs, steps = result.where
    if runs.size:
        B = result.positions[runs, steps]
        ax.scatter(B[:, 0], B[:, 1], color="red", s=8, zorder=5, label="violations")
    ax.legend(loc="best")
    ax.set_aspect("equal")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
