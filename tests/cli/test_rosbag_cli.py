"""ROS bags through the ``feeler`` command: ``dataset info|convert``, ``--data``, ``classify``."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from feeler.cli import main
from feeler.signals import read_npz

IMU = "sensor_msgs/msg/Imu"
T0_NS = 1_700_000_000_000_000_000


def _clock(n, rate_hz):
    return T0_NS + np.round(np.arange(n) * 1e9 / rate_hz).astype(np.int64)


def _error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("feeler: error: "), err
    assert "Traceback" not in err
    return lines[0]


def test_dataset_info_json_of_a_bag(tmp_path, bag_writer, capsys):
    bag = bag_writer(tmp_path / "drive.bag", {
        "/imu/data": (IMU, _clock(500, 250.0), np.zeros((500, 6))),
        "/note": ("std_msgs/msg/String", _clock(2, 1.0), ["a", "b"])}, storage="ros1")
    out = tmp_path / "info.json"
    assert main(["dataset", "info", str(bag), "--topic", "/imu/data", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "drive.bag: 1 run, 2.0 s, 250 Hz" in printed
    assert "/imu/data (sensor_msgs/msg/Imu): 500 messages, 250 Hz" in printed
    d = json.loads(out.read_text())
    assert d["rate_hz"] == pytest.approx(250.0) and d["total_s"] == 2.0 and d["n_runs"] == 1
    assert d["channels"][0] == "imu/data.angular_velocity.x" and len(d["channels"]) == 6
    assert d["uneven"] is None
    assert d["topics"]["/imu/data"]["even"] is True
    assert d["topics"]["/imu/data"]["n_messages"] == 500


def test_uneven_stamps_are_reported_then_refused_then_resampled(tmp_path, bag_writer, capsys):
    t = _clock(201, 100.0)
    t[100:] += 40_000_000  # a 50 ms gap
    ramp = np.tile(((t - T0_NS) * 1e-9)[:, None], (1, 6))
    bag = bag_writer(tmp_path / "gappy", {"/imu/data": (IMU, t, ramp)}, storage="mcap")
    out = tmp_path / "info.json"
    assert main(["dataset", "info", str(bag), "--json", str(out)]) == 0  # the one topic
    assert "uneven stamps: reading it needs --resample-hz" in capsys.readouterr().out
    d = json.loads(out.read_text())
    assert "stamps of topic /imu/data are uneven" in d["uneven"]
    assert d["rate_hz"] == pytest.approx(100.0) and d["total_s"] == pytest.approx(2.05)
    assert d["topics"]["/imu/data"]["largest_gap_s"] == pytest.approx(0.05)

    assert main(["dataset", "convert", str(bag), "--out", str(tmp_path / "no")]) == 2
    assert "gappy: stamps of topic /imu/data are uneven" in _error_line(capsys)
    assert not (tmp_path / "no").exists()

    assert main(["dataset", "convert", str(bag), "--topic", "/imu/data", "--resample-hz", "200",
                 "--out", str(tmp_path / "npz")]) == 0
    (written,) = (tmp_path / "npz").rglob("*.npz")
    rec = read_npz(written)
    assert rec.rate_hz == 200.0 and rec.n_samples == 409
    np.testing.assert_allclose(rec.samples[3], np.arange(409) / 200.0, atol=1e-9)


def test_bad_topics_are_one_line_errors(tmp_path, bag_writer, capsys):
    bag = bag_writer(tmp_path / "run", {
        "/imu/data": (IMU, _clock(50, 100.0), np.zeros((50, 6))),
        "/note": ("std_msgs/msg/String", _clock(2, 1.0), ["a", "b"])})
    assert main(["dataset", "info", str(bag), "--topic", "/imu"]) == 2
    line = _error_line(capsys)
    assert "run: no topic /imu; the bag has /imu/data (sensor_msgs/msg/Imu, 50 messages)" in line
    assert main(["features", "--data", str(bag), "--topic", "/note", "--window-s", "0.1",
                 "--out", str(tmp_path / "f.csv")]) == 2
    assert "topic /note has type std_msgs/msg/String" in _error_line(capsys)
    (tmp_path / "x.bag").write_bytes(b"#ROSBAG V2.0\n" + b"\x01" * 64)
    assert main(["dataset", "info", str(tmp_path / "x.bag")]) == 2
    assert "x.bag: cannot read as a ROS bag" in _error_line(capsys)


def test_train_on_a_folder_of_bags_and_classify_a_bag(tmp_path, bag_writer, capsys):
    rng = np.random.default_rng(4)
    root = tmp_path / "bags"
    for label, scale in (("smooth", 0.05), ("rough", 1.0)):
        (root / label).mkdir(parents=True)
        for i in range(2):
            vals = rng.normal(0, scale, size=(400, 6))
            bag_writer(root / label / f"run{i}.bag",
                       {"/imu/data": (IMU, _clock(400, 100.0), vals)}, storage="ros1")
    model = tmp_path / "m.skops"
    assert main(["train", "--data", str(root), "--topic", "/imu/data", "--window-s", "0.5",
                 "--model", "naive-bayes", "--out", str(model)]) == 0
    rough = bag_writer(tmp_path / "test", {"/imu/data": (
        IMU, _clock(300, 100.0), rng.normal(0, 1.0, size=(300, 6)))}, storage="sqlite3")
    out = tmp_path / "pred.csv"
    capsys.readouterr()
    assert main(["classify", str(model), str(rough), "--topic", "/imu/data",
                 "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 6 and {r["label"] for r in rows} == {"rough"}


# ------------------------------------------------- robot logs: labels topic and remapping

STR = "std_msgs/msg/String"
TERRAINS = ((0.0, "grass"), (3.0, "paving"), (6.0, "grass"), (9.0, "paving"))


def _terrain_imu(n, rate_hz, terrains, rng):
    """IMU rows whose vibration tells the terrain: grass rough and broadband, paving a
    smooth 20 Hz ripple."""
    t = np.arange(n) / rate_hz
    starts = np.array([s for s, _ in terrains])
    name = np.array([lab for _, lab in terrains])[np.searchsorted(starts, t, side="right") - 1]
    rough = rng.normal(0.0, 1.0, size=(n, 6))
    ripple = 0.3 * np.sin(2 * np.pi * 20.0 * t)[:, None] + rng.normal(0.0, 0.05, size=(n, 6))
    return np.where((name == "grass")[:, None], rough, ripple)


def _drive_bag(bag_writer, path, topic, seed, storage="sqlite3", labels=True):
    rate, n = 100.0, 1200
    rng = np.random.default_rng(seed)
    stamps = _clock(n, rate)
    topics = {topic: (IMU, stamps, _terrain_imu(n, rate, TERRAINS, rng))}
    receive = {topic: stamps}
    if labels:
        t = np.array([T0_NS + int(s * 1e9) for s, _ in TERRAINS], dtype=np.int64)
        topics["/terrain"] = (STR, t, [lab for _, lab in TERRAINS])
        receive["/terrain"] = t
    return bag_writer(path, topics, storage=storage, receive_ns=receive)


def test_a_folder_of_labelled_drives_trains_evaluates_and_classifies_remapped(
        tmp_path, bag_writer, capsys):
    """The goal: ROS 2 bags written by rosbags' writer, one drive each with /imu and /terrain,
    train and evaluate with --labels-topic and no sidecar; the model classifies a bag whose
    IMU is /imu/data once it is remapped to /imu."""
    drives = tmp_path / "drives"
    drives.mkdir()
    for k in range(4):
        _drive_bag(bag_writer, drives / f"drive{k}", "/imu", seed=k,
                   storage="mcap" if k % 2 else "sqlite3")
    assert not list(drives.rglob("*.labels.csv"))
    data = ["--data", str(drives), "--topic", "/imu", "--labels-topic", "/terrain",
            "--window-s", "0.5"]
    ev = tmp_path / "eval.json"
    assert main(["evaluate", *data, "--model", "mlp", "--splits", "3", "--no-progress",
                 "--jobs", "1", "--json", str(ev)]) == 0
    d = json.loads(ev.read_text())
    assert d["n_runs"] == 4 and d["classes"] == ["grass", "paving"]
    assert d["n_windows"] == 4 * 24
    assert d["accuracy_mean"] > 0.9
    model = tmp_path / "imu.skops"
    assert main(["train", *data, "--model", "mlp", "--out", str(model)]) == 0
    capsys.readouterr()

    other = _drive_bag(bag_writer, tmp_path / "other", "/imu/data", seed=9, labels=False)
    assert main(["classify", str(model), str(other), "--topic", "/imu/data"]) == 2
    line = _error_line(capsys)
    assert "the model" in line and "imu/data.angular_velocity.x" in line
    assert "imu.angular_velocity.x" in line and "--topic /imu/data:=/imu" in line
    out = tmp_path / "pred.csv"
    assert main(["classify", str(model), str(other), "--topic", "/imu/data:=/imu",
                 "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 24
    truth = [lab for s, lab in TERRAINS for _ in range(6)]
    assert np.mean([r["label"] == t for r, t in zip(rows, truth, strict=True)]) > 0.9

    # the same bag replayed live, remapped the same way
    live = ["live", "--model", str(model), "--source", f"file:{other}",
            "--as-fast-as-possible", "--quiet", "--period-s", "0.5"]
    capsys.readouterr()
    assert main([*live, "--topic", "/imu/data"]) == 2
    assert "--topic /imu/data:=/imu" in _error_line(capsys)
    summary = tmp_path / "live.json"
    assert main([*live, "--topic", "/imu/data:=/imu", "--json", str(summary)]) == 0
    s = json.loads(summary.read_text())
    # every sample of the bag reached the ring (a 12 s file replayed at once into a 10 s ring
    # may overrun it: then the reader counts what it lost)
    assert s["samples"] + s["dropped_samples"] == 1200 and s["classifications"] >= 1


def test_dataset_info_and_convert_read_remapped_labelled_bags(tmp_path, bag_writer, capsys):
    bag = _drive_bag(bag_writer, tmp_path / "drive", "/imu/data", seed=1)
    out = tmp_path / "info.json"
    assert main(["dataset", "info", str(bag), "--topic", "/imu/data:=/imu", "--labels-topic",
                 "/terrain", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["channels"][0] == "imu.angular_velocity.x" and list(d["topics"]) == ["/imu"]
    assert d["classes"] == {"grass": {"runs": 1, "seconds": 6.0},
                            "paving": {"runs": 1, "seconds": 6.0}}
    conv = tmp_path / "conv"
    assert main(["dataset", "convert", str(bag), "--topic", "/imu/data:=/imu",
                 "--labels-topic", "/terrain", "--out", str(conv)]) == 0
    (npz,) = conv.rglob("*.npz")
    rec = read_npz(npz)
    assert rec.channels[0] == "imu.angular_velocity.x" and rec.labels == ["grass", "paving"]
    capsys.readouterr()
    assert main(["dataset", "info", str(bag), "--topic", "/imu/data:=/imu:=/x"]) == 2
    assert "expected TOPIC or SOURCE:=NAME" in _error_line(capsys)


def test_cluster_reads_a_labelled_bag_by_its_labels_topic(tmp_path, bag_writer, capsys):
    bag = _drive_bag(bag_writer, tmp_path / "drive", "/imu", seed=2)
    out = tmp_path / "cluster.json"
    assert main(["cluster", "--data", str(bag), "--topic", "/imu", "--labels-topic", "/terrain",
                 "--window-s", "0.5", "--method", "gmm", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    # the two terrains the /terrain messages name are the classes scored against
    assert d["k"] == 2 and d["accuracy"] > 0.9
    assert d["config"]["labels_topic"] == "/terrain"
