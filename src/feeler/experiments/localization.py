"""Tactile localisation of the simulated CrunchBot on its tiled arena (TAROS 2011, §4).

The robot explores a CrunchBot arena (:func:`feeler.world.make_arena`) with body whisks; a
filter from :data:`feeler.localization.FILTERS` estimates its pose from the odometry and the
whiskers' observations (the full chain or its calibrated fast imitation,
:mod:`feeler.experiments.tactile_chain`). Every filter of one seed runs on the same stream.

Starts: ``tracked`` — the belief 0.2 m from the truth (random direction, covariance 0.15 m,
0.15 m, 0.1 rad); ``global`` — uniform over the free arena (the filters that cannot start
globally, ``foveal``, ``ekf`` and ``odometry``, get the uniform distribution's mean and
covariance, which they cannot use); ``kidnapped`` — tracked, and the robot is moved 1 m at
half time without telling the filter.

Numbers (the ``feeler sim localize`` contract): ``median_error_m`` is the median over runs of
each run's median position error after the first 10 s; ``p90_error_m`` the 90th percentile of
all those per-step errors pooled over runs; ``final_error_m`` each run's last position error;
``heading_median_error_rad`` like ``median_error_m`` for the heading; ``converged_fraction``
the runs whose final error is < 0.15 m; ``ms_per_step`` the mean time of one predict + update;
``odometry_*`` the same for dead reckoning from the tracked start belief.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from joblib import Parallel, delayed

from feeler._validation import check_choice, check_int, check_odd, check_real
from feeler.body import CRUNCHBOT_LAYOUT, wrap_angle
from feeler.errors import ParameterError
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.experiments.tactile_chain import (
    TactileChain,
    arena_confusion,
    make_observer,
    train_tactile_chain,
)
from feeler.experiments.tactile_episode import dead_reckoning, simulate_episode, track
from feeler.localization import FILTERS, LikelihoodTables, MotionNoise
from feeler.localization.likelihood import ObservationModel
from feeler.sim.whiskerbot import OdometryNoise
from feeler.world import Arena, make_arena

__all__ = [
    "CONTRACT_KEYS",
    "STARTS",
    "LocalizationConfig",
    "build_setup",
    "filter_motion_noise",
    "run",
]

STARTS = ("tracked", "global", "kidnapped")
OBSERVATIONS = ("full", "fast")
TEXTURE_TERMS = ("confusion", "loglik")
CONTRACT_KEYS = (
    "filter", "start", "runs", "seconds", "median_error_m", "p90_error_m", "final_error_m",
    "heading_median_error_rad", "converged_fraction", "ms_per_step", "odometry_median_error_m",
    "odometry_final_error_m",
)
SETTLE_S = 10.0
CONVERGED_M = 0.15
#: Every how many steps the figures keep a pose.
FIGURE_EVERY = 5


@dataclass(frozen=True)
class LocalizationConfig:
    """One localisation experiment.

    Attributes
    ----------
    filter : str
        A name of :data:`feeler.localization.FILTERS`.
    start : {'tracked', 'global', 'kidnapped'}
    runs : int
    seconds : float
        Length of each run, s.
    seed : int
        Root seed: whiskers and their estimators, and (spawned per run) the start, the robot,
        the explorer, the observation noise and the filter.
    observations : {'full', 'fast'}
    grid_size : int
        Cells per axis of the foveal grid (``foveal`` and ``multi``), odd, >= 3.
    cell_m, n_headings : float, int
        Resolution of the likelihood tables.
    start_offset_m : float
        Distance of the tracked start belief from the truth, m.
    texture_term : {'confusion', 'loglik'}
        The filters' texture likelihood: the classifier's measured confusion in the arena, or
        its own (normalised) log-likelihoods as the paper passes them.
    arena_seed : int
        Seed of the arena's layout (one arena for all runs).
    n_jobs : int
        Runs in parallel (joblib processes).
    fovea_sigmas : float
        The ``foveal`` and ``multi`` filters' fovea spans this many prior standard deviations
        per axis, at most the paper's 0.25 m and ±π/4 (``n_sigma`` of
        :class:`~feeler.localization.FovealFilter`); 0 = the paper's fixed fovea.
    filter_params : tuple of (str, value)
        Extra keyword parameters of the filter.
    """

    filter: str = "foveal"
    start: str = "tracked"
    runs: int = 5
    seconds: float = 300.0
    seed: int = 0
    observations: str = "fast"
    grid_size: int = 11
    cell_m: float = 0.02
    n_headings: int = 64
    start_offset_m: float = 0.2
    texture_term: str = "confusion"
    arena_seed: int = 0
    n_jobs: int = 1
    fovea_sigmas: float = 3.0
    filter_params: tuple[tuple[str, Any], ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        check_choice("filter", self.filter, FILTERS.names())
        check_choice("start", self.start, STARTS)
        check_choice("observations", self.observations, OBSERVATIONS)
        check_choice("texture_term", self.texture_term, TEXTURE_TERMS)
        check_int("runs", self.runs, low=1)
        check_real("seconds", self.seconds, low=0, low_open=True)
        check_int("seed", self.seed, low=0)
        check_int("arena_seed", self.arena_seed, low=0)
        check_odd("grid_size", self.grid_size, low=3)
        check_real("cell_m", self.cell_m, low=0, low_open=True)
        check_int("n_headings", self.n_headings, low=4)
        check_real("start_offset_m", self.start_offset_m, low=0)
        check_int("n_jobs", self.n_jobs, low=1)
        check_real("fovea_sigmas", self.fovea_sigmas, low=0)
        if self.start == "kidnapped" and self.seconds < 2 * SETTLE_S:
            raise ParameterError(f"seconds must be >= {2 * SETTLE_S:g} for a kidnapped start "
                                 f"(the kidnap is at half time), got {self.seconds!r}")


def filter_motion_noise(noise: OdometryNoise, *, step_m: float = 0.02,
                        step_rad: float = 0.08) -> MotionNoise:
    """A :class:`~feeler.localization.MotionNoise` (standard deviations linear in the step)
    matching :class:`~feeler.sim.whiskerbot.OdometryNoise` (random walk + bias) at a typical
    step: ``step_m`` (0.2 m/s for 0.1 s) and ``step_rad`` (0.8 rad/s for 0.1 s)."""
    return MotionNoise(
        trans_per_m=math.hypot(noise.distance_sd_per_sqrt_m / math.sqrt(step_m),
                               noise.scale_bias_sd),
        lateral_per_m=noise.drift_sd_per_sqrt_m * math.sqrt(step_m),
        rot_per_rad=math.hypot(noise.turn_sd_per_sqrt_rad / math.sqrt(step_rad),
                               noise.turn_bias_sd),
        drift_rad_per_m=noise.drift_sd_per_sqrt_m / math.sqrt(step_m),
    )


@dataclass(frozen=True, eq=False)
class _Setup:
    arena: Arena
    chain: TactileChain
    tables: LikelihoodTables
    motion: MotionNoise
    odometry: OdometryNoise


def build_setup(cfg: LocalizationConfig) -> _Setup:
    """The arena, the trained chain, the likelihood tables and the filters' motion noise.

    Cached per process on what they depend on (arena seed, seed, table resolution, texture
    term), so the filters of one seed share them.
    """
    return _setup(cfg.arena_seed, cfg.seed, cfg.cell_m, cfg.n_headings, cfg.texture_term)


@functools.lru_cache(maxsize=2)
def _setup(arena_seed: int, seed: int, cell_m: float, n_headings: int,
           texture_term: str) -> _Setup:
    arena = make_arena(rng=np.random.default_rng(arena_seed))
    chain = train_tactile_chain(textures=tuple(arena.world.terrain.legend), seed=seed)
    conf = arena_confusion(chain) if texture_term == "confusion" else None
    model = ObservationModel(confusion=conf)
    tables = LikelihoodTables.from_arena(arena, CRUNCHBOT_LAYOUT, cell_m=cell_m,
                                         n_headings=n_headings, model=model)
    odo = OdometryNoise()
    return _Setup(arena, chain, tables, filter_motion_noise(odo), odo)


def _filter_kwargs(cfg: LocalizationConfig) -> dict[str, Any]:
    kw = dict(cfg.filter_params)
    if cfg.filter in ("foveal", "multi"):
        kw.setdefault("n_cells", cfg.grid_size)
        if cfg.fovea_sigmas > 0:
            kw.setdefault("n_sigma", cfg.fovea_sigmas)
    return kw


def _start_belief(cfg: LocalizationConfig, truth0: np.ndarray,
                  rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    a = rng.uniform(-math.pi, math.pi)
    pose = truth0 + np.array([cfg.start_offset_m * math.cos(a),
                              cfg.start_offset_m * math.sin(a), 0.0])
    return pose, np.diag([0.15, 0.15, 0.1]) ** 2


def _one_run(cfg: LocalizationConfig, setup: _Setup, seq: np.random.SeedSequence,
             on_step: Callable[[int, Any, Any], None] | None = None) -> dict:
    g_ep, g_obs, g_start, g_filter = np.random.default_rng(seq).spawn(4)
    observer = make_observer(setup.chain, cfg.observations, g_obs)
    episode = simulate_episode(
        setup.arena.world, observer, seconds=cfg.seconds, rng=g_ep, tile_m=setup.arena.tile_m,
        kidnap_at_s=cfg.seconds / 2 if cfg.start == "kidnapped" else None,
        odometry_noise=setup.odometry)
    tracked_pose, tracked_cov = _start_belief(cfg, episode.truth[0], g_start)
    cls = FILTERS.get(cfg.filter)
    filt = cls(setup.tables, setup.motion, **_filter_kwargs(cfg))
    pose, cov = tracked_pose, tracked_cov
    if cfg.start == "global":
        if getattr(cls, "global_start", False):
            pose = cov = None
        else:  # the uniform distribution's moments: all a local filter can take
            s = setup.arena.size_m
            pose = np.array([s / 2, s / 2, 0.0])
            cov = np.diag([s * s / 12, s * s / 12, math.pi**2 / 3])
    hook = None if on_step is None else (lambda k: on_step(k, episode, filt))
    means, sds, ms = track(filt, episode, seed=int(g_filter.integers(2**31)), pose=pose,
                           cov=cov, on_step=hook)
    truth = episode.truth[1:]
    dr = dead_reckoning(tracked_pose, episode.odometry)
    return {
        "err": np.hypot(*(means[:, :2] - truth[:, :2]).T),
        "head": np.abs(wrap_angle(means[:, 2] - truth[:, 2])),
        "dr_err": np.hypot(*(dr[:, :2] - truth[:, :2]).T),
        "ms": ms, "truth": truth[::FIGURE_EVERY], "mean": means[::FIGURE_EVERY],
        "dr": dr[::FIGURE_EVERY], "sd": sds[::FIGURE_EVERY], "whisks": episode.whisks,
        "whisking_fraction": float(episode.whisking.mean()),
        "kidnap_step": episode.kidnap_step,
    }


def summarise(cfg: LocalizationConfig, results: list[dict], dt_s: float = 0.1) -> dict[str, Any]:
    """The contract numbers from the per-run results."""
    n = len(results[0]["err"])
    settle = int(round(SETTLE_S / dt_s))
    sl = slice(settle if settle < n else 0, None)
    med = [float(np.median(r["err"][sl])) for r in results]
    final = [float(r["err"][-1]) for r in results]
    return {
        "filter": cfg.filter, "start": cfg.start, "runs": cfg.runs, "seconds": cfg.seconds,
        "median_error_m": float(np.median(med)),
        "p90_error_m": float(np.percentile(np.concatenate([r["err"][sl] for r in results]), 90)),
        "final_error_m": final,
        "heading_median_error_rad": float(np.median([np.median(r["head"][sl])
                                                     for r in results])),
        "converged_fraction": float(np.mean(np.array(final) < CONVERGED_M)),
        "ms_per_step": float(np.mean([r["ms"] for r in results])),
        "odometry_median_error_m": float(np.median([np.median(r["dr_err"][sl])
                                                    for r in results])),
        "odometry_final_error_m": [float(r["dr_err"][-1]) for r in results],
        "observations": cfg.observations,
        "run_median_error_m": med,
        "whisks_per_run": [int(r["whisks"]) for r in results],
    }


def run(config: LocalizationConfig, *, command: str | None = None,
        progress: Callable[[int], None] | None = None) -> ExperimentRecord:
    """Run ``config.runs`` episodes and track the filter along each.

    Parameters
    ----------
    config : LocalizationConfig
    command : str, optional
        Recorded in the provenance.
    progress : callable, optional
        Called with 1 after each run.

    Returns
    -------
    ExperimentRecord
        ``numbers``: :data:`CONTRACT_KEYS` plus ``observations``, ``run_median_error_m`` and
        ``whisks_per_run``; ``figures``: the arena, and per run the true, estimated and
        dead-reckoned poses (every 0.5 s), the belief's standard deviations and the errors
        against time.
    """
    if not isinstance(config, LocalizationConfig):
        raise ParameterError(f"config must be a LocalizationConfig, got {type(config).__name__}")
    cfg = config
    setup = build_setup(cfg)
    results = run_episodes(_one_run, cfg, setup, progress)
    numbers = summarise(cfg, results)
    arena = setup.arena
    figures = {
        "arena": arena_figure_data(arena),
        "times_s": 0.1 * np.arange(1, len(results[0]["err"]) + 1),
        "error_m": np.array([r["err"] for r in results]),
        "odometry_error_m": np.array([r["dr_err"] for r in results]),
        "heading_error_rad": np.array([r["head"] for r in results]),
        "truth": np.array([r["truth"] for r in results]),
        "mean": np.array([r["mean"] for r in results]),
        "odometry": np.array([r["dr"] for r in results]),
        "sd": np.array([r["sd"] for r in results]),
        "figure_every_s": 0.1 * FIGURE_EVERY,
        "kidnap_s": None if cfg.start != "kidnapped" else cfg.seconds / 2,
    }
    chain = setup.chain
    figures["chain"] = {"texture_accuracy": chain.texture_accuracy,
                        "distance_sd_m": chain.calibration.distance_sd_m}
    desc = (f"{cfg.filter} filter, {cfg.start} start, {cfg.runs} run(s) of {cfg.seconds:g} s "
            f"in arena {cfg.arena_seed}, {cfg.observations} observations, seed {cfg.seed}. "
            "Position errors are medians after the first 10 s; converged: final error < "
            "0.15 m; odometry: dead reckoning from the tracked start belief.")
    return ExperimentRecord("localization", cfg, numbers, provenance(cfg.seed, command=command),
                            figures, desc)


def run_episodes(one_run: Callable[[Any, Any, np.random.SeedSequence], dict], cfg: Any,
                 setup: Any, progress: Callable[[int], None] | None = None) -> list[dict]:
    """``one_run(cfg, setup, seq)`` for the ``cfg.runs`` seeds spawned from ``cfg.seed``, in
    order, in ``cfg.n_jobs`` joblib processes; ``progress(k)`` after ``k`` more runs."""
    seqs = np.random.SeedSequence(cfg.seed).spawn(cfg.runs)
    if cfg.n_jobs == 1:
        results = []
        for s in seqs:
            results.append(one_run(cfg, setup, s))
            if progress is not None:
                progress(1)
        return results
    results = list(Parallel(n_jobs=min(cfg.n_jobs, cfg.runs))(
        delayed(one_run)(cfg, setup, s) for s in seqs))
    if progress is not None:
        progress(cfg.runs)
    return results


def replay_first_run(config: LocalizationConfig,
                     on_step: Callable[[int, Any, Any], None]) -> tuple[Any, dict[str, Any]]:
    """The first run of :func:`run` (same seeds, same numbers), calling
    ``on_step(k, episode, filter)`` after each step ``k`` so that a caller can show it.

    Returns
    -------
    setup : the arena, chain and tables of the run (``arena``, ``chain``, ``tables``)
    numbers : dict
        :func:`summarise` of that one run.
    """
    if not isinstance(config, LocalizationConfig):
        raise ParameterError(f"config must be a LocalizationConfig, got {type(config).__name__}")
    setup = build_setup(config)
    first = np.random.SeedSequence(config.seed).spawn(config.runs)[0]
    result = _one_run(config, setup, first, on_step)
    return setup, summarise(config, [result])


def arena_figure_data(arena: Arena) -> dict[str, Any]:
    """What a figure needs to draw an arena: tiles, obstacles, size."""
    return {"tiles": [list(r) for r in arena.tiles], "tile_m": arena.tile_m,
            "obstacle_tiles": [list(t) for t in arena.obstacle_tiles],
            "textures": list(arena.world.terrain.legend)}

