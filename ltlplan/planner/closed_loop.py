"""The closed loop a simulation runs: the plan's nominal, the feedback law, and the word its runs are compared with.

:func:`closed_loop` gathers what every run of
:func:`ltlplan.planner.simulate.simulate` shares: the model, the gain K,
the nominal (z_t, v_t) over the plan and the steps after it
(:func:`nominal_sequence`), and the nominal's labels of the compared
regions — for a robust plan of a formula with one-sided atoms
(:func:`~ltlplan.continuous.robust.label_exemptions`) its tightened
world's word, the one the formula holds on, with the side of each region a
run must keep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlplan.continuous.robust import label_exemptions, tighten
from ltlplan.plans import FREE, Plan
from ltlplan.spec import atoms as spec_atoms
from ltlplan.spec import parse
from ltlplan.verify import geometry_tolerance
from ltlplan.world.paths import PathModel, path_of

MODES = ("uniform", "vertex", "worst")


@dataclass(frozen=True)
class ClosedLoop:
    """What every simulated run shares: the closed loop, the nominal it tracks and the labels it is compared with.

    ``names`` are the compared regions (sorted) and ``nominal`` the nominal's
    labels, a (steps + 1, len(names)) boolean table.  ``keep_in`` /
    ``keep_out`` (len(names)): whether a run must hold a region where the
    nominal's word does / must not hold it where the word does not.
    """

    world: object
    mode: str
    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    K: np.ndarray
    Z: np.ndarray
    V: np.ndarray
    position: tuple[int, ...]
    piece: PathModel
    names: tuple[str, ...]
    nominal: np.ndarray
    keep_in: np.ndarray
    keep_out: np.ndarray

    def checked(self, t: int) -> np.ndarray:
        """Which regions' labels at sample t a run must share with the nominal's word (the one-sided atoms' side)."""
        return np.where(self.nominal[t], self.keep_in, self.keep_out)

    @property
    def robot(self):
        """The world's robot."""
        return self.world.robot

    @property
    def dist(self):
        """The robot's disturbance."""
        return self.world.robot.disturbance

    @property
    def steps(self) -> int:
        """The number of simulated steps (the plan's K and the ones after it)."""
        return len(self.Z) - 1


def nominal_sequence(plan: Plan, *, extra: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The nominal (z_t, v_t) over the plan and ``extra`` more steps (default K) as the module docstring says."""
    Z, V = np.asarray(plan.states, float), np.asarray(plan.inputs, float)
    K = len(Z) - 1
    extra = K if extra is None else extra
    if K == 0 or plan.end == FREE and plan.loop is None:
        return Z, V
    zs, vs = list(Z), list(V)
    for j in range(extra):
        if plan.loop is not None:
            i = plan.loop + j % (K - plan.loop)
            zs.append(Z[i + 1])
            vs.append(V[i])
        else:
            zs.append(Z[K])
            vs.append(V[K - 1])
    return np.array(zs), np.array(vs)


def closed_loop(plan: Plan, world, *, mode: str = "uniform", K=None, atoms=None, formula=None) -> ClosedLoop:
    """The closed loop of ``plan`` in ``world`` (which has a disturbance); ``K``, ``atoms``, ``formula`` as :func:`simulate`'s."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
    robot = world.robot
    dist = robot.disturbance
    if dist is None:
        raise ValueError("the world's robot has no disturbance to simulate")
    if K is None:
        stated = plan.extra.get("robust", {}) if hasattr(plan.extra, "get") else {}
        K = stated.get("K", dist.K) if isinstance(stated, dict) else dist.K
    if formula is None and atoms is None:
        formula = plan.spec  # what the plan promises; ``atoms`` alone asks for those regions on both sides
    if isinstance(formula, str):
        formula = parse(formula)
    if atoms is None and formula is not None:
        atoms = spec_atoms(formula)
    Z, V = nominal_sequence(plan)
    position = tuple(int(i) for i in robot.position)
    P = np.eye(robot.n)[list(position)]
    tol = geometry_tolerance(world)
    names = tuple(sorted(world.regions if atoms is None else set(atoms) & set(world.regions)))  # others never hold
    no_outside, no_inside = label_exemptions(formula, robot)
    told = world
    if (no_outside or no_inside) and "robust" in plan.extra:
        told = tighten(world, names, formula=formula).world or world  # the word the robust plan's formula holds on
    nominal = np.array([[name in told.labels_at(P @ z, tol=tol) for name in names] for z in Z], dtype=bool)
    nominal = nominal.reshape(len(Z), len(names))
    keep_in = np.array([name not in no_inside for name in names], dtype=bool)
    keep_out = np.array([name not in no_outside for name in names], dtype=bool)

    def matrix(M):
        return np.ascontiguousarray(M, dtype=float)

    return ClosedLoop(world, mode, matrix(robot.A), matrix(robot.B), matrix(dist.E), matrix(K), Z, V, position,
                      path_of(robot), names, nominal, keep_in, keep_out)


__all__ = ["MODES", "ClosedLoop", "closed_loop", "nominal_sequence"]
