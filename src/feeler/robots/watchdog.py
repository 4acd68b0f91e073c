"""A drive watchdog: zero wheel speeds when the commands stop coming (a ``cmd_vel`` timeout).

A Create 2 keeps its last drive command for as long as nobody sends another, so a controller
that hangs, or a process that dies between two commands, would leave the robot driving. ROS 2
base drivers guard against this with a ``cmd_vel_timeout``; :class:`DriveWatchdog` is the
same: every drive command (or :meth:`DriveWatchdog.heartbeat`) re-arms a deadline
``timeout_s`` ahead, and a thread that sleeps until that deadline commands zero wheel speeds
when it passes with the wheels still turning, logs a warning and counts it
(:attr:`DriveWatchdog.stops`). Commands and the watchdog's stop are sent under one lock, so a
fresh command is never overtaken by a stale stop.

>>> import time
>>> sent = []
>>> dog = DriveWatchdog(lambda: sent.append("stop"), timeout_s=0.05)
>>> dog.command(True, lambda: sent.append("drive"))
>>> time.sleep(0.2)
>>> sent, dog.stops
(['drive', 'stop'], 1)
>>> dog.close()
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable

from feeler._validation import check_real

__all__ = ["DEFAULT_WATCHDOG_S", "DriveWatchdog"]

log = logging.getLogger(__name__)

DEFAULT_WATCHDOG_S = 0.5
"""Default deadline, s: a base that sends a command every 50 ms may miss nine in a row."""


class DriveWatchdog:
    """Call ``stop_wheels()`` when the wheels turn and no command came for ``timeout_s``.

    Parameters
    ----------
    stop_wheels : callable
        Sends zero wheel speeds (called from the watchdog's thread, under its lock).
    timeout_s : float, default=0.5
    name : str
        Named in the warning.

    Attributes
    ----------
    stops : int
        Times the watchdog stopped the wheels.
    """

    def __init__(self, stop_wheels: Callable[[], None], timeout_s: float = DEFAULT_WATCHDOG_S,
                 *, name: str = "robot") -> None:
        self.timeout_s = check_real("watchdog_s", timeout_s, low=0, low_open=True)
        self.name = name
        self.stops = 0
        self._stop_wheels = stop_wheels
        self._cond = threading.Condition()
        self._moving = False
        self._deadline = 0.0
        self._closed = False
        self._thread = threading.Thread(target=self._run, name="drive-watchdog", daemon=True)
        self._thread.start()

    def command(self, moving: bool, send: Callable[[], None]) -> None:
        """``send()`` a drive command (``moving``: non-zero wheel speeds) and re-arm."""
        with self._cond:
            send()
            self._moving = bool(moving)
            self._deadline = time.monotonic() + self.timeout_s
            self._cond.notify_all()

    def heartbeat(self) -> None:
        """The controller is alive: keep the current wheel speeds for another ``timeout_s``."""
        with self._cond:
            self._deadline = time.monotonic() + self.timeout_s
            self._cond.notify_all()

    def _run(self) -> None:
        with self._cond:
            while not self._closed:
                if not self._moving:
                    self._cond.wait(0.5)
                    continue
                left = self._deadline - time.monotonic()
                if left > 0:
                    self._cond.wait(left)
                    continue
                try:
                    self._stop_wheels()
                except Exception as exc:  # the port is gone: nothing more to do here
                    log.error("%s: the drive watchdog could not stop the wheels: %s",
                              self.name, exc)
                self._moving = False
                self.stops += 1
                log.warning("%s: no drive command for %.2f s; the watchdog stopped the wheels",
                            self.name, self.timeout_s)

    def close(self) -> None:
        """Stop the watchdog's thread (the owner stops the wheels itself)."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        self._thread.join(2.0)
