"""The shapes of a world file: boxes, polygons (2D) and convex polytopes (2D or 3D).

Every shape answers the exact-geometry questions the rest of ltlplan asks:

* ``contains(p, tol=)`` — p in the closed shape grown by ``tol``;
* ``meets_segment(p, q, tol=)`` — the closed segment pq meets the *open*
  interior of the shape shrunk by ``tol`` (grazing or running along the
  boundary is not a meeting);
* ``contains_points(P, tol=)`` and ``interior_points(P)`` — ``contains``
  and ``meets_segment(p, p, tol=0)`` for each row of an ``(N, dim)`` array at
  once, with the same answers as the one-point questions (the simulation of
  many runs asks them for every sample and path point);
* ``bounds``, ``measure`` (area or volume), ``to_dict()`` (the JSON form it was read from).

:class:`PlanarSet` and :class:`EmptySet` are not read from files: they are
what inflating and eroding shapes by a robot's footprint makes
(:mod:`ltlplan.world.minkowski`) — a planar set of any topology, and nothing.

Convex shapes (:class:`Box`, :class:`ConvexPolytope`) also carry their canonical
H-representation ``A p <= b`` (unit rows, irredundant) and vertices; 2D shapes
carry a shapely ``geometry``.  Reading them from a world file is
:mod:`ltlplan.world.shape_reading`'s.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, Point
from shapely.geometry import Polygon as ShapelyPolygon

from ltlplan.world import convex

def frozen_array(a: Any) -> np.ndarray:
    """A read-only float copy of ``a`` (the arrays of the frozen geometry types)."""
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


class Shape:
    """Common interface of the world's shapes (see the module docstring)."""

    kind: str
    convex: bool
    #: Whether the set has no points at all (only an :class:`EmptySet` and an empty :class:`PlanarSet` do).
    empty: bool = False

    @property
    def dim(self) -> int:
        return len(self.bounds[0])

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - abstract
        raise NotImplementedError

    def contains(self, p, *, tol: float = 1e-9) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def meets_segment(self, p, q, *, tol: float = 1e-9) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def contains_points(self, P, *, tol: float = 1e-9) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def interior_points(self, P) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def to_dict(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError


class _ConvexShape(Shape):
    """A convex shape given by canonical ``A``, ``b`` and ``vertices``."""

    convex = True
    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray

    @cached_property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return frozen_array(self.vertices.min(axis=0)), frozen_array(self.vertices.max(axis=0))

    @cached_property
    def measure(self) -> float:
        return convex.measure(self.vertices)

    @cached_property
    def geometry(self) -> ShapelyPolygon:
        """The shape as a shapely polygon (2D only)."""
        if self.dim != 2:
            raise ValueError("a 3D shape has no shapely polygon")
        return ShapelyPolygon(self.vertices)

    def contains(self, p, *, tol: float = 1e-9) -> bool:
        return bool(np.all(self.A @ np.asarray(p, dtype=float) <= self.b + tol))

    def meets_segment(self, p, q, *, tol: float = 1e-9) -> bool:
        return convex.segment_meets_interior(self.A, self.b, np.asarray(p, float), np.asarray(q, float), tol)

    def contains_points(self, P, *, tol: float = 1e-9) -> np.ndarray:
        """Whether each row of P lies in the closed shape grown by ``tol`` (:meth:`contains`, row by row)."""
        return np.all(convex.row_products(self.A, P) <= self.b + tol, axis=-1)

    def interior_points(self, P) -> np.ndarray:
        """Whether each row of P lies in the open interior: ``meets_segment(p, p, tol=0)`` row by row."""
        return self._interior_of(convex.row_products(self.A, P))

    def _interior_of(self, alpha: np.ndarray) -> np.ndarray:
        """The point case of :func:`~ltlplan.world.convex.segment_meets_interior` for the rows ``alpha = A p``.

        With q = p the direction terms vanish: p is inside iff every row
        keeps the same rounding margin, computed in the same order.
        """
        c = self.b - 0.0 - convex.ROUNDING * (np.abs(self.b) + np.abs(alpha) + 0.0)
        return np.all(alpha < c, axis=-1)


@dataclass(frozen=True, eq=False)
class Box(_ConvexShape):
    """The axis-aligned box ``{p : lo <= p <= hi}`` (2D or 3D)."""

    lo: np.ndarray
    hi: np.ndarray
    kind = "box"

    def __post_init__(self) -> None:
        object.__setattr__(self, "lo", frozen_array(self.lo))
        object.__setattr__(self, "hi", frozen_array(self.hi))

    @cached_property
    def A(self) -> np.ndarray:
        w = len(self.lo)
        return frozen_array(np.vstack([np.eye(w), -np.eye(w)]))

    @cached_property
    def b(self) -> np.ndarray:
        return frozen_array(np.r_[self.hi, -self.lo])

    @cached_property
    def vertices(self) -> np.ndarray:
        if len(self.lo) == 2:
            (x0, y0), (x1, y1) = self.lo, self.hi
            return frozen_array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        return frozen_array(list(itertools.product(*zip(self.lo, self.hi))))

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lo, self.hi

    @cached_property
    def measure(self) -> float:
        return float(np.prod(self.hi - self.lo))

    def contains(self, p, *, tol: float = 1e-9) -> bool:
        p = np.asarray(p, dtype=float)
        return bool(np.all(p >= self.lo - tol) and np.all(p <= self.hi + tol))

    def contains_points(self, P, *, tol: float = 1e-9) -> np.ndarray:
        """Whether each row of P lies in the closed box grown by ``tol`` (:meth:`contains`, row by row)."""
        P = np.asarray(P, dtype=float)
        return np.all((P >= self.lo - tol) & (P <= self.hi + tol), axis=-1)

    def interior_points(self, P) -> np.ndarray:
        """Whether each row of P lies in the open box (the rows ``[I; -I] p`` are ``[p; -p]`` exactly)."""
        P = np.asarray(P, dtype=float)
        return self._interior_of(np.concatenate([P, -P], axis=-1))

    def to_dict(self) -> dict:
        return {"box": [[float(a), float(b)] for a, b in zip(self.lo, self.hi)]}


@dataclass(frozen=True, eq=False)
class ConvexPolytope(_ConvexShape):
    """A convex polytope, given in the file by ``halfspaces`` or by ``vertices``.

    ``A``, ``b``, ``vertices`` are canonical (see :mod:`ltlplan.world.convex`);
    ``given`` is what the file said (for :meth:`to_dict`).
    """

    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray
    kind: str  # "halfspaces" or "vertices"
    given: Any = field(repr=False)

    def __post_init__(self) -> None:
        for name in ("A", "b", "vertices"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))

    def to_dict(self) -> dict:
        if self.kind == "halfspaces":
            A, b = self.given
            return {"halfspaces": {"A": np.asarray(A).tolist(), "b": np.asarray(b).tolist()}}
        return {"vertices": np.asarray(self.given).tolist()}


@dataclass(frozen=True, eq=False)
class Polygon(Shape):
    """A simple polygon (convex or not) with optional holes, 2D only.

    ``shell`` is counter-clockwise, each hole clockwise, without repeated points.
    """

    shell: np.ndarray
    holes: tuple[np.ndarray, ...] = ()
    kind = "polygon"
    _shrunk: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "shell", frozen_array(self.shell))
        object.__setattr__(self, "holes", tuple(frozen_array(h) for h in self.holes))

    @cached_property
    def geometry(self) -> ShapelyPolygon:
        g = ShapelyPolygon(self.shell, self.holes)
        shapely.prepare(g)
        return g

    @cached_property
    def convex(self) -> bool:  # type: ignore[override]
        return not self.holes and abs(self.geometry.convex_hull.area - self.geometry.area) <= 1e-12 * self.geometry.area

    @cached_property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return frozen_array(self.shell.min(axis=0)), frozen_array(self.shell.max(axis=0))

    @cached_property
    def measure(self) -> float:
        return float(self.geometry.area)

    def contains(self, p, *, tol: float = 1e-9) -> bool:
        pt = Point(np.asarray(p, dtype=float))
        return bool(self.geometry.covers(pt)) or (tol > 0 and self.geometry.distance(pt) <= tol)

    def meets_segment(self, p, q, *, tol: float = 1e-9) -> bool:
        p, q = np.asarray(p, float), np.asarray(q, float)
        seg = Point(p) if np.array_equal(p, q) else LineString([p, q])
        if tol > 0:
            return bool(self._shrunk_by(tol).intersects(seg))
        # DE-9IM: the segment's interior or its end points meet the polygon's interior.
        matrix = shapely.relate(seg, self.geometry)
        return matrix[0] != "F" or matrix[3] != "F"

    def contains_points(self, P, *, tol: float = 1e-9) -> np.ndarray:
        """Whether each row of P lies in the closed polygon grown by ``tol`` (:meth:`contains`, row by row)."""
        return planar_contains(self.geometry, P, tol)

    def interior_points(self, P) -> np.ndarray:
        """Whether each row of P lies in the polygon's open interior: ``meets_segment(p, p, tol=0)`` row by row."""
        return planar_interior(self.geometry, P)

    def _shrunk_by(self, tol: float):
        g = self._shrunk.get(tol)
        if g is None:
            g = self.geometry.buffer(-tol)
            shapely.prepare(g)
            self._shrunk[tol] = g
        return g

    def to_dict(self) -> dict:
        out: dict = {"polygon": self.shell.tolist()}
        if self.holes:
            out["holes"] = [h.tolist() for h in self.holes]
        return out


@dataclass(frozen=True, eq=False)
class PlanarSet(Shape):
    """A closed planar set made by computation: a shapely polygon, several, or none (2D only).

    Made by :mod:`ltlplan.world.footprint` (a non-convex shape inflated or
    eroded by a footprint); it answers the same questions as :class:`Polygon`.
    """

    geometry: Any
    kind = "planar"
    convex = False

    def __post_init__(self) -> None:
        g = shapely.make_valid(self.geometry) if not self.geometry.is_valid else self.geometry
        polys = [p for p in shapely.get_parts(g) if isinstance(p, ShapelyPolygon) and p.area > 0]
        g = shapely.MultiPolygon(polys) if len(polys) > 1 else polys[0] if polys else ShapelyPolygon()
        shapely.prepare(g)
        object.__setattr__(self, "geometry", g)

    @property
    def empty(self) -> bool:  # type: ignore[override]
        return bool(self.geometry.is_empty)

    @property
    def dim(self) -> int:
        return 2

    @cached_property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        if self.empty:
            return frozen_array([np.inf, np.inf]), frozen_array([-np.inf, -np.inf])
        x0, y0, x1, y1 = self.geometry.bounds
        return frozen_array([x0, y0]), frozen_array([x1, y1])

    @cached_property
    def measure(self) -> float:
        return float(self.geometry.area)

    def contains(self, p, *, tol: float = 1e-9) -> bool:
        if self.empty:
            return False
        pt = Point(np.asarray(p, dtype=float))
        return bool(self.geometry.covers(pt)) or (tol > 0 and self.geometry.distance(pt) <= tol)

    def meets_segment(self, p, q, *, tol: float = 1e-9) -> bool:
        if self.empty:
            return False
        p, q = np.asarray(p, float), np.asarray(q, float)
        seg = Point(p) if np.array_equal(p, q) else LineString([p, q])
        if tol > 0:
            return bool(self.geometry.buffer(-tol).intersects(seg))
        matrix = shapely.relate(seg, self.geometry)
        return matrix[0] != "F" or matrix[3] != "F"

    def contains_points(self, P, *, tol: float = 1e-9) -> np.ndarray:
        """Whether each row of P lies in the closed set grown by ``tol`` (:meth:`contains`, row by row)."""
        return planar_contains(self.geometry, P, tol)

    def interior_points(self, P) -> np.ndarray:
        """Whether each row of P lies in the set's open interior: ``meets_segment(p, p, tol=0)`` row by row."""
        return planar_interior(self.geometry, P)

    def to_dict(self) -> dict:
        raise ValueError("a computed planar set has no world-file form")


@dataclass(frozen=True, eq=False)
class EmptySet(Shape):
    """The empty set of a ``dim``-dimensional world (a region too small for the robot's footprint, say)."""

    dimension: int
    kind = "empty"
    convex = True
    empty = True

    @property
    def dim(self) -> int:
        return self.dimension

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return frozen_array([np.inf] * self.dimension), frozen_array([-np.inf] * self.dimension)

    measure = 0.0

    @cached_property
    def geometry(self) -> ShapelyPolygon:
        if self.dimension != 2:
            raise ValueError("a 3D shape has no shapely polygon")
        return ShapelyPolygon()

    def contains(self, p, *, tol: float = 1e-9) -> bool:
        return False

    def meets_segment(self, p, q, *, tol: float = 1e-9) -> bool:
        return False

    def contains_points(self, P, *, tol: float = 1e-9) -> np.ndarray:
        """No row of P is in the empty set."""
        return np.zeros(np.shape(P)[:-1], dtype=bool)

    def interior_points(self, P) -> np.ndarray:
        """No row of P is in the empty set."""
        return np.zeros(np.shape(P)[:-1], dtype=bool)

    def to_dict(self) -> dict:
        raise ValueError("the empty set has no world-file form")


def planar_contains(geometry, P, tol: float) -> np.ndarray:
    """Whether each row of the (N, 2) array P lies in the closed planar ``geometry`` grown by ``tol``.

    ``covers`` of a point is ``intersects`` of it, which shapely answers for
    many coordinates at once; ``tol > 0`` adds the points within ``tol`` of it.
    """
    P = np.asarray(P, dtype=float)
    if geometry.is_empty:
        return np.zeros(P.shape[:-1], dtype=bool)
    inside = shapely.intersects_xy(geometry, P[..., 0], P[..., 1])
    if tol > 0:
        inside = inside | (shapely.distance(geometry, shapely.points(P)) <= tol)
    return np.asarray(inside, dtype=bool)


def planar_interior(geometry, P) -> np.ndarray:
    """Whether each row of the (N, 2) array P lies in the open interior of the planar ``geometry``.

    A point meets the interior of a polygon (the DE-9IM test of
    ``meets_segment``) exactly when the polygon ``contains`` it.
    """
    P = np.asarray(P, dtype=float)
    if geometry.is_empty:
        return np.zeros(P.shape[:-1], dtype=bool)
    return np.asarray(shapely.contains_xy(geometry, P[..., 0], P[..., 1]), dtype=bool)
