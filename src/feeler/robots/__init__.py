"""Robots behind one interface: a kinematic robot, and the iRobot Create 2 over serial.

:class:`Robot` is the contract (drive, stop, odometry, contacts, context manager).
:mod:`feeler.robots.create2` is the Create 2 Open Interface codec, stream parser and encoder
odometry; :class:`Create2Driver` drives a real Create 2 through ``pyserial``;
:class:`SimulatedCreate2` is a Create 2 on a pseudo-terminal for the driver to talk to, in a
thread or (:class:`SimulatedCreate2Process`) a separate process; :class:`KinematicRobot` is
a robot without a port, moved in real time by the simulator's kinematics.
:class:`DriveWatchdog` stops the wheels when drive commands stop coming (the driver's
``watchdog_s``); :class:`Brake` lets another thread stop a robot for good (a dead parent).
"""

from feeler.robots.base import Contacts, Odometry, Robot, compose_motion
from feeler.robots.brake import Brake
from feeler.robots.create2 import EncoderOdometry, StreamParser
from feeler.robots.create2_sim import FaultRates, SimulatedCreate2, SimulatedCreate2Process
from feeler.robots.kinematic import KinematicRobot
from feeler.robots.serial_driver import Create2Driver
from feeler.robots.watchdog import DriveWatchdog

__all__ = [
    "Brake",
    "Contacts",
    "Create2Driver",
    "DriveWatchdog",
    "EncoderOdometry",
    "FaultRates",
    "KinematicRobot",
    "Odometry",
    "Robot",
    "SimulatedCreate2",
    "SimulatedCreate2Process",
    "StreamParser",
    "compose_motion",
]
