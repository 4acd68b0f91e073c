"""The eight time/frequency features of Giguère & Dudek (ICRA 2009), as pure functions.

These are the reference definitions, each a few numpy passes; the ``paper8`` feature set
computes the same numbers in two compiled sweeps per window (:mod:`feeler.features._fused`).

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
    "central_moments",
    "kurtosis",
    "mean",
    "moment5",
    "skewness",
    "standardise",
    "standardised_moments",
    "threshold_crossings",
    "total_variation",
    "uniform_crossings",
    "upper_spectrum",
    "variance",
]


def mean(x: np.ndarray) -> np.ndarray:
    """Feature 1, the mean: :math:`\\bar a = \\frac{1}{W}\\sum_t a(t)`."""
    return np.mean(x, axis=-1)


def variance(x: np.ndarray) -> np.ndarray:
    """Feature 2, the (biased) variance: :math:`\\frac{1}{W}\\sum_t (a(t) - \\bar a)^2`."""
    return np.var(x, axis=-1)


def central_moments(x: np.ndarray) -> tuple[np.ndarray, ...]:
    r"""Mean and central moments :math:`m_2 \ldots m_5` of every window in one sweep.

    :math:`m_k = \frac{1}{W}\sum_t (a(t) - \bar a)^k`, from the deviations :math:`d` and
    their squares :math:`p = d^2`: :math:`m_2 = \sum p`, :math:`m_3 = p \cdot d`, then
    :math:`p \leftarrow p^2`, :math:`m_4 = \sum p`, :math:`m_5 = p \cdot d` (no ``**``).

    Returns
    -------
    mean, m2, m3, m4, m5 : ndarray, shape (...)
    """
    shape = x.shape[:-1]
    flat = x.reshape(-1, x.shape[-1])
    mu = flat.mean(axis=-1)
    d = flat - mu[:, None]
    p = d * d
    m = np.empty((4, flat.shape[0]))
    p.sum(axis=-1, out=m[0])
    np.vecdot(p, d, out=m[1])
    p *= p
    p.sum(axis=-1, out=m[2])
    np.vecdot(p, d, out=m[3])
    m /= flat.shape[-1]
    return mu.reshape(shape), *(v.reshape(shape) for v in m)


def standardise(
    mu: np.ndarray, m2: np.ndarray, m3: np.ndarray, m4: np.ndarray, m5: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Skewness :math:`m_3/m_2^{3/2}`, excess kurtosis :math:`m_4/m_2^2 - 3` and
    :math:`m_5/m_2^{5/2}` from central moments.

    A constant window gives zeros: :math:`m_2` at or below the rounding error of the mean,
    :math:`(10^{-14} |\bar a|)^2`, counts as zero (as ``scipy.stats`` tests it), so a constant
    such as 0.1, whose mean is not exact in floating point, is not mistaken for a two-valued
    signal.
    """
    scale = 1e-14 * np.abs(mu)
    ok = m2 > scale * scale
    inv = 1.0 / np.where(ok, m2, 1.0)  # 1 / m2
    root = np.sqrt(inv)  # 1 / sqrt(m2)
    inv2 = inv * inv
    skew = m3 * inv * root
    kurt = m4 * inv2 - 3.0
    mom5 = m5 * inv2 * root
    return skew * ok, kurt * ok, mom5 * ok


def standardised_moments(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Skewness, excess kurtosis and fifth standardised moment (see :func:`standardise`)."""
    return standardise(*central_moments(x))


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


def uniform_crossings(x: np.ndarray, *, low: float, step: float, n_levels: int) -> np.ndarray:
    r"""Feature 6 for uniformly spaced levels :math:`L_j = \mathrm{low} + j\,\mathrm{step}`.

    Same count as :func:`threshold_crossings` with those levels, but the number of levels at
    or below a sample is computed arithmetically,
    :math:`k(t) = \mathrm{clip}(\lfloor (a(t) - \mathrm{low})/\mathrm{step} \rfloor + 1, 0, n)`,
    which is several times faster than a search. A sample within rounding error of a level
    may be counted on either side of it.

    Examples
    --------
    >>> float(uniform_crossings(np.array([0.0, 2.0, 0.0]), low=0.5, step=1.0, n_levels=2))
    4.0
    """
    if step <= 0 or n_levels < 1:
        raise ParameterError(f"need step > 0 and n_levels >= 1, got step={step}, n_levels={n_levels}")
    # u = (x - low) / step + 1, clipped to [0, n]; truncation then equals the floor.
    inv = 1.0 / step
    u = np.multiply(x, inv)
    u += 1.0 - low * inv
    np.clip(u, 0.0, float(n_levels), out=u)
    k = u.astype(np.int8 if n_levels < 64 else np.int32)
    d = np.subtract(k[..., 1:], k[..., :-1])
    np.abs(d, out=d)
    return d.sum(axis=-1, dtype=np.int64).astype(float)


def total_variation(x: np.ndarray) -> np.ndarray:
    """Feature 7, the total variation :math:`\\sum_{t=1}^{W-1} |a(t) - a(t+1)|`."""
    d = np.subtract(x[..., 1:], x[..., :-1])
    np.abs(d, out=d)
    return d.sum(axis=-1)


def upper_spectrum(x: np.ndarray) -> np.ndarray:
    """Feature 8, the sum of the upper half of the amplitude spectrum.

    With :math:`A(f) = |\\mathrm{rfft}(a)(f)| / W` over the :math:`W/2 + 1` one-sided bins,
    the feature is the sum of :math:`A` over the upper half of the bins (from bin
    :math:`\\lfloor (W/2+1)/2 \\rfloor` to Nyquist). Dividing by :math:`W` puts a sinusoid of
    amplitude :math:`c` at a bin's frequency at height :math:`c/2` whatever the window length.
    """
    n = x.shape[-1]
    spec = np.fft.rfft(x, axis=-1)
    upper = spec[..., spec.shape[-1] // 2 :]
    return np.abs(upper).sum(axis=-1) / n
