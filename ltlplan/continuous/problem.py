"""The CON-PLAN problem: dynamics, cells, segment-safe transitions and options, built once per run."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

import numpy as np
from scipy.spatial import cKDTree

from ltlplan.abstraction.cells import Cell
from ltlplan.abstraction.graph import CellGraph
from ltlplan.continuous.contact import contact_rows
from ltlplan.continuous.dynamics import LpArrays, as_robot
from ltlplan.continuous.transitions import Transition, matched_rows, transition_table
from ltlplan.errors import warn
from ltlplan.world.faces import face_measures as convex_face_measures
from ltlplan.world.models import Robot

OBJECTIVES = ("effort", "feasibility")
FORMULATIONS = ("condensed", "sparse")

#: The codes of ``ContinuousProblem.real``: a row that keeps no margin, the margin, at least the label margin.
FREE_ROW, REAL_ROW, LABEL_ROW = 0, 1, 2


@dataclass(frozen=True)
class LabelMargin:
    """What a robust plan's samples and pieces keep from the faces where labels change.

    Along a face with unit normal a the margin is the support of the box of
    half-widths ``widths``: ``h(a) = Σ_i |a_i| widths_i`` (at most
    ``‖widths‖₂``).  ``outside``: only the side of a face outside a region
    keeps it (:func:`label_rows`).  ``no_outside`` / ``no_inside``: atoms
    whose region keeps no margin on its outside / inside side (an X-free
    formula monotone in them: :func:`ltlplan.continuous.robust.label_exemptions`).
    """

    widths: tuple[float, ...]
    outside: bool = False
    no_outside: frozenset[str] = frozenset()
    no_inside: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        widths = tuple(float(w) for w in self.widths)
        if not widths or not all(np.isfinite(w) and w >= 0 for w in widths):
            raise ValueError(f"label margin widths must be non-negative numbers, not {self.widths!r}")
        object.__setattr__(self, "widths", widths)
        object.__setattr__(self, "no_outside", frozenset(self.no_outside))
        object.__setattr__(self, "no_inside", frozenset(self.no_inside))

    def keeps(self, atom: str, *, inside: bool) -> bool:
        """Whether the side of a face of ``atom``'s region inside it (``inside``) or outside it keeps the margin."""
        if inside:
            return not self.outside and atom not in self.no_inside
        return atom not in self.no_outside

    def along(self, A: np.ndarray) -> np.ndarray:
        """The margin of each row of ``A`` (position coordinates; rows normalised here)."""
        A = np.atleast_2d(np.asarray(A, float))
        norms = np.linalg.norm(A, axis=1)
        return np.abs(A) @ np.asarray(self.widths) / np.where(norms > 0, norms, 1.0)


#: The default margin, relative to the workspace's coordinate magnitude (see :func:`default_margin`).
RELATIVE_MARGIN = 1e-6
#: Up to this state dimension the sparse formulation is the faster one in the planner loop.
#: Measured (docs/design-continuous.md, "Where the time goes"): at n = 4 (mazes, double
#: integrator and unicycle) sparse takes 40% less LP time; at n = 10, 20, 50 condensed wins 2.7-25x.
SPARSE_MAX_N = 4


def formulation_for(n: int) -> str:
    """The formulation the planner uses for a state of dimension ``n`` (see :data:`SPARSE_MAX_N`)."""
    return "sparse" if n <= SPARSE_MAX_N else "condensed"


#: Rows of adjacent cells are matched as one hyperplane up to this (unit-norm rows, scaled offsets).
ROW_MATCH_TOLERANCE = 1e-8


def default_margin(cells: Iterable[Cell]) -> float:
    """``δ = 1e-6 · max(1, max |vertex coordinate|)``.

    Why: HiGHS accepts a solution whose rows are violated by up to its primal
    feasibility tolerance, 1e-7 (absolute, on unit-norm rows, after unscaling),
    and double rounding of coordinates of magnitude ``s`` is about ``1e-16 s``.
    Tightening every sample row by ``δ`` (at least 10x the solver's tolerance,
    and relative to the coordinates' magnitude) makes a returned sample satisfy
    the *exact* cell ``A p <= b`` with room to spare, so exact-geometry
    verification and label computation on the closed regions agree with the
    cells.  It is 1 micrometre in a 1 m world and 30 µm in a 30 m one:
    negligible motion, far above rounding.
    """
    scale = max((float(np.max(np.abs(c.vertices))) for c in cells if c.vertices.size), default=1.0)
    return RELATIVE_MARGIN * max(1.0, scale)


def _edges_of(adjacency) -> list[tuple[int, int]]:
    """The edge pairs ``(i, j)`` of ``adjacency``, or an error saying what it should be."""
    try:
        return [(int(i), int(j)) for i, j in adjacency]
    except (TypeError, ValueError) as exc:
        raise ValueError("adjacency must be an iterable of cell pairs (i, j)") from exc


@dataclass(frozen=True, eq=False)
class ContinuousProblem:
    """Everything CON-PLAN needs about one run: built once, immutable, then every LP is assembled from it.

    ``robot`` is the :class:`~ltlplan.world.Robot` and ``arrays`` what the LP
    rows derive from it (:class:`~ltlplan.continuous.dynamics.LpArrays`).
    ``cells[i]`` is the cell with id i; ``transitions[(i, j)]`` (i < j) holds the
    segment-safe rows ``Q_ij`` of each pair of cells sharing a hyperplane (see
    :mod:`ltlplan.continuous.transitions`).  Options: ``samples_only`` (the
    seed's semantics: cells at the samples only, no segment constraints),
    ``margin`` (δ: every sample row for steps t >= 1 is tightened to
    ``A p <= b - δ``), ``objective`` (``"effort"``: minimise ``Σ_t |u_t|_1``;
    ``"feasibility"``: none) and ``formulation`` (``"condensed"``: states
    eliminated; ``"sparse"``: states as variables; see
    :mod:`ltlplan.continuous.formulations`).  The LPs are solved with HiGHS
    (:mod:`ltlplan.continuous.backends`).

    What changes while a run solves (deadline, LP counts, caches) is not here:
    it is the run's :class:`~ltlplan.continuous.session.LpSession`.
    """

    robot: Robot
    arrays: LpArrays
    cells: tuple[Cell, ...]
    transitions: Mapping[tuple[int, int], Transition]
    #: ``real[i][k]``: what row k of cell i keeps: :data:`FREE_ROW` nothing, :data:`REAL_ROW` the margin,
    #: :data:`LABEL_ROW` at least ``labels``' margin along it (see :func:`real_rows`, :func:`label_rows`).
    real: tuple[np.ndarray, ...] = ()
    samples_only: bool = False
    margin: float = 0.0
    objective: str = "effort"
    formulation: str = "condensed"
    #: What the :data:`LABEL_ROW` rows keep (a robust plan's tube); None: they keep ``margin``.
    labels: LabelMargin | None = None

    @classmethod
    def build(
        cls,
        robot,
        cells,
        *,
        adjacency=None,
        samples_only: bool = False,
        margin: float | None = None,
        objective: str = "effort",
        formulation: str = "condensed",
        atoms=None,
        widen_along=None,
        labels: LabelMargin | None = None,
    ) -> "ContinuousProblem":
        """Build the problem for ``robot`` over ``cells``.

        ``robot`` is a :class:`~ltlplan.world.Robot`, or any object with its
        fields ``A, B, position, x0, u_max`` (optionally ``state_bounds``,
        ``dt``, ``model``), which is converted to one (and validated there).

        ``cells`` is a sequence of :class:`Cell` (``cells[i].id == i``) or a
        :class:`~ltlplan.abstraction.CellGraph` (its edges are then the adjacency).  ``adjacency`` (edge pairs ``(i, j)``)
        restricts the moves to those pairs; without it every pair of cells with
        a common hyperplane row is allowed and prepared.  ``atoms`` (the
        formula's atoms; None: every label) decides which faces are label
        boundaries (:func:`real_rows`); only a graph knows its facets' sizes,
        so with a plain list of cells every row gets the margin.
        ``widen_along`` (a direction in the workspace, or None) widens every
        segment-safe set along it (:mod:`ltlplan.continuous.transitions`,
        "Widened sets").  ``labels``: what every sample and piece keeps from a
        face where the labels of ``atoms`` change (:func:`label_rows`; a robust
        plan's tube, :class:`LabelMargin`), the other real rows keeping ``margin``.
        """
        measures = None
        if isinstance(cells, CellGraph):
            graph = cells
            cells = graph.cells
            measures = dict(zip(graph.edges, graph.measures))
            if adjacency is None:
                adjacency = graph.edges
        cells = tuple(cells)
        robot = as_robot(robot)
        if objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, not {objective!r}")
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {FORMULATIONS}, not {formulation!r}")
        for i, c in enumerate(cells):
            if c.id != i:
                raise ValueError(f"cells: the cell at index {i} has id {c.id}; ids must be 0..N-1 in order")
            if c.dim != len(robot.position):
                raise ValueError(f"cells: cell {i} is {c.dim}-dimensional but the robot has {len(robot.position)} "
                                 "position coordinates")
        if margin is None:
            margin = default_margin(cells)
        if not (np.isfinite(margin) and margin >= 0):
            raise ValueError(f"margin must be a non-negative number, not {margin!r}")
        scale = max(1.0, default_margin(cells) / RELATIVE_MARGIN)
        pairs = _edges_of(adjacency) if adjacency is not None else _hyperplane_neighbours(cells, scale)
        real = real_rows(cells, measures, atoms, scale=scale) if measures is not None else tuple(
            np.ones(len(c.b), bool) for c in cells)
        if labels is not None:
            marked = (label_rows(cells, measures, atoms, real, scale=scale, margin=labels)
                      if measures is not None else real)
            real = tuple(np.where(lab, LABEL_ROW, r.astype(np.int8)).astype(np.int8) for r, lab in zip(real, marked))
        else:
            real = tuple(r.astype(np.int8) for r in real)
        moves = list(dict.fromkeys((min(i, j), max(i, j)) for i, j in pairs if i != j))
        transitions = transition_table(cells, moves, tol=ROW_MATCH_TOLERANCE, scale=scale, real=real,
                                       widen_along=widen_along)
        for (i, j), tr in transitions.items():
            if tr.shared is None:
                warn(f"cells {i} and {j} are given as adjacent but share no hyperplane; moves between them are only "
                     "allowed through their common boundary")
        for arr in real:
            arr.setflags(write=False)
        return cls(robot, LpArrays.of(robot), cells, transitions, tuple(real), samples_only, float(margin), objective,
                   formulation, labels)

    def label_extra(self, A: np.ndarray, real: np.ndarray) -> np.ndarray | None:
        """Per row of ``A`` (position rows with codes ``real``): what a :data:`LABEL_ROW` keeps beyond the margin.

        None without :attr:`labels` (no row keeps more than the margin), so the LP assembly skips it.
        """
        if self.labels is None:
            return None
        real = np.asarray(real)
        out = np.zeros(len(real))
        on = real == LABEL_ROW
        if on.any():
            out[on] = np.maximum(0.0, self.labels.along(np.asarray(A)[on]) - self.margin)
        return out

    @property
    def num_cells(self) -> int:
        """The number of cells N."""
        return len(self.cells)

    def transition(self, i: int, j: int) -> Transition:
        """The segment-safe rows for a move between the adjacent cells i and j (i != j)."""
        tr = self.transitions.get((min(i, j), max(i, j)))
        if tr is None:
            raise ValueError(f"cells {i} and {j} are not adjacent")
        return tr


def face_measures(cells, tol: float) -> list[np.ndarray]:
    """Per cell, per row: the length (2D) or area (3D) of the cell's face on that row (:func:`~ltlplan.world.faces.face_measures`)."""
    return convex_face_measures([(c.A, c.b, c.vertices) for c in cells], tol)


def real_rows(cells, measures: Mapping[tuple[int, int], float], atoms=None, *, scale: float = 1.0) -> tuple[np.ndarray, ...]:
    """Which rows of each cell are *real* boundaries, the ones a sample must keep the margin from.

    Row k of cell i lies on a face F of the cell.  F is not a boundary of the
    plan's semantics when it is entirely shared with cells that carry the same
    labels (restricted to ``atoms``; None: all labels): crossing or touching it
    changes nothing a formula can see, and a sample may lie on it.  Otherwise
    (F lies on an obstacle, the workspace's boundary, or where a label changes)
    it is real.  Decided by measure: the shared facets of same-label neighbours
    on F's hyperplane (the abstraction's edge ``measure``) must add up to F's;
    and F is real all the same when the boundary touches it at a point where
    those neighbours meet (an obstacle's vertex wedged between them:
    :mod:`ltlplan.continuous.contact`).
    """
    tol = ROW_MATCH_TOLERANCE * scale
    shared = _shared(cells, measures, atoms, scale)
    faces = face_measures(cells, tol)
    out = [~((face > 0) & (have >= face * (1 - 1e-9))) for face, have in zip(faces, shared)]
    # a shared face that the free space's (or a label's) boundary touches at a point is real too
    return contact_rows(cells, out, atoms, tol=tol)


def label_rows(cells, measures: Mapping[tuple[int, int], float], atoms, real, *,
               scale: float = 1.0, margin: LabelMargin | None = None) -> tuple[np.ndarray, ...]:
    """The real rows where the labels of ``atoms`` may change: a robust plan's tube keeps its label margin there.

    Row k of cell i is one when a neighbour with other labels (restricted to
    ``atoms``) shares a piece of its face and one of the atoms that differ
    keeps the margin on cell i's side (``margin``'s :meth:`LabelMargin.keeps`;
    None: both sides of every atom — with ``margin.outside``, a cell inside a
    region, where the tube fits in it, needs none from its outside), or when
    it is real although same-label neighbours share all of it (a boundary
    touches it at a point: :mod:`~ltlplan.continuous.contact`) and some atom
    keeps a margin at all.  A real face that no neighbour with other labels
    shares lies on an obstacle, the workspace's boundary or a same-label
    face: beyond it the labels are the cell's or there is no free space, so a
    tube kept clear of the obstacles (the robust body) reads the cell's labels there.
    """
    keep = None if atoms is None else frozenset(atoms)
    tol = ROW_MATCH_TOLERANCE * scale
    labels = [c.labels if keep is None else c.labels & keep for c in cells]

    def keeps(mine: frozenset[str], theirs: frozenset[str]) -> bool:
        """Whether a cell with labels ``mine`` keeps the margin from a face to a neighbour with ``theirs``."""
        if margin is None:
            return True
        return (any(margin.keeps(a, inside=False) for a in theirs - mine)
                or any(margin.keeps(a, inside=True) for a in mine - theirs))

    other = [np.zeros(len(c.b), bool) for c in cells]
    differ = [(i, j) for (i, j), meas in measures.items() if labels[i] != labels[j] and meas > 0]
    for (i, j), rows in zip(differ, matched_rows(cells, differ, tol=ROW_MATCH_TOLERANCE, scale=scale)):
        for h, hp in rows:
            other[i][h] |= keeps(labels[i], labels[j])
            other[j][hp] |= keeps(labels[j], labels[i])
    named = set().union(*labels) if labels else set()
    touched = margin is None or any(margin.keeps(a, inside=side) for a in named for side in (True, False))
    shared = _shared(cells, measures, atoms, scale)
    faces = face_measures(cells, tol) if touched else [None] * len(cells)
    out = []
    for i, face in enumerate(faces):
        mark = np.asarray(real[i], bool) & other[i]
        if touched:
            whole = (shared[i] > 0) & (face > 0) & (shared[i] >= face * (1 - 1e-9))
            mark |= np.asarray(real[i], bool) & ~other[i] & whole
        out.append(mark)
    return tuple(out)


def boundary_rows(cells, measures: Mapping[tuple[int, int], float], atoms=None, *, scale: float = 1.0) -> tuple[np.ndarray, ...]:
    """The rows whose face lies on a boundary all along: no same-label neighbour shares any piece of it.

    Such a face lies on an obstacle, the workspace's boundary or a change of
    labels (restricted to ``atoms``) everywhere, so a point of the cell on it
    is on a boundary: a plan's robust sample is never there.  A subset of
    :func:`real_rows`, which also marks faces only partly on a boundary (a
    sample may lie on their shared part) and faces a boundary touches at a point.
    """
    return tuple(np.asarray(s <= 0.0) for s in _shared(cells, measures, atoms, scale))


def _shared(cells, measures: Mapping[tuple[int, int], float], atoms, scale: float) -> list[np.ndarray]:
    """Per cell and row, the measure of the row's face shared with neighbours of the same labels."""
    keep = None if atoms is None else frozenset(atoms)

    def labels(c: Cell) -> frozenset[str]:
        return c.labels if keep is None else c.labels & keep

    shared = [np.zeros(len(c.b)) for c in cells]
    alike = [((i, j), meas) for (i, j), meas in measures.items() if labels(cells[i]) == labels(cells[j]) and meas > 0]
    pairs = [ij for ij, _ in alike]
    for ((i, j), meas), rows in zip(alike, matched_rows(cells, pairs, tol=ROW_MATCH_TOLERANCE, scale=scale)):
        for h, hp in rows:
            shared[i][h] += meas
            shared[j][hp] += meas
    return shared


def _hyperplane_neighbours(cells: tuple[Cell, ...], scale: float) -> list[tuple[int, int]]:
    """Pairs of cells having opposite rows (``a, b`` of one equal to ``-a, -b`` of the other), via a k-d tree."""
    if not cells:
        return []
    rows = np.vstack([np.hstack([c.A, (c.b / scale)[:, None]]) for c in cells])
    owner = np.concatenate([np.full(len(c.b), c.id) for c in cells])
    tree = cKDTree(rows)
    found = set()
    for r, hits in enumerate(tree.query_ball_point(-rows, r=ROW_MATCH_TOLERANCE, p=np.inf)):
        for s in hits:
            if owner[r] < owner[s]:
                found.add((int(owner[r]), int(owner[s])))
    return sorted(found)
