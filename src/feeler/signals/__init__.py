"""Recordings, file formats, datasets and windows — the first stage of the pipeline."""

from feeler.signals.dataset import (
    BOREALTC_IMU_CHANNELS,
    BOREALTC_PRO_CHANNELS,
    Dataset,
    load_borealtc,
    load_dataset,
    load_folder,
)
from feeler.signals.io import (
    labels_path,
    read_csv,
    read_labels,
    read_npz,
    read_recording,
    read_wav,
    write_labels,
    write_npz,
    write_wav,
)
from feeler.signals.mcap import read_mcap
from feeler.signals.recording import LabelSegment, Recording, check_compatible
from feeler.signals.rosbag import (
    TopicStamps,
    UnevenStampsError,
    inspect_rosbag,
    is_rosbag,
    read_rosbag,
)
from feeler.signals.windows import WindowSet, frame, make_windows, window_length

__all__ = [
    "BOREALTC_IMU_CHANNELS",
    "BOREALTC_PRO_CHANNELS",
    "Dataset",
    "LabelSegment",
    "Recording",
    "TopicStamps",
    "UnevenStampsError",
    "WindowSet",
    "check_compatible",
    "frame",
    "inspect_rosbag",
    "is_rosbag",
    "labels_path",
    "load_borealtc",
    "load_dataset",
    "load_folder",
    "make_windows",
    "read_csv",
    "read_labels",
    "read_mcap",
    "read_npz",
    "read_recording",
    "read_rosbag",
    "read_wav",
    "window_length",
    "write_labels",
    "write_npz",
    "write_wav",
]
