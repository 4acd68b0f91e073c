"""Recording a live run to MCAP: raw samples, results and odometry on JSON-schema channels.

MCAP (the ``mcap`` package) is what Foxglove and the ROS 2 tools open. Every message is JSON
with a JSON-schema channel, so a run opens without feeler. Topics: ``/samples`` (blocks of raw
samples, ``{"start_sample", "rate_hz", "channels", "samples": [[...], ...]}``, time on the last
axis), ``/result`` (class log-likelihoods from the workers), ``/odometry`` (the base's
differential motions), ``/pose`` (the localisation worker's belief: mean and covariance),
``/contact`` (radial contact distances, ``null`` = no contact), ``/source`` (the source's
counters) and ``/event`` (behaviour events, such as the terrain change that stopped a
``transition`` run).

The file is written under a temporary name and renamed into place by :meth:`McapRecorder.close`
after the MCAP summary and footer are written, so a path either holds a complete recording or
nothing. The caller makes sure a signal cannot interrupt a write half way (``feeler live``
turns SIGINT and SIGTERM into a stop request handled between messages).

If the recording process dies without closing (``kill -9``, the OOM killer, a power cut of the
process), the temporary ``.<name>.*.part`` file stays beside the path: the current chunk is
closed and handed to the operating system at least every ``flush_s`` (1 s), so the file holds
every message up to its last completed chunk, without the summary and footer. Such a file is
read from its start, every chunk CRC-checked, by ``feeler.signals.read_mcap(path,
partial=True)`` (without ``partial`` a file cut short is refused) and by any MCAP reader that
accepts a file without a summary;
what is lost is the last ``flush_s`` of messages and the summary's index and statistics.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

from mcap.writer import Writer

from feeler._files import _umask, check_output_file

__all__ = ["SCHEMAS", "McapRecorder"]

_NUM = {"type": "number"}
SCHEMAS: dict[str, dict[str, Any]] = {
    "/samples": {
        "title": "feeler.Samples", "type": "object",
        "properties": {"start_sample": {"type": "integer"}, "rate_hz": _NUM,
                       "channels": {"type": "array", "items": {"type": "string"}},
                       "samples": {"type": "array",
                                   "items": {"type": "array", "items": _NUM}}},
        "required": ["start_sample", "rate_hz", "channels", "samples"],
    },
    "/result": {
        "title": "feeler.Result", "type": "object",
        "properties": {"classes": {"type": "array", "items": {"type": "string"}},
                       "loglik": {"type": "array", "items": _NUM}, "label": {"type": "string"},
                       "start_sample": {"type": "integer"}, "end_sample": {"type": "integer"},
                       "start_s": _NUM, "end_s": _NUM},
    },
    "/odometry": {
        "title": "feeler.Odometry", "type": "object",
        "properties": {"dx_m": _NUM, "dy_m": _NUM, "dtheta_rad": _NUM},
        "required": ["dx_m", "dy_m", "dtheta_rad"],
    },
    "/pose": {
        "title": "feeler.PoseBelief", "type": "object",
        "properties": {"filter": {"type": "string"},
                       "mean": {"type": "array", "items": _NUM, "minItems": 3, "maxItems": 3},
                       "cov": {"type": "array", "items": {"type": "array", "items": _NUM}},
                       "observations": {"type": "integer"}},
        "required": ["mean", "cov"],
    },
    "/contact": {"title": "feeler.ContactDistances", "type": "object",
                 "properties": {"distance_m": {"type": "array",
                                               "items": {"type": ["number", "null"]}}}},
    "/source": {"title": "feeler.SourceStatus", "type": "object"},
    "/event": {"title": "feeler.Event", "type": "object",
               "properties": {"kind": {"type": "string"}}, "required": ["kind"]},
}


class McapRecorder:
    """Write topics of :data:`SCHEMAS` to an MCAP file.

    Parameters
    ----------
    path : path
        The final file; written as ``.<name>.*.part`` beside it until :meth:`close`.
    metadata : dict of str to str, optional
        Stored as an MCAP metadata record named ``feeler``.
    flush_s : float, default=1.0
        Close the current chunk and write it out at least this often (what a crash loses).
    """

    def __init__(self, path: str | os.PathLike, metadata: dict[str, str] | None = None, *,
                 flush_s: float = 1.0) -> None:
        self.path = check_output_file(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".part",
                                   dir=self.path.parent)
        self._tmp = Path(tmp)
        os.fchmod(fd, 0o666 & ~_umask())  # as every other output (mkstemp makes it 0600)
        self._fh = os.fdopen(fd, "wb")
        self._w = Writer(self._fh, enable_data_crcs=True)  # every byte of the data section
        self._w.start(profile="", library="feeler")
        self._channels: dict[str, int] = {}
        for topic, schema in SCHEMAS.items():
            sid = self._w.register_schema(name=schema["title"], encoding="jsonschema",
                                          data=json.dumps(schema).encode())
            self._channels[topic] = self._w.register_channel(topic=topic,
                                                             message_encoding="json",
                                                             schema_id=sid)
        if metadata:
            self._w.add_metadata("feeler", {str(k): str(v) for k, v in metadata.items()})
        self.messages = 0
        self.flush_s = flush_s
        self._flushed = time.monotonic()
        self._w.flush()  # the header, schemas and channels are on disk before any message
        self._closed = False

    def write(self, topic: str, data: dict[str, Any], log_time_ns: int) -> None:
        """Add one message (``log_time_ns``: nanoseconds, the run's clock)."""
        self._w.add_message(channel_id=self._channels[topic], log_time=int(log_time_ns),
                            publish_time=int(log_time_ns), sequence=self.messages,
                            data=json.dumps(data, separators=(",", ":")).encode())
        self.messages += 1
        now = time.monotonic()
        if now - self._flushed >= self.flush_s:
            self._flushed = now
            self._w.flush()  # the chunk so far is complete on disk

    def write_encoded(self, topic: str, data: bytes, log_time_ns: int, *, schema_name: str,
                      schema_encoding: str, schema_data: bytes, message_encoding: str) -> None:
        """Add one message already encoded, on a channel outside :data:`SCHEMAS` (such as a
        Foxglove well-known schema in protobuf), registered on its first message."""
        if topic not in self._channels:
            sid = self._w.register_schema(name=schema_name, encoding=schema_encoding,
                                          data=schema_data)
            self._channels[topic] = self._w.register_channel(
                topic=topic, message_encoding=message_encoding, schema_id=sid)
        self._w.add_message(channel_id=self._channels[topic], log_time=int(log_time_ns),
                            publish_time=int(log_time_ns), sequence=self.messages, data=data)
        self.messages += 1

    def close(self) -> Path:
        """Write the summary and footer, then rename the file into place."""
        if not self._closed:
            self._closed = True
            self._w.finish()
            self._fh.flush()
            os.fsync(self._fh.fileno())
            self._fh.close()
            os.replace(self._tmp, self.path)
        return self.path

    def discard(self) -> None:
        """Drop the partial file (an error before anything worth keeping)."""
        if not self._closed:
            self._closed = True
            self._fh.close()
            with contextlib.suppress(OSError):
                self._tmp.unlink()
