"""What a run shows in Foxglove, step by step: feeler's state → messages on :data:`TOPICS`.

Each function takes a sink (:class:`~feeler.foxglove.sink.FoxgloveSink`: a recording, a
WebSocket server or both) and logs the messages of one kind. The simulated runs
(``feeler sim localize|contour --record``) and the live runtime (``feeler live --record``,
``--foxglove``) call the same functions, so their files and streams are alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from feeler.foxglove import messages as fm
from feeler.foxglove.sink import FoxgloveSink

__all__ = ["filter_gaussians", "fovea_cloud", "publish_belief", "publish_event",
           "publish_fovea", "publish_gaussians", "publish_poses", "publish_probabilities",
           "publish_scene", "publish_texture_map", "publish_whiskers", "softmax"]


def publish_scene(sink: FoxgloveSink, world: Any, t_ns: int = 0) -> None:
    """The ground, walls and obstacles of a :class:`feeler.world.World` on ``/scene``."""
    sink.log("/scene", fm.terrain_scene(world.terrain, t_ns=t_ns, walls=world.walls,
                                        obstacles=world.obstacles), t_ns)


def publish_poses(sink: FoxgloveSink, t_ns: int, *, truth: Sequence[float] | None = None,
                  belief: Sequence[float] | None = None) -> None:
    """The true and believed poses ``[x_m, y_m, theta_rad]`` as the ``robot`` and ``belief``
    frames (``/tf``) and as ``/pose/truth``, ``/pose/belief``."""
    frames = {}
    if truth is not None and np.isfinite(truth).all():
        frames[fm.ROBOT] = truth
        sink.log("/pose/truth", fm.pose_in_frame(t_ns, truth), t_ns)
    if belief is not None and np.isfinite(belief).all():
        frames[fm.BELIEF] = belief
        sink.log("/pose/belief", fm.pose_in_frame(t_ns, belief), t_ns)
    if frames:
        sink.log("/tf", fm.frame_transforms(t_ns, frames), t_ns)


def publish_whiskers(sink: FoxgloveSink, t_ns: int, layout: Any, *,
                     distance_m: Sequence[float] | None = None,
                     floor_textures: Sequence[str] = (), terrain: Any = None,
                     frame: str = fm.ROBOT) -> None:
    """The whiskers on ``/whiskers``: contacts in red at their distance; each floor whisker
    coloured by the texture it classifies (the terrain map's colour) and labelled with it."""
    colours = []
    if terrain is not None:
        legend = list(terrain.legend)
        colours = [terrain.colours[legend.index(t)] if t in legend else (1.0, 1.0, 0.2)
                   for t in floor_textures]
    sink.log("/whiskers", fm.whiskers_scene(t_ns, layout, distance_m=distance_m,
                                            floor_labels=floor_textures,
                                            floor_colours=colours, frame=frame), t_ns)


def publish_belief(sink: FoxgloveSink, t_ns: int, filt: Any) -> bool:
    """A filter's belief where it has one to show: a particle filter's particles
    (``/belief/particles``) or a grid filter's belief over position, summed over headings
    (``/belief/grid``). Returns whether anything was published."""
    particles = getattr(filt, "particles_", None)
    if particles is not None:
        sink.log("/belief/particles",
                 fm.belief_cloud(t_ns, particles, getattr(filt, "weights_", None)), t_ns)
        return True
    belief = getattr(filt, "belief_", None)
    tables = getattr(filt, "tables", None)
    if belief is not None and tables is not None and np.ndim(belief) == 3:
        sink.log("/belief/grid", fm.belief_grid(t_ns, np.asarray(belief).sum(axis=0),
                                                tables.cell_m, tables.origin_xy_m), t_ns)
        return True
    return False


def publish_texture_map(sink: FoxgloveSink, t_ns: int, probability: np.ndarray, tile_m: float,
                        textures: Sequence[str]) -> None:
    """A learned texture map ``(n_rows, n_cols, n_textures)``, row 0 at the *top* (as an
    arena's ``tiles``), on ``/map/learned``."""
    p = np.asarray(probability, dtype=float)[::-1]  # the grid's row 0 is at the bottom
    sink.log("/map/learned", fm.texture_map_grid(t_ns, p, tile_m, textures), t_ns)


def filter_gaussians(filt: Any) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """A filter's belief as weighted Gaussians ``(weight, mean (3,), cov (3, 3))``: each
    hypothesis of a multi-hypothesis filter (``hypotheses_``: log weights, normalised here),
    else its estimate (the Kalman and odometry filters' own Gaussian; the moments of a
    particle, grid or foveal belief) with weight 1."""
    hyps = getattr(filt, "hypotheses_", None)
    if hyps:
        lw = np.array([float(h[0]) for h in hyps])
        w = np.exp(lw - lw.max())
        w = w / w.sum()
        return [(float(wk), np.asarray(h[1], float), np.asarray(h[2], float))
                for wk, h in zip(w, hyps, strict=True)]
    mean, cov = filt.estimate()
    return [(1.0, np.asarray(mean, float), np.asarray(cov, float))]


def publish_gaussians(sink: FoxgloveSink, t_ns: int, filt: Any) -> int:
    """A filter's Gaussian belief on ``/belief/gaussians`` (:func:`filter_gaussians`): each
    position's 95 % ellipse, mean heading and weight. Returns how many Gaussians (0: none
    with a finite mean and covariance, nothing published)."""
    gs = [g for g in filter_gaussians(filt)
          if np.isfinite(g[1]).all() and np.isfinite(g[2]).all()]
    if gs:
        sink.log("/belief/gaussians", fm.gaussians_scene(t_ns, gs), t_ns)
    return len(gs)


def fovea_cloud(prior_mean: Sequence[float], us: np.ndarray, vs: np.ndarray,
                logpost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The foveal filter's grid as points: cell poses ``(n*n, 3)`` (the prior mode ⊕ (u, v),
    heading the prior's) and their posterior weights, summed over the heading axis and
    normalised (TAROS 2011's fovea, ``logpost`` of shape ``(n, n, n)`` over (u, v, φ))."""
    mx, my, mt = (float(v) for v in prior_mean)
    u, v = np.meshgrid(np.asarray(us, float), np.asarray(vs, float), indexing="ij")
    c, s = np.cos(mt), np.sin(mt)
    pts = np.column_stack([(mx + c * u - s * v).ravel(), (my + s * u + c * v).ravel(),
                           np.full(u.size, mt)])
    lp = np.asarray(logpost, dtype=float)
    top = np.max(lp) if np.isfinite(lp).any() else 0.0
    w = np.exp(lp - top).sum(axis=2).ravel()
    total = w.sum()
    return pts, (w / total if total > 0 else w)


def publish_fovea(sink: FoxgloveSink, t_ns: int, filt: Any, prior: tuple[Any, Any]) -> bool:
    """A foveal filter's last fovea on ``/belief/particles`` (cells as points, weighted by
    the posterior); ``prior`` is the ``(mean, cov)`` the fovea was laid around. Returns
    whether it was published."""
    logpost = getattr(filt, "last_logpost_", None)
    fovea = getattr(filt, "fovea", None)
    if logpost is None or fovea is None:
        return False
    us, vs, _, _ = fovea.axes(prior[0], prior[1])
    pts, w = fovea_cloud(prior[0], us, vs, logpost)
    sink.log("/belief/particles", fm.belief_cloud(t_ns, pts, w), t_ns)
    return True


def softmax(loglik: Sequence[float]) -> np.ndarray:
    """Probabilities from log-likelihoods (equal priors); NaN in, NaN out."""
    x = np.asarray(loglik, dtype=float)
    if not np.isfinite(x).all():
        return np.full(x.shape, np.nan)
    e = np.exp(x - x.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def publish_probabilities(sink: FoxgloveSink, t_ns: int, classes: Sequence[str],
                          loglik: Sequence[float] | None = None, *,
                          probabilities: Sequence[float] | None = None,
                          sensor: str | None = None, label: str | None = None) -> str | None:
    """One window's class probabilities on ``/texture/probabilities`` (from ``loglik``, or
    given), with the sensor they are of; returns the label (default: the most probable
    class; None when the probabilities are undefined)."""
    p = softmax(loglik) if probabilities is None else np.asarray(probabilities, dtype=float)
    if not np.isfinite(p).all():
        return None
    label = str(classes[int(np.argmax(p))]) if label is None else str(label)
    msg = {"classes": [str(c) for c in classes], "probabilities": [float(v) for v in p],
           "label": label, "p": {str(c): float(v) for c, v in zip(classes, p, strict=True)}}
    if sensor is not None:
        msg["sensor"] = str(sensor)
    sink.log("/texture/probabilities", msg, t_ns)
    return label


def publish_event(sink: FoxgloveSink, t_ns: int, message: str, *, level: str = "info") -> None:
    """An event (a whisk, a turn-in, a stop) on ``/log``."""
    sink.log("/log", fm.log(t_ns, message, level=level), t_ns)
