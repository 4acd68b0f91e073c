"""A Gymnasium environment: a robot with terrain sensors driving over a terrain map.

:class:`ContourEnv` is a :class:`gymnasium.Env` (``reset(seed=..., options=...) -> (obs, info)``,
``step(action) -> (obs, reward, terminated, truncated, info)``, ``close()``) that passes
Gymnasium's ``check_env``. It is registered as ``"feeler/Contour-v0"`` for
:func:`gymnasium.make`. Its generator is Gymnasium's ``np_random``, spawned on every reset into
one child per noise source (sensor cursors, start pose, motion noise), so the same seed gives
the same run bit for bit. :meth:`~ContourEnv.step` before :meth:`~ContourEnv.reset` (or after
:meth:`~ContourEnv.close`) raises :class:`gymnasium.error.ResetNeeded`.

Action
------
``action = [a_v, a_ω]`` in ``[-1, 1]²`` (the :attr:`~ContourEnv.action_space`): the speed
``v = a_v · max_speed_mps`` and turn rate ``ω = a_ω · max_turn_radps`` (``ω > 0`` turns left)
for the next ``dt_s``. Actions outside the box are clipped to it, as in Gymnasium's
continuous-control environments; a non-finite action is refused.

Time
----
Control runs at ``1 / dt_s`` Hz and every step delivers ``n = dt_s · rate_hz`` samples per
sensor (200 for the rod's 4 kHz and ``dt_s = 0.05``); ``n`` must be a whole number, since the
observation space has a fixed shape. They are the samples of the terrain under each sensor at
the end of the step (at 1 m/s the sensor moves 5 cm, one map cell of the default track, per
step).

Observation and info
--------------------
``obs`` maps every mount name to its new samples, shape ``(n_channels, n)``
(read-only arrays; the :attr:`~ContourEnv.observation_space` is a
:class:`~gymnasium.spaces.Dict` of :class:`~gymnasium.spaces.Box` bounded by
``sample_range``). Zeros stand for "no signal": the observation of :meth:`~ContourEnv.reset`
(nothing is sensed before moving) and that of a mount off the map. ``info`` holds the ground
truth: ``pose`` (``[x_m, y_m, theta_rad]``, a copy), ``time_s``, ``terrain`` (mount name →
terrain name, and ``"centre"`` for the robot's centre) and ``on_track`` (the same keys →
whether that point is on ``track_terrain``). The reward is the fraction of mounts on
``track_terrain``.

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

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from feeler._validation import check_choice, check_real
from feeler.body import MountLayout as Robot
from feeler.body import diff_drive_step_scalar, wrap_angle
from feeler.errors import DataError, ParameterError
from feeler.sim.sensors import TerrainSensor
from feeler.world import OUTSIDE, OUTSIDE_NAME, TerrainMap

__all__ = ["ENV_ID", "ContourEnv"]

ENV_ID = "feeler/Contour-v0"
"""The id :class:`ContourEnv` is registered under for :func:`gymnasium.make`."""


def _cell_id(x: float, y: float, x0: float, y0: float, res: float, n_rows: int, n_cols: int,
             ids: list[list[int]]) -> int:
    """Terrain id of the cell holding ``(x, y)``, as :meth:`TerrainMap.terrain_at` computes it."""
    col = math.floor((x - x0) / res)
    row = n_rows - 1 - math.floor((y - y0) / res)
    if 0 <= row < n_rows and 0 <= col < n_cols:
        return ids[row][col]
    return OUTSIDE

_OFF_MAP = ("terminate", "error")


def _sample_range(sensors: Mapping[str, TerrainSensor],
                  sample_range: tuple[float, float] | None) -> tuple[float, float]:
    """Bounds of the observation space: the given range or the sensors' own, widened to 0."""
    if sample_range is None:
        ranges = [getattr(s, "sample_range", None) for s in sensors.values()]
        if any(r is None for r in ranges):
            raise ParameterError("sample_range is needed for sensors without a sample_range "
                                 "attribute (the bounds of the observation space)")
        lo, hi = min(r[0] for r in ranges), max(r[1] for r in ranges)
    else:
        try:
            lo, hi = (float(v) for v in sample_range)
        except (TypeError, ValueError):
            raise ParameterError(f"sample_range must be two numbers (low, high), "
                                 f"got {sample_range!r}") from None
    lo = check_real("sample_range low", lo)
    hi = check_real("sample_range high", hi, low=lo)
    return min(lo, 0.0), max(hi, 0.0)


class ContourEnv(gymnasium.Env):
    """A robot on a terrain map whose sensors emit the signal of the terrain under them.

    Parameters
    ----------
    terrain_map : TerrainMap
        The ground (for the paper's experiment, ``make_track(...).map``).
    sensors : TerrainSensor or mapping of str to TerrainSensor
        One per mount name, or one for all: it is then copied (:func:`copy.copy`) for every
        mount after the first, so that each mount has its own cursors (a playback copy shares
        the recorded streams). They must share a rate and ``dt_s · rate_hz`` must be a whole
        number of samples.
    start_pose : array_like, shape (3,)
        ``[x_m, y_m, theta_rad]`` at :meth:`reset`.
    robot : Robot, optional
        Default: the paper's two rod sensors (:data:`~feeler.body.DEFAULT_MOUNTS`).
    dt_s : float
        Control period, s.
    max_speed_mps, max_turn_radps : float
        Speed (m/s) and turn rate (rad/s) of a full-scale action (the action space is
        ``[-1, 1]²``).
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
    sample_range : (float, float), optional
        Smallest and largest sample a sensor emits: the bounds of the observation space
        (widened to include 0, the "no signal" value). Default: the sensors' own
        ``sample_range`` (a :class:`~feeler.sim.PlaybackSensor`'s recorded extremes, a
        :class:`~feeler.sim.SyntheticSensor`'s full scale ``[-1, 1]``).

    Attributes
    ----------
    observation_space : gymnasium.spaces.Dict
        Mount name → ``Box(low, high, shape=(n_channels, n), float64)``.
    action_space : gymnasium.spaces.Box
        ``[-1, 1]²``, float64: fractions of ``max_speed_mps`` and ``max_turn_radps``.
    samples_per_step : int
        ``n = dt_s · rate_hz``.

    Examples
    --------
    >>> from feeler.signals import Recording
    >>> from feeler.sim.sensors import PlaybackSensor
    >>> ground = TerrainMap(np.zeros((40, 40), dtype=int), resolution_m=0.5, legend=("paving",))
    >>> rec = Recording(np.arange(400.0), 100.0, label="paving")
    >>> env = ContourEnv(ground, PlaybackSensor([rec]), start_pose=[5.0, 10.0, 0.0], dt_s=0.1)
    >>> obs, info = env.reset(seed=1)
    >>> obs, reward, terminated, truncated, info = env.step([0.5, 0.0])  # 0.5 · 2 m/s
    >>> obs["left"].shape, reward, info["pose"].round(3).tolist()
    ((1, 10), 1.0, [5.1, 10.0, 0.0])
    >>> env.observation_space["left"].shape, env.action_space.shape
    ((1, 10), (2,))
    """

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012 - Gymnasium's class attribute

    def __init__(
        self,
        terrain_map: TerrainMap,
        sensors: TerrainSensor | Mapping[str, TerrainSensor],
        *,
        start_pose: np.ndarray | tuple[float, float, float],
        robot: Robot | None = None,
        dt_s: float = 0.05,
        max_speed_mps: float = 2.0,
        max_turn_radps: float = 4.0,
        track_terrain: str = "paving",
        start_noise: tuple[float, float] = (0.0, 0.0),
        velocity_noise: tuple[float, float] = (0.0, 0.0),
        max_time_s: float | None = None,
        off_map: str = "terminate",
        sample_range: tuple[float, float] | None = None,
    ) -> None:
        if not isinstance(terrain_map, TerrainMap):
            raise ParameterError(
                f"terrain_map must be a TerrainMap, got {type(terrain_map).__name__}"
            )
        self.map = terrain_map
        self.robot = robot if robot is not None else Robot()
        if not isinstance(self.robot, Robot):
            raise ParameterError(f"robot must be a Robot, got {type(self.robot).__name__}")
        self.dt_s = check_real("dt_s", dt_s, low=0, low_open=True)
        self.max_speed_mps = check_real("max_speed_mps", max_speed_mps, low=0, low_open=True)
        self.max_turn_radps = check_real("max_turn_radps", max_turn_radps, low=0, low_open=True)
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
        self.max_time_s = (None if max_time_s is None
                           else check_real("max_time_s", max_time_s, low=0, low_open=True))
        self.off_map = check_choice("off_map", off_map, _OFF_MAP)
        self.rate_hz = float(next(iter(self.sensors.values())).rate_hz)
        per_step = self.dt_s * self.rate_hz
        if per_step < 0.5 or abs(per_step - round(per_step)) > 1e-6 * per_step:
            raise ParameterError(
                f"dt_s · rate_hz must be a whole number of samples >= 1, got "
                f"{self.dt_s:g} s · {self.rate_hz:g} Hz = {per_step:g}"
            )
        self.samples_per_step = int(round(per_step))
        self.sample_range = _sample_range(self.sensors, sample_range)
        lo, hi = self.sample_range
        self._names = self.robot.names
        self.observation_space = spaces.Dict({
            n: spaces.Box(lo, hi, shape=(len(self.sensors[n].channels), self.samples_per_step),
                          dtype=np.float64)
            for n in self._names
        })
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self._legend = (*terrain_map.legend, OUTSIDE_NAME)  # id -1 picks OUTSIDE_NAME
        self._keys = (*self._names, "centre")
        self._offsets = [(float(a), float(b)) for a, b in self.robot.offsets]
        x0, y0, _ = terrain_map.origin
        self._grid = (x0, y0, terrain_map.resolution_m, *terrain_map.shape,
                      terrain_map.ids.tolist())
        self._motion_rng: np.random.Generator | None = None
        self._pose = (float(pose[0]), float(pose[1]), float(pose[2]))
        self._k = 0
        self._started = False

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
        return check_real(f"{name}[0]", a, low=0), check_real(f"{name}[1]", b, low=0)

    # ------------------------------------------------------------------ state
    @property
    def pose(self) -> np.ndarray:
        """Current ``[x_m, y_m, theta_rad]`` (a copy)."""
        return np.array(self._pose)

    @property
    def time_s(self) -> float:
        """Simulated time since :meth:`reset`, s."""
        return self._k * self.dt_s

    # ------------------------------------------------------------------ Gymnasium API
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode at ``start_pose`` (jittered by ``start_noise``).

        Parameters
        ----------
        seed : int, optional
            Reseeds the environment's generator (``np_random``); without it the generator goes
            on (a fresh, unpredictable one on the first reset), as in Gymnasium.
        options : mapping, optional
            ``{"start_pose": [x, y, θ]}`` overrides the start for this episode.

        Returns
        -------
        obs : dict of str to ndarray
            Zeros, shape (n_channels, n): nothing is sensed before moving.
        info : dict
            Ground truth at the start (see the module docstring).
        """
        super().reset(seed=seed)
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
        self._started = True
        ids = self._terrain_ids()
        return {n: self._silence(n) for n in self._names}, self._info(ids)

    def step(
        self, action: np.ndarray | tuple[float, float]
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Drive for ``dt_s`` at ``action = [a_v, a_ω]`` (fractions of the limits) and sense.

        Returns
        -------
        obs, reward, terminated, truncated, info
            See the module docstring.

        Raises
        ------
        gymnasium.error.ResetNeeded
            Before the first :meth:`reset` (or after :meth:`close`).
        ParameterError
            For an action that is not two finite numbers.
        DataError
            If a sensor has no signal for the terrain under it, or (``off_map="error"``) the
            robot leaves the map.
        """
        if not self._started:
            raise ResetNeeded("ContourEnv.step() called before reset(): call reset() first")
        try:
            a_v, a_w = float(action[0]), float(action[1])
        except (TypeError, ValueError, IndexError):
            raise ParameterError(f"action must be [a_v, a_omega], got {action!r}") from None
        if not (math.isfinite(a_v) and math.isfinite(a_w)):
            raise ParameterError(f"action must be finite, got [{a_v}, {a_w}]")
        v = min(max(a_v, -1.0), 1.0) * self.max_speed_mps
        w = min(max(a_w, -1.0), 1.0) * self.max_turn_radps
        sv, sw = self.velocity_noise
        if sv or sw:
            n = self._motion_rng.normal(size=2)  # type: ignore[union-attr]
            v, w = v * (1.0 + sv * n[0]), w + sw * n[1]
        self._pose = diff_drive_step_scalar(*self._pose, v, w, self.dt_s)
        self._k += 1
        ids = self._terrain_ids()
        off = OUTSIDE in ids
        if off and self.off_map == "error":
            raise DataError(f"the robot left the map at pose {np.round(self.pose, 3).tolist()} "
                            f"(t = {self.time_s:.2f} s)")
        obs = {}
        legend = self._legend
        n_new = self.samples_per_step
        for i, name in enumerate(self._names):
            if ids[i] == OUTSIDE:
                obs[name] = self._silence(name)
            else:
                obs[name] = self.sensors[name].read(legend[ids[i]], n_new)
        info = self._info(ids)
        if off:
            info["reason"] = "off_map"
        on = info["on_track"]
        reward = sum(on[n] for n in self._names) / len(self._names)
        truncated = self.max_time_s is not None and self.time_s >= self.max_time_s - 1e-9
        return obs, float(reward), off, bool(truncated), info

    def close(self) -> None:
        """End the episode; :meth:`step` then needs a new :meth:`reset`.

        The environment holds no files, sockets or processes (the sensors hold arrays), so
        there is nothing else to release; closing twice is allowed.
        """
        self._started = False

    # ------------------------------------------------------------------ helpers
    def _silence(self, name: str) -> np.ndarray:
        """The "no signal" observation of mount ``name``: zeros (n_channels, n)."""
        return np.zeros((len(self.sensors[name].channels), self.samples_per_step))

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


if ENV_ID not in gymnasium.registry:
    gymnasium.register(ENV_ID, entry_point="feeler.sim.env:ContourEnv")
