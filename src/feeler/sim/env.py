"""A Gymnasium-style environment: a robot with terrain sensors driving over a terrain map.

The contract is Gymnasium's (no dependency on it): ``reset(seed=...) -> (obs, info)`` and
``step(action) -> (obs, reward, terminated, truncated, info)``; one seeded
:class:`numpy.random.Generator` per environment, spawned into one child per noise source
(sensor cursors, start pose, motion noise), so the same seed gives the same run bit for bit.

Time
----
Control runs at ``1 / dt_s`` Hz while the sensors deliver samples at their own rate: the step
from ``t_k = k dt`` to ``t_{k+1}`` delivers ``round(t_{k+1} r) − round(t_k r)`` samples per
sensor at rate ``r`` (200 for the rod's 4 kHz and ``dt_s = 0.05``). They are the samples of
the terrain under each sensor at the end of the step (at 1 m/s the sensor moves 5 cm, one map
cell of the default track, per step).

Observation and info
--------------------
``obs`` maps every mount name to its new samples, shape ``(n_channels, n_samples)``
(read-only arrays, valid until the next step). ``info`` holds the ground truth: ``pose``
(``[x_m, y_m, theta_rad]``, a copy), ``time_s``, ``terrain`` (mount name → terrain name, and
``"centre"`` for the robot's centre) and ``on_track`` (the same keys → whether that point is on
``track_terrain``). The reward is the fraction of mounts on ``track_terrain``.

Leaving the map
---------------
With ``off_map="terminate"`` (default) a step that puts the centre or a mount off the map
ends the episode: ``terminated`` is true, ``info["reason"]`` is ``"off_map"`` and the mounts
off the map get zeros. With ``off_map="error"`` it raises :class:`~feeler.errors.DataError`.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from feeler.errors import DataError, ParameterError
from feeler.sim.kinematics import diff_drive_step_scalar, wrap_angle
from feeler.sim.robot import Robot
from feeler.sim.sensors import TerrainSensor
from feeler.world import OUTSIDE, OUTSIDE_NAME, TerrainMap

__all__ = ["ContourEnv"]


def _cell_id(x: float, y: float, x0: float, y0: float, res: float, n_rows: int, n_cols: int,
             ids: list[list[int]]) -> int:
    """Terrain id of the cell holding ``(x, y)``, as :meth:`TerrainMap.terrain_at` computes it."""
    col = math.floor((x - x0) / res)
    row = n_rows - 1 - math.floor((y - y0) / res)
    if 0 <= row < n_rows and 0 <= col < n_cols:
        return ids[row][col]
    return OUTSIDE

_OFF_MAP = ("terminate", "error")


def _positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number) or not (
        math.isfinite(value) and value > 0
    ):
        raise ParameterError(f"{name} must be a number > 0, got {value!r}")
    return float(value)


class ContourEnv:
    """A robot on a terrain map whose sensors emit the signal of the terrain under them.

    Parameters
    ----------
    terrain_map : TerrainMap
        The ground (for the paper's experiment, ``make_track(...).map``).
    sensors : TerrainSensor or mapping of str to TerrainSensor
        One per mount name, or one for all: it is then copied (:func:`copy.copy`) for every
        mount after the first, so that each mount has its own cursors (a playback copy shares
        the recorded streams). They must share a rate.
    start_pose : array_like, shape (3,)
        ``[x_m, y_m, theta_rad]`` at :meth:`reset`.
    robot : Robot, optional
        Default: the paper's two rod sensors (:data:`~feeler.sim.robot.DEFAULT_MOUNTS`).
    dt_s : float
        Control period, s.
    track_terrain : str
        The terrain that counts as "on the track" in ``info`` and the reward.
    start_noise : (float, float)
        Standard deviations of the start position (m, per axis) and heading (rad).
    velocity_noise : (float, float)
        Per step, the speed is multiplied by ``1 + σ_v n₁`` and ``σ_ω n₂`` rad/s is added to the
        turn rate (``n`` standard normal): wheel slip. Default none.
    max_time_s : float, optional
        ``truncated`` becomes true at this time.
    off_map : {'terminate', 'error'}
        What leaving the map does (see the module docstring).

    Examples
    --------
    >>> from feeler.signals import Recording
    >>> from feeler.sim.sensors import PlaybackSensor
    >>> ground = TerrainMap(np.zeros((40, 40), dtype=int), resolution_m=0.5, legend=("paving",))
    >>> rec = Recording(np.arange(400.0), 100.0, label="paving")
    >>> env = ContourEnv(ground, PlaybackSensor([rec]), start_pose=[5.0, 10.0, 0.0], dt_s=0.1)
    >>> obs, info = env.reset(seed=1)
    >>> obs, reward, terminated, truncated, info = env.step((1.0, 0.0))
    >>> obs["left"].shape, reward, info["pose"].round(3).tolist()
    ((1, 10), 1.0, [5.1, 10.0, 0.0])
    """

    def __init__(
        self,
        terrain_map: TerrainMap,
        sensors: TerrainSensor | Mapping[str, TerrainSensor],
        *,
        start_pose: np.ndarray | tuple[float, float, float],
        robot: Robot | None = None,
        dt_s: float = 0.05,
        track_terrain: str = "paving",
        start_noise: tuple[float, float] = (0.0, 0.0),
        velocity_noise: tuple[float, float] = (0.0, 0.0),
        max_time_s: float | None = None,
        off_map: str = "terminate",
    ) -> None:
        if not isinstance(terrain_map, TerrainMap):
            raise ParameterError(
                f"terrain_map must be a TerrainMap, got {type(terrain_map).__name__}"
            )
        self.map = terrain_map
        self.robot = robot if robot is not None else Robot()
        if not isinstance(self.robot, Robot):
            raise ParameterError(f"robot must be a Robot, got {type(self.robot).__name__}")
        self.dt_s = _positive("dt_s", dt_s)
        self.sensors = self._sensor_map(sensors)
        pose = np.asarray(start_pose, dtype=float)
        if pose.shape != (3,) or not np.all(np.isfinite(pose)):
            raise ParameterError(f"start_pose must be 3 finite numbers [x_m, y_m, theta_rad], "
                                 f"got {start_pose!r}")
        self.start_pose = pose.copy()
        self.track_terrain = str(track_terrain)
        self.track_id = (
            terrain_map.legend.index(self.track_terrain)
            if self.track_terrain in terrain_map.legend else None
        )
        self.start_noise = self._pair("start_noise", start_noise)
        self.velocity_noise = self._pair("velocity_noise", velocity_noise)
        self.max_time_s = None if max_time_s is None else _positive("max_time_s", max_time_s)
        if off_map not in _OFF_MAP:
            raise ParameterError(f"off_map must be one of {', '.join(_OFF_MAP)}, got {off_map!r}")
        self.off_map = off_map
        self.rate_hz = next(iter(self.sensors.values())).rate_hz
        self._names = self.robot.names
        self._legend = (*terrain_map.legend, OUTSIDE_NAME)  # id -1 picks OUTSIDE_NAME
        self._keys = (*self._names, "centre")
        self._offsets = [(float(a), float(b)) for a, b in self.robot.offsets]
        x0, y0, _ = terrain_map.origin
        self._grid = (x0, y0, terrain_map.resolution_m, *terrain_map.shape,
                      terrain_map.ids.tolist())
        self._np_random: np.random.Generator | None = None
        self._motion_rng: np.random.Generator | None = None
        self._pose = (float(pose[0]), float(pose[1]), float(pose[2]))
        self._k = 0
        self._samples_done = 0

    # ------------------------------------------------------------------ construction helpers
    def _sensor_map(self, sensors: Any) -> dict[str, TerrainSensor]:
        names = self.robot.names
        if isinstance(sensors, Mapping):
            missing = [n for n in names if n not in sensors]
            if missing:
                raise ParameterError(
                    f"sensors must give a sensor for every mount; missing: {', '.join(missing)}"
                )
            out = {n: sensors[n] for n in names}
        else:
            out = {n: (sensors if i == 0 else copy.copy(sensors)) for i, n in enumerate(names)}
        for n, s in out.items():
            if not isinstance(s, TerrainSensor):
                raise ParameterError(f"sensor of mount {n!r} must have rate_hz, channels, reset "
                                     f"and read (TerrainSensor), got {type(s).__name__}")
        rates = {float(s.rate_hz) for s in out.values()}
        if len(rates) != 1:
            raise ParameterError(f"all sensors must share one rate, got {sorted(rates)} Hz")
        return out

    @staticmethod
    def _pair(name: str, value: Any) -> tuple[float, float]:
        try:
            a, b = (float(v) for v in value)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} must be two numbers, got {value!r}") from None
        if not (a >= 0 and b >= 0 and math.isfinite(a) and math.isfinite(b)):
            raise ParameterError(f"{name} must be two finite numbers >= 0, got {value!r}")
        return a, b

    # ------------------------------------------------------------------ state
    @property
    def pose(self) -> np.ndarray:
        """Current ``[x_m, y_m, theta_rad]`` (a copy)."""
        return np.array(self._pose)

    @property
    def time_s(self) -> float:
        """Simulated time since :meth:`reset`, s."""
        return self._k * self.dt_s

    @property
    def np_random(self) -> np.random.Generator:
        """The environment's generator (seeded by :meth:`reset`)."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    # ------------------------------------------------------------------ Gymnasium API
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode at ``start_pose`` (jittered by ``start_noise``).

        Parameters
        ----------
        seed : int, optional
            Reseeds the environment's generator; without it the generator goes on (a fresh,
            unpredictable one on the first reset), as in Gymnasium.
        options : mapping, optional
            ``{"start_pose": [x, y, θ]}`` overrides the start for this episode.

        Returns
        -------
        obs : dict of str to ndarray
            Empty sample arrays, shape (n_channels, 0): nothing is sensed before moving.
        info : dict
            Ground truth at the start (see the module docstring).
        """
        if seed is not None:
            self._np_random = np.random.default_rng(seed)
        sensor_rng, start_rng, motion_rng = self.np_random.spawn(3)
        for sensor in {id(s): s for s in self.sensors.values()}.values():
            sensor.reset(sensor_rng)  # one after the other: each draws its own start
        pose = self.start_pose
        if options and "start_pose" in options:
            pose = np.asarray(options["start_pose"], dtype=float)
            if pose.shape != (3,) or not np.all(np.isfinite(pose)):
                raise ParameterError(f"options['start_pose'] must be 3 finite numbers, "
                                     f"got {options['start_pose']!r}")
        sxy, sth = self.start_noise
        noise = start_rng.normal(size=3) * np.array([sxy, sxy, sth])
        self._pose = (float(pose[0] + noise[0]), float(pose[1] + noise[1]),
                      float(wrap_angle(pose[2] + noise[2])))
        self._motion_rng = motion_rng
        self._k = 0
        self._samples_done = 0
        ids = self._terrain_ids()
        obs = {n: np.zeros((len(self.sensors[n].channels), 0)) for n in self._names}
        return obs, self._info(ids)

    def step(
        self, action: tuple[float, float] | np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Drive for ``dt_s`` at ``action = (v_mps, omega_radps)`` and sense.

        Returns
        -------
        obs, reward, terminated, truncated, info
            See the module docstring.

        Raises
        ------
        ParameterError
            For an action that is not two finite numbers.
        DataError
            If a sensor has no signal for the terrain under it, or (``off_map="error"``) the
            robot leaves the map.
        """
        try:
            v, w = float(action[0]), float(action[1])
        except (TypeError, ValueError, IndexError):
            raise ParameterError(f"action must be (v_mps, omega_radps), got {action!r}") from None
        if not (math.isfinite(v) and math.isfinite(w)):
            raise ParameterError(f"action must be finite, got ({v}, {w})")
        sv, sw = self.velocity_noise
        if sv or sw:
            n = self._motion_rng.normal(size=2)  # type: ignore[union-attr]
            v, w = v * (1.0 + sv * n[0]), w + sw * n[1]
        self._pose = diff_drive_step_scalar(*self._pose, v, w, self.dt_s)
        self._k += 1
        total = int(round(self._k * self.dt_s * self.rate_hz))
        n_new, self._samples_done = total - self._samples_done, total
        ids = self._terrain_ids()
        off = OUTSIDE in ids
        if off and self.off_map == "error":
            raise DataError(f"the robot left the map at pose {np.round(self.pose, 3).tolist()} "
                            f"(t = {self.time_s:.2f} s)")
        obs = {}
        legend = self._legend
        for i, name in enumerate(self._names):
            sensor = self.sensors[name]
            if ids[i] == OUTSIDE:
                obs[name] = np.zeros((len(sensor.channels), n_new))
            else:
                obs[name] = sensor.read(legend[ids[i]], n_new)
        info = self._info(ids)
        if off:
            info["reason"] = "off_map"
        on = info["on_track"]
        reward = sum(on[n] for n in self._names) / len(self._names)
        truncated = self.max_time_s is not None and self.time_s >= self.max_time_s - 1e-9
        return obs, float(reward), off, bool(truncated), info

    # ------------------------------------------------------------------ helpers
    def _terrain_ids(self) -> list[int]:
        """Terrain ids under the mounts and (last) the centre.

        The cell formula of :meth:`TerrainMap.terrain_at` on Python floats: for three points
        this is several times faster than the vectorised query (tested to agree with it).
        """
        x, y, th = self._pose
        c, s = math.cos(th), math.sin(th)
        x0, y0, res, n_rows, n_cols, ids = self._grid
        out = []
        for ox, oy in self._offsets:
            out.append(_cell_id(x + c * ox - s * oy, y + s * ox + c * oy,
                                x0, y0, res, n_rows, n_cols, ids))
        out.append(_cell_id(x, y, x0, y0, res, n_rows, n_cols, ids))
        return out

    def _info(self, ids: list[int]) -> dict[str, Any]:
        keys = self._keys
        legend = self._legend
        tid = self.track_id
        return {
            "pose": np.array(self._pose),
            "time_s": self.time_s,
            "terrain": {k: legend[i] for k, i in zip(keys, ids, strict=True)},
            "on_track": {k: i == tid for k, i in zip(keys, ids, strict=True)},
        }

    def __repr__(self) -> str:
        return (f"ContourEnv({self.map!r}, mounts={list(self._names)}, dt_s={self.dt_s:g}, "
                f"rate_hz={self.rate_hz:g})")
