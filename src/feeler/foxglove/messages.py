"""feeler's world and beliefs as Foxglove well-known messages (pure functions).

Every function returns a message of the ``foxglove`` SDK (``foxglove.messages``), which
encodes it as protobuf with the schema ``foxglove.<Name>``; nothing here writes or sends.

Frames: ``world`` is the map frame (x east, y north, metres, as :mod:`feeler.world`);
``robot`` is the true pose of the robot, ``belief`` the filter's estimate (both children of
``world``). Times are nanoseconds of the run's clock.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "belief_cloud",
    "belief_grid",
    "colour",
    "covariance_ellipse",
    "frame_transforms",
    "gaussians_scene",
    "log",
    "pose_in_frame",
    "sensors_scene",
    "terrain_scene",
    "timestamp",
    "whiskers_scene",
]

WORLD, ROBOT, BELIEF = "world", "robot", "belief"


def _m():
    import foxglove.messages as m

    return m


def timestamp(t_ns: int):
    """A ``foxglove.Timestamp`` of ``t_ns`` nanoseconds."""
    t = int(t_ns)
    return _m().Timestamp(sec=t // 1_000_000_000, nsec=t % 1_000_000_000)


def colour(rgb: Sequence[float], alpha: float = 1.0):
    """A ``foxglove.Color`` from an RGB triple, 0..1 or 0..255."""
    c = np.asarray(rgb, dtype=float)[:3]
    if c.max(initial=0.0) > 1.0:
        c = c / 255.0
    return _m().Color(r=float(c[0]), g=float(c[1]), b=float(c[2]), a=float(alpha))


def _pose(x: float = 0.0, y: float = 0.0, theta: float = 0.0, z: float = 0.0):
    m = _m()
    return m.Pose(position=m.Vector3(x=float(x), y=float(y), z=float(z)),
                  orientation=m.Quaternion(x=0.0, y=0.0, z=math.sin(theta / 2),
                                           w=math.cos(theta / 2)))


def _point(x: float, y: float, z: float = 0.0):
    return _m().Point3(x=float(x), y=float(y), z=float(z))


def terrain_scene(terrain, *, t_ns: int = 0, walls=(), obstacles=(), wall_height_m: float = 0.1):
    """The ground, walls and obstacles as a ``foxglove.SceneUpdate`` in the ``world`` frame.

    Parameters
    ----------
    terrain : feeler.world.TerrainMap
        Rectangles of one terrain (runs of a row, merged down identical rows) become flat
        cubes coloured by the map's colour of that terrain (a tiled arena: one cube per
        tile), with the terrain's name in the entity metadata.
    walls : sequence of feeler.world.Wall
        Drawn as grey lines.
    obstacles : sequence of feeler.world.Obstacle
        Drawn as dark closed outlines (``LineLoop``) and a text label each.

    Returns
    -------
    foxglove.messages.SceneUpdate
        Entities ``terrain/<name>`` (one per terrain), ``walls`` and ``obstacles``.
    """
    m = _m()
    ids = np.asarray(terrain.ids)
    res = float(terrain.resolution_m)
    ox, oy = float(terrain.origin[0]), float(terrain.origin[1])
    n_rows = ids.shape[0]
    cubes: dict[int, list] = {}

    def close(a: int, b: int, k: int, top: int, bottom: int) -> None:
        # rows top..bottom (image order) of columns a..b-1, all terrain k
        y0 = oy + (n_rows - 1 - bottom) * res
        h = (bottom - top + 1) * res
        cubes.setdefault(k, []).append(m.CubePrimitive(
            pose=_pose(ox + (a + b) / 2 * res, y0 + h / 2, 0.0, -0.005),
            size=m.Vector3(x=(b - a) * res, y=h, z=0.01), color=colour(terrain.colours[k])))

    open_runs: dict[tuple[int, int, int], int] = {}  # (a, b, k) -> first row
    for r in range(n_rows + 1):
        runs = set()
        if r < n_rows:
            row = ids[r]
            edges = np.flatnonzero(np.diff(row)) + 1
            starts = np.concatenate([[0], edges])
            ends = np.concatenate([edges, [row.shape[0]]])
            runs = {(int(a), int(b), int(row[a])) for a, b in zip(starts, ends, strict=True)}
        for key in [k for k in open_runs if k not in runs]:  # rectangles that end above r
            close(*key, open_runs.pop(key), r - 1)
        for key in runs:
            open_runs.setdefault(key, r)
    ts = timestamp(t_ns)
    entities = [
        m.SceneEntity(timestamp=ts, frame_id=WORLD, id=f"terrain/{terrain.legend[k]}",
                      cubes=c, metadata=[m.KeyValuePair(key="terrain", value=terrain.legend[k])])
        for k, c in sorted(cubes.items())
    ]
    if walls:
        pts = [p for w in walls for p in (_point(*w.start, wall_height_m / 2),
                                          _point(*w.end, wall_height_m / 2))]
        entities.append(m.SceneEntity(timestamp=ts, frame_id=WORLD, id="walls", lines=[
            m.LinePrimitive(type=m.LinePrimitiveLineType.LineList, thickness=0.03,
                            points=pts, color=colour((0.55, 0.55, 0.6)))]))
    if obstacles:
        lines, texts = [], []
        for i, o in enumerate(obstacles):
            v = np.asarray(o.vertices, dtype=float)
            lines.append(m.LinePrimitive(type=m.LinePrimitiveLineType.LineLoop, thickness=0.03,
                                         points=[_point(x, y, 0.05) for x, y in v],
                                         color=colour((0.15, 0.15, 0.15))))
            cx, cy = v.mean(axis=0)
            texts.append(m.TextPrimitive(pose=_pose(cx, cy, 0.0, 0.1), billboard=True,
                                         font_size=14.0, scale_invariant=True,
                                         color=colour((1, 1, 1)),
                                         text=getattr(o, "label", "") or f"obstacle {i}"))
        entities.append(m.SceneEntity(timestamp=ts, frame_id=WORLD, id="obstacles",
                                      lines=lines, texts=texts))
    return m.SceneUpdate(entities=entities)


def frame_transforms(t_ns: int, poses: dict[str, Sequence[float]]):
    """``foxglove.FrameTransforms``: each named frame's pose ``[x_m, y_m, theta_rad]`` in
    ``world``."""
    m = _m()
    ts = timestamp(t_ns)
    out = []
    for child, p in poses.items():
        x, y, th = (float(v) for v in p)
        out.append(m.FrameTransform(
            timestamp=ts, parent_frame_id=WORLD, child_frame_id=child,
            translation=m.Vector3(x=x, y=y, z=0.0),
            rotation=m.Quaternion(x=0.0, y=0.0, z=math.sin(th / 2), w=math.cos(th / 2))))
    return m.FrameTransforms(transforms=out)


def pose_in_frame(t_ns: int, pose: Sequence[float]):
    """``foxglove.PoseInFrame`` of ``[x_m, y_m, theta_rad]`` in ``world``."""
    return _m().PoseInFrame(timestamp=timestamp(t_ns), frame_id=WORLD, pose=_pose(*pose[:3]))


def whiskers_scene(t_ns: int, layout, *, distance_m: Sequence[float] | None = None,
                   whisker_length_m: float = 0.25, floor_labels: Sequence[str] = (),
                   floor_colours: Sequence[Sequence[float]] = (), frame: str = ROBOT):
    """The whiskers in the robot's frame as a ``foxglove.SceneUpdate``.

    Parameters
    ----------
    layout : feeler.sim.WhiskerLayout
        Object whiskers (lines from their base along their angle) and floor whiskers
        (spheres at their tips).
    distance_m : sequence of float, optional
        Contact distance along each object whisker, NaN for none: a touching whisker is red
        and ends at the contact, marked by a sphere.
    floor_labels, floor_colours : optional
        The texture each floor whisker classifies, as a text label and the sphere's colour.
    frame : str
        The frame the whiskers are drawn in (``robot`` or ``belief``).
    """
    m = _m()
    d = (np.full(layout.n_object, np.nan) if distance_m is None
         else np.asarray(distance_m, dtype=float))
    lines, spheres, texts = [], [], []
    for i in range(layout.n_object):
        bx, by = layout.object_base_xy_m[i]
        a = float(layout.object_angle_rad[i])
        touch = bool(np.isfinite(d[i]))
        r = float(d[i]) if touch else whisker_length_m
        tip = (bx + r * math.cos(a), by + r * math.sin(a))
        lines.append(m.LinePrimitive(thickness=0.01, points=[_point(bx, by, 0.02),
                                                            _point(*tip, 0.02)],
                                     color=colour((0.9, 0.1, 0.1) if touch else (0.8, 0.8, 0.8))))
        if touch:
            spheres.append(m.SpherePrimitive(pose=_pose(*tip, 0.0, 0.02),
                                             size=m.Vector3(x=0.04, y=0.04, z=0.04),
                                             color=colour((0.9, 0.1, 0.1))))
    for i in range(layout.n_floor):
        x, y = layout.floor_xy_m[i]
        c = floor_colours[i] if i < len(floor_colours) else (1.0, 1.0, 0.2)
        spheres.append(m.SpherePrimitive(pose=_pose(x, y, 0.0, 0.01),
                                         size=m.Vector3(x=0.05, y=0.05, z=0.02),
                                         color=colour(c)))
        if i < len(floor_labels):
            texts.append(m.TextPrimitive(pose=_pose(x, y, 0.0, 0.08), billboard=True,
                                         font_size=12.0, scale_invariant=True,
                                         color=colour((1, 1, 1)), text=str(floor_labels[i])))
    body = m.LinePrimitive(type=m.LinePrimitiveLineType.LineLoop, thickness=0.01, points=[
        _point(0.17 * math.cos(a), 0.17 * math.sin(a), 0.02)
        for a in np.linspace(0, 2 * math.pi, 24, endpoint=False)], color=colour((0.2, 0.6, 1.0)))
    nose = m.LinePrimitive(thickness=0.01, points=[_point(0, 0, 0.02), _point(0.17, 0, 0.02)],
                           color=colour((0.2, 0.6, 1.0)))
    return m.SceneUpdate(entities=[m.SceneEntity(
        timestamp=timestamp(t_ns), frame_id=frame, id=f"whiskers/{frame}", frame_locked=True,
        lines=[body, nose, *lines], spheres=spheres, texts=texts)])


def sensors_scene(t_ns: int, mounts: dict[str, Sequence[float]], on_track: dict[str, bool],
                  *, frame: str = ROBOT):
    """Rod sensors (contour following) as spheres at their mounts ``{name: (x_m, y_m)}`` in
    the robot frame: green when the classifier says the sensor is on the track, red off it."""
    m = _m()
    spheres, texts = [], []
    for name, (x, y) in mounts.items():
        on = bool(on_track.get(name, False))
        spheres.append(m.SpherePrimitive(pose=_pose(x, y, 0.0, 0.05),
                                         size=m.Vector3(x=0.15, y=0.15, z=0.15),
                                         color=colour((0.1, 0.8, 0.2) if on else (0.9, 0.1, 0.1))))
        texts.append(m.TextPrimitive(pose=_pose(x, y, 0.0, 0.3), billboard=True, font_size=12.0,
                                     scale_invariant=True, color=colour((1, 1, 1)), text=name))
    body = m.ArrowPrimitive(pose=_pose(), shaft_length=0.4, shaft_diameter=0.08,
                            head_length=0.15, head_diameter=0.2, color=colour((0.2, 0.6, 1.0)))
    return m.SceneUpdate(entities=[m.SceneEntity(
        timestamp=timestamp(t_ns), frame_id=frame, id="sensors", frame_locked=True,
        spheres=spheres, texts=texts, arrows=[body])])


def belief_cloud(t_ns: int, particles: np.ndarray, weights: np.ndarray | None = None):
    """A particle filter's particles ``(n, 3)`` as a ``foxglove.PointCloud`` in ``world``:
    float32 fields ``x``, ``y``, ``z`` (0), ``theta`` and ``weight``."""
    m = _m()
    p = np.asarray(particles, dtype=float)
    w = np.full(len(p), 1.0 / max(len(p), 1)) if weights is None else np.asarray(weights, float)
    data = np.column_stack([p[:, 0], p[:, 1], np.zeros(len(p)), p[:, 2], w]).astype("<f4")
    f32 = m.PackedElementFieldNumericType.Float32
    fields = [m.PackedElementField(name=n, offset=4 * i, type=f32)
              for i, n in enumerate(("x", "y", "z", "theta", "weight"))]
    return m.PointCloud(timestamp=timestamp(t_ns), frame_id=WORLD, pose=_pose(),
                        point_stride=20, fields=fields, data=data.tobytes())


def covariance_ellipse(cov_xy: np.ndarray, level: float = 0.95) -> tuple[float, float, float]:
    """The ``level`` confidence ellipse of a 2-D Gaussian position: semi-axes ``(a_m, b_m)``,
    ``a >= b``, and the angle of the major axis, rad.

    ``a = sqrt(k λ1)``, ``b = sqrt(k λ2)`` for the eigenvalues ``λ1 >= λ2`` of ``cov_xy``
    (2, 2) and ``k = -2 ln(1 - level)``, the chi-squared quantile of two degrees of freedom
    (5.99 at 95 %).

    >>> a, b, angle = covariance_ellipse(np.diag([0.04, 0.01]), level=1 - math.exp(-0.5))
    >>> round(a, 6), round(b, 6), round(angle, 6)  # one standard deviation along each axis
    (0.2, 0.1, 0.0)
    """
    c = np.asarray(cov_xy, dtype=float)[:2, :2]
    c = 0.5 * (c + c.T)
    vals, vecs = np.linalg.eigh(c)  # ascending
    k = -2.0 * math.log1p(-float(level))
    a, b = (math.sqrt(k * max(float(v), 0.0)) for v in vals[::-1])
    major = vecs[:, 1]
    return a, b, (math.atan2(float(major[1]), float(major[0])) if a > b else 0.0)


def gaussians_scene(t_ns: int, gaussians: Sequence[tuple[float, Sequence[float], np.ndarray]],
                    *, level: float = 0.95, colour_rgb: Sequence[float] = (0.12, 0.47, 0.71)):
    """A Gaussian belief over poses as a ``foxglove.SceneUpdate`` in ``world``: for each
    ``(weight, mean [x_m, y_m, theta_rad], cov (3, 3))`` its position's ``level`` confidence
    ellipse (a flat ellipsoid, as opaque as its weight is large), an arrow at its mean
    heading and a label ``w 0.42, σθ 3.1°`` (a Kalman filter: one Gaussian of weight 1; a
    multi-hypothesis filter: each hypothesis). Entity ids ``gaussian-<k>``, heaviest first."""
    m = _m()
    ts = timestamp(t_ns)
    order = sorted(range(len(gaussians)), key=lambda k: -float(gaussians[k][0]))
    entities = []
    for rank, k in enumerate(order):
        w, mean, cov = gaussians[k]
        x, y, th = (float(v) for v in mean[:3])
        P = np.asarray(cov, dtype=float)
        a, b, angle = covariance_ellipse(P[:2, :2], level)
        sigma_th = math.degrees(math.sqrt(max(float(P[2, 2]), 0.0)))
        alpha = 0.15 + 0.6 * min(max(float(w), 0.0), 1.0)
        entities.append(m.SceneEntity(
            timestamp=ts, frame_id=WORLD, id=f"gaussian-{rank}", frame_locked=False,
            spheres=[m.SpherePrimitive(pose=_pose(x, y, angle, 0.02),
                                       size=m.Vector3(x=2 * a, y=2 * b, z=0.005),
                                       color=colour(colour_rgb, alpha))],
            arrows=[m.ArrowPrimitive(pose=_pose(x, y, th, 0.03), shaft_length=0.12,
                                     shaft_diameter=0.015, head_length=0.05,
                                     head_diameter=0.04, color=colour(colour_rgb, 1.0))],
            texts=[m.TextPrimitive(pose=_pose(x, y, 0.0, 0.15), billboard=True,
                                   font_size=11.0, scale_invariant=True,
                                   color=colour((1, 1, 1)),
                                   text=f"w {float(w):.2f}, σθ {sigma_th:.1f}°")]))
    return m.SceneUpdate(deletions=[m.SceneEntityDeletion(
        timestamp=ts, type=m.SceneEntityDeletionType.All)], entities=entities)


def belief_grid(t_ns: int, probability: np.ndarray, cell_m: float, origin_xy: Sequence[float]):
    """A belief over positions ``(n_rows, n_cols)`` (row 0 at the *bottom*, lowest ``y``) as a
    ``foxglove.Grid`` in ``world``: one float32 field ``probability``, cell side ``cell_m``,
    the lower-left corner of cell (0, 0) at ``origin_xy``."""
    m = _m()
    g = np.ascontiguousarray(probability, dtype="<f4")
    return m.Grid(timestamp=timestamp(t_ns), frame_id=WORLD,
                  pose=_pose(float(origin_xy[0]), float(origin_xy[1]), 0.0, 0.01),
                  column_count=int(g.shape[1]),
                  cell_size=m.Vector2(x=float(cell_m), y=float(cell_m)),
                  row_stride=4 * int(g.shape[1]), cell_stride=4,
                  fields=[m.PackedElementField(name="probability", offset=0,
                                               type=m.PackedElementFieldNumericType.Float32)],
                  data=g.tobytes())


def texture_map_grid(t_ns: int, probability: np.ndarray, tile_m: float, textures: Sequence[str],
                     origin_xy: Sequence[float] = (0.0, 0.0)):
    """A texture map ``(n_rows, n_cols, n_textures)`` (row 0 at the *bottom*) as a
    ``foxglove.Grid`` in ``world``: float32 fields ``best`` (index of the most probable
    texture) and one per texture (its probability), cell side ``tile_m``."""
    m = _m()
    p = np.asarray(probability, dtype=float)
    data = np.concatenate([p.argmax(axis=2)[..., None], p], axis=2).astype("<f4")
    f32 = m.PackedElementFieldNumericType.Float32
    names = ("best", *textures)
    fields = [m.PackedElementField(name=n, offset=4 * i, type=f32) for i, n in enumerate(names)]
    return m.Grid(timestamp=timestamp(t_ns), frame_id=WORLD,
                  pose=_pose(float(origin_xy[0]), float(origin_xy[1]), 0.0, 0.005),
                  column_count=int(p.shape[1]), cell_size=m.Vector2(x=float(tile_m),
                                                                     y=float(tile_m)),
                  row_stride=4 * len(names) * int(p.shape[1]), cell_stride=4 * len(names),
                  fields=fields, data=np.ascontiguousarray(data).tobytes())


_LEVELS = {"debug": "Debug", "info": "Info", "warning": "Warning", "error": "Error"}


def log(t_ns: int, message: str, *, level: str = "info", name: str = "feeler"):
    """A ``foxglove.Log`` (``level`` one of debug, info, warning, error)."""
    m = _m()
    return m.Log(timestamp=timestamp(t_ns), level=getattr(m.LogLevel, _LEVELS[level]), message=message,
                 name=name)
