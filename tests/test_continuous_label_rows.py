"""The faces a robust plan's tube keeps its label margin from: where the labels change, not the walls.

Judged against probes: points just outside each face, located in the cells of the free space
(a probe in no cell is beyond a wall or the workspace's boundary).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan.abstraction import abstract
from ltlplan.continuous.problem import LABEL_ROW, ContinuousProblem, LabelMargin, label_rows, real_rows
from ltlplan.world import World


def _world(a, b) -> World:
    """A 6 m × 4 m room with one block and two regions ``a`` (a box) and ``b`` (the box ``b``)."""
    return World.from_dict({
        "workspace": {"box": [[0, 6], [0, 4]]},
        "obstacles": [{"name": "block", "box": [[2.5, 3.5], [0, 1.5]]}],
        "regions": {"a": {"box": a}, "b": {"box": b}},
        "robot": {"model": "double_integrator", "dt": 0.5, "x0": [0.5, 3.5, 0, 0], "u_max": 1.0}})


def _probe_labels(graph, i: int, k: int, atoms) -> list[frozenset[str] | None]:
    """The labels (restricted to ``atoms``) just outside row k of cell i at points along its face; None: no cell."""
    c = graph.cells[i]
    on = c.vertices[np.abs(c.vertices @ c.A[k] - c.b[k]) <= 1e-9]
    if len(on) < 2:
        return []
    p, q = on[np.argmax(np.linalg.norm(on - on[0], axis=1))], on[0]
    out = []
    for s in np.linspace(0.05, 0.95, 19):
        x = (1 - s) * p + s * q + 1e-6 * c.A[k]
        holders = [d for d in graph.cells if np.all(d.A @ x <= d.b + 1e-12)]
        out.append(holders[0].labels & atoms if holders else None)
    return out


box = st.tuples(st.floats(0.2, 4.5), st.floats(0.2, 2.5), st.floats(0.6, 1.4), st.floats(0.6, 1.4)).map(
    lambda t: [[t[0], t[0] + t[2]], [t[1], t[1] + t[3]]])


@settings(max_examples=15, deadline=None)
@given(box, box)
def test_label_rows_are_the_faces_a_probe_finds_other_labels_behind(a, b):
    world = _world(a, b)
    graph = abstract(world)
    measures = dict(zip(graph.edges, graph.measures))
    real = real_rows(graph.cells, measures, {"a"})
    both = label_rows(graph.cells, measures, {"a"}, real)
    outside = label_rows(graph.cells, measures, {"a"}, real, margin=LabelMargin((0.1, 0.1), outside=True))
    # an atom only wanted to hold keeps the margin inside its region only; a point robot's tube (outside=True) none
    inside = label_rows(graph.cells, measures, {"a"}, real, margin=LabelMargin((0.1, 0.1), no_outside={"a"}))
    none = label_rows(graph.cells, measures, {"a"}, real, margin=LabelMargin((0.1, 0.1), outside=True,
                                                                             no_outside={"a"}))
    atoms = frozenset({"a"})
    for i, c in enumerate(graph.cells):
        own = c.labels & atoms
        for k in range(len(c.b)):
            seen = _probe_labels(graph, i, k, atoms)
            other = [s for s in seen if s is not None and s != own]
            if other:
                assert both[i][k], (i, k, own, other)
                assert outside[i][k] == any(s - own for s in other), (i, k, own, other)
                assert inside[i][k] == any(own - s for s in other), (i, k, own, other)
            elif seen and all(s is None for s in seen):
                assert not both[i][k], (i, k)  # a wall or the workspace's boundary: the body keeps the tube off it
            assert outside[i][k] <= both[i][k] <= real[i][k] and inside[i][k] <= both[i][k]
    assert not any(r.any() for r in none)


def test_the_problem_codes_label_rows_only_with_a_label_margin_and_keeps_the_support_along_each():
    world = _world([[0.5, 1.5], [0.5, 1.5]], [[4.5, 5.5], [2.5, 3.5]])
    graph = abstract(world)
    labels = LabelMargin((0.3, 0.1))
    plain = ContinuousProblem.build(world.robot, graph, atoms={"a"})
    robust = ContinuousProblem.build(world.robot, graph, atoms={"a"}, labels=labels)
    assert not any((r == LABEL_ROW).any() for r in plain.real)
    assert any((r == LABEL_ROW).any() for r in robust.real)
    assert all(np.array_equal(p > 0, r > 0) for p, r in zip(plain.real, robust.real))  # the same real rows
    A = np.array([[1.0, 0.0], [0.0, -2.0], [3.0, 4.0]])
    codes = np.array([LABEL_ROW, LABEL_ROW, 1])
    extra = robust.label_extra(A, codes)
    assert np.allclose(extra, [0.3 - robust.margin, 0.1 - robust.margin, 0.0])  # h(a) = Σ|a_i| w_i on unit rows
    assert np.allclose(labels.along(A), [0.3, 0.1, (3 * 0.3 + 4 * 0.1) / 5])
    assert np.all(labels.along(A) <= np.hypot(0.3, 0.1) + 1e-12)  # at most ‖widths‖₂ along any unit normal
    assert plain.label_extra(A, codes) is None  # without labels no row keeps more than the margin
    with pytest.raises(ValueError, match="non-negative"):
        LabelMargin((0.1, -1.0))
