"""The tube of a tracking controller: exact support-function bounds of the error's reachable sets.

A nominal plan (z, v) tracked by ``u = v + K (x − z)`` under ``x+ = A x + B u + w``
has the error ``e = x − z`` with

    e_{t+1} = A_K e_t + w_t,    A_K = A + B K,    e_0 ∈ E_0,    w_t ∈ W = E·D,

where ``D = [d_lo, d_hi]`` and ``E_0 = [e0_lo, e0_hi]`` are boxes.  The
reachable error set is ``E_t = A_K^t E_0 ⊕ A_K^{t−1} W ⊕ … ⊕ W``, and its support
function in a direction c is, exactly,

    h_t(c) = sup_{e ∈ E_t} cᵀe = h_{E_0}((A_K^t)ᵀc) + Σ_{s<t} h_W((A_K^s)ᵀc),

with the boxes' closed form ``h_{[lo,hi]}(y) = Σ_i max(lo_i y_i, hi_i y_i)``
(the centre's term plus ``|y|·`` the half-width) and ``h_W(y) = h_D(Eᵀy)``
(:meth:`ErrorSystem.support`; the worst disturbance sequence for c and t is
the vertex ``d_s`` that attains ``h_D(Eᵀ(A_K^{t−1−s})ᵀc)``, so the bound is
tight).

**All t at once** (:meth:`ErrorSystem.support_bound`): the tube of an infinite
run (a lasso repeats its loop forever; a plan that ends holds still forever)
needs ``sup_{t ≥ 0} h_t(c)``, an outer bound of the minimal robust positively
invariant set seen from c (Raković, Kerrigan, Kouramas, Mayne, IEEE TAC 2005:
a finite Minkowski sum plus a shrinking tail).  Take the first T with
``α = ‖A_K^T‖₂ ≤`` :data:`TAIL_ALPHA` (A_K Schur stable makes ``‖A_K^T‖ → 0``).
For t ≥ T, write s = jT + r (0 ≤ r < T): ``‖A_K^s‖ ≤ α^j ‖A_K^r‖``, so with
``S = Σ_{r<T} ‖A_K^r‖₂``, ``G = max_{r<T} ‖A_K^r‖₂``, ``ρ_W = max_{w∈W} ‖w‖₂ ≤ ‖E‖₂ ‖max(|d_lo|, |d_hi|)‖₂``
and ``ρ_0`` the same for E_0,

    h_t(c) ≤ Σ_{s<T} h_W((A_K^s)ᵀc) + ‖c‖₂ (ρ_W S α / (1 − α) + ρ_0 G α)     for all t ≥ T,

since ``|h_W(y)| ≤ ρ_W ‖y‖₂`` bounds every term of the tail ``Σ_{T≤s<t}`` and
``|h_{E_0}((A_K^t)ᵀc)| ≤ ρ_0 ‖c‖ α G``.  The bound is then the larger of that
and the exact ``max_{t<T} h_t(c)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

#: The tail of the all-time bound starts at the first T with ‖A_K^T‖₂ at most this.
TAIL_ALPHA = 0.05
#: The most steps the all-time bound looks for that T (a slower A_K is refused).
MAX_TAIL_STEPS = 100_000


def _frozen(a: Any) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


def box_support(lo: np.ndarray, hi: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """``h_{[lo,hi]}(y) = Σ_i max(lo_i y_i, hi_i y_i)`` for each row y of Y."""
    Y = np.atleast_2d(Y)
    return np.sum(np.maximum(Y * lo, Y * hi), axis=1)


def box_radius(lo: np.ndarray, hi: np.ndarray) -> float:
    """``max_{d ∈ [lo,hi]} ‖d‖₂ = ‖max(|lo|, |hi|)‖₂``."""
    return float(np.linalg.norm(np.maximum(np.abs(lo), np.abs(hi))))


@dataclass(frozen=True, eq=False)
class ErrorSystem:
    """``e+ = A_K e + E d``, ``d ∈ [d_lo, d_hi]``, ``e_0 ∈ [e0_lo, e0_hi]`` (see the module docstring)."""

    A_K: np.ndarray
    E: np.ndarray
    d_lo: np.ndarray
    d_hi: np.ndarray
    e0_lo: np.ndarray
    e0_hi: np.ndarray

    def __post_init__(self) -> None:
        for name in ("A_K", "E", "d_lo", "d_hi", "e0_lo", "e0_hi"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @classmethod
    def of(cls, A, B, disturbance) -> "ErrorSystem":
        """The error system of a robot's (A, B) and its :class:`~ltlplan.world.disturbance.Disturbance`."""
        A_K = np.asarray(A, float) + np.asarray(B, float) @ disturbance.K
        return cls(A_K, disturbance.E, disturbance.lo, disturbance.hi, disturbance.x0_lo, disturbance.x0_hi)

    @property
    def n(self) -> int:
        return self.A_K.shape[0]

    def w_support(self, Y: np.ndarray) -> np.ndarray:
        """``h_W(y) = h_D(Eᵀy)`` for each row y of Y."""
        return box_support(self.d_lo, self.d_hi, np.atleast_2d(Y) @ self.E)

    def support(self, C, steps: int) -> np.ndarray:
        """The exact ``h_t(c)`` for each row c of C and t = 0..steps: an array (rows, steps + 1)."""
        M = np.atleast_2d(np.asarray(C, float)).copy()  # the rows of C A_K^t
        out = np.empty((len(M), steps + 1))
        acc = np.zeros(len(M))
        for t in range(steps + 1):
            out[:, t] = box_support(self.e0_lo, self.e0_hi, M) + acc
            acc = acc + self.w_support(M)
            M = M @ self.A_K
        return out

    def tail_steps(self) -> tuple[int, float]:
        """The first ``T >= 1`` with ``α = ‖A_K^T‖₂ <= TAIL_ALPHA``, and that α; ValueError when none within the limit."""
        return self._tail[:2]

    @cached_property
    def _tail(self) -> tuple[int, float, float]:
        """``(T, α, ‖c‖``'s factor of the tail``)`` of :meth:`support_bound`, found once per system."""
        T, alpha = self._first_tail()
        norms, P = [], np.eye(self.n)
        for _ in range(T):
            norms.append(float(np.linalg.norm(P, 2)))
            P = P @ self.A_K
        S, G = sum(norms), max(norms)
        rho_w = float(np.linalg.norm(self.E, 2)) * box_radius(self.d_lo, self.d_hi)
        rho_0 = box_radius(self.e0_lo, self.e0_hi)
        return T, alpha, rho_w * S * alpha / (1 - alpha) + rho_0 * G * alpha

    def _first_tail(self) -> tuple[int, float]:
        """:meth:`tail_steps`, computed."""
        P = self.A_K.copy()
        for T in range(1, MAX_TAIL_STEPS + 1):
            alpha = float(np.linalg.norm(P, 2))
            if alpha <= TAIL_ALPHA:
                return T, alpha
            if not np.isfinite(alpha):
                break
            P = P @ self.A_K
        raise ValueError(f"the closed loop A + B K converges too slowly: ‖(A + B K)^T‖₂ > {TAIL_ALPHA} for every "
                         f"T <= {MAX_TAIL_STEPS}")

    def support_bound(self, C) -> np.ndarray:
        """An outer bound of ``sup_{t >= 0} h_t(c)`` for each row c of C (the module docstring's bound)."""
        C = np.atleast_2d(np.asarray(C, float))
        T, _, factor = self._tail
        exact = self.support(C, T)  # t = 0..T; column T is Σ_{s<T} h_W + the E_0 term at T
        sum_w = exact[:, T] - box_support(self.e0_lo, self.e0_hi, C @ np.linalg.matrix_power(self.A_K, T))
        tail = sum_w + np.linalg.norm(C, axis=1) * factor
        return np.maximum(exact[:, :T].max(axis=1), tail)


def symmetric_half_widths(values_pos: np.ndarray, values_neg: np.ndarray) -> np.ndarray:
    """The half-widths of the smallest box centred at 0 holding ``[−h(−c), h(c)]``: ``max(h(c), h(−c), 0)``."""
    return np.maximum(np.maximum(values_pos, values_neg), 0.0)


__all__ = ["ErrorSystem", "MAX_TAIL_STEPS", "TAIL_ALPHA", "box_radius", "box_support", "symmetric_half_widths"]
