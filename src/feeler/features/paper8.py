"""The eight time/frequency features of Giguère & Dudek (ICRA 2009), as pure functions.

Every function takes windows with time on the last axis, ``x`` of shape ``(..., n_samples)``,
and returns one value per window, shape ``(...)``. All are vectorised: a whole batch of windows
is one numpy call, with no Python loop over windows.

Reference: P. Giguère and G. Dudek, "Surface identification using simple contact dynamics for
mobile robots", ICRA 2009, §III-B.
"""

from __future__ import annotations

import numpy as np

from feeler.errors import ParameterError

__all__ = [
    "kurtosis",
    "mean",
    "moment5",
    "skewness",
    "standardised_moments",
    "threshold_crossings",
    "total_variation",
    "upper_spectrum",
    "variance",
]


def mean(x: np.ndarray) -> np.ndarray:
    """Feature 1, the mean: :math:`\\bar a = \\frac{1}{W}\\sum_t a(t)`."""
    return np.mean(x, axis=-1)


def variance(x: np.ndarray) -> np.ndarray:
    """Feature 2, the (biased) variance: :math:`\\frac{1}{W}\\sum_t (a(t) - \\bar a)^2`."""
    return np.var(x, axis=-1)


def standardised_moments(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Skewness, excess kurtosis and fifth standardised moment in one pass.

    The central moments :math:`m_k = \\frac{1}{W}\\sum_t (a(t) - \\bar a)^k` are computed with
    shared products (no ``**``), then :math:`m_3/m_2^{3/2}`, :math:`m_4/m_2^2 - 3` and
    :math:`m_5/m_2^{5/2}`. A constant window gives zeros: :math:`m_2` at or below the
    rounding error of the mean, :math:`(10^{-14} \\max_t |a(t)|)^2`, counts as zero (the test
    ``scipy.stats`` uses), so a constant such as 0.1, whose mean is not exact in floating
    point, is not mistaken for a two-valued signal.
    """
    d = x - np.mean(x, axis=-1, keepdims=True)
    d2 = d * d
    m2 = np.mean(d2, axis=-1)
    d3 = d2 * d
    m3 = np.mean(d3, axis=-1)
    m4 = np.mean(d2 * d2, axis=-1)
    m5 = np.mean(d3 * d2, axis=-1)
    scale = 1e-14 * np.max(np.abs(x), axis=-1)
    ok = m2 > scale * scale
    s = np.sqrt(np.where(ok, m2, 1.0))
    s2 = s * s
    skew = np.where(ok, m3 / (s2 * s), 0.0)
    kurt = np.where(ok, m4 / (s2 * s2) - 3.0, 0.0)
    mom5 = np.where(ok, m5 / (s2 * s2 * s), 0.0)
    return skew, kurt, mom5


def skewness(x: np.ndarray) -> np.ndarray:
    """Feature 3, skewness :math:`m_3 / m_2^{3/2}` (biased moments, as ``scipy.stats.skew``).

    A constant window gives 0.
    """
    return standardised_moments(x)[0]


def kurtosis(x: np.ndarray) -> np.ndarray:
    """Feature 4, excess kurtosis :math:`m_4 / m_2^2 - 3` (as ``scipy.stats.kurtosis``).

    Fisher's definition: 0 for a Gaussian, -1.5 for a sine. A constant window gives 0.
    """
    return standardised_moments(x)[1]


def moment5(x: np.ndarray) -> np.ndarray:
    """Feature 5, the fifth standardised moment :math:`m_5 / m_2^{5/2}`.

    The paper says "fifth moment"; standardising it keeps it independent of the amplitude,
    which the variance already carries. A constant window gives 0.
    """
    return standardised_moments(x)[2]


def threshold_crossings(x: np.ndarray, *, thresholds: np.ndarray) -> np.ndarray:
    """Feature 6, the number of times the signal crosses a set of thresholds.

    A crossing of level :math:`L` between samples :math:`t` and :math:`t+1` is a change of
    :math:`[a(t) \\ge L]`. The count over all levels equals
    :math:`\\sum_t |k(t+1) - k(t)|` where :math:`k(t)` is the number of levels at or below
    :math:`a(t)`, which is how it is computed (one ``searchsorted``, no loop over levels).

    Parameters
    ----------
    x : ndarray, shape (..., n_samples)
    thresholds : ndarray, shape (n_thresholds,)
        The levels, for example 20 uniformly spaced values over the training data's range
        (see :class:`feeler.features.FeatureExtractor`).

    Returns
    -------
    ndarray, shape (...)
        Crossing counts (as floats).

    Examples
    --------
    >>> float(threshold_crossings(np.array([0.0, 2.0, 0.0]), thresholds=np.array([0.5, 1.5])))
    4.0
    """
    levels = np.sort(np.asarray(thresholds, dtype=float).ravel())
    if levels.size == 0:
        raise ParameterError("thresholds must hold at least one level, got none")
    k = np.searchsorted(levels, x, side="right")
    return np.abs(np.diff(k, axis=-1)).sum(axis=-1).astype(float)


def total_variation(x: np.ndarray) -> np.ndarray:
    """Feature 7, the total variation :math:`\\sum_{t=1}^{W-1} |a(t) - a(t+1)|`."""
    return np.abs(np.diff(x, axis=-1)).sum(axis=-1)


def upper_spectrum(x: np.ndarray) -> np.ndarray:
    """Feature 8, the sum of the upper half of the amplitude spectrum.

    With :math:`A(f) = |\\mathrm{rfft}(a)(f)| / W` over the :math:`W/2 + 1` one-sided bins,
    the feature is the sum of :math:`A` over the upper half of the bins (from bin
    :math:`\\lfloor (W/2+1)/2 \\rfloor` to Nyquist). Dividing by :math:`W` makes the value
    comparable between window lengths for a stationary signal's amplitude.
    """
    n = x.shape[-1]
    amp = np.abs(np.fft.rfft(x, axis=-1)) / n
    return amp[..., amp.shape[-1] // 2 :].sum(axis=-1)
