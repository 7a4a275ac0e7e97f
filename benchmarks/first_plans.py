"""First-mode spot checks: time to the first verified plan, its bound, the final bound, on chosen problem sets.

``python -m benchmarks.first_plans xspecs``   the specs of ``specs/`` with ``X`` on the rooms world at dt 0.25
``python -m benchmarks.first_plans random``   random systems (seed 0): mazes 2 and 4, n = 10 and 50, at dt 0.5;
                                              Fig. 4's maze 4, n = 50 at the seed's dt
``python -m benchmarks.first_plans mazes``    double-integrator mazes 2 and 4 at dt 0.5 and 0.25, the two-room
                                              patrol at dt 0.25
``python -m benchmarks.first_plans robots``   other robots at long horizons: the 3D double integrator (room3d) at
                                              dt 0.2 and 0.1, a 2D triple integrator (jerk input) on mazes 2 and 4
                                              at dt 0.25, a random system with n = 6 on maze 2 at dt 0.5

One run each, one after the other, ``ltlplan.plan(world, spec, timeout=60)``
in the default (first) mode; a line per problem with the status, the time and
bound of the first verified plan (``stats.time_first_plan_s``,
``stats.first_horizon``), the final bound after shortening, the wall time and
the LP count and the LP formulation the run used.  The Sampling-rate section (``python -m benchmarks --sections
sampling``) is the full, repeated measurement; this is its quick cut.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The specs of specs/ whose formulas use X (the timing search checks their words).
X_SPECS = ("fair_patrolling", "fair_visit", "ordered_patrolling", "prompt_reaction", "strict_ordered_patrolling")


def problems(which: str):
    """``(name, world factory, spec)`` of a problem set."""
    from benchmarks.sampling import maze_instance, patrol_world, random_instance, world_with_dt
    from benchmarks.suite import Instance
    from ltlplan.spec import parse_file

    if which == "xspecs":
        rooms = ROOT / "specs" / "worlds" / "rooms.json"
        return [(f"{s} dt 0.25", lambda: world_with_dt(rooms, 0.25), parse_file(ROOT / "specs" / f"{s}.ltl")) for s in X_SPECS]
    if which == "random":
        out = [(f"maze{k} n{n} dt 0.5", lambda k=k, n=n: random_instance(k, n, 0, 0.5).world(), "F goal")
               for k in (2, 4) for n in (10, 50)]
        return out + [("maze4 n50 (Fig. 4)", lambda: Instance(4, "random", 50, 0).world(), "F goal")]
    if which == "mazes":
        out = [(f"maze{k} dt {dt}", lambda k=k, dt=dt: maze_instance(k, dt).world(), "F goal") for k in (2, 4) for dt in (0.5, 0.25)]
        return out + [("patrol dt 0.25", lambda: patrol_world(0.25), "G F a & G F b")]
    if which == "robots":
        room3d = ROOT / "specs" / "worlds" / "room3d.json"
        out = [(f"room3d {spec} dt {dt}", lambda dt=dt: world_with_dt(room3d, dt), spec)
               for spec in ("F goal", "G F home & G F goal") for dt in (0.2, 0.1)]
        out += [(f"maze{k} triple integrator dt 0.25", lambda k=k: triple_integrator(maze_instance(k, 0.25).world()), "F goal")
                for k in (2, 4)]
        return out + [("maze2 n6 dt 0.5", lambda: random_instance(2, 6, 0, 0.5).world(), "F goal")]
    raise ValueError(f"unknown problem set {which!r}")


def triple_integrator(world):
    """``world`` with its 2D double integrator replaced by a triple integrator (jerk input; same dt, u_max, start position).

    The exact zero-order-hold model of the third derivative of each position coordinate being the input: state ``(p, v, a)``.
    """
    import dataclasses

    import numpy as np

    from ltlplan.world.models import Robot

    r, dt = world.robot, world.robot.dt
    I, Z = np.eye(2), np.zeros((2, 2))
    A = np.block([[I, dt * I, dt * dt / 2 * I], [Z, I, dt * I], [Z, Z, I]])
    B = np.vstack([dt**3 / 6 * I, dt * dt / 2 * I, dt * I])
    x0 = np.concatenate([r.x0[:2], np.zeros(4)])
    return dataclasses.replace(world, robot=Robot(A=A, B=B, position=(0, 1), x0=x0, u_max=r.u_max, dt=dt))


def run(which: str) -> list[str]:
    import ltlplan

    lines = []
    for name, make, spec in problems(which):
        world = make()
        t = time.perf_counter()
        p = ltlplan.plan(world, spec, timeout=60)
        s = p.stats
        first = "-" if s.time_first_plan_s is None else f"{s.time_first_plan_s:.2f} s (K {s.first_horizon})"
        lines.append(f"{name}: {p.status.value}, first plan {first}, K {p.horizon}, "
                     f"{time.perf_counter() - t:.2f} s, {s.lp_calls} LPs, {getattr(s, 'formulation', None) or '-'}")
        print(lines[-1], flush=True)
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.first_plans", description=__doc__.splitlines()[0])
    parser.add_argument("which", choices=["xspecs", "random", "mazes", "robots"])
    args = parser.parse_args(argv)
    run(args.which)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
