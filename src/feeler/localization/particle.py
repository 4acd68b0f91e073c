"""Particle filter (Monte Carlo localisation) with augmented-MCL random particle injection.

Particles ``(n, 3)`` with normalised weights ``(n,)``.

- **Predict**: each particle composes its own noisy copy of the odometry increment
  (:func:`~feeler.localization.motion.sample_increments`).
- **Update**: weights × the tables' likelihood at each particle (nearest entry, with the tables'
  ``log_prior``), normalised in the log domain. The weighted mean likelihood relative to its
  upper bound for this observation (:meth:`~LikelihoodTables.log_likelihood_bound`: the scale
  of the likelihood changes with the number of contacts, the fit should not), ``w_avg``, feeds
  a short- and a long-term average, ``w_fast += α_fast (w_avg - w_fast)`` and ``w_slow += α_slow (w_avg -
  w_slow)`` (Thrun, Burgard & Fox, *Probabilistic Robotics*, Table 8.3).
- **Resample** (low-variance / systematic, :func:`systematic_resample`) when the effective
  sample size ``1 / Σ w²`` falls below ``ess_fraction · n`` or when particles are to be injected;
  each new particle is replaced, with probability ``max(0, 1 - w_fast / (κ w_slow))``, by one
  drawn uniformly over free space (``κ = inject_below``; the textbook's κ = 1 injects on every
  ordinary dip of the fit, κ = 0.5 only when the short-term fit falls below half the long-term)
  — a kidnapped robot's recovery. Weights become uniform.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import logsumexp

from feeler._validation import check_int, check_real
from feeler.body import wrap_angle
from feeler.errors import ParameterError
from feeler.localization.base import LocalizationFilter, gaussian_moments, register
from feeler.localization.motion import MotionNoise, compose
from feeler.localization.tables import LikelihoodTables

__all__ = ["ParticleFilter", "effective_sample_size", "systematic_resample"]


def systematic_resample(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices ``(n,)`` of the low-variance (systematic) resampling of normalised ``weights``.

    One uniform offset ``u ~ U[0, 1/n)``; particle ``i`` is copied once per point
    ``u + j/n`` falling in its slice of the cumulative weights (filterpy's
    ``systematic_resample``).
    """
    n = len(weights)
    positions = (rng.random() + np.arange(n)) / n
    cumulative = np.cumsum(weights)
    cumulative[-1] = 1.0
    return np.searchsorted(cumulative, positions, side="right")


def effective_sample_size(weights: np.ndarray) -> float:
    """``1 / Σ w²`` of normalised weights."""
    return float(1.0 / np.dot(weights, weights))


@register("particle")
class ParticleFilter(LocalizationFilter):
    """Monte Carlo localisation (module text); can start globally.

    Parameters
    ----------
    tables : LikelihoodTables
    motion : MotionNoise, optional
    n_particles : int
        Number of particles (>= 1).
    ess_fraction : float
        Resample when the effective sample size drops below this fraction of ``n_particles``,
        in (0, 1].
    alpha_slow, alpha_fast : float
        Rates of the long- and short-term likelihood averages, ``0 < alpha_slow < alpha_fast
        <= 1``; ``alpha_slow = alpha_fast`` would never inject, ``inject=False`` turns it off.
    inject : bool
        Random particle injection (augmented MCL) on or off.
    inject_below : float
        ``κ`` in (0, 1]: inject when ``w_fast < κ w_slow``.

    Attributes
    ----------
    particles_ : ndarray, shape (n, 3)
    weights_ : ndarray, shape (n,)
    w_slow_, w_fast_ : float
    injected_ : int
        Particles injected at the latest resampling.
    """

    global_start = True

    def __init__(self, tables: LikelihoodTables, motion: MotionNoise | None = None, *,
                 n_particles: int = 1000, ess_fraction: float = 0.5, alpha_slow: float = 0.001,
                 alpha_fast: float = 0.1, inject: bool = True, inject_below: float = 0.5
                 ) -> None:
        super().__init__(tables, motion)
        self.n_particles = check_int("n_particles", n_particles, low=1)
        self.ess_fraction = check_real("ess_fraction", ess_fraction, low=0, high=1,
                                       low_open=True)
        self.alpha_slow = check_real("alpha_slow", alpha_slow, low=0, high=1, low_open=True)
        self.alpha_fast = check_real("alpha_fast", alpha_fast, low=0, high=1, low_open=True)
        if not self.alpha_slow < self.alpha_fast:
            raise ParameterError(
                f"alpha_slow must be < alpha_fast, got {alpha_slow} and {alpha_fast}"
            )
        if not isinstance(inject, bool):
            raise ParameterError(f"inject must be a bool, got {inject!r}")
        self.inject = inject
        self.inject_below = check_real("inject_below", inject_below, low=0, high=1,
                                       low_open=True)

    def _reset(self, pose, cov) -> None:
        n = self.n_particles
        if pose is None:
            self.particles_ = self.tables.sample_free(n, self.rng)
        else:
            self.particles_ = self.rng.multivariate_normal(pose, cov, size=n, method="cholesky")
            self.particles_[:, 2] = wrap_angle(self.particles_[:, 2])
        self.weights_ = np.full(n, 1.0 / n)
        self.w_slow_ = 0.0
        self.w_fast_ = 0.0
        self.injected_ = 0

    def _predict(self, delta) -> None:
        sig = self.motion.sigmas(delta)
        noisy = delta + self.rng.standard_normal((self.n_particles, 3)) * sig
        self.particles_ = compose(self.particles_, noisy)

    def _update(self, observation) -> None:
        n = self.n_particles
        enc = self.tables.encode(observation)
        ll = self.tables.log_likelihood(enc, self.particles_)
        with np.errstate(divide="ignore"):  # a weight of exactly 0 stays impossible
            logw = np.log(self.weights_) + ll
        log_avg = logsumexp(logw)
        if not math.isfinite(log_avg):  # every particle ruled out: start over globally
            self.particles_ = self.tables.sample_free(n, self.rng)
            self.weights_ = np.full(n, 1.0 / n)
            self.injected_ = n
            return
        self.weights_ = np.exp(logw - log_avg)
        self.weights_ /= self.weights_.sum()
        w_avg = math.exp(log_avg - self.tables.log_likelihood_bound(enc))
        if self.w_slow_ == 0.0:
            self.w_slow_ = self.w_fast_ = w_avg
        else:
            self.w_slow_ += self.alpha_slow * (w_avg - self.w_slow_)
            self.w_fast_ += self.alpha_fast * (w_avg - self.w_fast_)
        p_inject = (max(0.0, 1.0 - self.w_fast_ / (self.inject_below * self.w_slow_))
                    if self.inject else 0.0)
        self.injected_ = 0
        if p_inject > 0.0 or effective_sample_size(self.weights_) < self.ess_fraction * n:
            idx = systematic_resample(self.weights_, self.rng)
            self.particles_ = self.particles_[idx]
            if p_inject > 0.0:
                fresh = self.rng.random(n) < p_inject
                k = int(fresh.sum())
                if k:
                    self.particles_[fresh] = self.tables.sample_free(k, self.rng)
                self.injected_ = k
            self.weights_ = np.full(n, 1.0 / n)

    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        self._check_started()
        return gaussian_moments(self.particles_, self.weights_)
