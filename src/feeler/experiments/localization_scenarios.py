"""The paper's localisation scenes: the boundary crossing, single-observation likelihood maps,
and a run where the single-Gaussian fovea fails and a multi-modal filter does not.

* :func:`boundary_crossing` — TAROS 2011's first full test: a straight run over a vinyl → rough
  carpet boundary, the belief started 0.2 m behind the truth; the belief jumps closer when the
  floor whiskers cross.
* :func:`likelihood_maps` — the likelihood of single observations (full chain) over the arena
  at the true heading (the paper's Fig. 6): non-Gaussian and non-smooth.
* :func:`fovea_failure` — the same exploration streams tracked by the foveal, multi-hypothesis
  and particle filters; the first seed where the fovea ends lost (> 0.15 m) and another filter
  does not is the figure, and the rates over all seeds are stated beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from feeler._validation import check_int, check_real
from feeler.body import CRUNCHBOT_LAYOUT
from feeler.errors import ParameterError
from feeler.experiments.localization import (
    CONVERGED_M,
    LocalizationConfig,
    arena_figure_data,
    build_setup,
    filter_motion_noise,
)
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.experiments.tactile_chain import arena_confusion, make_observer, train_tactile_chain
from feeler.experiments.tactile_episode import simulate_episode, track
from feeler.localization import FILTERS, LikelihoodTables
from feeler.localization.likelihood import ObservationModel
from feeler.sim.whiskerbot import OdometryNoise, WhiskerBot
from feeler.world import TerrainMap, Wall, World

__all__ = ["BoundaryConfig", "FoveaFailureConfig", "MapsConfig", "boundary_crossing",
           "fovea_failure", "likelihood_maps"]


def _check_filters(filters) -> tuple[str, ...]:
    out = tuple(filters)
    if not out:
        raise ParameterError("filters must name at least one filter, got none")
    for f in out:
        if f not in FILTERS:
            raise ParameterError(f"unknown filter {f!r}; valid: {', '.join(FILTERS.names())}")
    return out


@dataclass(frozen=True)
class BoundaryConfig:
    """A straight run across a vinyl → rough carpet boundary at ``boundary_x_m``.

    Attributes
    ----------
    filters : tuple of str
    runs : int
        Repetitions (new noise each).
    seconds : float
    behind_m : float
        The belief starts this far behind the truth, m (the paper: 0.2).
    speed_mps : float
    seed : int
    cell_m, n_headings : float, int
        Resolution of the likelihood tables.
    """

    filters: tuple[str, ...] = ("foveal", "multi", "particle")
    runs: int = 10
    seconds: float = 7.0
    behind_m: float = 0.2
    boundary_x_m: float = 1.5
    speed_mps: float = 0.2
    seed: int = 0
    cell_m: float = 0.02
    n_headings: int = 64

    def __post_init__(self) -> None:
        object.__setattr__(self, "filters", _check_filters(self.filters))
        check_int("runs", self.runs, low=1)
        check_real("cell_m", self.cell_m, low=0, low_open=True)
        check_real("seconds", self.seconds, low=0, low_open=True)
        check_real("behind_m", self.behind_m, low=0)
        check_real("speed_mps", self.speed_mps, low=0, low_open=True)
        check_real("boundary_x_m", self.boundary_x_m, low=0.5, high=2.0)
        check_int("seed", self.seed, low=0)


def _split_world(boundary_x_m: float) -> World:
    res, size = 0.01, 2.5
    n = round(size / res)
    ids = np.zeros((n, n), dtype=np.int16)
    ids[:, round(boundary_x_m / res):] = 2
    floor = TerrainMap(ids, resolution_m=res, legend=("vinyl", "smooth_carpet", "rough_carpet"))
    c = [(0.0, 0.0), (size, 0.0), (size, size), (0.0, size)]
    return World(floor, walls=tuple(Wall(c[i], c[(i + 1) % 4]) for i in range(4)))


def boundary_crossing(config: BoundaryConfig, *, command: str | None = None) -> ExperimentRecord:
    """The vinyl → rough carpet crossing; numbers: along-track errors before and after."""
    cfg = config
    world = _split_world(cfg.boundary_x_m)
    chain = train_tactile_chain(textures=tuple(world.terrain.legend), seed=cfg.seed)
    tables = LikelihoodTables.from_world(
        world, cell_m=cfg.cell_m, n_headings=cfg.n_headings,
        model=ObservationModel(confusion=arena_confusion(chain)))
    motion = filter_motion_noise(OdometryNoise())
    x0 = 0.6
    start = np.array([x0, 1.25, 0.0])
    floor_x = float(CRUNCHBOT_LAYOUT.floor_xy_m[0, 0])  # floor tips ahead of the axle, m
    crossing_s = (cfg.boundary_x_m - x0 - floor_x) / cfg.speed_mps
    n = int(round(cfg.seconds / 0.1))
    along: dict[str, list] = {f: [] for f in cfg.filters}
    for seq in np.random.SeedSequence(cfg.seed).spawn(cfg.runs):
        g_bot, g_obs, g_f = np.random.default_rng(seq).spawn(3)
        bot = WhiskerBot(world, odometry_noise=OdometryNoise(), tile_m=0.5)
        bot.reset(start, rng=g_bot)
        observer = make_observer(chain, "full", g_obs)
        truth, odo, obs = np.empty((n, 3)), np.empty((n, 3)), []
        for k in range(n):
            _, trace = bot.step(cfg.speed_mps, 0.0, 0.1)
            obs.append(observer.observe(bot, trace, classify=True, time_s=0.1 * (k + 1)))
            odo[k] = bot.odometry_report()
            truth[k] = bot.pose
        ep = _StraightEpisode(odo, tuple(obs))
        seed = int(g_f.integers(2**31))
        for f in cfg.filters:
            filt = FILTERS.get(f)(tables, motion)
            means, _, _ = track(filt, ep, seed=seed, pose=start - [cfg.behind_m, 0.0, 0.0],
                                cov=np.diag([0.1, 0.1, 0.05]) ** 2)
            along[f].append(means[:, 0] - truth[:, 0])
    times = 0.1 * np.arange(1, n + 1)
    before = (times > crossing_s - 1.0) & (times <= crossing_s)
    after = (times > crossing_s + 1.0) & (times <= crossing_s + 2.0)
    numbers = {"crossing_s": crossing_s, "runs": cfg.runs, "behind_m": cfg.behind_m}
    for f, a in along.items():
        a = np.abs(np.array(a))
        numbers[f] = {"along_error_before_m": float(np.median(a[:, before])),
                      "along_error_after_m": float(np.median(a[:, after])),
                      "along_error_final_m": float(np.median(a[:, -1]))}
    figures = {"times_s": times, "crossing_s": crossing_s,
               "along_error_m": {f: np.array(a) for f, a in along.items()}}
    desc = (f"Straight run at {cfg.speed_mps:g} m/s over a vinyl → rough carpet boundary at "
            f"x = {cfg.boundary_x_m:g} m, belief started {cfg.behind_m:g} m behind, full "
            f"observation chain, {cfg.runs} runs, seed {cfg.seed}. Errors: |belief − truth| "
            "along the run, medians over runs, in the second before the floor whiskers cross "
            "and the second from 1 s after.")
    return ExperimentRecord("localization_boundary", cfg, numbers,
                            provenance(cfg.seed, command=command), figures, desc)


@dataclass(frozen=True, eq=False)
class _StraightEpisode:
    odometry: np.ndarray
    observations: tuple


@dataclass(frozen=True)
class MapsConfig:
    """Single-observation likelihood maps over the arena.

    Attributes
    ----------
    poses : tuple of (x_m, y_m, theta_rad)
        Where the robot observes (default, for arena 0: inside a tile, on a tile corner,
        facing an obstacle).
    arena_seed, seed : int
    cell_m, n_headings : float, int
        Resolution of the likelihood tables.
    """

    poses: tuple[tuple[float, float, float], ...] = ((0.75, 1.75, 0.3), (2.0, 2.0, 0.8),
                                                     (1.76, 1.25, 3.1))
    arena_seed: int = 0
    seed: int = 0
    cell_m: float = 0.02
    n_headings: int = 64

    def __post_init__(self) -> None:
        if not self.poses:
            raise ParameterError("poses must hold at least one pose, got none")
        check_int("seed", self.seed, low=0)


def _modes(m: np.ndarray) -> int:
    peaks = (m == ndimage.maximum_filter(m, size=5)) & (m >= 0.5 * m.max())
    return int(ndimage.label(peaks)[1])


def _gaussian_tv(m: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> float:
    """Total variation between a normalised map and the Gaussian of its mean and covariance."""
    p = m / m.sum()
    X, Y = np.meshgrid(xs, ys)
    mu = np.array([(p * X).sum(), (p * Y).sum()])
    d = np.stack([X - mu[0], Y - mu[1]], axis=-1)
    cov = np.einsum("ij,ijk,ijl->kl", p, d, d) + 1e-9 * np.eye(2)
    q = np.exp(-0.5 * np.einsum("ijk,kl,ijl->ij", d, np.linalg.inv(cov), d))
    q /= q.sum()
    return float(0.5 * np.abs(p - q).sum())


def likelihood_maps(config: MapsConfig, *, command: str | None = None) -> ExperimentRecord:
    """Likelihood of one full-chain observation at each position (true heading)."""
    cfg = config
    setup = build_setup(LocalizationConfig(seed=cfg.seed, arena_seed=cfg.arena_seed,
                                           cell_m=cfg.cell_m, n_headings=cfg.n_headings))
    tables = setup.tables
    g_bot, g_obs = np.random.default_rng(cfg.seed).spawn(2)
    observer = make_observer(setup.chain, "full", g_obs)
    maps, labels, numbers = [], [], {"maps": []}
    for pose in cfg.poses:
        bot = WhiskerBot(setup.arena.world, tile_m=setup.arena.tile_m)
        bot.reset(np.array(pose, dtype=float) - [0.02 * math.cos(pose[2]),
                                                 0.02 * math.sin(pose[2]), 0.0], rng=g_bot)
        _, trace = bot.step(0.2, 0.0, 0.1)  # a genuine 100 ms brush up to the pose
        obs = observer.observe(bot, trace, classify=True, time_s=0.1)
        ll = tables.log_likelihood_grid(obs)
        h = int(np.argmin(np.abs(np.angle(np.exp(1j * (tables.headings_rad - bot.pose[2]))))))
        lmap = np.exp(np.where(np.isfinite(ll[h]), ll[h] - np.nanmax(ll[h][np.isfinite(ll[h])]),
                               -np.inf))
        maps.append(lmap)
        tex = [obs.textures[i] for i in np.nanargmax(obs.texture_loglik, axis=1)]
        hits = int(np.isfinite(obs.distance_m).sum())
        labels.append(f"floor: {', '.join(tex)}; {hits} contact(s)")
        numbers["maps"].append({"pose": bot.pose.tolist(), "modes": _modes(lmap),
                                "gaussian_tv": _gaussian_tv(lmap, tables.xs_m, tables.ys_m),
                                "textures": tex, "contacts": hits})
    c = tables.cell_m
    extent = [tables.xs_m[0] - c / 2, tables.xs_m[-1] + c / 2, tables.ys_m[0] - c / 2,
              tables.ys_m[-1] + c / 2]
    figures = {"maps": np.array(maps), "poses": [m["pose"] for m in numbers["maps"]],
               "labels": labels, "extent_m": extent, "arena": arena_figure_data(setup.arena)}
    desc = ("Likelihood of a single observation (full chain) at every position of the arena at "
            "the true heading, normalised to its maximum. modes: separate local maxima above "
            "half the maximum; gaussian_tv: total variation distance to the Gaussian of the "
            "same mean and covariance (0: Gaussian, 1: disjoint).")
    return ExperimentRecord("localization_maps", cfg, numbers,
                            provenance(cfg.seed, command=command), figures, desc)


@dataclass(frozen=True)
class FoveaFailureConfig:
    """Search seeds for a run the fovea loses and a multi-modal filter keeps.

    Attributes
    ----------
    filters : tuple of str
        The first is the single-Gaussian filter; the others are the alternatives.
    candidates : int
        Seeds tried (0 … candidates − 1 spawned from ``seed``).
    seconds : float
    start_offset_m : float
    observations : {'full', 'fast'}
    seed, arena_seed : int
    cell_m, n_headings : float, int
        Resolution of the likelihood tables.
    """

    filters: tuple[str, ...] = ("foveal", "multi", "particle")
    candidates: int = 8
    seconds: float = 120.0
    start_offset_m: float = 0.2
    observations: str = "fast"
    seed: int = 0
    arena_seed: int = 0
    cell_m: float = 0.02
    n_headings: int = 64

    def __post_init__(self) -> None:
        object.__setattr__(self, "filters", _check_filters(self.filters))
        if len(self.filters) < 2:
            raise ParameterError(f"filters must name the fovea and at least one other, got "
                                 f"{self.filters}")
        check_int("candidates", self.candidates, low=1)
        check_real("seconds", self.seconds, low=0, low_open=True)


def fovea_failure(config: FoveaFailureConfig, *, command: str | None = None) -> ExperimentRecord:
    """Track every candidate stream with each filter; pick the first where only the fovea fails."""
    cfg = config
    lcfg = LocalizationConfig(seed=cfg.seed, arena_seed=cfg.arena_seed,
                              observations=cfg.observations, start_offset_m=cfg.start_offset_m,
                              cell_m=cfg.cell_m, n_headings=cfg.n_headings)
    setup = build_setup(lcfg)
    finals = {f: [] for f in cfg.filters}
    chosen, chosen_data = -1, None
    for i, seq in enumerate(np.random.SeedSequence(cfg.seed).spawn(cfg.candidates)):
        g_ep, g_obs, g_start, g_f = np.random.default_rng(seq).spawn(4)
        ep = simulate_episode(setup.arena.world, make_observer(setup.chain, cfg.observations,
                                                               g_obs),
                              seconds=cfg.seconds, rng=g_ep, tile_m=setup.arena.tile_m,
                              odometry_noise=setup.odometry)
        a = g_start.uniform(-math.pi, math.pi)
        pose = ep.truth[0] + [cfg.start_offset_m * math.cos(a), cfg.start_offset_m * math.sin(a),
                              0.0]
        seed = int(g_f.integers(2**31))
        data = {}
        for f in cfg.filters:
            filt = FILTERS.get(f)(setup.tables, setup.motion)
            means, _, _ = track(filt, ep, seed=seed, pose=pose,
                                cov=np.diag([0.15, 0.15, 0.1]) ** 2)
            err = np.hypot(*(means[:, :2] - ep.truth[1:, :2]).T)
            finals[f].append(float(err[-1]))
            data[f] = (means, err)
        lost = finals[cfg.filters[0]][-1] >= CONVERGED_M
        kept = any(finals[f][-1] < CONVERGED_M for f in cfg.filters[1:])
        if chosen < 0 and lost and kept:
            chosen, chosen_data = i, (ep.truth[1:], data)
    numbers = {"candidates": cfg.candidates, "chosen_candidate": chosen,
               "final_error_m": finals,
               "converged_fraction": {f: float(np.mean(np.array(v) < CONVERGED_M))
                                      for f, v in finals.items()}}
    figures = {"arena": arena_figure_data(setup.arena), "found": chosen >= 0}
    if chosen_data is not None:
        truth, data = chosen_data
        figures.update(times_s=0.1 * np.arange(1, len(truth) + 1), truth=truth,
                       mean={f: d[0] for f, d in data.items()},
                       error_m={f: d[1] for f, d in data.items()})
    desc = (f"{cfg.candidates} exploration streams of {cfg.seconds:g} s (seed {cfg.seed}, "
            f"{cfg.observations} observations, belief {cfg.start_offset_m:g} m off), each "
            f"tracked by {', '.join(cfg.filters)}; the figure is the first stream where "
            f"{cfg.filters[0]} ends ≥ {CONVERGED_M:g} m off and another filter does not.")
    return ExperimentRecord("localization_fovea_failure", cfg, numbers,
                            provenance(cfg.seed, command=command), figures, desc)
