"""Random small LPs with a known verdict, for the LP back ends' tests."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def random_lp(seed: int, feasible: bool, *, rows: int = 12, cols: int = 6):
    """``M x <= hi`` with box columns; a feasible point is planted, or two rows contradict."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(rows, cols))
    x = rng.uniform(-1, 1, size=cols)
    hi = M @ x + rng.uniform(0.1, 1.0, size=rows)
    if not feasible:  # row 1 = -row 0, with right-hand sides that leave no room between them
        M[1] = -M[0]
        hi[1] = -hi[0] - 1.0
    lo = np.full(rows, -np.inf)
    return sp.csc_matrix(M), (lo, hi, np.full(cols, -2.0), np.full(cols, 2.0))
