"""Tactile SLAM: the pose and the floor's texture map together (a Rao-Blackwellised filter).

The walls (and, in one mode, the obstacles) are known; the texture of every ``tile_m`` tile is
not. As FastSLAM does with landmarks (Montemerlo et al., AAAI 2002), each particle ``i`` carries
a pose ``x_i`` and, given its own trajectory, an exact posterior over the map: tiles are
independent given the trajectory, so the map is one categorical posterior per tile,
``logmaps[i, j, t] = log p(tile j has texture t | x_i's trajectory, readings)``, starting
uniform over the textures the classifier knows.

At each step, with ``ℓ_w(t) = log p(reading_w | texture t)`` the observation model's texture
term (:func:`~feeler.localization.likelihood.texture_log_lut`, the same as the known-map
filters'), floor whisker ``w``'s tip over tile ``j`` of particle ``i``:

- **weight**: ``log w_i += log Σ_t p_i(j = t) exp ℓ_w(t)`` — how well the particle's own map
  predicts the reading (the predictive likelihood) — plus the object whiskers' contact term
  against the *known* solids exactly as :class:`~feeler.localization.ParticleFilter` weighs it
  (:meth:`LikelihoodTables.log_likelihood` with the texture part set to 0, ``log_prior``
  included);
- **map**: ``log p_i(j = t) += ℓ_w(t) - (that predictive term)`` (Bayes' rule).

Two whiskers over one tile are folded in one after the other; a tip off the map adds the
off-map term and changes no tile. Predict composes a noisy copy of the odometry per particle;
resample (low-variance, :func:`~feeler.localization.particle.systematic_resample`) when the
effective sample size falls below ``ess_fraction · n``, copying the maps with the poses. There is
no random injection: a fresh particle would have no map. :meth:`SlamFilter.map_estimate` is the
weighted mean of the particles' per-tile posteriors.

**Which solids are known** is the tables' business: build them from the full world (walls and
obstacles known) or from :func:`contact_world` (``known="walls"``: the outer walls only). With
the obstacles unknown, a whisker touching one reports a contact where the particles expect none:
the contact model scores it as a false contact (``p_false / L``, the same for every particle
that expects nothing there), so it neither helps nor rules out a pose; and a particle may stand
where an obstacle is (the tables' free space ignores it).
"""

from __future__ import annotations

import math

import numpy as np

from feeler._validation import check_choice, check_int, check_real
from feeler.body.se2 import compose, wrap_angle
from feeler.errors import ParameterError
from feeler.localization import _slam_kernels
from feeler.localization.base import LocalizationFilter, gaussian_moments
from feeler.localization.motion import MotionNoise
from feeler.localization.particle import effective_sample_size, systematic_resample
from feeler.localization.tables import EncodedObservation, LikelihoodTables
from feeler.world.world import World

__all__ = ["KNOWN", "SlamFilter", "contact_world", "map_posterior", "map_scores", "slam_update",
           "tile_grid"]

KNOWN = ("obstacles", "walls")
"""What the filter knows of the solids: walls and obstacles, or the outer walls only."""


def contact_world(world: World, known: str) -> World:
    """The world the contact model is built on: ``world`` itself (``"obstacles"``) or its
    walls without the obstacles (``"walls"``)."""
    check_choice("known", known, KNOWN)
    if not isinstance(world, World):
        raise ParameterError(f"world must be a World, got {type(world).__name__}")
    return world if known == "obstacles" else World(world.terrain, (), world.walls)


def tile_grid(tables: LikelihoodTables, tile_m: float) -> tuple[int, int]:
    """``(n_rows, n_cols)`` of ``tile_m`` tiles over the map the tables were built on (its
    terrain's extent; the cells' extent for tables without a world), which they must tile
    exactly from its lower-left corner ``tables.origin_xy_m``."""
    tile_m = check_real("tile_m", tile_m, low=0, low_open=True)
    if tables.world is not None:
        xmin, xmax, ymin, ymax = tables.world.terrain.extent
        sizes = (ymax - ymin, xmax - xmin)
    else:
        _n_k, n_y, n_x = tables.shape
        sizes = (n_y * tables.cell_m, n_x * tables.cell_m)
    n_rows, n_cols = (round(s / tile_m) for s in sizes)
    if n_rows < 1 or n_cols < 1 or any(abs(n * tile_m - s) > 1e-6 for n, s in
                                       zip((n_rows, n_cols), sizes, strict=True)):
        raise ParameterError(f"tile_m must tile the {sizes[1]:g} × {sizes[0]:g} m map, "
                             f"got {tile_m}")
    return n_rows, n_cols


def slam_update(poses: np.ndarray, logmaps: np.ndarray, enc: EncodedObservation,
                reading: np.ndarray, tables: LikelihoodTables, tile_m: float,
                n_rows: int, n_cols: int) -> np.ndarray:
    """Each particle's log-likelihood of one observation; folds the readings into ``logmaps``.

    Parameters
    ----------
    poses : ndarray, shape (n, 3)
    logmaps : ndarray, shape (n, n_rows · n_cols, n_textures)
        Normalised per-tile log posteriors, updated in place.
    enc : EncodedObservation
        The observation, :meth:`LikelihoodTables.encode`.
    reading : ndarray of bool, shape (n_floor,)
        Which floor whiskers report a texture.
    tables : LikelihoodTables
        The known solids (contact term and ``log_prior``).
    tile_m : float
    n_rows, n_cols : int
        :func:`tile_grid`.

    Returns
    -------
    ndarray, shape (n,)
        Contact term + ``log_prior`` + the predictive texture terms (module text).
    """
    p = np.ascontiguousarray(poses, dtype=float)
    contact_only = EncodedObservation(enc.lut, np.zeros_like(enc.code_lut), enc.wpar, enc.gpar,
                                      enc.sigma_m)
    ll = tables.log_likelihood(contact_only, p)
    tiles = np.empty((p.shape[0], tables.layout.n_floor), dtype=np.int64)
    x0, y0 = tables.origin_xy_m
    _slam_kernels.tile_indices(p, np.ascontiguousarray(tables.layout.floor_xy_m), x0, y0,
                               float(tile_m), n_rows, n_cols, tiles)
    _slam_kernels.texture_map_update(tiles, enc.lut, np.ascontiguousarray(reading, dtype=bool),
                                     logmaps, ll)
    return ll


def map_posterior(logmaps: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Weighted mean of the particles' per-tile posteriors, shape (n_tiles, n_textures)."""
    w = np.asarray(weights, dtype=float)
    return np.einsum("i,ijt->jt", w / w.sum(), np.exp(logmaps))


def map_scores(probs: np.ndarray, truth: np.ndarray, mask: np.ndarray | None = None
               ) -> tuple[float, float]:
    """Accuracy and log loss of a texture map against the true textures.

    Parameters
    ----------
    probs : ndarray, shape (n_tiles, n_textures)
    truth : ndarray of int, shape (n_tiles,)
    mask : ndarray of bool, shape (n_tiles,), optional
        The tiles scored (default all).

    Returns
    -------
    accuracy : float
        Fraction of the scored tiles whose true texture is *strictly* the most probable (a tile
        never felt, uniform, counts as wrong).
    log_loss : float
        Mean of ``-ln p(true texture)`` over the scored tiles, nats (uniform: ``ln n_textures``).
    """
    p = np.asarray(probs, dtype=float)
    t = np.asarray(truth, dtype=np.int64)
    m = np.ones(len(t), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    if not m.any():
        raise ParameterError("mask: no tile to score")
    p, t = p[m], t[m]
    pt = p[np.arange(len(t)), t]
    others = np.where(np.arange(p.shape[1])[None, :] == t[:, None], -np.inf, p).max(axis=1)
    acc = float(np.mean(pt > others + 1e-12))
    return acc, float(np.mean(-np.log(np.maximum(pt, 1e-300))))


class SlamFilter(LocalizationFilter):
    """Rao-Blackwellised particle filter for the pose and the tile texture map (module text).

    Starts from a pose only (tracked): the map's frame is the one the start pose is given in.

    Parameters
    ----------
    tables : LikelihoodTables
        Built on the known solids (:func:`contact_world`); their texture map is not used.
    motion : MotionNoise, optional
    n_particles : int
        >= 1.
    tile_m : float
        Side of a map tile, m; the tiles must cover the tables' map exactly.
    ess_fraction : float
        Resample when the effective sample size drops below this fraction of ``n_particles``,
        in (0, 1].

    Attributes
    ----------
    particles_ : ndarray, shape (n, 3)
    weights_ : ndarray, shape (n,)
    logmaps_ : ndarray, shape (n, n_tiles, n_textures)
    tile_shape : tuple of int
        ``(n_rows, n_cols)``; tile ``j = row · n_cols + col``, row 0 at the top.
    """

    name = "slam"
    global_start = False

    def __init__(self, tables: LikelihoodTables, motion: MotionNoise | None = None, *,
                 n_particles: int = 100, tile_m: float = 0.5, ess_fraction: float = 0.5) -> None:
        super().__init__(tables, motion)
        self.n_particles = check_int("n_particles", n_particles, low=1)
        self.ess_fraction = check_real("ess_fraction", ess_fraction, low=0, high=1,
                                       low_open=True)
        self.tile_m = check_real("tile_m", tile_m, low=0, low_open=True)
        self.tile_shape = tile_grid(tables, self.tile_m)

    @property
    def n_tiles(self) -> int:
        return self.tile_shape[0] * self.tile_shape[1]

    def _reset(self, pose, cov) -> None:
        n = self.n_particles
        self.particles_ = self.rng.multivariate_normal(pose, cov, size=n, method="cholesky")
        self.particles_[:, 2] = wrap_angle(self.particles_[:, 2])
        self.weights_ = np.full(n, 1.0 / n)
        n_tex = len(self.tables.textures)
        self.logmaps_ = np.full((n, self.n_tiles, n_tex), -math.log(n_tex))
        self.resampled_ = False

    def _predict(self, delta) -> None:
        sig = self.motion.sigmas(delta)
        noisy = delta + self.rng.standard_normal((self.n_particles, 3)) * sig
        self.particles_ = compose(self.particles_, noisy)

    def _update(self, observation) -> None:
        enc = self.tables.encode(observation)
        reading = ~np.isnan(observation.texture_loglik).any(axis=1)
        logmaps = self.logmaps_.copy()
        ll = slam_update(self.particles_, logmaps, enc, reading, self.tables, self.tile_m,
                         *self.tile_shape)
        with np.errstate(divide="ignore"):  # a weight of exactly 0 stays impossible
            logw = np.log(self.weights_) + ll
        top = logw.max()
        self.resampled_ = False
        if not math.isfinite(top):  # every particle ruled out: keep the belief as it was
            return
        self.logmaps_ = logmaps
        w = np.exp(logw - top)
        self.weights_ = w / w.sum()
        if effective_sample_size(self.weights_) < self.ess_fraction * self.n_particles:
            idx = systematic_resample(self.weights_, self.rng)
            self.particles_ = self.particles_[idx]
            self.logmaps_ = self.logmaps_[idx]
            self.weights_ = np.full(self.n_particles, 1.0 / self.n_particles)
            self.resampled_ = True

    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        self._check_started()
        return gaussian_moments(self.particles_, self.weights_)

    def map_estimate(self) -> np.ndarray:
        """Weighted per-tile texture posterior, shape (n_rows · n_cols, n_textures), rows in
        the order of :attr:`tile_shape`, columns in ``tables.textures``."""
        self._check_started()
        return map_posterior(self.logmaps_, self.weights_)
