"""Label segments of a recording: sidecar files and label topics.

Sidecar files
-------------
A recording that crosses terrains has a sidecar ``<name>.labels.csv``: a CSV file whose
header names the clock of its times.

``start_s,end_s,label``
    Seconds from the recording's first sample (its start is 0 s, whatever clock the
    recording itself kept).
``start_stamp,end_stamp,label``
    Absolute stamps in seconds, on the recording's own clock: for a ROS bag, the clock of
    its message stamps (ROS time, seconds since the epoch, such as ``1700000000.25``); for
    a CSV file, its time column. A recording without a clock of its own (WAV, NPZ, a
    ``feeler live`` MCAP) refuses them.

Each segment must lie within the recording (to one sample period); one that starts before
it or ends after it is refused with the file's name, so labels on the wrong clock never
vanish silently.

Where sidecars are found (:func:`sidecar_candidates`): beside the recording
(``run.wav`` → ``run.labels.csv``, a ROS 2 bag folder ``drive/`` → ``drive.labels.csv``);
a ROS 2 storage file read on its own (``drive/drive_0.db3``) also finds the sidecar beside
its folder (``drive.labels.csv``); a bag folder also finds one beside its storage file
(``drive/drive_0.labels.csv``). The first that exists is used.

Label topics
------------
A robot's log can carry its labels itself: a ``std_msgs/msg/String`` topic on which the
operator publishes the terrain's name when it changes. :func:`segments_from_messages`
turns the messages into segments: each names the terrain from its stamp until the next
message (the last until the recording's end).
"""

from __future__ import annotations

import csv
import logging
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from feeler.errors import DataError
from feeler.signals.recording import LabelSegment, Recording

__all__ = [
    "ABSOLUTE_HEADER",
    "RELATIVE_HEADER",
    "attach_sidecar",
    "find_sidecar",
    "labels_path",
    "read_labels",
    "segments_from_messages",
    "sidecar_candidates",
    "write_labels",
]

logger = logging.getLogger(__name__)

RELATIVE_HEADER = ("start_s", "end_s", "label")
ABSOLUTE_HEADER = ("start_stamp", "end_stamp", "label")
_STORAGE = (".db3", ".mcap")


def labels_path(path: str | os.PathLike) -> Path:
    """The sidecar label file of a recording: ``run.wav`` → ``run.labels.csv``."""
    p = Path(path)
    return p.with_name(p.stem + ".labels.csv")


def sidecar_candidates(path: str | os.PathLike) -> list[Path]:
    """Where the sidecar of the recording ``path`` may be, in order of preference."""
    p = Path(path)
    out = [labels_path(p)]
    if p.is_dir():
        out += [labels_path(f) for f in sorted(p.iterdir()) if f.suffix.lower() in _STORAGE]
    elif p.suffix.lower() in _STORAGE and (p.parent / "metadata.yaml").is_file():
        out.append(labels_path(p.parent))
    return out


def find_sidecar(path: str | os.PathLike) -> Path | None:
    """The first existing sidecar of :func:`sidecar_candidates`, or None."""
    return next((c for c in sidecar_candidates(path) if c.is_file()), None)


def _rows(p: Path) -> list[list[str]]:
    try:
        with p.open(newline="", encoding="utf-8-sig") as fh:
            return list(csv.reader(fh))
    except OSError as exc:
        raise DataError(f"{p}: cannot read label file ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise DataError(f"{p}: label file is not UTF-8 text (byte {exc.start})") from None
    except csv.Error as exc:
        raise DataError(f"{p}: malformed label file ({exc})") from None


def read_labels(path: str | os.PathLike, *, t0_s: float | None = None
                ) -> tuple[LabelSegment, ...]:
    """Read label segments from a sidecar CSV file.

    Parameters
    ----------
    path : path
        A ``start_s,end_s,label`` file (seconds from the recording's start) or a
        ``start_stamp,end_stamp,label`` file (absolute stamps, s).
    t0_s : float, optional
        The stamp of the recording's first sample, s: absolute stamps become seconds from
        the start by subtracting it. Without it, a file of absolute stamps is refused.

    Returns
    -------
    tuple of LabelSegment
        Times in seconds from the recording's start.
    """
    p = Path(path)
    rows = _rows(p)
    header = tuple(c.strip() for c in rows[0]) if rows else ()
    if header not in (RELATIVE_HEADER, ABSOLUTE_HEADER):
        found = rows[0] if rows else "an empty file"
        raise DataError(f"{p}: expected the header start_s,end_s,label (seconds from the "
                        f"recording's start) or start_stamp,end_stamp,label (absolute "
                        f"stamps, s), found {found}")
    absolute = header == ABSOLUTE_HEADER
    if absolute and t0_s is None:
        raise DataError(f"{p}: absolute stamps (start_stamp,end_stamp) need a recording with a "
                        "clock of its own (a ROS bag, a CSV file with a time column); this "
                        "recording has none: give seconds from its start (start_s,end_s,label)")
    offset = float(t0_s) if absolute else 0.0
    segments = []
    for i, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != 3:
            raise DataError(f"{p}, line {i}: expected 3 fields, found {len(row)}")
        try:
            start, end = float(row[0]), float(row[1])
        except ValueError:
            raise DataError(
                f"{p}, line {i}: {header[0]} and {header[1]} must be numbers, found {row[:2]}"
            ) from None
        if not absolute and start < 0:
            raise DataError(f"{p}, line {i}: start_s must be >= 0, got {row[0]}")
        try:
            segments.append(LabelSegment(start - offset, end - offset, row[2].strip()))
        except DataError as exc:
            raise DataError(f"{p}, line {i}: {exc}") from None
    if not segments:
        raise DataError(f"{p}: label file has no segments")
    return tuple(segments)


def check_within(segments: Sequence[LabelSegment], rec: Recording, where: str) -> None:
    """Refuse a segment outside ``[0, rec.duration_s]`` (to one sample period)."""
    tol = 1.0 / rec.rate_hz + 1e-9 * rec.duration_s
    for s in segments:
        if s.start_s < -tol or s.end_s > rec.duration_s + tol:
            hint = ""
            if s.start_s > 1e8:
                hint = ("; these look like absolute stamps: head the file "
                        "start_stamp,end_stamp,label")
            raise DataError(
                f"{where}: segment {s.label!r} at {s.start_s:.6g}..{s.end_s:.6g} s lies outside "
                f"the recording {rec.source} (0..{rec.duration_s:.6g} s from its start){hint}"
            )


def attach_sidecar(rec: Recording, path: str | os.PathLike, label: str | None = None
                   ) -> Recording:
    """``rec`` labelled by its sidecar when one is found, else by ``label`` (if given)."""
    side = find_sidecar(path)
    if side is None:
        return rec if label is None else rec.replace(label=label, segments=())
    t0 = rec.metadata.get("t0_s")
    segments = read_labels(side, t0_s=None if t0 is None else float(t0))
    check_within(segments, rec, str(side))
    logger.info("%s: labelled by %s", rec.source, side)
    return rec.replace(segments=segments)


def segments_from_messages(t_s: np.ndarray, labels: Sequence[str], duration_s: float,
                           where: str) -> tuple[LabelSegment, ...]:
    """Label segments from label messages: each names the terrain from its time until the next.

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Message times, s from the recording's start (increasing; may start before it).
    labels : sequence of str
        The terrain each message names.
    duration_s : float
        The recording's length: the last message's terrain lasts until then; messages after
        it are ignored.
    where : str
        Names the file and topic in errors.

    Returns
    -------
    tuple of LabelSegment
        Consecutive messages naming the same terrain merge into one segment; the time before
        the first message is unlabelled.
    """
    t = np.asarray(t_s, dtype=float)
    if t.shape[0] == 0:
        raise DataError(f"{where}: no label messages")
    ends = np.append(t[1:], duration_s)
    segs: list[LabelSegment] = []
    for start, end, lab in zip(t, ends, labels, strict=True):
        name = str(lab).strip()
        if not name:
            raise DataError(f"{where}: a label message at {start:.6g} s names no terrain")
        a, b = max(float(start), 0.0), min(float(end), duration_s)
        if b <= a:
            continue
        if segs and segs[-1].label == name and abs(segs[-1].end_s - a) < 1e-9:
            segs[-1] = LabelSegment(segs[-1].start_s, b, name)
        else:
            segs.append(LabelSegment(a, b, name))
    if not segs:
        raise DataError(f"{where}: no label message falls within the recording "
                        f"(0..{duration_s:.6g} s from its start; messages at "
                        f"{t[0]:.6g}..{t[-1]:.6g} s)")
    return tuple(segs)


def write_labels(path: str | os.PathLike, segments: Sequence[LabelSegment]) -> Path:
    """Write label segments as a ``start_s,end_s,label`` CSV file."""
    p = Path(path)
    with p.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(RELATIVE_HEADER)
        for s in segments:
            w.writerow([repr(float(s.start_s)), repr(float(s.end_s)), s.label])
    return p
