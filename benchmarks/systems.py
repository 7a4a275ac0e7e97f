"""Random controllable linear robots for the seed's Fig. 4 (time against the state dimension n).

A random system with ``n >= 4`` states, ``m = 2`` inputs and step ``dt`` is

.. math::

    x = \\begin{bmatrix} p \\\\ z \\end{bmatrix},\\quad
    A = \\begin{bmatrix} I_2 & dt\\,C \\\\ 0 & F \\end{bmatrix},\\quad
    B = \\begin{bmatrix} \\tfrac{dt^2}{2} I_2 \\\\ dt\\,G \\end{bmatrix},

so the first two states are the position ``p`` and the velocity is the output
``v = C z`` of a hidden internal state ``z`` of dimension ``r = n - 2``:

* ``F = Q Λ Qᵀ`` with ``Q`` a Haar-random orthogonal matrix and ``Λ`` block
  diagonal: 2 x 2 blocks ``ρ_i R(θ_i)`` (``R`` a rotation, ``ρ_i ~ U[ρ_min, 1]``,
  ``θ_i ~ U[0, θ_max]``) and, for odd r, one 1 x 1 block ``ρ ~ U[ρ_min, 1]``.
  F is normal, so ``||F^k||_2 = max_i ρ_i^k <= 1`` for every k: stable or
  marginally stable with no transient growth — the internal state stays
  bounded under bounded inputs for a bounded time, as a physical robot's does;
* ``C`` is two orthonormal rows (the first two rows of another Haar-random
  orthogonal matrix), so ``|v| <= |z|``;
* ``G = Cᵀ + (I - CᵀC) N``, ``N`` Gaussian with variance ``1/r``: ``C G = I``,
  so an input acts on the velocity in the first step exactly as on a double
  integrator's, while the component ``(I - CᵀC) N`` excites the hidden modes,
  whose motion then feeds back into the velocity through ``C F``.

The position is thus driven only through the other states, and the planar
double integrator is the member with ``F = I``, ``C = [I 0]``, ``N = 0``.
A draw is kept only if it is controllable (:func:`controllability_rank` = n,
generic for this family); otherwise the next draw of the same stream is taken.
Every draw is a function of ``(seed, n)`` alone (``numpy.random.SeedSequence``).
"""

from __future__ import annotations

import math

import numpy as np

#: Inputs of every random system (the planar position's acceleration-like inputs).
INPUTS = 2
#: Smallest modulus of an eigenvalue of the internal block F.
RHO_MIN = 0.9
#: Largest rotation angle (radians) per step of a 2 x 2 block of F.
THETA_MAX = math.pi / 4
#: Draws tried before giving up on finding a controllable system.
MAX_DRAWS = 20


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def haar_orthogonal(k: int, rng: np.random.Generator) -> np.ndarray:
    """A Haar-distributed random orthogonal k x k matrix (QR of a Gaussian, signs fixed by R's diagonal)."""
    q, r = np.linalg.qr(rng.standard_normal((k, k)))
    # Without the sign correction QR's output is not Haar (it is biased by the sign convention).
    return q * np.where(np.diag(r) < 0, -1.0, 1.0)


def _internal_block(r: int, rng: np.random.Generator) -> np.ndarray:
    """``F = Q Λ Qᵀ`` with the eigenvalue moduli in [RHO_MIN, 1] (see the module docstring)."""
    lam = np.zeros((r, r))
    for i in range(0, r - 1, 2):
        rho, theta = rng.uniform(RHO_MIN, 1.0), rng.uniform(0.0, THETA_MAX)
        c, s = math.cos(theta), math.sin(theta)
        lam[i : i + 2, i : i + 2] = rho * np.array([[c, -s], [s, c]])
    if r % 2:
        lam[r - 1, r - 1] = rng.uniform(RHO_MIN, 1.0)
    q = haar_orthogonal(r, rng)
    return q @ lam @ q.T


def _draw(n: int, dt: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    r = n - 2
    F = _internal_block(r, rng)
    C = haar_orthogonal(r, rng)[:INPUTS]
    N = rng.standard_normal((r, INPUTS)) / math.sqrt(r)
    G = C.T + (np.eye(r) - C.T @ C) @ N
    A = np.block([[np.eye(2), dt * C], [np.zeros((r, 2)), F]])
    B = np.vstack([0.5 * dt * dt * np.eye(2), dt * G])
    return A, B


def random_system(n: int, *, seed: int, dt: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A random controllable ``(A, B)`` with ``n >= 4`` states, 2 inputs, positions ``x[0], x[1]``.

    Returns read-only arrays; the same ``(n, seed, dt)`` always gives the same matrices.
    """
    if int(n) != n or n < 4:
        raise ValueError(f"n must be an integer >= 4 (2 positions and at least 2 internal states), got {n!r}")
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt!r}")
    n = int(n)
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), n]))
    for _ in range(MAX_DRAWS):
        A, B = _draw(n, float(dt), rng)
        if controllability_rank(A, B) == n:
            return _read_only(A), _read_only(B)
    raise RuntimeError(f"no controllable draw in {MAX_DRAWS} attempts for n={n}, seed={seed}")  # pragma: no cover


def controllability_rank(A, B, *, tol: float | None = None) -> int:
    """The dimension of the controllable subspace of ``(A, B)``, by the orthogonal staircase algorithm.

    Equal to the rank of the Kalman matrix ``[B, AB, ..., A^{n-1} B]`` but
    computed without forming its powers (whose columns become numerically
    dependent long before n = 50): at each stage an SVD splits the remaining
    coordinates into the part the current input matrix reaches (rank ρ) and
    the rest, and the coupling block ``A_21`` of the rotated ``A`` is the next
    stage's input matrix.  Every step is an orthogonal transformation, so the
    result is backward stable (Van Dooren, 1981).  ``tol`` is the singular
    value threshold, by default ``sqrt(eps) · max(||A||, ||B||, 1)``: rounding
    in the transformation of an uncontrollable system leaves a coupling of
    about ``eps ||A||`` divided by the smallest singular value already kept,
    which a threshold at machine precision would take for a reachable
    direction.  (Every random system of :func:`random_system` checked for
    n <= 100 keeps singular values above 1e-2, far from either side.)
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[0]
    if A.shape != (n, n) or B.ndim != 2 or B.shape[0] != n:
        raise ValueError(f"A must be square and B have as many rows; got {A.shape} and {B.shape}")
    if tol is None:
        scale = max(np.linalg.norm(A, 2) if n else 0.0, np.linalg.norm(B, 2) if B.size else 0.0, 1.0)
        tol = math.sqrt(np.finfo(float).eps) * scale
    reached = 0
    a, b = A, B
    while a.shape[0] and b.size:
        u, s, _ = np.linalg.svd(b)
        rho = int(np.sum(s > tol))
        if rho == 0:
            break
        reached += rho
        # In the basis u the first rho coordinates are reached now; A's block from
        # them into the rest is what the next stage can reach.
        a = u.T @ a @ u
        b = a[rho:, :rho]
        a = a[rho:, rho:]
    return reached


def is_controllable(A, B, *, tol: float | None = None) -> bool:
    """Whether ``(A, B)`` is controllable: :func:`controllability_rank` equals the state dimension."""
    return controllability_rank(A, B, tol=tol) == np.asarray(A).shape[0]


def random_robot(n: int, *, seed: int, dt: float = 1.0, u_max: float = 1.0, p0=(2.0, 2.0)) -> dict:
    """The world-file ``robot`` of :func:`random_system`: a custom model at rest at ``p0``."""
    A, B = random_system(n, seed=seed, dt=dt)
    x0 = [float(p0[0]), float(p0[1])] + [0.0] * (n - 2)
    return {"A": A.tolist(), "B": B.tolist(), "position": [0, 1], "dt": float(dt), "x0": x0, "u_max": float(u_max)}
