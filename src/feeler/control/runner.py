"""Closed-loop contour following: environment, online classifier and follower, with metrics.

:func:`run_contour` drives a :class:`~feeler.sim.ContourEnv` on a track: each control step
the sensors' new samples go to the :class:`~feeler.control.online.OnlineClassifier`, its
latest decision to the :class:`~feeler.control.contour.ContourFollower`, and its command back
to the environment. Everything the robot *does* depends on the classifier only; the metrics
come from the map's ground truth (the terrain under each sensor and the centre):

* ``on_track`` — fraction of control steps each sensor (and the centre) is on the track
  (the paper: right 94.2 %, left 79.0 %);
* ``loops`` — laps completed (:class:`~feeler.control.laps.LapCounter` on the track's
  progress, read every ``check_every_s``);
* ``time_off_track_s`` (the centre off the track) and ``both_off_s`` (both sensors off);
* ``backward_m`` — how far the robot drove the track the wrong way (after turning around);
* ``lost`` — the centre and every sensor off the track for more than ``lost_after_s`` in a
  row, or the centre farther than ``lost_distance_m`` from the centreline (tracks that have
  one), or off the map; the run stops there;
* ``distance_m`` (commanded speed × time), ``sim_seconds``, ``wall_seconds``, and the wall
  time of each part
  (``timing_s``: classifier, controller, environment, metrics).

The track is anything with ``map`` (a terrain map), ``start_pose``, ``length_m`` and
``progress_along(xy)`` — a :class:`feeler.world.Track` or a :class:`feeler.sim.RasterTrack`;
``distance_to_centreline(xy)`` and ``sharp_corner_xy`` are used when present.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from scipy.spatial import cKDTree

from feeler._validation import check_int, check_real
from feeler.control.contour import ContourFollower, FollowerState
from feeler.control.laps import LapCounter
from feeler.control.online import OnlineClassifier
from feeler.errors import ParameterError
from feeler.sim import ContourEnv, Robot, TerrainSensor

__all__ = ["ContourResult", "RunConfig", "TrackLike", "run_contour"]

logger = logging.getLogger(__name__)


class TrackLike(Protocol):
    """What :func:`run_contour` needs of a track."""

    @property
    def map(self) -> Any: ...

    @property
    def start_pose(self) -> np.ndarray: ...

    @property
    def length_m(self) -> float: ...

    def progress_along(self, xy: np.ndarray) -> Any: ...


@dataclass(frozen=True)
class RunConfig:
    """Settings of a closed-loop run besides the controller's.

    Attributes
    ----------
    dt_s : float
        Control period, s.
    robot : Robot
        Mounts; must include ``left`` and ``right`` (the names the follower reads).
    left, right : str
        Mount names of the left and right sensor.
    track_terrain : str
    lost_after_s : float
        Centre and every sensor off the track this long in a row: lost, s.
    lost_distance_m : float
        Centre this far from the centreline: lost, m (only for tracks with a centreline).
    check_every_s : float
        Period of the lap and distance checks, s.
    trajectory_dt_s : float
        Period of the recorded trajectory, s.
    corner_radius_m : float
        A turn started (point A) this close to the track's sharp corner counts as a corner exit.
    start_noise, velocity_noise : (float, float)
        Passed to :class:`~feeler.sim.ContourEnv`.
    max_speed_mps, max_turn_radps : float
        The robot's limits, passed to :class:`~feeler.sim.ContourEnv` (its actions are
        fractions of them); the follower's speed and turn rate must not exceed them. Powers of
        two, so that the command ``v`` and the action ``v / max_speed_mps`` convert exactly.
    """

    dt_s: float = 0.05
    robot: Robot = field(default_factory=Robot)
    left: str = "left"
    right: str = "right"
    track_terrain: str = "paving"
    lost_after_s: float = 10.0
    lost_distance_m: float = 6.0
    check_every_s: float = 0.25
    trajectory_dt_s: float = 0.25
    corner_radius_m: float = 6.0
    start_noise: tuple[float, float] = (0.0, 0.0)
    velocity_noise: tuple[float, float] = (0.0, 0.0)
    max_speed_mps: float = 2.0
    max_turn_radps: float = 4.0

    def __post_init__(self) -> None:
        for name in ("dt_s", "lost_after_s", "lost_distance_m", "check_every_s",
                     "trajectory_dt_s", "corner_radius_m", "max_speed_mps", "max_turn_radps"):
            check_real(name, getattr(self, name), low=0, low_open=True)
        if not isinstance(self.robot, Robot):
            raise ParameterError(f"robot must be a Robot, got {type(self.robot).__name__}")
        for key in ("left", "right"):
            name = getattr(self, key)
            if name not in self.robot.names:
                raise ParameterError(f"{key} sensor {name!r} is not a mount of the robot; "
                                     f"mounts: {', '.join(self.robot.names)}")
        if self.left == self.right:
            raise ParameterError(f"left and right must be different mounts, got {self.left!r}")


@dataclass(frozen=True, eq=False)
class ContourResult:
    """Outcome of :func:`run_contour` (see the module docstring for the metrics).

    Attributes
    ----------
    trajectory : ndarray, shape (n, 3)
        Poses every ``trajectory_dt_s``, ``[x_m, y_m, theta_rad]``.
    trajectory_time_s : ndarray, shape (n,)
    trajectory_lap : ndarray of int, shape (n,)
        Laps completed when each pose was recorded (0 during the first lap).
    exits_xy : ndarray, shape (m, 2)
        Robot centre at every point A (start of a turn), m.
    exits_time_s : ndarray, shape (m,)
        Time of every point A, s.
    exits_side : tuple of str
        The sensor that triggered each turn.
    """

    loops: int
    target_loops: int
    lost: bool
    lost_reason: str | None
    sim_seconds: float
    wall_seconds: float
    on_track: dict[str, float]
    time_off_track_s: float
    both_off_s: float
    distance_m: float
    backward_m: float
    lap_times_s: tuple[float, ...]
    n_decisions: int
    turn_ins: dict[str, int]
    corner_exits: int
    give_ups: int
    state_seconds: dict[str, float]
    timing_s: dict[str, float]
    seed: int | None
    trajectory: np.ndarray
    trajectory_time_s: np.ndarray
    trajectory_lap: np.ndarray
    exits_xy: np.ndarray
    exits_time_s: np.ndarray
    exits_side: tuple[str, ...]
    left: str = "left"
    right: str = "right"

    @property
    def left_on_track(self) -> float:
        """Fraction of time the left sensor was on the track."""
        return self.on_track[self.left]

    @property
    def right_on_track(self) -> float:
        """Fraction of time the right sensor was on the track."""
        return self.on_track[self.right]

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else math.inf

    def to_dict(self, *, trajectory: bool = False) -> dict[str, Any]:
        """JSON-ready metrics (and the trajectory, if asked)."""
        n = max(self.loops, 1)
        out: dict[str, Any] = {
            "left_on_track": self.left_on_track,
            "right_on_track": self.right_on_track,
            "centre_on_track": self.on_track.get("centre"),
            "on_track": dict(self.on_track),
            "loops": self.loops,
            "target_loops": self.target_loops,
            "lost": self.lost,
            "lost_reason": self.lost_reason,
            "sim_seconds": self.sim_seconds,
            "wall_seconds": self.wall_seconds,
            "realtime_factor": self.realtime_factor,
            "time_off_track_s": self.time_off_track_s,
            "both_off_s": self.both_off_s,
            "distance_m": self.distance_m,
            "backward_m": self.backward_m,
            "mean_lap_s": float(np.mean(np.diff((0.0, *self.lap_times_s))))
            if self.lap_times_s else None,
            "n_decisions": self.n_decisions,
            "turn_ins": dict(self.turn_ins),
            "exits_per_loop": sum(self.turn_ins.values()) / n,
            "corner_exits_per_loop": self.corner_exits / n,
            "give_ups": self.give_ups,
            "state_seconds": dict(self.state_seconds),
            "timing_s": dict(self.timing_s),
            "seed": self.seed,
        }
        if trajectory:
            out["trajectory"] = self.trajectory.tolist()
            out["trajectory_time_s"] = self.trajectory_time_s.tolist()
            out["trajectory_lap"] = self.trajectory_lap.tolist()
        return out


def run_contour(
    track: TrackLike,
    sensor: TerrainSensor | Mapping[str, TerrainSensor],
    classifier: OnlineClassifier,
    follower: ContourFollower,
    *,
    loops: int = 10,
    max_sim_s: float | None = None,
    seed: int | None = 0,
    progress: Callable[[int], None] | None = None,
    config: RunConfig | None = None,
    on_step: Callable[[float, np.ndarray, Any, str], None] | None = None,
) -> ContourResult:
    """Follow ``track`` for ``loops`` laps, or until lost or ``max_sim_s``.

    Parameters
    ----------
    track : TrackLike
        :class:`feeler.world.Track` (or :class:`feeler.sim.RasterTrack`).
    sensor : TerrainSensor or mapping of mount name to TerrainSensor
    classifier : OnlineClassifier
        Its ``sensors`` must include the config's ``left`` and ``right`` mounts.
    follower : ContourFollower
    loops : int
        Laps to complete.
    max_sim_s : float, optional
        Simulated time limit, s; default ``60 s + 4 loops · length_m / v_nominal``.
    seed : int, optional
        Seeds the environment (:meth:`ContourEnv.reset`); same seed, same run.
    progress : callable, optional
        Called with the number of laps just completed, each time one is.
    config : RunConfig, optional
    on_step : callable, optional
        Called after every step as ``on_step(t_s, pose, decision, state)``: the time, the
        robot's true pose, the classifier's latest :class:`~feeler.control.online.Decision`
        (None before the first) and the follower's state name; for showing a run.

    Returns
    -------
    ContourResult
    """
    cfg = config or RunConfig()
    loops = check_int("loops", loops, low=1)
    for key in ("left", "right"):
        if getattr(cfg, key) not in classifier.sensors:
            raise ParameterError(f"the classifier has no sensor {getattr(cfg, key)!r}; "
                                 f"it has: {', '.join(classifier.sensors)}")
    v_nom = follower.config.v_nominal_mps
    for what, value, limit in (("v_nominal_mps", v_nom, "max_speed_mps"),
                               ("turn_rate_radps", follower.config.turn_rate_radps,
                                "max_turn_radps")):
        if value > getattr(cfg, limit):
            raise ParameterError(f"the follower's {what} must be <= the config's {limit} "
                                 f"{getattr(cfg, limit):g}, got {value:g}")
    if max_sim_s is None:
        max_sim_s = 60.0 + 4.0 * loops * track.length_m / v_nom
    max_sim_s = check_real("max_sim_s", max_sim_s, low=0, low_open=True)
    env = ContourEnv(track.map, sensor, start_pose=track.start_pose, robot=cfg.robot,
                     dt_s=cfg.dt_s, track_terrain=cfg.track_terrain,
                     start_noise=cfg.start_noise, velocity_noise=cfg.velocity_noise,
                     max_speed_mps=cfg.max_speed_mps, max_turn_radps=cfg.max_turn_radps)
    loop = _Loop(track, env, classifier, follower, cfg, loops, max_sim_s, seed, progress)
    loop.on_step = on_step
    return loop.run()


def _locator(track: TrackLike) -> Callable[[np.ndarray], tuple[float, float]]:
    """``pose -> (progress_m, distance_to_centreline_m)`` for the lap and lost checks.

    A track with a dense ``centreline`` and its ``arc_length_m`` (a :class:`feeler.world.Track`)
    is looked up in a k-d tree built once: progress is the arc length of the nearest
    centreline point (within half the point spacing, 5 cm on the default track, of
    ``Track.progress_along``). Other tracks use their ``progress_along`` (and
    ``distance_to_centreline`` if they have it; else the distance is 0: never lost by distance).
    """
    centreline = getattr(track, "centreline", None)
    arc = getattr(track, "arc_length_m", None)
    if centreline is not None and arc is not None:
        tree = cKDTree(np.asarray(centreline, dtype=float))
        arc = np.asarray(arc, dtype=float)

        def locate(pose: np.ndarray) -> tuple[float, float]:
            d, i = tree.query(pose[:2])
            return float(arc[i]), float(d)

        return locate
    dist_fn = getattr(track, "distance_to_centreline", None)

    def locate_slow(pose: np.ndarray) -> tuple[float, float]:
        s = float(track.progress_along(pose[:2]))
        return s, 0.0 if dist_fn is None else float(dist_fn(pose[:2]))

    return locate_slow


class _Loop:
    """The state of one run; :meth:`run` is the closed loop."""

    def __init__(self, track, env, classifier, follower, cfg, loops, max_sim_s, seed, progress):
        self.track, self.env, self.clf, self.follower, self.cfg = (
            track, env, classifier, follower, cfg)
        self.loops, self.max_sim_s, self.seed = loops, max_sim_s, seed
        self.progress = progress or (lambda n: None)
        self.on_step: Callable[[float, np.ndarray, Any, str], None] | None = None
        self.locate = _locator(track)
        corner = getattr(track, "sharp_corner_xy", None)
        self.corner = None if corner is None else np.asarray(corner, dtype=float)

    def run(self) -> ContourResult:
        cfg, env, clf, follower, track = self.cfg, self.env, self.clf, self.follower, self.track
        wall0 = time.perf_counter()
        perf = time.perf_counter
        _, info = env.reset(seed=self.seed)
        obs = None  # the reset observation is silence: nothing to classify yet
        v_max, w_max = cfg.max_speed_mps, cfg.max_turn_radps
        clf.reset()
        follower.reset()
        laps = LapCounter(track.length_m, self.locate(info["pose"])[0])
        dt = cfg.dt_s
        names = env.robot.names
        keys = (*names, "centre")
        il, ir = clf.sensors.index(cfg.left), clf.sensors.index(cfg.right)
        check_every = max(1, round(cfg.check_every_s / dt))
        traj_every = max(1, round(cfg.trajectory_dt_s / dt))
        n_max = math.ceil(self.max_sim_s / dt - 1e-9)
        on_counts = dict.fromkeys(keys, 0)
        state_steps = {s.value: 0 for s in FollowerState}
        traj, traj_t, traj_lap, lap_times = [], [], [], []
        exits, exit_times, exit_sides = [], [], []
        timing = {"classifier": 0.0, "controller": 0.0, "environment": 0.0, "metrics": 0.0}
        left_on = right_on = True  # warm-up: no decision yet, assume on the track
        p_track = None
        off_run = 0.0
        off_centre = both_off = distance = 0.0
        lost_reason = None
        k = 0
        n_turns = 0
        pose = info["pose"]
        latest = None  # the classifier's latest decision (for on_step)
        for k in range(1, n_max + 1):
            t0 = perf()
            d = None if obs is None else clf.push(obs)
            if d is not None:
                left_on, right_on = d.on_track[il], d.on_track[ir]
                p_track = (d.p_track[il], d.p_track[ir])
                latest = d
            t1 = perf()
            v, w = follower.step(left_on, right_on, dt, p_track=p_track)
            state_steps[follower.state.value] += 1
            turns = follower.turn_ins["left"] + follower.turn_ins["right"]
            if turns != n_turns:
                n_turns = turns
                exits.append((pose[0], pose[1]))
                exit_times.append((k - 1) * dt)
                exit_sides.append(follower.side)
            t2 = perf()
            obs, _, terminated, _, info = env.step((v / v_max, w / w_max))
            t3 = perf()
            pose = info["pose"]
            if self.on_step is not None:
                self.on_step(k * dt, pose, latest, follower.state.value)
            on = info["on_track"]
            for key in keys:
                if on[key]:
                    on_counts[key] += 1
            distance += abs(v) * dt
            l_on, r_on = on[cfg.left], on[cfg.right]
            if not on["centre"]:
                off_centre += dt
            if not (l_on or r_on):
                both_off += dt
            off_run = off_run + dt if not any(on.values()) else 0.0
            if k % traj_every == 0:
                traj.append(pose)
                traj_t.append(k * dt)
                traj_lap.append(laps.laps)
            if terminated:
                lost_reason = "left the map"
            elif off_run > cfg.lost_after_s:
                lost_reason = f"off the track for more than {cfg.lost_after_s:g} s"
            elif k % check_every == 0:
                s_m, dist = self.locate(pose)
                new = laps.update(s_m)
                if new:
                    lap_times.extend([k * dt] * new)
                    self.progress(new)
                if dist > cfg.lost_distance_m:
                    lost_reason = (f"{dist:.1f} m from the centreline (more than "
                                   f"{cfg.lost_distance_m:g} m)")
            timing["classifier"] += t1 - t0
            timing["controller"] += t2 - t1
            timing["environment"] += t3 - t2
            timing["metrics"] += perf() - t3
            if lost_reason is not None or laps.laps >= self.loops:
                break
        if lost_reason is not None:
            logger.warning("lost after %d loops at t = %.1f s: %s", laps.laps, k * dt,
                           lost_reason)
        corner_exits = 0
        if self.corner is not None and exits:
            dist = np.linalg.norm(np.asarray(exits) - self.corner, axis=1)
            corner_exits = int(np.sum(dist <= cfg.corner_radius_m))
        return ContourResult(
            loops=laps.laps,
            target_loops=self.loops,
            lost=lost_reason is not None,
            lost_reason=lost_reason,
            sim_seconds=k * dt,
            wall_seconds=time.perf_counter() - wall0,
            on_track={key: on_counts[key] / max(k, 1) for key in keys},
            time_off_track_s=off_centre,
            both_off_s=both_off,
            distance_m=distance,
            backward_m=laps.backward_m,
            lap_times_s=tuple(lap_times),
            n_decisions=clf.n_decisions,
            turn_ins=dict(follower.turn_ins),
            corner_exits=corner_exits,
            give_ups=follower.give_ups,
            state_seconds={s: n * dt for s, n in state_steps.items()},
            timing_s=timing,
            seed=self.seed,
            trajectory=np.array(traj).reshape(-1, 3),
            trajectory_time_s=np.array(traj_t, dtype=float),
            trajectory_lap=np.array(traj_lap, dtype=int),
            exits_xy=np.array(exits, dtype=float).reshape(-1, 2),
            exits_time_s=np.array(exit_times, dtype=float),
            exits_side=tuple(exit_sides),
            left=cfg.left,
            right=cfg.right,
        )
