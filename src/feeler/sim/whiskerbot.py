"""CrunchBot in simulation: a round differential-drive base carrying six whiskers.

The body (TAROS 2011): an iRobot Create base, a disc of radius 0.17 m, with the whisker layout
of :data:`feeler.body.CRUNCHBOT_LAYOUT` (two floor whiskers at the outer sides, four
object whiskers on the front rim). :class:`WhiskerBot` moves it through a :class:`World`:

* **Drive.** Unicycle kinematics (:func:`~feeler.body.diff_drive_step`) in physics
  sub-steps of ``dt_s / n_substeps``.
* **Collisions.** The body is a disc; a sub-step that would bring it within ``body_radius_m``
  of a wall or obstacle edge (or inside an obstacle) is cut back by bisection to the last free
  fraction: the body stops at the contact, the turn still happens (a disc turns freely), and
  the step is flagged ``bumped`` (the Create's bumper). Whiskers never block: they bend.
* **Odometry** (:class:`OdometryNoise`): wheel odometry integrates a noisy copy of the true
  motion of each sub-step into its own pose; :meth:`WhiskerBot.odometry_report` returns the
  motion since the previous report as an increment ``(dx_m, dy_m, dtheta_rad)`` in the robot's
  frame at that report. Not calling it integrates (the paper's "odometry must be integrated
  so each inference step receives the total motion since the previous one").
* **What the whiskers touch.** :meth:`WhiskerBot.object_distances` ray casts along each
  object whisker (contact distance from its base, ``inf`` beyond the free length);
  the floor whiskers' tips record, per sub-step, the texture under them, their speed and
  whether they are caught on a tile step (:class:`FloorTrace`): crossing a tile border the
  tip catches on the step and deflects strongly for 0.2–1 s (the model of
  :mod:`feeler.synth.whisker`).

The whisker signals and their classification are made from these by the observers of
:mod:`feeler.sim.observers`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from feeler._validation import check_int, check_real
from feeler.body import (
    CRUNCHBOT_LAYOUT,
    WhiskerLayout,
    between_motion,
    compose_motion,
    diff_drive_step_scalar,
    wrap_angle,
)
from feeler.errors import ParameterError
from feeler.world.world import World

__all__ = [
    "FloorTrace",
    "OdometryNoise",
    "WhiskerBot",
    "compose_increment",
    "odometry_error_fractions",
    "random_free_pose",
    "relative_increment",
]

#: Border catches (as :func:`feeler.synth.whisker.whisker_brush_signal` draws them): hold time
#: uniform in this range, s; amplitude ``0.5 exp(0.3 z)`` full scales along the drag, ``±0.3``
#: of it across.
CATCH_HOLD_S = (0.2, 1.0)
CATCH_AMPLITUDE = 0.5
CATCH_SIGMA = 0.3
CATCH_LATERAL = 0.3


@dataclass(frozen=True)
class OdometryNoise:
    """Wheel-odometry error model, calibrated to CrunchBot's "< 5 % on straight lines and turns
    on the spot".

    For a true sub-step of arc length ``ds`` (m) and rotation ``dθ`` (rad) odometry measures

    ``ds' = ds (1 + b_s) + σ_s √|ds| z₁``,
    ``dθ' = dθ (1 + b_θ) + σ_θ √|dθ| z₂ + σ_θs √|ds| z₃``,

    with ``z`` standard normal per sub-step and per-run biases ``b_s ~ N(0, β_s²)``,
    ``b_θ ~ N(0, β_θ²)`` (wheel diameter and wheel base mis-calibrated), drawn at reset.
    The defaults give a 1 m straight line a relative position error of about 2 % (95th
    percentile about 4 %) and a full turn on the spot a relative heading error of about 1 %
    (95th percentile under 3 %): below the paper's 5 %. :func:`odometry_error_fractions`
    measures it.

    Attributes
    ----------
    scale_bias_sd, turn_bias_sd : float
        ``β_s``, ``β_θ`` (fractions).
    distance_sd_per_sqrt_m : float
        ``σ_s``, m per √m.
    turn_sd_per_sqrt_rad : float
        ``σ_θ``, rad per √rad.
    drift_sd_per_sqrt_m : float
        ``σ_θs``, heading drift while driving, rad per √m.
    """

    scale_bias_sd: float = 0.01
    turn_bias_sd: float = 0.01
    distance_sd_per_sqrt_m: float = 0.015
    turn_sd_per_sqrt_rad: float = 0.02
    drift_sd_per_sqrt_m: float = 0.01

    def __post_init__(self) -> None:
        for name in ("scale_bias_sd", "turn_bias_sd", "distance_sd_per_sqrt_m",
                     "turn_sd_per_sqrt_rad", "drift_sd_per_sqrt_m"):
            check_real(name, getattr(self, name), low=0)


def relative_increment(prev: np.ndarray, new: np.ndarray) -> np.ndarray:
    """The motion from pose ``prev`` to pose ``new`` in ``prev``'s frame, ``[dx, dy, dθ]``.

    ``dx, dy = R(-θ_prev) (xy_new - xy_prev)``, ``dθ = wrap(θ_new - θ_prev)``
    (:func:`feeler.body.between_motion`).
    """
    return np.array(between_motion(prev, new))


def compose_increment(pose: np.ndarray, inc: np.ndarray) -> np.ndarray:
    """Pose ``pose`` moved by ``inc = [dx, dy, dθ]`` given in its own frame (inverse of
    :func:`relative_increment`; :func:`feeler.body.compose_motion`, heading wrapped)."""
    return np.array(compose_motion(pose, inc, wrap=True))


@dataclass(frozen=True, eq=False)
class FloorTrace:
    """What the floor-whisker tips went over during one step, per physics sub-step.

    Attributes
    ----------
    texture : ndarray of int, shape (n_floor, n_substeps)
        Terrain id under each tip at the end of each sub-step (legend of the world's terrain);
        -1 off the map.
    speed_mps : ndarray, shape (n_floor, n_substeps)
        Speed of each tip over the ground.
    catch : ndarray, shape (n_floor, n_substeps, 2)
        Deflection offset ``(wx, wy)`` of a catch on a tile step, full scales (0 when free).
    """

    texture: np.ndarray
    speed_mps: np.ndarray
    catch: np.ndarray


def random_free_pose(world: World, rng: np.random.Generator, *, clearance_m: float = 0.25,
                     tries: int = 10_000) -> np.ndarray:
    """A pose drawn uniformly over the positions at least ``clearance_m`` from every solid.

    The bounding box of the walls is sampled; heading uniform in ``[-π, π)``.
    """
    a, b = world.segments
    if len(a) == 0:
        raise ParameterError("world has no walls or obstacles to bound a start pose")
    pts = np.vstack([a, b])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    for _ in range(tries // 100):
        xy = rng.uniform(lo, hi, size=(100, 2))
        ok = (world.distance_to_solid(xy) >= clearance_m) & ~world.point_in_obstacle(xy)
        if ok.any():
            p = xy[np.argmax(ok)]
            return np.array([p[0], p[1], rng.uniform(-math.pi, math.pi)])
    raise ParameterError(
        f"world has no free cell: no position {clearance_m:g} m from every wall and obstacle"
    )


class WhiskerBot:
    """The simulated CrunchBot body: pose, collisions, odometry and what its whiskers touch.

    Parameters
    ----------
    world : World
        Terrain, walls and obstacles.
    layout : WhiskerLayout
        Whisker body plan; its ``body_radius_m`` is the disc the collisions use.
    odometry_noise : OdometryNoise, optional
    tile_m : float, optional
        Side of the floor tiles; crossing a tile border catches a floor whisker on the step
        (None: a seamless floor).
    n_substeps : int, default=4
        Physics sub-steps per :meth:`step`.
    """

    def __init__(self, world: World, layout: WhiskerLayout = CRUNCHBOT_LAYOUT, *,
                 odometry_noise: OdometryNoise | None = None, tile_m: float | None = 0.5,
                 n_substeps: int = 4) -> None:
        if not isinstance(world, World):
            raise ParameterError(f"world must be a World, got {type(world).__name__}")
        if not isinstance(layout, WhiskerLayout):
            raise ParameterError(f"layout must be a WhiskerLayout, got {type(layout).__name__}")
        self.world = world
        self.layout = layout
        self.odometry_noise = odometry_noise or OdometryNoise()
        self.tile_m = None if tile_m is None else check_real("tile_m", tile_m, low=0,
                                                             low_open=True)
        self.n_substeps = check_int("n_substeps", n_substeps, low=1)
        self.radius_m = float(layout.body_radius_m)
        self.pose = np.zeros(3)

    # -- state --------------------------------------------------------------------------

    def reset(self, pose: np.ndarray, *, rng: np.random.Generator) -> None:
        """Place the robot at ``pose`` (must be free) with fresh odometry noise from ``rng``."""
        p = np.asarray(pose, dtype=float)
        if p.shape != (3,) or not np.isfinite(p).all():
            raise ParameterError(f"pose must be 3 finite numbers [x_m, y_m, theta_rad], got {p}")
        if self.collides(p[:2]):
            raise ParameterError(f"pose {p.tolist()} puts the body inside a wall or obstacle")
        self._rng = rng
        n = self.odometry_noise
        self._bias = (n.scale_bias_sd * rng.standard_normal(),
                      n.turn_bias_sd * rng.standard_normal())
        self.pose = p.copy()
        self.pose[2] = wrap_angle(p[2])
        self.odometry_pose = self.pose.copy()
        self._reported = self.odometry_pose.copy()
        self._tips = self.layout.floor_points(self.pose)
        self._tiles = self._tile_of(self._tips)
        self._catch_left_s = np.zeros(self.layout.n_floor)
        self._catch_amp = np.zeros((self.layout.n_floor, 2))

    def teleport(self, pose: np.ndarray) -> None:
        """Move the robot without its odometry noticing (a kidnapping)."""
        p = np.asarray(pose, dtype=float)
        if self.collides(p[:2]):
            raise ParameterError(f"pose {p.tolist()} puts the body inside a wall or obstacle")
        self.pose = np.array([p[0], p[1], wrap_angle(p[2])])
        self._tips = self.layout.floor_points(self.pose)
        self._tiles = self._tile_of(self._tips)

    def collides(self, xy: np.ndarray) -> bool:
        """Whether the body disc centred at ``xy`` overlaps a wall or obstacle."""
        p = np.asarray(xy, dtype=float)[None, :2]
        return bool(self.world.distance_to_solid(p)[0] < self.radius_m
                    or self.world.point_in_obstacle(p)[0])

    def _tile_of(self, xy: np.ndarray) -> np.ndarray:
        if self.tile_m is None:
            return np.zeros((len(xy), 2), dtype=np.int64)
        return np.floor(xy / self.tile_m).astype(np.int64)

    # -- motion -------------------------------------------------------------------------

    def step(self, v_mps: float, omega_radps: float, dt_s: float) -> tuple[bool, FloorTrace]:
        """Drive at ``(v, ω)`` for ``dt_s``; returns ``(bumped, floor trace)``."""
        dt = check_real("dt_s", dt_s, low=0, low_open=True) / self.n_substeps
        n_f = self.layout.n_floor
        tex = np.empty((n_f, self.n_substeps), dtype=np.int64)
        speed = np.empty((n_f, self.n_substeps))
        catch = np.zeros((n_f, self.n_substeps, 2))
        bumped = False
        for k in range(self.n_substeps):
            x, y, th = self.pose
            new = diff_drive_step_scalar(x, y, th, v_mps, omega_radps, dt)
            frac = 1.0
            if v_mps != 0.0 and self.collides(np.array(new[:2])):
                bumped = True
                lo, hi = 0.0, 1.0
                for _ in range(8):
                    mid = 0.5 * (lo + hi)
                    trial = diff_drive_step_scalar(x, y, th, mid * v_mps, omega_radps, dt)
                    if self.collides(np.array(trial[:2])):
                        hi = mid
                    else:
                        lo = mid
                frac = lo
                new = diff_drive_step_scalar(x, y, th, frac * v_mps, omega_radps, dt)
            self.pose = np.array(new)
            self._odometry(frac * v_mps * dt, omega_radps * dt, dt)
            tips = self.layout.floor_points(self.pose)
            speed[:, k] = np.hypot(*(tips - self._tips).T) / dt
            tiles = self._tile_of(tips)
            crossed = np.any(tiles != self._tiles, axis=1)
            self._tips, self._tiles = tips, tiles
            self._catch_left_s -= dt
            for i in np.flatnonzero(crossed):
                g = self._rng
                self._catch_left_s[i] = g.uniform(*CATCH_HOLD_S)
                a = CATCH_AMPLITUDE * math.exp(CATCH_SIGMA * g.standard_normal())
                self._catch_amp[i] = (a, CATCH_LATERAL * a * g.choice([-1.0, 1.0]))
            held = self._catch_left_s > 0
            catch[held, k] = self._catch_amp[held]
            tex[:, k] = self.world.terrain_at(tips)
        return bumped, FloorTrace(tex, speed, catch)

    def _odometry(self, ds: float, dth: float, dt: float) -> None:
        n, g = self.odometry_noise, self._rng
        z = g.standard_normal(3)
        ds_m = ds * (1 + self._bias[0]) + n.distance_sd_per_sqrt_m * math.sqrt(abs(ds)) * z[0]
        dth_m = (dth * (1 + self._bias[1]) + n.turn_sd_per_sqrt_rad * math.sqrt(abs(dth)) * z[1]
                 + n.drift_sd_per_sqrt_m * math.sqrt(abs(ds)) * z[2])
        x, y, th = self.odometry_pose
        self.odometry_pose = np.array(diff_drive_step_scalar(x, y, th, ds_m / dt, dth_m / dt, dt))

    def odometry_report(self) -> np.ndarray:
        """Odometry since the previous report, ``[dx_m, dy_m, dtheta_rad]`` in that report's
        robot frame (as measured, with noise)."""
        inc = relative_increment(self._reported, self.odometry_pose)
        self._reported = self.odometry_pose.copy()
        return inc

    # -- contacts -----------------------------------------------------------------------

    def object_distances(self) -> np.ndarray:
        """Contact distance along each object whisker from its base, m; ``inf`` if free."""
        origins, _ = self.layout.object_rays(self.pose)
        angles = self.pose[2] + self.layout.object_angle_rad
        return self.world.ray_cast(origins, angles, max_range_m=self.layout.whisker_length_m)


def odometry_error_fractions(noise: OdometryNoise, rng: np.random.Generator, *, runs: int = 200,
                             line_m: float = 1.0, turn_rad: float = 2 * math.pi,
                             n_steps: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """Measure the odometry error model the way the paper states it.

    Returns
    -------
    line, turn : ndarray, shape (runs,)
        Relative position error ``|Δxy| / line_m`` after a straight line, and relative heading
        error ``|Δθ| / turn_rad`` after a turn on the spot, one per run.
    """
    from feeler.world.terrain import TerrainMap

    floor = TerrainMap(np.zeros((4, 4), dtype=np.int16), resolution_m=10.0, legend=("floor",))
    bot = WhiskerBot(World(floor), odometry_noise=noise, tile_m=None, n_substeps=1)
    line, turn = np.empty(runs), np.empty(runs)
    for i in range(runs):
        bot.reset(np.array([1.0, 1.0, 0.0]), rng=rng)
        for _ in range(n_steps):
            bot.step(line_m / n_steps, 0.0, 1.0)
        line[i] = np.hypot(*(bot.odometry_pose[:2] - bot.pose[:2])) / line_m
        bot.reset(np.array([1.0, 1.0, 0.0]), rng=rng)
        for _ in range(n_steps):
            bot.step(0.0, turn_rad / n_steps, 1.0)
        err = wrap_angle(bot.odometry_pose[2] - bot.pose[2])
        turn[i] = abs(err) / turn_rad
    return line, turn
