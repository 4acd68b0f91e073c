"""A causal temporal filter over a classifier's per-window probabilities (live and offline).

Terrain persists: a robot drives over one surface for many windows before it changes. The
filter treats the classifier's probabilities divided by the training class priors as scaled
likelihoods (a hybrid HMM) and runs the forward pass with a *sticky* transition: stay with
probability ``1 - switch_rate``, move to each other class with ``switch_rate / (K - 1)``.
:func:`feeler.evaluation.causal_filter` runs it over a recorded run; the live classifier worker
(``feeler live --smooth-switch-rate R``) one window at a time.
"""

from __future__ import annotations

import numpy as np

from feeler._validation import check_real
from feeler.errors import DataError

__all__ = ["CausalSmoother"]

_FLOOR = 1e-6
"""Probabilities below this are raised to it: one confident window cannot zero a class."""


class CausalSmoother:
    """The forward filter of :func:`causal_filter`, one window at a time (live use).

    Parameters
    ----------
    n_classes : int
    switch_rate : float in (0, 1)
        Probability of a change of terrain between two consecutive updates.
    prior : ndarray, shape (n_classes,), optional
        Class frequencies divided out of each update's probabilities; default uniform.

    Attributes
    ----------
    alpha_ : ndarray, shape (n_classes,)
        The current filtered probabilities (uniform before the first update).

    Examples
    --------
    >>> s = CausalSmoother(2, 0.05)
    >>> [int(s.update(p).argmax()) for p in ([0.9, 0.1], [0.4, 0.6], [0.9, 0.1])]
    [0, 0, 0]
    """

    def __init__(self, n_classes: int, switch_rate: float, *,
                 prior: np.ndarray | None = None) -> None:
        k = int(n_classes)
        if k < 2:
            raise DataError(f"smoothing needs at least 2 classes, got {n_classes!r}")
        rate = check_real("switch_rate", switch_rate, low=0, high=1, low_open=True,
                          high_open=True)
        pri = np.full(k, 1.0 / k) if prior is None else np.asarray(prior, dtype=float)
        if pri.shape != (k,) or np.any(pri <= 0):
            raise DataError(f"prior must be {k} positive class frequencies, got {pri!r}")
        self.n_classes, self.switch_rate, self.prior = k, rate, pri
        self._stay, self._move = 1.0 - rate, rate / (k - 1)
        self.reset()

    def reset(self) -> None:
        """Forget the past (a new run)."""
        self.alpha_ = np.full(self.n_classes, 1.0 / self.n_classes)

    def update(self, proba: np.ndarray) -> np.ndarray:
        """Filtered probabilities after one more window's ``proba`` ``(n_classes,)``."""
        p = np.asarray(proba, dtype=float)
        if p.shape != (self.n_classes,):
            raise DataError(f"proba must have shape ({self.n_classes},), got {p.shape}")
        pred = self._stay * self.alpha_ + self._move * (1.0 - self.alpha_)  # sticky transition
        a = pred * (np.maximum(p, _FLOOR) / self.prior)
        self.alpha_ = a / a.sum()
        return self.alpha_.copy()
