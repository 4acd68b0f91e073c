"""Datasets: many labelled recordings read from a folder.

Two layouts are understood:

``folder``
    ``<root>/<label>/<run>.<wav|csv|npz|mcap|bag|db3>`` — one sub-folder per terrain, one file
    (or ROS 2 bag folder ``<root>/<label>/<run>/metadata.yaml``) per run. A run with a
    ``<run>.labels.csv`` sidecar, or a ROS bag read with a labels topic, is labelled by its
    segments instead. ROS bags (ROS 2 bag folders, ``.bag``, ``.db3`` and ROS ``.mcap``
    files) may also sit in ``<root>`` itself, one drive each, when each carries its own
    labels (a labels topic or a sidecar): ``<root>/<run>/metadata.yaml``.
``borealtc``
    The BorealTC layout (LaRocque et al., IROS 2024): ``<root>/<LABEL>/imu_XX.csv`` (100 Hz,
    ``wx,wy,wz,ax,ay,az``) beside ``pro_XX.csv`` (about 6.5 Hz, ``curL,curR,velL,velR``). The
    slower wheel-service channels are linearly interpolated onto the IMU clock.
"""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from feeler.errors import DataError, ParameterError
from feeler.signals.io import SUFFIXES, read_csv, read_recording
from feeler.signals.recording import Recording, check_compatible
from feeler.signals.rosbag import is_rosbag, is_rosbag_folder

__all__ = [
    "BOREALTC_IMU_CHANNELS",
    "BOREALTC_PRO_CHANNELS",
    "Dataset",
    "load_borealtc",
    "load_dataset",
    "load_folder",
]

logger = logging.getLogger(__name__)

BOREALTC_IMU_CHANNELS = ("wx", "wy", "wz", "ax", "ay", "az")
BOREALTC_PRO_CHANNELS = ("curL", "curR", "velL", "velR")


@dataclass(frozen=True)
class Dataset:
    """A collection of recordings that share a rate and channels.

    Attributes
    ----------
    recordings : tuple of Recording
    root : str
        Where the dataset was read from.
    """

    recordings: tuple[Recording, ...]
    root: str = "<memory>"

    def __post_init__(self) -> None:
        recs = tuple(self.recordings)
        if not recs:
            raise DataError(f"{self.root}: dataset holds no recordings")
        check_compatible(recs)
        ids = [r.run_id for r in recs]
        if len(set(ids)) != len(ids):
            dup = sorted({i for i in ids if ids.count(i) > 1})
            raise DataError(f"{self.root}: run ids must be unique, repeated: {dup[:5]}")
        object.__setattr__(self, "recordings", recs)

    def __iter__(self) -> Iterator[Recording]:
        return iter(self.recordings)

    def __len__(self) -> int:
        return len(self.recordings)

    @property
    def rate_hz(self) -> float:
        return self.recordings[0].rate_hz

    @property
    def channels(self) -> tuple[str, ...]:
        return self.recordings[0].channels

    @property
    def classes(self) -> list[str]:
        """All labels, sorted."""
        return sorted({lab for r in self.recordings for lab in r.labels})

    def seconds_per_class(self) -> dict[str, float]:
        """Labelled seconds of each class."""
        out: dict[str, float] = {c: 0.0 for c in self.classes}
        for r in self.recordings:
            for s in r.segments:
                out[s.label] += max(0.0, min(s.end_s, r.duration_s) - s.start_s)
        return out

    def runs_per_class(self) -> dict[str, int]:
        """Number of runs that contain each class."""
        out: dict[str, int] = {c: 0 for c in self.classes}
        for r in self.recordings:
            for lab in r.labels:
                out[lab] += 1
        return out

    def select(self, channels: Sequence[str] | None) -> Dataset:
        """Keep only ``channels`` in every recording."""
        if channels is None:
            return self
        return Dataset(tuple(r.select(channels) for r in self.recordings), self.root)

    def summary(self) -> dict:
        """Classes, runs, seconds, rate and channels, as a JSON-ready dict."""
        secs = self.seconds_per_class()
        runs = self.runs_per_class()
        return {
            "root": self.root,
            "rate_hz": self.rate_hz,
            "channels": list(self.channels),
            "n_runs": len(self.recordings),
            "total_s": round(sum(r.duration_s for r in self.recordings), 3),
            "classes": {c: {"runs": runs[c], "seconds": round(secs[c], 3)} for c in self.classes},
        }


def _entries(folder: Path) -> list[Path]:
    """The entries of a dataset folder, or a DataError saying why it cannot be listed."""
    try:
        return list(folder.iterdir())
    except OSError as exc:
        raise DataError(f"{folder}: cannot list dataset folder ({exc.strerror or exc})") from None


def load_folder(
    root: str | os.PathLike,
    *,
    channels: Sequence[str] | None = None,
    rate_hz: float | None = None,
    topics: Sequence[str] | None = None,
    resample_hz: float | None = None,
    labels_topic: str | None = None,
) -> Dataset:
    """Read a ``<root>/<label>/<run>.<wav|csv|npz|mcap|bag|db3>`` dataset folder, or a folder
    of ROS bags that label themselves (``<root>/<run>/metadata.yaml``).

    Parameters
    ----------
    channels : sequence of str, optional
        Channels to keep.
    rate_hz : float, optional
        Rate of CSV files that have no time column.
    topics : sequence of str, optional
        Topics of ROS bags to read.
    resample_hz : float, optional
        Resample ROS bags onto an even clock at this rate.
    labels_topic : str, optional
        A ``std_msgs/msg/String`` topic that labels each ROS bag (it wins over the class
        folder's name and a sidecar).

    Raises
    ------
    DataError
        If the folder is missing, holds no recordings, a class folder is empty, or a ROS bag
        in ``root`` itself carries no labels (no labels topic, no sidecar).
    """
    base = Path(root)
    if not base.is_dir():
        raise DataError(f"{base}: no such dataset folder")
    opts = {"channels": channels, "rate_hz": rate_hz, "topics": topics,
            "resample_hz": resample_hz, "labels_topic": labels_topic}
    recs = [_own_labels_run(f, base, opts) for f in sorted(_entries(base)) if _is_bag_run(f)]
    for cls_dir in sorted(p for p in _entries(base) if p.is_dir() and not p.name.startswith(".")):
        if is_rosbag_folder(cls_dir):
            continue
        files = sorted(f for f in _entries(cls_dir) if _is_run(f))
        if not files:
            raise DataError(
                f"{cls_dir}: class folder '{cls_dir.name}' holds no recordings ({SUFFIXES})"
            )
        for f in files:
            rec = read_recording(
                f, label=cls_dir.name, run_id=f"{cls_dir.name}/{f.stem}", **opts
            )
            recs.append(rec)
    if not recs:
        raise DataError(f"{base}: expected class sub-folders <label>/<run>.wav|csv|npz, found none")
    return Dataset(tuple(recs), str(base))


def _is_bag_run(f: Path) -> bool:
    """A ROS bag in a dataset folder's top level (a drive that labels itself)."""
    if f.name.startswith("."):
        return False
    if f.is_dir():
        return is_rosbag_folder(f)
    return f.suffix.lower() in (".bag", ".db3", ".mcap") and is_rosbag(f)


def _own_labels_run(f: Path, base: Path, opts: dict) -> Recording:
    """A ROS bag of the top level, refused unless it carries its own labels."""
    rec = read_recording(f, run_id=f.stem, **opts)
    if not rec.segments:
        raise DataError(
            f"{f}: a ROS bag with no labels in the dataset folder {base}; label it with a "
            f"labels topic (--labels-topic TOPIC) or a sidecar {f.stem}.labels.csv, or put it "
            f"under {base}/<label>/"
        )
    return rec


def _is_run(f: Path) -> bool:
    """A recording file of a class folder, or a ROS 2 bag folder."""
    if f.name.startswith("."):
        return False
    if f.is_dir():
        return is_rosbag_folder(f)
    return f.suffix.lower() in SUFFIXES and not f.name.endswith(".labels.csv")


def _is_borealtc(root: Path) -> bool:
    return any(root.glob("*/imu_*.csv"))


def load_borealtc(root: str | os.PathLike, *, channels: Sequence[str] | None = None) -> Dataset:
    """Read a BorealTC dataset folder.

    Parameters
    ----------
    root : path
        The folder holding ``ASPHALT/``, ``FLOORING/``, ... .
    channels : sequence of str, optional
        Channels to keep, from the IMU (``wx, wy, wz, ax, ay, az``) and the wheel service
        (``curL, curR, velL, velR``). Default: the six IMU channels. Wheel-service channels are
        interpolated linearly onto the IMU clock.

    Notes
    -----
    Runs without an IMU file (such as BorealTC's MIXED folder) are skipped with a warning.
    """
    base = Path(root)
    if not base.is_dir():
        raise DataError(f"{base}: no such dataset folder")
    chans = list(channels) if channels is not None else list(BOREALTC_IMU_CHANNELS)
    valid = BOREALTC_IMU_CHANNELS + BOREALTC_PRO_CHANNELS
    unknown = [c for c in chans if c not in valid]
    if unknown:
        raise DataError(
            f"{base}: unknown BorealTC channel(s) {', '.join(unknown)}; available: {', '.join(valid)}"
        )
    imu_ch = [c for c in chans if c in BOREALTC_IMU_CHANNELS]
    pro_ch = [c for c in chans if c in BOREALTC_PRO_CHANNELS]
    recs = []
    for cls_dir in sorted(p for p in _entries(base) if p.is_dir()):
        imus = sorted(f for f in _entries(cls_dir) if f.name.startswith("imu_") and f.suffix == ".csv")
        if not imus:
            logger.warning("%s: no imu_*.csv files, skipped", cls_dir)
            continue
        for imu_path in imus:
            run = imu_path.name[len("imu_") : -len(".csv")]
            recs.append(_read_borealtc_run(imu_path, cls_dir.name, run, imu_ch, pro_ch))
    if not recs:
        raise DataError(f"{base}: no BorealTC runs (imu_XX.csv files) found")
    order = {c: i for i, c in enumerate(chans)}
    recs = [r.select(sorted(r.channels, key=order.__getitem__)) for r in recs]
    return Dataset(tuple(recs), str(base))


def _read_borealtc_run(
    imu_path: Path, label: str, run: str, imu_ch: list[str], pro_ch: list[str]
) -> Recording:
    imu = read_csv(imu_path, channels=imu_ch or ["az"], label=label, run_id=f"{label}/{run}")
    # the IMU clock, on which the wheel-service times are read (both files share one clock)
    t = imu.metadata.get("t0_s", 0.0) + np.arange(imu.n_samples) / imu.rate_hz
    parts = [imu.samples] if imu_ch else []
    names = list(imu_ch)
    if pro_ch:
        pro_path = imu_path.with_name(f"pro_{run}.csv")
        if not pro_path.exists():
            raise DataError(f"{pro_path}: wheel-service file missing for {imu_path.name}")
        tp, values = _read_wheel_service(pro_path, pro_ch)
        parts.append(np.vstack([np.interp(t, tp, row) for row in values]))
        names += pro_ch
    return imu.replace(
        samples=np.vstack(parts),
        channels=tuple(names),
        metadata={"format": "borealtc", "imu": str(imu_path)},
    )


def _read_wheel_service(path: Path, channels: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and values ``(n_channels, n)`` of a ``pro_XX.csv`` file.

    The wheel service is slow and slightly irregular, so its clock is only required to
    increase; it is resampled onto the IMU clock by the caller.
    """
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            header = [h.strip() for h in fh.readline().strip().split(",")]
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read CSV file ({exc})") from None
    missing = [c for c in ["time", *channels] if c not in header]
    if missing:
        raise DataError(f"{path}: missing column(s) {', '.join(missing)}; found {header}")
    cols = [header.index(c) for c in ["time", *channels]]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # numpy warns for a file of comment lines only
            data = np.loadtxt(
                path, delimiter=",", skiprows=1, usecols=cols, ndmin=2, encoding="utf-8"
            )
    except (ValueError, UserWarning) as exc:  # UnicodeDecodeError is a ValueError
        raise DataError(f"{path}: malformed CSV ({exc})") from None
    with np.errstate(over="ignore", invalid="ignore"):  # overflow shows as a non-finite step
        ok = data.shape[0] >= 2 and np.isfinite(data).all() and np.all(np.diff(data[:, 0]) > 0)
    if not ok:
        raise DataError(f"{path}: need >= 2 rows of finite values with an increasing time column")
    return data[:, 0], data[:, 1:].T


def load_dataset(
    path: str | os.PathLike,
    *,
    format: str = "auto",
    channels: Sequence[str] | None = None,
    rate_hz: float | None = None,
    topics: Sequence[str] | None = None,
    resample_hz: float | None = None,
    labels_topic: str | None = None,
) -> Dataset:
    """Read a dataset folder, or a single recording (a file or a ROS 2 bag folder) as a
    one-run dataset.

    A folder whose sub-folders hold no recordings but which holds exactly one dataset folder
    (``<path>/textures/<label>/<run>.npz``, as the synthetic CrunchBot data) reads that one.

    Parameters
    ----------
    format : {'auto', 'folder', 'borealtc'}
        ``auto`` recognises BorealTC by its ``imu_XX.csv`` files.
    channels : sequence of str, optional
        Channels to keep.
    rate_hz : float, optional
        Rate of CSV files without a time column.
    topics : sequence of str, optional
        Topics of ROS bags to read, each ``TOPIC`` or ``SOURCE:=NAME``
        (:func:`feeler.signals.rosbag.read_rosbag`).
    resample_hz : float, optional
        Resample ROS bags onto an even clock at this rate.
    labels_topic : str, optional
        A ``std_msgs/msg/String`` topic that labels each ROS bag.
    """
    if format not in ("auto", "folder", "borealtc"):
        raise ParameterError(f"format must be 'auto', 'folder' or 'borealtc', got {format!r}")
    p = Path(path)
    bags = {"topics": topics, "resample_hz": resample_hz, "labels_topic": labels_topic}
    if p.is_file() or is_rosbag_folder(p):
        return Dataset((read_recording(p, channels=channels, rate_hz=rate_hz, **bags),), str(p))
    if not p.exists():
        raise DataError(f"{p}: no such file or folder")
    if format == "borealtc" or (format == "auto" and _is_borealtc(p)):
        if topics is not None or resample_hz is not None or labels_topic is not None:
            raise DataError(
                f"{p}: topics, labels_topic and resample_hz apply to ROS bags, not to BorealTC"
            )
        return load_borealtc(p, channels=channels)
    return load_folder(_nested_dataset(p), channels=channels, rate_hz=rate_hz, **bags)


def _holds_recordings(folder: Path) -> bool:
    return not is_rosbag_folder(folder) and any(_is_run(f) for f in folder.iterdir())


def _nested_dataset(root: Path) -> Path:
    """``root``, or the one dataset folder inside it when none of its sub-folders holds
    recordings itself — as ``<out>/textures/<texture>/runNN.npz`` beside ``<out>/contacts.npz``
    (``feeler dataset synth --preset crunchbot2011``)."""
    subs = sorted(d for d in root.iterdir() if d.is_dir() and not d.name.startswith("."))
    if not subs or any(_holds_recordings(d) for d in subs):
        return root
    nested = [
        d for d in subs
        if any(_holds_recordings(c) for c in d.iterdir() if c.is_dir() and not c.name.startswith("."))
    ]
    if len(nested) > 1:
        raise DataError(
            f"{root}: holds no class folders but several dataset folders "
            f"({', '.join(d.name for d in nested)}); name one of them"
        )
    if nested:
        logger.info("%s: reading the dataset folder %s", root, nested[0])
        return nested[0]
    return root
