"""The robot CON-PLAN plans for, and the arrays the LP layer derives from it.

The robot is :class:`ltlplan.world.Robot`, the one linear-system type of the
library (validated once, where it is built):

.. math::

    x_{t+1} = A x_t + B u_t,\\qquad \\|u_t\\|_\\infty \\le \\bar u,\\qquad
    x_0 = \\bar x,\\qquad \\ell \\le x_t \\le h \\ (\\text{optional state bounds}),

with the workspace position ``p_t = P x_t`` the coordinates ``position`` of the
state (the seed's :math:`h_{\\mathcal X \\to \\mathcal W}`).  :class:`LpArrays`
holds what the LP rows need beyond the robot's own fields (per-state bounds
with ±inf, the arcs' control-point maps, the forced steps); it is computed
from a robot and is not a second robot: it has no A, B or x0 of its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlplan.world.models import Robot
from ltlplan.world.paths import path_of


def as_robot(robot) -> Robot:
    """``robot`` itself if it is a :class:`~ltlplan.world.Robot`, else a Robot built from its attributes.

    Any object with ``A, B, position, x0, u_max`` (and optionally
    ``state_bounds``, ``dt``, ``model``) converts; the Robot validates it.
    """
    if isinstance(robot, Robot):
        return robot
    B = np.asarray(robot.B, dtype=float)
    return Robot(
        A=np.asarray(robot.A, dtype=float),
        B=B.reshape(-1, 1) if B.ndim == 1 else B,  # a single input may come as a vector
        position=tuple(robot.position),
        x0=np.asarray(robot.x0, dtype=float),
        u_max=robot.u_max,
        state_bounds=getattr(robot, "state_bounds", None),
        dt=getattr(robot, "dt", None),
        model=getattr(robot, "model", "custom"),
    )


def forced_steps(robot: Robot) -> int:
    """The last step whose position the inputs cannot change (0: only x0's).

    ``P x_t = P A^t x̄ + Σ_{k<t} P A^{t-1-k} B u_k`` is input-independent iff
    ``P A^j B = 0`` for every ``j < t``: for stlpy's lagged double integrator
    (``P B = 0``) the position of step 1 is forced to ``p_0 + v_0``.
    """
    M = position_selector(robot)
    for j in range(robot.n):  # by Cayley-Hamilton, P A^j B = 0 for j < n implies it for every j
        if np.any(np.abs(M @ robot.B) > 0.0):
            return j
        M = M @ robot.A
    return 2**62  # the position never depends on the inputs: every step is forced


def controllability_index(A, B) -> int:
    """The controllability index μ of ``(A, B)``: the fewest steps T in which ``[B, AB, …, A^{T-1} B]`` reaches its rank.

    By the orthogonal staircase (Van Dooren, 1981): an SVD of the current input
    matrix splits the remaining coordinates into the ρ_k it reaches at stage k
    and the rest; the coupling block of the rotated A is the next stage's input
    matrix.  μ is the number of stages with ρ_k > 0.  Every stage is an
    orthogonal change of coordinates, so the ranks are backward stable where
    the Kalman matrix's columns (powers of A) are numerically dependent long
    before n = 50.  Singular values at most ``sqrt(eps) · max(‖A‖, ‖B‖, 1)``
    count as zero.  The planar double integrator has μ = 2, a single
    integrator μ = 1, a system with n states and m inputs μ >= n / m.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    scale = max(np.linalg.norm(A, 2) if A.size else 0.0, np.linalg.norm(B, 2) if B.size else 0.0, 1.0)
    tol = float(np.sqrt(np.finfo(float).eps)) * scale
    stages, a, b = 0, A, B
    while a.shape[0] and b.size:
        u, s, _ = np.linalg.svd(b)
        rho = int(np.sum(s > tol))
        if rho == 0:
            break
        stages += 1
        a = u.T @ a @ u  # the first rho coordinates are reached at this stage
        b, a = a[rho:, :rho], a[rho:, rho:]
    return stages


def position_selector(robot: Robot) -> np.ndarray:
    """``P`` (w x n): the 0/1 matrix with ``P x`` the workspace position of the state ``x``."""
    P = np.zeros((len(robot.position), robot.n))
    P[np.arange(len(robot.position)), list(robot.position)] = 1.0
    return P


def _readonly(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class LpArrays:
    """What the LP rows need from a robot beyond its fields: built by :meth:`of`, never validated again.

    ``lower`` / ``upper``: per-state bounds (``∓inf`` where unbounded);
    ``arc``: the middle Bézier
    control-point maps of the path between samples, ``b = C x_t`` (empty: the
    chord; see :mod:`ltlplan.world.paths`); ``forced``: :func:`forced_steps`;
    ``index``: :func:`controllability_index` (computed once: its SVDs cost
    tens of milliseconds at n = 100, and the timing search asks for it with
    every first guess).
    """

    lower: np.ndarray
    upper: np.ndarray
    arc: tuple[np.ndarray, ...]
    forced: int
    index: int

    @classmethod
    def of(cls, robot: Robot) -> "LpArrays":
        """The arrays of ``robot``."""
        n = robot.n
        if robot.state_bounds is None:
            lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
        else:
            lower, upper = robot.state_bounds[:, 0], robot.state_bounds[:, 1]
        return cls(_readonly(lower), _readonly(upper), tuple(_readonly(C) for C in path_of(robot).middle),
                   forced_steps(robot), controllability_index(robot.A, robot.B))
