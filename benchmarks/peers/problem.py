"""The neutral problem and result types shared by the benchmark peers.

A peer solves the reach-avoid mission of a world's robot (the library's
:class:`ltlplan.world.Robot`, read as it is): the discrete-time
linear model ``x_{t+1} = A x_t + B u_t`` with ``|u_t|_inf <= u_max`` (and the
state bounds, if any) from ``x_0``, every sample position ``P x_t`` in the free
space and every segment ``P x_t -> P x_{t+1}`` clear of the obstacles, until the
position enters the goal region.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlplan.world import Robot


def _read_only(a, shape=None) -> np.ndarray:
    arr = np.array(a, dtype=float)
    if shape is not None:
        arr = arr.reshape(shape)
    arr.setflags(write=False)
    return arr


def simulate(robot: Robot, inputs, *, steps_per_input=None) -> np.ndarray:
    """The states ``x_0..x_K`` reached from ``robot.x0`` by ``x_{t+1} = A x_t + B u_t`` under ``inputs`` (K x m).

    With ``steps_per_input`` (length K, positive integers) input ``t`` is held
    for that many steps, and every intermediate state is returned.
    """
    U = np.asarray(inputs, dtype=float).reshape(-1, robot.B.shape[1])
    reps = np.ones(len(U), dtype=int) if steps_per_input is None else np.asarray(steps_per_input, dtype=int)
    X = [robot.x0]
    for u, k in zip(U, reps):
        for _ in range(int(k)):
            X.append(robot.A @ X[-1] + robot.B @ u)
    return np.array(X)


@dataclass(frozen=True, eq=False)
class PeerResult:
    """One peer's answer on one instance.

    ``solved`` means a trajectory was found *and* passed
    :func:`benchmarks.peers.verify.check_reach`; then ``states`` is
    (steps+1, n) and ``inputs`` (steps, m), truncated at the first sample in the
    goal.  ``time_s`` is the wall-clock time of the whole call.  ``info`` holds
    peer-specific details; it always has ``"status"`` (``"solved"``,
    ``"infeasible"``, ``"timeout"``, ``"error"`` when a solver failed without an
    answer, or ``"rejected"`` for a trajectory that failed verification;
    ``info["violation"]`` says why).
    """

    name: str
    solved: bool
    time_s: float
    steps: int | None
    states: np.ndarray | None
    inputs: np.ndarray | None
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("states", "inputs"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _read_only(value))
