"""Damaged MCAP files and ROS bags: one DataError naming the file, or exactly what was written.

The valid files are written by their libraries' own writers: a ``feeler live --record`` run
(feeler's recorder on the ``mcap`` writer, which keeps chunk and data-section CRCs), a ROS 2
bag in MCAP storage and a ROS 1 bag (rosbags' writers, which keep no CRC). A damaged live
recording must read back with exactly the samples written or be refused; a damaged bag must
be refused or read back sound (without CRCs a flipped bit in a value cannot be seen).
``benchmarks/mcap_fuzz.py`` runs the same on thousands of files.
"""

from __future__ import annotations

import logging

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from feeler.errors import DataError
from feeler.runtime.record import McapRecorder
from feeler.signals import read_recording, read_rosbag

FUZZ = settings(max_examples=150, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])
IMU = "sensor_msgs/msg/Imu"


@pytest.fixture(scope="module")
def files(tmp_path_factory, bag_writer):
    """Valid files as bytes, with the samples each holds."""
    root = tmp_path_factory.mktemp("mcap_bases")
    x = np.round(np.random.default_rng(5).normal(size=(2, 600)), 6)
    live = root / "live.mcap"
    rec = McapRecorder(live, metadata={"command": "test"})
    for k in range(6):
        rec.write("/samples", {"start_sample": 100 * k, "rate_hz": 1000.0,
                               "channels": ["wx", "wy"],
                               "samples": x[:, 100 * k: 100 * (k + 1)].tolist()}, k * 10**8)
        rec.write("/odometry", {"dx_m": 0.01, "dy_m": 0.0, "dtheta_rad": 0.0}, k * 10**8)
    rec.close()
    t = 1_700_000_000_000_000_000 + np.arange(120) * 5_000_000
    v = np.random.default_rng(6).normal(size=(120, 6))
    bag_writer(root / "ros2", {"/imu": (IMU, t, v)}, storage="mcap")
    (store,) = (root / "ros2").glob("*.mcap")
    bag_writer(root / "ros1.bag", {"/imu": (IMU, t, v)}, storage="ros1")
    out = {"live": (live.read_bytes(), x), "ros2_mcap": (store.read_bytes(), v.T),
           "ros1_bag": ((root / "ros1.bag").read_bytes(), v.T)}
    assert np.array_equal(read_recording(live).samples, x)
    assert np.array_equal(read_rosbag(store).samples, v.T)
    return out


def _damaged(tmp_path_factory, name, suffix, data, mutator, base):
    path = tmp_path_factory.getbasetemp() / f"damaged_{name}{suffix}"
    if data.draw(st.booleans()):  # half the cases: one bit flipped, as a bad sector does
        b = bytearray(base)
        b[data.draw(st.integers(0, len(b) - 1))] ^= 1 << data.draw(st.integers(0, 7))
        path.write_bytes(bytes(b))
    else:
        path.write_bytes(mutator(data).bytes(base))
    return path


@FUZZ
@given(data=st.data())
def test_a_damaged_live_recording_is_refused_or_read_as_written(
        tmp_path_factory, files, mutator, read_or_refuse, data):
    base, x = files["live"]
    path = _damaged(tmp_path_factory, "live", ".mcap", data, mutator, base)
    rec = read_or_refuse(lambda: read_recording(path), path.name)
    if rec is not None:
        assert rec.channels == ("wx", "wy") and rec.rate_hz == 1000.0
        np.testing.assert_array_equal(rec.samples, x)


@pytest.mark.parametrize("kind", ["ros2_mcap", "ros1_bag"])
@FUZZ
@given(data=st.data())
def test_a_damaged_bag_is_refused_or_read_sound(
        tmp_path_factory, files, mutator, read_or_refuse, kind, data, caplog):
    base, x = files[kind]
    path = _damaged(tmp_path_factory, kind, ".mcap" if kind == "ros2_mcap" else ".bag",
                    data, mutator, base)
    with caplog.at_level(logging.ERROR):  # rosbags' writer keeps no CRC: feeler warns
        rec = read_or_refuse(lambda: read_rosbag(path, topics=["/imu"]), path.name)
    if rec is not None:
        assert rec.channels[0] == "imu.angular_velocity.x" and rec.n_channels == 6
        assert np.isfinite(rec.samples).all() and rec.samples.shape[1] >= 2
        assert rec.samples.shape[1] <= x.shape[1]


@pytest.mark.parametrize("n", [0, 1, 3, 5, 8, 20])
def test_short_mcap_files_are_refused_naming_the_file(tmp_path, files, n):
    path = tmp_path / "short.mcap"
    path.write_bytes(files["live"][0][:n])
    with pytest.raises(DataError, match=r"short\.mcap: "):
        read_recording(path)


@pytest.mark.parametrize("where", [1 / 3, 1 / 2])
def test_a_flipped_bit_in_the_chunk_is_refused_by_its_crc(tmp_path, files, where):
    base = bytearray(files["live"][0])
    base[int(len(base) * where)] ^= 0x10  # inside the one chunk: compressed samples
    # refused by the chunk's CRC, or by zstd's own frame checks before it
    path = tmp_path / "flipped.mcap"
    path.write_bytes(bytes(base))
    with pytest.raises(DataError, match=r"flipped\.mcap: not a readable MCAP file "
                                        r"\((CRCValidationError: crc validation failed in Chunk|"
                                        r"ZstdError: .*corruption)"):
        read_recording(path)


def test_a_file_without_crcs_is_read_with_a_warning(tmp_path, files, caplog):
    path = tmp_path / "nocrc.mcap"
    path.write_bytes(files["ros2_mcap"][0])
    with caplog.at_level(logging.WARNING, logger="feeler.signals.mcap"):
        read_rosbag(path)
    assert "nocrc.mcap: the MCAP file carries no CRC" in caplog.text
