"""Read the raw samples of an MCAP recording (``feeler live --record``) as a Recording.

:func:`feeler.signals.read_recording` (and so ``--data RUN.mcap`` and ``feeler dataset
info|convert``) reads ``.mcap`` files through :func:`read_mcap`.

The ``/samples`` topic holds blocks ``{"start_sample", "rate_hz", "channels", "samples"}``
(JSON). Blocks are put in place by ``start_sample``; a gap (samples the recorder lost) is
refused rather than silently closed up. A file whose writer died before closing it (no
summary, a cut-off last record) is read up to its last complete chunk, with a warning and
``metadata["truncated"]``. An MCAP file of ROS messages (CDR) is a ROS 2 bag:
:func:`mcap_kind` tells them apart and :mod:`feeler.signals.rosbag` reads the ROS ones.
"""

from __future__ import annotations

import json
import logging
import os
import struct
from pathlib import Path

import numpy as np

from feeler.errors import DataError
from feeler.signals.recording import Recording

__all__ = ["mcap_kind", "read_mcap"]

logger = logging.getLogger(__name__)


def mcap_kind(path: str | os.PathLike) -> str | None:
    """What an MCAP file holds: ``"feeler"`` (JSON channels, as ``feeler live --record``
    writes), ``"ros"`` (CDR or ROS 1 messages, a ROS bag) or ``None`` (unreadable, or no
    channels).

    The file's summary is read when it has one; otherwise its first channel record decides.
    """
    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from mcap.records import Channel
    from mcap.stream_reader import StreamReader

    try:
        with open(path, "rb") as fh:
            summary = make_reader(fh).get_summary()
            if summary is not None:
                encodings = {c.message_encoding for c in summary.channels.values()}
            else:
                fh.seek(0)
                first = next((r for r in StreamReader(fh).records if isinstance(r, Channel)), None)
                encodings = {first.message_encoding} if first is not None else set()
    except (McapError, OSError, ValueError, EOFError):
        return None
    if "json" in encodings:
        return "feeler"
    if encodings & {"cdr", "ros1"}:
        return "ros"
    return None


def read_mcap(path: str | os.PathLike, *, topic: str = "/samples", label: str | None = None,
              run_id: str | None = None) -> Recording:
    """The samples of ``topic`` in the MCAP file ``path`` as one Recording.

    Parameters
    ----------
    path : path
        An MCAP file written by ``feeler live --record``.
    topic : str, default="/samples"
    label : str, optional
        The terrain of the whole recording (a live run records none).
    run_id : str, optional
        Default: the file's stem.

    Returns
    -------
    Recording
        Samples ``(n_channels, n_samples)`` from the first recorded sample on; ``metadata``
        holds ``format`` (``"mcap"``), ``first_sample`` (the ring index of the first sample),
        the file's ``feeler`` metadata record (the command, the model), if any, and
        ``truncated`` (True) for a file without a summary.

    Raises
    ------
    DataError
        Not an MCAP file, no samples, blocks that disagree on rate or channels, or a gap.
    """
    from mcap.exceptions import McapError

    p = Path(path)
    blocks: list[tuple[int, np.ndarray]] = []
    rate = channels = None
    info: dict[str, str] = {}
    try:
        with open(p, "rb") as fh:
            for d_raw in _messages(fh, topic, info):
                d = json.loads(d_raw)
                if rate is None:
                    rate, channels = float(d["rate_hz"]), tuple(d["channels"])
                elif float(d["rate_hz"]) != rate or tuple(d["channels"]) != channels:
                    raise DataError(f"{p}: {topic} blocks disagree on rate or channels")
                blocks.append((int(d["start_sample"]), np.asarray(d["samples"], dtype=float)))
    except (McapError, OSError, ValueError, KeyError, struct.error) as exc:
        if isinstance(exc, DataError):
            raise
        raise DataError(f"{p}: not a readable feeler MCAP recording ({exc})") from None
    if not blocks:
        raise DataError(f"{p}: no messages on {topic}")
    blocks.sort(key=lambda b: b[0])
    pos = blocks[0][0]
    for start, x in blocks:
        if start != pos:
            raise DataError(f"{p}: samples {pos}..{start} are missing from {topic}")
        pos += x.shape[1]
    x = np.concatenate([b for _, b in blocks], axis=1)
    kw = {"label": label} if label is not None else {}
    truncated = info.pop("_truncated", None) is not None
    meta = {**info, "format": "mcap", "first_sample": blocks[0][0]}
    if truncated:
        meta["truncated"] = True
        logger.warning("%s: no summary (the recording was not closed): read up to its last "
                       "complete chunk", p)
    return Recording(x, rate, channels=channels, source=str(p), run_id=run_id or p.stem,
                     metadata=meta, **kw)


def _messages(fh, topic: str, info: dict[str, str]):
    """The data of every message on ``topic``, in file order; fills ``info`` with the
    ``feeler`` metadata record. A file without a summary (its writer died) is read record by
    record up to its last complete one, and ``info["_truncated"]`` is set."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from mcap.records import Channel, Message, Metadata
    from mcap.stream_reader import StreamReader

    try:
        reader = make_reader(fh)
        complete = reader.get_summary() is not None
    except (McapError, ValueError, EOFError, struct.error):
        complete = False
    if complete:
        for _, _, msg in reader.iter_messages(topics=[topic]):
            yield msg.data
        for record in reader.iter_metadata():
            if record.name == "feeler":
                info.update(record.metadata)
        return
    fh.seek(0)
    ids: set[int] = set()
    records = StreamReader(fh).records
    found = 0
    while True:
        try:
            record = next(records)
        except StopIteration:
            return
        except (McapError, ValueError, EOFError, struct.error):
            if not found:  # nothing readable before the damage: not a recording
                raise
            info["_truncated"] = "1"  # the cut-off tail
            return
        if isinstance(record, Channel) and record.topic == topic:
            ids.add(record.id)
        elif isinstance(record, Message) and record.channel_id in ids:
            found += 1
            yield record.data
        elif isinstance(record, Metadata) and record.name == "feeler":
            info.update(record.metadata)
