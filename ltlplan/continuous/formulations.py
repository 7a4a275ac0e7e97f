"""Two matrices for the same LP (see :mod:`ltlplan.continuous.candidate` for the constraints).

**Condensed** (the default): the states are eliminated,

.. math::

    x_t = A^{t-s} x_s + \\sum_{k=s}^{t-1} A^{t-1-k} B u_k \\qquad (t \\ge s),

so the only columns are the window's first state ``x_s`` (fixed to x̄ when
``s = 0`` uses x0) and the inputs; each cell row at step t becomes
``A_c P A^{t-s} x_s + Σ_k A_c P A^{t-1-k} B u_k <= b_c``.  The LP has
``n + 2 m K`` columns and as many rows as there are cell and segment rows (plus
``n`` per step for finite state bounds, ``n`` for a lasso closure), whatever
the state dimension: the seed's observation that n "only affects the number
of variables" made literal.  The powers ``P A^j B`` are computed once per
candidate.  Conditioning follows ``|A^j|``: fine for the (marginally) stable
models robots have (chains of integrators grow polynomially); for a strongly
unstable A prefer the sparse form.  A matrix serves windows starting at one
``s``; the shift-invariant subsystems that start later get their own.

**Sparse**: every ``x_t`` is a column and ``DYN`` rows
``x_{t+1} - A x_t - B u_t = 0`` tie them; one matrix serves every window.
Its size grows with ``n K``; HiGHS then needs presolve to be fast.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ltlplan.continuous.candidate import ARC, BOUND, CELL, CLOSE, DYN, SEG, UCOL, XCOL, CandidateLp, tight_steps
from ltlplan.continuous.problem import ContinuousProblem
from ltlplan.continuous.session import LpSession
from ltlplan.continuous.sparse import dynamics_triplets, sparse_block


def assemble(session: LpSession, cells: tuple[int, ...], loop: int | None, *, start: int | None) -> CandidateLp:
    """The candidate's matrix in the problem's formulation (``start`` is ignored by the sparse form).

    The condensed form copies its rows from the session's ``row_operators``.
    """
    problem = session.problem
    if problem.formulation == "sparse":
        return assemble_sparse(problem, cells, loop, session.row_operators)
    return assemble_condensed(session, cells, loop, start=start or 0)


@dataclass(frozen=True, eq=False)
class _Rows:
    """A block's row operator on the state, ``W @ base``: its own rows ``W`` over a base many blocks share.

    The base is the position selector ``P`` (cell and segment rows, ``base_key``
    ``("position",)``) or an arc's control point ``C`` (``("arc", a)``), so the
    condensed form computes ``base A^j`` once per run for all the blocks.
    """

    W: np.ndarray
    base_key: tuple
    base: np.ndarray

    def matrix(self) -> np.ndarray:
        """``W @ base`` (r x n)."""
        return self.W @ self.base


def _position_blocks(problem: ContinuousProblem, cells, start: int):
    """``(step, kind, other, key, rows, b_rows, real, extra)`` for every cell, segment and arc block from step ``start`` on.

    ``rows`` (:class:`_Rows`) is the block's row operator on the state of ``step``
    (``A_rows P`` for a sample; ``A_rows C`` for a middle control point ``C x_t`` of the arc),
    ``key`` names it for the per-run caches, ``real`` marks the rows that get
    the margin and ``extra`` is what its label rows keep beyond it
    (:meth:`ContinuousProblem.label_extra`, found once per cell or pair of cells).
    """
    K = len(cells) - 1
    P = np.eye(problem.robot.n)[list(problem.robot.position)]
    extras: dict = {}

    def extra(key, A_rows, real):
        if key not in extras:
            extras[key] = problem.label_extra(A_rows, real)
        return extras[key]

    for t in range(start, K + 1):
        c = cells[t]
        cell = problem.cells[c]
        key = ("cell", c)
        yield t, CELL, -1, key, _Rows(cell.A, ("position",), P), cell.b, problem.real[c], extra(key, cell.A, problem.real[c])
    if problem.samples_only:
        return
    arc = problem.arrays.arc
    for t in range(start, K):
        i, j = cells[t], cells[t + 1]
        if i != j:
            tr = problem.transition(i, j)
            key = ("seg", min(i, j), max(i, j))
            A_rows, b_rows, real = tr.A, tr.b, tr.real
            yield t, SEG, t + 1, key, _Rows(tr.A, ("position",), P), tr.b, tr.real, extra(key, A_rows, real)
            yield t + 1, SEG, t, key, _Rows(tr.A, ("position",), P), tr.b, tr.real, extra(key, A_rows, real)
        else:
            key = ("cell", i)
            A_rows, b_rows, real = problem.cells[i].A, problem.cells[i].b, problem.real[i]
        for a, C in enumerate(arc):  # the arc's middle control points, in the set that holds the move
            yield t, ARC, t + 1, ("arc", a) + key, _Rows(A_rows, ("arc", a), C), b_rows, real, extra(key, A_rows, real)


def _joined(extras: list, counts) -> np.ndarray | None:
    """The blocks' label extras as one row vector (a block's None: zeros), or None when no block has one."""
    if all(e is None for e in extras):
        return None
    return np.concatenate([np.zeros(c) if e is None else e for e, c in zip(extras, counts)])


def _columns(n: int, m: int, K: int, x_steps) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Column metadata: the state blocks at ``x_steps``, then ``u^+_0..u^+_{K-1}``, ``u^-_0..u^-_{K-1}``."""
    xs = np.repeat(np.asarray(x_steps, int), n)
    us = np.repeat(np.arange(K), m)
    kind = np.concatenate([np.full(len(xs), XCOL), np.full(2 * len(us), UCOL)])
    step = np.concatenate([xs, us, us])
    sign = np.concatenate([np.zeros(len(xs)), np.ones(len(us)), -np.ones(len(us))])
    return kind.astype(np.int8), step.astype(np.int64), sign


class _Powers:
    """``base A^j`` and ``base A^j B`` of one operator ``base`` (p x n) on the state, grown on demand.

    ``inputs(d)`` is the contiguous block ``[base A^{d-1} B, …, base A B, base B]``
    over the columns of ``u_s … u_{t-1}`` (``d = t - s``).
    """

    def __init__(self, base: np.ndarray, A: np.ndarray, B: np.ndarray) -> None:
        self.A, self.B = A, B
        self.m = B.shape[1]
        self._state = [base]  # base A^j, j = 0, 1, ...
        self.cap = 0
        self.rev = np.zeros((base.shape[0], 0))  # [base A^{cap-1} B, ..., base B]

    @property
    def L(self) -> np.ndarray:
        """The operator itself (``base A^0``)."""
        return self._state[0]

    def state(self, d: int) -> np.ndarray:
        """``base A^d``."""
        while len(self._state) <= d:
            self._state.append(self._state[-1] @ self.A)
        return self._state[d]

    def inputs(self, d: int) -> np.ndarray:
        """``[base A^{d-1} B, …, base B]``."""
        if d > self.cap:
            cap = max(d, 2 * self.cap, 8)
            self.state(cap)
            self.rev = np.hstack([self._state[j] @ self.B for j in range(cap - 1, -1, -1)])
            self.cap = cap
        return self.rev[:, (self.cap - d) * self.m :]


class _RowPowers:
    """The condensed coefficients of one row operator ``L = W base`` (r x n): ``L A^j`` and ``L A^j B``.

    The row ``L x_t`` of a window starting at s is ``L A^d x_s + Σ_{j<d} L A^j B u_{t-1-j}``
    with ``d = t - s``; it depends only on ``L`` and ``d``, so it is computed once per run
    (candidates at growing bounds share almost all their rows).  The powers are
    ``W (base A^j)``: the base's powers (:class:`_Powers`, p rows: the workspace's
    dimension) are shared by every block over that base, so a block costs an
    r x p product per step instead of an r x n by n x n one.
    """

    def __init__(self, W: np.ndarray, powers: _Powers) -> None:
        self.W, self.powers = W, powers
        self.L = W @ powers.L
        self.m = powers.m
        self._state: list[np.ndarray] = []
        self._cap = 0
        self._rev = np.zeros((W.shape[0], 0))

    def state(self, d: int) -> np.ndarray:
        """``L A^d``."""
        if len(self._state) <= d:
            self.powers.state(d)
            self._state.extend(self.W @ self.powers.state(j) for j in range(len(self._state), d + 1))
        return self._state[d]

    def inputs(self, d: int) -> np.ndarray:
        """``[L A^{d-1} B, …, L B]``."""
        if d > self._cap:
            self.powers.inputs(d)
            self._rev = self.W @ self.powers.rev
            self._cap = self.powers.cap
        return self._rev[:, (self._cap - d) * self.m :]


class _StatePowers:
    """``A^d`` and ``[A^{d-1} B, …, B]`` for the closure rows ``x_K - x_l = 0``, grown on demand.

    The closure needs the state's own powers at two steps per candidate, not
    at every step: :class:`_Powers` over the identity would multiply n x n
    matrices once per step up to twice the horizon (measured: about 1 s at
    n = 100, K = 438).  Here ``A^d`` comes from the nearest smaller power
    already known times binary powers ``A^{2^i}``, and the input block from
    the gains ``A^j B`` (n x m each, one n x n by n x m product per step).
    """

    def __init__(self, A: np.ndarray, B: np.ndarray) -> None:
        self.A, self.B = A, B
        self.m = B.shape[1]
        self._known = {0: np.eye(A.shape[0])}  # d -> A^d
        self._binary = [A]  # A^(2^i)
        self._gains = [B]  # A^j B, j = 0, 1, ...
        self.cap = 0
        self.rev = np.zeros((A.shape[0], 0))  # [A^{cap-1} B, ..., B]

    def state(self, d: int) -> np.ndarray:
        """``A^d``."""
        if d not in self._known:
            base = max(k for k in self._known if k <= d)
            M, rest, i = self._known[base], d - base, 0
            while rest:
                if i == len(self._binary):
                    self._binary.append(self._binary[-1] @ self._binary[-1])
                if rest & 1:
                    M = M @ self._binary[i]
                rest, i = rest >> 1, i + 1
            self._known[d] = M
        return self._known[d]

    def inputs(self, d: int) -> np.ndarray:
        """``[A^{d-1} B, …, B]``."""
        if d > self.cap:
            cap = max(d, 2 * self.cap, 8)
            while len(self._gains) < cap:
                self._gains.append(self.A @ self._gains[-1])
            self.rev = np.hstack(self._gains[cap - 1 :: -1])
            self.cap = cap
        return self.rev[:, (self.cap - d) * self.m :]


def _powers(session: LpSession, key, make_base) -> _Powers:
    """The session's :class:`_Powers` for ``key`` (``make_base()`` builds its operator the first time)."""
    cache = session.row_operators
    ops = cache.get(key)
    if ops is None:
        robot = session.problem.robot
        ops = cache[key] = _Powers(make_base(), robot.A, robot.B)
    return ops


def _row_powers(session: LpSession, key, rows: _Rows) -> _RowPowers:
    """The session's :class:`_RowPowers` for ``key``, over the shared powers of its base."""
    cache = session.row_operators
    ops = cache.get(key)
    if ops is None:
        ops = cache[key] = _RowPowers(rows.W, _powers(session, ("base",) + rows.base_key, lambda: rows.base))
    return ops


def _condensed_blocks(session: LpSession, cells: tuple[int, ...], s: int) -> list[tuple]:
    """The condensed LP's row blocks ``(ops, t, kind, other, lo, hi, real, extra)``: cell and segment rows, then state
    bounds (``extra``: what a label row keeps beyond the margin, None where none does)."""
    problem = session.problem
    arrays, K = problem.arrays, len(cells) - 1
    blocks = []
    for t, k, o, key, rows, b_rows, real, extra in _position_blocks(problem, cells, s):
        ops = _row_powers(session, key, rows)
        blocks.append((ops, t, k, o, None, b_rows, real, extra))  # lo None: -inf
    finite = np.flatnonzero(np.isfinite(arrays.lower) | np.isfinite(arrays.upper))
    if len(finite):
        ops = _powers(session, ("bound",), lambda: np.eye(problem.robot.n)[finite])
        for t in range(s + 1, K + 1):
            blocks.append((ops, t, BOUND, -1, arrays.lower[finite], arrays.upper[finite], np.zeros(len(finite), np.int8),
                           None))
    return blocks


def _condensed_rows(session: LpSession, blocks: list[tuple], counts: list[int], K: int, s: int,
                    loop: int | None) -> np.ndarray:
    """The dense condensed matrix over ``x_s, u^+`` (``u^-`` columns left zero), closure rows last with ``loop``."""
    robot = session.problem.robot
    n, m = robot.n, robot.m
    M = np.zeros((sum(counts), n + 2 * m * K))
    r = 0
    for (ops, t, *_), cnt in zip(blocks, counts):
        d = t - s
        M[r : r + cnt, :n] = ops.state(d)
        if d:
            M[r : r + cnt, n + s * m : n + t * m] = ops.inputs(d)
        r += cnt
    if loop is not None:  # x_K - x_l = 0
        ops = session.row_operators.get(("state",))
        if ops is None:
            ops = session.row_operators[("state",)] = _StatePowers(robot.A, robot.B)
        M[r:, :n] = ops.state(K - s) - ops.state(loop - s)
        M[r:, n + s * m : n + K * m] = ops.inputs(K - s)
        if loop > s:
            M[r:, n + s * m : n + loop * m] -= ops.inputs(loop - s)
    return M


def assemble_condensed(session: LpSession, cells: tuple[int, ...], loop: int | None, *, start: int = 0) -> CandidateLp:
    """The condensed matrix for windows starting at ``start`` (see the module docstring).

    Rows are copied from the session's caches of ``L A^j`` / ``L A^j B`` (:class:`_RowPowers`),
    so a candidate costs one slice assignment per block.
    """
    problem = session.problem
    robot = problem.robot
    n, m, K, s = robot.n, robot.m, len(cells) - 1, start
    blocks = _condensed_blocks(session, cells, s)
    closure = loop is not None and loop >= s
    counts = [ops.L.shape[0] for ops, *_ in blocks] + ([n] if closure else [])
    M = _condensed_rows(session, blocks, counts, K, s, loop if closure else None)
    M[:, n + m * K :] = -M[:, n : n + m * K]
    matrix = sp.csc_matrix(M)
    col_kind, col_step, col_sign = _columns(n, m, K, [s])

    meta = [(t, k, o) for _, t, k, o, *_ in blocks] + ([(K, CLOSE, loop)] if closure else [])
    reps = np.asarray(counts, dtype=np.int64)
    lo = np.full(M.shape[0], -np.inf)
    starts = np.concatenate([[0], np.cumsum(reps)])
    for i, (*_, lo_b, _, _, _) in enumerate(blocks):
        if lo_b is not None:
            lo[starts[i] : starts[i + 1]] = lo_b
    his = [hi_b for *_, hi_b, _, _ in blocks]
    reals = [real for *_, real, _ in blocks]
    extras = [extra for *_, extra in blocks]
    if closure:
        lo[starts[-2] :] = 0.0
        his.append(np.zeros(n))
        reals.append(np.zeros(n, np.int8))
        extras.append(None)

    def column(i: int, dtype) -> np.ndarray:
        return np.repeat(np.asarray([x[i] for x in meta], dtype=dtype), reps) if meta else np.zeros(0, dtype)

    def recover(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = (values[n : n + m * K] - values[n + m * K :]).reshape(K, m)
        X = np.full((K + 1, n), np.nan)
        X[s] = values[:n]
        for t in range(s, K):
            X[t + 1] = robot.A @ X[t] + robot.B @ u[t]
        return X, u

    return CandidateLp.create(
        cells, loop, n, m, s, matrix,
        column(1, np.int8), column(0, np.int64), column(2, np.int64),
        lo, np.concatenate(his).astype(float) if his else np.zeros(0),
        col_kind, col_step, col_sign, recover,
        np.concatenate(reals).astype(np.int8) if reals else np.zeros(0, np.int8), tight_steps(problem, K, loop),
        _joined(extras, counts),
    )


def assemble_sparse(problem: ContinuousProblem, cells: tuple[int, ...], loop: int | None,
                    cache: dict | None = None) -> CandidateLp:
    """The sparse matrix: columns ``x_0..x_K``, ``u^+``, ``u^-``; rows DYN, CELL, SEG, CLOSE.

    A cell, segment or arc block's nonzeros over its step's state, bounds,
    codes and label extra depend on its key only: they are found once per
    ``cache`` (the session's; None: this call's), and a candidate's matrix
    is put together from them by a few concatenations and repeats (no array
    made per block).
    """
    robot = problem.robot
    n, m, K = robot.n, robot.m, len(cells) - 1
    nx = n * (K + 1)
    cache = {} if cache is None else cache
    entries, steps, kinds, others = [], [], [], []
    for t, k, o, key, rows, b_rows, real, extra in _position_blocks(problem, cells, 0):
        entries.append(sparse_block(cache, key, rows, b_rows, real, extra))
        steps.append(t)
        kinds.append(k)
        others.append(o)
    counts = np.array([len(e.b) for e in entries], dtype=np.int64)
    nnz = np.array([len(e.row) for e in entries], dtype=np.int64)
    steps_a = np.asarray(steps, dtype=np.int64)
    parts = []  # per group of rows: (rows, cols, values, kind, step, other, lo, hi, real, extras, block counts)
    if K > 0:
        r, c, v = dynamics_triplets(robot, K)
        parts.append((r, c, v, np.full(K * n, DYN), np.repeat(np.arange(K), n), np.full(K * n, -1),
                      np.zeros(K * n), np.zeros(K * n), np.zeros(K * n, np.int8), [None], [K * n]))
    nrows = K * n
    if entries:
        first_row = nrows + np.concatenate([[0], np.cumsum(counts)[:-1]])
        total = int(counts.sum())
        parts.append((np.concatenate([e.row for e in entries]) + np.repeat(first_row, nnz),
                      np.concatenate([e.col for e in entries]) + np.repeat(n * steps_a, nnz),
                      np.concatenate([e.value for e in entries]),
                      np.repeat(np.asarray(kinds), counts), np.repeat(steps_a, counts),
                      np.repeat(np.asarray(others), counts), np.full(total, -np.inf),
                      np.concatenate([e.b for e in entries]), np.concatenate([e.real for e in entries]),
                      [e.extra for e in entries], counts.tolist()))
        nrows += total
    if loop is not None:
        rows_local = np.concatenate([np.arange(n), np.arange(n)]) + nrows
        cols = np.concatenate([n * K + np.arange(n), n * loop + np.arange(n)])
        parts.append((rows_local, cols, np.concatenate([np.ones(n), -np.ones(n)]), np.full(n, CLOSE), np.full(n, K),
                      np.full(n, loop), np.zeros(n), np.zeros(n), np.zeros(n, np.int8), [None], [n]))
        nrows += n
    ri, ci, vals, kind, step, other, lo, hi, reals = ([p[i] for p in parts] for i in range(9))
    extras = [e for p in parts for e in p[9]]
    counts = [c for p in parts for c in p[10]]

    ncols = nx + 2 * m * K
    matrix = sp.coo_matrix((np.concatenate(vals), (np.concatenate(ri), np.concatenate(ci))), shape=(nrows, ncols)).tocsc()
    col_kind, col_step, col_sign = _columns(n, m, K, range(K + 1))

    def recover(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X = values[:nx].reshape(K + 1, n).copy()
        u = values[nx : nx + m * K] - values[nx + m * K :]
        return X, u.reshape(K, m)

    return CandidateLp.create(
        cells, loop, n, m, None, matrix,
        np.concatenate(kind).astype(np.int8), np.concatenate(step).astype(np.int64),
        np.concatenate(other).astype(np.int64), np.concatenate(lo).astype(float), np.concatenate(hi).astype(float),
        col_kind, col_step, col_sign, recover, np.concatenate(reals).astype(np.int8), tight_steps(problem, K, loop),
        _joined(extras, counts),
    )
