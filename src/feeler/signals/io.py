"""Reading and writing recordings: WAV, CSV, NPZ and label sidecar files.

Conventions
-----------
* Integer WAV samples are scaled to full-scale fractions in ``[-1, 1)``: unsigned 8-bit as
  ``(x - 128) / 128``, signed ``n``-bit as ``x / 2**(n - 1)``; float WAV is kept as is.
* A CSV file has a header row. Its time column (default ``time``, in seconds) gives the rate;
  without one, pass ``rate_hz``.
* A recording that crosses terrains has a sidecar ``<name>.labels.csv`` next to it with the
  columns ``start_s,end_s,label``.
"""

from __future__ import annotations

import csv
import json
import logging
import os
import struct
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.io import wavfile

from feeler.errors import DataError, ParameterError
from feeler.signals.recording import LabelSegment, Recording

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

SUFFIXES = (".wav", ".csv", ".npz")
_WAV_DTYPES = {"uint8": np.uint8, "int16": np.int16, "int32": np.int32, "float32": np.float32}


def labels_path(path: str | os.PathLike) -> Path:
    """The sidecar label file of a recording: ``run.wav`` → ``run.labels.csv``."""
    p = Path(path)
    return p.with_name(p.stem + ".labels.csv")


def read_labels(path: str | os.PathLike) -> tuple[LabelSegment, ...]:
    """Read label segments from a ``start_s,end_s,label`` CSV file."""
    p = Path(path)
    try:
        with p.open(newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise DataError(f"{p}: cannot read label file ({exc.strerror})") from None
    if not rows or [c.strip() for c in rows[0]] != ["start_s", "end_s", "label"]:
        found = rows[0] if rows else "an empty file"
        raise DataError(f"{p}: expected the header start_s,end_s,label, found {found}")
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
                f"{p}, line {i}: start_s and end_s must be numbers, found {row[:2]}"
            ) from None
        try:
            segments.append(LabelSegment(start, end, row[2].strip()))
        except DataError as exc:
            raise DataError(f"{p}, line {i}: {exc}") from None
    if not segments:
        raise DataError(f"{p}: label file has no segments")
    return tuple(segments)


def write_labels(path: str | os.PathLike, segments: Sequence[LabelSegment]) -> Path:
    """Write label segments as a ``start_s,end_s,label`` CSV file."""
    p = Path(path)
    with p.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["start_s", "end_s", "label"])
        for s in segments:
            w.writerow([repr(float(s.start_s)), repr(float(s.end_s)), s.label])
    return p


def _attach(rec_kwargs: dict[str, Any], path: Path, label: str | None) -> dict[str, Any]:
    side = labels_path(path)
    if side.exists():
        rec_kwargs["segments"] = read_labels(side)
    elif label is not None and "segments" not in rec_kwargs:
        rec_kwargs["label"] = label
    return rec_kwargs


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
    """
    p = Path(path)
    try:
        with warnings.catch_warnings():
            # scipy only warns when the file ends before its header says; that is a cut file
            warnings.filterwarnings("error", "Reached EOF prematurely", wavfile.WavFileWarning)
            rate, data = wavfile.read(p)
    except FileNotFoundError:
        raise DataError(f"{p}: no such file") from None
    except wavfile.WavFileWarning as exc:
        raise DataError(f"{p}: truncated WAV file ({exc})") from None
    except (ValueError, EOFError, OSError, struct.error) as exc:
        raise DataError(f"{p}: not a readable WAV file ({exc})") from None
    data = np.asarray(data)
    if data.size == 0:
        raise DataError(f"{p}: WAV file holds no samples")
    if data.dtype == np.uint8:
        x = (data.astype(float) - 128.0) / 128.0
    elif np.issubdtype(data.dtype, np.signedinteger):
        x = data.astype(float) / float(2 ** (8 * data.dtype.itemsize - 1))
    elif np.issubdtype(data.dtype, np.floating):
        x = data.astype(float)
    else:
        raise DataError(f"{p}: unsupported WAV sample type {data.dtype}")
    x = x.T if x.ndim == 2 else x[np.newaxis, :]
    if names is not None and len(names) != x.shape[0]:
        raise DataError(f"{p}: expected {len(names)} channel(s), found {x.shape[0]}")
    kw: dict[str, Any] = dict(
        samples=x,
        rate_hz=float(rate),
        channels=tuple(names or ()),
        run_id=run_id or p.stem,
        source=str(p),
        metadata={"format": "wav", "dtype": str(data.dtype)},
    )
    return Recording(**_attach(kw, p, label))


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
    """
    p = Path(path)
    try:
        with p.open(newline="") as fh:
            header = fh.readline()
    except FileNotFoundError:
        raise DataError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{p}: cannot read CSV file ({exc})") from None
    names = [h.strip() for h in header.strip().split(",")]
    if not header.strip() or not any(names):
        raise DataError(f"{p}: CSV file is empty; expected a header row")
    wanted = list(channels) if channels is not None else [n for n in names if n != time_column]
    missing = [c for c in wanted if c not in names]
    if missing:
        avail = ", ".join(n for n in names if n != time_column)
        raise DataError(f"{p}: unknown channel(s) {', '.join(missing)}; available: {avail}")
    cols = [names.index(c) for c in wanted]
    tcol = names.index(time_column) if time_column in names else None
    use = cols + ([tcol] if tcol is not None else [])
    with p.open() as fh:
        fh.readline()
        if not fh.readline().strip():
            raise DataError(f"{p}: CSV file has a header but no rows")
    try:
        data = np.loadtxt(p, delimiter=",", skiprows=1, usecols=use, ndmin=2)
    except ValueError as exc:
        raise DataError(f"{p}: malformed CSV ({exc})") from None
    if tcol is not None:
        t = data[:, -1]
        data = data[:, :-1]
        if data.shape[0] < 2:
            raise DataError(f"{p}: need at least 2 rows to infer the rate, found {data.shape[0]}")
        dt = np.diff(t)
        if not np.all(np.isfinite(t)) or np.any(dt <= 0):
            i = int(np.argmax(~np.isfinite(dt) | (dt <= 0))) + 2
            raise DataError(
                f"{p}: time column '{time_column}' must increase, it does not at row {i}"
            )
        step = float(np.median(dt))
        worst = int(np.argmax(np.abs(dt - step)))
        if abs(dt[worst] - step) > max_jitter * step:
            raise DataError(
                f"{p}: uneven sampling: step {dt[worst]:.6g} s at row {worst + 2}, "
                f"expected about {step:.6g} s (max_jitter={max_jitter})"
            )
        file_rate = 1.0 / step
        if rate_hz is not None and not np.isclose(file_rate, rate_hz, rtol=0.01):
            raise DataError(
                f"{p}: rate_hz={rate_hz} given but the time column says {file_rate:.6g} Hz"
            )
        rate = rate_hz if rate_hz is not None else round(file_rate, 6)
        meta: dict[str, Any] = {"format": "csv", "t0_s": float(t[0])}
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
    return Recording(**_attach(kw, p, label))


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


def read_npz(
    path: str | os.PathLike, *, label: str | None = None, run_id: str | None = None
) -> Recording:
    """Read a recording written by :func:`write_npz` (or any NPZ with ``samples`` and ``rate_hz``)."""
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            files = set(z.files)
            for key in ("samples", "rate_hz"):
                if key not in files:
                    raise DataError(f"{p}: NPZ file has no '{key}' array (found {sorted(files)})")
            kw: dict[str, Any] = dict(
                samples=z["samples"],
                rate_hz=float(z["rate_hz"]),
                source=str(p),
                run_id=run_id or (str(z["run_id"]) if "run_id" in files else p.stem),
            )
            if "channels" in files:
                kw["channels"] = tuple(str(c) for c in z["channels"])
            if "seg_label" in files and len(z["seg_label"]):
                kw["segments"] = tuple(
                    LabelSegment(float(a), float(b), str(c))
                    for a, b, c in zip(
                        z["seg_start_s"], z["seg_end_s"], z["seg_label"], strict=True
                    )
                )
            meta = json.loads(str(z["metadata"])) if "metadata" in files else {}
    except FileNotFoundError:
        raise DataError(f"{p}: no such file") from None
    except (OSError, ValueError, EOFError) as exc:
        if isinstance(exc, DataError):
            raise
        raise DataError(f"{p}: not a readable NPZ file ({exc})") from None
    kw["metadata"] = {**meta, "format": "npz"}
    if label is not None and "segments" not in kw:
        kw["label"] = label
    return Recording(**_attach(kw, p, None))


def read_recording(
    path: str | os.PathLike,
    *,
    channels: Sequence[str] | None = None,
    rate_hz: float | None = None,
    label: str | None = None,
    run_id: str | None = None,
) -> Recording:
    """Read one recording, choosing the reader by the file suffix (.wav, .csv, .npz).

    Parameters
    ----------
    channels : sequence of str, optional
        Channels to keep, in that order.
    rate_hz : float, optional
        Rate of a CSV file without a time column.
    label, run_id : str, optional
        As for the individual readers.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".csv":
        return read_csv(p, rate_hz=rate_hz, channels=channels, label=label, run_id=run_id)
    if suffix == ".wav":
        rec = read_wav(p, label=label, run_id=run_id)
    elif suffix == ".npz":
        rec = read_npz(p, label=label, run_id=run_id)
    else:
        raise DataError(f"{p}: unknown recording format {suffix!r}; expected one of {SUFFIXES}")
    return rec.select(channels)
