"""The shared-memory sample ring, with real writer and reader processes."""

from __future__ import annotations

import multiprocessing
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.runtime.ring import (
    RingReader,
    RingWriter,
    TornReadError,
    WriterGone,
    discard_segment,
)

from .conftest import feeler_segments

FORK = multiprocessing.get_context("fork")
N_CH = 3


def pattern(start: int, n: int) -> np.ndarray:
    """Sample k of channel c is 4 k + c: exact in float32 below 2**22 samples."""
    k = np.arange(start, start + n, dtype=np.float64)
    return (4 * k[None, :] + np.arange(N_CH)[:, None]).astype(np.float32)


def _writer(name_q, total: int, capacity: int, seed: int, pause_s: float) -> None:
    """Write ``total`` samples of :func:`pattern` in blocks of 1-96, pausing every 8 blocks."""
    rng = np.random.default_rng(seed)
    with RingWriter(N_CH, capacity, rate_hz=2000.0) as w:
        name_q.put(w.name)
        time.sleep(0.2)  # let the readers attach
        k = b = 0
        while k < total:
            n = int(min(rng.integers(1, 97), total - k))
            w.write(pattern(k, n))
            k, b = k + n, b + 1
            if pause_s and b % 8 == 0:
                time.sleep(pause_s)
        time.sleep(0.05)


def _reader(key: int, name: str, out_q, sleep_s: float, max_n: int) -> None:
    r = RingReader(name, stale_s=2.0, start="oldest")
    got = bad = 0
    expect = 0
    try:
        while True:
            try:
                ch = r.read_new(max_n=max_n)
            except WriterGone:
                break
            if ch.start != expect + ch.lost:
                bad += 1
            n = ch.samples.shape[1]
            if n and not np.array_equal(ch.samples, pattern(ch.start, n)):
                bad += 1
            got += n
            expect = ch.end
            if sleep_s:
                time.sleep(sleep_s)
    finally:
        out_q.put({"key": key, "got": got, "lost": r.lost_samples, "overruns": r.overruns, "bad": bad,
                   "cursor": r.cursor})
        r.close()


def _run(total, capacity, sleeps, pause_s=0.0, max_n=500):
    q, out = FORK.Queue(), FORK.Queue()
    wp = FORK.Process(target=_writer, args=(q, total, capacity, 1, pause_s))
    wp.start()
    name = q.get(timeout=10)
    readers = [FORK.Process(target=_reader, args=(i, name, out, s, max_n))
               for i, s in enumerate(sleeps)]
    for p in readers:
        p.start()
    results = sorted((out.get(timeout=30) for _ in readers), key=lambda r: r["key"])
    for p in [wp, *readers]:
        p.join(timeout=10)
    assert wp.exitcode == 0
    return name, results


def test_two_reader_processes_see_every_sample_intact():
    total = 200_000
    name, results = _run(total, capacity=16384, sleeps=[0.0, 0.0], pause_s=0.0005)
    for r in results:
        assert r["bad"] == 0
        assert r["got"] + r["lost"] == total == r["cursor"]
        assert r["lost"] == 0
    assert name not in feeler_segments()


def test_a_slow_reader_is_told_what_it_lost_and_the_rest_is_intact():
    total = 100_000
    _, (fast, slow) = _run(total, capacity=1024, sleeps=[0.0, 0.005], pause_s=0.0005,
                           max_n=200)
    assert slow["bad"] == 0 and fast["bad"] == 0
    assert slow["overruns"] > 0 and slow["lost"] > 0
    assert slow["got"] + slow["lost"] == total  # nothing silent: every sample read or counted
    assert fast["got"] + fast["lost"] == total


def test_overrun_in_one_process_counts_exactly():
    with RingWriter(N_CH, 100) as w, RingReader(w.name, start="now") as r:
        w.write(pattern(0, 250))
        ch = r.read_new()
        assert ch.lost == 150 and ch.start == 150
        np.testing.assert_array_equal(ch.samples, pattern(150, 100))
        assert (r.overruns, r.lost_samples, r.cursor) == (1, 150, 250)
        w.write(pattern(250, 10))
        ch = r.read_new()
        assert ch.lost == 0 and ch.start == 250 and ch.samples.shape == (N_CH, 10)
        assert r.read_new().samples.shape == (N_CH, 0)


def test_a_block_longer_than_the_ring_keeps_its_tail_and_counts_all():
    with RingWriter(1, 10, dtype="int16") as w, RingReader(w.name) as r:
        assert w.write(np.arange(25)) == 25
        assert r.written == 25 and r.dtype == np.int16
        np.testing.assert_array_equal(r.latest(10).samples[0], np.arange(15, 25))
        np.testing.assert_array_equal(r.latest(3).samples[0], [22, 23, 24])


def test_a_torn_copy_is_never_returned():
    """The writer overtakes the reader in the middle of its copy: detected, retried."""
    with RingWriter(N_CH, 64) as w, RingReader(w.name) as r:
        w.write(pattern(0, 64))
        real_copy = r._copy
        k = [64]
        overtakes = [3]

        def copy_then_overtake(a, b):
            out = real_copy(a, b)
            if overtakes[0]:
                overtakes[0] -= 1
                w.write(pattern(k[0], 70))  # overwrites the samples the copy just took
                k[0] += 70
            return out

        r._copy = copy_then_overtake
        with pytest.raises(TornReadError, match="overtook"):
            r.latest(64, retries=2)
        assert r.torn_reads == 3
        overtakes[0] = 1
        ch = r.read_new()  # cursor reads skip what was overwritten and say so
        assert r.torn_reads == 4
        assert ch.lost > 0 and ch.start == k[0] - 64
        np.testing.assert_array_equal(ch.samples, pattern(ch.start, ch.samples.shape[1]))
        overtakes[0] = 100
        w.write(pattern(k[0], 10))
        k[0] += 10
        with pytest.raises(TornReadError, match="too slow"):
            r.read_new(retries=1)
        r._copy = real_copy
        last = r.latest(24)
        np.testing.assert_array_equal(last.samples, pattern(k[0] - 24, 24))


def test_a_killed_writer_is_reported_and_its_segment_discarded():
    q = FORK.Queue()
    wp = FORK.Process(target=_writer, args=(q, 10**9, 4096, 2, 0.001))
    wp.start()
    name = q.get(timeout=10)
    r = RingReader(name, stale_s=0.2)
    deadline = time.monotonic() + 10
    while r.written == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert r.writer_alive()
    os.kill(wp.pid, signal.SIGKILL)
    wp.join(timeout=10)
    with pytest.raises(WriterGone, match="no heartbeat"):
        for _ in range(200):
            r.read_new()
            time.sleep(0.01)
    assert not r.writer_alive()
    r.close()
    assert name in feeler_segments()  # a SIGKILL leaves it: the owner cleans up
    assert discard_segment(name)
    assert name not in feeler_segments()
    assert not discard_segment(name)


def test_a_closed_writer_is_reported_after_the_rest_is_read():
    w = RingWriter(N_CH, 32)
    r = RingReader(w.name)
    w.write(pattern(0, 5))
    w.close()
    assert w.name not in feeler_segments()
    np.testing.assert_array_equal(r.read_new().samples, pattern(0, 5))
    with pytest.raises(WriterGone, match="closed"):
        r.read_new()
    r.close()


def test_a_reader_in_another_interpreter_neither_unlinks_nor_warns():
    with RingWriter(N_CH, 16) as w:
        w.write(pattern(0, 16))
        code = (
            "from feeler.runtime.ring import RingReader\n"
            f"r = RingReader({w.name!r})\n"
            "print(int(r.latest(4).samples[0, -1]))\n"
            "r.close()\n"
        )
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=60)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == str(4 * 15)
        assert "leaked" not in out.stderr and "resource_tracker" not in out.stderr
        assert w.name in feeler_segments()  # still there for the writer
        w.write(pattern(16, 1))
    assert w.name not in feeler_segments()


def test_a_window_larger_than_the_ring_is_refused():
    with RingWriter(2, 100) as w:
        with pytest.raises(ParameterError, match="does not fit"):
            RingReader(w.name, window=101)
        with RingReader(w.name, window=100) as r:
            assert r.latest(100) is None  # nothing written yet
            with pytest.raises(ParameterError, match="capacity 100"):
                r.latest(200)


def test_bad_arguments_and_names():
    with pytest.raises(ParameterError, match="capacity"):
        RingWriter(2, 1)
    with pytest.raises(ParameterError, match="dtype"):
        RingWriter(2, 10, dtype="float64")
    with pytest.raises(ParameterError, match="no sample ring"):
        RingReader("feeler_ring_does_not_exist")
    with RingWriter(2, 10) as w:
        with pytest.raises(ParameterError, match=r"shape \(2, n\)"):
            w.write(np.zeros((3, 4)))
    with pytest.raises(ParameterError, match="closed"):
        w.write(np.zeros((2, 1)))


@pytest.mark.parametrize("size", [16, 127])
def test_a_segment_shorter_than_a_header_is_a_parameter_error(size):
    from multiprocessing import shared_memory

    seg = shared_memory.SharedMemory(name=f"feeler_ring_short_{os.getpid()}", create=True,
                                     size=size)
    try:
        with pytest.raises(ParameterError, match="not a feeler sample ring"):
            RingReader(seg.name)
    finally:
        seg.close()
        seg.unlink()


def test_a_header_promising_more_samples_than_the_segment_holds_is_refused():
    from multiprocessing import shared_memory

    with RingWriter(2, 100) as w:
        seg = shared_memory.SharedMemory(name=f"feeler_ring_cut_{os.getpid()}", create=True,
                                         size=128 + 2 * 10 * 4)
        try:
            seg.buf[:128] = bytes(w._shm.buf[:128])
            with pytest.raises(ParameterError, match=r"2 channel\(s\) × 100 samples needs 928"):
                RingReader(seg.name)
        finally:
            seg.close()
            seg.unlink()
