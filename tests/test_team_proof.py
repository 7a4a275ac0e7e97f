"""The separation-aware team proof: the too-close test, every kept-apart pair of paths a run, no overclaim."""

from __future__ import annotations

import itertools
import json
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st
from scipy.spatial import ConvexHull

from ltlplan.abstraction.graph import abstract
from ltlplan.planner.emptiness import TOUCH_TOLERANCE, letters_of
from ltlplan.planner.start import holders
from ltlplan.planner.team_joint import graph_proof, plan_joint, setup
from ltlplan.planner.team_proof import (PIECE_FRACTIONS, UNSAT_SEPARATION, max_distances, pieces_of, product,
                                        separation_proof, too_close)
from ltlplan.plans import UNSAT
from ltlplan.spec import parse
from ltlplan.world import load_world
from ltlplan.world.world import World

TEAMS = Path(__file__).resolve().parent.parent / "specs" / "teams"
SWAP = "F G alice.right & F G bob.left"


def _robots(world, spec: str):
    formula = parse(spec)
    return formula, {n: setup(world, n, formula, samples_only=False, deadline=time.perf_counter() + 60)
                     for n in world.robots}


def _corridor(width: float) -> World:
    """specs/teams/corridor.json with the corridor ``width`` metres wide (the robots still at mid-height)."""
    doc = json.loads((TEAMS / "corridor.json").read_text())
    doc["workspace"]["box"][1] = [0, width]
    for name in ("left", "right"):
        doc["regions"][name]["box"][1] = [0, width]
    for robot in doc["robots"].values():
        robot["x0"][1] = width / 2
    return World.from_dict(doc)


# --- the too-close test against the exact largest distance ----------------------------------------------------

def _polygon(points) -> np.ndarray:
    pts = np.asarray(points, float)
    return pts[ConvexHull(pts).vertices]


polygons = st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=3, max_size=7).filter(
    lambda pts: ConvexHull(np.asarray(pts, float), qhull_options="QJ").volume > 1e-3).map(_polygon)


@settings(max_examples=100, deadline=None)
@given(st.lists(polygons, min_size=1, max_size=4), st.lists(polygons, min_size=1, max_size=4),
       st.floats(0.1, 8.0), st.integers(0, 2 ** 32 - 1))
def test_too_close_is_the_largest_distance_between_two_polygons_below_d(U, V, d, seed):
    """The largest distance between two polytopes is the largest over their vertex pairs (a convex function's
    maximum on a product of polytopes), no point pair inside exceeds it, and too_close is exactly ``max < d``."""
    exact = np.array([[max(float(np.linalg.norm(u - v)) for u in P for v in Q) for Q in V] for P in U])
    assert np.allclose(max_distances(tuple(U), tuple(V)), exact)
    assert np.array_equal(too_close(tuple(U), tuple(V), d, 0.0), exact < d)
    rng = np.random.default_rng(seed)
    for (i, P), (j, Q) in itertools.product(enumerate(U), enumerate(V)):
        wp, wq = rng.dirichlet(np.ones(len(P)), 50), rng.dirichlet(np.ones(len(Q)), 50)
        sampled = np.linalg.norm((wp @ P)[:, None, :] - (wq @ Q)[None, :, :], axis=-1).max()
        assert sampled <= exact[i, j] + 1e-9


# --- every pair of paths kept d apart is a run of the product ---------------------------------------------------

def _small_world(width, height, region, d, starts):
    return World.from_dict({
        "workspace": {"box": [[0, width], [0, height]]},
        "regions": {"a": {"box": [[region[0], region[1]], [0, height]]},
                    "b": {"box": [[0, width], [region[2], height]]}},
        "robots": {n: {"model": "single_integrator", "dt": 1.0, "x0": [float(x) for x in p], "u_max": 10.0}
                   for n, p in zip(("alice", "bob"), starts)},
        "separation": d,
    })


def _pieces(world, name, start):
    view = world.view(name)
    graph = abstract(view)
    letters = letters_of(graph.labels, {"a", "b"})
    initial, _ = holders(view, graph, start)
    return pieces_of(graph, letters, initial, start, PIECE_FRACTIONS[0] * world.separation,
                     TOUCH_TOLERANCE * float(world.scale))


def _interval(P, p, q, tol):
    """The s in [0, 1] with p + s (q - p) in the polytope P (within tol): (lo, hi) or None."""
    alpha, beta = P.A @ (q - p), P.b + tol - P.A @ p
    lo, hi = 0.0, 1.0
    for a, b in zip(alpha, beta):
        if abs(a) < 1e-15:
            if b < 0:
                return None
        elif a > 0:
            hi = min(hi, b / a)
        else:
            lo = max(lo, b / a)
    return (lo, hi) if lo <= hi else None


def _chain(pieces, path, tol):
    """A time-ordered chain ``[(instant, piece)]`` holding the piecewise-linear path (one segment a time unit)."""
    chain, current = [], None
    for t in range(len(path) - 1):
        p, q = path[t], path[t + 1]
        spans = {k: iv for k, P in enumerate(pieces.polytopes) if (iv := _interval(P, p, q, tol)) is not None}
        s = 0.0
        if current not in spans or spans[current][0] > 1e-12:
            current = max((k for k, (lo, _) in spans.items() if lo <= 1e-12), key=lambda k: spans[k][1])
            chain.append((float(t), current))
        while spans[current][1] < 1.0:
            s = spans[current][1]
            nxt = max((k for k, (lo, hi) in spans.items() if lo <= s + 1e-12 and hi > s), key=lambda k: spans[k][1])
            current = nxt
            chain.append((t + s, current))
    return chain


def _separated(a, b, d) -> bool:
    """Whether two piecewise-linear paths on the same times stay d apart at every instant (exact per segment)."""
    for t in range(len(a) - 1):
        d0, d1 = a[t] - b[t], a[t + 1] - b[t + 1]
        v = d1 - d0
        s = 0.0 if not v.any() else float(np.clip(-(d0 @ v) / (v @ v), 0.0, 1.0))
        if np.linalg.norm(d0 + s * v) < d * (1 + 1e-6):
            return False
    return True


class _Moves:
    """Membership of ``(u, v)`` in the product's moves (a sorted key array)."""

    def __init__(self, states):
        self.n = int(np.prod(states.sizes))
        self.keys = np.sort(states.src.astype(np.int64) * self.n + states.dst)

    def __contains__(self, move) -> bool:
        key = move[0] * self.n + move[1]
        at = int(np.searchsorted(self.keys, key))
        return at < len(self.keys) and int(self.keys[at]) == key


def _run_ok(states, chains):
    """Walk the merged chains: every state on the way kept, every change a move of the product."""
    moves = _Moves(states)
    flat = lambda pieces: int(np.ravel_multi_index(pieces, states.sizes))  # noqa: E731
    heads = [c[0][1] for c in chains]
    assert states.kept[flat(heads)]
    events = sorted({tau for c in chains for tau, _ in c[1:]})
    position = [1] * len(chains)
    for tau in events:
        new = list(heads)
        for r, c in enumerate(chains):
            while position[r] < len(c) and c[position[r]][0] == tau:
                new[r] = c[position[r]][1]
                position[r] += 1
        changed = [r for r in range(len(chains)) if new[r] != heads[r]]
        if len(changed) == 2:  # both at one instant: the mixtures are kept, one robot at a time is a path
            middle = [new[0], heads[1]]
            assert states.kept[flat(middle)]
            assert (flat(heads), flat(middle)) in moves and (flat(middle), flat(new)) in moves
        elif changed:
            assert (flat(heads), flat(new)) in moves
        assert states.kept[flat(new)]
        heads = new


point = st.tuples(st.floats(0.05, 3.95), st.floats(0.05, 2.95))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(st.lists(point, min_size=2, max_size=5), st.lists(point, min_size=2, max_size=5),
       st.floats(0.6, 1.2), st.tuples(st.floats(0.5, 1.5), st.floats(2.0, 3.5), st.floats(0.8, 2.2)))
def test_every_pair_of_paths_kept_apart_is_a_run_of_the_pieces_product(a, b, d, region):
    """Random piecewise-linear paths of two robots, d apart at every instant (exact closest approach per common
    segment), each held by a time-ordered chain of pieces (exact segment-polytope intervals): the merged chains
    stay in kept states and change by moves of the product; the start pieces are those of the start's letter."""
    n = min(len(a), len(b))
    A, B = np.array(a[:n], float), np.array(b[:n], float)
    assume(_separated(A, B, d))
    world = _small_world(4.0, 3.0, region, d, (A[0], B[0]))
    pa, pb = _pieces(world, "alice", A[0]), _pieces(world, "bob", B[0])
    states = product(world, {"alice": pa, "bob": pb})
    tol = 1e-9 * float(world.scale)
    chains = [_chain(pa, A, tol), _chain(pb, B, tol)]
    for pieces, start in ((pa, A[0]), (pb, B[0])):  # the start pieces: every piece of the start's letter holding it
        letter = world.labels_at(start) & {"a", "b"}
        holding = {k for k, P in enumerate(pieces.polytopes) if np.all(P.A @ start <= P.b + tol)}
        assert {k for k in holding if pieces.letters[k] == letter} <= set(pieces.initial) <= holding
    _run_ok(states, chains)


def test_robots_switching_letters_at_one_instant_move_together():
    """alice leaves region a as bob enters it, at the same instant, 2 m apart: the product has the move of both
    (the mixtures of old and new pieces kept), so the run's word does not show a letter between."""
    A, B = np.array([[1.5, 0.5], [2.5, 0.5]]), np.array([[2.5, 2.5], [1.5, 2.5]])
    world = _small_world(4.0, 3.0, (0.0, 2.0, 2.9), 1.0, (A[0], B[0]))
    pa, pb = _pieces(world, "alice", A[0]), _pieces(world, "bob", B[0])
    states = product(world, {"alice": pa, "bob": pb})
    tol = 1e-9 * float(world.scale)
    chains = [_chain(pa, A, tol), _chain(pb, B, tol)]
    switch = [next((tau, k) for tau, k in c if pieces.letters[k] != pieces.letters[c[0][1]])
              for c, pieces in zip(chains, (pa, pb))]
    assert switch[0][0] == pytest.approx(switch[1][0])
    flat = lambda pieces: int(np.ravel_multi_index(pieces, states.sizes))  # noqa: E731
    moves = _Moves(states)
    old = [[k for tau, k in c if tau < switch[0][0] - 1e-9][-1] for c in chains]
    assert (flat(old), flat([switch[0][1], switch[1][1]])) in moves
    _run_ok(states, chains)


# --- the corridor: unsat only with the separation, and only when narrower than d --------------------------------

def test_the_corridor_is_unsat_by_the_separation_and_the_plain_product_has_a_run():
    world = load_world(TEAMS / "corridor.json")
    formula, robots = _robots(world, SWAP)
    assert graph_proof(world, robots, formula, samples_only=False, deadline=time.perf_counter() + 60) is False
    assert separation_proof(world, robots, formula, samples_only=False, deadline=time.perf_counter() + 60) is True
    # the path between samples is not part of a samples-only plan: no claim
    assert separation_proof(world, robots, formula, samples_only=True, deadline=time.perf_counter() + 60) is None
    # a formula with X reads the sample word, a run of the same graph: the proof holds for it too
    result = plan_joint(world, parse(f"X true & {SWAP}"), timeout=30)
    assert result.status == UNSAT and result.stats.unsat_reason == UNSAT_SEPARATION


def test_a_corridor_wider_than_d_is_not_claimed_unsat():
    """1.5 m wide with d = 1: the robots pass each other side by side, so the proof finds a run (it was built,
    not skipped) and the joint search does not say unsat."""
    world = _corridor(1.5)
    formula, robots = _robots(world, SWAP)
    assert separation_proof(world, robots, formula, samples_only=False, deadline=time.perf_counter() + 60) is False
    assert plan_joint(world, formula, timeout=3).status != UNSAT


def test_the_pocket_world_keeps_a_run():
    world = load_world(TEAMS / "pocket.json")
    formula, robots = _robots(world, SWAP)
    assert separation_proof(world, robots, formula, samples_only=False, deadline=time.perf_counter() + 60) is False


def test_over_the_deadline_or_without_a_separation_nothing_is_claimed():
    world = load_world(TEAMS / "corridor.json")
    formula, robots = _robots(world, SWAP)
    assert separation_proof(world, robots, formula, samples_only=False, deadline=time.perf_counter() - 1) is None
    doc = json.loads((TEAMS / "corridor.json").read_text())
    doc["separation"] = 0
    free = World.from_dict(doc)
    formula, robots = _robots(free, SWAP)
    assert separation_proof(free, robots, formula, samples_only=False, deadline=time.perf_counter() + 60) is None


def test_the_early_separation_question_never_raises_and_claims_only_the_separation():
    """``separation_refutes`` (asked before the repair) names the separation for the corridor; at a passed
    deadline it gives no claim instead of an error."""
    from ltlplan.planner.team import separation_refutes
    from ltlplan.planner.team_proof import UNSAT_SEPARATION
    from ltlplan.spec import parse as parse_spec
    from ltlplan.world import load_world as load

    teams = Path(__file__).resolve().parent.parent / "specs" / "teams"
    world = load(teams / "corridor.json")
    formula = parse_spec((teams / "swap_corridor.ltl").read_text())
    assert separation_refutes(world, formula, samples_only=False, deadline=time.perf_counter() + 30) == UNSAT_SEPARATION
    assert separation_refutes(world, formula, samples_only=False, deadline=time.perf_counter() - 1) is None
    assert separation_refutes(world, formula, samples_only=True, deadline=time.perf_counter() + 30) is None
