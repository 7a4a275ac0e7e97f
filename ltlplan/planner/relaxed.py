"""The relaxation that confirms an ``unsat`` from the dynamics: the samples in free space, nothing more.

The exact search's candidate LP (:mod:`ltlplan.continuous.candidate`) is a
*restriction* of what a plan is: a move between cells i and j needs both
samples, and the arc's control points, in the segment-safe set
``Q_ij ⊆ cell_i ∪ cell_j`` (:mod:`ltlplan.continuous.transitions`), the next
sample must be in a neighbouring cell, and rows are tightened by the margin.
A robot crossing a wedge-shaped cell at an obstacle's corner faster than
one sample per cell flies a verified plan that no candidate describes: a
double integrator at (4, 5.6) moving at 2.3 m/s towards a 2 × 2 block whose
near face is 2 m ahead can pass above it (it rises 0.68 m before reaching
the face), but the decomposition's diagonal from the block's corner makes
``Q`` the corner's quadrant, which two consecutive samples cannot both be
in at that speed — and the search proved every run infeasible.

Every verified plan, read at its samples, is a candidate of the relaxation
built here: each sample ``p_t`` (t >= 1) lies in a cell whose labels are its
letter (a sample of a plan is on no boundary of a region of the formula),
consecutive samples in *any* two cells (the complete graph: a segment may
pass through others), with only the cell rows of the samples (no segment or
arc rows); the dynamics, bounds, ``x_0 = x̄`` and the ending are the real
ones.  So when the same search over the relaxation proves every bound
infeasible, no plan exists — up to the margin δ, which the relaxation keeps
(``default_margin``: 10⁻⁶ of the workspace's scale; a plan whose samples all
come within δ of a region's boundary is not covered, and without the margin
the relaxation's LPs put samples *on* boundaries, which the verifier
refuses, candidate after candidate).  A feasible candidate of the
relaxation is a trajectory that the verifier judges like any other.

Measured: the wrong ``unsat`` above (``G !a``, ``F b``) and a second one in
``python -m benchmarks.moving_starts 40`` (problem 10: a start at
(6.77, 1.08) beside a wedge cell, moving at (0.69, −0.57) m/s, ``!b U a``)
are planned on the relaxation now (sat, verified, in 1.2–1.6 s); the
proven collisions of ``tests/test_planner_relaxed.py`` stay ``unsat``
(1–1.5 s); a relaxation that runs out of time answers ``unknown``.
"""

from __future__ import annotations

import dataclasses

from ltlplan.continuous import ContinuousProblem


def complete_adjacency(n: int) -> list[tuple[int, ...]]:
    """Every cell a neighbour of every other (staying put is the encoder's own move)."""
    return [tuple(j for j in range(n) if j != i) for i in range(n)]


def relaxed_problem(problem: ContinuousProblem) -> ContinuousProblem:
    """``problem`` with only the samples' cell rows (no segment or arc rows)."""
    return dataclasses.replace(problem, samples_only=True)
