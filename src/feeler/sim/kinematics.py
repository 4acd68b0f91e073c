"""Differential-drive kinematics: now :mod:`feeler.body.drive` and :mod:`feeler.body.se2`.

The names stay importable from here (``from feeler.sim.kinematics import wrap_angle``).
"""

from feeler.body.drive import diff_drive_step, diff_drive_step_scalar
from feeler.body.se2 import wrap_angle

__all__ = ["diff_drive_step", "diff_drive_step_scalar", "wrap_angle"]
