"""One exploration episode of the simulated CrunchBot, and a filter tracked along it.

:func:`simulate_episode` drives the :class:`~feeler.sim.whiskerbot.WhiskerBot` with the
body-whisk :class:`~feeler.control.explore.Explorer` and records, every inference step (0.1 s,
the paper's result rate), the true pose, the odometry increment delivered (NaN while a whisk
holds the reports back: the next report carries the integrated motion) and the observation.
Every filter then runs on the *same* stream (:func:`track`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from feeler.body import TactileObservation
from feeler.control.explore import ExploreConfig, Explorer
from feeler.errors import ParameterError
from feeler.sim.observers import Observer
from feeler.sim.whiskerbot import OdometryNoise, WhiskerBot, compose_increment, random_free_pose
from feeler.world.world import World

__all__ = ["Episode", "dead_reckoning", "kidnap_pose", "simulate_episode", "track"]


@dataclass(frozen=True, eq=False)
class Episode:
    """What happened in one run, step by step (``n`` inference steps).

    Attributes
    ----------
    times_s : ndarray, shape (n,)
    truth : ndarray, shape (n + 1, 3)
        True pose before the first step and after every step.
    odometry : ndarray, shape (n, 3)
        Increment delivered at each step (previous robot frame); NaN rows: none delivered.
    observations : tuple of TactileObservation, length n
    whisking : ndarray of bool, shape (n,)
    kidnap_step : int
        Step after which the robot was moved (-1: never).
    whisks : int
    """

    times_s: np.ndarray
    truth: np.ndarray
    odometry: np.ndarray
    observations: tuple[TactileObservation, ...]
    whisking: np.ndarray
    kidnap_step: int
    whisks: int


def kidnap_pose(world: World, bot: WhiskerBot, pose: np.ndarray, rng: np.random.Generator,
                distance_m: float = 1.0) -> np.ndarray:
    """A free pose on the map exactly ``distance_m`` from ``pose`` (same heading), in a random
    direction."""
    for a in rng.permutation(np.linspace(-math.pi, math.pi, 72, endpoint=False)):
        p = pose + np.array([distance_m * math.cos(a), distance_m * math.sin(a), 0.0])
        xy = p[None, :2]
        if (world.terrain_at(xy)[0] >= 0  # on the map: inside the walls
                and world.distance_to_solid(xy)[0] >= bot.radius_m + 0.05
                and not world.point_in_obstacle(xy)[0]):
            return p
    raise ParameterError(f"no free pose {distance_m:g} m from {pose.tolist()} to kidnap to")


def simulate_episode(world: World, observer: Observer, *, seconds: float, rng: np.random.Generator,
                     dt_s: float = 0.1, tile_m: float | None = 0.5, kidnap_at_s: float | None = None,
                     odometry_noise: OdometryNoise | None = None,
                     explore: ExploreConfig | None = None,
                     start: np.ndarray | None = None) -> Episode:
    """Explore ``world`` for ``seconds`` and record the stream the filters see.

    Parameters
    ----------
    world : World
    observer : Observer
        The full or fast observation chain.
    seconds : float
    rng : numpy.random.Generator
        Spawned for the start pose, the robot (odometry, catches), the explorer and a kidnap.
    dt_s : float
        Inference (and control) period, s.
    tile_m : float, optional
        Tile side for the floor whiskers' catches on tile steps.
    kidnap_at_s : float, optional
        Move the robot 1 m (:func:`kidnap_pose`) at this time, unknown to its odometry.
    start : ndarray, shape (3,), optional
        Start pose (default: uniform over the free arena, 0.3 m from every solid).
    """
    g_start, g_bot, g_explore, g_kidnap = rng.spawn(4)
    bot = WhiskerBot(world, odometry_noise=odometry_noise, tile_m=tile_m)
    pose0 = random_free_pose(world, g_start, clearance_m=0.3) if start is None else start
    bot.reset(pose0, rng=g_bot)
    explorer = Explorer(explore, rng=g_explore, object_angle_rad=bot.layout.object_angle_rad)
    n = int(round(seconds / dt_s))
    truth = np.empty((n + 1, 3))
    truth[0] = bot.pose
    odo = np.full((n, 3), np.nan)
    whisking = np.zeros(n, dtype=bool)
    observations = []
    contacts = np.isfinite(bot.object_distances())
    bumped = False
    kidnap_step = -1 if kidnap_at_s is None else int(round(kidnap_at_s / dt_s)) - 1
    for k in range(n):
        cmd = explorer.step(contacts, bumped, dt_s)
        bumped, trace = bot.step(cmd.v_mps, cmd.omega_radps, dt_s)
        if k == kidnap_step:
            bot.teleport(kidnap_pose(world, bot, bot.pose, g_kidnap))
        obs = observer.observe(bot, trace, classify=cmd.classify and not cmd.whisking,
                               time_s=(k + 1) * dt_s)
        if not cmd.whisking:
            odo[k] = bot.odometry_report()
        whisking[k] = cmd.whisking
        contacts = np.isfinite(obs.distance_m)
        observations.append(obs)
        truth[k + 1] = bot.pose
    return Episode(dt_s * np.arange(1, n + 1), truth, odo, tuple(observations), whisking,
                   kidnap_step, explorer.whisks)


def dead_reckoning(start: np.ndarray, odometry: np.ndarray) -> np.ndarray:
    """Poses ``(n, 3)`` integrated from ``start`` by the delivered increments (NaN rows skipped)."""
    out = np.empty((len(odometry), 3))
    p = np.asarray(start, dtype=float)
    for k, inc in enumerate(odometry):
        if np.isfinite(inc).all():
            p = compose_increment(p, inc)
        out[k] = p
    return out


def track(filt, episode: Episode, *, seed: int, pose: np.ndarray | None,
          cov: np.ndarray | None,
          on_step: Callable[[int], None] | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """Run a filter along an episode.

    A step whose odometry is held back (NaN: a body whisk) is neither predicted nor observed:
    the robot moved by an amount the filter has not been told, so its observation belongs to a
    pose the belief does not describe (comparing it with the belief drags the belief toward
    the poses that explain a whisker swept past the object). The next report carries the
    integrated motion and its observation is used again.

    Returns
    -------
    means : ndarray, shape (n, 3)
        Belief mean after each step.
    sds : ndarray, shape (n, 3)
        Square roots of the covariance's diagonal.
    ms_per_step : float
        Mean time of ``predict`` + ``update``, ms.
    """
    filt.reset(seed, pose=pose, cov=cov)
    n = len(episode.observations)
    means, sds = np.empty((n, 3)), np.empty((n, 3))
    spent = 0.0
    for k in range(n):
        t0 = time.perf_counter()
        inc = episode.odometry[k]
        if np.isfinite(inc).all():
            filt.predict(inc)
            filt.update(episode.observations[k])
        spent += time.perf_counter() - t0
        m, c = filt.estimate()
        means[k] = m
        sds[k] = np.sqrt(np.clip(np.diag(c), 0, None))
        if on_step is not None:
            on_step(k)
    return means, sds, 1000.0 * spent / max(n, 1)
