"""The verifier's geometry: samples and path pieces against the world's pieces.

A path piece γ_t between samples t and t+1 is given by its control points
(:func:`ltlplan.world.paths.control_points`: a chord, or for the named double
integrator and the unicycle's flat model the zero-order-hold arc as a
quadratic Bézier curve).  :func:`world_pieces` cuts
the world into closed convex pieces (what blocks the path, and each region);
:func:`sample_safety`, :func:`piece_safety` and :func:`piece_labels` are items 4
and 5 of :mod:`ltlplan.verify.verifier` (a message saying what is wrong, or None),
exact for chords and decided by de Casteljau subdivision for arcs
(:mod:`ltlplan.verify.geometry`), each against the candidate pieces that
:mod:`ltlplan.verify.index` finds for all samples or all pieces at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ltlplan.verify import geometry as geo
from ltlplan.verify.index import BoxIndex, index_of, owned_pieces, piece_box


@dataclass(frozen=True, eq=False)
class Blocker:
    """A closed set the path must not meet: an obstacle, or the closure of the workspace's outside.

    For a robot with a footprint F the pieces are those of the set ⊕ F (the
    positions where the body meets it) and ``body`` names the footprint.
    """

    name: str  # "the workspace" or "obstacle NAME"
    shape: object
    pieces: tuple[geo.Piece, ...]
    outside: bool  # True: the set is the shape's outside (the workspace)
    body: str | None = None  # the footprint in words, or None for a point robot

    def depth(self, p) -> float:
        """Signed distance of p into the set (> 0 inside it), exact (shapely in 2D, facets in 3D).

        With a footprint: the largest depth of p in a piece of the set ⊕ F
        (exact for a convex set; for a union at most the depth in the union).
        """
        if self.body is not None:
            return max(piece.depth(p) for piece in self.pieces)
        d = geo.boundary_distance(self.shape, p)
        inside = self.shape.contains(np.asarray(p, dtype=float), tol=0.0)
        return -d if inside == self.outside else d


@dataclass(frozen=True, eq=False)
class WorldPieces:
    """The world cut into closed convex pieces: what blocks the path, and each region's label set.

    ``blocker_index`` and ``region_index`` hold the pieces' axis boxes (in the
    order of ``blockers``' pieces, and of the regions' pieces in name order;
    ``blocker_of`` and ``region_of`` name each box's owner) so that a check
    tests every box in one vectorized step and visits only the candidates;
    ``indexed=False`` visits every piece (the reference the index must agree with).
    """

    blockers: tuple[Blocker, ...]
    regions: Mapping[str, tuple[geo.Piece, ...]]
    blocker_index: BoxIndex | None = None
    blocker_of: np.ndarray | None = None  # (n,) the blocker of each indexed piece
    region_index: BoxIndex | None = None
    region_of: np.ndarray | None = None  # (n,) the region (its place in name order) of each indexed piece

    def blocker_candidates(self, pts: np.ndarray, margin: float):
        """``(blocker, its candidate pieces)`` in blocker order, for the blockers with a candidate."""
        return self.near(np.atleast_2d(np.asarray(pts, dtype=float))[None], margin).blockers(0)

    def region_candidates(self, pts: np.ndarray, margin: float) -> dict[str, tuple[geo.Piece, ...]]:
        """The regions whose pieces the points' hull may come within ``margin`` of, each with those pieces.

        A region left out has no such piece; unindexed, every region with all its pieces.
        """
        return self.near(np.atleast_2d(np.asarray(pts, dtype=float))[None], margin).regions(0)

    def near(self, sets: np.ndarray, margin: float) -> "Near":
        """The candidates of each point set ``sets[t]`` ((T, k, w): every sample, or every piece's control points)."""
        if self.blocker_index is None:
            return Near(self, None, None)
        return Near(self, self.blocker_index.candidates_each(sets, margin),
                    self.region_index.candidates_each(sets, margin))


@dataclass(frozen=True, eq=False)
class Near:
    """The candidate pieces of each of T point sets, found for all of them at once (:meth:`WorldPieces.near`).

    ``blocker_mask`` and ``region_mask`` are (T, n) rows of
    :meth:`BoxIndex.candidates_each`; None (an unindexed world) keeps every piece.
    """

    g: WorldPieces
    blocker_mask: np.ndarray | None
    region_mask: np.ndarray | None

    def blockers(self, t: int) -> list[tuple[Blocker, tuple[geo.Piece, ...]]]:
        """``(blocker, its candidate pieces)`` for set t, in blocker order, for the blockers with a candidate."""
        g = self.g
        if self.blocker_mask is None:
            return [(bl, bl.pieces) for bl in g.blockers]
        return [(g.blockers[k], pcs) for k, pcs in owned_pieces(self.blocker_mask[t], g.blocker_of,
                                                          lambda k: g.blockers[k].pieces)]

    def regions(self, t: int) -> dict[str, tuple[geo.Piece, ...]]:
        """The regions with a candidate piece for set t, each with those pieces."""
        g = self.g
        if self.region_mask is None:
            return dict(g.regions)
        names = sorted(g.regions)
        return {names[k]: pcs for k, pcs in owned_pieces(self.region_mask[t], g.region_of, lambda k: g.regions[names[k]])}


def world_pieces(world, *, indexed: bool = True) -> WorldPieces:
    """The pieces of ``world``: made per verification (a few milliseconds; no cache to go stale).

    With a robot footprint the blockers are inflated by it and the regions
    are the label sets (``world.label_shapes``).
    """
    fp = world.robot.footprint
    body = None if fp.is_point else f"the footprint ({fp.describe(world.dim)})"
    blockers = [Blocker("the workspace", world.workspace, geo.outside_pieces(world.workspace, fp), True, body)]
    blockers += [Blocker(f"obstacle {ob.name}", ob.shape, geo.pieces_of(ob.shape, fp), False, body) for ob in world.obstacles]
    regions = {name: geo.pieces_of(shape) for name, shape in world.label_shapes.items()}
    if not indexed:
        return WorldPieces(tuple(blockers), regions)
    blocker_index, blocker_of = index_of([bl.pieces for bl in blockers], world.dim)
    region_index, region_of = index_of([regions[r] for r in sorted(regions)], world.dim)
    return WorldPieces(tuple(blockers), regions, blocker_index, blocker_of, region_index, region_of)


# ---------------------------------------------------------------------------- geometry checks


def _near_start_margins(piece: geo.Piece, p0: np.ndarray, eps: float) -> np.ndarray:
    """Row margins for a path that may touch the piece at x0's position: 0 on the rows x0 lies on, eps elsewhere.

    A path that starts on a wall leaves it at any angle, so it stays within eps
    of that wall for a while: only the exact rows through x0 are not grown.
    A round piece has one margin: 0 when the body at x0 touches it, else eps.
    """
    if piece.round:
        return np.array([0.0 if abs(piece.depth(p0)) <= eps else eps])
    m = np.full(piece.b.shape, eps)
    s = piece.slack(p0)[:, 0]
    if np.all(s >= -eps):
        m[np.abs(s) <= eps] = 0.0
    return m


def _leaves_from_start(piece: geo.Piece, ctrl: np.ndarray, p0: np.ndarray, eps: float) -> bool:
    """Whether γ starts at x0's position on a row of ``piece`` and lies strictly outside that row for all s in (0, 1].

    Along γ a row's slack is the quadratic Bézier of its control points'
    slacks ``τ_0, τ_1, τ_2`` (a chord's middle one is their mean), so with
    ``τ_0 ≈ 0`` it is ``2s(1-s) τ_1 + s² τ_2``: negative on (0, 1] when
    ``τ_1 <= 0`` and ``τ_2 < 0``.  Then γ meets the (convex) piece at x0's
    position only, which the semantics allows.  A robot that starts on a wall
    and moves along it leaves it quadratically: within eps of the wall for a
    while, which the interval search alone would call touching.
    """
    if not np.allclose(ctrl[0], p0, rtol=0.0, atol=eps):
        return False
    pts = ctrl if len(ctrl) == 3 else np.vstack([ctrl[0], (ctrl[0] + ctrl[-1]) / 2, ctrl[-1]])
    tiny = 1e-6 * eps  # rounding of the control points: a dip of that size is no contact
    if piece.round:
        # The body touches the round piece at x0 from outside: the tangent plane through the body's nearest
        # point y (normal n from y to x0) bounds the distance, d(x) >= n·(x - y); its slack n·(x - y) - r
        # is the row above, now >= 0 outside, so the path leaves when tau_1 >= 0 and tau_2 > 0.
        d, y = piece.body.nearest(ctrl[0])
        if d <= 0 or abs(d - piece.radius) > eps:
            return False
        n = (ctrl[0] - y) / d
        tau = (pts - y) @ n - piece.radius
        return bool(tau[1] >= -tiny and tau[2] > tiny)
    tau = piece.slack(pts)  # (rows, 3); >= 0 inside
    return bool(np.any((np.abs(tau[:, 0]) <= eps) & (tau[:, 1] <= tiny) & (tau[:, 2] < -tiny)))


def _near(ctrl: np.ndarray, iv: geo.Interval, p0: np.ndarray, eps: float) -> bool:
    """Whether the sub-piece on iv lies within eps of p0 (its control points do; the hull then does)."""
    sub = geo.restrict(ctrl, iv.lo, iv.hi)
    return bool(np.all(np.linalg.norm(sub - p0, axis=1) <= eps))


def _deepest(blocker: Blocker, ctrl: np.ndarray, iv: geo.Interval) -> tuple[float, float]:
    """(depth, s): the deepest point of γ on iv inside the blocker (exact signed distance at 33 points)."""
    ss = np.linspace(iv.lo, iv.hi, 33)
    depths = [blocker.depth(geo.path_point(ctrl, s)) for s in ss]
    k = int(np.argmax(depths))
    return float(depths[k]), float(ss[k])


def sample_safety(g: WorldPieces, p: np.ndarray, eps: float, candidates=None) -> str | None:
    """Whether the sample p lies in free space, at distance > eps from its boundary (a message), else None.

    ``candidates``: ``g.blocker_candidates(p, eps)`` when the caller found them already (:meth:`Near.blockers`).
    """
    for bl, pieces in g.blocker_candidates(p, eps) if candidates is None else candidates:
        if any(piece.depth(p) >= -eps for piece in pieces):
            d = bl.depth(p)
            ob = bl.name[len("obstacle "):]
            if bl.body is not None:
                if bl.outside:
                    return (f"puts {bl.body} outside the workspace (by {d:.3g})" if d > eps
                            else f"brings {bl.body} onto the boundary of the workspace (within {eps:.3g})")
                return (f"makes {bl.body} overlap obstacle {ob} (by {d:.3g})" if d > eps
                        else f"brings {bl.body} onto the boundary of obstacle {ob} (within {eps:.3g})")
            if bl.outside:
                return f"is outside the workspace (by {d:.3g})" if d > eps else f"lies on the boundary of the workspace (within {eps:.3g})"
            return f"is inside obstacle {ob} (by {d:.3g})" if d > eps else f"lies on the boundary of obstacle {ob} (within {eps:.3g})"
    return None


def piece_safety(g: WorldPieces, ctrl: np.ndarray, p0: np.ndarray, eps: float, candidates=None) -> str | None:
    """Whether the path piece stays in free space, touching its boundary only at x0's position (a message), else None.

    ``candidates``: ``g.blocker_candidates(ctrl, eps)`` when the caller found them already (:meth:`Near.blockers`).
    """
    res = eps / 8
    for bl, pieces in g.blocker_candidates(ctrl, eps) if candidates is None else candidates:
        name = bl.name
        bad = []
        for piece in pieces:
            if _leaves_from_start(piece, ctrl, p0, eps):
                continue
            # one sure violation away from x0 settles it (a round piece's subdivision stops there)
            ivs = geo.piece_intervals(piece, ctrl, _near_start_margins(piece, p0, eps), resolution=res,
                                      stop=lambda iv: not _near(ctrl, iv, p0, eps))
            bad += [iv for iv in ivs if not _near(ctrl, iv, p0, eps)]
        if not bad:
            continue
        sure = [iv for iv in bad if iv.kind == "in"]
        if not sure:
            iv = bad[0]
            s = (iv.lo + iv.hi) / 2
            why = "the subdivision budget ran out" if iv.kind == "undecided" else f"the subdivision reached {res:.3g}"
            who = "" if bl.body is None else f" with {bl.body}"
            return (
                f"cannot be shown clear of {name}{who}: near {fmt_point(geo.path_point(ctrl, s))} (s = {s:.6g}) it passes"
                f" within {eps + res:.3g} of it and {why}"
            )
        if bl.body is not None:  # a round piece's search stopped at its first violation: look along the whole piece
            sure = sure + [geo.Interval(0.0, 1.0)]
        depth, s = max(_deepest(bl, ctrl, iv) for iv in sure)
        x = fmt_point(geo.path_point(ctrl, s))
        if bl.body is not None:
            if depth > eps:
                where = "out of the workspace" if bl.outside else f"into {name}"
                return f"takes {bl.body} {where} (by {depth:.3g} at {x}, s = {s:.6g})"
            return (
                f"brings {bl.body} onto the boundary of {name} at {x} (s = {s:.6g}, within {eps:.3g}): the footprint may"
                " touch the free space's boundary only at x0's position"
            )
        if depth > eps:
            if bl.outside:
                return f"leaves the workspace (by {depth:.3g} at {x}, s = {s:.6g})"
            return f"crosses {name} (enters it by {depth:.3g} at {x}, s = {s:.6g})"
        return (
            f"touches the boundary of {name} at {x} (s = {s:.6g}, within {eps:.3g}): a path may touch the"
            " free space's boundary only at x0's position"
        )
    return None


#: A switch of a path piece's labels: ``(s, region, "enters" | "leaves")``.
Event = tuple[float, str, str]


def piece_labels(g: WorldPieces, ctrl, w0: frozenset, w1: frozenset, ap: frozenset, p0, eps: float) -> str | None:
    """The faithfulness of one path piece's labels (item 5 of the module docstring)."""
    bad, events = piece_events(g, ctrl, w0, w1, ap, p0, eps)
    return bad or switch_problem([(s, r, kind, ctrl) for s, r, kind in events], eps)


def piece_events(g: WorldPieces, ctrl, w0: frozenset, w1: frozenset, ap: frozenset, p0,
                 eps: float, candidates=None) -> tuple[str | None, tuple[Event, ...]]:
    """Each region of ``ap`` along one path piece: a message if it is not [0,1], empty, [0,s*] or [s*,1], else the switches.

    The switches are the s* of the regions the piece leaves or enters (``w0`` the labels at s = 0, ``w1`` at s = 1).
    ``candidates``: ``g.region_candidates(ctrl, eps)`` when the caller found them already (:meth:`Near.regions`).
    """
    found = _events(g, ctrl, w0, w1, ap, p0, eps, g.region_candidates(ctrl, eps) if candidates is None else candidates)
    return (found, ()) if isinstance(found, str) else (None, found)


def _events(g: WorldPieces, ctrl, w0: frozenset, w1: frozenset, ap: frozenset, p0, eps: float,
            near: Mapping[str, tuple[geo.Piece, ...]]) -> str | tuple[Event, ...]:
    res = eps / 8
    leave: list[tuple[str, float]] = []
    enter: list[tuple[str, float]] = []

    def at(s: float, ref: float) -> bool:
        return float(np.linalg.norm(geo.path_point(ctrl, s) - geo.path_point(ctrl, ref))) <= eps

    def where(s: float) -> str:
        return f"{fmt_point(geo.path_point(ctrl, s))} (s = {s:.6g})"

    for r in sorted(ap & (w0 | w1 | set(near))):  # a region of neither sample with no candidate is not met
        pieces = near.get(r, ())
        ivs = geo.merge([iv for pc in pieces for iv in geo.piece_intervals(pc, ctrl, eps, resolution=res)], ctrl, eps)
        if any(iv.kind == "undecided" for iv in ivs):
            iv = next(iv for iv in ivs if iv.kind == "undecided")
            return f"cannot decide whether the path is in region {r!r} near {where((iv.lo + iv.hi) / 2)}: the subdivision budget ran out"
        if r in w0 and r in w1:
            if len(ivs) != 1 or not at(ivs[0].lo, 0.0) or not at(ivs[0].hi, 1.0):
                s = _first_gap(ivs)
                return f"the path leaves region {r!r} at {where(s)} although both its samples lie in {r!r}"
        elif r not in w0 and r not in w1:
            if not ivs:
                continue
            hits = [
                iv
                for pc in pieces
                for iv in geo.piece_intervals(pc, ctrl, _near_start_margins(pc, p0, eps), resolution=res)
                if not _near(ctrl, iv, p0, eps)
            ]
            if hits:
                iv = min(hits, key=lambda i: i.lo)
                return f"the path meets region {r!r} at {where((iv.lo + iv.hi) / 2)} although neither of its samples lies in {r!r}"
        elif r in w0:
            if len(ivs) != 1 or not at(ivs[0].lo, 0.0):
                s = _first_gap(ivs)
                return f"the path leaves region {r!r} at {where(s)} and comes back into it before the next sample"
            leave.append((r, ivs[0].hi))
        else:
            if len(ivs) != 1 or not at(ivs[-1].hi, 1.0):
                iv = ivs[0] if ivs else None
                s = iv.lo if iv else 0.0
                return f"the path enters region {r!r} at {where(s)}, leaves it and comes back before the next sample"
            enter.append((r, ivs[0].lo))
    events = [(s, r, "leaves") for r, s in leave] + [(s, r, "enters") for r, s in enter]
    return tuple(sorted(events))


def switch_problem(events, eps: float, *, resolution: float | None = None) -> str | None:
    """Whether switches ``(s, region, kind, ctrl)`` on one step happen at more than one point (a message), else None.

    Two switches are one point when the paths they lie on (``ctrl``: each switch's own piece, so the switches
    of several robots can be merged) each move less than the verifier's rounding between their parameters:
    ``|γ(s_first) − γ(s_last)| <= 2(√w + 1)·eps + 2·res`` on both pieces.
    """
    if len(events) <= 1:
        return None
    res = eps / 8 if resolution is None else resolution
    first, last = min(events, key=lambda e: e[0]), max(events, key=lambda e: e[0])
    w = first[3].shape[1]
    limit = 2 * (math.sqrt(w) + 1) * eps + 2 * res
    gaps = [float(np.linalg.norm(geo.path_point(c, first[0]) - geo.path_point(c, last[0]))) for c in (first[3], last[3])]
    gap = max(gaps)
    if gap <= limit:
        return None
    where = lambda e: f"{fmt_point(geo.path_point(e[3], e[0]))} (s = {e[0]:.6g})"
    return (
        f"the labels switch more than once: the path {first[2]} {first[1]!r} at {where(first)} but {last[2]}"
        f" {last[1]!r} at {where(last)} ({gap:.3g} apart); between samples the labels may change at one point only"
    )


def switch_order(switches, eps: float, *, resolution: float | None = None) -> tuple[tuple[str, ...], ...]:
    """The owners of switch points ``(s, owner, ctrl)`` on one step in the order of s, those at one point together.

    Each owner (a robot) switches at one point of its piece (:func:`switch_problem` on its own switches); here the
    points of several owners are ordered.  Two are one point by :func:`switch_problem`'s rule (both pieces move
    less than the verifier's rounding between them): a group starts at its earliest point and takes every later
    point that is one point with it, so the groups' orders are those the rounding can tell apart.
    """
    groups: list[list[tuple]] = []
    for e in sorted(switches, key=lambda e: e[0]):
        if groups and switch_problem([(groups[-1][0][0], "", "", groups[-1][0][2]), (e[0], "", "", e[2])], eps,
                                     resolution=resolution) is None:
            groups[-1].append(e)
        else:
            groups.append([e])
    return tuple(tuple(e[1] for e in g) for g in groups)


def _first_gap(ivs: list[geo.Interval]) -> float:
    """A parameter outside the intervals (for messages): the first gap of their union in [0, 1]."""
    s = 0.0
    for iv in ivs:
        if iv.lo > s:
            break
        s = max(s, iv.hi)
    return min(1.0, s)




def fmt_point(p) -> str:
    """A point for messages: its coordinates to 6 significant digits."""
    return "(" + ", ".join(f"{float(x):.6g}" for x in p) + ")"


__all__ = ["Blocker", "BoxIndex", "piece_box", "WorldPieces", "world_pieces",
           "sample_safety", "piece_safety", "piece_labels", "piece_events", "switch_problem", "switch_order", "Event",
           "fmt_point"]
