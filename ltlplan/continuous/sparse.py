"""The sparse LP's building blocks: the dynamics rows' nonzeros, and each cell, segment or arc block's, cached.

The sparse formulation (:mod:`ltlplan.continuous.formulations`) has every
``x_t`` as columns: the DYN rows ``x_{t+1} - A x_t - B (u^+_t - u^-_t) = 0``
are fixed triplets per bound K, and a position block's rows over the state
of its step depend on the block's key only, so they are made once per session.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class _Triplets:
    """The nonzeros of a dense matrix as ``row, col, data`` arrays."""

    def __init__(self, M: np.ndarray) -> None:
        self.row, self.col = np.nonzero(M)
        self.data = M[self.row, self.col]


def dynamics_triplets(robot, K: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nonzeros (rows, columns, values) of the sparse LP's DYN rows ``x_{t+1} - A x_t - B (u^+_t - u^-_t) = 0``."""
    n, m = robot.n, robot.m
    nx = n * (K + 1)
    Ac, Bc = _Triplets(robot.A), _Triplets(robot.B)
    ts = np.arange(K)
    eye_r = (ts[:, None] * n + np.arange(n)[None, :]).ravel()
    eye_c = ((ts + 1)[:, None] * n + np.arange(n)[None, :]).ravel()
    a_r = (ts[:, None] * n + Ac.row[None, :]).ravel()
    a_c = (ts[:, None] * n + Ac.col[None, :]).ravel()
    up0 = (nx + m * ts)[:, None]
    um0 = (nx + m * K + m * ts)[:, None]
    b_r = (ts[:, None] * n + Bc.row[None, :]).ravel()
    rows_local = np.concatenate([eye_r, a_r, b_r, b_r])
    cols = np.concatenate([eye_c, a_c, (up0 + Bc.col[None, :]).ravel(), (um0 + Bc.col[None, :]).ravel()])
    values = np.concatenate([np.ones(K * n), np.tile(-Ac.data, K), np.tile(-Bc.data, K), np.tile(Bc.data, K)])
    return rows_local, cols, values


@dataclass(frozen=True, eq=False)
class SparseBlock:
    """A cell, segment or arc block of the sparse LP: its nonzeros over its step's state, bounds, codes, label extra."""

    row: np.ndarray
    col: np.ndarray
    value: np.ndarray
    b: np.ndarray
    real: np.ndarray
    extra: np.ndarray | None


def sparse_block(cache: dict, key: tuple, rows, b_rows, real, extra) -> SparseBlock:
    """The block ``key``'s :class:`SparseBlock` from ``cache`` (keys ``("sparse",) + key``), made there the first time.

    ``rows.matrix()`` is the block's (count, n) operator on its step's state.
    """
    got = cache.get(("sparse",) + key)
    if got is None:
        L = rows.matrix()
        r, c = np.nonzero(L)
        got = cache[("sparse",) + key] = SparseBlock(r, c, L[r, c], np.asarray(b_rows, float),
                                                     np.asarray(real, np.int8), extra)
    return got
