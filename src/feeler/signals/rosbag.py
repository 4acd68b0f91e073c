"""Robot logs as recordings: ROS 1 bags, ROS 2 bags and MCAP files of ROS 2 messages.

The bags are read with the pure-Python ``rosbags`` library (no ROS installation needed):

* a ROS 1 bag, ``run.bag``;
* a ROS 2 bag, the folder holding ``metadata.yaml`` and its ``.db3`` (SQLite) or ``.mcap``
  storage file, or the storage file alone;
* an MCAP file of ROS 2 (CDR) messages. An MCAP file that ``feeler live --record`` wrote
  (JSON channels) is read by :func:`feeler.signals.mcap.read_mcap` instead.

Topics and channels
-------------------
Each topic read gives a group of channels named ``<topic>.<field>``, the topic without its
leading slash and the message field as ROS writes its path:

* ``sensor_msgs/msg/Imu``: ``imu/data.angular_velocity.x|y|z`` (rad/s) and
  ``imu/data.linear_acceleration.x|y|z`` (m/s²) for the topic ``/imu/data``; the header
  stamp gives the time.
* ``geometry_msgs/msg/Vector3Stamped``: ``<topic>.vector.x|y|z``; the header stamp.
* ``std_msgs/msg/Float32MultiArray``: ``<topic>.data.0``, ``<topic>.data.1``, ... (one per
  element); the time the bag received the message.

The element count of a ``Float32MultiArray`` topic must stay the same in every message.

Remapping
---------
A topic given as ``SOURCE:=NAME`` (ROS's remapping syntax) reads the bag's ``SOURCE`` under
the name ``NAME``, and the channels follow: ``/imu/data:=/imu`` gives ``imu.angular_velocity.x``
and so on, the channels of a model trained on a bag whose IMU was ``/imu``.

Labels on a topic
-----------------
``labels_topic`` names a ``std_msgs/msg/String`` topic whose messages label the recording:
each names the terrain from the time the bag received it until the next message, the last
until the recording's end (:func:`feeler.signals.labels.segments_from_messages`). The time
before the first message is unlabelled.

Clocks
------
A topic's stamps must increase. They must also be even: no interval may differ from the
median interval by more than ``max_jitter`` (0.5) of it — a lost message (an interval of
twice the median) is refused — unless ``resample_hz`` is given: then every topic is linearly
interpolated (:func:`numpy.interp`) onto the even clock ``t0 + k / resample_hz``. Several
topics are merged onto one clock (the resample clock, or else the first topic's stamps)
over the time they all cover. :func:`inspect_rosbag` reports each topic's rate (from the
median interval), jitter and largest gap without refusing anything.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from feeler._validation import check_real
from feeler.errors import DataError, ParameterError
from feeler.signals.labels import segments_from_messages
from feeler.signals.mcap import check_mcap, mcap_kind
from feeler.signals.recording import Recording

__all__ = [
    "SUPPORTED_TYPES",
    "TopicStamps",
    "UnevenStampsError",
    "inspect_rosbag",
    "is_rosbag",
    "is_rosbag_folder",
    "parse_topic",
    "read_rosbag",
    "suggest_remap",
]

logger = logging.getLogger(__name__)


def _imu(msg: Any) -> list[float]:
    w, a = msg.angular_velocity, msg.linear_acceleration
    return [w.x, w.y, w.z, a.x, a.y, a.z]


def _vector3(msg: Any) -> list[float]:
    v = msg.vector
    return [v.x, v.y, v.z]


def _array(msg: Any) -> list[float]:
    return list(np.asarray(msg.data, dtype=float))


# message type -> (values of one message, channel fields or None for one per array element,
# whether the header stamp gives the time)
SUPPORTED_TYPES: dict[str, tuple[Callable[[Any], list[float]], tuple[str, ...] | None, bool]] = {
    "sensor_msgs/msg/Imu": (
        _imu,
        tuple(f"{f}.{c}" for f in ("angular_velocity", "linear_acceleration") for c in "xyz"),
        True,
    ),
    "geometry_msgs/msg/Vector3Stamped": (_vector3, ("vector.x", "vector.y", "vector.z"), True),
    "std_msgs/msg/Float32MultiArray": (_array, None, False),
}


LABEL_TYPE = "std_msgs/msg/String"


class UnevenStampsError(DataError):
    """A topic's stamps are too uneven to be taken as one rate; resample them."""


@dataclass(frozen=True)
class TopicStamps:
    """The clock of one topic of a bag.

    Attributes
    ----------
    topic, msgtype : str
    n_messages : int
    channels : tuple of str
    rate_hz : float
        ``1 / interval_s``.
    interval_s : float
        Median time between messages, s.
    jitter_s : float
        Standard deviation of the intervals, s.
    largest_gap_s : float
        Longest interval, s.
    start_s, end_s : float
        First and last stamp, s since the epoch of the bag's clock.
    even : bool
        Whether every interval is within ``max_jitter`` of the median (readable without
        resampling).
    """

    topic: str
    msgtype: str
    n_messages: int
    channels: tuple[str, ...]
    rate_hz: float
    interval_s: float
    jitter_s: float
    largest_gap_s: float
    start_s: float
    end_s: float
    even: bool

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        d = asdict(self)
        d["channels"] = list(self.channels)
        return d


@dataclass(frozen=True)
class _Stream:
    topic: str
    msgtype: str
    t_ns: np.ndarray  # (n,) int64 stamps
    values: np.ndarray  # (n_channels, n)
    channels: tuple[str, ...]


def is_rosbag_folder(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a ROS 2 bag folder (it holds ``metadata.yaml``)."""
    p = Path(path)
    return p.is_dir() and (p / "metadata.yaml").is_file()


def is_rosbag(path: str | os.PathLike) -> bool:
    """Whether ``path`` is read by :func:`read_rosbag`: a ``.bag`` or ``.db3`` file, a folder
    with ``metadata.yaml``, or an ``.mcap`` file of ROS messages."""
    p = Path(path)
    if p.is_dir():
        return is_rosbag_folder(p)
    suffix = p.suffix.lower()
    return suffix in (".bag", ".db3") or (suffix == ".mcap" and mcap_kind(p) == "ros")


def _prefix(topic: str) -> str:
    return topic.lstrip("/") or topic


def parse_topic(spec: str) -> tuple[str, str]:
    """``(source, name)`` of a topic argument: ``/imu`` → ``("/imu", "/imu")``,
    ``/imu/data:=/imu`` → ``("/imu/data", "/imu")`` (read ``/imu/data`` as ``/imu``).

    Raises
    ------
    ParameterError
        An empty side, or more than one ``:=``.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise ParameterError(f"a topic must be a non-empty name, got {spec!r}")
    parts = [x.strip() for x in spec.split(":=")]
    if len(parts) > 2 or not all(parts):
        raise ParameterError(
            f"topic {spec!r}: expected TOPIC or SOURCE:=NAME (such as /imu/data:=/imu)"
        )
    return parts[0], parts[-1]


def _parse_topics(topics: Sequence[str] | None) -> dict[str, str] | None:
    """``{source: name}`` of the topic arguments, refusing a topic or a name given twice."""
    if topics is None:
        return None
    pairs = [parse_topic(t) for t in topics]
    out: dict[str, str] = {}
    for src, name in pairs:
        if src in out and out[src] != name:
            raise ParameterError(f"topic {src} is read twice, as {out[src]} and {name}")
        out[src] = name
    names = list(out.values())
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ParameterError(f"several topics are read under the name {', '.join(twice)}")
    return out


def suggest_remap(have: Sequence[str], want: Sequence[str]) -> list[str]:
    """Remappings ``/SOURCE:=/NAME`` that would give the channels ``want`` from a recording
    whose channels are ``have`` (channels ``<topic>.<field>`` as :func:`read_rosbag` names
    them): a topic of ``have`` with every field that a topic of ``want`` needs.

    >>> suggest_remap(["imu/data.a.x", "imu/data.a.y"], ["imu.a.x", "imu.a.y"])
    ['/imu/data:=/imu']
    """
    def groups(names: Sequence[str]) -> dict[str, set[str]]:
        out: dict[str, set[str]] = {}
        for c in names:
            topic, dot, field = c.partition(".")
            if dot:
                out.setdefault(topic, set()).add(field)
        return out

    g_have, g_want = groups(have), groups(want)
    out = []
    for w, fields in g_want.items():
        if w in g_have and fields <= g_have[w]:
            continue
        match = [h for h, f in g_have.items() if fields <= f and h not in g_want]
        if len(match) == 1:
            out.append(f"/{match[0]}:=/{w}")
    return out


def _remap_hint(asked: str, have: dict[str, tuple[str | None, int]]) -> str:
    usable = [t for t, (m, _) in have.items() if m in SUPPORTED_TYPES]
    if len(usable) == 1 and usable[0] != asked:
        return f"; to read {usable[0]} as {asked}, remap it: --topic {usable[0]}:={asked}"
    return ""


def _listing(topics: dict[str, tuple[str | None, int]]) -> str:
    if not topics:
        return "no topics"
    return ", ".join(f"{t} ({m or 'several types'}, {n} messages)" for t, (m, n) in topics.items())


def _choose(p: Path, topics: Sequence[str] | None, have: dict[str, tuple[str | None, int]]) -> list[str]:
    """The topics to read: those asked for, or the bag's one topic of a supported type."""
    supported = ", ".join(SUPPORTED_TYPES)
    if topics is None:
        usable = [t for t, (m, _) in have.items() if m in SUPPORTED_TYPES]
        if len(usable) != 1:
            raise DataError(
                f"{p}: name the topics to read (topics=, --topic); the bag has {_listing(have)}"
            )
        logger.info("%s: reading its one topic of a supported type, %s", p, usable[0])
        return usable
    chosen = list(dict.fromkeys(topics))
    for t in chosen:
        if t not in have:
            raise DataError(
                f"{p}: no topic {t}; the bag has {_listing(have)}{_remap_hint(t, have)}"
            )
        msgtype = have[t][0]
        if msgtype not in SUPPORTED_TYPES:
            raise DataError(
                f"{p}: topic {t} has type {msgtype or 'of several types'}, which feeler cannot "
                f"read; supported: {supported}"
            )
    return chosen


def _check_labels_topic(p: Path, topic: str, have: dict[str, tuple[str | None, int]]) -> None:
    if topic not in have:
        raise DataError(f"{p}: no labels topic {topic}; the bag has {_listing(have)}")
    if have[topic][0] != LABEL_TYPE:
        raise DataError(f"{p}: labels topic {topic} has type {have[topic][0] or 'of several types'}"
                        f"; a labels topic must be {LABEL_TYPE}")


def _read_streams(p: Path, topics: Sequence[str] | None, labels_topic: str | None = None
                  ) -> tuple[list[_Stream], tuple[np.ndarray, list[str]] | None]:
    """The chosen topics of the bag ``p`` (stamps and values in the order they were received,
    each under its remapped name) and the labels topic's receive times (ns) and strings."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if not p.exists():
        raise DataError(f"{p}: no such file or folder")
    remap = _parse_topics(topics)
    for f in [p] if p.suffix.lower() == ".mcap" else sorted(p.glob("*.mcap")) if p.is_dir() else []:
        check_mcap(f)  # rosbags checks no CRC: a damaged MCAP storage file is refused first
    ros1 = p.suffix.lower() == ".bag"
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    stamps: dict[str, list[int]] = {}
    rows: dict[str, list[list[float]]] = {}
    label_t: list[int] = []
    label_s: list[str] = []
    where = str(p)
    try:
        with AnyReader([p], default_typestore=store) as reader:
            have = {t: (i.msgtype, i.msgcount) for t, i in reader.topics.items()}
            chosen = _choose(p, None if remap is None else list(remap), have)
            if labels_topic is not None:
                _check_labels_topic(p, labels_topic, have)
            for t in chosen:
                stamps[t], rows[t] = [], []
            conns = [c for c in reader.connections
                     if c.topic in stamps or c.topic == labels_topic]
            for conn, t_ns, raw in reader.messages(conns):
                where = f"{p}, topic {conn.topic}"
                msg = reader.deserialize(raw, conn.msgtype)
                if conn.topic == labels_topic:
                    label_t.append(int(t_ns))
                    label_s.append(str(msg.data))
                    continue
                values, _, stamped = SUPPORTED_TYPES[conn.msgtype]
                if stamped:
                    t_ns = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
                stamps[conn.topic].append(t_ns)
                rows[conn.topic].append(values(msg))
    except (DataError, ParameterError):
        raise
    except Exception as exc:  # the reader boundary: a corrupt bag fails in many ways
        raise DataError(
            f"{where}: cannot read as a ROS bag ({type(exc).__name__}: {exc})"
        ) from None
    names = remap or {t: t for t in chosen}
    streams = [_stream(p, t, have[t][0], stamps[t], rows[t], names.get(t, t)) for t in chosen]
    labels = None
    if labels_topic is not None:
        if not label_t:
            raise DataError(f"{p}: labels topic {labels_topic} has no messages")
        order = np.argsort(np.asarray(label_t, dtype=np.int64), kind="stable")
        labels = (np.asarray(label_t, dtype=np.int64)[order], [label_s[i] for i in order])
    return streams, labels


def _stream(p: Path, topic: str, msgtype: str, t_ns: list[int], rows: list[list[float]],
            name: str) -> _Stream:
    if len(rows) < 2:
        raise DataError(f"{p}: topic {topic} has {len(rows)} message(s); need at least 2")
    width = len(rows[0])
    for i, r in enumerate(rows):
        if len(r) != width:
            raise DataError(
                f"{p}: topic {topic} message {i} has {len(r)} elements, the first had {width}; "
                "the element count must stay the same"
            )
    if width == 0:
        raise DataError(f"{p}: topic {topic} has messages with no elements")
    fields = SUPPORTED_TYPES[msgtype][1] or tuple(f"data.{i}" for i in range(width))
    t = np.asarray(t_ns, dtype=np.int64)
    step = np.diff(t)
    if np.any(step <= 0):
        i = int(np.argmax(step <= 0)) + 1
        how = "at the same time as" if step[i - 1] == 0 else f"{-step[i - 1] * 1e-6:.6g} ms before"
        raise DataError(
            f"{p}: stamps of topic {topic} must increase; message {i} is stamped {how} "
            f"message {i - 1}"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        values = np.asarray(rows, dtype=float).T
    if not np.isfinite(values).all():
        k = int(np.argmax(~np.isfinite(values).all(axis=0)))
        raise DataError(f"{p}: topic {topic} message {k} holds a value that is not finite")
    return _Stream(name, msgtype, t, values, tuple(f"{_prefix(name)}.{f}" for f in fields))


def _stamps(s: _Stream, max_jitter: float) -> TopicStamps:
    dt = np.diff(s.t_ns).astype(float)  # ns, exact: an even clock has no jitter at all
    med = float(np.median(dt))
    return TopicStamps(
        topic=s.topic,
        msgtype=s.msgtype,
        n_messages=int(s.t_ns.shape[0]),
        channels=s.channels,
        rate_hz=1e9 / med,
        interval_s=med * 1e-9,
        jitter_s=float(np.std(dt)) * 1e-9,
        largest_gap_s=float(dt.max()) * 1e-9,
        start_s=float(s.t_ns[0]) * 1e-9,
        end_s=float(s.t_ns[-1]) * 1e-9,
        even=bool(np.max(np.abs(dt - med)) <= max_jitter * med),
    )


def _check(topics: Sequence[str] | None, resample_hz: float | None, max_jitter: float) -> None:
    if topics is not None and (isinstance(topics, str) or not all(
            isinstance(t, str) and t for t in topics) or not topics):
        raise ParameterError(f"topics must be a non-empty sequence of topic names, got {topics!r}")
    _parse_topics(topics)
    if resample_hz is not None:
        check_real("resample_hz", resample_hz, low=0, low_open=True)
    check_real("max_jitter", max_jitter, low=0)


def inspect_rosbag(
    path: str | os.PathLike, *, topics: Sequence[str] | None = None, max_jitter: float = 0.5
) -> dict[str, TopicStamps]:
    """The clock of each topic read from a bag, uneven or not.

    Parameters
    ----------
    path : path
        A ROS 1 bag, a ROS 2 bag folder or storage file, or an MCAP file of ROS messages.
    topics : sequence of str, optional
        Default: the bag's one topic of a supported type. ``SOURCE:=NAME`` reads ``SOURCE``
        under the name ``NAME``.
    max_jitter : float
        Largest deviation of an interval from the median, as a fraction of it, that counts
        as even.

    Returns
    -------
    dict of str to TopicStamps
        In the order of ``topics``.
    """
    _check(topics, None, max_jitter)
    p = Path(path)
    return {s.topic: _stamps(s, max_jitter) for s in _read_streams(p, topics)[0]}


def read_rosbag(
    path: str | os.PathLike,
    *,
    topics: Sequence[str] | None = None,
    resample_hz: float | None = None,
    label: str | None = None,
    run_id: str | None = None,
    max_jitter: float = 0.5,
    labels_topic: str | None = None,
) -> Recording:
    """Topics of a ROS bag or MCAP file as one Recording on one clock.

    Parameters
    ----------
    path : path
        A ROS 1 bag (``.bag``), a ROS 2 bag (its folder, or its ``.db3`` / ``.mcap`` storage
        file), or an MCAP file of ROS 2 messages.
    topics : sequence of str, optional
        Topics to read, each a group of channels (see the module notes); default: the bag's
        one topic of a supported type. ``SOURCE:=NAME`` reads ``SOURCE`` under the name
        ``NAME`` (its channels are ``NAME``'s).
    resample_hz : float, optional
        Interpolate every topic linearly onto an even clock at this rate. Needed when stamps
        are uneven.
    label : str, optional
        The terrain of the whole recording.
    run_id : str, optional
        Default: the file or folder name without its suffix.
    max_jitter : float
        Without ``resample_hz``: largest deviation of an interval from the median interval,
        as a fraction of it.
    labels_topic : str, optional
        A ``std_msgs/msg/String`` topic that labels the recording (see the module notes); it
        wins over ``label``.

    Returns
    -------
    Recording
        Samples ``(n_channels, n_samples)`` over the time all topics cover. Without
        ``resample_hz`` the rate is the first topic's (from its median interval) and the other
        topics are interpolated at its stamps. ``metadata``: ``format`` (``rosbag1`` or
        ``rosbag2``), ``topics``, ``t0_s`` (the first sample's stamp, s), ``resample_hz`` and
        ``stamps`` (per topic, as :meth:`TopicStamps.as_dict`); with remapping,
        ``remap`` (``{source: name}``); with ``labels_topic``, ``labels_topic``.

    Raises
    ------
    DataError
        The bag cannot be read, lacks a topic (the message lists the bag's topics), a topic
        has an unsupported type, fewer than 2 messages, a changing element count, stamps that
        do not increase, or (without ``resample_hz``) uneven stamps
        (:class:`UnevenStampsError`); the topics do not overlap in time; the labels topic is
        missing, of another type, empty, or labels nothing within the recording.
    """
    _check(topics, resample_hz, max_jitter)
    p = Path(path)
    if labels_topic is not None and (not isinstance(labels_topic, str) or not labels_topic):
        raise ParameterError(f"labels_topic must be a topic name, got {labels_topic!r}")
    streams, label_msgs = _read_streams(p, topics, labels_topic)
    stamps = {s.topic: _stamps(s, max_jitter) for s in streams}
    if resample_hz is None:
        for s in stamps.values():
            if not s.even:
                raise UnevenStampsError(
                    f"{p}: stamps of topic {s.topic} are uneven: median interval "
                    f"{s.interval_s * 1e3:.4g} ms, largest gap {s.largest_gap_s * 1e3:.4g} ms, "
                    f"jitter {s.jitter_s * 1e3:.3g} ms; resample onto an even clock with "
                    "resample_hz (--resample-hz)"
                )
    ref = min(int(s.t_ns[0]) for s in streams)
    times = [(s.t_ns - ref) * 1e-9 for s in streams]
    start, end = max(t[0] for t in times), min(t[-1] for t in times)
    if end <= start:
        raise DataError(f"{p}: topics {', '.join(stamps)} do not overlap in time")
    if resample_hz is not None:
        rate = float(resample_hz)
        clock = start + np.arange(int(np.floor((end - start) * rate + 1e-9)) + 1) / rate
    else:
        first = times[0]
        clock = first[(first >= start) & (first <= end)]
        rate = stamps[streams[0].topic].rate_hz
    if clock.shape[0] < 2:
        raise DataError(
            f"{p}: topics {', '.join(stamps)} overlap for {end - start:.3g} s, "
            f"less than two samples at {rate:g} Hz"
        )
    samples = np.vstack([np.vstack([np.interp(clock, t, row) for row in s.values])
                         for s, t in zip(streams, times, strict=True)])
    kw: dict[str, Any] = {"label": label} if label is not None else {}
    t0_ns = ref + clock[0] * 1e9
    if label_msgs is not None:
        kw = {"segments": segments_from_messages(
            (label_msgs[0] - t0_ns) * 1e-9, label_msgs[1], clock.shape[0] / rate,
            f"{p}, labels topic {labels_topic}")}
    remap = _parse_topics(topics) or {}
    extra: dict[str, Any] = {}
    if any(a != b for a, b in remap.items()):
        extra["remap"] = dict(remap)
    if labels_topic is not None:
        extra["labels_topic"] = labels_topic
    return Recording(
        samples,
        rate,
        channels=tuple(c for s in streams for c in s.channels),
        run_id=run_id or p.stem,
        source=str(p),
        metadata={
            "format": "rosbag1" if p.suffix.lower() == ".bag" else "rosbag2",
            "topics": list(stamps),
            "t0_s": t0_ns * 1e-9,
            "resample_hz": resample_hz,
            "stamps": {t: s.as_dict() for t, s in stamps.items()},
            **extra,
        },
        **kw,
    )
