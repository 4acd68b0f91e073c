"""Reading and writing recordings: WAV, CSV, NPZ, MCAP and ROS bags (read only), label sidecars.

Conventions
-----------
* Integer WAV samples are scaled to full-scale fractions in ``[-1, 1)``: unsigned 8-bit as
  ``(x - 128) / 128``, signed ``n``-bit as ``x / 2**(n - 1)``; float WAV is kept as is.
* A CSV file has a header row. Its time column (default ``time``, in seconds) gives the rate;
  without one, pass ``rate_hz``.
* An MCAP file is a ``feeler live --record`` run: its ``/samples`` channel is the recording
  (:func:`feeler.signals.mcap.read_mcap`); an MCAP file of ROS 2 messages is a ROS bag.
* ROS 1 bags (``.bag``), ROS 2 bags (a folder with ``metadata.yaml``, or its ``.db3`` /
  ``.mcap`` storage file) are read by :func:`feeler.signals.rosbag.read_rosbag`.
* A recording that crosses terrains has a sidecar ``<name>.labels.csv`` next to it with the
  columns ``start_s,end_s,label`` (seconds from the recording's start) or
  ``start_stamp,end_stamp,label`` (absolute stamps on the recording's clock); see
  :mod:`feeler.signals.labels`. A ROS bag can carry its labels on a topic instead
  (``labels_topic``).
"""

from __future__ import annotations

import json
import logging
import os
import re
import stat
import warnings
import zipfile
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.io import wavfile

from feeler.errors import DataError, ParameterError
from feeler.signals._riff import WavLayout, wav_layout
from feeler.signals.labels import (
    attach_sidecar,
    find_sidecar,
    labels_path,
    read_labels,
    write_labels,
)
from feeler.signals.mcap import mcap_kind, read_mcap
from feeler.signals.recording import LabelSegment, Recording
from feeler.signals.rosbag import is_rosbag, read_rosbag

__all__ = [
    "SUFFIXES",
    "labels_path",
    "read_csv",
    "read_labels",
    "read_npz",
    "read_recording",
    "read_wav",
    "write_labels",
    "write_npz",
    "write_wav",
]

logger = logging.getLogger(__name__)

SUFFIXES = (".wav", ".csv", ".npz", ".mcap", ".bag", ".db3")
_WAV_DTYPES = {"uint8": np.uint8, "int16": np.int16, "int32": np.int32, "float32": np.float32}


def read_wav(
    path: str | os.PathLike,
    *,
    label: str | None = None,
    run_id: str | None = None,
    names: Sequence[str] | None = None,
) -> Recording:
    """Read a WAV file (any integer width or float, mono or multi-channel).

    Parameters
    ----------
    path : path
        The file.
    label : str, optional
        Terrain of the whole recording, unless a label sidecar exists.
    run_id : str, optional
        Defaults to the file stem.
    names : sequence of str, optional
        Names for the channels; default ``ch0, ch1, ...``.

    Raises
    ------
    DataError
        If the file is missing, truncated, not RIFF/RIFX/RF64 WAVE, or its header gives a
        format that cannot be decoded faithfully (0 channels, a block smaller than its
        samples, 33-byte floats, no data chunk within the RIFF size ...), or a sample is
        not finite. The header is checked by :func:`feeler.signals._riff.wav_layout` before
        :func:`scipy.io.wavfile.read` decodes the samples.
    """
    p = Path(path)
    layout = wav_layout(p, _file_size(p, "WAV"))
    data = _decode_wav(p, layout)
    if data.dtype == np.uint8:
        x = (data.astype(float) - 128.0) / 128.0
    elif np.issubdtype(data.dtype, np.signedinteger):
        x = data.astype(float) / float(2 ** (8 * data.dtype.itemsize - 1))
    else:
        with np.errstate(invalid="ignore"):  # a signalling NaN; Recording names what is not finite
            x = data.astype(float)
    x = x.T if x.ndim == 2 else x[np.newaxis, :]
    if names is not None and len(names) != x.shape[0]:
        raise DataError(f"{p}: expected {len(names)} channel(s), found {x.shape[0]}")
    kw: dict[str, Any] = dict(
        samples=x,
        rate_hz=float(layout.rate_hz),
        channels=tuple(names or ()),
        run_id=run_id or p.stem,
        source=str(p),
        metadata={"format": "wav", "dtype": str(data.dtype)},
    )
    return attach_sidecar(Recording(**kw), p, label)


def _file_size(p: Path, what: str) -> int:
    """Size of an existing regular file, or a DataError saying why it cannot be read."""
    try:
        st = p.stat()
    except FileNotFoundError:
        raise DataError(f"{p}: no such file") from None
    except OSError as exc:
        raise DataError(f"{p}: cannot read {what} file ({exc.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        raise DataError(f"{p}: not a {what} file (a directory or a special file)")
    return st.st_size


def _decode_wav(p: Path, layout: WavLayout) -> np.ndarray:
    """Samples of a WAV file whose header :func:`wav_layout` accepted, ``(n_frames[, n_ch])``."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            # scipy warns when the file ends before its RIFF header says: a cut file
            warnings.filterwarnings("error", "Reached EOF prematurely", wavfile.WavFileWarning)
            _, data = wavfile.read(p)
    except wavfile.WavFileWarning as exc:
        raise DataError(f"{p}: truncated WAV file ({exc})") from None
    except OSError as exc:
        raise DataError(f"{p}: cannot read WAV file ({exc.strerror or exc})") from None
    except Exception as exc:  # the reader boundary: scipy met something the header check let by
        raise DataError(f"{p}: cannot read WAV file ({type(exc).__name__}: {exc})") from exc
    for w in caught:  # unknown chunks and stray end bytes, which the header check has judged
        logger.debug("%s: %s", p, w.message)
    data = np.asarray(data)
    shape = (layout.n_frames, layout.n_channels) if layout.n_channels > 1 else (layout.n_frames,)
    if data.shape != shape:
        raise DataError(
            f"{p}: WAV header says {layout.n_frames} frames of {layout.n_channels} channel(s), "
            f"the decoder found samples of shape {data.shape}"
        )
    return data


def write_wav(
    path: str | os.PathLike, recording: Recording, *, dtype: str = "int16", full_scale: float = 1.0
) -> Path:
    """Write a recording as WAV, writing its label sidecar if it has several segments.

    Parameters
    ----------
    dtype : {'uint8', 'int16', 'int32', 'float32'}
        Sample type in the file. Integer types map ``[-full_scale, full_scale)`` onto their range;
        values outside are clipped.
    full_scale : float
        The value that maps to the integer full scale.
    """
    if dtype not in _WAV_DTYPES:
        raise ParameterError(f"dtype must be one of {sorted(_WAV_DTYPES)}, got {dtype!r}")
    if full_scale <= 0:
        raise ParameterError(f"full_scale must be > 0, got {full_scale}")
    if not float(recording.rate_hz).is_integer():
        raise DataError(f"WAV needs an integer rate, got {recording.rate_hz} Hz; use NPZ instead")
    x = recording.samples / full_scale
    if dtype == "float32":
        data = x.astype(np.float32)
    elif dtype == "uint8":
        data = np.clip(np.round(x * 128.0 + 128.0), 0, 255).astype(np.uint8)
    else:
        info = np.iinfo(_WAV_DTYPES[dtype])
        data = np.clip(np.round(x * -float(info.min)), info.min, info.max).astype(info.dtype)
    p = Path(path)
    wavfile.write(p, int(recording.rate_hz), data.T if data.shape[0] > 1 else data[0])
    _write_sidecar(p, recording)
    return p


def _write_sidecar(p: Path, recording: Recording) -> None:
    if len(recording.labels) > 1 or (recording.segments and recording.segments[0].start_s > 0):
        write_labels(labels_path(p), recording.segments)


def read_csv(
    path: str | os.PathLike,
    *,
    rate_hz: float | None = None,
    time_column: str = "time",
    channels: Sequence[str] | None = None,
    label: str | None = None,
    run_id: str | None = None,
    max_jitter: float = 0.5,
) -> Recording:
    """Read a CSV file with a header row, one column per channel.

    Parameters
    ----------
    rate_hz : float, optional
        Sampling rate, needed when the file has no ``time_column``; when both are present
        they must agree within 1 %.
    time_column : str
        Name of the time column in seconds.
    channels : sequence of str, optional
        Columns to keep, in that order; default all but the time column.
    max_jitter : float
        Largest tolerated deviation of a time step from the median step, as a fraction of it.

    Raises
    ------
    DataError
        If the file is not UTF-8 text, its header has an empty or repeated name, a cell is
        not a number, a sample is not finite, or the time column does not increase evenly.
    """
    p = Path(path)
    _file_size(p, "CSV")
    try:
        with p.open(newline="", encoding="utf-8-sig") as fh:
            header, first_row = fh.readline(), fh.readline()
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{p}: cannot read CSV file ({exc})") from None
    names = [h.strip() for h in header.strip().split(",")]
    if not header.strip() or not any(names):
        raise DataError(f"{p}: CSV file is empty; expected a header row")
    if "" in names:
        raise DataError(f"{p}: column {names.index('') + 1} of the CSV header has no name")
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise DataError(f"{p}: CSV header names column(s) {', '.join(twice)} more than once")
    wanted = list(channels) if channels is not None else [n for n in names if n != time_column]
    missing = [c for c in wanted if c not in names]
    if missing:
        avail = ", ".join(n for n in names if n != time_column)
        raise DataError(f"{p}: unknown channel(s) {', '.join(missing)}; available: {avail}")
    cols = [names.index(c) for c in wanted]
    tcol = names.index(time_column) if time_column in names else None
    use = cols + ([tcol] if tcol is not None else [])
    if not first_row.strip():
        raise DataError(f"{p}: CSV file has a header but no rows")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # numpy warns for a file of comment lines only
            data = np.loadtxt(
                p, delimiter=",", skiprows=1, usecols=use, ndmin=2, encoding="utf-8"
            )
    except (ValueError, UserWarning) as exc:  # UnicodeDecodeError is a ValueError
        raise DataError(f"{p}: malformed CSV ({exc})") from None
    if tcol is not None:
        rate, meta = _csv_rate(p, data[:, -1], time_column, rate_hz, max_jitter)
        data = data[:, :-1]
    elif rate_hz is None:
        raise DataError(f"{p}: no '{time_column}' column; pass rate_hz (found columns {names})")
    else:
        rate = rate_hz
        meta = {"format": "csv"}
    kw: dict[str, Any] = dict(
        samples=data.T,
        rate_hz=float(rate),
        channels=tuple(wanted),
        run_id=run_id or p.stem,
        source=str(p),
        metadata=meta,
    )
    return attach_sidecar(Recording(**kw), p, label)


def _csv_rate(
    p: Path, t: np.ndarray, time_column: str, rate_hz: float | None, max_jitter: float
) -> tuple[float, dict[str, Any]]:
    """Rate (Hz) and metadata from a CSV time column ``t`` (s); refuse uneven or bad clocks."""
    if t.shape[0] < 2:
        raise DataError(f"{p}: need at least 2 rows to infer the rate, found {t.shape[0]}")
    with np.errstate(over="ignore", invalid="ignore"):  # huge times: overflow is checked below
        dt = np.diff(t)
        bad = ~np.isfinite(dt) | (dt <= 0)
        if not np.all(np.isfinite(t)) or bad.any():
            i = int(np.argmax(bad | ~np.isfinite(t[1:]))) + 2
            raise DataError(
                f"{p}: time column '{time_column}' must increase, it does not at row {i}"
            )
        step = float(np.median(dt))
        dev = np.abs(dt - step)
        worst = int(np.argmax(dev))
        if not dev[worst] <= max_jitter * step:
            raise DataError(
                f"{p}: uneven sampling: step {dt[worst]:.6g} s at row {worst + 2}, "
                f"expected about {step:.6g} s (max_jitter={max_jitter})"
            )
        file_rate = 1.0 / step
    if not np.isfinite(file_rate):
        raise DataError(f"{p}: time step of {step:.6g} s in '{time_column}' gives no usable rate")
    if rate_hz is not None and not np.isclose(file_rate, rate_hz, rtol=0.01):
        raise DataError(
            f"{p}: rate_hz={rate_hz} given but the time column says {file_rate:.6g} Hz"
        )
    rate = rate_hz if rate_hz is not None else round(file_rate, 6)
    return float(rate), {"format": "csv", "t0_s": float(t[0])}


def write_npz(path: str | os.PathLike, recording: Recording) -> Path:
    """Write a recording with all its fields to a compressed NPZ file (no pickle)."""
    p = Path(path)
    segs = recording.segments
    np.savez_compressed(
        p,
        samples=recording.samples,
        rate_hz=np.float64(recording.rate_hz),
        channels=np.array(recording.channels, dtype=str),
        run_id=np.array(recording.run_id),
        seg_start_s=np.array([s.start_s for s in segs], dtype=float),
        seg_end_s=np.array([s.end_s for s in segs], dtype=float),
        seg_label=np.array([s.label for s in segs], dtype=str),
        metadata=np.array(json.dumps(dict(recording.metadata), default=str)),
    )
    return p


# What zipfile, zlib and numpy raise for a damaged archive (CRC, compression method,
# encryption, a .npy header that lies about its shape or holds objects).
_NPZ_ERRORS = (
    zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, NotImplementedError,
    RuntimeError,
)


def _npz_member(z: Any, key: str, p: Path) -> np.ndarray:
    try:
        return np.asarray(z[key])
    except MemoryError:
        raise DataError(f"{p}: NPZ member '{key}' claims more data than fits in memory") from None
    except _NPZ_ERRORS as exc:
        raise DataError(
            f"{p}: NPZ member '{key}' is damaged ({type(exc).__name__}: {exc})"
        ) from None
    except Exception as exc:  # the reader boundary: numpy's header parser can raise TokenError
        raise DataError(
            f"{p}: NPZ member '{key}' is damaged ({type(exc).__name__}: {exc})"
        ) from exc


def _npz_text(a: np.ndarray, key: str, p: Path) -> list[str]:
    """The strings of a 0-d or 1-d text member (``str`` or UTF-8 ``bytes``)."""
    if a.dtype.kind not in "US" or a.ndim > 1:
        raise DataError(
            f"{p}: NPZ member '{key}' must hold text, found {a.dtype} of shape {a.shape}"
        )
    if a.dtype.kind == "U":
        return [str(v) for v in a.ravel()]
    try:
        return [bytes(v).decode("utf-8") for v in a.ravel()]
    except UnicodeDecodeError:
        raise DataError(f"{p}: NPZ member '{key}' is not UTF-8 text") from None


def _npz_numbers(a: np.ndarray, key: str, p: Path, ndim: int) -> np.ndarray:
    if a.dtype.kind not in "biuf" or a.ndim != ndim:
        what = "one number" if ndim == 0 else f"a {ndim}-d array of real numbers"
        raise DataError(f"{p}: NPZ member '{key}' must be {what}, found {a.dtype} of shape {a.shape}")
    return a.astype(float)


def _npz_samples(a: np.ndarray, channels: list[str] | None, p: Path) -> np.ndarray:
    """Check the samples member against the channel names; name the shapes when they clash."""
    if a.dtype.kind not in "biuf" or a.ndim not in (1, 2):
        raise DataError(
            f"{p}: NPZ member 'samples' must be real numbers of shape (n_channels, n_samples), "
            f"found {a.dtype} of shape {a.shape}"
        )
    x = a.reshape(1, -1) if a.ndim == 1 else a
    n_ch, n = x.shape
    hint = f"; its transpose {(n, n_ch)} would fit (time goes on the last axis)"
    if channels is not None and len(channels) != n_ch:
        raise DataError(
            f"{p}: samples of shape {tuple(a.shape)} for {len(channels)} channel name(s); expected "
            f"({len(channels)}, n_samples){hint if len(channels) == n else ''}"
        )
    if channels is None and n_ch > n:
        raise DataError(
            f"{p}: samples of shape {tuple(a.shape)} have more channels ({n_ch}) than samples "
            f"({n}); expected (n_channels, n_samples){hint}"
        )
    return x


def _npz_segments(z: Any, files: set[str], p: Path) -> tuple[LabelSegment, ...]:
    keys = ("seg_start_s", "seg_end_s", "seg_label")
    present = [k for k in keys if k in files]
    if not present:
        return ()
    if len(present) < 3:
        missing = [k for k in keys if k not in files]
        raise DataError(f"{p}: NPZ file has {', '.join(present)} but no {', '.join(missing)}")
    starts = _npz_numbers(_npz_member(z, "seg_start_s", p), "seg_start_s", p, 1)
    ends = _npz_numbers(_npz_member(z, "seg_end_s", p), "seg_end_s", p, 1)
    labels = _npz_text(_npz_member(z, "seg_label", p), "seg_label", p)
    if not len(starts) == len(ends) == len(labels):
        raise DataError(
            f"{p}: NPZ label segments disagree in length: {len(starts)} starts, {len(ends)} ends, "
            f"{len(labels)} labels"
        )
    try:
        return tuple(
            LabelSegment(float(a), float(b), c) for a, b, c in zip(starts, ends, labels, strict=True)
        )
    except DataError as exc:
        raise DataError(f"{p}: {exc}") from None


def _npz_metadata(z: Any, files: set[str], p: Path) -> dict[str, Any]:
    if "metadata" not in files:
        return {}
    text = _npz_text(_npz_member(z, "metadata", p), "metadata", p)
    try:
        meta = json.loads(text[0]) if len(text) == 1 else None
    except (ValueError, RecursionError) as exc:
        raise DataError(f"{p}: NPZ member 'metadata' is not JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise DataError(f"{p}: NPZ member 'metadata' must be one JSON object")
    return meta


def read_npz(
    path: str | os.PathLike, *, label: str | None = None, run_id: str | None = None
) -> Recording:
    """Read a recording written by :func:`write_npz` (or any NPZ with ``samples`` and ``rate_hz``).

    ``samples`` must be real numbers of shape ``(n_channels, n_samples)`` (or 1-D for one
    channel); ``rate_hz`` one number; ``channels``, ``run_id``, ``seg_*`` and ``metadata``
    are optional. Arrays of Python objects are refused (no pickle is ever loaded).

    Raises
    ------
    DataError
        If the file is not a zip archive of ``.npy`` arrays, a member is damaged or has the
        wrong type or shape (a transposed ``samples`` array is named as such).
    """
    p = Path(path)
    _file_size(p, "NPZ")
    try:
        fh = p.open("rb")
    except OSError as exc:
        raise DataError(f"{p}: cannot read NPZ file ({exc.strerror or exc})") from None
    with fh:
        if not zipfile.is_zipfile(fh):
            raise DataError(f"{p}: not a readable NPZ file (not a zip archive)")
        fh.seek(0)
        try:
            z = np.load(fh, allow_pickle=False)
        except _NPZ_ERRORS as exc:
            raise DataError(
                f"{p}: not a readable NPZ file ({type(exc).__name__}: {exc})"
            ) from None
        return _npz_recording(z, p, label, run_id)


def _npz_recording(z: Any, p: Path, label: str | None, run_id: str | None) -> Recording:
    if not isinstance(z, np.lib.npyio.NpzFile):
        raise DataError(f"{p}: not a readable NPZ file (a single .npy array, not an archive)")
    with z:
        files = set(z.files)
        for key in ("samples", "rate_hz"):
            if key not in files:
                raise DataError(f"{p}: NPZ file has no '{key}' array (found {sorted(files)})")
        channels = None
        if "channels" in files:
            ch = _npz_member(z, "channels", p)
            if ch.ndim != 1:
                raise DataError(f"{p}: NPZ member 'channels' must be 1-d, found shape {ch.shape}")
            channels = _npz_text(ch, "channels", p)
        kw: dict[str, Any] = dict(
            samples=_npz_samples(_npz_member(z, "samples", p), channels, p),
            rate_hz=float(_npz_numbers(_npz_member(z, "rate_hz", p), "rate_hz", p, 0)),
            source=str(p),
            channels=tuple(channels or ()),
        )
        if run_id is None and "run_id" in files:
            ids = _npz_text(_npz_member(z, "run_id", p), "run_id", p)
            if len(ids) != 1:
                raise DataError(f"{p}: NPZ member 'run_id' must be one string, found {len(ids)}")
            run_id = ids[0]
        kw["run_id"] = run_id or p.stem
        segments = _npz_segments(z, files, p)
        kw["metadata"] = {**_npz_metadata(z, files, p), "format": "npz"}
    if segments:
        kw["segments"] = segments
    elif label is not None:
        kw["label"] = label
    return attach_sidecar(Recording(**kw), p)


def read_recording(
    path: str | os.PathLike,
    *,
    channels: Sequence[str] | None = None,
    rate_hz: float | None = None,
    label: str | None = None,
    run_id: str | None = None,
    topics: Sequence[str] | None = None,
    resample_hz: float | None = None,
    labels_topic: str | None = None,
) -> Recording:
    """Read one recording, choosing the reader by the file suffix (.wav, .csv, .npz, .mcap,
    .bag, .db3) or, for a folder, by its ``metadata.yaml`` (a ROS 2 bag).

    A feeler MCAP recording cut short (its writer was killed: no summary or footer; the
    ``.<name>.mcap.*.part`` file ``feeler live --record`` leaves, or a ``.mcap``) is read up
    to its last complete chunk with one :class:`~feeler.errors.DataWarning` saying what was
    lost (:func:`feeler.signals.mcap.read_mcap` with ``partial=True``).

    Parameters
    ----------
    channels : sequence of str, optional
        Channels to keep, in that order.
    rate_hz : float, optional
        Rate of a CSV file without a time column.
    label, run_id : str, optional
        As for the individual readers.
    topics : sequence of str, optional
        Topics of a ROS bag to read, each ``TOPIC`` or ``TOPIC:=NAME`` (read ``TOPIC`` under
        the name ``NAME``; :func:`feeler.signals.rosbag.read_rosbag`).
    resample_hz : float, optional
        Resample a ROS bag's topics onto an even clock at this rate.
    labels_topic : str, optional
        A ``std_msgs/msg/String`` topic of a ROS bag that labels it (each message names the
        terrain from its stamp until the next); it wins over a sidecar and ``label``.

    Raises
    ------
    DataError
        An unknown format, a file the reader refuses, ``topics`` / ``resample_hz`` /
        ``labels_topic`` given for a file that is no ROS bag, or a sidecar whose times lie
        outside the recording.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    part = _RECORDER_PART.match(p.name)
    if part is not None:  # a live recording whose writer was killed
        suffix, run_id = ".mcap", run_id or Path(part["name"]).stem
    bag = _is_bag(p, suffix, topics, resample_hz, labels_topic)
    if not bag and labels_topic is not None:
        raise DataError(f"{p}: a labels topic (--labels-topic) applies to ROS bags; this is "
                        f"a {suffix or 'folder'} recording")
    if not bag and (topics is not None or resample_hz is not None):
        what = (
            "a feeler live recording, whose samples are on /samples"
            if suffix == ".mcap" else f"a {suffix or 'folder'} recording"
        )
        if not (suffix == ".mcap" and resample_hz is None and list(topics or ()) == ["/samples"]):
            raise DataError(
                f"{p}: topics and resample_hz (--topic, --resample-hz) apply to ROS bags; "
                f"this is {what}"
            )
    if bag:
        rec = read_rosbag(p, topics=topics, resample_hz=resample_hz, run_id=run_id,
                          labels_topic=labels_topic)
        if labels_topic is None:
            rec = attach_sidecar(rec, p, label)
        elif find_sidecar(p) is not None:
            logger.warning("%s: labelled by its topic %s; the sidecar %s is not read", p,
                           labels_topic, find_sidecar(p))
    elif suffix == ".csv":
        return read_csv(p, rate_hz=rate_hz, channels=channels, label=label, run_id=run_id)
    elif suffix == ".wav":
        rec = read_wav(p, label=label, run_id=run_id)
    elif suffix == ".npz":
        rec = read_npz(p, label=label, run_id=run_id)
    elif suffix == ".mcap":
        rec = attach_sidecar(read_mcap(p, run_id=run_id, partial=True), p, label)
    else:
        kinds = (*SUFFIXES, "a ROS 2 bag folder")
        raise DataError(f"{p}: unknown recording format {suffix!r}; expected one of {kinds}")
    return rec.select(channels)


#: The temporary file of :class:`feeler.runtime.record.McapRecorder`, ``.<name>.mcap.*.part``.
_RECORDER_PART = re.compile(r"^\.(?P<name>.+\.mcap)\.[^.]+\.part$", re.IGNORECASE)


def _is_bag(p: Path, suffix: str, topics: Sequence[str] | None, resample_hz: float | None,
            labels_topic: str | None = None) -> bool:
    """Whether ``p`` is read as a ROS bag. An MCAP file that is neither feeler's nor plainly
    ROS (unreadable) goes to the ROS reader when topics, a labels topic or a resample rate
    are asked for."""
    if suffix == ".mcap":
        kind = mcap_kind(p)
        asked = topics is not None or resample_hz is not None or labels_topic is not None
        return kind == "ros" or (kind is None and asked)
    return is_rosbag(p)
