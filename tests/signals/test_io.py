"""Readers and writers: WAV, CSV, NPZ and label sidecars."""

import io
import struct
import warnings
import zipfile

import numpy as np
import pytest

from feeler.errors import DataError, ParameterError
from feeler.signals import (
    LabelSegment,
    Recording,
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

# Largest round-trip error of each WAV sample type for values in [-1, 1): half a step.
QUANTUM = {"uint8": 0.5 / 128, "int16": 0.5 / 2**15, "int32": 0.5 / 2**31 + 1e-15}
TWO_LABELS = (LabelSegment(0.0, 0.5, "grass"), LabelSegment(0.5, 1.0, "gravel"))


def _write_csv(path, header, rows):
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


# ---------------------------------------------------------------- WAV


@pytest.mark.parametrize("n_channels", [1, 3])
@pytest.mark.parametrize("dtype", ["uint8", "int16", "int32", "float32"])
def test_wav_round_trip_within_quantisation(tmp_path, rng, dtype, n_channels):
    x = rng.uniform(-0.99, 0.99, size=(n_channels, 400))
    path = write_wav(tmp_path / "run.wav", Recording(x, 8000.0), dtype=dtype)
    back = read_wav(path)
    assert back.samples.shape == (n_channels, 400)
    assert back.rate_hz == 8000.0
    assert back.metadata["dtype"] == dtype
    assert back.run_id == "run"
    if dtype == "float32":
        np.testing.assert_allclose(back.samples, x, rtol=1e-7, atol=0)
    else:
        err = np.abs(back.samples - x).max()
        assert err <= QUANTUM[dtype]
        assert err > 0  # integers really were written


def test_wav_full_scale_and_clipping(tmp_path):
    x = np.array([[-9.0, 0.0, 5.0, 20.0]])
    back = read_wav(write_wav(tmp_path / "a.wav", Recording(x, 100.0), full_scale=10.0))
    np.testing.assert_allclose(back.samples[0], [-0.9, 0.0, 0.5, 32767 / 32768], atol=1e-4)


def test_write_wav_refuses_bad_arguments(tmp_path):
    rec = Recording(np.zeros(10), 100.0)
    with pytest.raises(ParameterError, match="dtype must be one of"):
        write_wav(tmp_path / "a.wav", rec, dtype="int8")
    with pytest.raises(ParameterError, match="full_scale must be > 0"):
        write_wav(tmp_path / "a.wav", rec, full_scale=0.0)
    with pytest.raises(DataError, match=r"integer rate, got 99\.5 Hz"):
        write_wav(tmp_path / "a.wav", Recording(np.zeros(10), 99.5))


@pytest.mark.parametrize("keep", [0.6, 0.02])
def test_truncated_wav_names_the_file(tmp_path, rng, keep):
    path = write_wav(tmp_path / "cut.wav", Recording(rng.uniform(-1, 1, (2, 1000)), 1000.0))
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)])
    with pytest.raises(DataError, match=r"cut\.wav"):
        read_wav(path)


def test_wav_errors(tmp_path):
    with pytest.raises(DataError, match=r"nope\.wav: no such file"):
        read_wav(tmp_path / "nope.wav")
    (tmp_path / "text.wav").write_text("not audio at all, just words")
    with pytest.raises(DataError, match=r"text\.wav: not a readable WAV file"):
        read_wav(tmp_path / "text.wav")
    path = write_wav(tmp_path / "three.wav", Recording(np.zeros((3, 10)), 100.0))
    with pytest.raises(DataError, match=r"expected 2 channel\(s\), found 3"):
        read_wav(path, names=["a", "b"])
    assert read_wav(path, names=["a", "b", "c"]).channels == ("a", "b", "c")


def test_wav_label_and_sidecar(tmp_path):
    single = write_wav(tmp_path / "one.wav", Recording(np.zeros(100), 100.0, label="ice"))
    assert not labels_path(single).exists()  # one label over the whole run needs no sidecar
    assert read_wav(single).segments == ()
    assert read_wav(single, label="ice").label == "ice"

    path = write_wav(tmp_path / "two.wav", Recording(np.zeros(100), 100.0, segments=TWO_LABELS))
    assert labels_path(path).exists()
    back = read_wav(path, label="ignored")  # the sidecar wins over the folder's label
    assert back.segments == TWO_LABELS


# ---------------------------------------------------------------- CSV


def test_csv_with_time_column_infers_the_rate(tmp_path, rng):
    x = rng.normal(size=(50, 2))
    t = np.arange(50) / 200.0
    rows = np.column_stack([x[:, 0], t, x[:, 1]])
    path = _write_csv(tmp_path / "r.csv", ["ax", "time", "az"], rows)
    rec = read_csv(path, label="snow")
    assert rec.rate_hz == 200.0
    assert rec.channels == ("ax", "az")
    np.testing.assert_array_equal(rec.samples, x.T)
    assert rec.label == "snow" and rec.run_id == "r"
    assert rec.metadata["t0_s"] == 0.0
    assert read_csv(path, channels=["az", "ax"]).channels == ("az", "ax")
    assert read_csv(path, rate_hz=200.5).rate_hz == 200.5  # agrees within 1 %


def test_csv_records_the_first_timestamp(tmp_path):
    path = _write_csv(tmp_path / "r.csv", ["time", "a"], [[12.5, 1.0], [12.6, 2.0], [12.7, 3.0]])
    rec = read_csv(path)
    assert rec.metadata["t0_s"] == 12.5
    assert rec.rate_hz == pytest.approx(10.0)


def test_csv_without_time_column_needs_a_rate(tmp_path):
    path = _write_csv(tmp_path / "r.csv", ["a", "b"], [[1, 2], [3, 4], [5, 6]])
    with pytest.raises(DataError, match=r"r\.csv: no 'time' column; pass rate_hz"):
        read_csv(path)
    rec = read_csv(path, rate_hz=50.0)
    assert rec.rate_hz == 50.0
    np.testing.assert_array_equal(rec.samples, [[1, 3, 5], [2, 4, 6]])


def test_csv_rate_disagreeing_with_time_column(tmp_path):
    path = _write_csv(tmp_path / "r.csv", ["time", "a"], [[0, 1], [0.01, 2], [0.02, 3]])
    with pytest.raises(DataError, match=r"rate_hz=50\.0 given but the time column says 100 Hz"):
        read_csv(path, rate_hz=50.0)


def test_csv_uneven_sampling(tmp_path):
    t = [0.0, 0.01, 0.02, 0.03, 0.05, 0.06]
    path = _write_csv(tmp_path / "r.csv", ["time", "a"], [[v, 0.0] for v in t])
    with pytest.raises(DataError, match=r"uneven sampling: step 0\.02 s at row 5"):
        read_csv(path)
    assert read_csv(path, max_jitter=1.5).n_samples == 6


@pytest.mark.parametrize("t", [[0.0, 0.01, 0.01, 0.02], [0.0, 0.01, 0.005, 0.02]])
def test_csv_time_must_increase(tmp_path, t):
    path = _write_csv(tmp_path / "r.csv", ["time", "a"], [[v, 0.0] for v in t])
    with pytest.raises(DataError, match="time column 'time' must increase, it does not at row 3"):
        read_csv(path)


def test_csv_nan_sample(tmp_path):
    (tmp_path / "r.csv").write_text("time,a\n0,1\n0.01,nan\n0.02,3\n")
    with pytest.raises(DataError, match=r"r\.csv: samples must be finite"):
        read_csv(tmp_path / "r.csv")


def test_csv_unknown_channel(tmp_path):
    path = _write_csv(tmp_path / "r.csv", ["time", "a", "b"], [[0, 1, 2], [0.1, 3, 4]])
    with pytest.raises(DataError, match=r"unknown channel\(s\) zz; available: a, b"):
        read_csv(path, channels=["a", "zz"])


@pytest.mark.filterwarnings("ignore:loadtxt. input contained no data:UserWarning")
def test_csv_empty_and_header_only_and_malformed(tmp_path):
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(DataError, match=r"empty\.csv: CSV file is empty"):
        read_csv(tmp_path / "empty.csv")
    (tmp_path / "head.csv").write_text("time,a\n")
    with pytest.raises(DataError, match=r"head\.csv: CSV file has a header but no rows"):
        read_csv(tmp_path / "head.csv")
    (tmp_path / "one.csv").write_text("time,a\n0,1\n")
    with pytest.raises(DataError, match="need at least 2 rows"):
        read_csv(tmp_path / "one.csv")
    (tmp_path / "bad.csv").write_text("time,a\n0,1\n0.1,oops\n")
    with pytest.raises(DataError, match=r"bad\.csv: malformed CSV"):
        read_csv(tmp_path / "bad.csv")
    with pytest.raises(DataError, match="no such file"):
        read_csv(tmp_path / "missing.csv")


# ---------------------------------------------------------------- NPZ


def test_npz_round_trip_with_segments_and_metadata(tmp_path, rng):
    rec = Recording(
        rng.normal(size=(2, 120)),
        97.5,
        channels=("ax", "az"),
        segments=(LabelSegment(0.0, 0.6, "grass"), LabelSegment(0.7, 1.2, "tile")),
        run_id="day1/run7",
        metadata={"robot": "husky", "speed_mps": 0.4},
    )
    back = read_npz(write_npz(tmp_path / "r.npz", rec))
    np.testing.assert_array_equal(back.samples, rec.samples)
    assert back.rate_hz == 97.5
    assert back.channels == ("ax", "az")
    assert back.run_id == "day1/run7"
    assert back.segments == rec.segments
    assert back.metadata == {"robot": "husky", "speed_mps": 0.4, "format": "npz"}


def test_npz_minimal_and_errors(tmp_path):
    np.savez(tmp_path / "min.npz", samples=np.ones((1, 4)), rate_hz=10.0)
    rec = read_npz(tmp_path / "min.npz", label="ice")
    assert rec.run_id == "min" and rec.label == "ice" and rec.channels == ("ch0",)
    np.savez(tmp_path / "norate.npz", samples=np.ones(4))
    with pytest.raises(DataError, match=r"norate\.npz: NPZ file has no 'rate_hz' array"):
        read_npz(tmp_path / "norate.npz")
    (tmp_path / "junk.npz").write_bytes(b"\x00\x01garbage" * 10)
    with pytest.raises(DataError, match=r"junk\.npz: not a readable NPZ file"):
        read_npz(tmp_path / "junk.npz")
    with pytest.raises(DataError, match="no such file"):
        read_npz(tmp_path / "missing.npz")


# ---------------------------------------------------------------- labels


def test_labels_round_trip(tmp_path):
    segs = (LabelSegment(0.0, 1.25, "a"), LabelSegment(1.25, 3.0, "b b"))
    assert read_labels(write_labels(tmp_path / "x.labels.csv", segs)) == segs
    assert labels_path(tmp_path / "run.wav") == tmp_path / "run.labels.csv"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("start,end,label\n0,1,a\n", "expected the header start_s,end_s,label"),
        ("", "expected the header start_s,end_s,label .*found an empty file"),
        ("start_s,end_s,label\n0,1,a\n3,2,b\n", r"line 3: label segment must end after it starts"),
        ("start_s,end_s,label\n0,x,a\n", "line 2: start_s and end_s must be numbers"),
        ("start_s,end_s,label\n0,1\n", "line 2: expected 3 fields, found 2"),
        ("start_s,end_s,label\n\n", "label file has no segments"),
    ],
)
def test_bad_label_files(tmp_path, text, message):
    path = tmp_path / "r.labels.csv"
    path.write_text(text)
    with pytest.raises(DataError, match=message):
        read_labels(path)


def test_missing_label_file(tmp_path):
    with pytest.raises(DataError, match="cannot read label file"):
        read_labels(tmp_path / "none.labels.csv")


@pytest.mark.parametrize("suffix", [".wav", ".csv", ".npz"])
def test_sidecar_is_read_automatically(tmp_path, suffix):
    rec = Recording(np.zeros((1, 100)), 100.0, channels=("ch0",))
    path = tmp_path / f"run{suffix}"
    if suffix == ".wav":
        write_wav(path, rec)
    elif suffix == ".npz":
        write_npz(path, rec)
    else:
        _write_csv(path, ["time", "ch0"], [[i / 100, 0.0] for i in range(100)])
    write_labels(labels_path(path), TWO_LABELS)
    back = read_recording(path, label="folder-label")
    assert back.segments == TWO_LABELS


def test_bad_sidecar_is_reported_by_the_reader(tmp_path):
    path = write_wav(tmp_path / "run.wav", Recording(np.zeros(100), 100.0))
    labels_path(path).write_text("start_s,end_s,label\n1,0,a\n")
    with pytest.raises(DataError, match=r"run\.labels\.csv, line 2"):
        read_wav(path)


def test_read_recording_dispatch(tmp_path):
    rec = Recording(np.vstack([np.zeros(10), np.ones(10)]), 100.0, channels=("a", "b"))
    path = write_npz(tmp_path / "r.npz", rec)
    sel = read_recording(path, channels=["b"])
    assert sel.channels == ("b",)
    np.testing.assert_array_equal(sel.samples, np.ones((1, 10)))
    wav = read_recording(write_wav(tmp_path / "r.wav", rec), channels=["ch1"])
    assert wav.channels == ("ch1",)
    (tmp_path / "r.txt").write_text("1\n")
    with pytest.raises(DataError, match=r"unknown recording format '\.txt'"):
        read_recording(tmp_path / "r.txt")


# ---------------------------------------------------------------- malformed files, one per bug class


def _wav_bytes(fmt=(1, 1, 100, 200, 2, 16), data=b"\x00\x01" * 8, riff=None, extra=b""):
    """A WAV file from its fmt fields (tag, channels, rate, bytes/s, block align, bits)."""
    body = b"WAVE" + b"fmt " + struct.pack("<IHHIIHH", 16, *fmt) + extra
    body += b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body) if riff is None else riff) + body


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        # scipy: UnboundLocalError ('fs'), the RIFF size leaves no room for any chunk
        ({"riff": 0}, r"no fmt and data chunks within the 8 bytes its RIFF header gives"),
        # scipy: UnboundLocalError ('data'), the data chunk lies beyond the RIFF size
        ({"riff": 20}, r"no data chunk within the 28 bytes"),
        # scipy: ZeroDivisionError, no channels
        ({"fmt": (1, 0, 100, 200, 2, 16)}, r"WAV header gives 0 channels"),
        # scipy: ZeroDivisionError, a block smaller than one byte per channel
        ({"fmt": (1, 2, 100, 100, 1, 8)}, r"block align of 1 bytes .* 2 channel"),
        # scipy: TypeError "data type '<f33' not understood"
        ({"fmt": (3, 1, 100, 3300, 33, 32), "data": b"\x00" * 66}, r"float samples of 32 bits in 33-byte"),
        # scipy: reads 1-byte samples from 2-byte containers, silently wrong
        ({"fmt": (1, 1, 100, 200, 2, 8)}, r"integer samples of 8 bits in 2-byte containers"),
        # scipy: ValueError from reshape, a data chunk that is not whole frames
        ({"fmt": (1, 2, 100, 400, 4, 16), "data": b"\x00" * 6}, r"6 bytes is not a whole number of 4-byte"),
        ({"fmt": (1, 1, 0, 0, 2, 16)}, r"rate of 0 Hz"),
        ({"fmt": (7, 1, 100, 100, 1, 8)}, r"unsupported WAV encoding \(format tag 0x0007\)"),
        ({"data": b""}, r"holds no samples"),
    ],
)
def test_malformed_wav_headers(tmp_path, kwargs, message):
    path = tmp_path / "bad.wav"
    path.write_bytes(_wav_bytes(**kwargs))
    with pytest.raises(DataError, match=r"bad\.wav: .*" + message):
        read_wav(path)


def test_wav_data_chunk_longer_than_the_file(tmp_path):
    b = bytearray(_wav_bytes())
    b[40:44] = struct.pack("<I", 0xFFFFFFFF)
    (tmp_path / "long.wav").write_bytes(bytes(b))
    with pytest.raises(DataError, match=r"long\.wav: truncated WAV file: its data chunk says 4294967295"):
        read_wav(tmp_path / "long.wav")


def test_wav_with_unknown_chunk_loads_without_warning(tmp_path):
    """scipy warns 'Chunk (non-data) not understood'; feeler skips the chunk quietly."""
    path = tmp_path / "bext.wav"
    path.write_bytes(_wav_bytes(extra=b"bext" + struct.pack("<I", 3) + b"abc\x00"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rec = read_wav(path)
    np.testing.assert_array_equal(rec.samples, np.full((1, 8), 256 / 32768))


def test_float_wav_with_a_signalling_nan(tmp_path):
    """numpy warns 'invalid value encountered in cast'; feeler names the bad sample."""
    data = struct.pack("<ff", 0.5, 0.25) + b"\x01\x00\x80\x7f"  # 0x7f800001: a signalling NaN
    path = tmp_path / "snan.wav"
    path.write_bytes(_wav_bytes(fmt=(3, 1, 100, 400, 4, 32), data=data))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DataError, match=r"snan\.wav: samples must be finite, found nan .* 2"):
            read_wav(path)


def test_24_bit_wav_is_scaled_to_full_scale(tmp_path):
    frames = b"".join(struct.pack("<i", v)[:3] for v in (2**22, -(2**23), 0))
    path = tmp_path / "i24.wav"
    path.write_bytes(_wav_bytes(fmt=(1, 1, 100, 300, 3, 24), data=frames + b"\x00"))
    with pytest.raises(DataError, match="not a whole number of 3-byte frames"):
        read_wav(path)
    path.write_bytes(_wav_bytes(fmt=(1, 1, 100, 300, 3, 24), data=frames))
    np.testing.assert_array_equal(read_wav(path).samples, [[0.5, -1.0, 0.0]])


def _zip(path, members, method=zipfile.ZIP_STORED):
    with zipfile.ZipFile(path, "w", method) as z:
        for name, b in members.items():
            z.writestr(name, b)
    return path


def _npy(a) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=False)
    return buf.getvalue()


def test_npz_damaged_archives(tmp_path):
    good = write_npz(tmp_path / "good.npz", Recording(np.ones((1, 50)), 10.0)).read_bytes()
    (tmp_path / "cut.npz").write_bytes(good[: len(good) // 2])  # zipfile: BadZipFile
    with pytest.raises(DataError, match=r"cut\.npz: not a readable NPZ file \(not a zip archive\)"):
        read_npz(tmp_path / "cut.npz")
    members = {"samples.npy": _npy(np.ones((1, 50))), "rate_hz.npy": _npy(np.float64(10.0))}
    path = _zip(tmp_path / "crc.npz", members)
    b = bytearray(path.read_bytes())
    b[b.index(b"\x93NUMPY") + 130] ^= 0xFF  # a sample byte: zipfile's CRC check fails
    path.write_bytes(bytes(b))
    with pytest.raises(DataError, match=r"crc\.npz: NPZ member 'samples' is damaged \(BadZipFile"):
        read_npz(path)
    path = _zip(tmp_path / "zlib.npz", members, zipfile.ZIP_DEFLATED)
    b = bytearray(path.read_bytes())
    start = b.index(b"samples.npy") + len("samples.npy")
    b[start : start + 8] = b"\xff" * 8  # the deflate stream: zlib.error
    path.write_bytes(bytes(b))
    with pytest.raises(DataError, match=r"zlib\.npz: NPZ member 'samples' is damaged"):
        read_npz(path)
    header = _npy(np.ones(3))
    broken = header.replace(b"'shape': (3,), }", b"'shape': ((3,), }")  # numpy: TokenError
    _zip(tmp_path / "hdr.npz", {**members, "samples.npy": broken})
    with pytest.raises(DataError, match=r"hdr\.npz: NPZ member 'samples' is damaged"):
        read_npz(tmp_path / "hdr.npz")
    (tmp_path / "single.npz").write_bytes(_npy(np.ones(3)))
    with pytest.raises(DataError, match=r"single\.npz: not a readable NPZ file"):
        read_npz(tmp_path / "single.npz")


@pytest.mark.parametrize(
    ("members", "message"),
    [
        # numpy: TypeError "only length-1 arrays can be converted"
        ({"rate_hz": np.array([10.0, 20.0])}, r"'rate_hz' must be one number, found float64 of shape \(2,\)"),
        ({"rate_hz": np.array("fast")}, r"'rate_hz' must be one number, found <U4"),
        # numpy: ComplexWarning, and the imaginary part silently dropped
        ({"samples": np.ones((1, 5), complex)}, r"'samples' must be real numbers .* complex128"),
        ({"samples": np.ones((1, 2, 5))}, r"\(n_channels, n_samples\), found float64 of shape \(1, 2, 5"),
        # TypeError "iteration over a 0-d array"
        ({"channels": np.array("az")}, r"'channels' must be 1-d, found shape \(\)"),
        ({"channels": np.array([1, 2])}, r"'channels' must hold text, found int64"),
        # KeyError 'seg_start_s'
        ({"seg_label": np.array(["a"])}, r"has seg_label but no seg_start_s, seg_end_s"),
        ({"seg_start_s": [0.0], "seg_end_s": [1.0, 2.0], "seg_label": np.array(["a"])},
         r"segments disagree in length: 1 starts, 2 ends, 1 labels"),
        ({"metadata": np.array("[1, 2]")}, r"'metadata' must be one JSON object"),  # TypeError
        ({"metadata": np.array("{nope")}, r"'metadata' is not JSON"),
        ({"run_id": np.array(["a", "b"])}, r"'run_id' must be one string, found 2"),
    ],
)
def test_npz_members_of_the_wrong_type_or_shape(tmp_path, members, message):
    arrays = {"samples": np.ones((1, 5)), "rate_hz": np.float64(10.0), **members}
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(DataError, match=r"bad\.npz: .*" + message):
        read_npz(tmp_path / "bad.npz")


def test_npz_object_arrays_are_refused_without_unpickling(tmp_path):
    np.savez(tmp_path / "obj.npz", samples=np.array([[1, "x"]], dtype=object), rate_hz=10.0)
    with pytest.raises(DataError, match=r"obj\.npz: NPZ member 'samples' is damaged .*allow_pickle"):
        read_npz(tmp_path / "obj.npz")


def test_transposed_npz_names_the_shapes(tmp_path):
    """(n_samples, n_channels) is named as such, not as thousands of channel names."""
    x = np.zeros((4000, 3))
    np.savez(tmp_path / "t.npz", samples=x, rate_hz=100.0, channels=np.array(["a", "b", "c"]))
    with pytest.raises(DataError) as err:
        read_npz(tmp_path / "t.npz")
    msg = str(err.value)
    assert "samples of shape (4000, 3) for 3 channel name(s); expected (3, n_samples)" in msg
    assert "its transpose (3, 4000) would fit" in msg and len(msg) < 300
    np.savez(tmp_path / "u.npz", samples=x, rate_hz=100.0)
    with pytest.raises(DataError, match=r"more channels \(4000\) than samples \(3\)") as err:
        read_npz(tmp_path / "u.npz")
    assert "ch3999" not in str(err.value) and len(str(err.value)) < 300


def test_csv_with_huge_times_gives_no_runtime_warning(tmp_path):
    """numpy warned 'overflow encountered in subtract'; now the step is judged directly."""
    path = tmp_path / "big.csv"
    path.write_text("time,az\n-1e308,0\n1e308,1\n1.5e308,2\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DataError, match=r"big\.csv: time column 'time' must increase.* row 2"):
            read_csv(path)
        path.write_text("time,az\n0,0\n1e-320,1\n2e-320,2\n")
        with pytest.raises(DataError, match=r"big\.csv: time step of 9.99989e-321 s in 'time' gives"):
            read_csv(path)


def test_csv_text_faults(tmp_path):
    path = tmp_path / "c.csv"
    path.write_text("time,,az\n0,1,2\n")
    with pytest.raises(DataError, match=r"c\.csv: column 2 of the CSV header has no name"):
        read_csv(path)
    path.write_text("time,az,az\n0,1,2\n")
    with pytest.raises(DataError, match=r"c\.csv: CSV header names column\(s\) az more than once"):
        read_csv(path)
    path.write_text("time,az\n# one comment\n# and another\n")  # numpy: UserWarning, no data
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DataError, match=r"c\.csv: malformed CSV \(loadtxt: input contained"):
            read_csv(path)
    path.write_bytes(b"time,az\n0,\xff\xfe\n")  # a UnicodeDecodeError on the first row
    with pytest.raises(DataError, match=r"c\.csv: "):
        read_csv(path)
    path.write_bytes("\ufefftime,az\n0,1\n0.5,2\n".encode())  # a spreadsheet's byte-order mark
    assert read_csv(path).rate_hz == 2.0


def test_label_file_faults(tmp_path):
    path = tmp_path / "r.labels.csv"
    path.write_bytes(b"start_s,end_s,label\n0,1,gr\xe4s\n")  # UnicodeDecodeError before
    with pytest.raises(DataError, match=r"r\.labels\.csv: label file is not UTF-8 text"):
        read_labels(path)
    path.write_text('start_s,end_s,label\n0,1,"' + "x" * 200_000 + '"\n')  # csv.Error before
    with pytest.raises(DataError, match=r"r\.labels\.csv: malformed label file \(field larger"):
        read_labels(path)
    path.write_text("start_s,end_s,label\n-1,1,a\n")
    with pytest.raises(DataError, match=r"line 2: start_s must be >= 0, got -1"):
        read_labels(path)


def _write_live_mcap(path, x, start=0, block=50):
    from feeler.runtime.record import McapRecorder

    rec = McapRecorder(path, {"command": "feeler live --record run.mcap"})
    for k in range(0, x.shape[1], block):
        rec.write("/samples", {"start_sample": start + k, "rate_hz": 2000.0,
                               "channels": ["wx", "wy"], "samples": x[:, k:k + block].tolist()},
                  1000 + k)
    rec.write("/odometry", {"dx_m": 0.0, "dy_m": 0.0, "dtheta_rad": 0.0}, 5000)
    return rec.close()


def test_read_recording_reads_the_samples_of_a_live_mcap_run(tmp_path):
    from feeler.signals import load_dataset

    x = np.random.default_rng(5).normal(size=(2, 230)).astype(np.float32).astype(float)
    path = _write_live_mcap(tmp_path / "run7.mcap", x, start=40)
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.samples, x)
    assert rec.channels == ("wx", "wy") and rec.rate_hz == 2000.0 and rec.run_id == "run7"
    assert rec.metadata["format"] == "mcap" and rec.metadata["first_sample"] == 40
    assert rec.metadata["command"] == "feeler live --record run.mcap"
    assert read_recording(path, channels=["wy"], label="vinyl").label == "vinyl"
    (cls := tmp_path / "ds" / "vinyl").mkdir(parents=True)  # a class folder of MCAP runs
    _write_live_mcap(cls / "a.mcap", x)
    ds = load_dataset(tmp_path / "ds")
    assert [(r.label, r.n_samples) for r in ds] == [("vinyl", 230)]


def test_an_mcap_file_that_is_not_one_is_a_data_error(tmp_path):
    bad = tmp_path / "run.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 40)
    with pytest.raises(DataError, match=r"run\.mcap: not a readable"):
        read_recording(bad)
