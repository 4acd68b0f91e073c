"""The hub's message schemas: what a message of each topic must hold before it touches state.

Every message from outside the hub's process is a msgpack map ``{"v": 1, "topic", "data"}``.
:func:`check_message` refuses, with a :class:`BadMessage` naming its *kind* (a small fixed
set, used to count and rate-limit the hub's warnings), anything that is not plain JSON-like
data or breaks its topic's schema:

- any topic: ``data`` is a map of at most :data:`MAX_ITEMS` entries per map or list, nested at
  most :data:`MAX_DEPTH` deep, of ``None``, booleans, 64-bit integers, *finite* floats,
  strings of at most :data:`MAX_STRING` characters (no bytes, no msgpack extension types),
  with string keys; the whole message at most :data:`MAX_MESSAGE_BYTES`;
- ``odometry``: finite ``dx_m``, ``dy_m`` within ±:data:`MAX_STEP_M` and ``dtheta_rad``
  within ±:data:`MAX_STEP_RAD` (one report of a base that reports every 50 ms; a Create 2
  drives at most 0.5 m/s, so 1 m is two seconds at full speed: anything larger is not a
  motion but a bug or an attack), and ``pose``, when present, three finite numbers;
- ``result``: ``classes`` (strings), ``loglik`` (as many finite numbers), ``label`` (one of
  the classes), sample indices ``0 <= start_sample <= end_sample``, finite ``start_s`` and
  ``end_s``, integer stamps ``sample_time_ns`` and ``published_ns``, an integer ``seq``;
  ``smoothed`` (as many numbers) and ``smoothed_label`` when present;
- ``pose``: ``mean`` (3 finite numbers), ``cov`` (3 × 3 finite), ``published_ns``;
- ``contact``: ``distance_m``, numbers (metres, >= 0) or ``None``;
- ``source``: non-negative integer counters ``samples``, ``dropped``;
- ``event``: a string ``kind``.

The same checks run where the hub's re-published messages are consumed (``feeler live``), so
what reaches a recording or a status line is always plain, finite JSON.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any

__all__ = [
    "BAD_KINDS",
    "MAX_DEPTH",
    "MAX_ITEMS",
    "MAX_MESSAGE_BYTES",
    "MAX_STEP_M",
    "MAX_STEP_RAD",
    "MAX_STRING",
    "BadMessage",
    "check_data",
    "check_message",
]

MAX_MESSAGE_BYTES = 64 * 1024
"""Largest message the hub accepts, bytes (a result of 256 classes is about 10 KiB)."""
MAX_DEPTH = 8
"""Deepest nesting of maps and lists in a message's data."""
MAX_ITEMS = 4096
"""Most entries of one map or list."""
MAX_STRING = 1024
"""Longest string, characters."""
MAX_STEP_M = 1.0
"""Largest odometry increment the hub accepts, m per report (per component)."""
MAX_STEP_RAD = math.pi
"""Largest heading increment the hub accepts, rad per report."""
_INT64 = 1 << 63
TOPIC = re.compile(r"^[a-z][a-z0-9_]{0,31}$")

BAD_KINDS = ("size", "decode", "version", "frames", "topic", "schema", "bounds", "query",
             "cap")
"""Every kind of refusal the hub counts (``stats()["bad_by_kind"]``)."""


class BadMessage(ValueError):
    """A message the hub refuses: counted under :attr:`kind` and dropped.

    Parameters
    ----------
    kind : str
        One of :data:`BAD_KINDS`.
    detail : str
        What was wrong (cut to 200 characters).
    """

    def __init__(self, kind: str, detail: str) -> None:
        if kind not in BAD_KINDS:
            raise ValueError(f"unknown kind {kind!r}")
        self.kind = kind
        self.detail = detail if len(detail) <= 200 else detail[:197] + "..."
        super().__init__(self.detail)


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_data(value: Any, where: str = "data", depth: int = 0) -> None:
    """BadMessage unless ``value`` is plain, finite, bounded JSON-like data (see the module)."""
    if value is None or isinstance(value, bool | str):
        if isinstance(value, str) and len(value) > MAX_STRING:
            raise BadMessage("schema", f"{where}: string of {len(value)} characters exceeds "
                             f"{MAX_STRING}")
        return
    if isinstance(value, int):
        if not -_INT64 <= value < _INT64:
            raise BadMessage("schema", f"{where}: integer beyond 64 bits")
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise BadMessage("bounds", f"{where}: {value} is not finite")
        return
    if depth >= MAX_DEPTH and isinstance(value, list | dict):
        raise BadMessage("schema", f"{where}: nested deeper than {MAX_DEPTH}")
    if isinstance(value, list):
        if len(value) > MAX_ITEMS:
            raise BadMessage("schema", f"{where}: list of {len(value)} items exceeds {MAX_ITEMS}")
        for i, v in enumerate(value):
            check_data(v, f"{where}[{i}]", depth + 1)
        return
    if isinstance(value, dict):
        if len(value) > MAX_ITEMS:
            raise BadMessage("schema", f"{where}: map of {len(value)} keys exceeds {MAX_ITEMS}")
        for k, v in value.items():
            if not isinstance(k, str) or len(k) > 64:
                raise BadMessage("schema", f"{where}: key {_short(k)} is not a short string")
            check_data(v, f"{where}.{k}", depth + 1)
        return
    raise BadMessage("schema", f"{where}: {type(value).__name__} is not JSON-like data")


# -- per-topic schemas -----------------------------------------------------------------------


def _number(data: dict, key: str, topic: str, *, low: float = -math.inf,
            high: float = math.inf, required: bool = True) -> None:
    v = data.get(key)
    if v is None and not required:
        return
    if not isinstance(v, int | float) or isinstance(v, bool):
        raise BadMessage("schema", f"{topic}.{key} must be a number, got {_short(v)}")
    if not low <= v <= high:
        raise BadMessage("bounds", f"{topic}.{key} = {v:g} outside [{low:g}, {high:g}]")


def _integer(data: dict, key: str, topic: str, *, low: int = -_INT64,
             required: bool = True) -> None:
    v = data.get(key)
    if v is None and not required:
        return
    if not isinstance(v, int) or isinstance(v, bool):
        raise BadMessage("schema", f"{topic}.{key} must be an integer, got {_short(v)}")
    if v < low:
        raise BadMessage("bounds", f"{topic}.{key} = {v} below {low}")


def _numbers(data: dict, key: str, topic: str, n: int | None = None, *,
             required: bool = True) -> list:
    v = data.get(key)
    if v is None and not required:
        return []
    if not isinstance(v, list) or not all(
            isinstance(x, int | float) and not isinstance(x, bool) for x in v):
        raise BadMessage("schema", f"{topic}.{key} must be a list of numbers, got {_short(v)}")
    if n is not None and len(v) != n:
        raise BadMessage("schema", f"{topic}.{key} needs {n} numbers, got {len(v)}")
    return v


def _string(data: dict, key: str, topic: str, *, required: bool = True) -> None:
    v = data.get(key)
    if v is None and not required:
        return
    if not isinstance(v, str):
        raise BadMessage("schema", f"{topic}.{key} must be a string, got {_short(v)}")


def _odometry(d: dict) -> None:
    for k in ("dx_m", "dy_m"):
        _number(d, k, "odometry", low=-MAX_STEP_M, high=MAX_STEP_M)
    _number(d, "dtheta_rad", "odometry", low=-MAX_STEP_RAD, high=MAX_STEP_RAD)
    _numbers(d, "pose", "odometry", 3, required=False)


def _result(d: dict) -> None:
    classes = d.get("classes")
    if (not isinstance(classes, list) or not classes
            or not all(isinstance(c, str) for c in classes)):
        raise BadMessage("schema", f"result.classes must be a list of strings, got "
                         f"{_short(classes)}")
    _numbers(d, "loglik", "result", len(classes))
    _string(d, "label", "result")
    if d["label"] not in classes:
        raise BadMessage("schema", f"result.label {_short(d['label'])} is not one of the classes")
    _integer(d, "start_sample", "result", low=0)
    _integer(d, "end_sample", "result", low=d["start_sample"])
    for k in ("start_s", "end_s"):
        _number(d, k, "result")
    for k in ("sample_time_ns", "published_ns", "seq"):
        _integer(d, k, "result", low=0)
    _numbers(d, "smoothed", "result", len(classes), required=False)
    if d.get("smoothed_label") is not None and d["smoothed_label"] not in classes:
        raise BadMessage("schema", "result.smoothed_label is not one of the classes")


def _pose(d: dict) -> None:
    _numbers(d, "mean", "pose", 3)
    cov = d.get("cov")
    if not isinstance(cov, list) or len(cov) != 3:
        raise BadMessage("schema", f"pose.cov must be 3 × 3, got {_short(cov)}")
    for i, row in enumerate(cov):
        _numbers({"row": row}, "row", f"pose.cov[{i}]", 3)
    _integer(d, "published_ns", "pose", low=0)


def _contact(d: dict) -> None:
    v = d.get("distance_m")
    if not isinstance(v, list) or not all(
            x is None or (isinstance(x, int | float) and not isinstance(x, bool) and x >= 0)
            for x in v):
        raise BadMessage("schema", f"contact.distance_m must be a list of distances >= 0 or "
                         f"null, got {_short(v)}")


def _source(d: dict) -> None:
    for k in ("samples", "dropped"):
        _integer(d, k, "source", low=0)


def _event(d: dict) -> None:
    _string(d, "kind", "event")


SCHEMAS: dict[str, Callable[[dict], None]] = {
    "odometry": _odometry, "result": _result, "pose": _pose, "contact": _contact,
    "source": _source, "event": _event,
}


def check_message(msg: Any) -> tuple[str, dict[str, Any]]:
    """``(topic, data)`` of a decoded input message; BadMessage if it breaks a schema."""
    if not isinstance(msg, dict):
        raise BadMessage("decode", f"expected a map, got {type(msg).__name__}")
    topic, data = msg.get("topic"), msg.get("data")
    if not isinstance(topic, str) or not TOPIC.match(topic):
        raise BadMessage("topic", f"bad topic {_short(topic)}")
    if not isinstance(data, dict):
        raise BadMessage("schema", f"topic {topic}: data must be a map, got "
                         f"{type(data).__name__}")
    check_data(msg)
    check = SCHEMAS.get(topic)
    if check is not None:
        check(data)
    return topic, data
