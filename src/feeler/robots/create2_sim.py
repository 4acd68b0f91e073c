"""A simulated iRobot Create 2 that speaks the Open Interface on a pseudo-terminal.

:class:`SimulatedCreate2` opens a pseudo-terminal (:func:`os.openpty`); any serial client,
:class:`~feeler.robots.serial_driver.Create2Driver` included, opens :attr:`~SimulatedCreate2.port`
(the slave's path) as it would open ``/dev/ttyUSB0``. A thread reads the commands the client
writes (Start, Safe, Full, Drive, Drive Direct, Sensors, Query List, Stream, Pause/Resume
Stream, Stop; other opcodes are skipped with their data bytes), moves a body by exact
differential-drive kinematics (:func:`feeler.body.diff_drive_step_scalar`),
integrates the wheel encoder counts (16-bit, wrapping) and sends a stream frame every 15 ms of
simulated time. As on the robot, wheels move only in Safe or Full mode, and in Safe mode a
wheel drop stops them and returns the OI to Passive.

It can corrupt the frames it sends — one byte garbled, the frame truncated, a span of it sent
twice — at random with seeded rates (:class:`FaultRates`) or on demand (:meth:`inject`), and
it records every frame (values, bytes on the wire, fault) so a test can compare what a
receiver decoded with what was sent.

:class:`SimulatedCreate2Process` runs the same simulator in a separate process
(``python -m feeler.robots._sim_main``, its own module so that running it does not
re-execute this one) and cleans it up on exit.
"""

from __future__ import annotations

import collections
import logging
import math
import os
import select
import subprocess
import sys
import threading
import time
import tty
from dataclasses import dataclass

import numpy as np

from feeler._validation import check_real
from feeler.body import diff_drive_step_scalar
from feeler.errors import FeelerError, ParameterError
from feeler.robots import create2 as oi

__all__ = [
    "FAULT_KINDS", "DriveRecord", "FaultRates", "SentFrame", "SimulatedCreate2", "SimulatedCreate2Process",
    "corrupt",
]

log = logging.getLogger(__name__)

FAULT_KINDS = ("garble", "truncate", "duplicate")
_MODES = {"off": 0, "passive": 1, "safe": 2, "full": 3}
# data bytes after the opcode, for the fixed-length commands of the OI
_DATA_BYTES = {
    7: 0, 128: 0, 129: 1, 131: 0, 132: 0, 133: 0, 134: 0, 135: 0, 136: 0, 137: 4, 138: 1,
    139: 3, 141: 1, 142: 1, 143: 0, 144: 3, 145: 4, 146: 4, 150: 1, 162: 2, 163: 4, 164: 4,
    165: 1, 167: 15, 168: 3, 173: 0,
}


@dataclass(frozen=True)
class FaultRates:
    """Probabilities, per frame, that the simulated robot corrupts it (at most one fault each).

    Attributes
    ----------
    garble : float
        One byte replaced by a different value.
    truncate : float
        The frame cut short (its last 1 … n−1 bytes lost).
    duplicate : float
        A span of the frame's bytes sent twice in a row (sometimes the whole frame).
    """

    garble: float = 0.0
    truncate: float = 0.0
    duplicate: float = 0.0

    def __post_init__(self) -> None:
        for kind in FAULT_KINDS:
            object.__setattr__(self, kind, check_real(kind, getattr(self, kind), low=0, high=1))
        if self.garble + self.truncate + self.duplicate > 1:
            raise ParameterError(
                f"fault rates must sum to <= 1, got {self.garble + self.truncate + self.duplicate:g}"
            )


@dataclass(frozen=True)
class SentFrame:
    """One stream frame the simulated robot produced.

    Attributes
    ----------
    time_s : float
        Simulated time at which it was sent, s.
    values : dict
        Packet id → value, as encoded in the intact frame.
    wire : bytes
        The bytes written to the port (the intact frame unless ``fault`` is set).
    fault : str or None
        ``"garble"``, ``"truncate"``, ``"duplicate"`` or None.
    """

    time_s: float
    values: dict[int, int]
    wire: bytes
    fault: str | None = None


@dataclass(frozen=True)
class DriveRecord:
    """One drive or stop command the simulated robot received.

    Attributes
    ----------
    time_s : float
        Simulated time of its arrival, s.
    wall_s : float
        Wall-clock time of its arrival (``time.time()``), s: what another process can
        compare with its own clock.
    wheels_mm_s : tuple of int
        Left and right wheel speeds after it, mm/s (``(0, 0)``: standing still).
    pose : tuple of float
        The body's pose ``(x_m, y_m, theta_rad)`` when it arrived.
    """

    time_s: float
    wall_s: float
    wheels_mm_s: tuple[int, int]
    pose: tuple[float, float, float]


def corrupt(frame: bytes, kind: str, rng: np.random.Generator) -> bytes:
    """``frame`` with one fault of ``kind`` (see :class:`FaultRates`) drawn from ``rng``."""
    n = len(frame)
    if kind == "garble":
        i = int(rng.integers(n))
        out = bytearray(frame)
        out[i] = (out[i] + int(rng.integers(1, 256))) & 0xFF
        return bytes(out)
    if kind == "truncate":
        return frame[: int(rng.integers(1, n))]
    if kind == "duplicate":
        a = int(rng.integers(n))
        b = int(rng.integers(a + 1, n + 1))
        return frame[:b] + frame[a:b] + frame[b:]
    raise ParameterError(f"unknown fault kind {kind!r}; valid: {', '.join(FAULT_KINDS)}")


class SimulatedCreate2:
    """A Create 2 on a pseudo-terminal, run by a background thread (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator, optional
        Draws the faults; ``numpy.random.default_rng(0)`` when omitted.
    faults : FaultRates
        Random corruption of the frames sent (none by default).
    period_s : float
        Stream period, s of simulated time (the OI's 15 ms).
    speedup : float
        Simulated seconds per wall-clock second: 1 runs in real time; 4 sends a frame every
        3.75 ms, each covering 15 ms of motion (for tests that would otherwise wait).
    pose : (x_m, y_m, theta_rad)
        Starting pose of the simulated body.
    encoder_counts : (int, int)
        Starting left and right encoder counts (to start near a wrap-around, say).
    max_records : int
        Frames and commands kept for :meth:`sent_frames` and :meth:`commands`.

    Examples
    --------
    >>> with SimulatedCreate2() as robot:
    ...     robot.port.startswith("/dev/")
    True
    """

    def __init__(
        self,
        *,
        rng: np.random.Generator | None = None,
        faults: FaultRates | None = None,
        period_s: float = oi.STREAM_PERIOD_S,
        speedup: float = 1.0,
        pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
        encoder_counts: tuple[int, int] = (0, 0),
        max_records: int = 100_000,
    ) -> None:
        self.period_s = check_real("period_s", period_s, low=0, low_open=True)
        self.speedup = check_real("speedup", speedup, low=0, low_open=True)
        self.faults = faults if faults is not None else FaultRates()
        if not isinstance(self.faults, FaultRates):
            raise ParameterError(f"faults must be a FaultRates, got {faults!r}")
        self._rng = rng if rng is not None else np.random.default_rng(0)
        self._lock = threading.Lock()
        self._pose = tuple(float(v) for v in pose)
        self._counts = [float(encoder_counts[0]), float(encoder_counts[1])]
        self._wheels_mm_s = [0, 0]  # left, right (the last command)
        self._requested = {39: 0, 40: 0, 41: 0, 42: 0}
        self._distance_mm = 0.0
        self._angle_deg = 0.0
        self._bumps = 0
        self._mode = "off"
        self._stream_ids: tuple[int, ...] = ()
        self._paused = False
        self._pending_faults: collections.deque[str] = collections.deque()
        self._frames: collections.deque[SentFrame] = collections.deque(maxlen=max_records)
        self._commands: collections.deque[tuple[float, bytes]] = collections.deque(
            maxlen=max_records
        )
        self._drives: collections.deque[DriveRecord] = collections.deque(maxlen=max_records)
        self._inbox = bytearray()
        self.time_s = 0.0
        self.ticks = 0
        self.unknown_bytes = 0
        self.overflow_bytes = 0
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)  # no echo, no line editing: bytes pass unchanged
        os.set_blocking(self._master, False)
        self.port = os.ttyname(self._slave)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="create2-sim", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ inspection

    def pose(self) -> np.ndarray:
        """True pose of the simulated body, ``[x_m, y_m, theta_rad]``."""
        with self._lock:
            return np.array(self._pose)

    @property
    def mode(self) -> str:
        """OI mode: ``"off"``, ``"passive"``, ``"safe"`` or ``"full"``."""
        return self._mode

    def encoder_counts(self) -> tuple[int, int]:
        """Left and right encoder counts as the robot reports them (signed 16-bit)."""
        with self._lock:
            return tuple(oi.wrap_int16(round(c)) for c in self._counts)

    def sent_frames(self) -> list[SentFrame]:
        """Every stream frame sent so far (up to ``max_records``), oldest first."""
        with self._lock:
            return list(self._frames)

    def commands(self) -> list[tuple[float, bytes]]:
        """``(time_s, command bytes)`` of every complete command received, oldest first."""
        with self._lock:
            return list(self._commands)

    @property
    def wheels_mm_s(self) -> tuple[int, int]:
        """Left and right wheel speeds now, mm/s (the last drive command, clipped)."""
        with self._lock:
            return (self._wheels_mm_s[0], self._wheels_mm_s[1])

    def drives(self) -> list[DriveRecord]:
        """Every drive or stop command received (up to ``max_records``), oldest first: when
        (simulated and wall clock), the wheel speeds it left and the pose it found."""
        with self._lock:
            return list(self._drives)

    # ------------------------------------------------------------------ control

    def set_contacts(
        self, *, bump_left: bool = False, bump_right: bool = False,
        wheel_drop_left: bool = False, wheel_drop_right: bool = False,
    ) -> None:
        """Press bumpers or drop wheels (packet 7) until called again."""
        with self._lock:
            self._bumps = (bump_right * 1 | bump_left * 2 | wheel_drop_right * 4
                           | wheel_drop_left * 8)

    def inject(self, kind: str, count: int = 1) -> None:
        """Corrupt the next ``count`` frames with faults of ``kind`` (see :class:`FaultRates`)."""
        if kind not in FAULT_KINDS:
            raise ParameterError(f"unknown fault kind {kind!r}; valid: {', '.join(FAULT_KINDS)}")
        with self._lock:
            self._pending_faults.extend([kind] * int(count))

    def close(self) -> None:
        """Stop the thread and close the pseudo-terminal (the port disappears)."""
        if self._stop.is_set():
            return
        self._stop.set()
        self._thread.join(timeout=5.0)
        for fd in (self._master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass

    def __enter__(self) -> SimulatedCreate2:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ the loop

    def _run(self) -> None:
        wall_period = self.period_s / self.speedup
        next_tick = time.monotonic() + wall_period
        while not self._stop.is_set():
            timeout = max(0.0, next_tick - time.monotonic())
            ready, _, _ = select.select([self._master], [], [], min(timeout, 0.05))
            if ready:
                try:
                    data = os.read(self._master, 4096)
                except (BlockingIOError, InterruptedError):
                    data = b""
                except OSError:  # no client has the port open any more
                    data = b""
                if data:
                    self._receive(data)
            now = time.monotonic()
            behind = 0
            while now >= next_tick and behind < 20:
                self._tick()
                next_tick += wall_period
                behind += 1
            if now >= next_tick:  # far behind (a loaded machine): drop the backlog
                next_tick = now + wall_period

    def _receive(self, data: bytes) -> None:
        self._inbox += data
        buf = self._inbox
        while buf:
            op = buf[0]
            if op in (oi.Opcode.STREAM, oi.Opcode.QUERY_LIST):
                need = 2 + buf[1] if len(buf) > 1 else 2
            elif op == 140:  # Song: number, length, then two bytes per note
                need = 3 + 2 * buf[2] if len(buf) > 2 else 3
            elif op in _DATA_BYTES:
                need = 1 + _DATA_BYTES[op]
            else:
                self.unknown_bytes += 1
                del buf[0]
                continue
            if len(buf) < need:
                return
            command = bytes(buf[:need])
            del buf[:need]
            self._execute(command)

    def _execute(self, cmd: bytes) -> None:
        op, reply = cmd[0], b""
        with self._lock:
            self._commands.append((self.time_s, cmd))
            moving = self._mode in ("safe", "full")
            if op == oi.Opcode.START:
                self._mode = "passive" if self._mode == "off" else self._mode
            elif op in (oi.Opcode.SAFE, oi.Opcode.FULL) and self._mode != "off":
                self._mode = "safe" if op == oi.Opcode.SAFE else "full"
            elif op in (oi.Opcode.STOP, 7):  # Stop, Reset
                self._mode, self._stream_ids, self._wheels_mm_s = "off", (), [0, 0]
            elif op == oi.Opcode.DRIVE_DIRECT and moving:
                right = int.from_bytes(cmd[1:3], "big", signed=True)
                left = int.from_bytes(cmd[3:5], "big", signed=True)
                self._set_wheels(left, right)
                self._requested.update({41: right, 42: left})
            elif op == oi.Opcode.DRIVE and moving:
                velocity = int.from_bytes(cmd[1:3], "big", signed=True)
                radius = int.from_bytes(cmd[1 + 2:5], "big", signed=False)
                self._drive(velocity, radius)
                self._requested.update({39: velocity, 40: oi.wrap_int16(radius)})
            elif op in (oi.Opcode.SENSORS, oi.Opcode.QUERY_LIST) and self._mode != "off":
                ids = [cmd[1]] if op == oi.Opcode.SENSORS else list(cmd[2:])
                if all(i in oi.PACKETS for i in ids):
                    reply = oi.encode_values(ids, self._values(ids))
            elif op == oi.Opcode.STREAM and self._mode != "off":
                ids = tuple(cmd[2:])
                if all(i in oi.PACKETS for i in ids):
                    self._stream_ids, self._paused = ids, False
            elif op == oi.Opcode.PAUSE_RESUME_STREAM:
                self._paused = cmd[1] == 0
            if op in (oi.Opcode.DRIVE_DIRECT, oi.Opcode.DRIVE, oi.Opcode.STOP, 7):
                self._drives.append(DriveRecord(self.time_s, time.time(),
                                                tuple(self._wheels_mm_s), self._pose))
        if reply:
            self._write(reply)

    def _set_wheels(self, left: int, right: int) -> None:
        clip = oi.MAX_WHEEL_SPEED_MM_S
        self._wheels_mm_s = [max(-clip, min(clip, left)), max(-clip, min(clip, right))]

    def _drive(self, velocity: int, radius: int) -> None:
        half = 500.0 * oi.WHEEL_BASE_M  # b / 2 in mm
        if radius in (0x8000, 0x7FFF):
            self._set_wheels(velocity, velocity)
        elif radius in (1, 0xFFFF):  # spin in place, CCW (1) or CW (-1)
            sign = 1 if radius == 1 else -1
            self._set_wheels(-sign * velocity, sign * velocity)
        else:
            r = oi.wrap_int16(radius)
            self._set_wheels(round(velocity * (r - half) / r), round(velocity * (r + half) / r))

    def _values(self, ids) -> dict[int, int]:
        counts = [oi.wrap_int16(round(c)) for c in self._counts]
        values = {
            7: self._bumps, 21: 0, 22: 16000, 23: -400, 24: 25, 25: 2500, 26: 3000,
            35: _MODES[self._mode], 38: len(self._stream_ids), 43: counts[0], 44: counts[1],
            19: oi.wrap_int16(round(self._distance_mm)), 20: oi.wrap_int16(round(self._angle_deg)),
            **self._requested,
        }
        if 19 in ids:
            self._distance_mm = 0.0
        if 20 in ids:
            self._angle_deg = 0.0
        return {i: values.get(i, 0) for i in ids}

    def _tick(self) -> None:
        dt = self.period_s
        frame = None
        with self._lock:
            if self._mode == "safe" and self._bumps & 0b1100:
                self._mode, self._wheels_mm_s = "passive", [0, 0]
            moving = self._mode in ("safe", "full")
            left, right = (v / 1000.0 for v in self._wheels_mm_s) if moving else (0.0, 0.0)
            v = 0.5 * (left + right)
            w = (right - left) / oi.WHEEL_BASE_M
            self._pose = diff_drive_step_scalar(*self._pose, v, w, dt)
            k = oi.metres_per_count()
            self._counts[0] += left * dt / k
            self._counts[1] += right * dt / k
            self._distance_mm += 1000.0 * v * dt
            self._angle_deg += math.degrees(w * dt)
            self.time_s += dt
            self.ticks += 1
            if self._stream_ids and not self._paused and self._mode != "off":
                values = self._values(self._stream_ids)
                frame = oi.encode_stream_frame(self._stream_ids, values)
                fault = self._pending_faults.popleft() if self._pending_faults else self._draw()
                wire = corrupt(frame, fault, self._rng) if fault else frame
                self._frames.append(SentFrame(self.time_s, values, wire, fault))
        if frame is not None:
            self._write(wire)

    def _draw(self) -> str | None:
        f = self.faults
        if f.garble + f.truncate + f.duplicate == 0:
            return None
        u = self._rng.random()
        for kind, p in zip(FAULT_KINDS, (f.garble, f.truncate, f.duplicate), strict=True):
            if u < p:
                return kind
            u -= p
        return None

    def _write(self, data: bytes) -> None:
        try:
            n = os.write(self._master, data)
        except (BlockingIOError, OSError):
            n = 0
        if n < len(data):  # nobody reads: the bytes are lost, as on a serial line
            self.overflow_bytes += len(data) - n


# ---------------------------------------------------------------------- separate process


class SimulatedCreate2Process:
    """A :class:`SimulatedCreate2` in its own process, stopped and reaped on :meth:`close`.

    The child exits when its standard input closes, so it also goes away if this process
    dies; it runs in its own session, so a Ctrl-C in the terminal reaches only its owner.
    Use it as a context manager; :attr:`port` is the pseudo-terminal to open.

    Parameters
    ----------
    seed : int
        Seed of the child's fault generator.
    speedup : float
        Simulated seconds per wall-clock second (see :class:`SimulatedCreate2`).
    faults : FaultRates, optional
        Random corruption of the frames sent.
    record : path, optional
        Where the child writes its JSON summary on exit (see
        :func:`feeler.robots._sim_main.main`).
    start_timeout_s : float
        How long to wait for the child to report its port, s.
    """

    def __init__(
        self, *, seed: int = 0, speedup: float = 1.0, faults: FaultRates | None = None,
        record=None,
        start_timeout_s: float = 30.0,
    ) -> None:
        f = faults if faults is not None else FaultRates()
        cmd = [sys.executable, "-m", "feeler.robots._sim_main", "--seed", str(int(seed)),
               "--garble", repr(f.garble), "--truncate", repr(f.truncate),
               "--duplicate", repr(f.duplicate),
               "--speedup", repr(check_real("speedup", speedup, low=0, low_open=True))]
        if record is not None:
            cmd += ["--record", os.fspath(record)]
        # its own session: a Ctrl-C in the terminal stops the owner, which then closes the
        # simulator in order (a simulator that vanished first would fail the owner's port)
        self.process = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        start_new_session=True)
        ready, _, _ = select.select([self.process.stdout], [], [], start_timeout_s)
        line = self.process.stdout.readline().decode().strip() if ready else ""
        if not line:
            self.close()
            raise FeelerError(f"simulated Create 2 did not start within {start_timeout_s:g} s")
        self.port = line

    @property
    def pid(self) -> int:
        """Process id of the child."""
        return self.process.pid

    def close(self, timeout_s: float = 5.0) -> int:
        """Stop the child (stdin closed, then SIGTERM, then SIGKILL) and return its exit code."""
        p = self.process
        if p.stdin and not p.stdin.closed:
            p.stdin.close()
        try:
            p.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            p.terminate()
            try:
                p.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        if p.stdout and not p.stdout.closed:
            p.stdout.close()
        return p.returncode

    def __enter__(self) -> SimulatedCreate2Process:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
