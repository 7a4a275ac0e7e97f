"""The robot model CON-PLAN plans for: a discrete-time, input-bounded linear system.

.. math::

    x_{t+1} = A x_t + B u_t,\\qquad \\|u_t\\|_\\infty \\le \\bar u,\\qquad
    x_0 = \\bar x,\\qquad \\ell \\le x_t \\le h \\ (\\text{optional state bounds}),

with the workspace position ``p_t = P x_t`` the coordinates ``position`` of the
state (the seed's :math:`h_{\\mathcal X \\to \\mathcal W}`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np



def _readonly(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Dynamics:
    """``x+ = A x + B u`` with ``|u|_inf <= u_max``, start ``x0`` and optional ``state_bounds`` (n x 2, ±inf allowed).

    Arrays are copied and made read-only.  Any object with the attributes
    ``A, B, position, x0, u_max, state_bounds`` (such as ``ltlplan.world.Robot``)
    converts with :meth:`from_robot`.
    """

    A: np.ndarray
    B: np.ndarray
    position: tuple[int, ...]
    x0: np.ndarray
    u_max: float
    state_bounds: np.ndarray | None = None
    #: The middle Bézier control points of the path between samples, ``b = C x_t`` (empty: the chord);
    #: see :mod:`ltlplan.world.paths`.
    arc: tuple[np.ndarray, ...] = ()

    def __post_init__(self) -> None:
        A, B, x0 = _readonly(self.A), _readonly(self.B), _readonly(self.x0)
        if B.ndim == 1:
            B = _readonly(B.reshape(-1, 1))
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise ValueError(f"dynamics: A must be a square matrix, got shape {A.shape}")
        n = A.shape[0]
        if B.ndim != 2 or B.shape[0] != n:
            raise ValueError(f"dynamics: B must have {n} rows like A, got shape {B.shape}")
        if x0.shape != (n,):
            raise ValueError(f"dynamics: x0 must have {n} entries, got shape {x0.shape}")
        position = tuple(int(i) for i in self.position)
        if not position or len(set(position)) != len(position) or not all(0 <= i < n for i in position):
            raise ValueError(f"dynamics: position {position} must be distinct state indices in 0..{n - 1}")
        u_max = float(self.u_max)
        if not (np.isfinite(u_max) and u_max > 0):
            raise ValueError(f"dynamics: u_max must be a positive number, got {self.u_max!r}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(x0))):
            raise ValueError("dynamics: A, B and x0 must be finite")
        bounds = None
        if self.state_bounds is not None:
            bounds = _readonly(self.state_bounds)
            if bounds.shape != (n, 2) or np.any(np.isnan(bounds)) or np.any(bounds[:, 0] > bounds[:, 1]):
                raise ValueError(f"dynamics: state_bounds must be {n} pairs [lo, hi] with lo <= hi")
            if np.all(np.isinf(bounds)):
                bounds = None  # no bound at all: the same as none, and cheaper
        arc = tuple(_readonly(C) for C in self.arc)
        for C in arc:
            if C.shape != (len(position), n):
                raise ValueError(f"dynamics: an arc control-point map must be {len(position)} x {n}, got {C.shape}")
        for name, value in (("A", A), ("B", B), ("x0", x0), ("position", position), ("u_max", u_max), ("state_bounds", bounds),
                            ("arc", arc)):
            object.__setattr__(self, name, value)

    @classmethod
    def from_robot(cls, robot) -> "Dynamics":
        """The dynamics of any object with ``A, B, position, x0, u_max`` (and optionally ``state_bounds``)."""
        from ltlplan.world.paths import path_of

        if isinstance(robot, cls):
            return robot
        return cls(
            A=robot.A,
            B=robot.B,
            position=tuple(robot.position),
            x0=robot.x0,
            u_max=robot.u_max,
            state_bounds=getattr(robot, "state_bounds", None),
            arc=path_of(robot).middle,
        )

    @property
    def n(self) -> int:
        """The state dimension."""
        return self.A.shape[0]

    @property
    def m(self) -> int:
        """The input dimension."""
        return self.B.shape[1]

    @property
    def w(self) -> int:
        """The workspace dimension (number of position coordinates)."""
        return len(self.position)

    @property
    def lower(self) -> np.ndarray:
        """Per-state lower bounds (``-inf`` where unbounded)."""
        return self.state_bounds[:, 0] if self.state_bounds is not None else np.full(self.n, -np.inf)

    @property
    def upper(self) -> np.ndarray:
        """Per-state upper bounds (``+inf`` where unbounded)."""
        return self.state_bounds[:, 1] if self.state_bounds is not None else np.full(self.n, np.inf)

    @property
    def forced_steps(self) -> int:
        """The last step whose position the inputs cannot change (0: only x0's).

        ``P x_t = P A^t x̄ + Σ_{k<t} P A^{t-1-k} B u_k`` is input-independent iff
        ``P A^j B = 0`` for every ``j < t``: for stlpy's lagged double integrator
        (``P B = 0``) the position of step 1 is forced to ``p_0 + v_0``.
        """
        P = np.zeros((self.w, self.n))
        P[np.arange(self.w), list(self.position)] = 1.0
        M = P
        for j in range(self.n):  # by Cayley-Hamilton, P A^j B = 0 for j < n implies it for every j
            if np.any(np.abs(M @ self.B) > 0.0):
                return j
            M = M @ self.A
        return 2**62  # the position never depends on the inputs: every step is forced

    @property
    def x0_position(self) -> np.ndarray:
        """The workspace position of the start state, ``P x0``."""
        return self.x0[list(self.position)]


def reachable_box(dyn: Dynamics, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """A box containing every state reachable from ``x0`` in at most ``horizon`` steps.

    .. math::

        x_t = A^t \\bar x + \\sum_{k<t} A^{t-1-k} B u_k
        \\;\\Rightarrow\\;
        |x_t - A^t \\bar x| \\le \\bar u \\sum_{j<t} |A^j B|\\,\\mathbf 1

    (entrywise absolute values), united over ``t = 0..horizon`` and intersected
    with the state bounds (which only shrink the true reachable set further).
    """
    center = dyn.x0.copy()
    radius = np.zeros(dyn.n)
    power_B = dyn.B.copy()  # A^j B
    lo, hi = center.copy(), center.copy()
    for _ in range(horizon):
        center = dyn.A @ center
        radius = radius + dyn.u_max * np.abs(power_B).sum(axis=1)
        power_B = dyn.A @ power_B
        lo = np.minimum(lo, center - radius)
        hi = np.maximum(hi, center + radius)
    return np.maximum(lo, dyn.lower), np.minimum(hi, dyn.upper)
