"""Measurements of CON-PLAN on the box-cell instances of :mod:`tests.support.box_instances`.

``python -m benchmarks.continuous solvers``   LP back ends, K = 10..60, n = 4..50
``python -m benchmarks.continuous seed``      where the seed's (A.6) slack LP breaks down
``python -m benchmarks.continuous explain``   lemma methods: LP calls, time, lemma sizes

Run from a checkout: the instances are the tests' fixtures (the maze of
:func:`~tests.support.box_instances.maze_instance`, candidates by
:func:`~tests.support.box_instances.spread`), imported from ``tests.support``.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from ltlplan.continuous.check import check
from ltlplan.continuous.explain import earliest_infeasible_prefix, explain
from ltlplan.continuous.lp import Solver
from ltlplan.continuous.seed import seed_prefix
from tests.support.box_instances import maze_instance, spread


def _best_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.min(times))  # the least disturbed run: the machine is shared


CONFIGS = (
    ("condensed", "highs", "effort"),
    ("condensed", "highs", "feasibility"),
    ("condensed", "scipy", "effort"),
    ("condensed", "clarabel", "effort"),
    ("sparse", "highs", "effort"),
    ("sparse", "scipy", "effort"),
    ("sparse", "clarabel", "effort"),
)


def measure_solvers(ns=(4, 10, 20, 50), Ks=(10, 20, 40, 60), configs=CONFIGS, per_cells=(3, 6), repeats=3):
    """Best-of-``repeats`` wall time of a cold ``check`` (assembly + model + solve) per formulation, back end and objective.

    For each state dimension n and bound K the candidates follow the maze path
    at ``per_cell`` steps per cell (3: too fast, infeasible; 6: feasible).
    Returns rows ``(formulation, solver, objective, n, K, per_cell, feasible, seconds)``;
    a ``DISAGREE`` row flags configurations that differ on a verdict.
    """

    rows = []
    for n, K, per_cell in itertools.product(ns, Ks, per_cells):
        verdicts = {}
        for formulation, solver, objective in configs:
            problem, path = maze_instance(n, solver=solver, objective=objective, formulation=formulation)
            cand = spread(path, K, per_cell)

            def cold():
                problem._cache.pop("solver", None)  # no reuse: assembly, model and solve each time
                return check(problem, cand).feasible  # noqa: B023

            verdicts[(formulation, solver, objective)] = feasible = cold()
            rows.append((formulation, solver, objective, n, K, per_cell, feasible, _best_time(cold, repeats)))
        if len(set(verdicts.values())) > 1:
            rows.append(("DISAGREE", str(verdicts), "", n, K, per_cell, None, float("nan")))
    return rows


def measure_seed(growths=(10.0, 100.0, 1e3, 1e4), Ks=tuple(range(2, 31, 2)), trials: int = 8, n: int = 4):
    """Where Problem 5.4 with (A.6) breaks: per growth s̄/ε and bound K, how often its k* is right.

    Candidates follow the maze path too fast (2-3 steps per cell) from random
    initial velocities (|v| <= 0.5), so the earliest infeasible transition is
    early and the (A.6) slacks must grow over the rest of the horizon.  Per (growth, K):
    ``(agree, later, earlier, failed, total)`` against the bisection's k*:
    later = sound but longer clause, earlier = unsound, failed = no LP answer.
    """

    out = {}
    for K in Ks:
        cases = []
        for trial in range(trials):
            velocity = np.random.default_rng(100 + trial).uniform(-0.5, 0.5, 2)
            problem, path = maze_instance(n, seed=trial, velocity=velocity)
            cand = spread(path, K, 2 + trial % 2)
            if check(problem, cand).feasible:
                continue
            cases.append((problem, cand, earliest_infeasible_prefix(Solver(problem, cand))))
        for g in growths:
            agree = later = earlier = failed = 0
            for problem, cand, k in cases:
                s = seed_prefix(problem, cand, growth=g)
                if s.k is None:
                    failed += 1
                elif s.k == k:
                    agree += 1
                elif s.k > k:
                    later += 1
                else:
                    earlier += 1
            out[(g, K)] = (agree, later, earlier, failed, len(cases))
    return out


def measure_explain(ns=(4, 20), Ks=(10, 20, 40, 60), methods=("trivial", "prefix", "prefix-seed", "core"), per_cell: int = 3):
    """Per method: LP calls, time and lemma size (literals, shiftable) on too-fast maze candidates, from scratch."""

    rows = []
    for n, K, method in itertools.product(ns, Ks, methods):
        problem, path = maze_instance(n)
        cand = spread(path, K, per_cell)
        t0 = time.perf_counter()
        lemmas = explain(problem, cand, method=method)
        dt = time.perf_counter() - t0
        rows.append((method, n, K, lemmas.lp_calls, dt, [len(lem.literals) for lem in lemmas], [lem.shiftable for lem in lemmas]))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.continuous", description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=["solvers", "seed", "explain"])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if args.what == "solvers":
        print("| formulation | solver | objective | n | K | steps/cell | feasible | best of N, s |")
        print("|---|---|---|---|---|---|---|---|")
        for row in measure_solvers(repeats=args.repeats):
            print("| " + " | ".join(f"{v:.4f}" if isinstance(v, float) else str(v) for v in row) + " |")
    elif args.what == "seed":
        res = measure_seed()
        growths = sorted({g for g, _ in res})
        print("| K | " + " | ".join(f"s̄/ε = {g:g}: agree/later/earlier/failed" for g in growths) + " |")
        print("|---|" + "---|" * len(growths))
        for K in sorted({K for _, K in res}):
            cells = []
            for g in growths:
                a, lt, e, f, tot = res[(g, K)]
                cells.append(f"{a}/{lt}/{e}/{f} of {tot}")
            print(f"| {K} | " + " | ".join(cells) + " |")
    else:
        print("| method | n | K | LP calls | s | lemma sizes | shiftable |")
        print("|---|---|---|---|---|---|---|")
        for method, n, K, calls, dt, sizes, shift in measure_explain():
            print(f"| {method} | {n} | {K} | {calls} | {dt:.4f} | {sizes} | {shift} |")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
