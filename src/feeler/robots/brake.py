"""A brake between a controller and its robot: once engaged, nothing sets the wheels moving.

A controller loop that learns of a failure from another thread (its parent died: the
lifeline) stops the wheels from that thread; but the loop itself may be half way through a
step and send one more drive command right after that stop. :class:`Brake` closes that race:
drive and stop commands pass through one lock, and once :meth:`Brake.engage` has run, every
later drive command is sent as a stop.
"""

from __future__ import annotations

import threading
from typing import Any

from feeler.robots.base import Robot

__all__ = ["Brake"]


class Brake:
    """The robot as a controller drives it, with a brake that another thread can engage.

    Parameters
    ----------
    robot : Robot
        The robot (its other methods and attributes pass through unchanged).

    Attributes
    ----------
    engaged : bool
        True once :meth:`engage` ran: every drive command since was sent as a stop.

    Examples
    --------
    >>> from feeler.robots import KinematicRobot
    >>> with KinematicRobot() as robot:
    ...     braked = Brake(robot)
    ...     braked.engage()
    ...     braked.drive(0.2, 0.0)
    (0.0, 0.0)
    """

    def __init__(self, robot: Robot) -> None:
        self._robot = robot
        self._lock = threading.Lock()
        self.engaged = False

    def drive(self, v_mps: float, omega_radps: float) -> tuple[float, float]:
        """:meth:`Robot.drive`, or a stop once the brake is engaged."""
        with self._lock:
            if self.engaged:
                self._robot.stop()
                return 0.0, 0.0
            return self._robot.drive(v_mps, omega_radps)

    def drive_wheels(self, left_mps: float, right_mps: float) -> None:
        """:meth:`Robot.drive_wheels`, or a stop once the brake is engaged."""
        with self._lock:
            if self.engaged:
                self._robot.stop()
            else:
                self._robot.drive_wheels(left_mps, right_mps)

    def stop(self) -> None:
        """Stop both wheels."""
        with self._lock:
            self._robot.stop()

    def engage(self) -> None:
        """Stop the wheels for good: every later drive command is sent as a stop."""
        with self._lock:
            self.engaged = True
            self._robot.stop()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._robot, name)
