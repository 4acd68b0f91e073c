"""An iRobot Create 2 driven over a serial port (``pyserial``), behind the :class:`Robot` interface.

:class:`Create2Driver` opens the port at 115200 baud, sends Start and Safe (or Full), and asks
for a stream of the sensor packets it needs: bumps and wheel drops (7), OI mode (35), battery
voltage, charge and capacity (22, 25, 26) and the wheel encoder counts (43, 44). A reader
thread feeds the bytes to a :class:`~feeler.robots.create2.StreamParser`; every accepted
frame updates the contact readings and, through
:class:`~feeler.robots.create2.EncoderOdometry`, the odometry. :meth:`Create2Driver.close`
stops the wheels, pauses the stream, sends Stop, joins the thread and closes the port.

A :class:`~feeler.robots.watchdog.DriveWatchdog` (``watchdog_s``, 0.5 s by default) commands
zero wheel speeds when no drive command or :meth:`Create2Driver.heartbeat` came for that long;
:meth:`Create2Driver.check` raises once the reader thread failed (the port, or an
``on_frame`` callback that raised) or the robot stopped streaming for ``silent_s``.

>>> from feeler.robots.create2_sim import SimulatedCreate2
>>> with SimulatedCreate2() as sim, Create2Driver(sim.port) as robot:
...     robot.wait_for_frames(2, timeout_s=5.0)
True
"""

from __future__ import annotations

import collections
import contextlib
import logging
import threading
import time
from collections.abc import Callable, Sequence

import numpy as np
import serial

from feeler._validation import check_choice, check_int, check_real
from feeler.body import wrap_angle
from feeler.errors import FeelerError, ParameterError
from feeler.robots import create2 as oi
from feeler.robots.base import Contacts, Odometry, Robot, compose_motion
from feeler.robots.watchdog import DEFAULT_WATCHDOG_S, DriveWatchdog

__all__ = ["DEFAULT_PACKETS", "Create2Driver"]

log = logging.getLogger(__name__)

DEFAULT_PACKETS = (7, 35, 22, 25, 26, 43, 44)
"""Bumps/wheel drops, OI mode, voltage, charge, capacity, left and right encoder counts."""


class Create2Driver(Robot):
    """A Create 2 over a serial port; opens, starts and streams on construction.

    Parameters
    ----------
    port : str
        Serial device (``/dev/ttyUSB0``) or any URL :func:`serial.serial_for_url` accepts.
    mode : {"safe", "full"}
        OI mode to drive in (Safe stops the wheels on a wheel drop).
    packet_ids : sequence of int
        Packets to stream; must include 43 and 44 (odometry) and 7 (contacts).
    baudrate : int
        The OI's 115200 unless the robot was switched.
    read_timeout_s : float
        Longest a read blocks; bounds how long :meth:`close` waits for the reader thread.
    command_gap_s : float
        Pause after Start and after the mode command (the robot needs a moment).
    confirm : bool
        Accept a frame only once the next frame's header follows it (see
        :class:`~feeler.robots.create2.StreamParser`): no rogue readings from checksum
        collisions, at the price of one stream period (15 ms) of delay.
    keep_frames : int
        How many decoded frames to keep for :meth:`received_frames` (0: none).
    on_frame : callable, optional
        Called from the reader thread with each frame's ``{packet id: value}``. If it
        raises, the reader stops, the wheels are stopped and :attr:`error` holds the
        exception.
    watchdog_s : float or None, default=0.5
        Stop the wheels when no drive command or :meth:`heartbeat` came for this long
        (None: no watchdog, the robot keeps its last command, as the OI does).
    silent_s : float, default=1.0
        :meth:`check` fails once no stream frame arrived for this long.

    Attributes
    ----------
    wheel_base_m, max_wheel_speed_mps : float
        235 mm and 0.5 m/s (the OI's limits).
    parser : StreamParser
        Its counters (``frames``, ``bad_checksums``, ``resyncs``, ...) are also in :meth:`stats`.
    error : BaseException or None
        Why the reader thread stopped, if the port or the ``on_frame`` callback failed.
    watchdog : DriveWatchdog or None

    Raises
    ------
    ParameterError
        If the port cannot be opened, or an argument is invalid.
    """

    wheel_base_m = oi.WHEEL_BASE_M
    max_wheel_speed_mps = oi.MAX_WHEEL_SPEED_MM_S / 1000.0

    def __init__(
        self,
        port: str,
        *,
        mode: str = "safe",
        packet_ids: Sequence[int] = DEFAULT_PACKETS,
        baudrate: int = oi.BAUD_RATE,
        read_timeout_s: float = 0.05,
        command_gap_s: float = 0.02,
        confirm: bool = True,
        keep_frames: int = 0,
        on_frame: Callable[[dict[int, int]], None] | None = None,
        watchdog_s: float | None = DEFAULT_WATCHDOG_S,
        silent_s: float = 1.0,
    ) -> None:
        self.mode = check_choice("mode", mode, ("safe", "full"))
        ids = tuple(packet_ids)
        missing = {7, 43, 44} - set(ids)
        if missing:
            raise ParameterError(f"packet_ids must include 7, 43 and 44, missing {sorted(missing)}")
        self.parser = oi.StreamParser(ids, confirm=confirm)
        self.packet_ids = self.parser.packet_ids
        check_int("baudrate", baudrate, low=1)
        timeout = check_real("read_timeout_s", read_timeout_s, low=0, low_open=True)
        gap = check_real("command_gap_s", command_gap_s, low=0)
        self._on_frame = on_frame
        self.silent_s = check_real("silent_s", silent_s, low=0, low_open=True)
        if watchdog_s is not None:
            check_real("watchdog_s", watchdog_s, low=0, low_open=True)
        self.watchdog: DriveWatchdog | None = None
        self._opened_t = time.monotonic()
        self._odometry = oi.EncoderOdometry()
        self._lock = threading.Lock()
        self._new_frame = threading.Condition(self._lock)
        self._write_lock = threading.Lock()
        self._pending = (0.0, 0.0, 0.0)
        self._pose = (0.0, 0.0, 0.0)
        self._latest: dict[int, int] = {}
        self._last_frame_t: float | None = None
        self._kept: collections.deque[dict[int, int]] = collections.deque(
            maxlen=check_int("keep_frames", keep_frames, low=0)
        )
        self.error: BaseException | None = None
        self._closed = False
        self._stop = threading.Event()
        try:
            self._serial = serial.serial_for_url(
                port, baudrate=baudrate, timeout=timeout, write_timeout=1.0
            )
        except (serial.SerialException, OSError, ValueError) as exc:
            raise ParameterError(f"port {port!r} cannot be opened as a serial port: {exc}") from exc
        try:
            self._serial.reset_input_buffer()
            self._send(oi.encode_start())
            time.sleep(gap)
            self._send(oi.encode_safe() if self.mode == "safe" else oi.encode_full())
            time.sleep(gap)
            self._send(oi.encode_stream(self.packet_ids))
        except BaseException:
            self._serial.close()
            raise
        self.port = port
        if watchdog_s is not None:
            self.watchdog = DriveWatchdog(self._send_stop_wheels, watchdog_s,
                                          name=f"create2 on {port}")
        self._thread = threading.Thread(target=self._read_loop, name="create2-reader",
                                        daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ commands

    def _send(self, data: bytes) -> None:
        with self._write_lock:
            self._serial.write(data)

    def _send_stop_wheels(self) -> None:
        self._send(oi.encode_drive_direct(0, 0))

    def drive_wheels(self, left_mps: float, right_mps: float) -> None:
        """Drive Direct with these wheel speeds, m/s (within ±0.5 m/s), rounded to mm/s."""
        left = self._check_wheel("left_mps", left_mps)
        right = self._check_wheel("right_mps", right_mps)
        mm = (round(1000 * left), round(1000 * right))
        cmd = oi.encode_drive_direct(*mm)
        if self.watchdog is None:
            self._send(cmd)
        else:
            self.watchdog.command(mm != (0, 0), lambda: self._send(cmd))

    def heartbeat(self) -> None:
        """Keep the current wheel speeds for another ``watchdog_s`` (the caller is alive)."""
        if self.watchdog is not None:
            self.watchdog.heartbeat()

    def check(self) -> None:
        """FeelerError if the robot can no longer be driven safely: the reader thread failed,
        or no stream frame came for ``silent_s`` (since the last frame, or since opening)."""
        if self.error is not None:
            raise FeelerError(f"robot on {self.port}: {type(self.error).__name__}: "
                              f"{self.error}")
        with self._lock:
            last = self._last_frame_t if self._last_frame_t is not None else self._opened_t
        quiet = time.monotonic() - last
        if quiet > self.silent_s:
            raise FeelerError(f"robot on {self.port} stopped answering: no stream frame for "
                              f"{quiet:.1f} s")

    # ------------------------------------------------------------------ readings

    def odometry(self) -> Odometry:
        """Motion since the previous call, from the encoder counts, and the integrated pose."""
        with self._lock:
            inc, self._pending = self._pending, (0.0, 0.0, 0.0)
            x, y, th = self._pose
        return Odometry(*inc, pose=np.array([x, y, wrap_angle(th)]))

    def contacts(self) -> Contacts:
        """Bumpers and wheel drops from the latest frame (all False before the first)."""
        with self._lock:
            flags = oi.decode_bumps_wheel_drops(self._latest.get(7, 0))
        return Contacts(**flags)

    def latest(self) -> dict[int, int]:
        """The latest frame's values, ``{packet id: value}`` (empty before the first)."""
        with self._lock:
            return dict(self._latest)

    def received_frames(self) -> list[dict[int, int]]:
        """The last ``keep_frames`` frames decoded, oldest first."""
        with self._lock:
            return list(self._kept)

    def stats(self) -> dict[str, float | int | None]:
        """Parser counters (``frames``, ``bad_checksums``, ``resyncs``, ``skipped_bytes``) and
        ``last_frame_age_s`` (None before the first frame)."""
        with self._lock:
            p = self.parser
            age = None if self._last_frame_t is None else time.monotonic() - self._last_frame_t
            return {"frames": p.frames, "bad_checksums": p.bad_checksums, "resyncs": p.resyncs,
                    "skipped_bytes": p.skipped_bytes, "unconfirmed": p.unconfirmed,
                    "last_frame_age_s": age}

    def wait_for_frames(self, n: int, timeout_s: float = 1.0) -> bool:
        """Block until ``n`` more frames have been decoded; False on timeout or a dead reader."""
        deadline = time.monotonic() + check_real("timeout_s", timeout_s, low=0)
        with self._new_frame:
            target = self.parser.frames + check_int("n", n, low=0)
            while self.parser.frames < target:
                left = deadline - time.monotonic()
                if left <= 0 or not self._thread.is_alive():
                    return False
                self._new_frame.wait(min(left, 0.1))
        return True

    # ------------------------------------------------------------------ reader thread

    def _read_loop(self) -> None:
        ser = self._serial
        while not self._stop.is_set():
            try:
                data = ser.read(max(1, ser.in_waiting))
            except (serial.SerialException, OSError, TypeError) as exc:
                if not self._stop.is_set():
                    self.error = exc
                    log.error("create2 serial read failed on %s: %s", ser.port, exc)
                break
            if not data:
                continue
            frames = self.parser.feed(data)
            if not frames:
                continue
            with self._new_frame:
                for values in frames:
                    self._apply(values)
                self._new_frame.notify_all()
            if self._on_frame is not None:
                try:
                    for values in frames:
                        self._on_frame(values)
                except Exception as exc:
                    self.error = exc
                    log.error("create2 on_frame callback failed on %s: %s: %s; the reader "
                              "stops and the wheels are stopped", ser.port,
                              type(exc).__name__, exc)
                    with contextlib.suppress(serial.SerialException, OSError):
                        self._send_stop_wheels()
                    break

    def _apply(self, values: dict[int, int]) -> None:
        inc = self._odometry.update(values[43], values[44])
        self._pending = compose_motion(self._pending, inc)
        self._pose = compose_motion(self._pose, inc)
        self._latest = values
        self._kept.append(values)
        self._last_frame_t = time.monotonic()
        if values.get(35) == 1 and self.mode == "safe" and 7 in values and values[7] & 0b1100:
            log.warning("create2 left Safe mode after a wheel drop; the wheels are stopped")

    # ------------------------------------------------------------------ shutdown

    def close(self) -> None:
        """Stop the wheels, pause the stream, send Stop, join the reader, close the port."""
        if self._closed:
            return
        self._closed = True
        if self.watchdog is not None:
            self.watchdog.close()
        try:
            for cmd in (oi.encode_drive_direct(0, 0), oi.encode_pause_resume_stream(False),
                        oi.encode_stop()):
                self._send(cmd)
            self._serial.flush()
        except (serial.SerialException, OSError) as exc:
            log.warning("create2 shutdown commands failed on %s: %s", self._serial.port, exc)
        self._stop.set()
        self._thread.join(timeout=max(1.0, 10 * (self._serial.timeout or 0.1)))
        self._serial.close()
