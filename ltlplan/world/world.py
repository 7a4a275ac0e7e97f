"""The world: workspace, obstacles, labelled regions and the robot, read from JSON.

A world file (format: ``docs/world-format.md``) is validated completely when
read: every problem is a :class:`~ltlplan.errors.WorldError` naming the file
and the JSON path; suspicious but usable input draws an
:class:`~ltlplan.errors.LtlplanWarning`.

The exact-geometry predicates (``in_workspace``, ``obstacle_hit``,
``labels_at``) look at the shapes themselves, never at the abstraction, so the
plan verifier can use them as an independent judge.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from ltlplan.errors import WorldError
from ltlplan.world import convex
from ltlplan.world.minkowski import erode_shape, overlap, protrusion, workspace_core
from ltlplan.world.models import Robot, read_robot
from ltlplan.world.reading import MIN_WORKSPACE_WIDTH, Reader, index_path, key_path, read_json_file
from ltlplan.world.shape_reading import point_text, read_shape
from ltlplan.world.shapes import Box, Shape
from ltlplan.world.team import TeamAtom, check_start_separation, read_robots, read_separation, read_team_atoms

#: Shapes thinner than this fraction of the workspace diagonal are degenerate.
RELATIVE_TOLERANCE = 1e-9
#: A footprint may overlap a shape by this fraction of the workspace diagonal (rounding) and still touch it only.
TOUCH_TOLERANCE = 1e-11
#: :meth:`World.point_clashes`' code of a point outside the workspace.
OUTSIDE = -2


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A named obstacle; ``shape`` is its exact geometry (a closed set; its interior is forbidden)."""

    name: str
    shape: Shape

    @property
    def kind(self) -> str:
        return self.shape.kind


@dataclass(frozen=True, eq=False)
class World:
    """A validated world.

    ``dim`` is 2 or 3; ``workspace`` a :class:`Box` or (2D) :class:`Polygon`;
    ``obstacles`` in file order (default names ``"obstacles[i]"``); ``regions``
    a read-only mapping name → shape in file order (regions are closed sets,
    may overlap and are not obstacles); ``source`` the file it came from.

    A one-robot world has ``robot`` and ``robots == {"robot": robot}``; a team
    world (``"robots"`` in the file, :mod:`ltlplan.world.team`) has ``robot``
    None, its robots by name in ``robots``, the ``separation`` d and the
    ``team_atoms``.  ``is_team`` tells them apart; :meth:`view` is one robot's
    own world.

    ``tolerance_scale`` is the length the relative tolerances are measured in
    (None: the workspace's diagonal; a configuration-space world keeps the
    scale of the world it was made from).  With a robot footprint,
    :attr:`label_shapes` are the sets where each region holds for the robot's
    position: the regions themselves (``region_mode`` ``"point"``) or the
    positions where the whole footprint lies in them (``"footprint"``: the
    region eroded by the footprint, exact; a disc or ball needs convex regions
    for that, else :class:`WorldError`).
    """

    dim: int
    workspace: Shape
    obstacles: tuple[Obstacle, ...]
    regions: Mapping[str, Shape]
    robot: Robot | None = None
    source: str | None = None
    description: str | None = None
    tolerance_scale: float | None = None
    _scale: float = field(default=0.0, repr=False)
    robots: Mapping[str, Robot] = field(default_factory=dict)
    separation: float = 0.0
    team_atoms: Mapping[str, TeamAtom] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        object.__setattr__(self, "regions", MappingProxyType(dict(self.regions)))
        # dataclasses.replace(world, robot=r) hands the old {"robot": ...} back: a one-robot world's robots follow its robot
        if self.robot is None and not self.robots or self.robot is not None and set(self.robots) - {"robot"}:
            raise ValueError("a world has either one robot (robot) or a team (robots), not both and not neither")
        robots = {"robot": self.robot} if self.robot is not None else dict(self.robots)
        object.__setattr__(self, "robots", MappingProxyType(robots))
        object.__setattr__(self, "separation", float(self.separation))
        object.__setattr__(self, "team_atoms", MappingProxyType(dict(self.team_atoms)))
        if self.robot is not None and (self.separation or self.team_atoms):
            raise ValueError("separation and team atoms need a team (robots)")
        lo, hi = self.workspace.bounds
        scale = self.tolerance_scale
        object.__setattr__(self, "_scale", float(np.linalg.norm(np.asarray(hi) - np.asarray(lo))) if scale is None else float(scale))
        for name, robot in self.robots.items():
            if robot.region_mode == "footprint" and robot.footprint.kind == "round":
                for region, shape in self.regions.items():
                    if not shape.convex:
                        where = "robot" if self.robot is not None else f"robots.{name}"
                        raise WorldError(
                            f"region_mode 'footprint' with a round footprint needs convex regions, and region '{region}' is "
                            "not convex (the positions where a disc fits in it have round corners); split it into convex "
                            "regions, or give the robot 'half_widths'", source=self.source, path=f"{where}.region_mode")

    # -- construction -------------------------------------------------------

    @classmethod
    def from_dict(cls, d: Any, *, source: str | None = None) -> "World":
        """Validate a world given as parsed JSON (see ``docs/world-format.md``)."""
        with np.errstate(all="ignore"):  # the validators report out-of-range numbers themselves
            return _read_world(Reader(source), d)

    def to_dict(self) -> dict:
        """The world as JSON-ready data; ``World.from_dict(w.to_dict())`` rebuilds it."""
        out: dict[str, Any] = {}
        if self.description is not None:
            out["description"] = self.description
        out["workspace"] = self.workspace.to_dict()
        out["obstacles"] = []
        for i, ob in enumerate(self.obstacles):
            entry = {} if ob.name == f"obstacles[{i}]" else {"name": ob.name}
            entry.update(ob.shape.to_dict())
            out["obstacles"].append(entry)
        out["regions"] = {name: shape.to_dict() for name, shape in self.regions.items()}
        if not self.is_team:
            out["robot"] = self.robot.to_dict()
            return out
        out["robots"] = {name: robot.to_dict() for name, robot in self.robots.items()}
        if self.separation:
            out["separation"] = self.separation
        if self.team_atoms:
            out["team_atoms"] = {name: atom.to_dict() for name, atom in self.team_atoms.items()}
        return out

    @property
    def is_team(self) -> bool:
        """Whether the world was given ``robots`` (a team, possibly of one) rather than one ``robot``."""
        return self.robot is None

    def view(self, name: str) -> "World":
        """Robot ``name``'s own world: the same workspace, obstacles and regions with that robot alone."""
        return World(dim=self.dim, workspace=self.workspace, obstacles=self.obstacles, regions=self.regions,
                     robot=self.robots[name], source=self.source, description=self.description,
                     tolerance_scale=self.tolerance_scale)

    @property
    def scale(self) -> float:
        """The length of the workspace's bounding-box diagonal (the unit of the relative tolerances)."""
        return self._scale

    @cached_property
    def label_shapes(self) -> Mapping[str, Shape]:
        """Region name → the closed set of positions where the region holds for the robot (see the class docstring).

        Exact: ``region ⊖ footprint`` in ``"footprint"`` mode (an
        :class:`~ltlplan.world.shapes.EmptySet` when the footprint fits nowhere
        in it with more than 1e-9 of the scale to spare), the region itself
        otherwise (and for a team world: each robot's are its :meth:`view`'s).
        """
        robot = self.robot
        if robot is None or robot.region_mode != "footprint" or robot.footprint.is_point:
            return self.regions
        tol = RELATIVE_TOLERANCE * self.scale
        return MappingProxyType({name: erode_shape(shape, robot.footprint, "outer", tol) for name, shape in self.regions.items()})

    # -- exact-geometry predicates -------------------------------------------

    def in_workspace(self, p, *, tol: float = 1e-9) -> bool:
        """Whether p lies in the closed workspace grown by ``tol``."""
        return self.workspace.contains(_point(p, self.dim), tol=tol)

    def obstacle_hit(self, p, q, *, tol: float = 1e-9) -> str | None:
        """The name of the first obstacle whose open interior (shrunk by ``tol``) meets the closed segment pq.

        A segment that only grazes an obstacle or runs along its boundary does
        not hit it; ``p == q`` asks about the point.  None if no obstacle is hit.
        """
        p, q = _point(p, self.dim), _point(q, self.dim)
        lo, hi = np.minimum(p, q), np.maximum(p, q)
        for ob in self.obstacles:
            olo, ohi = ob.shape.bounds
            if np.any(hi < olo) or np.any(lo > ohi):
                continue
            if ob.shape.meets_segment(p, q, tol=tol):
                return ob.name
        return None

    def labels_at(self, p, *, tol: float = 1e-9) -> frozenset[str]:
        """The names of the regions that hold at position p: whose closed label set (:attr:`label_shapes`) grown by ``tol`` contains p."""
        p = _point(p, self.dim)
        return frozenset(name for name, shape in self.label_shapes.items() if shape.contains(p, tol=tol))

    def labels_of_points(self, P, names, *, tol: float = 1e-9) -> np.ndarray:
        """The (N, len(names)) table of :meth:`labels_at` for the N rows of P: column j whether ``names[j]`` holds there."""
        P = np.asarray(P, dtype=float).reshape(-1, self.dim)
        shapes = self.label_shapes
        out = np.zeros((len(P), len(names)), dtype=bool)
        for j, name in enumerate(names):
            out[:, j] = shapes[name].contains_points(P, tol=tol)
        return out

    def point_clashes(self, P) -> np.ndarray:
        """:meth:`body_clash` of a point robot for the N rows of P at once, as codes.

        Per row: ``-1`` in free space, ``OUTSIDE`` (-2) outside the closed
        workspace, else the index in :attr:`obstacles` of the first obstacle
        whose open interior holds the point — the obstacle :meth:`body_clash`
        names.  Only for a point robot (a footprint's overlap is
        :meth:`body_clash`'s alone).
        """
        if self.robot is None or not self.robot.footprint.is_point:
            raise ValueError("point_clashes is for a point robot; ask body_clash about a footprint")
        P = np.asarray(P, dtype=float).reshape(-1, self.dim)
        codes = np.where(self.workspace.contains_points(P, tol=0.0), -1, OUTSIDE)
        for i, ob in enumerate(self.obstacles):
            olo, ohi = ob.shape.bounds
            # obstacle_hit's box test first, then the exact one on the points it leaves
            near = np.flatnonzero((codes == -1) & np.all((P >= olo) & (P <= ohi), axis=1))
            if near.size:
                codes[near[ob.shape.interior_points(P[near])]] = i
        return codes

    def body_clash(self, p, robot: Robot | None = None) -> str | None:
        """What ``robot``'s footprint at position p overlaps (exactly), in words; None when it is in free space.

        ``robot`` defaults to the world's.  The body may touch the workspace's
        boundary and the obstacles (up to rounding, ``TOUCH_TOLERANCE`` of the
        scale), not reach past them.  For a point robot this is
        :meth:`in_workspace` and :meth:`obstacle_hit` with no tolerance.
        """
        p = _point(p, self.dim)
        fp = (self.robot if robot is None else robot).footprint
        if fp.is_point:
            if not self.in_workspace(p, tol=0.0):
                return "is outside the workspace"
            hit = self.obstacle_hit(p, p, tol=0.0)
            return None if hit is None else f"is inside obstacle '{hit}'"
        tol = RELATIVE_TOLERANCE * self.scale
        touch = TOUCH_TOLERANCE * self.scale
        body = f"the footprint ({fp.describe(self.dim)})"
        d = protrusion(self.workspace, fp, p, tol)
        if d > touch:
            return f"puts {body} {d:.3g} outside the workspace"
        for ob in self.obstacles:
            d = overlap(ob.shape, fp, p, tol)
            if d > touch:
                return f"makes {body} overlap obstacle '{ob.name}' (by {d:.3g})"
        return None


def _point(p, dim: int) -> np.ndarray:
    p = np.asarray(p, dtype=float).reshape(-1)
    if p.shape != (dim,):
        raise ValueError(f"expected a point with {dim} coordinates, got {p.shape[0]}")
    return p


def load_world(path: str | os.PathLike) -> World:
    """Read and validate a world file; bad input raises :class:`~ltlplan.errors.WorldError`.

    The error's ``source`` is ``path`` as given; unreadable files raise OSError.
    """
    source, data = read_json_file(path)
    return World.from_dict(data, source=source)


# ---------------------------------------------------------------------------
# Validation


def _read_world(rd: Reader, d: Any) -> World:
    """The world of a parsed world file, every check failing at the offending path."""
    rd.obj(d, "", required=("workspace",),
           optional=("robot", "robots", "separation", "team_atoms", "obstacles", "regions", "description"))
    if "robot" in d and "robots" in d:
        rd.fail("robots", "give either 'robot' (one robot) or 'robots' (a team), not both")
    if "robot" not in d and "robots" not in d:
        rd.fail("", "missing key 'robot' (or 'robots' for a team)")
    for key in ("separation", "team_atoms"):
        if key in d and "robots" not in d:
            rd.fail(key, f"'{key}' is for a team: give 'robots' instead of 'robot'")
    description = rd.string(d["description"], "description") if "description" in d else None

    workspace, tol = _read_workspace(rd, d["workspace"])
    dim = workspace.dim
    obstacles = _read_obstacles(rd, d.get("obstacles", []), dim=dim, tol=tol)
    regions: dict[str, Shape] = {}
    raw_regions = d.get("regions", {})
    rd.obj(raw_regions, "regions", optional=tuple(raw_regions) if isinstance(raw_regions, dict) else ())
    for name, item in raw_regions.items():
        path = key_path("regions", name)
        if not name:
            rd.fail("regions", "a region name must not be empty")
        regions[name] = read_shape(rd, item, path, dim=dim, tol=tol)
        _check_region_name(rd, name, path)

    if "robot" in d:
        robot = read_robot(rd, d["robot"], "robot", dim=dim)
        world = World(dim=dim, workspace=workspace, obstacles=tuple(obstacles), regions=regions, robot=robot,
                      source=rd.source, description=description)
        _check_start(rd, world, robot, "robot.x0")
    else:
        robots = read_robots(rd, d["robots"], "robots", dim=dim, regions=regions)
        separation = read_separation(rd, d["separation"], "separation") if "separation" in d else 0.0
        team_atoms = read_team_atoms(rd, d.get("team_atoms", {}), "team_atoms", regions=regions, robots=robots)
        world = World(dim=dim, workspace=workspace, obstacles=tuple(obstacles), regions=regions, source=rd.source,
                      description=description, robots=robots, separation=separation, team_atoms=team_atoms)
        for name, robot in robots.items():
            _check_start(rd, world, robot, key_path(key_path("robots", name), "x0"))
        check_start_separation(rd, robots, separation, "robots")
    _check_regions_reachable(rd, world, tol)
    return world


def _read_workspace(rd: Reader, value: Any) -> tuple[Shape, float]:
    """The workspace and the world's degeneracy tolerance (relative to the workspace's size)."""
    workspace = read_shape(rd, value, "workspace", dim=None, tol=0.0)
    dim = workspace.dim
    lo, hi = workspace.bounds
    widths = np.asarray(hi) - np.asarray(lo)
    if np.min(widths) < MIN_WORKSPACE_WIDTH:
        rd.fail("workspace", f"too small: {float(np.min(widths)):g} m wide along axis {int(np.argmin(widths))}, "
                f"below the limit {MIN_WORKSPACE_WIDTH:g} m (the limits are in docs/world-format.md)")
    tol = RELATIVE_TOLERANCE * float(np.linalg.norm(np.asarray(hi) - np.asarray(lo)))
    if isinstance(workspace, Box):  # re-read with the tolerance now known
        workspace = read_shape(rd, value, "workspace", dim=dim, tol=tol)
    return workspace, tol


def _read_obstacles(rd: Reader, value: Any, *, dim: int, tol: float) -> list[Obstacle]:
    """The obstacles, each named (by its ``name`` or its path), the names distinct."""
    obstacles = []
    names: dict[str, str] = {}
    for i, item in enumerate(rd.array(value, "obstacles")):
        path = index_path("obstacles", i)
        shape = read_shape(rd, item, path, dim=dim, tol=tol, extra=("name",))
        name = rd.string(item["name"], key_path(path, "name")) if "name" in item else path
        if not name:
            rd.fail(key_path(path, "name"), "must not be empty")
        if name in names:
            rd.fail(key_path(path, "name") if "name" in item else path, f"duplicate obstacle name '{name}' (also {names[name]})")
        names[name] = path
        obstacles.append(Obstacle(name, shape))
    return obstacles


def _check_region_name(rd: Reader, name: str, path: str) -> None:
    from ltlplan.spec.printer import is_bare_atom, quote_atom

    if not is_bare_atom(name):
        rd.warn(path, f"the region name {name!r} is not a bare atom in the spec language; write it as {quote_atom(name)} in specs")


def _check_start(rd: Reader, world: World, robot: Robot, path: str) -> None:
    p0 = robot.p0
    bad = world.body_clash(p0, robot)
    if bad is not None:
        rd.fail(path, f"the start position {point_text(p0)} {bad}")
    fp = robot.footprint
    if not fp.is_point and workspace_core(world.workspace, fp, RELATIVE_TOLERANCE * world.scale) is None:
        key = "radius" if fp.kind == "round" else "half_widths"
        rd.fail(path.rsplit(".", 1)[0] + "." + key,
                f"the footprint ({fp.describe(world.dim)}) leaves no room to move in the workspace")


def _check_regions_reachable(rd: Reader, world: World, tol: float) -> None:
    """Warn about regions with no free area (no cell will carry them), or too small for a robot's footprint."""
    if not world.regions:
        return
    for name in world.robots:
        own = world if world.robot is not None else world.view(name)
        if own.label_shapes is own.regions:
            continue
        fp = own.robot.footprint.describe(world.dim)
        who = "the robot's" if world.robot is not None else f"robot {name}'s"
        for region, shape in own.label_shapes.items():
            if shape.empty:
                rd.warn(key_path("regions", region), f"is too small for {who} footprint ({fp}): with region_mode "
                        "'footprint' it never holds")
    if world.dim == 2:
        import shapely

        free = world.workspace.geometry.difference(shapely.union_all([o.shape.geometry for o in world.obstacles]))
        for name, shape in world.regions.items():
            g = shape.geometry
            if free.intersection(g).area <= tol * g.length:
                rd.warn(key_path("regions", name), "lies entirely inside obstacles or outside the workspace: no cell will carry it")
        return
    for name, shape in world.regions.items():
        if not _has_free_volume(world, shape, tol):
            rd.warn(key_path("regions", name), "lies entirely inside obstacles or outside the workspace: no cell will carry it")


def _has_free_volume(world: World, shape: Shape, tol: float) -> bool:
    """Whether a convex 3D shape keeps a piece thicker than ``tol`` once the obstacles are cut away."""
    ws = world.workspace
    pieces, inside = convex.subtract(_poly(shape), _poly(ws), tol)
    if inside is None:
        return False
    pieces = [inside]
    for ob in world.obstacles:
        pieces = [piece for p in pieces for piece in convex.subtract(p, _poly(ob.shape), tol)[0]]
        if not pieces:
            return False
    return True


def _poly(shape: Shape) -> convex.Polytope:
    return convex.Polytope(shape.A, shape.b, shape.vertices)
