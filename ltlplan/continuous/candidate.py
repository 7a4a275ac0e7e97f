"""The assembled LP of one candidate cell sequence: its matrix and what each row and column means.

For a candidate ``c_0 .. c_K`` (loop ``l`` or none) the constraints are

* ``CELL`` (step t): ``A_{c_t} P x_t <= b_{c_t} - δ_t``;
* ``SEG``  (transition t, one block per endpoint s = t, t+1, when
  ``c_t != c_{t+1}``): ``A_Q P x_s <= b_Q - δ_s`` — the segment-safe set of
  :mod:`ltlplan.continuous.transitions` (absent with ``samples_only``);
* the dynamics ``x_{t+1} = A x_t + B u_t`` and ``|u_t|_inf <= ū``;
* ``ARC`` (transition t, unless ``samples_only``, for robots whose path between
  samples is an arc, :mod:`ltlplan.world.paths`): each middle Bézier control
  point ``C x_t`` in the same convex set as the move's end points (the cell,
  or ``Q`` for a change of cell), so the whole arc stays there;
* the state bounds on ``x_1 .. x_K`` (``BOUND`` rows in the condensed form);
* ``CLOSE``: ``x_K = x_l`` for a lasso;
* ``x_0 = x̄``;

with ``δ_t = δ`` (the margin) on the *real* rows (faces on an obstacle, the
workspace's boundary or a change of labels: :func:`~ltlplan.continuous.problem.real_rows`)
of the steps :func:`tight_steps` marks, and 0 elsewhere: x_0 is given, a step
whose position the dynamics force is fixed by x_0 too, and for a lasso step K
is tightened exactly when its loop step is (``x_K = x_l``).
Inputs are split ``u = u^+ - u^-`` with ``0 <= u^± <= ū`` so that the effort
``Σ |u_t|_1`` is linear.  Two formulations hold these rows
(:mod:`ltlplan.continuous.formulations`): *condensed* (states eliminated) and
*sparse* (states as variables, ``DYN`` rows).

The rows describe a restriction of what a plan is (segment-safe sets, the
margin; the planner's candidates move between neighbouring cells only), so an
infeasible candidate LP, and every lemma drawn from one, speaks of the
abstraction's candidates: the planner reports no ``unsat`` from them alone
(:mod:`ltlplan.planner.relaxed`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ltlplan.continuous.problem import ContinuousProblem

#: row kinds
DYN, CELL, SEG, CLOSE, BOUND, ARC = 0, 1, 2, 3, 4, 5
#: column kinds
XCOL, UCOL = 0, 1


@dataclass(frozen=True, eq=False)
class Layout:
    """Per-matrix masks that :func:`~ltlplan.continuous.lp.system_bounds` reuses on every solve.

    ``tight`` marks the rows that get the margin (cell, segment and arc rows
    that are real, at tightened steps), ``label_extra`` what a label row of
    a tightened step keeps beyond it (0 elsewhere); ``coord`` is each state column's
    coordinate; ``transposed`` is ``M^T`` (CSR) for ray supports.
    """

    dyn: np.ndarray
    cell: np.ndarray
    seg: np.ndarray
    arc: np.ndarray
    close: np.ndarray
    bound: np.ndarray
    seg_other: np.ndarray
    tight: np.ndarray
    label_extra: np.ndarray
    xs: np.ndarray
    us: np.ndarray
    coord: np.ndarray
    transposed: sp.csr_matrix

    @classmethod
    def of(cls, matrix: sp.csc_matrix, n: int, kind, step, other, real, tight_step, col_kind,
           extra=None) -> "Layout":
        """The masks of a matrix with these row and column descriptions."""
        cell, seg, arc = kind == CELL, kind == SEG, kind == ARC
        xs = col_kind == XCOL
        coord = np.zeros(matrix.shape[1], dtype=int)
        coord[xs] = np.arange(xs.sum()) % n  # state columns come in blocks of n, in order
        tight = (cell | seg | arc) & tight_step[step]
        extra = np.zeros(len(kind)) if extra is None else np.where(tight, extra, 0.0)
        return cls(kind == DYN, cell, seg, arc, kind == CLOSE, kind == BOUND, np.maximum(other, 0),
                   tight & (real > 0), extra, xs, col_kind == UCOL, coord, matrix.T.tocsr())


@dataclass(frozen=True, eq=False)
class CandidateLp:
    """One assembled matrix for a candidate, with what each row and column means.

    Rows: ``kind`` (DYN/CELL/SEG/CLOSE/BOUND/ARC), ``step`` (the constrained
    sample; the transition for DYN; K for CLOSE), ``other`` (the other endpoint
    of a SEG or ARC row, the loop for CLOSE, else -1) and the untightened bounds
    ``lo <= row <= hi``.  Columns: ``col_kind`` (XCOL: a state ``x_t``;
    UCOL: an input ``u^±_t``), ``col_step`` (t), ``col_sign`` (±1 for inputs).
    ``start`` is the first step of the window the matrix was built for (the
    condensed form eliminates states from ``x_start`` on; the sparse form has
    every ``x_t`` and serves any window, ``start = None``).  ``real`` marks the
    rows on real boundaries, ``tight`` the steps 0..K that get the margin, and
    ``layout`` holds the masks derived from all these (built by :meth:`create`).
    """

    cells: tuple[int, ...]
    loop: int | None
    n: int
    m: int
    start: int | None
    matrix: sp.csc_matrix
    kind: np.ndarray
    step: np.ndarray
    other: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    col_kind: np.ndarray
    col_step: np.ndarray
    col_sign: np.ndarray
    recover: object = field(repr=False)  # values -> (states (K+1, n) from x_start on, inputs (K, m))
    real: np.ndarray = field(repr=False)  # per row: its code (ContinuousProblem.real: no margin, margin, label margin)
    tight: np.ndarray = field(repr=False)  # per step 0..K: its rows get the margin
    layout: Layout = field(repr=False)

    @classmethod
    def create(cls, cells, loop, n, m, start, matrix, kind, step, other, lo, hi, col_kind, col_step, col_sign,
               recover, real, tight, extra=None) -> "CandidateLp":
        """The candidate's LP from its matrix and descriptions, with its :class:`Layout` (``extra``: per row,
        what a label row keeps beyond the margin)."""
        layout = Layout.of(matrix, n, kind, step, other, real, tight, col_kind, extra)
        return cls(cells, loop, n, m, start, matrix, kind, step, other, lo, hi, col_kind, col_step, col_sign,
                   recover, real, tight, layout)

    @property
    def K(self) -> int:
        """The bound (number of transitions)."""
        return len(self.cells) - 1

    @property
    def num_cols(self) -> int:
        """The number of columns."""
        return self.matrix.shape[1]


def tight_steps(problem: ContinuousProblem, K: int, loop: int | None) -> np.ndarray:
    """Which steps ``0..K`` get the margin: not 0, not a step whose position the dynamics force; K as its loop step."""
    steps = np.arange(K + 1) > problem.arrays.forced
    if loop is not None:
        steps[K] = steps[loop]
    return steps


def cell_ids(problem: ContinuousProblem, seq, *, who: str, item: str, empty: str) -> tuple[int, ...]:
    """``seq`` as a non-empty tuple of cell ids of ``problem``, or a ValueError in ``who``'s words (``item`` i names cell c)."""
    try:
        ids = tuple(int(c) for c in seq)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{who}: {item}s must be cell ids, got {seq!r}") from exc
    if not ids:
        raise ValueError(f"{who}: {empty}")
    N = problem.num_cells
    for t, c in enumerate(ids):
        if not 0 <= c < N:
            raise ValueError(f"{who}: {item} {t} names cell {c}, but the cells are 0..{N - 1}")
    return ids


def validate_candidate(problem: ContinuousProblem, cells, loop) -> tuple[tuple[int, ...], int | None]:
    """The candidate as ``(cells, loop)``, or an error naming what is wrong with it."""
    cells = cell_ids(problem, cells, who="candidate", item="step", empty="at least one cell (step 0) is needed")
    for t in range(len(cells) - 1):
        i, j = cells[t], cells[t + 1]
        # with the samples only, a move has no rows of its own: any two cells may follow each other
        # (the relaxation of ltlplan.planner.relaxed), though the planner's graph only proposes neighbours
        if i != j and not problem.samples_only and (min(i, j), max(i, j)) not in problem.transitions:
            raise ValueError(f"candidate: step {t} -> {t + 1} moves between cells {i} and {j}, which are not adjacent")
    K = len(cells) - 1
    if loop is not None:
        loop = int(loop)
        if not 0 <= loop < K:
            raise ValueError(f"candidate: loop {loop} must be in 0..{K - 1} (bound {K})")
        if cells[K] != cells[loop]:
            raise ValueError(f"candidate: a lasso needs cells[{K}] == cells[{loop}], got {cells[K]} and {cells[loop]}")
    return cells, loop
