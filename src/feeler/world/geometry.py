"""Pure, vectorised 2-D geometry: points, segments, rays, convex polygons and polylines.

The functional core of :mod:`feeler.world`; the classes in :mod:`feeler.world.shapes` and
:mod:`feeler.world.world` hold parameters and delegate here. Every function takes arrays of
points in metres, shape ``(n, 2)`` (columns ``x_m, y_m``), and never mutates its inputs.

>>> import numpy as np
>>> a, b = np.array([[0.0, 1.0]]), np.array([[2.0, 1.0]])   # one segment, y = 1
>>> point_segment_distance(np.array([[1.0, 0.0], [3.0, 1.0]]), a, b)
array([[1.],
       [1.]])
>>> ray_segment_distance(np.zeros((1, 2)), np.array([np.pi / 2]), a, b, max_range_m=5.0)
array([1.])
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from feeler.errors import ParameterError

__all__ = [
    "as_points",
    "convex_orientation",
    "nearest_on_polyline",
    "point_segment_distance",
    "points_in_convex_polygon",
    "polygon_edges",
    "polyline_arc_length",
    "polyline_turning",
    "ray_segment_distance",
    "resample_closed_polyline",
]

_CHUNK = 1 << 20  # ray × segment pairs evaluated at once, bounds the temporary arrays


def as_points(xy: object, name: str = "xy") -> tuple[np.ndarray, bool]:
    """Return ``xy`` as a float array of shape ``(n, 2)`` and whether it was a single point.

    Parameters
    ----------
    xy : array_like, shape (n, 2) or (2,)
        Points in metres.
    name : str
        The parameter's name, for the error message.

    Raises
    ------
    ParameterError
        If ``xy`` is not numeric or has another shape.
    """
    try:
        p = np.asarray(xy, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be numeric points, got {xy!r}") from None
    if p.ndim == 1 and p.shape[0] == 2:
        return p[np.newaxis, :], True
    if p.ndim != 2 or p.shape[1] != 2:
        raise ParameterError(f"{name} must have shape (n, 2) or (2,), got {p.shape}")
    return p, False


def _cross(ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray) -> np.ndarray:
    return ax * by - ay * bx


def point_segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distance from every point to every segment.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Query points, m.
    a, b : ndarray, shape (m, 2)
        Segment end points, m. A segment with ``a == b`` is a point.

    Returns
    -------
    ndarray, shape (n, m)
        ``min_u |p - (a + u (b - a))|`` over ``u ∈ [0, 1]``, m.
    """
    p = np.asarray(points, dtype=float)[:, np.newaxis, :]
    a = np.asarray(a, dtype=float)[np.newaxis, :, :]
    e = np.asarray(b, dtype=float)[np.newaxis, :, :] - a
    ee = np.einsum("...k,...k->...", e, e)
    u = np.einsum("...k,...k->...", p - a, e) / np.where(ee > 0, ee, 1.0)
    u = np.clip(u, 0.0, 1.0)
    closest = a + u[..., np.newaxis] * e
    return np.linalg.norm(p - closest, axis=-1)


def ray_segment_distance(
    origins: np.ndarray,
    angles: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    *,
    max_range_m: float = np.inf,
) -> np.ndarray:
    """Distance along each ray to the first segment it meets.

    A ray ``o + t (cos θ, sin θ)``, ``t ≥ 0``, meets the segment ``a + u (b - a)``,
    ``u ∈ [0, 1]``, at ``t = ((a - o) × e) / (d × e)`` with ``e = b - a``. Segments parallel
    to the ray are ignored (a ray grazing along a wall does not stop on it). A ray whose origin
    lies on a segment returns 0.

    Parameters
    ----------
    origins : ndarray, shape (n, 2)
        Ray origins, m.
    angles : ndarray, shape (n,)
        Ray directions, rad, counter-clockwise from the x axis.
    a, b : ndarray, shape (m, 2)
        Segment end points, m.
    max_range_m : float
        Hits farther than this are ignored.

    Returns
    -------
    ndarray, shape (n,)
        Distance to the nearest hit in m, ``inf`` where there is none within ``max_range_m``.
    """
    o = np.asarray(origins, dtype=float)
    theta = np.asarray(angles, dtype=float)
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    out = np.full(o.shape[0], np.inf)
    if a.shape[0] == 0 or o.shape[0] == 0:
        return out
    ex, ey = (b - a)[:, 0], (b - a)[:, 1]
    step = max(1, _CHUNK // a.shape[0])
    for i in range(0, o.shape[0], step):
        sl = slice(i, i + step)
        dx, dy = np.cos(theta[sl])[:, None], np.sin(theta[sl])[:, None]
        wx, wy = a[None, :, 0] - o[sl, 0, None], a[None, :, 1] - o[sl, 1, None]
        denom = _cross(dx, dy, ex, ey)
        ok = np.abs(denom) > 1e-12
        safe = np.where(ok, denom, 1.0)
        t = _cross(wx, wy, ex, ey) / safe
        u = _cross(wx, wy, dx, dy) / safe
        eps = 1e-12
        hit = ok & (t >= -eps) & (u >= -eps) & (u <= 1.0 + eps) & (t <= max_range_m)
        t = np.where(hit, np.maximum(t, 0.0), np.inf)
        out[sl] = t.min(axis=1)
    return out


def polygon_edges(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The edges of a closed polygon as segment end points ``(a, b)``, each shape ``(k, 2)``."""
    v = np.asarray(vertices, dtype=float)
    return v, np.roll(v, -1, axis=0)


def convex_orientation(vertices: np.ndarray) -> int:
    """``+1`` for a strictly convex counter-clockwise polygon, ``-1`` clockwise, 0 otherwise.

    Parameters
    ----------
    vertices : ndarray, shape (k, 2)
        Polygon corners in order, without repeating the first; ``k ≥ 3``.
    """
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[0] < 3 or v.shape[1] != 2:
        return 0
    e = np.roll(v, -1, axis=0) - v
    turn = _cross(e[:, 0], e[:, 1], np.roll(e[:, 0], -1), np.roll(e[:, 1], -1))
    scale = np.max(np.abs(e)) ** 2
    if np.all(turn > 1e-12 * scale):
        sign = 1
    elif np.all(turn < -1e-12 * scale):
        sign = -1
    else:
        return 0
    # a star polygon also turns one way at every corner; its total turning is 4π or more
    heading = np.arctan2(e[:, 1], e[:, 0])
    total = np.sum(np.angle(np.exp(1j * (np.roll(heading, -1) - heading))))
    return sign if abs(abs(total) - 2 * np.pi) < 1e-6 else 0


def points_in_convex_polygon(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Whether each point lies in a convex counter-clockwise polygon (boundary included).

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Query points, m.
    vertices : ndarray, shape (k, 2)
        Corners of a convex polygon in counter-clockwise order, m.

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    p = np.asarray(points, dtype=float)
    a, b = polygon_edges(vertices)
    e = b - a
    side = _cross(
        e[None, :, 0], e[None, :, 1], p[:, None, 0] - a[None, :, 0], p[:, None, 1] - a[None, :, 1]
    )
    tol = 1e-12 * max(1.0, float(np.max(np.abs(a))))
    return np.all(side >= -tol, axis=1)


def polyline_arc_length(vertices: np.ndarray, *, closed: bool) -> np.ndarray:
    """Cumulative arc length at each vertex, starting at 0, m.

    Returns
    -------
    ndarray, shape (k + 1,) if ``closed`` else (k,)
        For a closed polyline the last entry is the total length (back to the first vertex).
    """
    v = np.asarray(vertices, dtype=float)
    if closed:
        v = np.vstack([v, v[:1]])
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(v, axis=0), axis=1))])


def polyline_turning(vertices: np.ndarray, *, closed: bool = True) -> np.ndarray:
    """Signed turning angle at each vertex of a polyline, rad (left turns positive).

    For a closed polyline the angles sum to ``±2π`` (counter-clockwise / clockwise loop).
    Divided by the vertex spacing they give the signed curvature ``κ = 1/R`` in 1/m.

    Returns
    -------
    ndarray, shape (k,)
        Turning at each vertex; for an open polyline the end vertices have 0.
    """
    v = np.asarray(vertices, dtype=float)
    e = np.roll(v, -1, axis=0) - v
    heading = np.arctan2(e[:, 1], e[:, 0])
    turn = np.angle(np.exp(1j * (heading - np.roll(heading, 1))))
    if not closed:
        turn[0] = 0.0
        turn[-1] = 0.0
    return turn


def resample_closed_polyline(vertices: np.ndarray, step_m: float) -> np.ndarray:
    """Resample a closed polyline at equal arc-length steps, keeping the first vertex.

    Parameters
    ----------
    vertices : ndarray, shape (k, 2)
        The loop, first vertex not repeated, m.
    step_m : float
        Wanted spacing, m; the actual one is ``length / round(length / step_m)``.

    Returns
    -------
    ndarray, shape (n, 2)
        Points at arc lengths ``0, h, 2h, …`` with ``n = round(length / step_m)``.
    """
    v = np.asarray(vertices, dtype=float)
    s = polyline_arc_length(v, closed=True)
    n = max(3, round(s[-1] / step_m))
    t = np.linspace(0.0, s[-1], n, endpoint=False)
    loop = np.vstack([v, v[:1]])
    return np.column_stack([np.interp(t, s, loop[:, 0]), np.interp(t, s, loop[:, 1])])


def nearest_on_polyline(
    points: np.ndarray,
    vertices: np.ndarray,
    *,
    closed: bool,
    tree: cKDTree | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Arc length of, and distance to, the nearest point of a densely sampled polyline.

    The nearest vertex is found with a k-d tree, then the point is projected onto the two
    segments beside it. Exact when the nearest point of the polyline lies on a segment next to
    the nearest vertex, which holds for polylines sampled more finely than their curvature radius
    and their distance from the query points.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Query points, m.
    vertices : ndarray, shape (k, 2)
        The polyline, m (for a closed one the first vertex is not repeated).
    closed : bool
        Whether the last vertex joins the first.
    tree : scipy.spatial.cKDTree, optional
        A tree already built on ``vertices``.

    Returns
    -------
    s : ndarray, shape (n,)
        Arc length from the first vertex to the nearest point, m, in ``[0, length)``.
    distance : ndarray, shape (n,)
        Distance from each point to the polyline, m.
    """
    p = np.asarray(points, dtype=float)
    v = np.asarray(vertices, dtype=float)
    k = v.shape[0]
    tree = cKDTree(v) if tree is None else tree
    _, idx = tree.query(p)
    s_v = polyline_arc_length(v, closed=closed)
    best_s = s_v[idx].astype(float)
    best_d = np.linalg.norm(p - v[idx], axis=1)
    for first in (idx - 1, idx):  # the segment before and the one after the nearest vertex
        if closed:
            i0, i1 = first % k, (first + 1) % k
            valid = np.ones(p.shape[0], dtype=bool)
        else:
            valid = (first >= 0) & (first + 1 < k)
            i0, i1 = np.clip(first, 0, k - 1), np.clip(first + 1, 0, k - 1)
        a, e = v[i0], v[i1] - v[i0]
        ee = np.einsum("ij,ij->i", e, e)
        u = np.clip(np.einsum("ij,ij->i", p - a, e) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
        d = np.linalg.norm(p - (a + u[:, None] * e), axis=1)
        better = valid & (d < best_d)
        seg_start = s_v[np.where(closed, first % k, i0)]
        best_s = np.where(better, seg_start + u * np.sqrt(ee), best_s)
        best_d = np.where(better, d, best_d)
    if closed:
        best_s = np.mod(best_s, s_v[-1])
    return best_s, best_d
