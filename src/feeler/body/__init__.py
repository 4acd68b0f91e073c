"""The robot's body: poses in SE(2), drive kinematics, where the sensors sit, what they report.

The basics that the simulator, the localisation filters, the robot drivers and the runtime all
need, written once here and importing nothing else of feeler (only NumPy and the base
modules), so that a driver for a real robot or a filter never imports the simulator:

* :mod:`feeler.body.se2` — :func:`wrap_angle`, :func:`compose` (``pose ⊕ δ`` on arrays),
  :func:`compose_motion` (the same on floats, headings unwrapped), :func:`between`,
  :func:`between_motion`, :func:`compose_jacobians`;
* :mod:`feeler.body.drive` — differential-drive kinematics (:func:`diff_drive_step`,
  :func:`diff_drive_step_scalar`, :func:`wheel_speeds`, :func:`twist_from_wheels`);
* :mod:`feeler.body.whiskers` — the whiskered robot's :class:`WhiskerLayout`
  (:data:`CRUNCHBOT_LAYOUT`) and what its whiskers report, :class:`TactileObservation`;
* :mod:`feeler.body.mounts` — the rod robot's :class:`MountLayout` of :class:`SensorMount` s
  (:data:`DEFAULT_MOUNTS`).

Conventions: a pose is 1-D ``[x_m, y_m, theta_rad]`` (many: ``(n, 3)``); the body frame has
``x`` forward and ``y`` to the left, angles counter-clockwise; SI units.

>>> import numpy as np
>>> from feeler.body import compose, wrap_angle
>>> compose(np.zeros(3), np.array([1.0, 0.0, 4.0])).round(6).tolist()
[1.0, 0.0, -2.283185]
>>> bool(wrap_angle(4.0) == compose(np.zeros(3), np.array([0.0, 0.0, 4.0]))[2])
True
"""

from feeler.body.drive import (
    diff_drive_step,
    diff_drive_step_scalar,
    twist_from_wheels,
    wheel_speeds,
)
from feeler.body.mounts import DEFAULT_MOUNTS, MountLayout, SensorMount
from feeler.body.se2 import (
    between,
    between_motion,
    compose,
    compose_jacobians,
    compose_motion,
    wrap_angle,
)
from feeler.body.whiskers import CRUNCHBOT_LAYOUT, TactileObservation, WhiskerLayout

__all__ = [
    "CRUNCHBOT_LAYOUT",
    "DEFAULT_MOUNTS",
    "MountLayout",
    "SensorMount",
    "TactileObservation",
    "WhiskerLayout",
    "between",
    "between_motion",
    "compose",
    "compose_jacobians",
    "compose_motion",
    "diff_drive_step",
    "diff_drive_step_scalar",
    "twist_from_wheels",
    "wheel_speeds",
    "wrap_angle",
]
