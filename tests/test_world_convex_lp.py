"""The geometry's small LPs (world/convex.py: the Chebyshev centre through HiGHS's core) against scipy's linprog
on random polytopes, and the degenerate answers."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from ltlplan.world.convex import chebyshev_center, from_halfspaces, unit_rows


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(2, 3), st.integers(0, 8))
def test_the_chebyshev_radius_is_linprogs(seed, w, extra):
    rng = np.random.default_rng(seed)
    A = np.vstack([np.eye(w), -np.eye(w), rng.normal(size=(extra, w))])
    b = np.concatenate([rng.uniform(0.1, 2, 2 * w), rng.uniform(-0.5, 2, extra)])
    A, b = unit_rows(A, b)
    ref = linprog(np.r_[np.zeros(w), -1.0], A_ub=np.hstack([A, np.ones((len(A), 1))]), b_ub=b,
                  bounds=[(None, None)] * (w + 1), method="highs")
    got = chebyshev_center(A, b)
    if ref.status != 0 or ref.x[w] < 0:
        assert got is None
        return
    assert got is not None
    centre, radius = got
    assert abs(radius - ref.x[w]) <= 1e-7 * (1 + abs(ref.x[w]))
    assert np.all(A @ centre + radius <= b + 1e-7)  # the ball lies in the polytope


def test_an_empty_set_has_no_centre_and_a_box_its_middle():
    A = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
    assert chebyshev_center(A, np.array([-1.0, -1, 1, 1])) is None  # x <= -1 and x >= 1
    centre, radius = chebyshev_center(A, np.array([3.0, -1, 1, 1]))  # [1, 3] x [-1, 1]
    assert np.allclose(centre, [2, 0]) and abs(radius - 1) < 1e-9
    _, _, V = from_halfspaces(A, np.array([3.0, -1, 1, 1]), 1e-9)
    assert len(V) == 4
