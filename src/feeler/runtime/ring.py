"""A sample ring in shared memory: one writer process, any number of reader processes.

CrunchBot (TAROS 2011, §2.3) writes its whiskers at 2 kHz into a circular buffer in shared
memory that other processes read. :class:`RingWriter` creates a POSIX shared-memory segment
(:mod:`multiprocessing.shared_memory`) holding a small header and ``n_channels × capacity``
samples (float32 or int16, time on the last axis); :class:`RingReader` attaches to it by name
from any process.

Nothing is silent:

- The header holds two 64-bit counters, a seqlock-style pair around every write: the writer
  first raises ``claim`` to the end of the block it is about to write, copies the samples, then
  raises ``commit`` to the same value. A reader copies only samples below ``commit`` and
  afterwards reads ``claim``: any sample older than ``claim - capacity`` may have been
  overwritten while it was copied, so such a copy (a *torn read*) is thrown away, never
  returned. "Latest N" reads retry; cursor reads move on.
- A reader that falls more than ``capacity`` behind is told how many samples it lost
  (:attr:`Chunk.lost`, :attr:`RingReader.lost_samples`, :attr:`RingReader.overruns`) and its
  cursor moves to the oldest sample still intact.
- Every write (and :meth:`RingWriter.heartbeat`) stamps the header with the writer's monotonic
  clock; a reader whose writer closed the ring, or has not stamped it for ``stale_s``, gets
  :class:`WriterGone` once it has read what is left.
- The creator unlinks the segment on :meth:`RingWriter.close`, on leaving its ``with`` block and
  at interpreter exit; readers never unlink. Readers also do not register the segment with
  :mod:`multiprocessing.resource_tracker` (which would unlink it, or warn of a "leak", when a
  reader exits: CPython gh-82300; ``track=False`` from Python 3.13): they map it read-only
  with ``shm_open`` themselves. The creator's tracker stays the safety net: a writer killed
  with SIGKILL has its segment unlinked when its process tree is gone, or earlier by its
  owner through :func:`discard_segment`.

The counter protocol relies on stores becoming visible in program order and loads not being
reordered with each other, which x86-64 guarantees (TSO). On weakly ordered CPUs (ARM) a torn
read could in principle go unnoticed.

Examples
--------
>>> with RingWriter(n_channels=2, capacity=8) as w:
...     r = RingReader(w.name)
...     _ = w.write(np.arange(10, dtype=np.float32).reshape(2, 5))
...     r.latest(3).samples.tolist()
[[2.0, 3.0, 4.0], [7.0, 8.0, 9.0]]
>>> r.close()
"""

from __future__ import annotations

import atexit
import contextlib
import logging
import mmap
import os
import secrets
import time
from dataclasses import dataclass
from multiprocessing import shared_memory

import numpy as np

from feeler._validation import check_int, check_real
from feeler.errors import FeelerError, ParameterError

__all__ = [
    "Chunk",
    "RingReader",
    "RingWriter",
    "TornReadError",
    "WriterGone",
    "discard_segment",
]

logger = logging.getLogger(__name__)

MAGIC = 0x52454C4545465F52  # "R_FEELER"
VERSION = 1
HEADER_BYTES = 128
DTYPES = {"float32": 0, "int16": 1}
_DTYPE_OF_CODE = {0: np.dtype(np.float32), 1: np.dtype(np.int16)}

# header slots (uint64 each)
_MAGIC, _VERSION, _CHANNELS, _CAPACITY, _DTYPE, _RATE = 0, 1, 2, 3, 4, 5
_CLAIM, _COMMIT, _HEARTBEAT_NS, _COMMIT_NS, _PID, _CLOSED = 6, 7, 8, 9, 10, 11


class WriterGone(FeelerError):
    """The ring's writer closed it, or has not written or beaten its heart for ``stale_s``."""


class TornReadError(FeelerError):
    """The writer overtook every attempt to copy the latest samples (the ring is too small)."""


@dataclass(frozen=True)
class Chunk:
    """Samples read from a ring.

    Attributes
    ----------
    samples : ndarray, shape (n_channels, n)
        A copy, in the ring's dtype; time on the last axis.
    start : int
        Index (in samples written since the ring was created) of ``samples[:, 0]``.
    lost : int
        Samples overwritten before this reader got to them (cursor reads only; 0 otherwise).
    time_ns : int
        The writer's ``time.monotonic_ns()`` stamp of a write that ended at or before the
        last sample here: at most one block earlier than the true write time of that sample.
    """

    samples: np.ndarray
    start: int
    lost: int
    time_ns: int

    @property
    def end(self) -> int:
        """Index one past the last sample."""
        return self.start + self.samples.shape[1]


def _header(buf) -> np.ndarray:
    return np.ndarray((HEADER_BYTES // 8,), dtype=np.uint64, buffer=buf)


def _samples(buf, dtype: np.dtype, n_channels: int, capacity: int) -> np.ndarray:
    return np.ndarray((n_channels, capacity), dtype=dtype, buffer=buf, offset=HEADER_BYTES)


def segment_bytes(n_channels: int, capacity: int, dtype: str = "float32") -> int:
    """Size of a ring's segment: the header plus ``n_channels × capacity`` samples."""
    return HEADER_BYTES + n_channels * capacity * np.dtype(dtype).itemsize


def discard_segment(name: str) -> bool:
    """Unlink the segment ``name`` whose creator died without closing it (owner's clean-up).

    Returns True if a segment was removed. Also withdraws it from this process's resource
    tracker, which would otherwise unlink it again (and warn) when it exits.
    """
    try:
        seg = shared_memory.SharedMemory(name=name)
    except FileNotFoundError:
        return False
    seg.close()
    seg.unlink()  # unlinks and unregisters the name registered by the attach above
    return True


class RingWriter:
    """Create a ring and write blocks of samples into it (the one writer).

    Parameters
    ----------
    n_channels : int
    capacity : int
        Samples per channel the ring holds; a reader more than this behind loses samples.
    dtype : {"float32", "int16"}
    rate_hz : float, optional
        The sensor's rate, stored in the header for readers (0 when unknown).
    name : str, optional
        Segment name; default a random ``feeler_ring_...``.

    Attributes
    ----------
    name : str
    written : int
        Samples written so far (the 64-bit write counter).
    """

    def __init__(self, n_channels: int, capacity: int, *, dtype: str = "float32",
                 rate_hz: float = 0.0, name: str | None = None) -> None:
        self.n_channels = check_int("n_channels", n_channels, low=1, high=4096)
        self.capacity = check_int("capacity", capacity, low=2)
        if dtype not in DTYPES:
            raise ParameterError(f"unknown dtype {dtype!r}; valid: {', '.join(DTYPES)}")
        self.rate_hz = check_real("rate_hz", rate_hz, low=0)
        self.dtype = np.dtype(dtype)
        name = name or f"feeler_ring_{os.getpid()}_{secrets.token_hex(4)}"
        size = segment_bytes(self.n_channels, self.capacity, dtype)
        self._shm: shared_memory.SharedMemory | None = shared_memory.SharedMemory(
            name=name, create=True, size=size)
        self.name = self._shm.name
        self._hdr = _header(self._shm.buf)
        self._data = _samples(self._shm.buf, self.dtype, self.n_channels, self.capacity)
        h = self._hdr
        h[:] = 0
        h[_CHANNELS], h[_CAPACITY], h[_DTYPE] = self.n_channels, self.capacity, DTYPES[dtype]
        h[_RATE:_RATE + 1].view(np.float64)[0] = self.rate_hz
        h[_PID], h[_VERSION] = os.getpid(), VERSION
        h[_HEARTBEAT_NS] = h[_COMMIT_NS] = time.monotonic_ns()
        h[_MAGIC] = MAGIC  # last: a reader sees a complete header or refuses the segment
        self.written = 0
        self._unlinked = False
        atexit.register(self.close)

    def write(self, block) -> int:
        """Append ``block`` ``(n_channels, n)`` (or ``(n,)`` for one channel); returns ``written``.

        Values are cast to the ring's dtype (int16 wraps as numpy casts). A block longer than
        the capacity keeps its last ``capacity`` samples, and the counter still moves by ``n``.
        """
        if self._shm is None:
            raise ParameterError(f"ring {self.name} is closed; cannot write")
        x = np.asarray(block)
        if x.ndim == 1 and self.n_channels == 1:
            x = x[np.newaxis]
        if x.ndim != 2 or x.shape[0] != self.n_channels:
            raise ParameterError(
                f"block must have shape ({self.n_channels}, n), got {np.shape(block)}")
        n = x.shape[1]
        if n == 0:
            return self.written
        cap, w = self.capacity, self.written
        end = w + n
        if n > cap:
            x, w = x[:, n - cap:], end - cap
        h = self._hdr
        h[_CLAIM] = end  # samples [end - cap, w) may be overwritten from here on
        i = w % cap
        first = min(cap - i, x.shape[1])
        self._data[:, i:i + first] = x[:, :first]
        if first < x.shape[1]:
            self._data[:, :x.shape[1] - first] = x[:, first:]
        h[_COMMIT] = end
        h[_COMMIT_NS] = h[_HEARTBEAT_NS] = time.monotonic_ns()
        self.written = end
        return end

    def heartbeat(self) -> None:
        """Stamp the header without writing (a source waiting for its device)."""
        if self._shm is not None:
            self._hdr[_HEARTBEAT_NS] = time.monotonic_ns()

    def unlink(self) -> None:
        """Remove the segment's name now (safe from any thread, even during a write): readers
        already attached keep reading what is there and are told the writer closed; nothing
        new can attach. :meth:`close` still unmaps it."""
        shm = self._shm
        if shm is None or self._unlinked:
            return
        self._unlinked = True
        self._hdr[_CLOSED] = 1
        with contextlib.suppress(FileNotFoundError):
            shm.unlink()

    def close(self) -> None:
        """Mark the ring closed for readers and unlink the segment (idempotent)."""
        self.unlink()
        shm, self._shm = self._shm, None
        if shm is None:
            return
        atexit.unregister(self.close)
        del self._hdr, self._data
        shm.close()

    def __enter__(self) -> RingWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._shm is None else f"written={self.written}"
        return (f"RingWriter(name={self.name!r}, n_channels={self.n_channels}, "
                f"capacity={self.capacity}, dtype={self.dtype.name}, {state})")


def _attach_readonly(name: str) -> mmap.mmap:
    """Map the segment ``name`` read-only, without registering it with the resource tracker."""
    import _posixshmem  # the module SharedMemory itself uses on POSIX

    fd = _posixshmem.shm_open("/" + name, os.O_RDONLY, mode=0o600)
    try:
        size = os.fstat(fd).st_size
        if size == 0:
            raise ParameterError(f"shared memory {name!r} is empty: not a feeler sample ring")
        return mmap.mmap(fd, size, prot=mmap.PROT_READ)
    finally:
        os.close(fd)


class RingReader:
    """Attach to the ring ``name`` and read it (any number of readers, any process).

    Parameters
    ----------
    name : str
        The writer's :attr:`RingWriter.name`.
    stale_s : float, default=1.0
        A writer that has not stamped the header for this long is taken for dead.
    start : {"now", "oldest"}, default="now"
        Where the cursor of :meth:`read_new` starts: at the next sample to be written, or at
        the oldest sample the ring still holds.
    window : int, optional
        The window this reader will ask :meth:`latest` for; refused if the ring cannot hold it.

    Attributes
    ----------
    cursor : int
        Index of the next sample :meth:`read_new` returns.
    overruns : int
        Cursor reads that found samples lost.
    lost_samples : int
        Samples lost in all.
    torn_reads : int
        Copies discarded because the writer overtook them.
    """

    def __init__(self, name: str, *, stale_s: float = 1.0, start: str = "now",
                 window: int | None = None) -> None:
        self.stale_s = check_real("stale_s", stale_s, low=0, low_open=True)
        if start not in ("now", "oldest"):
            raise ParameterError(f"unknown start {start!r}; valid: now, oldest")
        try:
            self._mm: mmap.mmap | None = _attach_readonly(name)
        except FileNotFoundError:
            raise ParameterError(f"no sample ring named {name!r} (no such shared memory)") from None
        self.name = name
        size = len(self._mm)
        if size < HEADER_BYTES:
            self.close()
            raise ParameterError(f"shared memory {name!r} is not a feeler sample ring "
                                 f"({size} bytes, shorter than its header)")
        hdr = _header(self._mm)
        if int(hdr[_MAGIC]) != MAGIC or int(hdr[_DTYPE]) not in _DTYPE_OF_CODE:
            del hdr
            self.close()
            raise ParameterError(f"shared memory {name!r} is not a feeler sample ring")
        n_ch, cap = int(hdr[_CHANNELS]), int(hdr[_CAPACITY])
        need = HEADER_BYTES + n_ch * cap * _DTYPE_OF_CODE[int(hdr[_DTYPE])].itemsize
        if n_ch < 1 or cap < 2 or size < need:
            del hdr
            self.close()
            raise ParameterError(
                f"shared memory {name!r}: a ring of {n_ch} channel(s) × {cap} samples needs "
                f"{need} bytes, the segment has {size}")
        self._hdr = hdr
        self.n_channels = int(hdr[_CHANNELS])
        self.capacity = int(hdr[_CAPACITY])
        self.dtype = _DTYPE_OF_CODE[int(hdr[_DTYPE])]
        self.rate_hz = float(hdr[_RATE:_RATE + 1].view(np.float64)[0])
        self._data = _samples(self._mm, self.dtype, self.n_channels, self.capacity)
        if window is not None:
            self.check_window(window)
        self.overruns = self.lost_samples = self.torn_reads = 0
        self._last_latest = -1
        c = int(hdr[_COMMIT])
        self.cursor = c if start == "now" else max(0, c - self.capacity)

    # -- state -------------------------------------------------------------------------------

    def check_window(self, n: int) -> int:
        """``n`` if the ring can hold a window of ``n`` samples, else ParameterError."""
        n = check_int("window", n, low=1)
        if n > self.capacity:
            raise ParameterError(
                f"window of {n} samples does not fit ring {self.name!r} of capacity "
                f"{self.capacity}; make the ring larger than the window")
        return n

    @property
    def written(self) -> int:
        """Samples the writer has committed so far."""
        return int(self._hdr[_COMMIT])

    def writer_age_s(self) -> float:
        """Seconds since the writer last wrote or stamped the header."""
        return (time.monotonic_ns() - int(self._hdr[_HEARTBEAT_NS])) * 1e-9

    def writer_alive(self) -> bool:
        """False once the writer closed the ring or went quiet for ``stale_s``."""
        return not self._hdr[_CLOSED] and self.writer_age_s() < self.stale_s

    def _check_writer(self) -> None:
        if self._hdr[_CLOSED]:
            raise WriterGone(f"ring {self.name!r}: the writer closed it")
        age = self.writer_age_s()
        if age >= self.stale_s:
            raise WriterGone(
                f"ring {self.name!r}: no heartbeat from writer pid {int(self._hdr[_PID])} "
                f"for {age:.2f} s (stale after {self.stale_s:g} s)")

    # -- copies ------------------------------------------------------------------------------

    def _copy(self, a: int, b: int) -> np.ndarray:
        cap = self.capacity
        i, n = a % cap, b - a
        first = min(cap - i, n)
        out = np.empty((self.n_channels, n), dtype=self.dtype)
        out[:, :first] = self._data[:, i:i + first]
        if first < n:
            out[:, first:] = self._data[:, :n - first]
        return out

    def latest(self, n: int, *, retries: int = 8) -> Chunk | None:
        """The newest ``n`` samples, or None while fewer than ``n`` have been written.

        Raises
        ------
        WriterGone
            Nothing new since the previous call and the writer is dead or closed.
        TornReadError
            The writer overtook all ``retries + 1`` copies.
        """
        n = self.check_window(n)
        hdr = self._hdr
        for _ in range(retries + 1):
            t = int(hdr[_COMMIT_NS])
            c = int(hdr[_COMMIT])
            if c < n:
                self._check_writer()
                return None
            out = self._copy(c - n, c)
            if c - n >= int(hdr[_CLAIM]) - self.capacity:
                if c == self._last_latest:
                    self._check_writer()
                self._last_latest = c
                return Chunk(out, c - n, 0, t)
            self.torn_reads += 1
        raise TornReadError(
            f"ring {self.name!r}: the writer overtook {retries + 1} copies of the latest {n} "
            f"samples (capacity {self.capacity}); make the ring larger")

    def read_new(self, max_n: int | None = None, *, retries: int = 8) -> Chunk:
        """Everything written since the cursor (at most ``max_n``, oldest first).

        Samples overwritten before they could be copied are counted in :attr:`Chunk.lost` (and
        the reader's :attr:`overruns` / :attr:`lost_samples`), and the cursor skips them.
        Returns an empty chunk when nothing is new.

        Raises
        ------
        WriterGone
            Nothing new and the writer is dead or closed.
        TornReadError
            The writer overtook all ``retries + 1`` copies (what was lost is counted).
        """
        hdr = self._hdr
        lost = 0
        for _ in range(retries + 1):
            t = int(hdr[_COMMIT_NS])
            c = int(hdr[_COMMIT])
            a = self.cursor
            oldest = c - self.capacity
            if a < oldest:  # fell behind before we even looked
                lost += oldest - a
                a = oldest
            b = c if max_n is None else min(c, a + max_n)
            if b == a:
                if lost == 0:
                    self._check_writer()
                break
            out = self._copy(a, b)
            claim = int(hdr[_CLAIM])
            if a >= claim - self.capacity:
                self.cursor = b
                self._account(lost)
                return Chunk(out, a, lost, t)
            self.torn_reads += 1
            lost += claim - self.capacity - a  # overwritten while we copied
            self.cursor = claim - self.capacity
        else:
            self._account(lost)
            raise TornReadError(
                f"ring {self.name!r}: the writer overtook {retries + 1} copies since the "
                f"cursor ({lost} samples lost); the reader is too slow for capacity "
                f"{self.capacity}")
        self.cursor = a
        self._account(lost)
        return Chunk(np.empty((self.n_channels, 0), self.dtype), a, lost, t)

    def read_range(self, start: int, end: int) -> Chunk | None:
        """Samples ``[start, end)`` if the ring still holds them intact, else None (not yet
        written, or overwritten); :class:`WriterGone` if they never will be."""
        hdr = self._hdr
        t = int(hdr[_COMMIT_NS])
        c = int(hdr[_COMMIT])
        if end > c:
            self._check_writer()
            return None
        if start < c - self.capacity:
            return None
        out = self._copy(start, end)
        if start < int(hdr[_CLAIM]) - self.capacity:
            self.torn_reads += 1
            return None
        return Chunk(out, start, 0, t)

    def _account(self, lost: int) -> None:
        if lost:
            self.overruns += 1
            self.lost_samples += lost
            logger.debug("ring %s: reader lost %d samples", self.name, lost)

    def close(self) -> None:
        """Detach (never unlinks: the segment belongs to its writer)."""
        mm, self._mm = self._mm, None
        if mm is None:
            return
        self.__dict__.pop("_hdr", None)
        self.__dict__.pop("_data", None)
        with contextlib.suppress(BufferError):
            mm.close()

    def __enter__(self) -> RingReader:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

