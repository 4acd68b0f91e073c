"""MCAP recording of a live run: complete files only, readable by the mcap reader."""

from __future__ import annotations

import json

import numpy as np
import pytest
from mcap.reader import make_reader

from feeler.errors import DataError
from feeler.runtime.record import SCHEMAS, McapRecorder
from feeler.signals.mcap import read_mcap


def _block(start, x):
    return {"start_sample": start, "rate_hz": 100.0, "channels": ["a", "b"],
            "samples": x.tolist()}


def test_a_recording_appears_only_when_closed_and_reads_back(tmp_path, rng):
    path = tmp_path / "run.mcap"
    x = rng.normal(size=(2, 30))
    rec = McapRecorder(path, {"command": "test"})
    for k in range(3):
        rec.write("/samples", _block(10 + 10 * k, x[:, 10 * k:10 * k + 10]), 1000 + k)
    rec.write("/odometry", {"dx_m": 0.1, "dy_m": 0.0, "dtheta_rad": 0.01}, 2000)
    assert not path.exists()  # still a temporary file
    rec.close()
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        schemas = {s.name: json.loads(s.data) for s in reader.get_summary().schemas.values()}
        odo = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/odometry"])]
    assert schemas["feeler.Odometry"] == SCHEMAS["/odometry"]
    assert odo == [{"dx_m": 0.1, "dy_m": 0.0, "dtheta_rad": 0.01}]
    back = read_mcap(path)
    np.testing.assert_allclose(back.samples, x)
    assert back.channels == ("a", "b") and back.rate_hz == 100.0
    assert back.metadata["first_sample"] == 10
    assert list(tmp_path.iterdir()) == [path]


def test_a_discarded_recording_leaves_nothing(tmp_path):
    rec = McapRecorder(tmp_path / "run.mcap")
    rec.write("/source", {"samples": 1}, 1)
    rec.discard()
    assert list(tmp_path.iterdir()) == []


def test_gaps_and_foreign_files_are_refused(tmp_path, rng):
    path = tmp_path / "gap.mcap"
    rec = McapRecorder(path)
    rec.write("/samples", _block(0, rng.normal(size=(2, 5))), 1)
    rec.write("/samples", _block(9, rng.normal(size=(2, 5))), 2)
    rec.close()
    with pytest.raises(DataError, match=r"samples 5\.\.9 are missing"):
        read_mcap(path)
    empty = tmp_path / "empty.mcap"
    McapRecorder(empty).close()
    with pytest.raises(DataError, match="no messages"):
        read_mcap(empty)
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(DataError, match="not a readable"):
        read_mcap(junk)


def test_a_recorder_killed_mid_run_leaves_a_file_readable_up_to_its_last_chunk(tmp_path):
    import signal
    import subprocess
    import sys

    script = f"""
import os, signal, time
from feeler.runtime.record import McapRecorder
r = McapRecorder({str(tmp_path / 'run.mcap')!r}, flush_s=0.05)
for k in range(100):
    r.write("/samples", {{"start_sample": 10 * k, "rate_hz": 100.0, "channels": ["a"],
                          "samples": [[float(k)] * 10]}}, time.time_ns())
    time.sleep(0.005)
os.kill(os.getpid(), signal.SIGKILL)
"""
    proc = subprocess.run([sys.executable, "-c", script], timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert not (tmp_path / "run.mcap").exists()
    (part,) = tmp_path.glob(".run.mcap.*.part")
    crashed = part.rename(tmp_path / "crashed.mcap")
    with pytest.raises(DataError, match=r"crashed\.mcap: "):  # refused unless asked for
        read_mcap(crashed)
    rec = read_mcap(crashed, partial=True)
    assert rec.metadata["truncated"] is True
    # everything up to the last chunk, in order, from the first sample; at most the last
    # 0.05 s of messages (the open chunk) lost
    assert 500 <= rec.n_samples <= 1000 and rec.n_samples % 10 == 0
    np.testing.assert_array_equal(rec.samples[0], np.repeat(np.arange(rec.n_samples // 10), 10))
