"""The verifier's box index drops only pieces that no exact check could report: it agrees with visiting every piece.

Random 2D worlds (boxes and triangles as obstacles and regions, a point, disc or
box footprint) and random path pieces — chords and quadratic arcs, many of them
near misses: control points placed within a few tolerances of a piece's box
edge or corner — are judged by :mod:`ltlplan.verify.pathcheck` twice, once with
the candidates from the index and once over every piece (``indexed=False``, the
reference); samples, safety of pieces and label events must be identical.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import given, reject, settings
from hypothesis import strategies as st

import ltlplan
from ltlplan.errors import TimeLimitReached, WorldError
from ltlplan.planner import answers
from ltlplan.verify.pathcheck import BoxIndex, piece_events, piece_safety, sample_safety, world_pieces
from ltlplan.verify import geometry_tolerance, verify_plan
from tests.support.verify_helpers import single, world

pytestmark = pytest.mark.filterwarnings("ignore::ltlplan.errors.LtlplanWarning")

coord = st.integers(0, 38).map(lambda k: k / 4)


@st.composite
def shapes(draw):
    if draw(st.booleans()):
        x, y = draw(coord), draw(coord)
        return {"box": [[x, min(10.0, x + draw(st.integers(1, 8)) / 4)], [y, min(10.0, y + draw(st.integers(1, 8)) / 4)]]}
    x, y = draw(st.integers(1, 30)) / 4, draw(st.integers(1, 30)) / 4  # the triangle stays inside [0, 10]²
    return {"polygon": [[x, y], [x + draw(st.integers(1, 8)) / 4, y], [x, y + draw(st.integers(1, 8)) / 4]]}


@st.composite
def worlds(draw):
    obstacles = [{"name": f"o{i}", **draw(shapes())} for i in range(draw(st.integers(0, 4)))]
    regions = {f"r{i}": draw(shapes()) for i in range(draw(st.integers(0, 3)))}
    fp = draw(st.sampled_from([{}, {"radius": 0.3}, {"half_widths": [0.25, 0.5]}]))
    try:
        return world({"box": [[0, 10], [0, 10]]}, {**single((5.0, 5.0)), **fp}, obstacles=obstacles, regions=regions)
    except WorldError:  # the body at x0 meets an obstacle: not a world
        reject()


def near(draw, g, eps):
    """A point within a few tolerances of a corner or edge of some piece's box (a near miss), or anywhere."""
    boxes = [bx for bx in (g.blocker_index, g.region_index) if len(bx.lo)]
    lo = np.vstack([bx.lo for bx in boxes]) if boxes else np.zeros((0, 2))
    hi = np.vstack([bx.hi for bx in boxes]) if boxes else np.zeros((0, 2))
    finite = np.all(np.isfinite(lo) & np.isfinite(hi), axis=1)
    if not finite.any() or draw(st.booleans()):
        return np.array([draw(st.floats(-1, 11)), draw(st.floats(-1, 11))])
    k = draw(st.sampled_from(list(np.flatnonzero(finite))))
    base = np.array([draw(st.sampled_from([lo[k, 0], hi[k, 0]])), draw(st.sampled_from([lo[k, 1], hi[k, 1]]))])
    off = np.array([draw(st.floats(-4, 4)), draw(st.floats(-4, 4))]) * eps
    return base + off


@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_index_agrees_with_visiting_every_piece(data):
    w = data.draw(worlds())
    eps = geometry_tolerance(w)
    g, full = world_pieces(w), world_pieces(w, indexed=False)
    n = data.draw(st.sampled_from([2, 3]))
    ctrl = np.array([near(data.draw, g, eps) for _ in range(n)])
    p0 = ctrl[0] if data.draw(st.booleans()) else np.asarray(w.robot.p0, float)
    for p in ctrl:
        assert sample_safety(g, p, eps) == sample_safety(full, p, eps)
    assert piece_safety(g, ctrl, p0, eps) == piece_safety(full, ctrl, p0, eps)
    ap = frozenset(g.regions)
    inside = lambda p: frozenset(r for r in ap if any(pc.depth(p) >= 0 for pc in g.regions[r]))
    w0, w1 = inside(ctrl[0]), inside(ctrl[-1])
    assert piece_events(g, ctrl, w0, w1, ap, p0, eps) == piece_events(full, ctrl, w0, w1, ap, p0, eps)


def test_a_far_piece_is_no_candidate_and_a_touching_one_is():
    """The box test itself: 1 m away drops the piece; touching the grown box, or no box at all, keeps it."""
    ix = BoxIndex(np.array([[0.0, 0.0], [-np.inf, -np.inf]]), np.array([[1.0, 1.0], [np.inf, np.inf]]))
    assert list(ix.candidates(np.array([[2.0, 0.5], [3.0, 0.5]]), 0.1)) == [False, True]
    assert list(ix.candidates(np.array([[1.1, 0.5], [3.0, 0.5]]), 0.1)) == [True, True]


def test_a_verification_past_its_deadline_has_no_verdict(monkeypatch):
    """verify_plan past its deadline raises TimeLimitReached; the planner then answers unknown, never sat unverified."""
    w = world({"box": [[0, 10], [0, 10]]}, single((1.0, 1.0)), regions={"goal": {"box": [[7, 9], [7, 9]]}})
    found = ltlplan.plan(w, "F goal", timeout=30)
    assert found.status.value == "sat" and found.horizon >= 1
    assert verify_plan(found, w, "F goal", deadline=time.perf_counter() + 60).ok
    with pytest.raises(TimeLimitReached) as err:
        verify_plan(found, w, "F goal", deadline=time.perf_counter() - 1.0)
    assert err.value.stage == "verification"

    real = answers.verify_plan
    monkeypatch.setattr(answers, "verify_plan", lambda *a, **k: real(*a, **{**k, "deadline": time.perf_counter() - 1.0}))
    cut = ltlplan.plan(w, "F goal", timeout=30)
    assert cut.status.value == "unknown" and cut.stats.stopped_in == "verification"
