"""Simulation: terrain sensors, whisker contacts, the whiskered robot and the environment.

The body it simulates — poses, kinematics, sensor layouts, observation types — is
:mod:`feeler.body`; the names below that come from there (``diff_drive_step``, ``wrap_angle``,
``Robot`` = :class:`feeler.body.MountLayout`, ``SensorMount``) stay importable from here.
:func:`diff_drive_step` moves poses along exact arcs; a :class:`Robot` places its
:class:`SensorMount` s in the world; a :class:`TerrainSensor` (:class:`PlaybackSensor` of
recorded test runs, or :class:`SyntheticSensor`) emits the signal of the terrain under each
mount; :class:`ContourEnv`, a :class:`gymnasium.Env`, ties them together.
:class:`RasterTrack` measures lap progress on a loop known only from its raster.

The names are imported on first use, so ``import feeler.sim.kinematics`` stays cheap.
"""

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names below are imported on first use (PEP 562), for type checkers here
    from feeler.sim.env import ContourEnv
    from feeler.sim.kinematics import diff_drive_step, diff_drive_step_scalar, wrap_angle
    from feeler.sim.robot import DEFAULT_MOUNTS, Robot, SensorMount
    from feeler.sim.sensors import PlaybackSensor, SyntheticSensor, TerrainSensor
    from feeler.sim.tracks import RasterTrack

#: Where each public name lives. Importing ``feeler.sim`` (as ``import feeler.sim.kinematics``
#: does) imports none of them: the environment, sensors and synthesis (seconds of imports)
#: load on first use of one of their names.
_WHERE = {
    "ContourEnv": "env",
    "DEFAULT_MOUNTS": "robot", "Robot": "robot", "SensorMount": "robot",
    "PlaybackSensor": "sensors", "SyntheticSensor": "sensors", "TerrainSensor": "sensors",
    "RasterTrack": "tracks",
    "diff_drive_step": "kinematics", "diff_drive_step_scalar": "kinematics",
    "wrap_angle": "kinematics",
}


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


__all__ = [
    "DEFAULT_MOUNTS",
    "ContourEnv",
    "PlaybackSensor",
    "RasterTrack",
    "Robot",
    "SensorMount",
    "SyntheticSensor",
    "TerrainSensor",
    "diff_drive_step",
    "diff_drive_step_scalar",
    "wrap_angle",
]
