"""The lengths (2D) and areas (3D) of the faces of many convex polytopes, in one batch."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def face_measures(polys, tol: float) -> list[np.ndarray]:
    """Per polytope ``(A, b, V)`` of ``polys``, per row k: the length (2D) or area (3D) of its face ``{a_k·p = b_k}``.

    The face's points are the vertices within ``tol`` of the row's plane.  2D:
    their extent along the line, ``max t - min t`` with ``t = d·v`` for the
    line's direction d.  3D: dropping the coordinate j where the normal is
    largest maps the plane affinely onto a coordinate plane and scales areas
    by ``|a_j|``, so the face's area is the shoelace area of the projected
    points, taken in the order of their angle about their mean, over ``|a_j|``.
    The points of a convex polytope's face are in convex position, so that
    order is the face polygon's; a face whose order turns clockwise somewhere
    (points within tol of each other or of a straight edge) is measured by
    its convex hull instead.  Faces with fewer than w points, or no area, measure 0.
    All faces of all polytopes are measured in one batch of array operations.
    """
    polys = list(polys)
    if not polys:
        return []
    w = polys[0][2].shape[1]
    rows = np.array([len(b) for _, b, _ in polys], dtype=np.int64)
    row_start = np.concatenate([[0], np.cumsum(rows)])
    out = np.zeros(int(row_start[-1]))
    face, pts, normal = [], [], []
    for c, (A, b, V) in enumerate(polys):
        v, k = np.nonzero(np.abs(V @ A.T - b) <= tol)
        face.append(row_start[c] + k)
        pts.append(V[v])
        normal.append(A[k])
    face, pts, normal = np.concatenate(face), np.vstack(pts), np.vstack(normal)
    order = np.argsort(face, kind="stable")
    face, pts, normal = face[order], pts[order], normal[order]
    ids, first, count = np.unique(face, return_index=True, return_counts=True)
    if w == 2:
        t = pts[:, 0] * -normal[:, 1] + pts[:, 1] * normal[:, 0]
        extent = np.maximum.reduceat(t, first) - np.minimum.reduceat(t, first)
        out[ids] = np.where(count >= 2, extent, 0.0)
    else:
        j = np.argmax(np.abs(normal), axis=1)
        keep = np.array([[1, 2], [0, 2], [0, 1]])[j]
        uv = np.take_along_axis(pts, keep, axis=1)
        scale = np.abs(normal[np.arange(len(j)), j])
        centre = np.add.reduceat(uv, first, axis=0) / count[:, None]
        rel = uv - np.repeat(centre, count, axis=0)
        angle = np.arctan2(rel[:, 1], rel[:, 0])
        by_angle = np.lexsort((angle, face))
        rel, scale = rel[by_angle], scale[by_angle]
        nxt = np.arange(len(rel)) + 1
        last = first + count - 1
        nxt[last] = first  # each ring closes on its own first point
        cross = rel[:, 0] * rel[nxt, 1] - rel[nxt, 0] * rel[:, 1]
        area = np.add.reduceat(cross, first) / 2 / scale[first]
        # a clockwise turn: the angular order is not a convex polygon's (the hull decides those faces)
        edge = rel[nxt] - rel
        turn = edge[:, 0] * edge[nxt, 1] - edge[nxt, 0] * edge[:, 1]
        bad = np.flatnonzero(np.minimum.reduceat(turn, first) < 0)
        for f in bad.tolist():
            ring = rel[first[f] : first[f] + count[f]]
            try:
                area[f] = ConvexHull(ring).volume / scale[first[f]]
            except QhullError:  # the points are collinear: no area
                area[f] = 0.0
        out[ids] = np.where(count >= 3, area, 0.0)
    return [out[row_start[c] : row_start[c + 1]] for c in range(len(polys))]
