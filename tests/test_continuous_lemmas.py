"""Counterexample soundness against an independent oracle: no lemma may exclude a feasible candidate.

On small hand-built worlds (a corridor and an L-shaped corner of box cells,
single and double integrators with tight input bounds, with and without state
bounds, with and without segment constraints) we enumerate *every* candidate
up to a small bound — loop-free paths and every lasso — and classify each with
``tests/support/lp_oracle.py``, an LP written from the math with
``scipy.optimize.linprog`` that shares no code with ``ltlplan.continuous``.
Every lemma of every method the planner offers (prefix, core here; dilate in
test_continuous_generalize.py) is checked against all of them (shifted versions of shiftable
lemmas, loop lemmas only at their bound and loop, via ``Lemma.excludes``), and
its own subsystem must be infeasible for the oracle too (``tests/support/lemma_audit.py``;
the tolerance for candidates feasible only on a boundary is explained there).
We also check that each core is irreducible and that the prefix k* is the
brute-force earliest infeasible prefix, both judged by the oracle.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from ltlplan.continuous import ContinuousProblem, Lemma, LpSession, earliest_infeasible_prefix, explain
from ltlplan.continuous.lp import CandidateSolver
from tests.support.lemma_audit import BOUNDARY, INFEASIBLE, Audit, instances, oracle_instance
from tests.support.lp_oracle import robustness

#: The explanation methods audited here; ``dilate`` (the planner's default) is audited the same
#: way in test_continuous_generalize.py.
METHODS = ("prefix", "core")


def oracle_subsystem(audit, core, lits, loop, K):
    """The oracle's robustness of the system a core was read from, over the steps of ``lits``."""
    seq = [-1] * (K + 1)
    for t, c in lits:
        seq[t] = c
    return robustness(audit.robot, audit.cells, seq, loop if core.loop is not None else None,
                      steps={t for t, _ in lits}, use_x0=not core.shiftable, segments=audit.segments)


def brute_force_prefix(audit, cells):
    """The smallest k with the loop-free candidate cells[:k+2] oracle-infeasible (-1: step 0 alone)."""
    for k in range(-1, len(cells) - 1):
        if audit.verdict((tuple(cells[: k + 2]), None)) == INFEASIBLE:
            return k
    return None


@pytest.mark.slow
@settings(max_examples=8)
@given(instances)
def test_no_lemma_excludes_a_feasible_candidate(inst):
    max_bound = 4 if inst[1] == 2 else 3
    problem, edges, audit = oracle_instance(inst, max_bound)
    for cells, loop in audit.cands:
        lemmas = []
        for method in METHODS:
            found = explain(problem, cells, loop, method=method)
            if audit.verdict((cells, loop)) == INFEASIBLE:
                assert len(found) >= 1, (method, cells, loop)  # the planner's LP agrees it is infeasible
            lemmas.extend((method, lemma) for lemma in found)
        for method, lemma in lemmas:
            assert lemma.excludes(cells, loop), (lemma, cells, loop)  # it explains this candidate
            audit.check(lemma, source=(method, cells, loop))
    assert audit.checked > 0 or not audit.infeasible()


@pytest.mark.slow
@settings(max_examples=8)
@given(instances)
def test_cores_are_irreducible_and_prefixes_earliest(inst):
    problem, edges, audit = oracle_instance(inst, 4 if inst[1] == 2 else 3)
    for cells, loop in audit.infeasible():
        (core,) = explain(problem, cells, loop, method="core")
        K = len(cells) - 1
        assert oracle_subsystem(audit, core, core.literals, loop, K) <= audit.tol, core
        for drop in core.literals:
            rest = tuple(lit for lit in core.literals if lit != drop)
            # dropping a step makes the (tightened) planner subsystem feasible, so the oracle's is too
            assert oracle_subsystem(audit, core, rest, loop, K) >= -BOUNDARY, (core, "without", drop)
        if loop is None:
            k = brute_force_prefix(audit, cells)
            if any(audit.verdict((tuple(cells[: j + 2]), None)) not in (INFEASIBLE, "feasible") for j in range(-1, K)):
                continue  # a prefix on a boundary: the planner's tightened LP may place k* one earlier
            assert earliest_infeasible_prefix(CandidateSolver(LpSession(problem), cells)) == k
            (prefix,) = explain(problem, cells, method="prefix")
            assert prefix.literals == tuple((t, cells[t]) for t in range(k + 2))


def corridor_audit(dt, u_max, frac, vel, vbound, max_bound):
    inst = ("corridor", 2, dt, u_max, frac, vel, vbound, False)
    return oracle_instance(inst, max_bound)


def test_shiftable_core_from_state_bounds():
    # A speed limit of 1 m/s (dt = 1) makes getting from the first cell to the third (3 m apart)
    # in two steps impossible from any state: the core needs no x0 and holds at every shift.
    problem, edges, audit = corridor_audit(1.0, 2.0, (0.5, 0.5), (0, 0), 1.0, 0)
    cells = (0, 0, 0, 0, 1, 2)
    assert audit.verdict((cells, None)) == INFEASIBLE
    (core,) = explain(problem, cells, method="core")
    assert core.shiftable and core.loop is None
    assert core.literals == ((3, 0), (5, 2))
    assert audit.subsystem_robustness(core) < -BOUNDARY  # infeasible from any start state
    # shifted later, it excludes longer candidates too — and each of those is really infeasible
    for shifted in [(0, 0, 0, 0, 0, 1, 2), (0, 1, 2), (0, 0, 0, 0, 0, 0, 1, 2, 2, 2)]:
        assert core.excludes(shifted) and audit.verdict((shifted, None)) == INFEASIBLE


def test_closure_lemma_is_bound_specific():
    # Out to the middle cell and back: the path is feasible, but it cannot close up on step 2's state.
    problem, _, audit = corridor_audit(0.5, 1.0, (0.5, 0.5), (0, 0), None, 0)
    cells, loop = (0,) * 4 + (1,) * 4 + (0,) * 4, 2
    assert audit.verdict((cells, None)) == "feasible" and audit.verdict((cells, loop)) == INFEASIBLE
    for method in ("prefix", "core"):
        (lemma,) = explain(problem, cells, loop, method=method)
        assert lemma.loop == loop and lemma.bound == len(cells) - 1
        assert lemma.excludes(cells, loop)
        assert not lemma.excludes(cells, None)  # the loop-free path stays allowed
        assert not lemma.excludes(cells + (0,), loop)  # other bounds are not concerned
        assert audit.subsystem_robustness(lemma) < -BOUNDARY


def test_lemma_scope():
    plain = Lemma(((3, 1), (1, 0)))
    assert plain.literals == ((1, 0), (3, 1))
    assert plain.excludes((0, 0, 5, 1)) and plain.excludes((0, 0, 5, 1, 4)) and not plain.excludes((0, 0, 5))
    assert not plain.excludes((0, 0, 0, 0, 1))  # not shiftable
    shift = Lemma(((1, 0), (3, 1)), shiftable=True)
    assert shift.excludes((0, 0, 0, 0, 1)) and shift.excludes((0, 2, 1)) and not shift.excludes((0, 1, 0, 0))
    loop = Lemma(((2, 1),), loop=0, bound=3)
    assert loop.excludes((0, 2, 1, 0), 0) and not loop.excludes((0, 2, 1, 0), None) and not loop.excludes((0, 2, 1, 0, 0), 0)
    with pytest.raises(ValueError):
        Lemma(((0, 0),), loop=1)


@pytest.mark.slow
def test_shifted_and_loop_lemmas_against_brute_force():
    # A speed limit makes infeasibility intrinsic (shiftable cores), lassos make closure lemmas:
    # check every such lemma, at every shift and bound it claims, against all candidates up to bound 5.
    problem, edges, audit = corridor_audit(1.0, 1.0, (0.5, 0.5), (0.0, 0.0), 1.0, 5)
    kinds = {"shiftable": 0, "loop": 0}
    for cells, loop in audit.infeasible():
        for method in ("core", "dilate"):
            for lemma in explain(problem, cells, loop, method=method):
                kinds["shiftable"] += lemma.shiftable
                kinds["loop"] += lemma.loop is not None
                audit.check(lemma, source=(method, cells, loop))
    assert kinds["shiftable"] > 0 and kinds["loop"] > 0, kinds


@pytest.mark.slow
def test_lemmas_on_an_abstraction_against_the_oracle():
    # Cells from ltlplan.abstraction.abstract (a triangulated free space around a slanted obstacle,
    # so the segment sets Q_ij come from non-axis-aligned shared faces): every core and dilated
    # lemma of every infeasible candidate up to bound 4 is audited by the oracle.
    from ltlplan.abstraction import abstract
    from ltlplan.world import World

    world = World.from_dict({
        "workspace": {"box": [[0, 6], [0, 3]]},
        "obstacles": [{"vertices": [[2, 0], [3.5, 0], [2.5, 1.8]]}],
        "regions": {"goal": {"box": [[5, 6], [0, 1]]}},
        "robot": {"model": "double_integrator", "dt": 1.0, "x0": [0.5, 0.5, 0.8, 0.0], "u_max": 0.6},
    })
    G = abstract(world)
    problem = ContinuousProblem.build(world.robot, G)
    starts = tuple(c.id for c in G.cells if c.contains(world.robot.p0, 1e-9))
    cells = list(G.cells)
    audit = Audit(world.robot, cells, list(G.edges), starts, 4, problem.margin)
    infeasible = audit.infeasible()
    assert infeasible and audit.feasible()
    for cells_, loop in infeasible:
        for method in ("core", "dilate"):
            for lemma in explain(problem, cells_, loop, method=method):
                audit.check(lemma, source=(method, cells_, loop))
    assert audit.checked > 0
