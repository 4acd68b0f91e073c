"""The live runtime's messages shown in Foxglove: ``feeler live --record`` and ``--foxglove``.

:class:`LiveOutput` stands where ``feeler live`` writes its recording: it takes the hub's
messages as :meth:`feeler.runtime.record.McapRecorder.write` does (``/samples``, ``/result``,
``/pose``, ``/contact``, ``/event``, ...), passes them on to the recorder unchanged, and turns
them into the Foxglove topics of :mod:`feeler.foxglove.sink` for the recording and for a
Foxglove WebSocket server:

- ``/result`` → ``/texture/probabilities`` (the class log-likelihoods as probabilities) and
  the label on the floor whisker;
- ``/pose`` → the ``belief`` frame (``/tf``, ``/pose/belief``), its covariance ellipse
  (``/belief/gaussians``) and the whiskers drawn on it;
- ``/contact`` → the object whiskers' contacts;
- ``/event`` → ``/log``;
- the arena (with ``--localize``) on ``/scene``, again every :data:`SCENE_EVERY_S` so that a
  viewer that connects later sees it.

Every message from the hub has been validated by the hub; a message of an unexpected shape
is skipped here (logged), never allowed to stop the run.
"""

from __future__ import annotations

import json
import logging
import math
from typing import Any

import numpy as np

from feeler.foxglove import messages as fm
from feeler.foxglove.publish import (
    publish_event,
    publish_poses,
    publish_probabilities,
    publish_scene,
    publish_whiskers,
)
from feeler.foxglove.sink import RecorderSink, ServerSink, Tee

__all__ = ["SCENE_EVERY_S", "LiveOutput"]

logger = logging.getLogger(__name__)

SCENE_EVERY_S = 2.0


class LiveOutput:
    """A recorder and/or a Foxglove server behind one ``write(topic, data, t_ns)``.

    Parameters
    ----------
    recorder : McapRecorder, optional
        Gets every message as it is, and the Foxglove topics beside them.
    server : ServerSink, optional
    world : feeler.world.World, optional
        The arena the localiser works on.
    layout : feeler.sim.WhiskerLayout, optional
        The whiskers to draw (default: CrunchBot's).
    """

    def __init__(self, recorder: Any = None, server: ServerSink | None = None, *,
                 world: Any = None, layout: Any = None) -> None:
        if layout is None:
            from feeler.body import CRUNCHBOT_LAYOUT as layout
        self.recorder, self.server, self.world, self.layout = recorder, server, world, layout
        self.sink = Tee(RecorderSink(recorder) if recorder is not None else None, server)
        self._distances: list[float] | None = None
        self._label = "—"
        self._frame = "robot"
        self._scene_ns: int | None = None
        self.skipped = 0

    def write(self, topic: str, data: dict[str, Any], t_ns: int) -> None:
        """One message of the run (as :meth:`McapRecorder.write`)."""
        if self.recorder is not None:
            self.recorder.write(topic, data, t_ns)
        try:
            self._show(topic, data, int(t_ns))
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            self.skipped += 1
            logger.warning("%s message not shown in Foxglove (%s: %s)", topic,
                           type(exc).__name__, exc)

    def _show(self, topic: str, data: dict[str, Any], t_ns: int) -> None:
        if self.world is not None and (self._scene_ns is None
                                       or t_ns - self._scene_ns >= SCENE_EVERY_S * 1e9):
            self._scene_ns = t_ns
            publish_scene(self.sink, self.world, t_ns)
        if topic == "/result":
            label = publish_probabilities(self.sink, t_ns, data["classes"], data["loglik"])
            self._label = label or self._label
        elif topic == "/pose":
            mean = np.asarray(data["mean"], dtype=float)
            if mean.shape != (3,):
                raise ValueError(f"pose mean of shape {mean.shape}")
            publish_poses(self.sink, t_ns, belief=mean)
            cov = np.asarray(data.get("cov", ()), dtype=float)
            if cov.shape == (3, 3) and np.isfinite(cov).all() and np.isfinite(mean).all():
                self.sink.log("/belief/gaussians", fm.gaussians_scene(t_ns, [(1.0, mean, cov)]),
                              t_ns)
            self._frame = "belief"
            self._whiskers(t_ns)
        elif topic == "/contact":
            self._distances = [math.nan if d is None else float(d) for d in data["distance_m"]]
            if len(self._distances) != self.layout.n_object:
                raise ValueError(f"{len(self._distances)} distances for "
                                 f"{self.layout.n_object} object whiskers")
            self._whiskers(t_ns)
        elif topic == "/event":
            text = ", ".join(f"{k}={v}" for k, v in data.items() if k != "kind")
            publish_event(self.sink, t_ns, f"{data['kind']}" + (f": {text}" if text else ""))
        elif topic == "/source" and data.get("final"):
            publish_event(self.sink, t_ns, "source ended: " + json.dumps(data))

    def _whiskers(self, t_ns: int) -> None:
        publish_whiskers(self.sink, t_ns, self.layout, distance_m=self._distances,
                         floor_textures=[self._label] * self.layout.n_floor,
                         terrain=None if self.world is None else self.world.terrain,
                         frame=self._frame)

    def close(self) -> None:
        """Complete the recording and stop the server."""
        try:
            if self.recorder is not None:
                self.recorder.close()
        finally:
            if self.server is not None:
                self.server.close()


def open_live_output(record: Any, foxglove_port: int | None, metadata: dict[str, str], *,
                     arena_seed: int | None = None) -> LiveOutput | None:
    """What ``feeler live`` writes to: a recording at ``record`` and/or a Foxglove server on
    127.0.0.1 at ``foxglove_port`` (0: a free port); None when neither is asked for.

    ``arena_seed``: the arena the localiser works on (``make_arena`` with that seed), shown
    as the scene; None without localisation.
    """
    if record is None and foxglove_port is None:
        return None
    from feeler.runtime.record import McapRecorder

    world = None
    if arena_seed is not None:
        from feeler.world import make_arena

        world = make_arena(rng=np.random.default_rng(arena_seed)).world
    server = None if foxglove_port is None else ServerSink(foxglove_port)
    try:
        rec = None if record is None else McapRecorder(record, metadata)
    except BaseException:
        if server is not None:
            server.close()
        raise
    return LiveOutput(rec, server, world=world)
