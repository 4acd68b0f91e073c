"""Simulated runs recorded for Foxglove: ``feeler sim localize --record`` and ``feeler sim
contour --record``.

Both write one MCAP file with :class:`feeler.runtime.record.McapRecorder` (written under a
temporary name, renamed into place when complete, mode 0644): the Foxglove topics of
:mod:`feeler.foxglove.sink` and, beside them, feeler's own JSON ``/pose`` and ``/contact``
channels (localisation) as ``feeler live --record`` writes them.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from feeler.foxglove import messages as fm
from feeler.foxglove import publish as pub
from feeler.foxglove.sink import FoxgloveSink, RecorderSink

__all__ = ["BELIEF_EVERY", "ContourShow", "LocalizationShow", "SlamShow", "recording"]

#: Steps between two published beliefs (particle clouds and grids are the large messages).
BELIEF_EVERY = 5


@contextlib.contextmanager
def recording(path: Any, metadata: dict[str, str]) -> Iterator[tuple[Any, RecorderSink]]:
    """An :class:`~feeler.runtime.record.McapRecorder` and its Foxglove sink; the file is
    completed when the block succeeds and dropped when it fails."""
    from feeler.runtime.record import McapRecorder

    rec = McapRecorder(path, metadata=metadata)
    try:
        yield rec, RecorderSink(rec)
    except BaseException:
        rec.discard()
        raise
    rec.close()


class LocalizationShow:
    """``on_step(k, episode, filter)`` of :func:`feeler.experiments.localization.replay_first_run`
    that publishes each step: true and believed poses, whiskers with their contacts and the
    texture each floor whisker classifies, the texture probabilities of the first floor
    whisker, the belief (every :data:`BELIEF_EVERY` steps: particles, the grid, or the
    foveal filter's fovea as weighted points), whisks and the kidnapping as logs.

    Parameters
    ----------
    sink : FoxgloveSink
    arena : feeler.world.Arena
    layout : feeler.sim.WhiskerLayout
    recorder : McapRecorder, optional
        Also gets feeler's own ``/pose`` and ``/contact`` JSON messages.
    filter_name : str
    """

    def __init__(self, sink: FoxgloveSink, arena: Any, layout: Any, *, recorder: Any = None,
                 filter_name: str = "") -> None:
        self.sink, self.arena, self.layout = sink, arena, layout
        self.recorder, self.filter_name = recorder, filter_name
        self.steps = 0
        self._whisking = False
        self._prev: tuple[Any, Any] | None = None  # the previous step's belief
        pub.publish_scene(sink, arena.world, 0)
        pub.publish_event(sink, 0, f"{filter_name} filter on a {arena.size_m:g} m arena of "
                      f"{', '.join(arena.world.terrain.legend)}")

    def _fovea(self, k: int, t_ns: int, episode: Any, filt: Any) -> None:
        """The foveal filter's fovea, laid around the prior of step ``k`` (the previous
        belief moved by the step's odometry); none on a step without an update."""
        inc = np.asarray(episode.odometry[k], dtype=float)
        if self._prev is None or not np.isfinite(inc).all() or not hasattr(filt, "fovea"):
            return
        from feeler.localization.motion import propagate_gaussian

        prior = propagate_gaussian(self._prev[0], self._prev[1], inc, filt.motion)
        pub.publish_fovea(self.sink, t_ns, filt, prior)

    def __call__(self, k: int, episode: Any, filt: Any) -> None:
        t_ns = int(round(float(episode.times_s[k]) * 1e9))
        truth = episode.truth[k + 1]
        mean, cov = filt.estimate()
        pub.publish_poses(self.sink, t_ns, truth=truth, belief=mean)
        obs = episode.observations[k]
        ll = np.asarray(obs.texture_loglik, dtype=float)
        floor = [obs.textures[int(np.argmax(r))] if np.isfinite(r).all() else "—" for r in ll]
        pub.publish_whiskers(self.sink, t_ns, self.layout, distance_m=obs.distance_m,
                         floor_textures=floor, terrain=self.arena.world.terrain)
        if len(ll) and np.isfinite(ll[0]).all():
            pub.publish_probabilities(self.sink, t_ns, obs.textures, ll[0])
        if k % BELIEF_EVERY == 0:
            if not pub.publish_belief(self.sink, t_ns, filt):
                self._fovea(k, t_ns, episode, filt)
            pub.publish_gaussians(self.sink, t_ns, filt)
        self._prev = (mean, cov)
        whisking = bool(episode.whisking[k])
        if whisking and not self._whisking:
            pub.publish_event(self.sink, t_ns, "body whisk: odometry held back, texture off")
        self._whisking = whisking
        if k == episode.kidnap_step:
            pub.publish_event(self.sink, t_ns, "kidnapped: the robot is moved", level="warning")
        if self.recorder is not None:
            self.recorder.write("/pose", {"filter": self.filter_name,
                                          "mean": [float(v) for v in mean],
                                          "cov": np.asarray(cov, float).tolist()}, t_ns)
            self.recorder.write("/contact", {"distance_m": [
                None if not math.isfinite(d) else float(d) for d in obs.distance_m]}, t_ns)
        self.steps += 1


class SlamShow(LocalizationShow):
    """:class:`LocalizationShow` for tactile SLAM
    (:func:`feeler.experiments.slam.replay_first_run`): also the learned texture map on
    ``/map/learned`` every :data:`BELIEF_EVERY` steps (the filter's ``map_estimate()``, tiles
    of ``arena.tile_m``, row 0 of the arena at the top)."""

    def __init__(self, sink: FoxgloveSink, arena: Any, layout: Any, *, recorder: Any = None
                 ) -> None:
        super().__init__(sink, arena, layout, recorder=recorder, filter_name="slam")

    def __call__(self, k: int, episode: Any, filt: Any) -> None:
        if k % BELIEF_EVERY == 0:
            n = len(self.arena.tiles)
            t_ns = int(round(float(episode.times_s[k]) * 1e9))
            pub.publish_texture_map(self.sink, t_ns, filt.map_estimate().reshape(n, n, -1),
                                    self.arena.tile_m, self.arena.world.terrain.legend)
        super().__call__(k, episode, filt)


class ContourShow:
    """``on_step(t_s, pose, decision, state)`` of :func:`feeler.control.run_contour` that
    publishes the robot's pose (``robot`` frame) every ``every_s``, its rod sensors on or off
    the track, each decision's probability of the track class (one message per sensor, with
    the class it predicts), and every change of the follower's state as a log.

    Parameters
    ----------
    sink : FoxgloveSink
    world : feeler.world.World
        Published once, as the scene.
    mounts : dict of str to (x_m, y_m)
        The sensors' mounts in the robot frame.
    sensors : sequence of str
        The classifier's sensor order.
    track_class : str
    every_s : float
    """

    def __init__(self, sink: FoxgloveSink, world: Any, mounts: dict[str, tuple[float, float]],
                 sensors: tuple[str, ...], track_class: str, every_s: float = 0.1) -> None:
        self.sink, self.mounts, self.sensors = sink, mounts, tuple(sensors)
        self.track_class, self.every_s = track_class, every_s
        self._next = 0.0
        self._state: str | None = None
        self._decision_t: float | None = None
        self.steps = 0
        pub.publish_scene(sink, world, 0)

    def __call__(self, t_s: float, pose: np.ndarray, decision: Any, state: str) -> None:
        t_ns = int(round(t_s * 1e9))
        if state != self._state:
            pub.publish_event(self.sink, t_ns, f"follower: {state}")
            self._state = state
        if decision is not None and decision.time_s != self._decision_t:
            self._decision_t = decision.time_s
            for name, p, lab in zip(self.sensors, decision.p_track, decision.labels,
                                    strict=True):
                pub.publish_probabilities(self.sink, t_ns, [self.track_class, "other"],
                                      probabilities=[float(p), 1.0 - float(p)], sensor=name,
                                      label=lab)
        if t_s + 1e-9 < self._next:
            return
        self._next = t_s + self.every_s
        pub.publish_poses(self.sink, t_ns, truth=pose)
        on = {} if decision is None else dict(zip(self.sensors, decision.on_track, strict=True))
        self.sink.log("/whiskers", fm.sensors_scene(t_ns, self.mounts, on), t_ns)
        self.steps += 1
