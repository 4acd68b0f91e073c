"""Where Foxglove messages go: an MCAP recording, a Foxglove WebSocket server, or both.

The topics feeler publishes (:data:`TOPICS`) and their schemas are fixed, so a recording, a
live server and the layout ``docs/foxglove/feeler.json`` all agree:

========================== ============================= ======================================
topic                      schema                        what
========================== ============================= ======================================
``/scene``                 ``foxglove.SceneUpdate``      the arena or track: ground coloured by
                                                         terrain, walls, obstacles
``/tf``                    ``foxglove.FrameTransforms``  ``world`` → ``robot`` (true pose) and
                                                         ``world`` → ``belief`` (estimate)
``/pose/truth``            ``foxglove.PoseInFrame``      the true pose
``/pose/belief``           ``foxglove.PoseInFrame``      the filter's estimate
``/whiskers``              ``foxglove.SceneUpdate``      whiskers and their contacts, floor
                                                         whiskers with their texture; rod
                                                         sensors on or off the track
``/belief/particles``      ``foxglove.PointCloud``       a particle filter's particles
``/belief/grid``           ``foxglove.Grid``             a grid filter's belief over position
``/map/learned``           ``foxglove.Grid``             tactile SLAM's learned texture map:
                                                         per tile each texture's probability
                                                         and the most probable one's index
``/belief/gaussians``      ``foxglove.SceneUpdate``      the belief as Gaussians: each
                                                         hypothesis (multi) or the estimate
                                                         (EKF, odometry, the others' moments)
                                                         as a 95 % ellipse, heading, weight
``/texture/probabilities`` JSON ``feeler.Probabilities`` per-window class probabilities
``/log``                   ``foxglove.Log``              events (whisks, turn-ins, stops, ...)
========================== ============================= ======================================

Messages are protobuf, encoded by the ``foxglove`` SDK (its well-known schemas), except the
class probabilities, which have no Foxglove schema: JSON with a JSON schema, for the Plot
and Raw Messages panels.
"""

from __future__ import annotations

import json
import logging
import socket
import time
from typing import Any, Protocol

from feeler.errors import ParameterError

__all__ = ["PROBABILITIES_SCHEMA", "TOPICS", "FoxgloveSink", "RecorderSink", "ServerSink",
           "Tee"]

logger = logging.getLogger(__name__)

#: topic -> the ``foxglove.messages`` class (or ``"json"`` for feeler's JSON channel)
TOPICS: dict[str, str] = {
    "/scene": "SceneUpdate",
    "/tf": "FrameTransforms",
    "/pose/truth": "PoseInFrame",
    "/pose/belief": "PoseInFrame",
    "/whiskers": "SceneUpdate",
    "/belief/particles": "PointCloud",
    "/belief/grid": "Grid",
    "/map/learned": "Grid",
    "/belief/gaussians": "SceneUpdate",
    "/texture/probabilities": "json",
    "/log": "Log",
}

PROBABILITIES_SCHEMA: dict[str, Any] = {
    "title": "feeler.Probabilities", "type": "object",
    "properties": {"classes": {"type": "array", "items": {"type": "string"}},
                   "probabilities": {"type": "array", "items": {"type": "number"}},
                   "label": {"type": "string"}, "sensor": {"type": "string"},
                   "p": {"type": "object", "additionalProperties": {"type": "number"}}},
    "required": ["classes", "probabilities", "label"],
}


def _check(topic: str, message: Any) -> None:
    want = TOPICS.get(topic)
    if want is None:
        raise ParameterError(f"unknown Foxglove topic {topic!r}; valid: {', '.join(TOPICS)}")
    got = "json" if isinstance(message, dict) else type(message).__name__
    if got != want:
        raise ParameterError(f"topic {topic} carries {want} messages, got {got}")


class FoxgloveSink(Protocol):
    """Takes ``(topic, message, t_ns)``: a ``foxglove.messages`` object, or a dict for JSON."""

    def log(self, topic: str, message: Any, t_ns: int) -> None: ...


class RecorderSink:
    """Messages into an open :class:`feeler.runtime.record.McapRecorder` (beside feeler's own
    JSON channels); each topic's channel is registered on its first message."""

    def __init__(self, recorder: Any) -> None:
        self.recorder = recorder

    def log(self, topic: str, message: Any, t_ns: int) -> None:
        _check(topic, message)
        if isinstance(message, dict):
            self.recorder.write_encoded(
                topic, json.dumps(message, separators=(",", ":")).encode(), t_ns,
                schema_name=PROBABILITIES_SCHEMA["title"], schema_encoding="jsonschema",
                schema_data=json.dumps(PROBABILITIES_SCHEMA).encode(), message_encoding="json")
            return
        schema = type(message).get_schema()
        self.recorder.write_encoded(topic, message.encode(), t_ns, schema_name=schema.name,
                                    schema_encoding=schema.encoding, schema_data=schema.data,
                                    message_encoding="protobuf")


class ServerSink:
    """A Foxglove WebSocket server (the ``foxglove`` SDK's) that advertises every topic of
    :data:`TOPICS` and sends each message to the connected clients.

    Parameters
    ----------
    port : int
        TCP port; 0 picks a free one (see :attr:`port`).
    host : str, default="127.0.0.1"
        Loopback unless told otherwise.
    name : str
        The server's name, shown by Foxglove.

    Use as a context manager, or call :meth:`close`: the server is stopped and its channels
    closed.
    """

    def __init__(self, port: int = 8765, *, host: str = "127.0.0.1", name: str = "feeler") -> None:
        import foxglove.channels as fc

        import foxglove

        if not isinstance(port, int) or isinstance(port, bool) or not 0 <= port <= 65535:
            raise ParameterError(f"port must be an integer 0..65535, got {port!r}")
        self._ctx = foxglove.Context()
        self._channels: dict[str, Any] = {}
        for topic, kind in TOPICS.items():
            if kind == "json":
                self._channels[topic] = foxglove.Channel(
                    topic, schema=foxglove.Schema(
                        name=PROBABILITIES_SCHEMA["title"], encoding="jsonschema",
                        data=json.dumps(PROBABILITIES_SCHEMA).encode()),
                    message_encoding="json", context=self._ctx)
            else:
                self._channels[topic] = getattr(fc, f"{kind}Channel")(topic, context=self._ctx)
        try:
            self._server = foxglove.start_server(name=name, host=host, port=port,
                                                 context=self._ctx)
        except Exception as exc:  # the SDK's error for a port in use, a bad host, ...
            for ch in self._channels.values():
                ch.close()
            raise ParameterError(f"cannot serve Foxglove on {host}:{port} ({exc})") from None
        self.port = int(self._server.port)
        self.host = host
        logger.info("Foxglove WebSocket server on ws://%s:%d", host, self.port)
        self._closed = False

    def log(self, topic: str, message: Any, t_ns: int) -> None:
        _check(topic, message)
        ch = self._channels[topic]
        if isinstance(message, dict):
            ch.log(json.dumps(message, separators=(",", ":")).encode(), log_time=int(t_ns))
        else:
            ch.log(message, log_time=int(t_ns))

    def close(self, timeout_s: float = 2.0) -> None:
        """Stop the server and close the channels (idempotent); waits up to ``timeout_s``
        for the port to stop listening (the SDK stops its server asynchronously)."""
        if self._closed:
            return
        self._closed = True
        self._server.stop()
        for ch in self._channels.values():
            ch.close()
        deadline = time.monotonic() + timeout_s
        while _listening(self.host, self.port):
            if time.monotonic() > deadline:
                logger.warning("Foxglove server on %s:%d still listening after %.1f s",
                               self.host, self.port, timeout_s)
                break
            time.sleep(0.01)

    def __enter__(self) -> ServerSink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _listening(host: str, port: int) -> bool:
    with socket.socket() as s:
        s.settimeout(0.2)
        return s.connect_ex((host, port)) == 0


class Tee:
    """Every message to each of ``sinks``."""

    def __init__(self, *sinks: FoxgloveSink) -> None:
        self.sinks = [s for s in sinks if s is not None]

    def log(self, topic: str, message: Any, t_ns: int) -> None:
        for s in self.sinks:
            s.log(topic, message, t_ns)
