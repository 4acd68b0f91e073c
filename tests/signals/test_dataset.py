"""Dataset folders: ``<root>/<label>/<run>.*`` and the BorealTC layout."""

import logging
import shutil

import numpy as np
import pytest

from feeler.errors import DataError, ParameterError
from feeler.signals import (
    BOREALTC_IMU_CHANNELS,
    BOREALTC_PRO_CHANNELS,
    Dataset,
    LabelSegment,
    Recording,
    labels_path,
    load_borealtc,
    load_dataset,
    load_folder,
    write_labels,
    write_npz,
    write_wav,
)

RATE = 100.0
BOREALTC_CLASSES = ["ASPHALT", "FLOORING", "ICE", "SANDY_LOAM", "SNOW"]


def _rec(seconds: float, value: float = 0.1, rate: float = RATE) -> Recording:
    return Recording(np.full((1, int(seconds * rate)), value), rate)


@pytest.fixture
def folder(tmp_path):
    """grass: two WAV runs (2 s, 3 s); gravel: one NPZ (4 s); sand: one CSV (1 s)."""
    root = tmp_path / "ds"
    for d in ("grass", "gravel", "sand", ".hidden"):
        (root / d).mkdir(parents=True)
    write_wav(root / "grass" / "r1.wav", _rec(2.0))
    write_wav(root / "grass" / "r2.wav", _rec(3.0))
    write_npz(root / "gravel" / "g1.npz", _rec(4.0))
    rows = "\n".join(f"{i / RATE!r},0.1" for i in range(100))
    (root / "sand" / "s1.csv").write_text("time,ch0\n" + rows + "\n")
    (root / ".hidden" / "x.txt").write_text("ignored")
    return root


def test_load_folder_classes_runs_and_seconds(folder):
    ds = load_folder(folder)
    assert ds.classes == ["grass", "gravel", "sand"]
    assert sorted(r.run_id for r in ds) == ["grass/r1", "grass/r2", "gravel/g1", "sand/s1"]
    summary = ds.summary()
    assert summary["classes"] == {
        "grass": {"runs": 2, "seconds": 5.0},
        "gravel": {"runs": 1, "seconds": 4.0},
        "sand": {"runs": 1, "seconds": 1.0},
    }
    assert summary["n_runs"] == 4
    assert summary["total_s"] == 10.0
    assert summary["rate_hz"] == RATE
    assert summary["channels"] == ["ch0"]
    assert len(ds) == 4


def test_load_folder_uses_label_sidecars(folder):
    run = folder / "grass" / "r2.wav"
    write_labels(labels_path(run), (LabelSegment(0, 1, "grass"), LabelSegment(1, 3, "mud")))
    ds = load_folder(folder)
    assert len(ds) == 4  # the sidecar itself is not a recording
    assert ds.classes == ["grass", "gravel", "mud", "sand"]
    assert ds.runs_per_class()["grass"] == 2
    assert ds.seconds_per_class() == pytest.approx(
        {"grass": 3.0, "mud": 2.0, "gravel": 4.0, "sand": 1.0}
    )


def test_empty_class_folder_is_refused(folder):
    (folder / "ice").mkdir()
    with pytest.raises(DataError, match=r"ice: class folder 'ice' holds no recordings"):
        load_folder(folder)


def test_mixed_rates_are_refused(folder):
    write_wav(folder / "grass" / "fast.wav", _rec(1.0, rate=200.0))
    message = r"rate 100 Hz differs from .*fast\.wav \(200 Hz\); resample first"
    with pytest.raises(DataError, match=message):
        load_folder(folder)


def test_missing_or_flat_folders(tmp_path):
    with pytest.raises(DataError, match="no such dataset folder"):
        load_folder(tmp_path / "nowhere")
    with pytest.raises(DataError, match="expected class sub-folders"):
        load_folder(tmp_path)


def test_load_dataset_dispatch(folder, borealtc_root):
    assert len(load_dataset(folder)) == 4
    assert len(load_dataset(folder, format="folder")) == 4
    one = load_dataset(folder / "gravel" / "g1.npz")
    assert len(one) == 1 and one.recordings[0].n_samples == 400
    assert load_dataset(borealtc_root).recordings[0].metadata["format"] == "borealtc"
    with pytest.raises(ParameterError, match="format must be 'auto', 'folder' or 'borealtc'"):
        load_dataset(folder, format="zip")
    with pytest.raises(DataError, match="no such file or folder"):
        load_dataset(folder / "missing")


def test_dataset_validation_and_select():
    a = Recording(np.zeros((2, 10)), 10.0, channels=("x", "y"), run_id="r", label="a")
    with pytest.raises(DataError, match="dataset holds no recordings"):
        Dataset(())
    with pytest.raises(DataError, match=r"run ids must be unique, repeated: \['r'\]"):
        Dataset((a, a))
    ds = Dataset((a,)).select(["y"])
    assert ds.channels == ("y",)
    assert Dataset((a,)).select(None).channels == ("x", "y")


# ---------------------------------------------------------------- BorealTC


@pytest.fixture(scope="module")
def boreal(borealtc_root):
    return load_borealtc(borealtc_root)


@pytest.fixture(scope="module")
def boreal_mixed(borealtc_root):
    return load_borealtc(borealtc_root, channels=["az", "curL", "velR"])


def _columns(path, names):
    header = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return [data[:, header.index(n)] for n in names]


def test_borealtc_classes_runs_rate_and_channels(boreal):
    assert boreal.classes == BOREALTC_CLASSES
    assert len(boreal) == 10
    assert boreal.rate_hz == 100.0
    assert boreal.channels == BOREALTC_IMU_CHANNELS == ("wx", "wy", "wz", "ax", "ay", "az")
    assert boreal.runs_per_class() == dict.fromkeys(BOREALTC_CLASSES, 2)
    assert "ASPHALT/01" in [r.run_id for r in boreal]


def test_borealtc_imu_values_are_the_file_columns(boreal, borealtc_root):
    rec = next(r for r in boreal if r.run_id == "ICE/10")
    cols = _columns(borealtc_root / "ICE" / "imu_10.csv", BOREALTC_IMU_CHANNELS)
    np.testing.assert_array_equal(rec.samples, np.vstack(cols))
    assert rec.label == "ICE"


def test_borealtc_wheel_channels_are_resampled_onto_the_imu_clock(boreal_mixed, borealtc_root):
    assert boreal_mixed.channels == ("az", "curL", "velR")
    for rec in boreal_mixed:
        label, run = rec.run_id.split("/")
        imu_t = _columns(borealtc_root / label / f"imu_{run}.csv", ["time"])[0]
        tp, cur, vel = _columns(borealtc_root / label / f"pro_{run}.csv", ["time", "curL", "velR"])
        assert rec.n_samples == len(imu_t)
        for row, ref in ((rec.samples[1], cur), (rec.samples[2], vel)):
            assert ref.min() <= row.min() and row.max() <= ref.max()
            # pro timestamps that fall on the 100 Hz grid: the interpolant passes through them
            idx = np.round(tp * 100.0)
            on_grid = (np.abs(tp * 100.0 - idx) < 1e-6) & (idx < rec.n_samples)
            assert on_grid.sum() >= 10
            np.testing.assert_allclose(row[idx[on_grid].astype(int)], ref[on_grid], rtol=1e-12)


def test_borealtc_channel_order_follows_the_request(borealtc_root, boreal):
    ds = load_borealtc(borealtc_root, channels=["velL", "wx", "curR"])
    assert ds.channels == ("velL", "wx", "curR")
    np.testing.assert_array_equal(ds.recordings[0].samples[1], boreal.recordings[0].samples[0])
    only_pro = load_borealtc(borealtc_root, channels=list(BOREALTC_PRO_CHANNELS))
    assert only_pro.channels == BOREALTC_PRO_CHANNELS
    assert only_pro.recordings[0].n_samples == 3000


def test_borealtc_unknown_channel_lists_the_valid_ones(borealtc_root):
    with pytest.raises(
        DataError,
        match=r"unknown BorealTC channel\(s\) speed; available: wx, wy, wz, ax, ay, az, "
        r"curL, curR, velL, velR",
    ):
        load_borealtc(borealtc_root, channels=["az", "speed"])


def _copy_run(src_root, dst_root, label="ASPHALT", run="01", shift_s=0.0):
    (dst_root / label).mkdir(parents=True)
    for kind in ("imu", "pro"):
        src = src_root / label / f"{kind}_{run}.csv"
        lines = src.read_text().splitlines()
        out = [lines[0]]
        for line in lines[1:]:
            t, rest = line.split(",", 1)
            out.append(f"{float(t) + shift_s!r},{rest}")
        (dst_root / label / f"{kind}_{run}.csv").write_text("\n".join(out) + "\n")


def test_borealtc_clock_that_does_not_start_at_zero(tmp_path, borealtc_root, boreal_mixed):
    """Both files on one clock starting at 1000 s: the resampled values must not change."""
    _copy_run(borealtc_root, tmp_path, shift_s=1000.0)
    shifted = load_borealtc(tmp_path, channels=["az", "curL", "velR"]).recordings[0]
    ref = next(r for r in boreal_mixed if r.run_id == "ASPHALT/01")
    np.testing.assert_allclose(shifted.samples, ref.samples, rtol=1e-9, atol=1e-9)


def test_borealtc_missing_wheel_file_and_runs_without_imu(tmp_path, borealtc_root, caplog):
    _copy_run(borealtc_root, tmp_path)
    (tmp_path / "ASPHALT" / "pro_01.csv").unlink()
    assert len(load_borealtc(tmp_path)) == 1  # IMU channels alone need no wheel file
    with pytest.raises(DataError, match=r"pro_01\.csv: wheel-service file missing for imu_01\.csv"):
        load_borealtc(tmp_path, channels=["curL"])
    (tmp_path / "MIXED").mkdir()
    shutil.copy(borealtc_root / "ICE" / "pro_00.csv", tmp_path / "MIXED" / "pro_00.csv")
    with caplog.at_level(logging.WARNING, logger="feeler.signals.dataset"):
        ds = load_borealtc(tmp_path)
    assert ds.classes == ["ASPHALT"]
    assert "MIXED: no imu_*.csv files, skipped" in caplog.text


def test_borealtc_bad_wheel_file(tmp_path, borealtc_root):
    _copy_run(borealtc_root, tmp_path)
    (tmp_path / "ASPHALT" / "pro_01.csv").write_text("time,curL\n0,1\n0,2\n")
    with pytest.raises(DataError, match="increasing time column"):
        load_borealtc(tmp_path, channels=["curL"])
    with pytest.raises(DataError, match=r"missing column\(s\) velR"):
        load_borealtc(tmp_path, channels=["velR"])
    with pytest.raises(DataError, match="no BorealTC runs"):
        load_borealtc(tmp_path / "ASPHALT")
