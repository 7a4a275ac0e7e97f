"""Benchmark of the abstraction: ``python -m benchmarks.abstraction [--repeat N]``.

Prints, as Markdown tables,

1. timing (median wall and CPU time over repeated runs of ``abstract``) and
   cell/edge counts on the issue's targets: the 4-passage maze, 200 random
   non-overlapping polygons (2D), 50 random boxes (3D), and a few others;
2. cell counts on the maze family (k = 1..8 walls) for the 2D design choices:
   the raw constrained triangulation, Hertel–Mehlhorn with each diagonal order,
   next to the lower bound sum over faces of ceil(r/2) + 1 (r = reflex vertices,
   Chazelle) that any convex partition needs;
3. for 3D, the pieces after cutting and the cells after greedy merging.
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import time

import numpy as np

from benchmarks.scenarios import boxes_3d, maze, random_polygons
from ltlplan.abstraction import abstract
from ltlplan.abstraction import decompose2d, decompose3d
from ltlplan.abstraction.graph import RELATIVE_TOLERANCE
from ltlplan.world import World


def timed(world: World, repeat: int) -> dict:
    """Median wall and CPU seconds of ``abstract(world)`` over ``repeat`` runs (after one warm-up)."""
    G = abstract(world)
    walls, cpus = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        G = abstract(world)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return {"wall": statistics.median(walls), "cpu": statistics.median(cpus), "cells": len(G.cells),
            "edges": len(G.edges)}


def reflex_vertices(face) -> int:
    """Reflex vertices (interior angle > π) of a polygon with holes."""
    from shapely.geometry.polygon import orient

    face = orient(face, 1.0)
    r = 0
    for ring in [face.exterior, *face.interiors]:
        P = np.asarray(ring.coords)[:-1]
        u = P - np.roll(P, 1, axis=0)
        v = np.roll(P, -1, axis=0) - P
        cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
        r += int(np.sum(cross < -1e-12 * np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1)))
    return r


def maze_counts(k: int) -> dict:
    world = World.from_dict(maze(k))
    faces = decompose2d.free_faces(world)
    bound = sum(math.ceil(reflex_vertices(f.polygon) / 2) + 1 for f in faces)
    out = {"k": k, "bound": bound}
    for order in ("longest", "shortest", "given"):
        dec = decompose2d.decompose(world, order=order)
        out[order] = len(dec.pieces)
        out["triangles"] = dec.triangles
    out["cells"] = len(abstract(world).cells)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.abstraction", description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="timed runs per scenario (default 7; the median is reported)")
    args = ap.parse_args(argv)

    print(f"machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"{platform.system()}; repeat = {args.repeat}\n")
    print("| scenario | cells | edges | median wall [ms] | median CPU [ms] | target |")
    print("|---|---:|---:|---:|---:|---|")
    scenarios = [
        ("maze, 1 passage", maze(1), ""),
        ("maze, 4 passages", maze(4), "< 50 ms"),
        ("50 random polygons", random_polygons(50, seed=0), ""),
        ("200 random polygons (seed 0)", random_polygons(200, seed=0), "< 1 s"),
        ("200 random polygons (seed 1)", random_polygons(200, seed=1), "< 1 s"),
        ("3D, 10 boxes", boxes_3d(10, seed=0), ""),
        ("3D, 50 boxes (seed 0)", boxes_3d(50, seed=0), "< 1 s"),
        ("3D, 50 boxes (seed 1)", boxes_3d(50, seed=1), "< 1 s"),
    ]
    for name, d, target in scenarios:
        r = timed(World.from_dict(d), args.repeat)
        print(f"| {name} | {r['cells']} | {r['edges']} | {1000 * r['wall']:.1f} | {1000 * r['cpu']:.1f} | {target} |")

    print("\nMaze family (2D cell counts):\n")
    print("| walls k | triangles | HM longest first | HM shortest first | HM given order | cells | lower bound Σ(⌈r/2⌉+1) |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for k in range(1, 9):
        c = maze_counts(k)
        print(f"| {k} | {c['triangles']} | {c['longest']} | {c['shortest']} | {c['given']} | {c['cells']} | {c['bound']} |")

    print("\nRandom polygons (2D cell counts):\n")
    print("| obstacles | triangles | HM longest first | HM shortest first | HM given order | cells | lower bound |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for n in (50, 200):
        world = World.from_dict(random_polygons(n, seed=0))
        faces = decompose2d.free_faces(world)
        bound = sum(math.ceil(reflex_vertices(f.polygon) / 2) + 1 for f in faces)
        counts = {o: decompose2d.decompose(world, order=o) for o in ("longest", "shortest", "given")}
        print(f"| {n} | {counts['longest'].triangles} | {len(counts['longest'].pieces)} | {len(counts['shortest'].pieces)} | "
              f"{len(counts['given'].pieces)} | {len(abstract(world).cells)} | {bound} |")

    print("\n3D (cutting, then greedy merging):\n")
    print("| boxes | pieces after cutting | cells after merging |")
    print("|---:|---:|---:|")
    for n in (10, 20, 50):
        world = World.from_dict(boxes_3d(n, seed=0))
        tol = RELATIVE_TOLERANCE * world.scale
        cut = decompose3d.cut(world, tol)
        print(f"| {n} | {len(cut)} | {len(decompose3d.merge(cut, tol)[0])} |")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
