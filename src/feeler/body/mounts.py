"""Where a robot carries its terrain sensors: named mounts in its own frame.

:class:`MountLayout` is to the rod robot what :class:`~feeler.body.whiskers.WhiskerLayout` is
to the whiskered one (``feeler.sim.Robot`` is the same class under its former name).

The robot frame has its origin at the robot's centre (the point the kinematics move), ``x``
forward and ``y`` to the left. The default robot carries the two rod sensors of Giguère &
Dudek (ICRA 2009, §V): ``left`` at (0.6, 0.6) m and ``right`` at (0.6, −0.6) m.

>>> import numpy as np
>>> robot = MountLayout()
>>> robot.names
('left', 'right')
>>> np.round(robot.mount_positions(np.array([1.0, 2.0, np.pi / 2])), 12).tolist()
[[0.4, 2.6], [1.6, 2.6]]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from feeler._validation import check_real
from feeler.errors import ParameterError

__all__ = ["DEFAULT_MOUNTS", "MountLayout", "SensorMount"]


@dataclass(frozen=True)
class SensorMount:
    """Where a sensor touches the ground, in the robot frame.

    Attributes
    ----------
    name : str
        Unique among a robot's mounts (``"left"``, ``"right"``).
    x_m, y_m : float
        Forward and leftward offset from the robot's centre, m.
    """

    name: str
    x_m: float
    y_m: float

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"mount name must be a non-empty string, got {self.name!r}")
        for key in ("x_m", "y_m"):
            value = check_real(f"{key} of mount {self.name!r}", getattr(self, key))
            object.__setattr__(self, key, value)


DEFAULT_MOUNTS = (SensorMount("left", 0.6, 0.6), SensorMount("right", 0.6, -0.6))
"""The paper's two rod sensors, 0.6 m ahead and 0.6 m to either side."""


@dataclass(frozen=True)
class MountLayout:
    """The sensor mounts of a differential-drive robot.

    Parameters
    ----------
    mounts : tuple of SensorMount
        At least one; names must be unique. Default :data:`DEFAULT_MOUNTS`.
    """

    mounts: tuple[SensorMount, ...] = DEFAULT_MOUNTS

    def __post_init__(self) -> None:
        mounts = tuple(self.mounts)
        if not mounts:
            raise ParameterError("mounts must hold at least one SensorMount, got none")
        for m in mounts:
            if not isinstance(m, SensorMount):
                raise ParameterError(f"mounts must be SensorMount objects, got {type(m).__name__}")
        names = [m.name for m in mounts]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ParameterError(f"mount names must be unique, got {', '.join(dup)} twice")
        object.__setattr__(self, "mounts", mounts)
        offsets = np.array([[m.x_m, m.y_m] for m in mounts])
        offsets.flags.writeable = False
        object.__setattr__(self, "_offsets", offsets)

    @property
    def names(self) -> tuple[str, ...]:
        """Mount names, in order."""
        return tuple(m.name for m in self.mounts)

    @property
    def offsets(self) -> np.ndarray:
        """Mount positions in the robot frame, shape (n_mounts, 2), m (read-only)."""
        return self._offsets  # type: ignore[attr-defined]

    def mount(self, name: str) -> SensorMount:
        """The mount called ``name``; :class:`ParameterError` listing the names if unknown."""
        for m in self.mounts:
            if m.name == name:
                return m
        raise ParameterError(f"unknown mount {name!r}; this robot has: {', '.join(self.names)}")

    def mount_positions(self, pose: np.ndarray) -> np.ndarray:
        """World positions of the mounts.

        Parameters
        ----------
        pose : array_like, shape (3,) or (n, 3)
            ``[x_m, y_m, theta_rad]`` of the robot.

        Returns
        -------
        ndarray, shape (n_mounts, 2) or (n, n_mounts, 2)
            ``[x_m, y_m]`` of every mount, m.
        """
        p = np.asarray(pose, dtype=float)
        if p.shape[-1:] != (3,) or p.ndim > 2:
            raise ParameterError(f"pose must have shape (3,) or (n, 3), got {p.shape}")
        c, s = np.cos(p[..., 2])[..., None], np.sin(p[..., 2])[..., None]
        ox, oy = self.offsets[:, 0], self.offsets[:, 1]
        x = p[..., 0:1] + c * ox - s * oy
        y = p[..., 1:2] + s * ox + c * oy
        return np.stack([x, y], axis=-1)
