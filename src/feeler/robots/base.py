"""The interface every robot behind feeler offers: drive, stop, odometry, contact readings.

A :class:`Robot` is driven by a forward speed and a turn rate (or by its wheel speeds), and
reports two things: the motion since the caller last asked (:meth:`Robot.odometry`, an
:class:`Odometry` increment plus the integrated pose) and its bumper and wheel-drop switches
(:meth:`Robot.contacts`). It is a context manager; leaving the ``with`` block stops the
wheels and releases the port, thread or process behind it.

Motion increments ``(dx_m, dy_m, dtheta_rad)`` are expressed in the robot's frame at the
start of the increment (x forward, y left) and compose exactly in SE(2)
(:func:`feeler.body.compose_motion`, re-exported here with :func:`~feeler.body.wheel_speeds`
and :func:`~feeler.body.twist_from_wheels`), so a consumer that asks rarely gets the same
total as one that asks often.

>>> import math
>>> quarter = (1.0, 0.0, math.pi / 2)  # one metre ahead, then a left turn on the spot
>>> [round(v, 12) for v in compose_motion(quarter, quarter)]
[1.0, 1.0, 3.14159265359]
>>> [round(s, 12) for s in wheel_speeds(0.2, 1.0, 0.235)]
[0.0825, 0.3175]
"""

from __future__ import annotations

import abc
from dataclasses import dataclass, field

import numpy as np

from feeler._validation import check_real
from feeler.body import compose_motion, twist_from_wheels, wheel_speeds
from feeler.errors import ParameterError

__all__ = ["Contacts", "Odometry", "Robot", "compose_motion", "twist_from_wheels", "wheel_speeds"]


@dataclass(frozen=True)
class Odometry:
    """Motion since the previous :meth:`Robot.odometry` call, and the pose it leaves.

    Attributes
    ----------
    dx_m, dy_m : float
        Forward and leftward displacement in the robot's frame at the previous call, m.
    dtheta_rad : float
        Heading change, rad, counter-clockwise positive (not wrapped).
    pose : ndarray, shape (3,)
        ``[x_m, y_m, theta_rad]`` integrated since the robot was opened (θ wrapped).
    """

    dx_m: float
    dy_m: float
    dtheta_rad: float
    pose: np.ndarray = field(repr=False)

    @property
    def increment(self) -> tuple[float, float, float]:
        """``(dx_m, dy_m, dtheta_rad)``."""
        return self.dx_m, self.dy_m, self.dtheta_rad


@dataclass(frozen=True)
class Contacts:
    """The bumper and wheel-drop switches (OI packet 7 on a Create 2)."""

    bump_left: bool = False
    bump_right: bool = False
    wheel_drop_left: bool = False
    wheel_drop_right: bool = False

    @property
    def bumped(self) -> bool:
        """Either bumper pressed."""
        return self.bump_left or self.bump_right

    @property
    def wheel_dropped(self) -> bool:
        """Either wheel dropped (the robot is lifted or over an edge)."""
        return self.wheel_drop_left or self.wheel_drop_right


class Robot(abc.ABC):
    """A differential-drive robot: the contract simulated robots and drivers share.

    Subclasses implement :meth:`drive_wheels`, :meth:`odometry`, :meth:`contacts` and
    :meth:`close`; :meth:`drive` and :meth:`stop` are built on :meth:`drive_wheels`.

    Attributes
    ----------
    wheel_base_m : float
        Distance between the wheels, m.
    max_wheel_speed_mps : float
        The fastest a wheel may be driven, m/s.
    """

    wheel_base_m: float
    max_wheel_speed_mps: float

    @abc.abstractmethod
    def drive_wheels(self, left_mps: float, right_mps: float) -> None:
        """Set the wheel speeds, m/s (each within ``±max_wheel_speed_mps``)."""

    def drive(self, v_mps: float, omega_radps: float) -> tuple[float, float]:
        """Drive at forward speed ``v_mps`` and turn rate ``omega_radps`` (CCW positive).

        If a wheel would exceed ``max_wheel_speed_mps`` both wheel speeds are scaled down by
        the same factor, which keeps the path's curvature and slows the robot.

        Returns
        -------
        (left_mps, right_mps) : tuple of float
            The wheel speeds commanded.

        Raises
        ------
        ParameterError
            If ``v_mps`` or ``omega_radps`` is not a finite number.
        """
        v = check_real("v_mps", v_mps)
        w = check_real("omega_radps", omega_radps)
        left, right = wheel_speeds(v, w, self.wheel_base_m)
        peak = max(abs(left), abs(right))
        if peak > self.max_wheel_speed_mps:
            scale = self.max_wheel_speed_mps / peak
            left, right = left * scale, right * scale
        self.drive_wheels(left, right)
        return left, right

    def stop(self) -> None:
        """Stop both wheels."""
        self.drive_wheels(0.0, 0.0)

    def heartbeat(self) -> None:
        """Tell the robot's drive watchdog, if it has one, that its controller is alive
        (keep the wheel speeds for another deadline); nothing by default."""
        return None

    def check(self) -> None:
        """Raise :class:`~feeler.errors.FeelerError` if the robot can no longer be driven
        safely (a failed port, a silent robot); nothing by default."""
        return None

    @abc.abstractmethod
    def odometry(self) -> Odometry:
        """The motion since the previous call (zero on the first) and the integrated pose."""

    @abc.abstractmethod
    def contacts(self) -> Contacts:
        """The latest bumper and wheel-drop readings."""

    @abc.abstractmethod
    def close(self) -> None:
        """Stop the wheels and release everything the robot holds; calling twice is harmless."""

    def _check_wheel(self, name: str, value: float) -> float:
        limit = self.max_wheel_speed_mps
        v = check_real(name, value)
        if abs(v) > limit + 1e-9:
            raise ParameterError(f"{name} must be within ±{limit:g} m/s, got {value!r}")
        return v

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
