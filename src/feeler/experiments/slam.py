"""Tactile SLAM of the simulated CrunchBot: it learns its arena's tile textures while it localises.

The arena, the robot, the exploration, the observation chain (``full`` or ``fast``) and the
tracked start belief are those of :mod:`feeler.experiments.localization` (same seeds: run ``r``
of seed ``K`` is the same episode in both); the filter is :class:`~feeler.localization.SlamFilter`
on the known walls and obstacles (``known="obstacles"``) or the outer walls only
(``known="walls"``). On the same stream the known-map :class:`~feeler.localization.ParticleFilter`
(its defaults, 1000 particles, as in the localisation records; the same start) runs beside it for comparison.

Numbers (the ``feeler sim slam`` contract): ``map_accuracy`` per run is the fraction of the
*free* tiles (no obstacle on them) whose true texture is strictly the most probable in the final
:meth:`~feeler.localization.SlamFilter.map_estimate`; ``map_accuracy_crossed`` the same over the
free tiles the robot *crossed* — a floor whisker's true tip was over them while it reported a
texture the filter used; ``map_log_loss`` the mean ``-ln p(true texture)`` over the free tiles
(uniform: ``ln 3`` = 1.10); ``median_error_m`` the median over runs of each run's median position
error after the first 10 s; ``final_error_m`` each run's last error; ``odometry_*`` dead
reckoning from the start belief; ``better_than_odometry_fraction`` the runs whose final error
is below dead reckoning's; ``known_map_median_error_m`` the known-map particle filter's
``median_error_m``; ``ms_per_step`` the SLAM filter's mean predict + update time;
``map_accuracy_over_time`` the medians over runs every :data:`MAP_EVERY_S` s.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from feeler._validation import check_choice, check_int, check_real
from feeler.errors import ParameterError
from feeler.experiments.localization import (
    OBSERVATIONS,
    LocalizationConfig,
    _start_belief,
    arena_figure_data,
    build_setup,
    run_episodes,
)
from feeler.experiments.record import ExperimentRecord, provenance
from feeler.experiments.tactile_chain import make_observer
from feeler.experiments.tactile_episode import dead_reckoning, simulate_episode, track
from feeler.localization import LikelihoodTables, ParticleFilter, SlamFilter
from feeler.localization.slam import KNOWN, contact_world, map_scores
from feeler.world import Arena

__all__ = ["CONTRACT_KEYS", "MAP_EVERY_S", "SlamConfig", "replay_first_run", "run", "scored_tiles",
           "slam_setup"]

CONTRACT_KEYS = (
    "runs", "seconds", "particles", "known", "observations", "map_accuracy",
    "map_accuracy_median", "map_accuracy_crossed", "map_accuracy_crossed_median",
    "map_log_loss", "map_log_loss_median", "median_error_m", "final_error_m",
    "odometry_median_error_m", "odometry_final_error_m", "better_than_odometry_fraction",
    "known_map_median_error_m", "ms_per_step", "map_accuracy_over_time",
)
SETTLE_S = 10.0
#: Every how many seconds the map is scored along a run.
MAP_EVERY_S = 10.0
DT_S = 0.1


@dataclass(frozen=True)
class SlamConfig:
    """One tactile SLAM experiment.

    Attributes
    ----------
    runs : int
    seconds : float
        Length of each run, s (>= 10).
    particles : int
        Particles of the SLAM filter.
    seed : int
        Root seed, as :class:`~feeler.experiments.localization.LocalizationConfig`'s.
    observations : {'full', 'fast'}
    known : {'obstacles', 'walls'}
        What the filter knows of the solids.
    arena_seed : int
    cell_m, n_headings : float, int
        Resolution of the contact tables.
    n_jobs : int
        Runs in parallel (joblib processes).
    """

    runs: int = 5
    seconds: float = 600.0
    particles: int = 100
    seed: int = 0
    observations: str = "fast"
    known: str = "obstacles"
    arena_seed: int = 0
    cell_m: float = 0.02
    n_headings: int = 64
    n_jobs: int = 1

    def __post_init__(self) -> None:
        check_int("runs", self.runs, low=1)
        check_real("seconds", self.seconds, low=SETTLE_S)
        check_int("particles", self.particles, low=1)
        check_int("seed", self.seed, low=0)
        check_choice("observations", self.observations, OBSERVATIONS)
        check_choice("known", self.known, KNOWN)
        check_int("arena_seed", self.arena_seed, low=0)
        check_real("cell_m", self.cell_m, low=0, low_open=True)
        check_int("n_headings", self.n_headings, low=4)
        check_int("n_jobs", self.n_jobs, low=1)

    def localization(self) -> LocalizationConfig:
        """The localisation experiment whose arena, chain, episodes and start this one shares."""
        return LocalizationConfig(filter="particle", start="tracked", runs=self.runs,
                                  seconds=self.seconds, seed=self.seed,
                                  observations=self.observations, cell_m=self.cell_m,
                                  n_headings=self.n_headings, arena_seed=self.arena_seed)


@dataclass(frozen=True, eq=False)
class _SlamSetup:
    base: Any  # the localisation setup: arena, chain, tables (full map), motion, odometry
    contact: LikelihoodTables  # tables on the known solids
    truth: np.ndarray  # (n_tiles,) texture index per tile, row 0 at the top
    free: np.ndarray  # (n_tiles,) bool: no obstacle on the tile and the body fits on it


def slam_setup(cfg: SlamConfig) -> _SlamSetup:
    """The localisation setup, the contact tables on the known solids and the true map."""
    return _slam_setup(cfg.localization(), cfg.known)


@functools.lru_cache(maxsize=2)
def _slam_setup(loc: LocalizationConfig, known: str) -> _SlamSetup:
    base = build_setup(loc)
    arena = base.arena
    world = contact_world(arena.world, known)
    contact = base.tables if known == "obstacles" else LikelihoodTables.from_world(
        world, base.tables.layout, cell_m=loc.cell_m, n_headings=loc.n_headings,
        model=base.tables.model)
    truth, free = scored_tiles(arena, base.tables)
    return _SlamSetup(base, contact, truth, free)


def scored_tiles(arena: Arena, tables: LikelihoodTables) -> tuple[np.ndarray, np.ndarray]:
    """The true texture index of each tile ``(n_tiles,)`` (row 0 at the top) and which tiles
    are scored: no obstacle on them and the body fits somewhere on them (a free cell of
    ``tables``).

    Raises
    ------
    ParameterError
        When no tile is free.
    """
    legend = tuple(arena.world.terrain.legend)
    truth = np.array([legend.index(t) for row in arena.tiles for t in row])
    n = len(arena.tiles)
    rows = (n - 1 - np.floor(tables.ys_m / arena.tile_m)).astype(int)
    cols = np.floor(tables.xs_m / arena.tile_m).astype(int)
    free = np.zeros(n * n, dtype=bool)
    iy, ix = np.nonzero(tables.free)
    ok = (rows[iy] >= 0) & (rows[iy] < n) & (cols[ix] >= 0) & (cols[ix] < n)
    free[rows[iy][ok] * n + cols[ix][ok]] = True
    for r, c in arena.obstacle_tiles:
        free[r * n + c] = False
    if not free.any():
        raise ParameterError("world: no free tile — every tile holds an obstacle or is too "
                             "small for the robot's body")
    return truth, free


def _crossed(layout, episode, tile_m: float, n: int) -> np.ndarray:
    """Tiles a floor whisker's true tip was over on a step whose texture the filter used."""
    used = np.isfinite(episode.odometry).all(axis=1)
    reading = np.array([~np.isnan(o.texture_loglik).any(axis=1) for o in episode.observations])
    tips = layout.floor_points(episode.truth[1:])  # (n_steps, n_floor, 2)
    col = np.floor(tips[..., 0] / tile_m)
    row = n - 1 - np.floor(tips[..., 1] / tile_m)
    ok = used[:, None] & reading & (col >= 0) & (col < n) & (row >= 0) & (row < n)
    out = np.zeros(n * n, dtype=bool)
    out[(row[ok] * n + col[ok]).astype(int)] = True
    return out


def _one_run(cfg: SlamConfig, setup: _SlamSetup, seq: np.random.SeedSequence,
             on_step: Callable[[int, Any, Any], None] | None = None) -> dict:
    base = setup.base
    g_ep, g_obs, g_start, g_filter = np.random.default_rng(seq).spawn(4)
    observer = make_observer(base.chain, cfg.observations, g_obs)
    episode = simulate_episode(base.arena.world, observer, seconds=cfg.seconds, rng=g_ep,
                               tile_m=base.arena.tile_m, odometry_noise=base.odometry)
    pose, cov = _start_belief(cfg.localization(), episode.truth[0], g_start)
    seed = int(g_filter.integers(2**31))
    slam = SlamFilter(setup.contact, base.motion, n_particles=cfg.particles,
                      tile_m=base.arena.tile_m)
    every = int(round(MAP_EVERY_S / DT_S))
    acc_t: list[tuple[float, float]] = []

    def hook(k: int) -> None:
        if (k + 1) % every == 0:
            acc_t.append(map_scores(slam.map_estimate(), setup.truth, setup.free))
        if on_step is not None:
            on_step(k, episode, slam)

    means, _, ms = track(slam, episode, seed=seed, pose=pose, cov=cov, on_step=hook)
    known, _, _ = track(ParticleFilter(base.tables, base.motion),
                        episode, seed=seed, pose=pose, cov=cov)
    truth = episode.truth[1:]
    dr = dead_reckoning(pose, episode.odometry)
    n = len(base.arena.tiles)
    crossed = _crossed(base.tables.layout, episode, base.arena.tile_m, n) & setup.free
    final_map = slam.map_estimate()
    acc, loss = map_scores(final_map, setup.truth, setup.free)
    acc_crossed = map_scores(final_map, setup.truth, crossed)[0] if crossed.any() else math.nan
    return {
        "err": np.hypot(*(means[:, :2] - truth[:, :2]).T),
        "known_err": np.hypot(*(known[:, :2] - truth[:, :2]).T),
        "dr_err": np.hypot(*(dr[:, :2] - truth[:, :2]).T),
        "ms": ms, "map": final_map, "acc": acc, "loss": loss, "acc_crossed": acc_crossed,
        "crossed": crossed, "acc_t": np.array([a[0] for a in acc_t]),
        "loss_t": np.array([a[1] for a in acc_t]),
    }


def summarise(cfg: SlamConfig, results: list[dict]) -> dict[str, Any]:
    """The contract numbers from the per-run results."""
    n = len(results[0]["err"])
    settle = int(round(SETTLE_S / DT_S))
    sl = slice(settle if settle < n else 0, None)
    med = [float(np.median(r["err"][sl])) for r in results]
    final = [float(r["err"][-1]) for r in results]
    dr_final = [float(r["dr_err"][-1]) for r in results]
    acc = [float(r["acc"]) for r in results]
    crossed = [float(r["acc_crossed"]) for r in results]
    loss = [float(r["loss"]) for r in results]
    acc_t = np.array([r["acc_t"] for r in results])
    return {
        "runs": cfg.runs, "seconds": cfg.seconds, "particles": cfg.particles,
        "known": cfg.known, "observations": cfg.observations,
        "map_accuracy": acc, "map_accuracy_median": float(np.median(acc)),
        "map_accuracy_crossed": crossed,
        "map_accuracy_crossed_median": float(np.nanmedian(crossed)),
        "map_log_loss": loss, "map_log_loss_median": float(np.median(loss)),
        "median_error_m": float(np.median(med)), "final_error_m": final,
        "odometry_median_error_m": float(np.median([np.median(r["dr_err"][sl])
                                                    for r in results])),
        "odometry_final_error_m": dr_final,
        "better_than_odometry_fraction": float(np.mean(np.array(final) < np.array(dr_final))),
        "known_map_median_error_m": float(np.median([np.median(r["known_err"][sl])
                                                     for r in results])),
        "ms_per_step": float(np.mean([r["ms"] for r in results])),
        "map_accuracy_over_time": {
            "times_s": (MAP_EVERY_S * np.arange(1, acc_t.shape[1] + 1)).tolist(),
            "median": np.median(acc_t, axis=0).tolist(),
        },
        "run_median_error_m": med,
        "crossed_tiles": [int(r["crossed"].sum()) for r in results],
    }


def run(config: SlamConfig, *, command: str | None = None,
        progress: Callable[[int], None] | None = None) -> ExperimentRecord:
    """Run ``config.runs`` episodes with the SLAM filter (and the known-map filter beside it).

    Returns
    -------
    ExperimentRecord
        ``numbers``: :data:`CONTRACT_KEYS` plus ``run_median_error_m``, ``crossed_tiles`` and
        ``free_tiles``; ``figures``: the arena, the true and learned maps, errors and map
        accuracy against time.
    """
    if not isinstance(config, SlamConfig):
        raise ParameterError(f"config must be a SlamConfig, got {type(config).__name__}")
    cfg = config
    setup = slam_setup(cfg)
    results = run_episodes(_one_run, cfg, setup, progress)
    numbers = summarise(cfg, results)
    numbers["free_tiles"] = int(setup.free.sum())
    arena = setup.base.arena
    every = 10  # figure series every 1 s
    figures = {
        "arena": arena_figure_data(arena),
        "true_map": setup.truth.tolist(), "free_tiles": setup.free.tolist(),
        "learned_map": np.array([r["map"] for r in results]),
        "crossed": np.array([r["crossed"] for r in results]),
        "times_s": DT_S * np.arange(1, len(results[0]["err"]) + 1)[every - 1::every],
        "error_m": np.array([r["err"][every - 1::every] for r in results]),
        "known_map_error_m": np.array([r["known_err"][every - 1::every] for r in results]),
        "odometry_error_m": np.array([r["dr_err"][every - 1::every] for r in results]),
        "map_times_s": numbers["map_accuracy_over_time"]["times_s"],
        "map_accuracy": np.array([r["acc_t"] for r in results]),
        "map_log_loss": np.array([r["loss_t"] for r in results]),
        "chain": {"texture_accuracy": setup.base.chain.texture_accuracy},
    }
    desc = (f"tactile SLAM ({cfg.particles} particles, {cfg.known} known), {cfg.runs} run(s) of "
            f"{cfg.seconds:g} s in arena {cfg.arena_seed}, {cfg.observations} observations, "
            f"seed {cfg.seed}; tracked start as in sim localize. Map accuracy over the free "
            "tiles (and those crossed); position errors are medians after the first 10 s; "
            "beside it the known-map particle filter on the same stream.")
    return ExperimentRecord("slam", cfg, numbers, provenance(cfg.seed, command=command),
                            figures, desc)


def replay_first_run(config: SlamConfig, on_step: Callable[[int, Any, Any], None]
                     ) -> tuple[_SlamSetup, dict[str, Any]]:
    """The first run of :func:`run` (same seeds, same numbers), calling
    ``on_step(k, episode, filter)`` after each step; the setup and that run's numbers."""
    if not isinstance(config, SlamConfig):
        raise ParameterError(f"config must be a SlamConfig, got {type(config).__name__}")
    setup = slam_setup(config)
    first = np.random.SeedSequence(config.seed).spawn(config.runs)[0]
    result = _one_run(config, setup, first, on_step)
    numbers = summarise(config, [result])
    numbers["free_tiles"] = int(setup.free.sum())
    return setup, numbers
