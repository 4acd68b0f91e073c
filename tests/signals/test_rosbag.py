"""ROS 1 bags, ROS 2 bags (SQLite and MCAP storage) and MCAP files, written by rosbags' own
writers and read back as recordings."""

from __future__ import annotations

import numpy as np
import pytest

from feeler.errors import DataError, ParameterError
from feeler.signals import (
    UnevenStampsError,
    inspect_rosbag,
    is_rosbag,
    load_dataset,
    read_recording,
    read_rosbag,
    write_wav,
)
from feeler.signals.mcap import mcap_kind

IMU = "sensor_msgs/msg/Imu"
VEC = "geometry_msgs/msg/Vector3Stamped"
ARR = "std_msgs/msg/Float32MultiArray"
T0_NS = 1_700_000_000_123_456_789  # a 2023 epoch stamp: precision must survive it
IMU_CHANNELS = tuple(f"imu/data.{f}.{c}" for f in ("angular_velocity", "linear_acceleration")
                     for c in "xyz")
STORAGES = ["ros1", "sqlite3", "mcap"]


def _clock(n, rate_hz, t0=T0_NS):
    return t0 + np.round(np.arange(n) * 1e9 / rate_hz).astype(np.int64)


def _imu_bag(bag_writer, path, storage, n=400, rate_hz=200.0, seed=3):
    values = np.random.default_rng(seed).normal(size=(n, 6))
    bag_writer(path, {"/imu/data": (IMU, _clock(n, rate_hz), values)}, storage=storage)
    return values


def _bag_path(tmp_path, storage, name="drive"):
    return tmp_path / (f"{name}.bag" if storage == "ros1" else name)


@pytest.mark.parametrize("storage", STORAGES)
def test_imu_values_and_header_stamps_read_back(tmp_path, bag_writer, storage):
    path = _bag_path(tmp_path, storage)
    # received with uneven delays: the header stamps, which are even, give the clock
    n = 400
    recv = _clock(n, 200.0) + 1_000_000 + (np.arange(n) * 7 % 5) * 700_000
    values = np.random.default_rng(3).normal(size=(n, 6))
    bag_writer(path, {"/imu/data": (IMU, _clock(n, 200.0), values)}, storage=storage,
               receive_ns={"/imu/data": recv})
    assert is_rosbag(path)
    rec = read_rosbag(path, topics=["/imu/data"], label="gravel")
    np.testing.assert_array_equal(rec.samples, values.T)
    assert rec.channels == IMU_CHANNELS
    assert rec.rate_hz == pytest.approx(200.0, rel=1e-9)
    assert rec.duration_s == pytest.approx(2.0, rel=1e-9)
    assert rec.label == "gravel" and rec.run_id == "drive"
    assert rec.metadata["format"] == ("rosbag1" if storage == "ros1" else "rosbag2")
    assert rec.metadata["t0_s"] == pytest.approx(T0_NS * 1e-9, abs=1e-6)
    assert rec.metadata["stamps"]["/imu/data"]["jitter_s"] == 0.0


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_ros2_storage_file_alone_reads_as_its_folder(tmp_path, bag_writer, storage):
    path = tmp_path / "drive"
    values = _imu_bag(bag_writer, path, storage, n=50)
    (store,) = path.glob("*.db3" if storage == "sqlite3" else "*.mcap")
    assert is_rosbag(store)
    rec = read_recording(store, topics=["/imu/data"])
    np.testing.assert_array_equal(rec.samples, values.T)
    if storage == "mcap":  # an MCAP file of CDR messages is a ROS bag, not a live recording
        assert mcap_kind(store) == "ros"


def test_vector3_and_float_arrays_on_the_first_topics_clock(tmp_path, bag_writer):
    path = tmp_path / "whiskers"
    n = 300
    imu = np.random.default_rng(1).normal(size=(n, 6))
    # a magnetometer at 50 Hz, starting 0.1 s later: a ramp, so interpolation is exact
    tv = _clock(60, 50.0, T0_NS + 100_000_000)
    ramp = ((tv - T0_NS) * 1e-9)[:, None] * np.array([1.0, -2.0, 0.5]) + np.array([0, 1, 2])
    # an array topic stamped by its receive time, float32 values
    arr = np.random.default_rng(2).normal(size=(n, 4)).astype(np.float32)
    bag_writer(path, {"/imu/data": (IMU, _clock(n, 100.0), imu),
                      "/mag": (VEC, tv, ramp),
                      "/whisker/raw": (ARR, _clock(n, 100.0), arr)},
               receive_ns={"/whisker/raw": _clock(n, 100.0)})
    rec = read_rosbag(path, topics=["/imu/data", "/mag", "/whisker/raw"])
    assert rec.channels == (*IMU_CHANNELS, "mag.vector.x", "mag.vector.y", "mag.vector.z",
                            "whisker/raw.data.0", "whisker/raw.data.1", "whisker/raw.data.2",
                            "whisker/raw.data.3")
    assert rec.rate_hz == pytest.approx(100.0)
    # the overlap: from the magnetometer's first stamp (IMU sample 10) to its last (sample 128)
    assert rec.n_samples == 119
    np.testing.assert_array_equal(rec.samples[:6], imu[10:129].T)
    t = 0.1 + np.arange(119) / 100.0
    want = t[:, None] * np.array([1.0, -2.0, 0.5]) + np.array([0, 1, 2])
    np.testing.assert_allclose(rec.samples[6:9], want.T, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(rec.samples[9:], arr[10:129].T.astype(float))
    assert rec.metadata["t0_s"] == pytest.approx(T0_NS * 1e-9 + 0.1, abs=1e-6)


def test_the_one_supported_topic_is_read_without_naming_it(tmp_path, bag_writer):
    path = tmp_path / "one.bag"
    values = np.arange(20.0).reshape(10, 2)
    bag_writer(path, {"/w": (ARR, _clock(10, 10.0), values),
                      "/note": ("std_msgs/msg/String", _clock(2, 1.0), ["a", "b"])},
               storage="ros1")
    rec = read_recording(path)
    assert rec.channels == ("w.data.0", "w.data.1")
    np.testing.assert_array_equal(rec.samples, values.T)


def test_resampling_reproduces_a_ramp_on_uneven_stamps(tmp_path, bag_writer):
    path = tmp_path / "uneven"
    rng = np.random.default_rng(7)
    steps = rng.uniform(0.004, 0.016, size=199)
    steps[120] = 0.2  # a lost stretch
    t_s = np.concatenate([[0.0], np.cumsum(steps)])
    ramp = np.stack([3.0 - 2.0 * t_s, 0.5 * t_s, np.full_like(t_s, 9.81)], axis=1)
    bag_writer(path, {"/v": (VEC, T0_NS + np.round(t_s * 1e9).astype(np.int64), ramp)})
    with pytest.raises(UnevenStampsError, match=r"uneven.*topic /v.*largest gap 200 ms.*resample_hz"):
        read_rosbag(path, topics=["/v"])
    rec = read_rosbag(path, topics=["/v"], resample_hz=250.0)
    span = round(t_s[-1], 9)
    assert rec.rate_hz == 250.0
    assert rec.n_samples == int(np.floor(span * 250.0 + 1e-9)) + 1
    t = np.arange(rec.n_samples) / 250.0
    np.testing.assert_allclose(rec.samples[0], 3.0 - 2.0 * t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(rec.samples[1], 0.5 * t, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(rec.samples[2], 9.81)
    assert rec.metadata["resample_hz"] == 250.0


def test_inspect_reports_rate_jitter_and_largest_gap(tmp_path, bag_writer):
    path = tmp_path / "gap.bag"
    t = _clock(101, 100.0)
    t[60:] += 25_000_000  # one interval of 35 ms
    bag_writer(path, {"/imu/data": (IMU, t, np.zeros((101, 6)))}, storage="ros1")
    (s,) = inspect_rosbag(path, topics=["/imu/data"]).values()
    assert (s.topic, s.msgtype, s.n_messages) == ("/imu/data", IMU, 101)
    assert s.rate_hz == pytest.approx(100.0) and s.interval_s == pytest.approx(0.01)
    assert s.largest_gap_s == pytest.approx(0.035)
    assert s.jitter_s == pytest.approx(np.std(np.diff(t) * 1e-9))
    assert not s.even and s.end_s - s.start_s == pytest.approx(1.025)
    assert s.as_dict()["channels"] == list(IMU_CHANNELS)


def test_a_missing_topic_lists_the_bags_topics(tmp_path, bag_writer):
    path = tmp_path / "run.bag"
    _imu_bag(bag_writer, path, "ros1", n=10)
    with pytest.raises(DataError, match=r"run\.bag: no topic /imu; the bag has /imu/data "
                                        r"\(sensor_msgs/msg/Imu, 10 messages\)"):
        read_recording(path, topics=["/imu"])


def test_an_unsupported_type_is_named_with_the_supported_ones(tmp_path, bag_writer):
    path = tmp_path / "text"
    bag_writer(path, {"/note": ("std_msgs/msg/String", _clock(3, 1.0), ["a", "b", "c"])})
    with pytest.raises(DataError, match=r"text: topic /note has type std_msgs/msg/String, which "
                                        r"feeler cannot read; supported: sensor_msgs/msg/Imu, "
                                        r"geometry_msgs/msg/Vector3Stamped, "
                                        r"std_msgs/msg/Float32MultiArray"):
        read_rosbag(path, topics=["/note"])
    with pytest.raises(DataError, match=r"name the topics to read .* /note \(std_msgs/msg/String"):
        read_rosbag(path)


def test_stamps_that_go_backwards_or_repeat_are_refused(tmp_path, bag_writer):
    t = _clock(20, 100.0)
    back = t.copy()
    back[[8, 9]] = back[[9, 8]]  # received in order, stamped out of order
    bag_writer(tmp_path / "back", {"/imu/data": (IMU, back, np.zeros((20, 6)))},
               receive_ns={"/imu/data": t})
    with pytest.raises(DataError, match=r"back: stamps of topic /imu/data must increase; "
                                        r"message 9 is stamped 10 ms before message 8"):
        read_rosbag(tmp_path / "back", topics=["/imu/data"], resample_hz=100.0)
    same = t.copy()
    same[5] = same[4]
    bag_writer(tmp_path / "same.bag", {"/a": (ARR, same, np.zeros((20, 1)))}, storage="ros1",
               receive_ns={"/a": same})
    with pytest.raises(DataError, match=r"message 5 is stamped at the same time as message 4"):
        read_rosbag(tmp_path / "same.bag", topics=["/a"])


def test_an_array_whose_length_changes_is_refused(tmp_path, bag_writer):
    rows = [[1.0, 2.0]] * 4 + [[1.0, 2.0, 3.0]]
    bag_writer(tmp_path / "grow", {"/a": (ARR, _clock(5, 10.0), rows)})
    with pytest.raises(DataError, match=r"grow: topic /a message 4 has 3 elements, the first "
                                        r"had 2"):
        read_rosbag(tmp_path / "grow", topics=["/a"])


def test_topics_that_do_not_overlap_and_short_topics(tmp_path, bag_writer):
    bag_writer(tmp_path / "apart", {
        "/a": (ARR, _clock(10, 10.0), np.zeros((10, 1))),
        "/b": (ARR, _clock(10, 10.0, T0_NS + 5 * 10**9), np.zeros((10, 1)))})
    with pytest.raises(DataError, match=r"apart: topics /a, /b do not overlap in time"):
        read_rosbag(tmp_path / "apart", topics=["/a", "/b"])
    bag_writer(tmp_path / "one", {"/a": (ARR, _clock(1, 10.0), np.zeros((1, 1)))})
    with pytest.raises(DataError, match=r"topic /a has 1 message\(s\); need at least 2"):
        read_rosbag(tmp_path / "one", topics=["/a"])


def test_unreadable_bags_are_data_errors_naming_the_file(tmp_path, bag_writer):
    garbage = tmp_path / "noise.bag"
    garbage.write_bytes(np.random.default_rng(0).bytes(300))
    with pytest.raises(DataError, match=r"noise\.bag: cannot read as a ROS bag"):
        read_recording(garbage, topics=["/imu/data"])
    path = tmp_path / "cut"
    _imu_bag(bag_writer, path, "sqlite3", n=20)
    (db,) = path.glob("*.db3")
    db.write_bytes(db.read_bytes()[:100])
    with pytest.raises(DataError, match=r"cut: cannot read as a ROS bag"):
        read_recording(path, topics=["/imu/data"])
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 40)
    with pytest.raises(DataError, match=r"bad\.mcap: not a readable MCAP file"):
        read_recording(bad, topics=["/imu/data"])
    with pytest.raises(DataError, match=r"missing\.bag: no such file"):
        read_rosbag(tmp_path / "missing.bag", topics=["/imu/data"])


def test_bag_options_on_other_files_and_bad_parameters(tmp_path, bag_writer):
    from feeler.signals import Recording

    wav = write_wav(tmp_path / "r.wav", Recording(np.zeros(100), 100.0))
    with pytest.raises(DataError, match=r"r\.wav: topics and resample_hz .* apply to ROS bags"):
        read_recording(wav, topics=["/imu/data"])
    path = tmp_path / "ok.bag"
    _imu_bag(bag_writer, path, "ros1", n=10)
    with pytest.raises(ParameterError, match=r"resample_hz must be a finite number > 0, got 0\.0"):
        read_rosbag(path, topics=["/imu/data"], resample_hz=0.0)
    with pytest.raises(ParameterError, match="topics must be a non-empty sequence"):
        read_rosbag(path, topics="/imu/data")


def test_a_dataset_folder_of_bags(tmp_path, bag_writer):
    root = tmp_path / "ds"
    (root / "grass").mkdir(parents=True)
    (root / "paving").mkdir()
    _imu_bag(bag_writer, root / "grass" / "run1.bag", "ros1", n=200, seed=1)
    _imu_bag(bag_writer, root / "paving" / "run2", "mcap", n=300, seed=2)  # a ROS 2 bag folder
    ds = load_dataset(root, topics=["/imu/data"])
    assert [(r.label, r.run_id, r.n_samples) for r in ds] == [
        ("grass", "grass/run1", 200), ("paving", "paving/run2", 300)]
    assert ds.channels == IMU_CHANNELS
    ds = load_dataset(root / "paving" / "run2", topics=["/imu/data"], resample_hz=100.0)
    assert len(ds) == 1 and ds.rate_hz == 100.0
    with pytest.raises(DataError, match=r"run2: a ROS bag with no labels .*--labels-topic"):
        load_dataset(root / "paving")


def test_a_label_sidecar_labels_a_bag(tmp_path, bag_writer):
    from feeler.signals import LabelSegment, write_labels

    path = tmp_path / "cross"
    _imu_bag(bag_writer, path, "sqlite3", n=400, rate_hz=100.0)
    write_labels(tmp_path / "cross.labels.csv",
                 [LabelSegment(0.0, 1.5, "grass"), LabelSegment(1.5, 4.0, "paving")])
    rec = read_recording(path, topics=["/imu/data"], label="ignored")
    assert rec.labels == ["grass", "paving"]
    assert [(s.start_s, s.end_s) for s in rec.segments] == [(0.0, 1.5), (1.5, 4.0)]
