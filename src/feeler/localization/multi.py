"""Multi-hypothesis foveal filter: a few weighted Gaussians, each with its own fovea.

TAROS 2011 reports that a single mode-centred Gaussian fails once the posterior is multimodal
and suggests that "small particle filters, even two particles, would help". feeler's fix keeps
a short list of hypotheses ``(log w_j, μ_j, P_j)``:

- **predict**: each Gaussian is convolved with the odometry transition;
- **update**: each hypothesis evaluates prior × likelihood on its own fovea
  (:func:`~feeler.localization.foveal.fovea_posterior`). The fovea's local maxima (3 × 3 × 3
  neighbourhood) holding at least ``split_ratio`` of the highest value become children, at most
  ``max_split`` per hypothesis; each cell goes to the nearest child (in grid steps), and each child
  is fitted like the foveal filter (mode, spread + ``extra_cov``) and weighted by its mass:
  ``log w_child = log w_j + log Σ_basin N(x_i; μ_j, P_j) L(x_i) ΔV`` — the evidence of the
  observation for that hypothesis. With one mode this is exactly the foveal filter;
- **merge / prune**: hypotheses closer than ``merge_m`` and ``merge_rad`` merge into the heavier
  (weights added); those below ``prune_ratio`` of the best are dropped; at most
  ``max_hypotheses`` are kept. Weights are normalised.

A global start seeds ``global_hypotheses`` Gaussians of the fovea's size uniformly over free
space; the cap on their number halves at every update until it reaches ``max_hypotheses``.

:meth:`MultiFovealFilter.estimate` returns the heaviest hypothesis's mean and the mixture's spread
about it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import maximum_filter
from scipy.special import logsumexp

from feeler._validation import check_choice, check_int, check_odd, check_real
from feeler.body import wrap_angle
from feeler.localization.base import LocalizationFilter, _as_cov, register
from feeler.localization.foveal import (
    Fovea,
    fit_mode,
    fovea_posterior,
    inflate,
    quantisation_cov,
)
from feeler.localization.motion import MotionNoise, propagate_gaussian
from feeler.localization.tables import LikelihoodTables

__all__ = ["MultiFovealFilter", "fovea_modes"]


def fovea_modes(logpost: np.ndarray, split_ratio: float, max_split: int) -> list[tuple[int, ...]]:
    """Grid indices of the fovea posterior's local maxima, best first.

    A maximum is kept when its value is at least ``log(split_ratio)`` below the best one; at most
    ``max_split`` are returned (always the best one when any cell is finite).
    """
    finite = np.isfinite(logpost)
    if not finite.any():
        return []
    filled = np.where(finite, logpost, -1e300)
    peak = (maximum_filter(filled, size=3, mode="nearest") == filled) & finite
    top = float(filled.max())
    peak &= filled >= top + math.log(split_ratio)
    idx = np.argwhere(peak)
    order = np.argsort(-filled[peak], kind="stable")
    return [tuple(int(v) for v in idx[i]) for i in order[:max_split]]


@register("multi")
class MultiFovealFilter(LocalizationFilter):
    """Multi-hypothesis foveal filter (module text); can start globally.

    Parameters
    ----------
    tables : LikelihoodTables
    motion : MotionNoise, optional
    n_cells, width_m, half_angle_rad, extra_cov, covariance, n_sigma
        The fovea of each hypothesis, as for :class:`~feeler.localization.foveal.FovealFilter`.
    max_hypotheses : int
        Hypotheses kept (>= 1).
    max_split : int
        Children per hypothesis and update (>= 1).
    split_ratio : float
        A secondary mode must reach this fraction of the best one's value, in (0, 1].
    prune_ratio : float
        Hypotheses weighing less than this fraction of the best are dropped, in [0, 1).
    merge_m, merge_rad : float
        Hypotheses closer than both merge, m and rad (>= 0).
    global_hypotheses : int
        Hypotheses seeded by a global start (>= 1).

    Attributes
    ----------
    hypotheses_ : list of (log_weight, mean (3,), cov (3, 3))
        Heaviest first, weights normalised (``logsumexp`` = 0).
    """

    global_start = True

    def __init__(self, tables: LikelihoodTables, motion: MotionNoise | None = None, *,
                 n_cells: int = 11, width_m: float = 0.25, half_angle_rad: float = math.pi / 4,
                 extra_cov: np.ndarray | None = None, covariance: str = "spread",
                 max_hypotheses: int = 4, max_split: int = 2, split_ratio: float = 0.1,
                 prune_ratio: float = 1e-3, merge_m: float = 0.05, merge_rad: float = 0.15,
                 global_hypotheses: int = 64, n_sigma: float | None = None) -> None:
        super().__init__(tables, motion)
        self.fovea = Fovea(check_odd("n_cells", n_cells, low=3), width_m, half_angle_rad,
                           n_sigma)
        self.extra_cov = None if extra_cov is None else _as_cov(extra_cov, "extra_cov")
        self.covariance = check_choice("covariance", covariance, ("spread", "fovea"))
        self.max_hypotheses = check_int("max_hypotheses", max_hypotheses, low=1)
        self.max_split = check_int("max_split", max_split, low=1)
        self.split_ratio = check_real("split_ratio", split_ratio, low=0, high=1, low_open=True)
        self.prune_ratio = check_real("prune_ratio", prune_ratio, low=0, high=1, high_open=True)
        self.merge_m = check_real("merge_m", merge_m, low=0)
        self.merge_rad = check_real("merge_rad", merge_rad, low=0)
        self.global_hypotheses = check_int("global_hypotheses", global_hypotheses, low=1)

    def _reset(self, pose, cov) -> None:
        if pose is None:
            n = self.global_hypotheses
            means = self.tables.sample_free(n, self.rng)
            lw = -math.log(n)
            self.hypotheses_ = [(lw, m, self.fovea.fovea_cov.copy()) for m in means]
            self._cap = n
        else:
            self.hypotheses_ = [(0.0, pose, cov)]
            self._cap = self.max_hypotheses

    def _predict(self, delta) -> None:
        self.hypotheses_ = [(lw, *propagate_gaussian(m, P, delta, self.motion))
                            for lw, m, P in self.hypotheses_]

    def _update(self, observation) -> None:
        enc = self.tables.encode(observation)
        fov = self.fovea
        children = []
        for lw, mean, cov in self.hypotheses_:
            logpost, poses = fovea_posterior(mean, cov, self.tables, enc, fov)
            modes = fovea_modes(logpost, self.split_ratio, self.max_split)
            if not modes:  # fovea off free space: the hypothesis is ruled out
                continue
            if len(modes) == 1:
                masks = [None]
            else:
                grid = np.indices(logpost.shape).reshape(3, -1).T
                centres = np.array(modes)
                nearest = np.argmin(((grid[:, None, :] - centres[None]) ** 2).sum(-1), axis=1)
                masks = [(nearest == j).reshape(logpost.shape) for j in range(len(modes))]
            step = fov.axes(mean, cov)[3]
            extra = quantisation_cov(fov, mean, cov, self.extra_cov)
            log_cell = float(np.log(step).sum())
            for mask in masks:
                mode, c, log_mass = fit_mode(logpost, poses, extra, mask)
                if self.covariance == "fovea":
                    c = inflate(c, fov.fovea_cov)
                children.append((lw + log_mass + log_cell, mode, c))
        if not children:  # every hypothesis ruled out: keep the prior
            return
        self._cap = max(self.max_hypotheses, self._cap // 2)
        self.hypotheses_ = self._merge_prune(children)

    def _merge_prune(self, hyps: list) -> list:
        hyps = sorted(hyps, key=lambda h: -h[0])
        kept: list[list] = []
        for lw, m, P in hyps:
            for k in kept:
                if (math.hypot(m[0] - k[1][0], m[1] - k[1][1]) <= self.merge_m
                        and abs(wrap_angle(m[2] - k[1][2])) <= self.merge_rad):
                    k[0] = float(np.logaddexp(k[0], lw))
                    break
            else:
                kept.append([lw, m, P])
        best = kept[0][0]
        floor = best + math.log(self.prune_ratio) if self.prune_ratio > 0 else -math.inf
        kept = [k for k in kept if k[0] >= floor][: self._cap]
        total = logsumexp([k[0] for k in kept])
        return [(k[0] - total, k[1], k[2]) for k in kept]

    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        self._check_started()
        best = max(self.hypotheses_, key=lambda h: h[0])
        mean = best[1].copy()
        cov = np.zeros((3, 3))
        for lw, m, P in self.hypotheses_:
            d = m - mean
            d[2] = wrap_angle(d[2])
            cov += math.exp(lw) * (P + np.outer(d, d))
        return mean, cov
