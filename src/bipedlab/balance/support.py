"""Support polygon (convex hull of the contact points) and signed distance to it.

Convention: :func:`signed_distance` is **positive inside** the polygon,
negative outside, zero on the boundary; a point is supported iff its signed
distance is >= 0. A single contact point or collinear contacts (point feet,
a line contact) give a degenerate polygon of zero area: every point not on it
has a negative distance, points on it have distance 0.

The hull is computed by Andrew's monotone chain (exact orientation tests; the
few corners of one or two soles cost microseconds, which lets the walk loops
call it at 100 Hz); degenerate sets are reduced to a point or a segment first.
Contact points lie inside the polygon to ~1e-9 m (the degeneracy tolerance).
tests/balance/test_support.py checks the hull against Qhull (scipy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from bipedlab.balance._checks import as_array, state_vector
from bipedlab.dynamics.pinocchio_model import RobotModel
from bipedlab.exceptions import ConfigError
from bipedlab.models.spec import RootType

DEGENERATE_TOL = 1e-9  # m: point sets within this of a point or a line are degenerate


@dataclass(frozen=True)
class SupportPolygon:
    """A convex polygon in the ground plane.

    Attributes:
        vertices: corners [m], shape (k, 2), counter-clockwise, k >= 1
            (k = 1: a point, k = 2: a segment).
    """

    vertices: np.ndarray

    def __post_init__(self) -> None:
        v = as_array(self.vertices, "vertices", last=2, ndim=(2,))
        if v.shape[0] == 0:
            raise ConfigError("`vertices` must hold at least one point, got none", field="vertices")
        v = v.copy()
        v.setflags(write=False)
        object.__setattr__(self, "vertices", v)

    @property
    def area(self) -> float:
        """Area [m^2] (0 for a point or segment)."""
        if len(self.vertices) < 3:
            return 0.0
        x, y = self.vertices.T
        return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))

    def signed_distance(self, points) -> np.ndarray:
        """See :func:`signed_distance`."""
        return signed_distance(self, points)

    def contains(self, points, *, margin: float = 0.0) -> np.ndarray:
        """True where the signed distance is >= ``margin`` [m]; ``points`` (..., 2 or 3)."""
        return signed_distance(self, points) >= margin

    def nearest(self, point) -> np.ndarray:
        """See :func:`nearest_point`."""
        return nearest_point(self, point)


def support_polygon(points) -> SupportPolygon:
    """Convex hull of contact points (single or double support).

    Args:
        points: contact points [m], shape (n, 2) or (n, 3) (z ignored), n >= 1.

    Raises:
        ConfigError: no points, wrong shape or non-finite values.
    """
    p = as_array(points, "points", last=(2, 3), ndim=(2,))[:, :2]
    if p.shape[0] == 0:
        raise ConfigError("`points` must hold at least one contact point, got none (empty support polygon)", field="points")
    hull = _hull_ccw(p.tolist()) if len(p) >= 3 else []
    if len(hull) >= 3 and _area(hull) > 2.0 * DEGENERATE_TOL * _diameter(hull):
        # not degenerate: the set's least singular value is at least area / (2 diameter) > DEGENERATE_TOL
        # (area <= width x diameter, and the spread about the centroid along any direction >= half its width)
        return SupportPolygon(vertices=np.array(hull))
    centre = p.mean(axis=0)
    _, s, vt = np.linalg.svd(p - centre, full_matrices=False)
    if s[0] <= DEGENERATE_TOL:
        return SupportPolygon(vertices=centre[None, :])
    if len(s) < 2 or s[1] <= DEGENERATE_TOL:  # every point within 1e-9 m of the line
        t = (p - centre) @ vt[0]
        return SupportPolygon(vertices=p[[int(np.argmin(t)), int(np.argmax(t))]])
    return SupportPolygon(vertices=np.array(hull if len(hull) >= 3 else _hull_ccw(p.tolist())))


def _area(v: list[tuple[float, float]]) -> float:
    """Area of a counter-clockwise polygon (shoelace)."""
    return 0.5 * sum(v[k - 1][0] * v[k][1] - v[k][0] * v[k - 1][1] for k in range(len(v)))


def _diameter(v: list[tuple[float, float]]) -> float:
    """Largest distance between two vertices."""
    return max(math.hypot(a[0] - b[0], a[1] - b[1]) for i, a in enumerate(v) for b in v[i + 1 :])


def _hull_ccw(points: list[list[float]]) -> list[tuple[float, float]]:
    """Counter-clockwise convex hull vertices of 2-D points (not all collinear): Andrew's monotone chain."""
    P = sorted(map(tuple, points))

    def half(seq) -> list:
        out: list = []
        for q in seq:
            while len(out) >= 2 and (out[-1][0] - out[-2][0]) * (q[1] - out[-2][1]) - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0]) <= 0.0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(P), half(reversed(P))
    return lower[:-1] + upper[:-1]


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points (n, 2) to the segments a->b (k, 2): (n, k)."""
    ab = b - a
    ap = points[:, None, :] - a[None, :, :]
    den = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    t = np.clip(np.sum(ap * ab[None], axis=2) / den[None], 0.0, 1.0)
    return np.linalg.norm(ap - t[..., None] * ab[None], axis=2)


def signed_distance(polygon: SupportPolygon, points) -> np.ndarray:
    """Signed distance [m] of points to the polygon's boundary, positive inside.

    Args:
        polygon: the support polygon.
        points: points [m], shape (2,), (3,), (n, 2) or (n, 3) (z ignored).

    Returns:
        Distances [m], shape () for one point, (n,) for n points.
    """
    p = as_array(points, "points", last=(2, 3), ndim=(1, 2))
    single = p.ndim == 1
    if single:
        return np.float64(_point_distance(polygon.vertices.tolist(), float(p[0]), float(p[1])))
    p = np.atleast_2d(p)[:, :2]
    v = polygon.vertices
    if len(v) == 1:
        d = -np.linalg.norm(p - v[0], axis=1)
    else:
        a, b = (v[:1], v[1:2]) if len(v) == 2 else (v, np.roll(v, -1, axis=0))
        dist = _segment_distance(p, a, b).min(axis=1)
        if len(v) == 2:
            d = -dist
        else:
            e = b - a
            r = p[:, None, :] - a[None]
            cross = e[None, :, 0] * r[..., 1] - e[None, :, 1] * r[..., 0]
            inside = np.all(cross >= 0.0, axis=1)
            d = np.where(inside, dist, -dist)
    return d[0] if single else d


def _point_distance(v: list[list[float]], x: float, y: float) -> float:
    """:func:`signed_distance` of one point (x, y) to the polygon of vertices ``v``, in scalar arithmetic
    (the same sums as the vectorized path, without numpy's per-call cost on a few vertices)."""
    if len(v) == 1:
        return -math.hypot(x - v[0][0], y - v[0][1])
    edges = [(v[0], v[1])] if len(v) == 2 else [(v[k], v[(k + 1) % len(v)]) for k in range(len(v))]
    best, inside = math.inf, len(v) > 2
    for (ax, ay), (bx, by) in edges:
        ex, ey, rx, ry = bx - ax, by - ay, x - ax, y - ay
        t = min(max((rx * ex + ry * ey) / max(ex * ex + ey * ey, 1e-300), 0.0), 1.0)
        best = min(best, math.hypot(rx - t * ex, ry - t * ey))
        if ex * ry - ey * rx < 0.0:
            inside = False
    return best if inside else -best


def nearest_point(polygon: SupportPolygon, point) -> np.ndarray:
    """The polygon's point nearest to ``point`` [m] ((2,) or (3,), z ignored), shape (2,): the point itself where it is
    inside or on the boundary (signed distance >= 0), else the nearest point of the nearest edge (for a ZMP or CoP held in
    its support)."""
    p = as_array(point, "point", last=(2, 3), ndim=(1,))
    x, y = float(p[0]), float(p[1])
    v = polygon.vertices.tolist()
    if _point_distance(v, x, y) >= 0.0:
        return np.array([x, y])
    edges = [(v[0], v[0])] if len(v) == 1 else [(v[k], v[(k + 1) % len(v)]) for k in range(len(v))]
    best, near = math.inf, (v[0][0], v[0][1])
    for (ax, ay), (bx, by) in edges:
        ex, ey = bx - ax, by - ay
        t = min(max(((x - ax) * ex + (y - ay) * ey) / max(ex * ex + ey * ey, 1e-300), 0.0), 1.0)
        qx, qy = ax + t * ex, ay + t * ey
        d = (qx - x) ** 2 + (qy - y) ** 2
        if d < best:
            best, near = d, (qx, qy)
    return np.array(near)


def segment_margin(polygon: SupportPolygon, points) -> np.ndarray:
    """Margin [m] along a segment support (two point feet of a sagittal robot), positive between its ends.

    For planar (sagittal) robots the support is a segment in x and :func:`signed_distance`
    is never positive; this is the 1-D margin instead: ``min(s, L - s)`` with ``s`` the
    projection of the point on the segment measured from one end, ``L`` its length.

    Args:
        polygon: a segment (2 vertices).
        points: points [m], shape (2,), (3,), (n, 2) or (n, 3) (z ignored).

    Raises:
        ConfigError: the polygon is not a segment.
    """
    if len(polygon.vertices) != 2:
        raise ConfigError(f"`polygon` must be a segment (2 vertices) for a margin along it, got {len(polygon.vertices)} vertices", field="polygon")
    p = as_array(points, "points", last=(2, 3), ndim=(1, 2))
    a, b = polygon.vertices
    length = float(np.linalg.norm(b - a))
    s = (p[..., :2] - a) @ ((b - a) / length)
    return np.minimum(s, length - s)


def foot_contact_points(robot: RobotModel, q, feet=None, *, data: pin.Data | None = None) -> np.ndarray:
    """World positions of the sole corners of ``feet`` [m], shape (n, 3).

    Args:
        robot: the controller's model.
        q: configuration, shape (nq,) [m, rad].
        feet: names of the feet in contact (default all; one for single support).
        data: a ``pinocchio.Data`` of ``robot`` to reuse (optional).
    """
    q = state_vector(robot, q, "q", robot.model.nq)
    by_name = {f.name: f for f in robot.spec.feet}
    chosen = list(by_name) if feet is None else list(feet)
    if not chosen:
        raise ConfigError("`feet` must name at least one foot, got none (empty support polygon)", field="feet")
    for name in chosen:
        if name not in by_name:
            raise ConfigError(f"`feet` must be among {list(by_name)}, got {name!r}", field="feet")
    data = robot.data() if data is None else data
    pin.framesForwardKinematics(robot.model, data, q)
    out = []
    for name in chosen:
        foot = by_name[name]
        oMl = data.oMf[robot.frame_id(foot.link)]
        out.append(np.array([oMl.act(c) for c in foot.corners()]))
    return np.concatenate(out, axis=0)


def feet_support_polygon(robot: RobotModel, q, feet=None) -> SupportPolygon:
    """Support polygon of the soles of ``feet`` at ``q`` (flat ground assumed).

    For a planar (sagittal, ``RootType.PLANAR``) robot the contact points are put in
    its plane (y = 0), so that two point feet give a segment along x (see
    :func:`segment_margin`).
    """
    points = foot_contact_points(robot, q, feet)
    if robot.spec.root is RootType.PLANAR:
        points[:, 1] = 0.0
    return support_polygon(points)
