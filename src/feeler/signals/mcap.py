"""Read the raw samples of an MCAP recording (``feeler live --record``) as a Recording.

:func:`feeler.signals.read_recording` (and so ``--data RUN.mcap`` and ``feeler dataset
info|convert``) reads ``.mcap`` files through :func:`read_mcap`.

The ``/samples`` topic holds blocks ``{"start_sample", "rate_hz", "channels", "samples"}``
(JSON). Blocks are put in place by ``start_sample``; a gap (samples the recorder lost) is
refused rather than silently closed up. An MCAP file of ROS messages (CDR) is a ROS 2 bag:
:func:`mcap_kind` tells them apart and :mod:`feeler.signals.rosbag` reads the ROS ones.

Integrity
---------
A file is read from start to end (the MCAP stream, not its summary), and every CRC it
carries is checked: each chunk's CRC of its uncompressed records and, when the writer kept
one, the data section's CRC (``feeler live --record`` keeps both). A file that ends before
its data section does (no ``DataEnd`` record), a record longer than the file, a chunk that
claims more than :data:`MAX_CHUNK_BYTES` uncompressed, or any record that cannot be parsed
is refused: every damaged file gives one :class:`~feeler.errors.DataError` naming the file
(and the topic, for a bad message), never samples that differ from those written. A file
whose writer kept no CRC at all (rosbags' MCAP writer writes every CRC field as 0) cannot be
checked that way; reading one logs a warning.
"""

from __future__ import annotations

import json
import logging
import os
import struct
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from feeler.errors import DataError, DataWarning
from feeler.signals.recording import Recording

__all__ = ["MAX_CHUNK_BYTES", "check_mcap", "iter_mcap", "mcap_kind", "read_mcap"]

logger = logging.getLogger(__name__)

#: The largest uncompressed chunk a reader accepts (a damaged size field cannot make it
#: allocate more).
MAX_CHUNK_BYTES = 1 << 30


def iter_mcap(path: str | os.PathLike, *, partial: bool = False,
              cut: list | None = None) -> Iterator[Any]:
    """The records of the MCAP file ``path`` in order, chunks opened, every CRC checked.

    Yields ``mcap.records`` records (``Header``, ``Schema``, ``Channel``, ``Message``,
    ``Metadata``, ... ``DataEnd``, the summary records, ``Footer``).

    With ``partial``, a file cut short (its writer was killed before closing it: the tail
    ends inside a record, or before ``DataEnd``) yields everything up to its last complete
    record, every chunk of it CRC-checked, instead of raising; a file with no complete chunk
    is still refused. What was cut is appended to ``cut`` (if given; the caller reports it),
    else logged as a warning: ``{"chunks": complete chunks read, "kept_bytes": where the last
    complete record ends, "lost_bytes": the bytes after it}``.

    Raises
    ------
    DataError
        The file cannot be opened, a CRC does not match, a record cannot be parsed or is
        longer than the file, a chunk claims more than :data:`MAX_CHUNK_BYTES`, or the file
        ends before its ``DataEnd`` record. The message names the file.
    """
    from mcap.exceptions import EndOfFile, RecordLengthLimitExceeded
    from mcap.records import Chunk, DataEnd
    from mcap.stream_reader import StreamReader, breakup_chunk

    p = Path(path)
    ended = False
    crcs = 0  # CRC fields that were not 0 (a writer may keep none)
    chunks = 0
    kept = 0  # where the last complete record ends
    size = 0
    try:
        size = p.stat().st_size
        with open(p, "rb") as fh:
            reader = StreamReader(fh, emit_chunks=True, validate_crcs=True,
                                  record_size_limit=size)
            for record in reader.records:
                if isinstance(record, Chunk):
                    if record.uncompressed_size > MAX_CHUNK_BYTES:
                        raise DataError(
                            f"{p}: a chunk claims {record.uncompressed_size} bytes "
                            f"uncompressed, more than {MAX_CHUNK_BYTES}; the file is damaged"
                        )
                    crcs += record.uncompressed_crc != 0
                    yield from breakup_chunk(record, validate_crc=True)
                    chunks += 1
                    kept = fh.tell()
                    continue
                if isinstance(record, DataEnd):
                    ended = True
                    crcs += record.data_section_crc != 0
                kept = fh.tell()
                yield record
    except DataError:
        raise
    except (EndOfFile, RecordLengthLimitExceeded, struct.error) as exc:
        if not (partial and chunks):
            raise DataError(f"{p}: not a readable MCAP file ({type(exc).__name__}: "
                            f"{exc})") from None
        ended = False  # cut short, if only in its summary: reported as such
    except Exception as exc:  # the reader boundary: a damaged file fails in many ways
        raise DataError(f"{p}: not a readable MCAP file ({type(exc).__name__}: {exc})") from None
    if not ended:
        if not (partial and chunks):
            raise DataError(f"{p}: the MCAP file ends before its data section does (truncated)")
        what = {"chunks": chunks, "kept_bytes": kept, "lost_bytes": size - kept}
        if cut is not None:
            cut.append(what)
        else:
            logger.warning("%s: cut short (its writer did not close it): read up to its last "
                           "complete chunk (%d); %d bytes after it and the summary are lost",
                           p, chunks, size - kept)
        return
    if not crcs:
        logger.warning("%s: the MCAP file carries no CRC (its writer kept none); damage to "
                       "its messages cannot be detected", p)


def check_mcap(path: str | os.PathLike) -> None:
    """Read the whole MCAP file ``path`` and check every CRC (:func:`iter_mcap`)."""
    for _ in iter_mcap(path):
        pass


def mcap_kind(path: str | os.PathLike) -> str | None:
    """What an MCAP file holds: ``"feeler"`` (JSON channels, as ``feeler live --record``
    writes), ``"ros"`` (CDR or ROS 1 messages, a ROS bag) or ``None`` (unreadable, or no
    channels).

    The file's summary is read when it has one; otherwise its first channel record decides.
    Nothing is validated here: the readers check the file when they read it.
    """
    from mcap.reader import make_reader
    from mcap.records import Channel
    from mcap.stream_reader import StreamReader

    try:
        size = os.path.getsize(path)
        with open(path, "rb") as fh:
            try:
                summary = make_reader(fh).get_summary()
            except Exception:  # no footer (a file cut short): its records decide
                summary = None
            if summary is not None:
                encodings = {c.message_encoding for c in summary.channels.values()}
            else:
                fh.seek(0)
                records = StreamReader(fh, record_size_limit=size).records
                first = next((r for r in records if isinstance(r, Channel)), None)
                encodings = {first.message_encoding} if first is not None else set()
    except Exception:  # any damage: not a kind feeler knows (the reader then says why)
        return None
    if "json" in encodings:
        return "feeler"
    if encodings & {"cdr", "ros1"}:
        return "ros"
    return None


def _block(p: Path, topic: str, data: bytes) -> tuple[int, float, tuple[str, ...], np.ndarray]:
    """``(start_sample, rate_hz, channels, samples)`` of one ``/samples`` message."""
    bad = f"{p}: topic {topic}: a message is not a samples block"
    try:
        d = json.loads(data)
    except (ValueError, RecursionError) as exc:
        raise DataError(f"{bad} (not JSON: {exc})") from None
    if not isinstance(d, dict) or not {"start_sample", "rate_hz", "channels",
                                       "samples"} <= set(d):
        raise DataError(f"{bad} ({{start_sample, rate_hz, channels, samples}})")
    start, rate, channels = d["start_sample"], d["rate_hz"], d["channels"]
    if not isinstance(start, int) or isinstance(start, bool) or start < 0:
        raise DataError(f"{bad}: start_sample must be an integer >= 0, got {start!r}")
    if not isinstance(rate, int | float) or isinstance(rate, bool) or not np.isfinite(rate) \
            or rate <= 0:
        raise DataError(f"{bad}: rate_hz must be a number > 0, got {rate!r}")
    if not isinstance(channels, list) or not channels or not all(
            isinstance(c, str) for c in channels):
        raise DataError(f"{bad}: channels must be a list of names, got {channels!r}")
    try:
        x = np.asarray(d["samples"], dtype=float)
    except (TypeError, ValueError):
        raise DataError(f"{bad}: samples must be rows of numbers") from None
    if x.ndim != 2 or x.shape[0] != len(channels) or x.shape[1] == 0:
        raise DataError(f"{bad}: samples must be {len(channels)} non-empty rows, one per "
                        f"channel, found shape {x.shape}")
    return start, float(rate), tuple(channels), x


def read_mcap(path: str | os.PathLike, *, topic: str = "/samples", label: str | None = None,
              run_id: str | None = None, partial: bool = False) -> Recording:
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
    partial : bool, default=False
        Read a recording whose writer was killed (the ``.<name>.*.part`` file
        :class:`~feeler.runtime.record.McapRecorder` leaves) up to its last complete chunk,
        with one :class:`~feeler.errors.DataWarning` saying what was lost (the bytes after
        that chunk: the messages of the chunk being written, at most the recorder's last
        ``flush_s`` — 1 s — of a live run; and the summary: the chunk index and statistics,
        which no sample depends on); ``metadata["truncated"]`` is then True and
        ``metadata["lost_bytes"]`` the bytes not read. Without it such a file is refused.

    Returns
    -------
    Recording
        Samples ``(n_channels, n_samples)`` from the first recorded sample on; ``metadata``
        holds ``format`` (``"mcap"``), ``first_sample`` (the ring index of the first sample)
        and the file's ``feeler`` metadata record (the command, the model), if any.

    Raises
    ------
    DataError
        Not an MCAP file, a damaged one (see the module notes), no samples, a message that
        is not a samples block, blocks that disagree on rate or channels, or a gap.
    """
    from mcap.records import Channel, Message, Metadata

    p = Path(path)
    blocks: list[tuple[int, np.ndarray]] = []
    rate = channels = None
    info: dict[str, str] = {}
    ids: set[int] = set()
    cut: list = []
    for record in iter_mcap(p, partial=partial, cut=cut):
        if isinstance(record, Channel) and record.topic == topic:
            if record.message_encoding != "json":
                raise DataError(f"{p}: topic {topic} is {record.message_encoding!r}, not the "
                                "JSON of a feeler recording")
            ids.add(record.id)
        elif isinstance(record, Message) and record.channel_id in ids:
            start, r, ch, x = _block(p, topic, record.data)
            if rate is None:
                rate, channels = r, ch
            elif r != rate or ch != channels:
                raise DataError(f"{p}: {topic} blocks disagree on rate or channels")
            blocks.append((start, x))
        elif isinstance(record, Metadata) and record.name == "feeler":
            info = dict(record.metadata)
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
    extra = {}
    if cut:
        extra = {"truncated": True, "lost_bytes": cut[0]["lost_bytes"]}
        warnings.warn(
            f"{p}: cut short (its writer did not finish it: killed, or out of disk space); "
            f"read {x.shape[1] / rate:.3f} s of {topic} ({x.shape[1]} samples) up to its last "
            f"complete chunk; lost: the {cut[0]['lost_bytes']} bytes after it (the messages "
            "of the chunk being written, at most the last second of a feeler live recording) "
            "and the summary (chunk index and statistics)", DataWarning, stacklevel=2)
    return Recording(x, rate, channels=channels, source=str(p), run_id=run_id or p.stem,
                     metadata={**info, "format": "mcap", "first_sample": blocks[0][0],
                               **extra}, **kw)
