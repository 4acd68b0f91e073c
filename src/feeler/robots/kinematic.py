"""A robot without hardware: exact differential-drive kinematics on a clock.

:class:`KinematicRobot` follows its wheel commands exactly (no slip, no noise), advancing its
pose whenever it is asked, by the time elapsed on its clock since the last command or
reading. With the default :func:`time.monotonic` it moves in real time; a test passes its own
clock.

>>> t = [0.0]
>>> robot = KinematicRobot(clock=lambda: t[0])
>>> _ = robot.drive(0.2, 0.0)
>>> t[0] = 2.0
>>> odo = robot.odometry()
>>> round(odo.dx_m, 12), odo.pose.round(12).tolist()
(0.4, [0.4, 0.0, 0.0])
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from feeler._validation import check_real
from feeler.body import diff_drive_step_scalar, wrap_angle
from feeler.robots.base import Contacts, Odometry, Robot, compose_motion, twist_from_wheels

__all__ = ["KinematicRobot"]


class KinematicRobot(Robot):
    """A differential-drive robot moved by :func:`feeler.body.diff_drive_step_scalar`.

    Parameters
    ----------
    wheel_base_m : float
        Distance between the wheels, m (a Create 2's 0.235 by default).
    max_wheel_speed_mps : float
        Wheel speed limit, m/s.
    pose : (x_m, y_m, theta_rad)
        Starting pose.
    clock : callable
        Returns the time, s; :func:`time.monotonic` by default.
    """

    def __init__(
        self,
        *,
        wheel_base_m: float = 0.235,
        max_wheel_speed_mps: float = 0.5,
        pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.wheel_base_m = check_real("wheel_base_m", wheel_base_m, low=0, low_open=True)
        self.max_wheel_speed_mps = check_real(
            "max_wheel_speed_mps", max_wheel_speed_mps, low=0, low_open=True
        )
        self._clock = clock
        self._lock = threading.Lock()
        self._t = clock()
        self._pose = tuple(float(v) for v in pose)
        self._pending = (0.0, 0.0, 0.0)
        self._wheels = (0.0, 0.0)
        self._contacts = Contacts()
        self.closed = False

    def _advance(self) -> None:
        now = self._clock()
        dt = now - self._t
        self._t = now
        if dt <= 0 or self._wheels == (0.0, 0.0):
            return
        v, w = twist_from_wheels(*self._wheels, self.wheel_base_m)
        inc = diff_drive_step_scalar(0.0, 0.0, 0.0, v, w, dt)
        inc = (inc[0], inc[1], w * dt)
        self._pending = compose_motion(self._pending, inc)
        self._pose = compose_motion(self._pose, inc)

    def drive_wheels(self, left_mps: float, right_mps: float) -> None:
        """Set the wheel speeds, m/s; the pose integrates the previous ones up to now."""
        left = self._check_wheel("left_mps", left_mps)
        right = self._check_wheel("right_mps", right_mps)
        with self._lock:
            self._advance()
            self._wheels = (left, right)

    def odometry(self) -> Odometry:
        """The exact motion since the previous call and the pose."""
        with self._lock:
            self._advance()
            inc, self._pending = self._pending, (0.0, 0.0, 0.0)
            x, y, th = self._pose
        return Odometry(*inc, pose=np.array([x, y, wrap_angle(th)]))

    def set_contacts(self, contacts: Contacts) -> None:
        """What :meth:`contacts` reports from now on."""
        self._contacts = contacts

    def contacts(self) -> Contacts:
        """The contacts last set with :meth:`set_contacts` (none by default)."""
        return self._contacts

    def close(self) -> None:
        """Stop the wheels."""
        if not self.closed:
            self.drive_wheels(0.0, 0.0)
            self.closed = True
