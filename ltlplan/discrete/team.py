"""DIS-PLAN for teams: one SAT instance, one cell path per robot, the formula's BMC over the team's letter.

:class:`TeamEncoder` is the linear BMC of :class:`~ltlplan.discrete.bmc.BmcEncoder`
over the *disjoint union* of the robots' cell graphs: robot i's cells are the
union's block ``offset_i .. offset_i + N_i - 1``, and every step has exactly
one true cell **per block** (instead of one in all), so a model is one cell
path per robot.  The union's moves stay inside each block.  Atoms are literals
defined per step from the cell literals:

* ``i.r`` ↔ ⋁ robot i's cells labelled r, ``r`` ↔ ⋁ over all robots' cells
  labelled r (the union cell of robot i with labels L carries ``{i.r, r : r ∈ L}``,
  so the BMC's own atom rule defines both);
* a count atom q over region r with ``at_least k``: ``q → Σ ≥ k`` and
  ``¬q → Σ ≤ k − 1``, Σ the number of true cell literals labelled r at the step
  (one per robot at most: the blocks are one-hot), by ``pysat.card`` with the
  run's ``IDPool``; ``at_most k`` alike with ``Σ ≤ k`` and ``Σ ≥ k + 1``.

Lassos share one loop: ``c_K = c_l`` on the union is every robot's ``c_{i,K} = c_{i,l}``.

Separation.  For a pair (i, j) and the step ``t → t+1``, a side ``σ ∈ {1..M}``
(unit normals :func:`normals`) is a SAT variable ``s_{i,j,t,σ}``, at most one a
step; when robot i's cells at t or t+1 and robot j's there may come within d
(``near``: a caller's over-approximation), one side is required.  A side whose
rows ``n_σᵀ (p_i − p_j) ≥ d`` no points of the two cells at t, or at t+1, can
meet (by the cells' vertices: the cells are convex) is excluded for that cell
pair, and so are two sides, of steps t − 1 and t, that no points of the cells at t keep at once.  Cell pairs
whose farthest points are closer than d (``apart``) may not
hold the two robots at one sample.  All these clauses are consequences of the
separation on the samples, so they remove no team plan.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass

from pysat.card import CardEnc, EncType

from ltlplan.discrete.bmc import BmcEncoder
from ltlplan.errors import TimeLimitReached
from ltlplan.options import StoppedIn
from ltlplan.discrete.paths import check_loop
from ltlplan.discrete.team_geometry import Geometry, cell_geometry, normals
from ltlplan.spec.formula import Formula


@dataclass(frozen=True)
class RobotGraph:
    """One robot's cell graph for the team encoder: adjacency, labels (region names) and start cells."""

    adjacency: tuple
    labels: tuple
    initial: tuple[int, ...]


@dataclass(frozen=True)
class Count:
    """A count atom for the encoder: the number of robots in ``region`` is ``>= k`` (at_least) or ``<= k`` (at_most)."""

    region: str
    at_least: bool
    k: int


@dataclass(frozen=True)
class TeamCandidate:
    """A team model: every robot's cells c_0..c_K (local ids), the shared loop, the chosen sides per (i, j, t)."""

    cells: Mapping[str, tuple[int, ...]]
    loop: int | None
    sides: Mapping[tuple[str, str, int], int]

    @property
    def bound(self) -> int:
        return len(next(iter(self.cells.values()))) - 1


class TeamEncoder(BmcEncoder):
    """The team's BMC in one incremental SAT solver (module docstring).

    ``graphs``: each robot's :class:`RobotGraph` (in the team's order); ``counts``: the count atoms by name;
    ``geometry``: the separation's :class:`Geometry` (None: no separation); ``fixed``: robots whose cell at each
    sample is known, ``{name: sample -> cell}`` (unit clauses; the separation clauses of their other cells are
    left out).  Lasso witnesses only: every robot's run is infinite, and one that ends at rest loops on its last
    cell.  ``deadline`` (a ``time.perf_counter()`` instant): building a step's separation clauses past it raises
    :class:`~ltlplan.errors.TimeLimitReached` (a large team's steps are long to build; the encoder is then
    incomplete and must be dropped).
    """

    def __init__(self, graphs: Mapping[str, RobotGraph], formula: Formula, *,
                 counts: Mapping[str, Count] | None = None, geometry: Geometry | None = None,
                 fixed: Mapping[str, Callable[[int], int]] | None = None, deadline: float | None = None,
                 **options) -> None:
        self.names = tuple(graphs)
        self.deadline = deadline
        self.fixed = dict(fixed or {})
        self.counts = dict(counts or {})
        self.derived_atoms = frozenset(self.counts)
        self.geometry = geometry
        self.offsets, adjacency, labels, initial = {}, [], [], []
        for name, g in graphs.items():
            off = len(adjacency)
            self.offsets[name] = off
            adjacency += [tuple(off + j for j in nbrs) for nbrs in g.adjacency]
            labels += [frozenset(lab) | {f"{name}.{r}" for r in lab} for lab in g.labels]
            initial += [off + c for c in g.initial]
        self.sizes = {name: len(g.adjacency) for name, g in graphs.items()}
        self._blocks = {name: range(self.offsets[name], self.offsets[name] + self.sizes[name]) for name in self.names}
        self._count_lits: dict[tuple[str, int], int] = {}
        self._side_lits: dict[tuple[str, str, int], tuple[int, ...]] = {}
        self._within: dict[tuple, int] = {}
        self._side_index: dict[tuple[str, str, str, int], dict[int, list[tuple[int, int]]]] = {}
        self._apart_done: set[tuple[str, str, int]] = set()
        super().__init__(adjacency, labels, initial, formula, witnesses="lasso", **options)

    # -- path: one cell per robot ------------------------------------------------------------------

    def _exactly_one(self, lits: list[int]) -> None:
        if len(lits) != self.system.size:  # a cardinality constraint of a subclass's own
            return super()._exactly_one(lits)
        for block in self._blocks.values():
            block_lits = [lits[c] for c in block]
            if any(abs(v) == self.top for v in block_lits):  # a fixed robot's constants: exactly one is true
                continue
            super()._exactly_one(block_lits)

    def _row(self, s: int) -> tuple[int, ...]:
        """Step s's cell literals; a fixed robot's are the constants ``top`` (its cell) and ``−top`` (the others).

        A fixed robot's cell is known at every sample, so variables, one-hot and moves for it would only be
        propagated away; as constants every clause naming them is simplified when added
        (:meth:`~ltlplan.discrete.incremental.PathEncoder._add`).
        """
        row = []
        for name in self.names:
            off, size = self.offsets[name], self.sizes[name]
            if name in self.fixed:
                here = self.fixed[name](s)
                row += [self.top if c == here else -self.top for c in range(size)]
            else:
                row += [self._new("c", s, off + c) for c in range(size)]
        return tuple(row)

    def _ensure_step(self, t: int) -> None:
        while len(self._cells) <= t:
            s = len(self._cells)
            super()._ensure_step(s)
            if s > 0 and self.geometry is not None:
                self._separation(s - 1)

    def _by_fixed(self, i: str, j: str, s: int, what: str, pairs) -> list:
        """The keys (a, b) of ``pairs`` that robots i and j can be in at sample s (all of them when neither is fixed).

        A fixed robot is in one known cell at s: the keys are looked up by that cell in an index built once per
        pair and table (``what`` names the table), not filtered.
        """
        fa, fb = (self.fixed[n](s) if n in self.fixed else None for n in (i, j))
        if fa is None and fb is None:
            return list(pairs)
        side, cell = (0, fa) if fa is not None else (1, fb)
        index = self._side_index.get((i, j, what, side))
        if index is None:
            index = {}
            for ab in pairs:
                index.setdefault(ab[side], []).append(ab)
            self._side_index[(i, j, what, side)] = index
        keys = index.get(cell, ())
        return [ab for ab in keys if ab[1] == fb] if fa is not None and fb is not None else list(keys)

    def _separation(self, t: int) -> None:
        """The side variables and clauses of step ``t → t+1`` (module docstring)."""
        g = self.geometry
        for i, j in itertools.combinations(self.names, 2):
            near = g.near.get((i, j), frozenset())
            if not near:
                continue
            if self.deadline is not None and time.perf_counter() > self.deadline:
                raise TimeLimitReached("the time limit", stage=StoppedIn.SAT)
            near_at = {s: self._by_fixed(i, j, s, "near", near) for s in (t, t + 1)}
            if not (near_at[t] or near_at[t + 1]):
                continue
            sides = tuple(self._new("side", i, j, t, k) for k in range(g.num_sides))
            self._side_lits[(i, j, t)] = sides
            for a, b in itertools.combinations(sides, 2):
                self._add([-a, -b])
            close = [self._near(i, j, s, near_at[s]) for s in (t, t + 1)]
            for k in sides:  # a side only where the robots may be near: elsewhere its rows would bind for nothing
                self._add([-k] + close)
            prev = self._side_lits.get((i, j, t - 1))
            clash = (g.clash or {}).get((i, j), {})
            if prev is not None:  # sample t ends step t-1 and starts step t: both sides' rows hold there
                for (a, b), pairs in clash.items():
                    ca, cb = self.robot_cell_lit(i, t, a), self.robot_cell_lit(j, t, b)
                    for k, k2 in pairs:
                        self._add([-ca, -cb, -prev[k], -sides[k2]])
            for s in (t, t + 1):
                row = self._cells[s]
                oi, oj = self.offsets[i], self.offsets[j]
                for a, b in near_at[s]:  # a near pair at s needs a side of this step
                    self._add([-row[oi + a], -row[oj + b]] + list(sides))
                self._apart(i, j, s)
                self._excluded_sides(i, j, s, sides)

    def _apart(self, i: str, j: str, s: int) -> None:
        """Robots i and j are not in a cell pair that cannot hold both at sample s (once a sample)."""
        if (i, j, s) in self._apart_done:
            return
        self._apart_done.add((i, j, s))
        row, oi, oj = self._cells[s], self.offsets[i], self.offsets[j]
        for a, b in self._by_fixed(i, j, s, "apart", self.geometry.apart[(i, j)]):
            self._add([-row[oi + a], -row[oj + b]])

    def _excluded_sides(self, i: str, j: str, s: int, sides: tuple[int, ...]) -> None:
        """No side of this step that robots i and j in their cells at sample s cannot keep.

        For each cell x of one robot (the fixed one's, if any) and side k, the other robot's cells E where k
        cannot be kept: ``x ∧ σ_k → ¬y`` for y ∈ E, or, when E is most of its cells, the one clause
        ``x ∧ σ_k → ⋁_{y ∉ E} y`` — the same constraint, as that robot is in exactly one cell.
        """
        g = self.geometry
        apart = g.apart[(i, j)]
        table = g.sides[(i, j)]
        group = 1 if j in self.fixed and i not in self.fixed else 0
        other = (i, j)[1 - group]
        row = self._cells[s]
        off = (self.offsets[i], self.offsets[j])
        by_cell: dict[int, list[tuple[int, frozenset[int]]]] = {}
        for ab in self._by_fixed(i, j, s, "sides", table):
            if ab in apart:  # the pair is excluded outright
                continue
            by_cell.setdefault(ab[group], []).append((ab[1 - group], table[ab]))
        size = self.sizes[other]
        for x, entries in by_cell.items():
            lx = row[off[group] + x]
            for k, side in enumerate(sides):
                excluded = [y for y, possible in entries if k not in possible]
                if not excluded:
                    continue
                if size - len(excluded) < 2 * len(excluded):
                    keep = set(range(size)) - set(excluded)
                    self._add([-lx, -side] + [row[off[1 - group] + y] for y in sorted(keep)])
                else:
                    for y in excluded:
                        self._add([-lx, -row[off[1 - group] + y], -side])

    def _near(self, i: str, j: str, s: int, near_at: Sequence[tuple[int, int]]) -> int:
        """A literal implying that robots i and j are in a near cell pair at sample s (``y_a``: i in a, j near a).

        ``near_at``: the near cell pairs the robots can be in at s.
        """
        lit = self._new("near", i, j, s)
        if ("nearlit", i, j, s) in self._pool.obj2id:
            return lit
        self._new("nearlit", i, j, s)
        partners: dict[int, list[int]] = {}
        for a, b in near_at:
            partners.setdefault(a, []).append(b)
        ys = []
        for a, bs in sorted(partners.items()):
            y = self._new("nearcell", i, j, s, a)
            self._add([-y, self.robot_cell_lit(i, s, a)])
            self._add([-y] + [self.robot_cell_lit(j, s, b) for b in sorted(bs)])
            ys.append(y)
        self._add([-lit] + ys)
        return lit

    def side_lit(self, i: str, j: str, t: int, k: int) -> int:
        """The literal "robots i and j keep side k on step t" (the step must have side variables)."""
        return self._side_lits[(i, j, t)][k]

    def within(self, name: str, allowed: Collection[int], upto: int) -> int:
        """A literal that, assumed, keeps robot ``name`` in its cells ``allowed`` at every sample 0..``upto``."""
        key = ("within", name, tuple(sorted(int(c) for c in allowed)))
        lit = self._new(*key)
        keep = set(key[2])
        for t in range(self._within.get(key, -1) + 1, upto + 1):
            for c in range(self.sizes[name]):
                if c not in keep:
                    self._add([-lit, -self.robot_cell_lit(name, t, c)])
        self._within[key] = max(upto, self._within.get(key, -1))
        return lit

    def robot_cell_lit(self, name: str, step: int, cell: int) -> int:
        """The literal "robot ``name`` is in its cell ``cell`` at ``step``"."""
        if not 0 <= cell < self.sizes[name]:
            raise ValueError(f"cell {cell!r} is not a cell of robot {name!r} (0..{self.sizes[name] - 1})")
        return self.cell_lit(step, self.offsets[name] + cell)

    # -- counts ------------------------------------------------------------------------------------

    def _derived_atom(self, name: str, i: int) -> int:
        key = (name, i)
        if key in self._count_lits:
            return self._count_lits[key]
        q = self._new("count", name, i)
        self._count_lits[key] = q
        self._ensure_step(i)
        c = self.counts[name]
        lits = [v for v, lab in zip(self._cells[i], self.system.labels) if c.region in lab]
        hold, fail = ((CardEnc.atleast, c.k), (CardEnc.atmost, c.k - 1)) if c.at_least else \
            ((CardEnc.atmost, c.k), (CardEnc.atleast, c.k + 1))
        for guard, (card, k) in ((-q, hold), (q, fail)):
            if k < 0 or k > len(lits):  # never true: the guard's side is impossible
                self._add([guard])
                continue
            for clause in card(lits, k, vpool=self._pool, encoding=EncType.seqcounter).clauses:
                self._add([guard] + list(clause))
        return q

    # -- models ------------------------------------------------------------------------------------

    def solve_team(self, bound: int, *, deadline: float | None = None,
                   assumptions: Sequence[int] = ()) -> TeamCandidate | None:
        """A team model of exactly this bound (every robot's cells, the loop, the sides), or None.

        ``assumptions``: literals that hold in this call only (None then says: no model with them).
        """
        act = self._ensure_bound(bound)
        assume = [act] + self._check_lits(assumptions)
        t0 = time.perf_counter()
        ok = self._solver.solve(assumptions=assume) if deadline is None else self._solve_until(deadline, assume)
        self._time += time.perf_counter() - t0
        self._calls += 1
        if not ok:
            return None
        model = self._solver.get_model()
        cells = {name: tuple(self._decode_robot(model, name, t) for t in range(bound + 1)) for name in self.names}
        sides = {}
        for (i, j, t), lits in self._side_lits.items():
            if t < bound:
                chosen = [k for k, v in enumerate(lits) if self._value(model, v)]
                if chosen:
                    sides[(i, j, t)] = chosen[0]
        return TeamCandidate(cells, self._loop_of(bound, model), sides)

    def _decode_robot(self, model: list[int], name: str, t: int) -> int:
        if name in self.fixed:
            return self.fixed[name](t)
        row = self._cells[t]
        for c in self._blocks[name]:
            if model[row[c] - 1] > 0:
                return c - self.offsets[name]
        raise AssertionError(f"robot {name!r} has no cell at step {t} in the model")  # one-hot per block

    def block_team(self, cand: TeamCandidate) -> None:
        """Exclude exactly this team candidate: its cells, its sides and its loop, at its bound."""
        k = cand.bound
        act = self._ensure_bound(k)
        clause = [-act] + [-self.robot_cell_lit(name, t, c) for name, cs in cand.cells.items()
                           for t, c in enumerate(cs)]
        clause += [-self._side_lits[(i, j, t)][s] for (i, j, t), s in cand.sides.items()]
        self._add(clause + self._loop_block(k, cand.loop))
        self._lemmas += 1

    def robot(self, name: str) -> "RobotLiterals":
        """Robot ``name``'s literals as a one-robot encoder's (for :class:`~ltlplan.planner.lemmas.LemmaStore`)."""
        return RobotLiterals(self, name)


@dataclass(frozen=True, eq=False)
class RobotLiterals:
    """One robot's view of a :class:`TeamEncoder`: ``cell_lit``, ``add_clause``, ``loop_lit`` over its own cells.

    A lemma about robot i's own cells (its LP alone is infeasible) is sound for the team: every team plan gives
    robot i a trajectory of its own LP.
    """

    team: TeamEncoder
    name: str

    def cell_lit(self, step: int, cell: int) -> int:
        return self.team.robot_cell_lit(self.name, step, cell)

    def add_clause(self, lits: Sequence[int], *, bound: int | None = None) -> None:
        self.team.add_clause(lits, bound=bound)

    def loop_lit(self, bound: int, loop: int) -> int:
        return self.team.loop_lit(*check_loop(bound, loop))


def robot_graph(adjacency: Sequence[Collection[int]], labels: Sequence[Collection[str]],
                initial: Collection[int]) -> RobotGraph:
    """A :class:`RobotGraph` from plain sequences."""
    return RobotGraph(tuple(tuple(int(j) for j in a) for a in adjacency), tuple(frozenset(lab) for lab in labels),
                      tuple(sorted(int(c) for c in initial)))


__all__ = ["TeamEncoder", "TeamCandidate", "RobotGraph", "RobotLiterals", "Count", "Geometry", "cell_geometry",
           "normals", "robot_graph"]
