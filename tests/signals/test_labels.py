"""Labels the robot way: label topics in the bag, remapped topics, sidecars with absolute
stamps found beside bag folders, storage files and MCAP files. Bags are written by rosbags'
own writers, MCAP files by feeler's recorder (the mcap library's writer)."""

from __future__ import annotations

import numpy as np
import pytest

from feeler.errors import DataError, ParameterError
from feeler.signals import LabelSegment, load_dataset, read_recording, read_rosbag
from feeler.signals.labels import find_sidecar, read_labels, segments_from_messages
from feeler.signals.rosbag import parse_topic, suggest_remap

IMU = "sensor_msgs/msg/Imu"
STR = "std_msgs/msg/String"
T0_NS = 1_700_000_000_000_000_000
RATE = 100.0


def _drive(bag_writer, path, storage="sqlite3", *, topic="/imu/data", n=600, terrains=(
        (0.0, "grass"), (2.0, "paving"), (4.0, "grass")), labels=True, seed=0):
    """A drive of ``n`` IMU messages at 100 Hz; ``/terrain`` names each terrain at its time
    (s from the first IMU stamp), received exactly then."""
    stamps = T0_NS + np.round(np.arange(n) * 1e9 / RATE).astype(np.int64)
    values = np.random.default_rng(seed).normal(size=(n, 6))
    topics = {topic: (IMU, stamps, values)}
    receive = {topic: stamps}
    if labels:
        t = np.array([T0_NS + int(s * 1e9) for s, _ in terrains], dtype=np.int64)
        topics["/terrain"] = (STR, t, [name for _, name in terrains])
        receive["/terrain"] = t
    bag_writer(path, topics, storage=storage, receive_ns=receive)
    return values


@pytest.mark.parametrize("storage", ["ros1", "sqlite3", "mcap"])
def test_a_labels_topic_labels_the_drive(tmp_path, bag_writer, storage):
    path = tmp_path / ("drive.bag" if storage == "ros1" else "drive")
    _drive(bag_writer, path, storage)
    rec = read_rosbag(path, topics=["/imu/data"], labels_topic="/terrain")
    got = [(round(s.start_s, 6), round(s.end_s, 6), s.label) for s in rec.segments]
    assert got == [(0.0, 2.0, "grass"), (2.0, 4.0, "paving"), (4.0, 6.0, "grass")]
    assert rec.metadata["labels_topic"] == "/terrain"
    # the topic wins over the label a class folder would give
    again = read_recording(path, topics=["/imu/data"], labels_topic="/terrain", label="mud")
    assert again.labels == ["grass", "paving"]


def test_labels_before_the_first_sample_and_repeated_names(tmp_path, bag_writer):
    path = tmp_path / "drive"
    _drive(bag_writer, path, terrains=((-1.0, "grass"), (1.0, "grass"), (3.0, "sand"),
                                       (9.0, "mud")))
    rec = read_rosbag(path, labels_topic="/terrain")
    got = [(round(s.start_s, 6), round(s.end_s, 6), s.label) for s in rec.segments]
    assert got == [(0.0, 3.0, "grass"), (3.0, 6.0, "sand")]  # merged; "mud" after the end


def test_bad_labels_topics_are_refused_naming_the_bag(tmp_path, bag_writer):
    path = tmp_path / "drive"
    _drive(bag_writer, path)
    with pytest.raises(DataError, match=r"drive: no labels topic /surface; the bag has "):
        read_rosbag(path, labels_topic="/surface")
    with pytest.raises(DataError, match=r"labels topic /imu/data has type sensor_msgs/msg/Imu"
                                         r"; a labels topic must be std_msgs/msg/String"):
        read_rosbag(path, topics=["/imu/data"], labels_topic="/imu/data")
    late = tmp_path / "late"
    _drive(bag_writer, late, terrains=((30.0, "grass"),))
    with pytest.raises(DataError, match=r"late, labels topic /terrain: no label message falls "
                                        r"within the recording"):
        read_rosbag(late, labels_topic="/terrain")
    wav = tmp_path / "x.wav"
    from feeler.signals import Recording, write_wav
    write_wav(wav, Recording(np.zeros(100), 100.0))
    with pytest.raises(DataError, match=r"x.wav: a labels topic \(--labels-topic\) applies to "
                                        "ROS bags"):
        read_recording(wav, labels_topic="/terrain")


def test_segments_from_messages_names_where_and_refuses_empty_names():
    with pytest.raises(DataError, match="here: a label message at 1 s names no terrain"):
        segments_from_messages(np.array([0.0, 1.0]), ["a", " "], 5.0, "here")
    with pytest.raises(DataError, match="here: no label messages"):
        segments_from_messages(np.array([]), [], 5.0, "here")


def test_remapping_renames_the_topic_and_its_channels(tmp_path, bag_writer):
    path = tmp_path / "drive"
    values = _drive(bag_writer, path, labels=False)
    rec = read_rosbag(path, topics=["/imu/data:=/imu"])
    np.testing.assert_array_equal(rec.samples, values.T)
    assert rec.channels == tuple(f"imu.{f}.{c}" for f in ("angular_velocity",
                                                          "linear_acceleration") for c in "xyz")
    assert rec.metadata["topics"] == ["/imu"] and rec.metadata["remap"] == {"/imu/data": "/imu"}
    assert list(rec.metadata["stamps"]) == ["/imu"]
    with pytest.raises(DataError, match=r"no topic /imu; the bag has /imu/data .*remap it: "
                                        r"--topic /imu/data:=/imu"):
        read_rosbag(path, topics=["/imu"])


@pytest.mark.parametrize("spec, message", [
    ("/a:=", "expected TOPIC or SOURCE:=NAME"), (":=/b", "expected TOPIC or SOURCE:=NAME"),
    ("/a:=/b:=/c", "expected TOPIC or SOURCE:=NAME"), ("", "non-empty")])
def test_bad_remaps_are_refused(spec, message):
    with pytest.raises(ParameterError, match=message):
        parse_topic(spec)


def test_two_topics_under_one_name_are_refused(tmp_path, bag_writer):
    path = tmp_path / "drive"
    _drive(bag_writer, path, labels=False)
    with pytest.raises(ParameterError, match="several topics are read under the name /imu"):
        read_rosbag(path, topics=["/imu/data:=/imu", "/other:=/imu"])
    assert parse_topic(" /imu/data := /imu ") == ("/imu/data", "/imu")


def test_suggest_remap_finds_the_topic_with_the_models_fields():
    have = ["imu/data.a.x", "imu/data.a.y", "odom.v"]
    assert suggest_remap(have, ["imu.a.x", "imu.a.y"]) == ["/imu/data:=/imu"]
    assert suggest_remap(have, ["imu.b.x"]) == []
    assert suggest_remap(["wx", "wy"], ["imu.a.x"]) == []


def test_a_sidecar_of_absolute_stamps_labels_a_bag(tmp_path, bag_writer):
    path = tmp_path / "drive"
    _drive(bag_writer, path, labels=False)
    side = tmp_path / "drive.labels.csv"
    side.write_text("start_stamp,end_stamp,label\n1700000000,1700000002.5,grass\n"
                    "1700000002.5,1700000006,paving\n")
    rec = read_recording(path)
    got = [(round(s.start_s, 6), round(s.end_s, 6), s.label) for s in rec.segments]
    assert got == [(0.0, 2.5, "grass"), (2.5, 6.0, "paving")]


def test_sidecar_times_outside_the_recording_are_refused_naming_the_file(tmp_path, bag_writer):
    path = tmp_path / "drive"
    _drive(bag_writer, path, labels=False)
    side = tmp_path / "drive.labels.csv"
    side.write_text("start_s,end_s,label\n1700000000,1700000030,smooth\n")
    with pytest.raises(DataError, match=r"drive.labels.csv: segment 'smooth' at 1.7e\+09\.\."
                                        r".*lies outside the recording .*look like absolute "
                                        r"stamps: head the file start_stamp,end_stamp,label"):
        read_recording(path)
    side.write_text("start_s,end_s,label\n0,2,grass\n2,9,sand\n")
    with pytest.raises(DataError, match=r"drive.labels.csv: segment 'sand' at 2..9 s lies "
                                        r"outside the recording .*\(0..6 s from its start\)"):
        read_recording(path)
    side.write_text("start_stamp,end_stamp,label\n1699999990,1700000002,grass\n")
    with pytest.raises(DataError, match=r"segment 'grass' at -10..2 s lies outside"):
        read_recording(path)


def test_absolute_stamps_need_a_clock(tmp_path):
    from feeler.signals import Recording, write_wav

    wav = write_wav(tmp_path / "r.wav", Recording(np.zeros(200), 100.0))
    (tmp_path / "r.labels.csv").write_text("start_stamp,end_stamp,label\n5,6,a\n")
    with pytest.raises(DataError, match=r"r.labels.csv: absolute stamps .* need a recording "
                                        "with a clock of its own"):
        read_recording(wav)
    assert read_labels(tmp_path / "r.labels.csv", t0_s=4.5) == (LabelSegment(0.5, 1.5, "a"),)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_sidecars_are_found_beside_the_folder_and_beside_the_storage_file(
        tmp_path, bag_writer, storage):
    path = tmp_path / "drive"
    _drive(bag_writer, path, storage, labels=False)
    (store,) = path.glob("*.db3" if storage == "sqlite3" else "*.mcap")
    beside_folder = tmp_path / "drive.labels.csv"
    beside_folder.write_text("start_s,end_s,label\n0,3,grass\n3,6,sand\n")
    assert read_recording(store).labels == ["grass", "sand"]  # the storage file alone
    beside_folder.unlink()
    beside_store = store.with_name(store.stem + ".labels.csv")
    beside_store.write_text("start_s,end_s,label\n0,6,gravel\n")
    assert find_sidecar(path) == beside_store
    assert read_recording(path).labels == ["gravel"]  # the folder finds its file's sidecar
    assert read_recording(store).labels == ["gravel"]


def test_a_sidecar_beside_a_live_mcap_recording(tmp_path):
    from feeler.runtime.record import McapRecorder

    path = tmp_path / "run.mcap"
    rec = McapRecorder(path)
    for k in range(4):
        rec.write("/samples", {"start_sample": 100 * k, "rate_hz": 100.0, "channels": ["wx"],
                               "samples": [[float(i) for i in range(100)]]}, k)
    rec.close()
    (tmp_path / "run.labels.csv").write_text("start_s,end_s,label\n0,1,vinyl\n1,4,rough\n")
    back = read_recording(path)
    assert back.labels == ["vinyl", "rough"] and back.duration_s == 4.0


def test_a_folder_of_drives_that_label_themselves(tmp_path, bag_writer):
    root = tmp_path / "drives"
    root.mkdir()
    for k in range(3):
        _drive(bag_writer, root / f"drive{k}", "mcap" if k % 2 else "sqlite3", seed=k)
    ds = load_dataset(root, topics=["/imu/data"], labels_topic="/terrain")
    assert [r.run_id for r in ds] == ["drive0", "drive1", "drive2"]
    assert ds.classes == ["grass", "paving"]
    assert ds.seconds_per_class() == pytest.approx({"grass": 12.0, "paving": 6.0})
    with pytest.raises(DataError, match=r"drive0: a ROS bag with no labels in the dataset "
                                        r"folder .*--labels-topic TOPIC"):
        load_dataset(root, topics=["/imu/data"])
