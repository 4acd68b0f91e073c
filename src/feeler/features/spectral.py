"""Richer features beyond the paper: spectral band energies, quantiles and roughness.

Pure functions of windows with time on the last axis, ``x`` of shape ``(..., n_samples)``.
"""

from __future__ import annotations

import numpy as np

from feeler.errors import ParameterError

__all__ = [
    "band_log_power",
    "diff_std",
    "quantiles",
    "rms",
    "spectral_centroid",
    "spectral_flatness",
]

_EPS = 1e-12


def _power(x: np.ndarray) -> np.ndarray:
    """One-sided periodogram of the mean-removed, Hann-tapered window, shape (..., n_bins)."""
    n = x.shape[-1]
    d = x - np.mean(x, axis=-1, keepdims=True)
    w = np.hanning(n) if n > 2 else np.ones(n)
    return np.abs(np.fft.rfft(d * w, axis=-1)) ** 2 / max(float(np.sum(w * w)), _EPS)


def band_log_power(x: np.ndarray, *, n_bands: int = 8) -> np.ndarray:
    """Log mean power in ``n_bands`` equal-width frequency bands from 0 to Nyquist.

    Parameters
    ----------
    x : ndarray, shape (..., n_samples)
    n_bands : int
        Number of bands; bands are equal fractions of the Nyquist frequency, so the same
        feature means the same frequency range for windows of one rate.

    Returns
    -------
    ndarray, shape (..., n_bands)
        :math:`\\log_{10}(\\epsilon + \\overline{P}_b)` for each band :math:`b`, where the
        periodogram :math:`P` is of the mean-removed, Hann-tapered window. Bands with no bin
        (very short windows) repeat their nearest bin.
    """
    if n_bands < 1:
        raise ParameterError(f"n_bands must be >= 1, got {n_bands}")
    p = _power(x)
    n_bins = p.shape[-1]
    edges = np.linspace(0, n_bins, n_bands + 1)
    lo = np.minimum(np.floor(edges[:-1]).astype(int), n_bins - 1)
    hi = np.maximum(np.ceil(edges[1:]).astype(int), lo + 1)
    csum = np.concatenate([np.zeros((*p.shape[:-1], 1)), np.cumsum(p, axis=-1)], axis=-1)
    band = (csum[..., hi] - csum[..., lo]) / (hi - lo)
    return np.log10(_EPS + band)


def spectral_centroid(x: np.ndarray) -> np.ndarray:
    """Power-weighted mean frequency, as a fraction of Nyquist (0 for a constant window)."""
    p = _power(x)
    f = np.fft.rfftfreq(x.shape[-1]) * 2.0  # bin frequencies as fractions of Nyquist
    total = p.sum(axis=-1)
    return np.where(total > _EPS, (p * f).sum(axis=-1) / np.maximum(total, _EPS), 0.0)


def spectral_flatness(x: np.ndarray) -> np.ndarray:
    """Geometric over arithmetic mean of the power spectrum (1 = white noise, 0 = a tone).

    A window with no power beyond DC (a constant) gives 0.
    """
    raw = _power(x)[..., 1:]
    p = raw + _EPS
    flat = np.exp(np.mean(np.log(p), axis=-1)) / np.mean(p, axis=-1)
    return np.where(raw.sum(axis=-1) > 1e3 * _EPS, flat, 0.0)


def rms(x: np.ndarray) -> np.ndarray:
    """Root mean square :math:`\\sqrt{\\frac{1}{W}\\sum_t a(t)^2}`."""
    return np.sqrt(np.mean(x * x, axis=-1))


def diff_std(x: np.ndarray) -> np.ndarray:
    """Standard deviation of the first difference, a measure of high-frequency roughness."""
    if x.shape[-1] < 2:
        return np.zeros(x.shape[:-1])
    return np.std(np.diff(x, axis=-1), axis=-1)


def quantiles(x: np.ndarray, *, q: tuple[float, ...] = (0.05, 0.25, 0.5, 0.75, 0.95)) -> np.ndarray:
    """Quantiles of the mean-removed window, shape (..., len(q)); the histogram's shape."""
    d = x - np.mean(x, axis=-1, keepdims=True)
    return np.moveaxis(np.quantile(d, q, axis=-1), 0, -1)
